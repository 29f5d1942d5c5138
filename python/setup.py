"""Builds softgrasp._softgrasp with the repository's own CMake (see pyproject.toml)."""

import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

REPO = pathlib.Path(__file__).resolve().parent.parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = os.environ.get("SOFTGRASP_CMAKE_BUILD_DIR")
        if build_dir:
            build_dir = pathlib.Path(build_dir).resolve()
        else:
            build_dir = pathlib.Path(self.build_temp).resolve() / "cmake"
            subprocess.check_call(["cmake", "-S", str(REPO), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
                                   "-DSOFTGRASP_FIRMWARE=OFF", "-DPython_EXECUTABLE=" + sys.executable])
        jobs = str(os.cpu_count() or 2)
        subprocess.check_call(["cmake", "--build", str(build_dir), "--target", "_softgrasp", "-j", jobs])
        built = sorted((build_dir / "python" / "softgrasp").glob("_softgrasp*.so"))
        if not built:
            raise RuntimeError("softgrasp: CMake built no _softgrasp module in %s (is pybind11-dev installed?)" % build_dir)
        dest = pathlib.Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[-1], dest)


setup(ext_modules=[Extension("softgrasp._softgrasp", sources=[])], cmdclass={"build_ext": CMakeBuild})
