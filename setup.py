"""Builds the compiled module synergy._synergy with the project's CMake build (pyproject.toml).

setuptools drives CMake as pybind11's CMake example does: `build_ext` configures the tree with
only what the module needs (no tests, benchmarks, MPI or viewer), builds the target `_synergy`
through ccache (cmake/SynergyCcache.cmake), and copies the module beside the pure-Python files
of python/synergy. The CMake build folder is build-pip/cmake (setuptools' own build base is
build-pip, never the developers' build/), kept between installs, so a rebuild is incremental;
SYNERGY_PIP_CMAKE_ARGS adds configure arguments (e.g. "-DSYNERGY_CCACHE=OFF")."""
from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def project_version() -> str:
    """The version in the top-level CMakeLists.txt's project(), the one the module reports."""
    text = (ROOT / "CMakeLists.txt").read_text(encoding="utf-8")
    m = re.search(r"project\(\s*synergy\s+VERSION\s+([0-9][0-9.]*)", text)
    if not m:
        raise RuntimeError(f"{ROOT / 'CMakeLists.txt'}: no 'project(synergy VERSION x.y.z' found")
    return m.group(1)


class CMakeExtension(Extension):
    def __init__(self, name: str, target: str) -> None:
        super().__init__(name, sources=[])
        self.target = target


class CMakeBuild(build_ext):
    def build_extension(self, ext: Extension) -> None:
        assert isinstance(ext, CMakeExtension)
        cmake = shutil.which("cmake")
        if cmake is None:
            raise RuntimeError("cmake not found on PATH (Debian: cmake; scripts/setup-debian.sh)")
        try:
            import pybind11
            pybind11_dir = pybind11.get_cmake_dir()
        except ImportError as e:
            raise RuntimeError("the pybind11 Python package is needed (Debian: python3-pybind11)") from e
        build_dir = ROOT / "build-pip" / "cmake"
        build_dir.mkdir(parents=True, exist_ok=True)
        config = "Debug" if self.debug else "Release"
        args = [
            f"-DCMAKE_BUILD_TYPE={config}",
            f"-DPython3_EXECUTABLE={sys.executable}",
            f"-Dpybind11_DIR={pybind11_dir}",
            "-DSYNERGY_BUILD_PYTHON=ON",
            "-DSYNERGY_BUILD_TESTS=OFF",
            "-DSYNERGY_BUILD_BENCHMARKS=OFF",
            "-DSYNERGY_MPI=OFF",
            "-DSYNERGY_VIEWER=OFF",
            "-DSYNERGY_FUZZ=OFF",
            *shlex.split(os.environ.get("SYNERGY_PIP_CMAKE_ARGS", "")),
        ]
        subprocess.run([cmake, "-S", str(ROOT), "-B", str(build_dir), *args], check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(os.cpu_count() or 1)
        subprocess.run([cmake, "--build", str(build_dir), "--target", ext.target, "-j", jobs], check=True)
        built = sorted((build_dir / "python" / "synergy").glob("_synergy*.so"))
        if len(built) != 1:
            raise RuntimeError(f"{build_dir / 'python' / 'synergy'}: expected one _synergy*.so, found {built}")
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], dest)


# egg_info writes its metadata under build-pip, which must exist first.
(ROOT / "build-pip").mkdir(exist_ok=True)
setup(
    version=project_version(),
    ext_modules=[CMakeExtension("synergy._synergy", target="_synergy")],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": "build-pip"}, "egg_info": {"egg_base": "build-pip"}},
    zip_safe=False,
)
