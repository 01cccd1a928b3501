"""Build script for the one compiled part: ``se2sim.lie._native`` (the single-pose SE3
compose and SO3 log; see its source). Everything else is in pyproject.toml. The extension is
optional: without a C compiler the install goes on and those run their Python formulas (the
same bits, 2.5-4x slower; ``se2sim.lie.se3.NATIVE`` / ``so3.NATIVE`` say which is in use)."""

import sys

from setuptools import Extension, setup

# No fused multiply-add: each product is rounded, as in CPython's own float arithmetic.
FLAGS = [] if sys.platform == "win32" else ["-ffp-contract=off", "-O2"]

setup(ext_modules=[Extension("se2sim.lie._native", ["se2sim/lie/_native.c"],
                             extra_compile_args=FLAGS, optional=True)])
