"""Particle state stored as a structure of arrays (one numpy array per field)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .validation import check_indices, check_positive, check_range, check_shape

#: Degree-of-freedom names, in the order of the fixity mask and of prescribed velocities.
DOF_NAMES = ("x", "y", "z", "rx", "ry", "rz")


def dof_mask(dofs) -> np.ndarray:
    """Boolean mask of 6 from a spec: ``"all"``, ``"translations"``, ``"rotations"``,
    a string of names such as ``"x y rz"`` or an iterable of names/indices."""
    if isinstance(dofs, str):
        key = dofs.strip().lower()
        if key == "all":
            return np.ones(6, bool)
        if key in ("translations", "translation", "pin"):
            return np.array([1, 1, 1, 0, 0, 0], bool)
        if key in ("rotations", "rotation"):
            return np.array([0, 0, 0, 1, 1, 1], bool)
        dofs = key.replace(",", " ").split()
    mask = np.zeros(6, bool)
    for d in dofs:
        if isinstance(d, str):
            if d not in DOF_NAMES:
                raise ValueError(f"dof {d!r} is not one of {DOF_NAMES}")
            mask[DOF_NAMES.index(d)] = True
        else:
            if not 0 <= int(d) < 6:
                raise ValueError(f"dof index {d} is outside the allowed range [0, 5]")
            mask[int(d)] = True
    return mask


@dataclass
class ParticleState:
    """Spheres: kinematics, mass properties and boundary conditions.

    Units: SI throughout (m, kg, s, rad). ``vel`` and ``omega`` hold the
    half-step (leapfrog) velocities; ``quat`` maps body to global frame
    as ``(w, x, y, z)``.
    """

    pos: np.ndarray  # (n, 3) m
    radius: np.ndarray  # (n,) m
    density: np.ndarray  # (n,) kg/m^3
    vel: np.ndarray = None  # (n, 3) m/s
    omega: np.ndarray = None  # (n, 3) rad/s
    quat: np.ndarray = None  # (n, 4)
    material: np.ndarray = None  # (n,) int, index into the simulation's materials
    fixed: np.ndarray = None  # (n, 6) bool, per-dof fixity (x y z rx ry rz)
    prescribed: np.ndarray = None  # (n, 6) velocity of fixed dofs (m/s, rad/s)
    mass: np.ndarray = field(init=False)
    inertia: np.ndarray = field(init=False)
    force: np.ndarray = field(init=False)  # (n, 3) N, accumulated each step
    torque: np.ndarray = field(init=False)  # (n, 3) N m
    pos0: np.ndarray = field(init=False)  # reference positions (displacement output)
    quat0: np.ndarray = field(init=False)  # reference orientations (rotation output)

    def __post_init__(self):
        # every array is copied: the state never aliases (and so never changes) its inputs
        self.pos = np.array(check_range("positions", check_shape("positions", self.pos,
                                                                 (-1, 3))), dtype=float)
        n = self.pos.shape[0]
        self.radius = np.array(check_positive("radius", _broadcast("radius", self.radius, (n,))),
                               dtype=float)
        self.density = np.array(check_positive("density",
                                               _broadcast("density", self.density, (n,))),
                                dtype=float)

        def arr(value, shape, default, dtype=float, name=""):
            if value is None:
                return np.full(shape, default, dtype=dtype)
            if dtype is float:
                value = check_range(name, _broadcast(name, value, shape))
            elif dtype is np.int64:
                value = check_indices(name, _broadcast(name, value, shape), 2**62)
            return np.array(_broadcast(name, np.asarray(value, dtype=dtype), shape))

        self.vel = arr(self.vel, (n, 3), 0.0, name="vel")
        self.omega = arr(self.omega, (n, 3), 0.0, name="omega")
        if self.quat is None:
            self.quat = np.zeros((n, 4))
            self.quat[:, 0] = 1.0
        else:
            self.quat = arr(self.quat, (n, 4), 0.0, name="quat")
            norm = np.linalg.norm(self.quat, axis=1)
            if np.any(norm == 0):
                raise InputError(f"quat of particle {int(np.argmin(norm))} is zero: give unit "
                                 "quaternions (w, x, y, z)")
            self.quat /= norm[:, None]
        self.material = arr(self.material, (n,), 0, np.int64, name="material")
        self.fixed = arr(self.fixed, (n, 6), False, bool, name="fixed")
        self.prescribed = arr(self.prescribed, (n, 6), 0.0, name="prescribed")
        self.update_mass()
        self.force = np.zeros((n, 3))
        self.torque = np.zeros((n, 3))
        self.pos0 = self.pos.copy()
        self.quat0 = self.quat.copy()

    @property
    def n(self) -> int:
        return self.pos.shape[0]

    def update_mass(self) -> None:
        """Solid-sphere mass ``4/3 pi r^3 rho`` (kg) and inertia ``2/5 m r^2`` (kg m^2)."""
        self.mass = 4.0 / 3.0 * np.pi * self.radius**3 * self.density
        self.inertia = 0.4 * self.mass * self.radius**2

    def fix(self, ids, dofs="all", velocity=None) -> None:
        """Fix the given dofs of particles ``ids``; optionally prescribe their velocity.

        ``velocity`` is a 6-vector (or broadcastable) in (m/s, rad/s) applied
        to the fixed dofs; the default holds them still.
        """
        ids = check_indices("ids", ids, self.n)
        mask = dof_mask(dofs)
        self.fixed[np.ix_(ids, np.flatnonzero(mask))] = True
        if velocity is not None:
            v = np.broadcast_to(np.asarray(velocity, float), (6,))
            for k in np.flatnonzero(mask):
                self.prescribed[ids, k] = v[k]
                if k < 3:
                    self.vel[ids, k] = v[k]
                else:
                    self.omega[ids, k - 3] = v[k]

    def free(self, ids, dofs="all") -> None:
        """Release dofs previously fixed."""
        ids = check_indices("ids", ids, self.n)
        mask = dof_mask(dofs)
        self.fixed[np.ix_(ids, np.flatnonzero(mask))] = False

    @property
    def displacement(self) -> np.ndarray:
        """Displacement from the reference positions (m), (n, 3)."""
        return self.pos - self.pos0

    @property
    def rotation(self) -> np.ndarray:
        """Rotation vectors (rad) of the particles from their reference orientation."""
        from .quaternion import quat_to_rotvec

        q, q0 = self.quat, self.quat0
        # q * conj(q0): the rotation since the reference, in the global frame
        w = q[:, 0] * q0[:, 0] + np.einsum("ij,ij->i", q[:, 1:], q0[:, 1:])
        v = (q0[:, :1] * q[:, 1:] - q[:, :1] * q0[:, 1:] - np.cross(q[:, 1:], q0[:, 1:]))
        return quat_to_rotvec(np.column_stack([w, v]))

    def set_reference(self) -> None:
        """Make the current configuration the reference for displacement and rotation."""
        self.pos0 = self.pos.copy()
        self.quat0 = self.quat.copy()

    def validate(self) -> None:
        """Check the state before a run: finite values, fixed particles have mass."""
        for name in ("pos", "vel", "omega", "quat", "radius", "density", "prescribed"):
            a = getattr(self, name)
            if not np.all(np.isfinite(a)):
                bad = np.argwhere(~np.isfinite(a))[0]
                raise InputError(f"{name} of particle {bad[0]} is not finite: {a[bad[0]]}")
        check_positive("mass", self.mass)


def _broadcast(name: str, value, shape: tuple) -> np.ndarray:
    """``value`` broadcast to ``shape``, or an error naming the parameter and both shapes."""
    try:
        return np.broadcast_to(value, shape)
    except ValueError:
        raise InputError(f"{name} must have shape {shape} (or broadcast to it); got "
                         f"{np.shape(value)}") from None


def deep_overlaps(pos: np.ndarray, radius: np.ndarray, fraction: float = 0.5,
                  exclude: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Pairs ``(i, j)`` (i < j) overlapping by more than ``fraction`` of the smaller radius
    (coincident particles included), leaving out the pairs keyed ``i * n + j`` in
    ``exclude`` (bonded pairs, pairs with a reference overlap); and the overlap over
    the smaller radius of each."""
    from scipy.spatial import cKDTree

    n = pos.shape[0]
    if n < 2:
        return np.zeros((0, 2), np.int64), np.zeros(0)
    pairs = cKDTree(pos).query_pairs(2.0 * float(np.max(radius)), output_type="ndarray")
    if pairs.size == 0:
        return np.zeros((0, 2), np.int64), np.zeros(0)
    i, j = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
    i, j = np.minimum(i, j), np.maximum(i, j)
    d = np.linalg.norm(pos[j] - pos[i], axis=1)
    ratio = (radius[i] + radius[j] - d) / np.minimum(radius[i], radius[j])
    deep = ratio > fraction
    if exclude is not None and exclude.size:
        deep &= ~np.isin(i * n + j, exclude)
    order = np.argsort(-ratio[deep], kind="stable")
    return np.column_stack([i[deep], j[deep]])[order], ratio[deep][order]
