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


class Status(enum.IntEnum):
    OK = 0
    UNREACHABLE = 1
    SINGULAR = 2
    NOT_CONVERGED = 3
    SLACK = 4
    INVALID_INPUT = 5
    OUT_OF_BOUNDS = 6
    INFEASIBLE = 7


__all__ = ["Status"]
