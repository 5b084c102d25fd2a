"""Exception hierarchy of parakin.

Scalar calls raise these; batched calls return a per-pose ``status`` array instead (see
:class:`parakin.Status`). Structured details are attributes (``field``, ``chain``,
``iterations``, ``residual``, ...), and the Rust core maps its one error enum onto these
classes in one place (``rust/python/error.rs``).
"""

from __future__ import annotations


class ParakinError(Exception):
    """Base class of every parakin error. Extra keyword details become attributes."""

    def __init__(self, message: str = "", **details):
        super().__init__(message)
        self.details = dict(details)
        for key, value in details.items():
            setattr(self, key, value)


class InputError(ParakinError, ValueError):
    """An argument is malformed (wrong dtype, shape, non-finite values, bad option)."""


class ShapeError(InputError):
    """An array has the wrong shape; ``expected`` and ``got`` say how."""


class NonFiniteError(InputError):
    """An input contains NaN or infinity (``name``, ``index``)."""


class ModelError(ParakinError, ValueError):
    """A robot model parameter is invalid; ``field`` names it."""


class RobotFileError(ModelError):
    """A robot file is malformed or incomplete; ``path``, ``key`` and ``expected`` say where."""


class UnreachablePoseError(ParakinError, ValueError):
    """A pose (or actuator vector) cannot be reached; ``chain`` is 1-based (0 if unknown)."""


class SingularityError(ParakinError, ArithmeticError):
    """A matrix needed by the computation is singular (``what``, ``rcond``)."""


class ConvergenceError(ParakinError, RuntimeError):
    """An iteration did not converge (``iterations``, ``residual``)."""


__all__ = [
    "ParakinError",
    "InputError",
    "ShapeError",
    "NonFiniteError",
    "ModelError",
    "RobotFileError",
    "UnreachablePoseError",
    "SingularityError",
    "ConvergenceError",
]
