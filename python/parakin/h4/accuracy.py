"""Kinematic accuracy of H4 robots: worst-case bounds and Monte Carlo (Rust kernels in
``rust/accuracy.rs``; ``H4.accuracy_bound`` / ``accuracy_along`` / ``monte_carlo_accuracy``
call the functions here).

H4 (chapter §3): differentiating the closure ``|P_i + q_i z_i − B_i(X)|² = M_i²`` gives
``δX = J_x⁻¹ [diag(J_q) δq + diag(M) δM + blockdiag(A_iB_iᵀ) δP]`` (Eq. 34): actuator,
rod-length and rail-origin tolerances. Units are the robot's (chapter preset: as printed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import parakin._core as _core
import parakin._validate as V
from .._accuracy import (AccuracyAlong, MonteCarloAccuracy, _along, _anchor_tol, _check_choice, _mc_options,
                         _nonneg, _poses_times, _seed, _summarise)
from .._display import result_display
from ..errors import InputError
from ..status import Status, raise_for_status
from .kinematics import branch_signs as _branch


@result_display
@dataclass(frozen=True)
class H4AccuracyBound:
    """Worst-case H4 pose error ``[x, y, z, θ]`` (robot units, rad): ``worst`` = sum of
    ``actuator`` (``|δq| ≤ dq``), ``rod_length`` (``|δM| ≤ dM``) and ``rail_position`` (``|δP| ≤ dP``)
    parts; ``status``."""

    worst: np.ndarray
    actuator: np.ndarray
    rod_length: np.ndarray
    rail_position: np.ndarray
    status: np.ndarray | int


def _h4_tol(dq, dM, dP):
    return (_nonneg(dq, (4,), "dq"), _nonneg(dM, (4,), "dM"), _anchor_tol(dP, 4, "dP"))


def h4_accuracy_bound(robot, pose, dq=0.01, dM=0.01, dP=0.01, branch=1, *, threads=None):
    """Worst-case H4 pose error ``[x, y, z, θ]`` over error signs: actuator positions
    ``|δq_i| ≤ dq``, rod lengths ``|δM_i| ≤ dM``, rail-origin coordinates ``|δP_ic| ≤ dP`` (scalars,
    (4,) or (4, 3) for dP), through ``δX = J_x⁻¹[diag(J_q) δq + diag(M) δM + A_iB_iᵀ δP]``
    (Eq. 34). Robot units (chapter preset: as printed) and rad. One pose raises on an
    unreachable pose or singular J_x (and an overflowing bound, OUT_OF_BOUNDS in a batch,
    as :class:`InputError`); (N, 4) returns a status per pose."""
    P, single = V.poses(pose, 4)
    tq, tm, tp = _h4_tol(dq, dM, dP)
    w, a, r, p, st = _core.h4_accuracy_bound(robot._model, P, _branch(branch), tq, tm, tp, V.threads(threads))
    if single:
        s = int(st[0])
        if s == Status.UNREACHABLE:
            robot.ik_full(P[0], branch)  # raises with the chain named
        if s == Status.OUT_OF_BOUNDS:
            raise InputError("accuracy_bound: the worst-case bound for these tolerances (dq, dM, dP) is beyond the "
                             "floating-point range (the bound is linear in them)", what="dq/dM/dP")
        raise_for_status(s, "J_x", {Status.SINGULAR: f"J_x (Eq. 34) is singular at pose {P[0].tolist()}",
                                    Status.UNREACHABLE: f"pose {P[0].tolist()} is unreachable"})
        return H4AccuracyBound(w[0], a[0], r[0], p[0], s)
    return H4AccuracyBound(w, a, r, p, st)


def h4_accuracy_along(robot, trajectory, dq=0.01, dM=0.01, dP=0.01, branch=1, *, threads=None):
    """:func:`h4_accuracy_bound` over (N, 4) poses / a trajectory, with the component-wise
    maximum and its argmax."""
    poses, times = _poses_times(trajectory)
    P, _ = V.poses(np.atleast_2d(V.as_float_array(poses, "poses")), 4)
    b = h4_accuracy_bound(robot, P, dq, dM, dP, branch, threads=threads)
    return _along(b.worst, b.status, P, times,
                  {"actuator": b.actuator, "rod_length": b.rod_length, "rail_position": b.rail_position})


def h4_linear_rms(robot, pose, sq, sm, sp, branch=1):
    """Analytic RMS of the linear H4 error model for independent errors."""
    pose = np.asarray(pose, dtype=float)
    jq, jx = robot.jacobians(pose, branch)
    q = robot.ik(pose, branch)
    A = robot.rail_origins + q[:, None] * robot.rail_dirs
    AB = robot.ball_joints(pose) - A
    var = jq**2 * sq**2 + robot.rod_lengths**2 * sm**2 + np.sum(AB**2 * sp.reshape(4, 3) ** 2, 1)
    Ji = np.linalg.inv(jx)
    return np.sqrt(np.einsum("ki,i,ki->k", Ji, var, Ji))


def h4_monte_carlo_accuracy(robot, pose, n=5000, sigma_q=0.01 / 3, sigma_M=0.01 / 3, sigma_P=0.01 / 3, seed=0,
                            method="fk", requirement_rms=None, *, branch=1, distribution="normal",
                            percentiles=(50.0, 95.0, 99.0), tolerance_factor=3.0, return_draws=False, threads=None):
    """Monte Carlo H4 accuracy at one pose (4,): actuator readings ``q_i + δq_i``, rod
    lengths ``M_i + δM_i``, rail origins ``P_i + δP_i`` (std ``sigma_q``, ``sigma_M``,
    ``sigma_P``; scalars, (4,) or (4, 3) for P), drawn in Rust from ``seed``; the actual
    pose by Newton on the closure equations (Eq. 14) from the nominal pose (``"fk"``) or the
    linear model (``"linear"``). Samples ``[δx, δy, δz, δθ]``; the RMS position uses x, y, z.
    Draws (n, 20) are ``[δq, δM, δP (4×3)]``."""
    _check_choice(method, ("linear", "fk"), "method")
    _check_choice(distribution, ("normal", "uniform"), "distribution")
    percentiles, requirement_rms, tolerance_factor = _mc_options(percentiles, requirement_rms, tolerance_factor)
    n = V.integer(n, "n", 1, 10_000_000)
    pose = V.fixed(pose, (4,), "pose")
    sq, sm, sp = _h4_tol(sigma_q, sigma_M, sigma_P)
    samples, status, draws = _core.h4_monte_carlo(robot._model, pose, _branch(branch), n, sq, sm, sp, _seed(seed),
                                                  distribution, method, V.flag(return_draws, "return_draws"),
                                                  V.threads(threads))
    rms, rms_pos, pct, conv, meets, scale = _summarise(samples, status, [0, 1, 2], percentiles, requirement_rms, threads)
    lin = h4_linear_rms(robot, pose, sq, sm, sp, branch)
    f = V.real(tolerance_factor, "tolerance_factor", 0.0)
    bound = h4_accuracy_bound(robot, pose, f * sq, f * sm, (f * sp).reshape(4, 3), branch)
    return MonteCarloAccuracy(samples, status, rms, rms_pos, pct, conv, lin, bound, method, _seed(seed), requirement_rms,
                              meets, scale, draws if return_draws else None)


__all__ = ["H4AccuracyBound", "AccuracyAlong", "MonteCarloAccuracy", "h4_accuracy_bound", "h4_accuracy_along",
           "h4_linear_rms", "h4_monte_carlo_accuracy"]
