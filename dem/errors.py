"""Exceptions raised by the framework, each with a message a user can act on."""

from __future__ import annotations


class DemError(Exception):
    """Base class of every error the framework raises on purpose."""


class InputError(DemError, ValueError):
    """A parameter is outside its allowed range; raised before any time step runs."""


class InstabilityError(DemError, RuntimeError):
    """The run blew up (NaN, Inf or runaway speed); carries the step and the particles."""

    def __init__(self, message: str, step: int = -1, particles=()):
        super().__init__(message)
        self.step = step
        self.particles = tuple(int(p) for p in particles)


class NotStaticError(DemError, RuntimeError):
    """``run_until_static`` hit its step cap before the speed tolerance was met."""


class SingularStructureError(DemError, RuntimeError):
    """The static solver met a mechanism: some degrees of freedom have no stiffness."""
