"""The affine (Voigt) estimate of a bond fabric against its closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from dem.errors import InputError
from dem.lab.affine_estimate import affine_stiffness, axial_moduli

N, L, V, K_AX = 20000, 4e-3, 2e-4, 3e6


def _sphere(n: int) -> np.ndarray:
    """``n`` nearly uniform directions (a Fibonacci lattice on the sphere)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = np.pi * (1.0 + 5.0**0.5) * k
    r = np.sqrt(1.0 - z**2)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _fabric(directions: np.ndarray, k_1: float) -> np.ndarray:
    n = directions.shape[0]
    pos = np.concatenate([np.zeros((n, 3)), L * directions]) + np.array([0.1, -0.2, 0.3])
    return affine_stiffness(pos, np.arange(n), np.arange(n) + n, np.full(n, K_AX), k_1, V)


@pytest.mark.parametrize("ratio", [0.0, 0.25, 1.0])
def test_isotropic_fabric_gives_the_closed_form(ratio):
    """lam = N L^2 (k_ax - k_1) / (15 V), mu = N L^2 (2 k_ax + 3 k_1) / (30 V), so
    nu = (k_ax - k_1) / (4 k_ax + k_1); a central-force network (k_1 = 0) has Cauchy's 1/4.
    The shear entries hold mu with engineering strains (C44 = C66 = mu, C12 = lam)."""
    k1 = ratio * K_AX
    C = _fabric(_sphere(N), k1)
    lam = N * L**2 * (K_AX - k1) / (15 * V)
    mu = N * L**2 * (2 * K_AX + 3 * k1) / (30 * V)
    assert C[0, 1] == pytest.approx(lam, rel=1e-3, abs=1e-3 * mu)
    for a in (3, 4, 5):
        assert C[a, a] == pytest.approx(mu, rel=1e-3)
    assert C[0, 0] == pytest.approx(lam + 2 * mu, rel=1e-3)
    E, nu = axial_moduli(C)
    assert nu == pytest.approx((K_AX - k1) / (4 * K_AX + k1), abs=2e-4)
    assert E == pytest.approx(mu * (3 * lam + 2 * mu) / (lam + mu), rel=1e-3)


def test_orientation_never_changes_the_result():
    """A fabric leaning toward z, turned so that its axis lies along x: its stiffness
    along x is what it had along z, and it is stiffer along its axis than across."""
    d = _sphere(N) * np.array([1.0, 1.0, 2.0])
    d /= np.linalg.norm(d, axis=1)[:, None]
    S = np.linalg.inv(_fabric(d, 0.25 * K_AX))
    turn = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # z -> x
    S_turned = np.linalg.inv(_fabric(d @ turn.T, 0.25 * K_AX))
    assert S_turned[0, 0] == pytest.approx(S[2, 2], rel=1e-9)
    assert S_turned[2, 2] == pytest.approx(S[0, 0], rel=1e-9)
    assert S_turned[0, 1] == pytest.approx(S[2, 1], rel=1e-9)
    assert S[2, 2] < 0.8 * S[0, 0]  # E_zz above E_xx by more than a quarter
    E, nu = axial_moduli(np.linalg.inv(S))
    assert E == pytest.approx(1 / S[2, 2]) and nu == pytest.approx(-S[0, 2] / S[2, 2])


def test_bad_bonds_are_refused():
    pos = np.zeros((2, 3))
    with pytest.raises(InputError, match="distinct"):
        affine_stiffness(pos, [0], [1], 1.0, 1.0, 1.0)
    with pytest.raises(InputError, match="volume"):
        affine_stiffness(np.eye(3)[:2], [0], [1], 1.0, 1.0, 0.0)
