"""Per-pose status codes returned by batched calls (``result.status``, dtype uint8).

=====  ================  ==========================================================
code   name              meaning
=====  ================  ==========================================================
0      OK                computed normally
1      UNREACHABLE       pose / actuator vector cannot be reached; outputs NaN
2      SINGULAR          a needed matrix is singular or too ill-conditioned; NaN
3      NOT_CONVERGED     an iteration did not converge; outputs hold the last iterate
4      SLACK             a cable is slack or drooping (H <= 0 or V <= 0 at platform)
5      INVALID_INPUT     the input row holds NaN/inf; outputs NaN
6      OUT_OF_BOUNDS     a tension (or bounded quantity) lies outside its bounds
7      INFEASIBLE        no admissible solution exists (e.g. wrench needs f < 0)
=====  ================  ==========================================================

The numbers are fixed (the Rust core defines the same table in ``rust/status.rs``; a
test checks that both agree).
"""

from __future__ import annotations

import enum

from .errors import ConvergenceError, NonFiniteError, SingularityError, UnreachablePoseError


class Status(enum.IntEnum):
    """Per-pose status code of batched results, an ``int`` (the table of :mod:`parakin.status`).

    ``Status(result.status)`` names a code; compare with ``result.status == Status.OK``."""

    OK = 0
    UNREACHABLE = 1
    SINGULAR = 2
    NOT_CONVERGED = 3
    SLACK = 4
    INVALID_INPUT = 5
    OUT_OF_BOUNDS = 6
    INFEASIBLE = 7


#: Status codes that mean "no answer" and become an exception for a single-pose call.
_RAISES = {
    Status.UNREACHABLE: (UnreachablePoseError, "cannot be reached"),
    Status.SINGULAR: (SingularityError, "is singular"),
    Status.NOT_CONVERGED: (ConvergenceError, "did not converge"),
    Status.INVALID_INPUT: (NonFiniteError, "got a non-finite input"),
}


def raise_for_status(status, what: str, message=None, **details) -> None:
    """The one place a status code becomes an exception (single-pose calls; batched calls
    return the status array instead). OK, SLACK, OUT_OF_BOUNDS and INFEASIBLE are answers,
    not failures, and return quietly; UNREACHABLE → :class:`UnreachablePoseError`, SINGULAR
    → :class:`SingularityError`, NOT_CONVERGED → :class:`ConvergenceError`, INVALID_INPUT →
    :class:`NonFiniteError`, with ``message`` (default: ``"<what> <reason>"``; a mapping
    ``{Status: message}`` gives one message per code, the default for codes it lacks) and
    ``details`` as the exception's attributes (``what`` is always set)."""
    code = int(status)
    if code not in _RAISES:
        if code not in Status._value2member_map_:
            raise ValueError(f"{what}: unknown status code {code}")
        return
    cls, reason = _RAISES[code]
    if isinstance(message, dict):
        message = message.get(Status(code))
    details.setdefault("what", what)
    if cls is SingularityError:
        details.setdefault("rcond", 0.0)
    raise cls(message or f"{what} {reason}", status=Status(code), **details)


__all__ = ["Status", "raise_for_status"]
