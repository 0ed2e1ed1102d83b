"""Numba options for every kernel, in one place.

``fastmath`` stays off so that results are bit-reproducible and equal the pure-Python
reference; ``error_model="numpy"`` makes x/0 give inf or nan instead of raising, as plain
IEEE float64 does; ``cache=True`` keeps compiled kernels between runs (and CI jobs).
"""

JIT_OPTIONS = {"cache": True, "fastmath": False, "error_model": "numpy", "nogil": True}
