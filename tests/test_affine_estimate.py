"""The affine (Voigt) estimate of a bond fabric against its closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from dem.lab.affine_estimate import affine_stiffness, axial_moduli


def _sphere(n: int) -> np.ndarray:
    """``n`` nearly uniform directions (a Fibonacci lattice on the sphere)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = np.pi * (1.0 + 5.0**0.5) * k
    r = np.sqrt(1.0 - z**2)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


@pytest.mark.parametrize("ratio", [0.0, 0.25, 1.0])
def test_isotropic_fabric_gives_the_closed_form(ratio):
    """nu = (k_ax - k_1) / (4 k_ax + k_1) and E = mu (3 lam + 2 mu) / (lam + mu), with
    lam = N L^2 (k_ax - k_1) / (15 V), mu = N L^2 (2 k_ax + 3 k_1) / (30 V); a central-force
    network (k_1 = 0) has Cauchy's 1/4."""
    n, L, V, kax = 20000, 4e-3, 2e-4, 3e6
    k1 = ratio * kax
    d = _sphere(n)
    pos = np.concatenate([np.zeros((n, 3)), L * d]) + np.array([0.1, -0.2, 0.3])
    i, j = np.arange(n), np.arange(n) + n
    C = affine_stiffness(pos, i, j, np.full(n, kax), np.full(n, k1), V)
    E, nu = axial_moduli(C)
    lam = n * L**2 * (kax - k1) / (15 * V)
    mu = n * L**2 * (2 * kax + 3 * k1) / (30 * V)
    assert nu == pytest.approx((kax - k1) / (4 * kax + k1), abs=2e-4)
    assert E == pytest.approx(mu * (3 * lam + 2 * mu) / (lam + mu), rel=1e-3)
    # orientation never changes a result: the same fabric turned about an oblique axis
    c, s = np.cos(0.7), np.sin(0.7)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, c, -s],
                                                               [0, s, c]])
    E2, nu2 = axial_moduli(affine_stiffness(pos @ R.T, i, j, np.full(n, kax),
                                            np.full(n, k1), V))
    assert nu2 == pytest.approx(nu, abs=5e-4) and E2 == pytest.approx(E, rel=2e-3)


def test_a_fabric_along_the_axis_is_stiffer_along_it():
    """Bonds leaning toward z stiffen E_zz over the isotropic fabric's."""
    n = 20000
    d = _sphere(n) * np.array([1.0, 1.0, 2.0])
    d /= np.linalg.norm(d, axis=1)[:, None]
    pos = np.concatenate([np.zeros((n, 3)), 4e-3 * d])
    i, j = np.arange(n), np.arange(n) + n
    k = np.full(n, 3e6)
    E_aniso, _ = axial_moduli(affine_stiffness(pos, i, j, k, 0.25 * k, 2e-4))
    pos_iso = np.concatenate([np.zeros((n, 3)), 4e-3 * _sphere(n)])
    E_iso, _ = axial_moduli(affine_stiffness(pos_iso, i, j, k, 0.25 * k, 2e-4))
    assert E_aniso > 1.1 * E_iso
