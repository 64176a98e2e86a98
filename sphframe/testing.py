"""Checks plugin authors can call from their own tests.

``check_kernel(MyKernel)`` builds the kernel in 2D and 3D and checks, numerically, that

* W integrates to one over its support (Gauss-Legendre quadrature of 2 pi r W dr, 4 pi r^2 W dr),
* W vanishes at and beyond ``support * h``,
* ``grad_factor(r) * r`` equals dW/dr (central finite differences at points across the support),

and raises AssertionError saying which check failed, in which dimension, by how much.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["check_kernel"]


def _quadrature(f, a: float, b: float, panels: int = 256, order: int = 10) -> float:
    x, wts = np.polynomial.legendre.leggauss(order)
    edges = np.linspace(a, b, panels + 1)
    total = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        total += half * sum(wk * f(mid + half * xk) for xk, wk in zip(x, wts))
    return total


def check_kernel(kernel, dims=(2, 3), h: float = 0.37, rtol: float = 1e-6, samples: int = 97) -> dict:
    """Check a Kernel plugin (class or instance) as described in the module docstring.

    ``h`` (m) is an arbitrary smoothing length (not 1, so that a missing 1/h^dim shows), ``rtol``
    the tolerance of the integral and of the gradient (relative to max |dW/dr|).  Returns
    ``{dim: {"integral": ..., "gradient_error": ...}}``."""
    k = kernel() if isinstance(kernel, type) else kernel
    report = {}
    for dim in dims:
        w, grad_factor = k.build(dim, h)
        R = float(k.support) * h
        measure = (lambda r: 2.0 * math.pi * r) if dim == 2 else (lambda r: 4.0 * math.pi * r * r)
        integral = _quadrature(lambda r: measure(r) * w(r), 0.0, R)
        assert abs(integral - 1.0) < rtol, (
            f"{type(k).__name__}: W integrates to {integral:.12g} over its support in {dim}D, not 1: "
            f"check sigma({dim}) and the shape function")
        for r in (R, 1.000001 * R, 2.0 * R):
            assert w(r) == 0.0, f"{type(k).__name__}: W({r / h:g} h) = {w(r)!r} in {dim}D; the support is {k.support} h"
        eps = 1e-6 * h
        rs = np.linspace(0.02 * R, 0.98 * R, samples)
        fd = np.array([(w(r + eps) - w(r - eps)) / (2.0 * eps) for r in rs])
        analytic = np.array([grad_factor(r) * r for r in rs])
        scale = max(np.abs(fd).max(), 1e-300)
        err = float(np.abs(analytic - fd).max() / scale)
        worst = float(rs[np.argmax(np.abs(analytic - fd))] / h)
        assert err < max(rtol, 1e-5), (
            f"{type(k).__name__}: grad_factor(r) * r differs from dW/dr by {err:.3g} of max |dW/dr| in "
            f"{dim}D (worst at r = {worst:.3g} h): check df_dq (grad_factor must be (1/r) dW/dr)")
        report[dim] = {"integral": float(integral), "gradient_error": err}
    return report
