"""Build the C core; all metadata lives in setup.cfg."""
import glob

import numpy
from setuptools import Extension, setup

core = Extension(
    "monoslip._core",
    sources=sorted(glob.glob("csrc/*.c")),
    depends=sorted(glob.glob("csrc/*.h")),
    include_dirs=["csrc", numpy.get_include()],
    extra_compile_args=["-std=c11", "-O2", "-Wall", "-Wextra", "-Werror", "-ffp-contract=off"],
)

setup(ext_modules=[core])
