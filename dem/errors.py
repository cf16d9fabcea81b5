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


class DamagedFileError(InputError):
    """A file the framework wrote (snapshot, checkpoint) is truncated or damaged: its
    checksum or structure does not verify. Names the file and what is wrong with it."""


class OutputWriteError(DemError, OSError):
    """Writing an output file failed (disk full, read-only, I/O error): names the file and
    the errno. The run stops; what was written before is kept."""

    def __init__(self, path, error: OSError):
        self.path = str(path)
        self.cause = error
        super().__init__(error.errno, f"writing {self.path} failed: [Errno {error.errno}] "
                         f"{error.strerror or error}")

    def __str__(self) -> str:
        return self.args[1]
