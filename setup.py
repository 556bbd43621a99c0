"""The optional compiled core, ``fpm_drake.fpm._core`` (src/fpm_core/README.md).

Everything else about the package is in pyproject.toml. The extension is
``optional``: where no C++ compiler works, setuptools skips it, the install
succeeds and fpm_drake runs on its numpy reference (fpm_drake.fpm.backend says
so). The flags keep the kernels' arithmetic that of numpy: no fused
multiply-add, no fast-math.
"""

from glob import glob

from setuptools import setup

try:
    from pybind11.setup_helpers import ParallelCompile, Pybind11Extension
except ImportError:  # a build without its build requirements: numpy only
    extensions = []
else:
    # The sources compile in parallel, one job per core (NPY_NUM_BUILD_JOBS sets it).
    ParallelCompile("NPY_NUM_BUILD_JOBS").install()
    extensions = [Pybind11Extension(
        "fpm_drake.fpm._core",
        sorted(glob("src/fpm_core/*.cpp")),
        depends=sorted(glob("src/fpm_core/*.hpp")),
        cxx_std=17,
        extra_compile_args=["-O3", "-ffp-contract=off", "-fno-fast-math", "-fno-math-errno"],
        optional=True,
    )]

setup(ext_modules=extensions)
