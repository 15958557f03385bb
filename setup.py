# SPDX-License-Identifier: Apache-2.0
"""Builds the extension irnuc._irnuc with the project's CMake for `pip install .` (pyproject.toml).

setuptools has no CMake support of its own: build_ext configures the repository with the
interpreter pip runs under, builds the _irnuc target and copies the module into the wheel.
"""
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        reuse = os.environ.get("IRNUC_CMAKE_BUILD_DIR")
        build = Path(reuse).resolve() if reuse else Path(self.build_temp).resolve() / "cmake"
        if not reuse:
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
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build), "--target", "_irnuc", "-j", jobs],
                       check=True)
        built = sorted((build / "python" / "irnuc").glob("_irnuc*.so"))
        if not built:
            raise RuntimeError(f"CMake built no irnuc/_irnuc*.so under {build}")
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built[-1], dest)


# Not setuptools' default ./build, which is the CMake build tree of scripts/build.sh.
setup(ext_modules=[CMakeExtension("irnuc._irnuc")], cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": "build-pip"}, "egg_info": {"egg_base": "build-pip"}})
