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


def _venv(tmp_path):
    if not (BUILD / "CMakeCache.txt").exists():
        pytest.skip(f"the extension was not built in a CMake tree ({BUILD})")
    try:
        import ensurepip  # noqa: F401
    except ImportError:
        pytest.skip("no ensurepip (Debian: python3-venv)")
    venv = tmp_path / "venv"
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(venv)],
                   check=True)
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PIP_INDEX_URL", "IRNUC_CMAKE_BUILD_DIR")}
    env["PIP_NO_INDEX"] = "1"
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return venv, env


def _read_only_copy(tmp_path):
    """A clean copy of the repository (no build trees, no .git), made read-only."""
    src = tmp_path / "src"
    top = {p.name for p in ROOT.iterdir() if p.name.startswith("build")} | {".git"}
    shutil.copytree(ROOT, src, ignore=lambda d, names: (
        [n for n in names if n in top] if pathlib.Path(d) == ROOT else []) + [
        n for n in names if n == "__pycache__"])
    for p in [src, *src.rglob("*")]:
        if not p.is_symlink():
            p.chmod(p.stat().st_mode & ~0o222)
    return src


def _tree(src):
    """Every path under src with its size and modification time."""
    return {str(p.relative_to(src)): (p.lstat().st_size, p.lstat().st_mtime_ns)
            for p in src.rglob("*")}


def _writable(src):
    for p in [src, *src.rglob("*")]:
        if not p.is_symlink():
            p.chmod(p.stat().st_mode | 0o200)


def _check_installed(venv, env, tmp_path):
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


# pip builds a local directory in place: setuptools' build/ and egg-info must go elsewhere, so
# a read-only checkout installs and the source tree is left exactly as it was. The configured
# tree named by IRNUC_CMAKE_BUILD_DIR builds the module (no second full compile), and `pip -v`
# shows what setup.py and CMake print.
def test_pip_install_from_a_read_only_copy_reusing_a_build_tree(tmp_path):
    venv, env = _venv(tmp_path)
    src = _read_only_copy(tmp_path)
    before = _tree(src)
    env["IRNUC_CMAKE_BUILD_DIR"] = str(BUILD)
    try:
        p = subprocess.run([str(venv / "bin" / "pip"), "install", "-v", "--no-build-isolation",
                            str(src)], env=env, capture_output=True, text=True)
        out = p.stdout + p.stderr
        assert p.returncode == 0, out[-3000:]
        assert _tree(src) == before, "pip wrote into the source tree"
    finally:
        _writable(src)
    assert f"reusing the CMake tree {BUILD} (IRNUC_CMAKE_BUILD_DIR)" in out, out[-3000:]
    # CMake's own output, shown: Ninja's "no work to do" on a built tree, its progress lines
    # ("[1/2] Building CXX object ...", "Linking CXX ...") when a source changed since.
    assert any(s in out for s in ("ninja: no work to do", "Building CXX", "Linking CXX")), \
        out[-3000:]
    _check_installed(venv, env, tmp_path)


# Without IRNUC_CMAKE_BUILD_DIR, the checkout's own build/ (scripts/build.sh's) is reused when it
# was configured for the interpreter pip runs under.
def test_pip_install_reuses_the_checkouts_build_dir(tmp_path):
    venv, env = _venv(tmp_path)
    src = _read_only_copy(tmp_path)
    _writable(src)
    (src / "build").symlink_to(BUILD, target_is_directory=True)
    p = subprocess.run([str(venv / "bin" / "pip"), "install", "-v", "--no-build-isolation",
                        str(src)], env=env, capture_output=True, text=True)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out[-3000:]
    assert f"reusing the CMake tree {BUILD} (the repository's build/" in out, out[-3000:]
    _check_installed(venv, env, tmp_path)


# A build dir that is not a configured CMake tree is refused at once, naming it and the fix.
def test_pip_install_refuses_an_unconfigured_build_dir(tmp_path):
    venv, env = _venv(tmp_path)
    src = _read_only_copy(tmp_path)
    _writable(src)
    empty = tmp_path / "empty"
    empty.mkdir()
    env["IRNUC_CMAKE_BUILD_DIR"] = str(empty)
    p = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation", str(src)],
                       env=env, capture_output=True, text=True)
    out = p.stdout + p.stderr
    assert p.returncode != 0
    assert f"IRNUC_CMAKE_BUILD_DIR={empty}: not a configured CMake build tree" in out, out[-3000:]
    assert not (tmp_path / "venv" / "lib" / "python3.11" / "site-packages" / "irnuc").exists()
