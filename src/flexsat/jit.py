"""How the hot kernels are compiled: Numba, cached on disk, with fused multiply-adds (one
rounding instead of two, about twice as fast in the element loops) and NumPy's error model (a
division by zero gives inf or nan, which the Newton solve reports as a non-finite residual,
instead of a check before every division)."""

from numba import njit

kernel = njit(cache=True, fastmath={"contract"}, error_model="numpy")
