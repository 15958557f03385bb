# SPDX-License-Identifier: Apache-2.0
"""The standard install: pyproject.toml builds the extension with CMake, and
`pip install --no-build-isolation .` into a venv over Debian's packages works offline; the
package version is the CMake project's."""
import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

import irnuc

ROOT = pathlib.Path(__file__).resolve().parents[2]
# The build tree of this extension (build/python/irnuc/_irnuc*.so -> build).
BUILD = pathlib.Path(irnuc._irnuc.__file__).resolve().parents[2]


def test_pyproject_version_is_the_cmake_version():
    cmake = (ROOT / "CMakeLists.txt").read_text()
    v = re.search(r"project\(irnuc VERSION (\S+)", cmake).group(1)
    py = (ROOT / "pyproject.toml").read_text()
    assert re.search(r'^version = "([^"]+)"', py, re.M).group(1) == v
    assert irnuc.__version__ == v


def test_pip_install_into_a_venv_offline(tmp_path):
    if not (BUILD / "CMakeCache.txt").exists():
        pytest.skip(f"the extension was not built in a CMake tree ({BUILD})")
    try:
        import ensurepip  # noqa: F401
    except ImportError:
        pytest.skip("no ensurepip (Debian: python3-venv)")
    venv = tmp_path / "venv"
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(venv)],
                   check=True)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PIP_INDEX_URL")}
    # Reuse this build tree: the test checks the packaging, not a second full compile.
    env["IRNUC_CMAKE_BUILD_DIR"] = str(BUILD)
    env["PIP_NO_INDEX"] = "1"
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    src = tmp_path / "src"  # a clean copy: no in-tree build leftovers, the repo stays untouched
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns("build*", ".git", "__pycache__"))
    p = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation", str(src)],
                       env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    code = ("import irnuc, numpy as np, sys; "
            "c, _ = irnuc.correct(np.ones((3, 8, 8)), 'kalman', mask=3); "
            "print(irnuc.__file__); print(c.dtype, c.shape); print(sys.prefix)")
    r = subprocess.run([str(venv / "bin" / "python"), "-c", code], env=env, cwd=tmp_path,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    where, arr, prefix = r.stdout.split("\n")[:3]
    assert where.startswith(str(venv)) and "site-packages" in where
    assert arr == "float32 (3, 8, 8)"
    assert prefix == str(venv)
    assert sys.executable != str(venv / "bin" / "python")
