# SPDX-License-Identifier: Apache-2.0
"""Builds the extension irnuc._irnuc with the project's CMake for `pip install .` (pyproject.toml).

setuptools has no CMake support of its own: build_ext builds the _irnuc target and copies the
module into the wheel. Nothing is written into the source tree (a read-only checkout installs):
setuptools' build and egg-info directories and a fresh CMake tree live in a temporary directory.

Which CMake tree builds the module, first match:
  1. IRNUC_CMAKE_BUILD_DIR, a tree configured by the user (scripts/build.sh's build/, say);
  2. the repository's own build/, when it was configured for the interpreter pip runs under;
  3. a fresh tree in the temporary directory (a full compile of the library).
CMake's output goes to pip's log: `pip install -v` shows it as it runs.
"""
import atexit
import os
import re
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent

# setuptools' build/ and egg-info/ would land in the source tree (and ./build is the CMake tree
# of scripts/build.sh); pip reads the metadata and the wheel from its own directories.
SCRATCH = Path(tempfile.mkdtemp(prefix="irnuc-pip-"))
atexit.register(shutil.rmtree, SCRATCH, ignore_errors=True)


def say(msg):
    print(f"irnuc setup.py: {msg}", file=sys.stderr, flush=True)


def cache_entry(build, name):
    try:
        text = (build / "CMakeCache.txt").read_text(errors="replace")
    except OSError:
        return None
    m = re.search(rf"^{re.escape(name)}:[A-Z]+=(.*)$", text, re.M)
    return m.group(1) if m else None


def same_interpreter(build):
    """Whether the CMake tree at build compiles the extension for this interpreter."""
    exe = cache_entry(build, "Python3_EXECUTABLE") or cache_entry(build, "_Python3_EXECUTABLE")
    if not exe:
        return False, "no Python3_EXECUTABLE in its CMakeCache.txt"
    if os.path.realpath(exe) != os.path.realpath(sys.executable):
        return False, (f"it is configured for {exe} ({os.path.realpath(exe)}), pip runs "
                       f"{sys.executable} ({os.path.realpath(sys.executable)})")
    return True, ""


def pick_build_tree():
    given = os.environ.get("IRNUC_CMAKE_BUILD_DIR")
    if given:
        build = Path(given).resolve()
        if not (build / "CMakeCache.txt").is_file():
            raise RuntimeError(f"IRNUC_CMAKE_BUILD_DIR={given}: not a configured CMake build tree "
                               "(no CMakeCache.txt); configure it first (scripts/build.sh "
                               "configures ./build) or unset it for a fresh build")
        ok, why = same_interpreter(build)
        if not ok:
            raise RuntimeError(f"IRNUC_CMAKE_BUILD_DIR={given} cannot build the module for this "
                               f"interpreter: {why}")
        return build, "IRNUC_CMAKE_BUILD_DIR"
    own = ROOT / "build"
    if (own / "CMakeCache.txt").is_file():
        ok, why = same_interpreter(own)
        if ok:
            return own.resolve(), "the repository's build/ (IRNUC_CMAKE_BUILD_DIR chooses another tree)"
        say(f"not reusing {own}: {why}")
    return None, None


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build, why = pick_build_tree()
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        start = time.monotonic()
        if build is not None:
            say(f"reusing the CMake tree {build} ({why}); building its target _irnuc")
        else:
            build = SCRATCH / "cmake"
            say(f"compiling the library and the extension in a fresh CMake tree {build} with "
                f"{jobs} jobs: several minutes (see README, Python); `pip install -v` shows "
                "CMake's progress, IRNUC_CMAKE_BUILD_DIR reuses a built tree")
            args = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                    f"-DPython3_EXECUTABLE={sys.executable}", "-DIRNUC_BUILD_TESTS=OFF",
                    "-DIRNUC_BUILD_TOOLS=OFF", "-DIRNUC_BUILD_BENCH=OFF",
                    "-DIRNUC_WITH_GSTREAMER=OFF"]
            if shutil.which("ninja"):
                args += ["-G", "Ninja"]
            if shutil.which("ccache"):
                args.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
            args += shlex.split(os.environ.get("IRNUC_CMAKE_ARGS", ""))
            subprocess.run(args, check=True)
        subprocess.run(["cmake", "--build", str(build), "--target", "_irnuc", "-j", jobs],
                       check=True)
        suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
        built = build / "python" / "irnuc" / f"_irnuc{suffix}"
        if not built.is_file():
            found = sorted(p.name for p in (build / "python" / "irnuc").glob("_irnuc*"))
            raise RuntimeError(f"CMake built no {built.name} under {built.parent} "
                               f"(found: {', '.join(found) or 'nothing'})")
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built, dest)
        say(f"built {built.name} in {time.monotonic() - start:.0f} s")


setup(ext_modules=[CMakeExtension("irnuc._irnuc")], cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": str(SCRATCH / "build")},
               "egg_info": {"egg_base": str(SCRATCH)}})
