"""Every installed kernel integrates to one and its gradient is the derivative of W, in 2D and 3D."""
import numpy as np
import pytest

from sphframe.registry import get_registry

KERNELS = get_registry().names("kernel")


def _lattice_sum(w, h, dim, spacing):
    """sum_i W(|x0 - x_i|) dV over a lattice offset from x0 (a quadrature of the integral)."""
    n = int(np.ceil(2.2 * h / spacing))
    ax = (np.arange(-n, n + 1) + 0.37) * spacing  # off-centre so the sum is not symmetric by luck
    grids = np.meshgrid(*([ax] * dim), indexing="ij")
    r = np.sqrt(sum(g**2 for g in grids)).ravel()
    return sum(w(float(x)) for x in r if x < 2.0 * h) * spacing**dim


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", KERNELS)
def test_kernel_integrates_to_one(name, dim):
    kernel = get_registry().get("kernel", name)()
    h = 0.1
    w, _ = kernel.build(dim, h)
    total = _lattice_sum(w, h, dim, h / (12 if dim == 2 else 7))
    assert total == pytest.approx(1.0, abs=2e-3)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", KERNELS)
def test_gradient_matches_finite_difference(name, dim):
    kernel = get_registry().get("kernel", name)()
    h = 0.05
    w, gradf = kernel.build(dim, h)
    for r in np.linspace(0.03, 1.97, 40) * h:
        dwdr = gradf(r) * r  # |grad W| with sign: dW/dr
        eps = 1e-6 * h
        fd = (w(r + eps) - w(r - eps)) / (2 * eps)
        assert dwdr == pytest.approx(fd, rel=1e-5, abs=1e-8 * abs(w(0.0)) / h)
    assert w(2.0 * h) == 0.0 and w(2.5 * h) == 0.0
    assert gradf(2.0 * h) == 0.0


def test_quadratic_matches_the_paper_formula():
    """W = 3/(2 pi h^2) (q^2/4 - q + 1) in 2D (Johnson 1996, PHYSICS.md 1)."""
    kernel = get_registry().get("kernel", "quadratic")()
    h = 0.2
    w, _ = kernel.build(2, h)
    for q in (0.0, 0.5, 1.3, 1.99):
        assert w(q * h) == pytest.approx(3 / (2 * np.pi * h * h) * (q * q / 4 - q + 1))
