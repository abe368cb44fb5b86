"""pip install . : builds the covgame._covgame extension with CMake.

The extension links the covgame C++ library, so the build is the project's
own CMake build (target _covgame) for the running interpreter; the Python
files come from python/covgame. Offline on Debian 12: see the README,
"Use covgame from Python".
"""
import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name: str) -> None:
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext: Extension) -> None:
        build = pathlib.Path(self.build_temp).resolve() / "cmake"
        subprocess.check_call([
            "cmake", "-S", str(ROOT), "-B", str(build), "-G", "Ninja",
            "-DCMAKE_BUILD_TYPE=Release", f"-DPython_EXECUTABLE={sys.executable}",
            "-DCOVGAME_PYTHON=ON", "-DCOVGAME_BUILD_TESTS=OFF", "-DCOVGAME_BUILD_BENCHMARKS=OFF",
        ])
        subprocess.check_call(["cmake", "--build", str(build), "--target", "_covgame",
                               "-j", os.environ.get("JOBS", "2")])
        built = next((build / "python" / "covgame").glob("_covgame*.so"))
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


setup(
    name="covgame",
    version="0.1.0",
    description="The adversarial area-coverage game, exact: Python bindings of the covgame engine",
    packages=["covgame"],
    package_dir={"": "python"},
    package_data={"covgame": ["py.typed", "*.pyi"]},
    ext_modules=[CMakeExtension("covgame._covgame")],
    cmdclass={"build_ext": CMakeBuild},
    python_requires=">=3.9",
    install_requires=["numpy"],
)
