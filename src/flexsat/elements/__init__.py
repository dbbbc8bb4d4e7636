"""Finite elements: each module declares its nodes and quadrature and holds its kernels."""
