"""Kinematic accuracy of cable robots: worst-case bounds (Su et al. 2001, Eqs. 47-53),
Monte Carlo, and the pose error that sagging cables cause. The numeric kernels are Rust
(``rust/accuracy.rs``); ``CableRobot.accuracy_bound`` / ``accuracy_along`` /
``monte_carlo_accuracy`` / ``sag_effect`` call the functions here.

Error model (derivation: ``docs/derivations/accuracy_control.md`` §2)
---------------------------------------------------------------------
The commanded cable lengths are the straight-line IK of the nominal geometry at the
nominal pose. Each real cable is longer by ``δl_i`` (``|δl_i| ≤ dl``; Su's Eq. 47 "generalised
length error", 10 cm), each anchor coordinate is off by ``δp_j`` (``|δp_j| ≤ dp``; Eq. 48,
1 cm; platform anchors in the platform frame, base anchors in the world frame). To first
order ``δx = J_l⁻¹ δl + J_p δp`` (Eqs. 49-51) with ``J_l`` the Jacobian (Eq. 50, rows
``[u_iᵀ, ((R b_i) × u_i)ᵀ]``) and ``J_p = −J_l⁻¹ D`` (Eq. 51). The pose error
``δx = [δx, δy, δz, φx, φy, φz]`` is in metres and radians; the orientation part is a small
rotation vector about the world axes (``R_actual = exp([φ]×) R``), *not* differences of
ZYX angles. ``.worst`` is the worst case over error signs, component by component
(``E_k = Σ_i |J_l⁻¹|_ki dl + Σ_j |J_p|_kj dp``); each component has its own worst sign
pattern, so the six numbers are not attained together (never take their norm).

At Su's tolerances the linear bound is optimistic by up to 26 % (rotations of 0.2 rad are
not small): use ``monte_carlo_accuracy(..., method="fk")`` when tolerances are large.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import parakin._core as _core
import parakin._validate as V
from .._accuracy import (AccuracyAlong, MonteCarloAccuracy, _along, _anchor_tol, _check_choice, _mc_options,
                         _nonneg, _poses_times, _seed, _summary_result)
from .._display import result_display
from ..errors import InputError
from ..geometry import pose_error, rotation_zyx
from ..status import Status, raise_for_status
from . import stiffness as _stiff

#: Su et al. Eq. (53) as printed: [x, y, z (cm), three orientation errors (rad)].
SU2001_EMAX_PRINTED = np.array([5.94, 12.79, 42.33, 0.1164, 0.0674, 0.0047])
#: The same in SI (m, rad).
SU2001_EMAX_SI = SU2001_EMAX_PRINTED * np.array([0.01, 0.01, 0.01, 1.0, 1.0, 1.0])


@result_display
@dataclass(frozen=True)
class AccuracyBound:
    """Worst-case pose error bound (Su Eqs. 49-51).

    ``worst`` (6,) or (N, 6): ``from_lengths + from_anchors`` [m, m, m, rad, rad, rad];
    ``from_lengths`` the ``|J_l⁻¹| dl`` part; ``from_anchors`` the ``|J_p| dp`` part;
    ``status`` (int or (N,) uint8; non-OK rows are NaN); ``dl``, ``dp`` the tolerances used.
    """

    worst: np.ndarray
    from_lengths: np.ndarray
    from_anchors: np.ndarray
    status: np.ndarray | int
    dl: np.ndarray
    dp: np.ndarray


@result_display
@dataclass(frozen=True)
class SagEffect:
    """Effect of using straight cables where the cables sag (Su Eq. 13).

    ``delta_l`` (N, m): catenary arc length minus chord (m) from the sag model;
    ``pose_error_linear`` (N, 6): ``−J_l⁻¹ δl``, the pose error when the straight-line
    lengths are paid out and the cables sag (chords shorter by δl), first order;
    ``pose_error_fk`` (N, 6): the same by exact straight-line FK of chords ``l − δl``;
    ``bound`` (N, 6): worst-case bound with ``dl = max_i |δl_i|`` per pose (what Su's
    Eq. 49 would predict with that dl); ``status`` (N,) of the sag model (SLACK where a
    cable droops or is slack); ``model`` the sag model's name.
    """

    poses: np.ndarray
    delta_l: np.ndarray
    pose_error_linear: np.ndarray
    pose_error_fk: np.ndarray
    bound: np.ndarray
    status: np.ndarray
    model: str


def cable_accuracy_bound(robot, pose, dl=0.10, dp=0.01, *, dp_platform=None, dp_base=None, cables="straight",
                         unstretched=None, threads=None):
    """Worst-case pose error over error signs, Su et al. Eq. (49) with Eqs. (50)-(51).

    ``dl``: cable-length tolerance [m], scalar or (m,) (Eq. 47: 0.10); ``dp``: anchor
    coordinate tolerance [m], scalar, (m,) or (m, 3) (Eq. 48: 0.01), used for both ends
    unless ``dp_platform`` (platform frame) / ``dp_base`` (world) override it. One pose (6,)
    → (6,) arrays (a singular Jacobian raises :class:`SingularityError`); (N, 6) → (N, 6)
    with a per-pose status (SINGULAR / INVALID_INPUT rows are NaN; OUT_OF_BOUNDS where the
    bound overflows the float range, which one pose raises as :class:`InputError`).

    ``cables="catenary"`` / ``"elastic"``: the sag-aware bound. ``dl`` then bounds the
    errors of the *unstretched* (paid-out) lengths and the pose error is that of the
    platform equilibrium, through the sag-aware sensitivity ``∂[p; φ]/∂(L0, anchors)`` of
    :func:`parakin.cable.stiffness.sensitivity` instead of ``J_l⁻¹``, ``J_p``
    (``unstretched=None``: the lengths holding the platform at the pose, six cables). The
    default ``"straight"`` is Su's bound, unchanged.
    """
    V.choice(cables, "cables", ("straight", "catenary", "elastic"))
    if cables != "straight":
        return _sag_bound(robot, pose, dl, dp, dp_platform, dp_base, cables, unstretched, threads)
    P, single = V.poses(pose, 6)
    m = robot.n_cables
    dlv = _nonneg(dl, (m,), "dl")
    _anchor_tol(dp, m, "dp")  # validated even when both ends override it
    dpp = _anchor_tol(dp if dp_platform is None else dp_platform, m, "dp_platform")
    dpb = _anchor_tol(dp if dp_base is None else dp_base, m, "dp_base")
    return _straight_bound(robot, P, single, dlv, dpp, dpb, V.as_float_array(dp, "dp"), V.threads(threads))


def _straight_bound(robot, P, single, dlv, dpp, dpb, dp, threads):
    """Su's bound from validated tolerances: ``dlv`` (m,), ``dpp``/``dpb`` (3m,); ``dp``
    the tolerance recorded in the result."""
    w, fl, fa, st = _core.cable_accuracy_bound(robot._model, P, dlv, dpp, dpb, threads)
    if single:
        return _bound_result(P, w[0], fl[0], fa[0], int(st[0]), dlv, dp)
    return AccuracyBound(w, fl, fa, st, dlv, dp)


def _bound_result(P, w, fl, fa, s, dlv, dp):
    """The :class:`AccuracyBound` of one pose ``P`` (1, 6) from the kernel's (6,) rows and
    status ``s`` (OUT_OF_BOUNDS and SINGULAR raise)."""
    if s == Status.OUT_OF_BOUNDS:
        raise InputError("accuracy_bound: the worst-case bound for these tolerances (dl, dp) is beyond the "
                         "floating-point range (the bound is linear in them)", what="dl/dp")
    raise_for_status(s, "J_l", {Status.SINGULAR: f"the Jacobian J_l (Su Eq. 50) is singular at pose "
                                                 f"{P[0].tolist()}"})
    return AccuracyBound(w, fl, fa, s, dlv, dp)


def _sag_bound(robot, pose, dl, dp, dp_platform, dp_base, cables, unstretched, threads):
    P, single = V.poses(pose, 6)
    m = robot.n_cables
    dlv = _nonneg(dl, (m,), "dl")
    _anchor_tol(dp, m, "dp")
    dpp = _anchor_tol(dp if dp_platform is None else dp_platform, m, "dp_platform")
    dpb = _anchor_tol(dp if dp_base is None else dp_base, m, "dp_base")
    s = _stiff.sensitivity(robot, P, cables, unstretched=unstretched, full=True, threads=threads)
    st = np.asarray(s.status, dtype=np.uint8).copy()
    with np.errstate(over="ignore", invalid="ignore"):
        fl = np.abs(s.twist) @ dlv
        fa = np.abs(s.anchors) @ np.concatenate([dpp, dpb])
        w = fl + fa
    ok = np.isin(st, (Status.OK, Status.SLACK))
    st[ok & ~np.isfinite(w).all(axis=1)] = Status.OUT_OF_BOUNDS
    bad = ~np.isin(st, (Status.OK, Status.SLACK))
    for a in (w, fl, fa):
        a[bad] = np.nan
    if single:
        s0 = int(st[0])
        if s0 == Status.OUT_OF_BOUNDS:
            raise InputError("accuracy_bound: the worst-case bound for these tolerances (dl, dp) is beyond the "
                             "floating-point range (the bound is linear in them)", what="dl/dp")
        raise_for_status(s0, "sag-aware sensitivity", {Status.SINGULAR: f"the equilibrium stiffness is singular at "
                                                                        f"pose {P[0].tolist()}"})
        return AccuracyBound(w[0], fl[0], fa[0], s0, dlv, V.as_float_array(dp, "dp"))
    return AccuracyBound(w, fl, fa, st, dlv, V.as_float_array(dp, "dp"))


def cable_accuracy_along(robot, trajectory, dl=0.10, dp=0.01, *, threads=None, **kw):
    """Bound along a trajectory (a :class:`parakin.Trajectory`, anything with ``.poses``
    and ``.times``, or an (N, 6) pose array / grid) and its component-wise maximum
    ``emax`` with ``argmax`` (and ``argmax_time``): Su's E_max (Eq. 53) when evaluated
    over the tracking workspace."""
    poses, times = _poses_times(trajectory)
    P, _ = V.poses(np.atleast_2d(V.as_float_array(poses, "poses")), 6)
    b = cable_accuracy_bound(robot, P, dl, dp, threads=threads, **kw)
    return _along(b.worst, b.status, P, times, {"from_lengths": b.from_lengths, "from_anchors": b.from_anchors})


def cable_linear_rms(robot, pose, sigma_l, sigma_platform, sigma_base):
    """Analytic RMS (k,) of the linear error model for independent zero-mean errors:
    ``Cov = J_l⁻¹ diag(σ_l,i² + Σ_c (Rᵀu_i)_c² σ_b,ic² + Σ_c u_ic² σ_a,ic²) J_l⁻ᵀ``."""
    pose = np.asarray(pose, dtype=float)
    J = robot.jacobian(pose)
    units = J[:, :3]  # the rows of J_l are [u_iᵀ, ((R b_i) × u_i)ᵀ] (Su Eq. 50)
    R = rotation_zyx(*pose[3:])
    uR = units @ R
    var = (sigma_l**2 + np.sum(uR**2 * sigma_platform.reshape(-1, 3) ** 2, 1)
           + np.sum(units**2 * sigma_base.reshape(-1, 3) ** 2, 1))
    Ji = np.linalg.inv(J) if J.shape[0] == 6 else np.linalg.pinv(J)
    return np.sqrt(np.einsum("ki,i,ki->k", Ji, var, Ji))


def cable_monte_carlo_accuracy(robot, pose, n=10000, sigma_l=0.10 / 3, sigma_p=0.01 / 3, seed=0, method="linear",
                               requirement_rms=None, *, distribution="normal", sigma_platform=None, sigma_base=None,
                               percentiles=(50.0, 95.0, 99.0), tolerance_factor=3.0, return_draws=False,
                               threads=None):
    """Monte Carlo accuracy of a cable robot at one pose (6,).

    Independent errors, drawn in Rust from ``seed`` (counter-based: sample k depends only
    on (seed, k), whatever the thread count): cable lengths ``δl_i`` with std ``sigma_l``
    [m] (scalar or (m,)), anchor coordinates with std ``sigma_p`` [m] (platform anchors in
    the platform frame, base anchors in the world frame; ``sigma_platform`` /
    ``sigma_base`` override, scalar, (m,) or (m, 3)); ``distribution`` "normal" or
    "uniform" (same std). Defaults read Su's tolerances (10 cm, 1 cm) as 3σ.
    ``method="linear"``: through ``J_l⁻¹``, ``J_p``; ``"fk"``: exact straight-line FK of
    the perturbed robot (six cables: from the first-order solution, two Newton steps
    accepted by a Taylor-remainder bound on the residual, else Newton from the nominal
    pose; more cables: Gauss-Newton from the nominal pose). ``requirement_rms`` [m] is checked
    against the RMS position error (FAST: 0.010). Returns :class:`MonteCarloAccuracy`; the
    draws (n, 7m) ``[δl, δb (m×3), δa (m×3)]`` with ``return_draws=True``. The result's
    ``bound`` is Su's bound at ``tolerance_factor`` × σ; its ``dp`` holds the anchor
    tolerances used, (m, 3), or (2, m, 3) ``[platform, base]`` when they differ.
    """
    _check_choice(method, ("linear", "fk"), "method")
    _check_choice(distribution, ("normal", "uniform"), "distribution")
    percentiles, requirement_rms, tolerance_factor = _mc_options(percentiles, requirement_rms, tolerance_factor)
    n = V.integer(n, "n", 1, 10_000_000)
    pose = V.fixed(pose, (6,), "pose")
    m = robot.n_cables
    sl = _nonneg(sigma_l, (m,), "sigma_l")
    sp = _anchor_tol(sigma_p if sigma_platform is None else sigma_platform, m, "sigma_platform")
    sb = _anchor_tol(sigma_p if sigma_base is None else sigma_base, m, "sigma_base")
    seed = _seed(seed)
    return_draws = V.flag(return_draws, "return_draws")
    # one call: the samples, their summary, the linear RMS and the bound (all in Rust)
    samples, status, draws, summary, checkpoints, lin, (w, fl, fa, st) = _core.cable_monte_carlo_full(
        robot._model, pose, n, sl, sp, sb, seed, distribution, method, return_draws, [float(q) for q in percentiles],
        tolerance_factor, V.threads(threads))
    rms, rms_pos, pct, conv, meets, scale = _summary_result(summary, checkpoints, percentiles, requirement_rms)
    f = tolerance_factor
    # the anchor tolerances used, as the bound's dp: (m, 3), or (2, m, 3) platform / base
    same = (sigma_platform is None and sigma_base is None) or np.array_equal(sp, sb)
    dp_used = (f * sp).reshape(m, 3) if same else np.stack([(f * sp).reshape(m, 3),
                                                                              (f * sb).reshape(m, 3)])
    bound = _bound_result(np.asarray(pose)[None, :], w, fl, fa, st, f * sl, dp_used)
    return MonteCarloAccuracy(samples, status, rms, rms_pos, pct, conv, lin, bound, method, seed, requirement_rms,
                              meets, scale, draws if return_draws else None)


def sag_length_offset(robot, poses):
    """Sag model: catenary arc length minus chord (Su Eq. 13) per cable, (N, m) [m], and a
    per-pose status (SLACK where a cable is slack or drooping, NOT_CONVERGED where the
    equilibrium was not found), from :meth:`CableRobot.catenary_statics` (Rust; the
    robot's cable and platform weight, elastic when the robot has an EA)."""
    P = np.atleast_2d(np.asarray(poses, dtype=float))
    st = robot.catenary_statics(P)
    delta = np.asarray(st.lengths) - robot.ik(P)
    return delta, np.asarray(st.status, dtype=np.uint8), "parakin catenary_statics"


def _solve_rows(J, b, square):
    """``J⁻¹ b`` (square) or ``pinv(J) b`` row by row; NaN rows where J or b is not
    finite or J is singular (instead of numpy's LinAlgError for the whole batch)."""
    out = np.full(J.shape[:1] + J.shape[2:], np.nan)
    ok = np.isfinite(J).all(axis=(1, 2)) & np.isfinite(b).all(axis=1)
    for i in np.flatnonzero(ok):
        try:
            out[i] = np.linalg.solve(J[i], b[i]) if square else np.linalg.pinv(J[i]) @ b[i]
        except np.linalg.LinAlgError:
            pass
    return out


def sag_effect(robot, poses, *, threads=None):
    """Pose error caused by commanding straight-line lengths to cables that sag.

    With the chord lengths ``l`` paid out, each sagging cable of length l spans a chord
    shorter by ``δl`` (catenary minus chord, :func:`sag_length_offset`), so the cabin moves
    by ``−J_l⁻¹ δl`` to first order, and exactly to the straight-line FK of ``l − δl``
    (geometry only: the tension redistribution of the catenary statics is not in this
    kinematic estimate). Returns :class:`SagEffect` for (N, 6) poses (or one pose)."""
    P, _ = V.poses(np.atleast_2d(V.as_float_array(poses, "poses")), 6)
    delta, status, name = sag_length_offset(robot, P)
    J = robot.jacobian(P)
    lin = -_solve_rows(J, delta, robot.n_cables == 6)
    L = robot.ik(P)
    fkp, _, fst = _core.accuracy_cable_fk(robot._model, np.ascontiguousarray(L - delta), P, 50, V.threads(threads))
    perr = pose_error(fkp, P)
    perr[fst != Status.OK] = np.nan
    dlmax = np.abs(delta).max(axis=1)
    bound = np.full((len(P), 6), np.nan)
    for k in range(len(P)):
        if np.isfinite(dlmax[k]):
            bound[k] = cable_accuracy_bound(robot, P[k], dlmax[k], 0.0).worst
    return SagEffect(P, delta, lin, perr, bound, status, name)


__all__ = ["AccuracyBound", "AccuracyAlong", "MonteCarloAccuracy", "SagEffect", "SU2001_EMAX_PRINTED",
           "SU2001_EMAX_SI", "cable_accuracy_bound", "cable_accuracy_along", "cable_monte_carlo_accuracy",
           "cable_linear_rms", "sag_length_offset", "sag_effect"]
