"""Compiled kernels: SI floats and arrays in, plain functions, no classes or I/O.

Nothing here imports from the rest of :mod:`pogo`; a test holds that line.
"""

from pogo.core.adaptive import run_adaptive
from pogo.core.batch import run_batch
from pogo.core.hybrid import point_is_valid, run_fixed_step

__all__ = ["point_is_valid", "run_adaptive", "run_batch", "run_fixed_step"]
