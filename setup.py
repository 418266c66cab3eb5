"""Build of limbsim's one C extension; everything else is in pyproject.toml.

``limbsim._finite`` is the hot-path argument check of Robot's calls
(src/limbsim/_finite.c). It is optional: without a C compiler the install
still succeeds and limbsim._checks uses its Python version (about 0.4 µs a
check instead of 0.05 µs; benchmarks/RESULTS.md).
"""

import numpy
from setuptools import Extension, setup

setup(ext_modules=[
    Extension("limbsim._finite", ["src/limbsim/_finite.c"], include_dirs=[numpy.get_include()], optional=True),
])
