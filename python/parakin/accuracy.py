"""Kinematic accuracy: worst-case bounds (Su et al. 2001, Eqs. 47-53) and Monte Carlo.

Cable robots (``CableRobot.accuracy_bound`` / ``accuracy_along`` / ``monte_carlo_accuracy``
/ ``sag_effect``) and H4 robots (``H4.accuracy_bound`` / ``monte_carlo_accuracy``) call
the functions here; the numeric kernels are Rust (``rust/accuracy.rs``).

Error model (derivation: ``docs/derivations/accuracy_control.md`` §2)
-------------------------------------------------------------------
The commanded cable lengths are the straight-line IK of the nominal geometry at the
nominal pose. Each real cable is longer by ``δl_i`` (|δl_i| ≤ dl; Su's Eq. 47 "generalised
length error", 10 cm), each anchor coordinate is off by ``δp_j`` (|δp_j| ≤ dp; Eq. 48,
1 cm; platform anchors in the platform frame, base anchors in the world frame). To first
order ``δx = J_l⁻¹ δl + J_p δp`` (Eqs. 49-51) with ``J_l`` the Jacobian (Eq. 50, rows
``[u_iᵀ, ((R b_i) × u_i)ᵀ]``) and ``J_p = −J_l⁻¹ D`` (Eq. 51). The pose error
``δx = [δx, δy, δz, φx, φy, φz]`` is in metres and radians; the orientation part is a small
rotation vector about the world axes (``R_actual = exp([φ]×) R``), *not* differences of
ZYX angles. ``.worst`` is the worst case over error signs, component by component
(``E_k = Σ_i |J_l⁻¹|_ki dl + Σ_j |J_p|_kj dp``); each component has its own worst sign
pattern, so the six numbers are not attained together (never take their norm).

At Su's tolerances the linear bound is optimistic by up to 26 % (rotations of 0.2 rad are
not small): use ``monte_carlo_accuracy(..., method="fk")`` or the exact corner check of
``parakin.reference.accuracy.worst_corner_fk`` when tolerances are large.

H4 (chapter §3): differentiating the closure ``|P_i + q_i z_i − B_i(X)|² = M_i²`` gives
``δX = J_x⁻¹ [diag(J_q) δq + diag(M) δM + blockdiag(A_iB_iᵀ) δP]`` (Eq. 34): actuator,
rod-length and rail-origin tolerances. Units are the robot's (chapter preset: as printed).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _core
from . import _validate as V
from .errors import InputError, SingularityError, UnreachablePoseError
from .status import Status

#: Su et al. Eq. (53) as printed: [x, y, z (cm), three orientation errors (rad)].
SU2001_EMAX_PRINTED = np.array([5.94, 12.79, 42.33, 0.1164, 0.0674, 0.0047])
#: The same in SI (m, rad).
SU2001_EMAX_SI = SU2001_EMAX_PRINTED * np.array([0.01, 0.01, 0.01, 1.0, 1.0, 1.0])


# --------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------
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


@dataclass(frozen=True)
class AccuracyAlong:
    """Bound along a trajectory or over a grid: ``worst`` (N, k) per pose, ``emax`` (k,)
    the component-wise maximum over the OK poses (Su's E_max, Eq. 53), ``argmax`` (k,)
    the pose index attaining it, ``times`` (N,) when a trajectory was given, ``status``."""

    poses: np.ndarray
    worst: np.ndarray
    emax: np.ndarray
    argmax: np.ndarray
    status: np.ndarray
    times: np.ndarray | None = None
    parts: dict = field(default_factory=dict)

    @property
    def argmax_time(self):
        """Times (k,) at which each component's maximum is attained (needs ``times``)."""
        return None if self.times is None else self.times[self.argmax]


@dataclass(frozen=True)
class MonteCarloAccuracy:
    """Monte Carlo accuracy at one pose.

    ``samples`` (n, k) pose errors (cable: ``[δp (m), φ (rad)]``; H4: ``[δx, δy, δz, δθ]``),
    ``status`` (n,) per sample (OK, NOT_CONVERGED, SINGULAR; statistics use OK samples
    only); ``rms`` (k,); ``rms_position`` √mean|δp_xyz|²; ``percentiles`` {q: (k,) of
    |component|, "position": {q: of |δp_xyz|}}; ``convergence`` {"n", "rms" (c, k),
    "stderr" (c, k), "rms_position" (c,), "stderr_position" (c,)}: the running estimate
    over the first n samples with its delta-method standard error; ``linear_rms`` (k,) the
    analytic RMS of the linear model (covariance of a linear map of independent errors);
    ``bound`` the worst-case linear bound with tolerances = ``tolerance_factor`` × σ
    (default 3σ); ``requirement_rms``, ``meets_requirement`` and
    ``sigma_scale_for_requirement`` (factor on all σ that meets it, linear scaling);
    ``draws`` (n, w) the drawn errors when requested.
    """

    samples: np.ndarray
    status: np.ndarray
    rms: np.ndarray
    rms_position: float
    percentiles: dict
    convergence: dict
    linear_rms: np.ndarray
    bound: object
    method: str
    seed: int
    requirement_rms: float | None = None
    meets_requirement: bool | None = None
    sigma_scale_for_requirement: float | None = None
    draws: np.ndarray | None = None

    @property
    def n_ok(self) -> int:
        return int(np.sum(self.status == Status.OK))


@dataclass(frozen=True)
class H4AccuracyBound:
    """Worst-case H4 pose error ``[x, y, z, θ]`` (robot units, rad): ``worst`` = sum of
    ``actuator`` (|δq| ≤ dq), ``rod_length`` (|δM| ≤ dM) and ``rail_position`` (|δP| ≤ dP)
    parts; ``status``."""

    worst: np.ndarray
    actuator: np.ndarray
    rod_length: np.ndarray
    rail_position: np.ndarray
    status: np.ndarray | int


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


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------
def _nonneg(x, shape, name):
    a = V.fixed(x, shape, name)
    if np.any(a < 0):
        raise InputError(f"{name}: tolerances must be >= 0", name=name)
    return a


def _anchor_tol(x, m, name):
    """Scalar, (m,) or (m, 3) → (3m,)."""
    a = V.as_float_array(x, name)
    if a.ndim == 1 and a.shape == (m,):
        a = np.repeat(a[:, None], 3, axis=1)
    elif a.ndim == 0:
        a = np.full((m, 3), float(a))
    return _nonneg(a, (m, 3), name).reshape(-1).copy()


def _summarise(samples, pos_cols, percentiles, requirement_rms):
    n = samples.shape[0]
    if n == 0:
        raise InputError("no converged Monte Carlo sample to summarise")
    sq = samples**2
    rms = np.sqrt(sq.mean(0))
    pos_sq = sq[:, pos_cols].sum(-1)
    rms_pos = float(np.sqrt(pos_sq.mean()))
    pct = {float(q): np.percentile(np.abs(samples), q, axis=0) for q in percentiles}
    pct["position"] = {float(q): float(np.percentile(np.sqrt(pos_sq), q)) for q in percentiles}
    ns = np.unique(np.clip(np.round(np.geomspace(min(10, n), n, 16)).astype(int), 1, n))
    c_rms, c_se, c_pos, c_pse = [], [], [], []
    csum = np.cumsum(sq, axis=0)
    csum2 = np.cumsum(sq**2, axis=0)
    psum = np.cumsum(pos_sq)
    psum2 = np.cumsum(pos_sq**2)
    with np.errstate(invalid="ignore", divide="ignore"):
        for k in ns:
            ms = csum[k - 1] / k
            r = np.sqrt(ms)
            # delta method: se(sqrt(mean x²)) = sd(x²) / (2 rms sqrt(k))
            var = (csum2[k - 1] - k * ms**2) / (k - 1) if k > 1 else np.full_like(ms, np.nan)
            c_se.append(np.sqrt(np.maximum(var, 0)) / (2 * r * np.sqrt(k)))
            c_rms.append(r)
            pm = psum[k - 1] / k
            pv = (psum2[k - 1] - k * pm**2) / (k - 1) if k > 1 else np.nan
            c_pos.append(np.sqrt(pm))
            c_pse.append(np.sqrt(max(pv, 0.0)) / (2 * np.sqrt(pm) * np.sqrt(k)) if k > 1 else np.nan)
    conv = {"n": ns, "rms": np.array(c_rms), "stderr": np.array(c_se), "rms_position": np.array(c_pos),
            "stderr_position": np.array(c_pse)}
    meets = scale = None
    if requirement_rms is not None:
        meets = bool(rms_pos <= requirement_rms)
        scale = float(requirement_rms / rms_pos) if rms_pos > 0 else float("inf")
    return rms, rms_pos, pct, conv, meets, scale


def _seed(seed) -> int:
    s = int(seed)
    if s < 0 or s >= 2**64:
        raise InputError(f"seed must be in [0, 2**64), got {seed}")
    return s


def _check_choice(x, choices, name):
    if x not in choices:
        raise InputError(f"{name} must be one of {choices}, got {x!r}", name=name)


# --------------------------------------------------------------------------------------
# cable robot
# --------------------------------------------------------------------------------------
def cable_accuracy_bound(robot, pose, dl=0.10, dp=0.01, *, dp_platform=None, dp_base=None, threads=None):
    """Worst-case pose error over error signs, Su et al. Eq. (49) with Eqs. (50)-(51).

    ``dl``: cable-length tolerance [m], scalar or (m,) (Eq. 47: 0.10); ``dp``: anchor
    coordinate tolerance [m], scalar, (m,) or (m, 3) (Eq. 48: 0.01), used for both ends
    unless ``dp_platform`` (platform frame) / ``dp_base`` (world) override it. One pose (6,)
    → (6,) arrays (a singular Jacobian raises :class:`SingularityError`); (N, 6) → (N, 6)
    with a per-pose status (SINGULAR / INVALID_INPUT rows are NaN).
    """
    P, single = V.poses(pose, 6)
    m = robot.n_cables
    dlv = _nonneg(dl, (m,), "dl")
    dpp = _anchor_tol(dp if dp_platform is None else dp_platform, m, "dp_platform")
    dpb = _anchor_tol(dp if dp_base is None else dp_base, m, "dp_base")
    w, fl, fa, st = _core.cable_accuracy_bound(robot._model, P, dlv, dpp, dpb, V.threads(threads))
    if single:
        s = int(st[0])
        if s != Status.OK:
            raise SingularityError(f"the Jacobian J_l (Su Eq. 50) is singular at pose {P[0].tolist()}",
                                   what="J_l", rcond=0.0)
        return AccuracyBound(w[0], fl[0], fa[0], s, dlv, np.asarray(dp, dtype=float))
    return AccuracyBound(w, fl, fa, st, dlv, np.asarray(dp, dtype=float))


def _poses_times(trajectory):
    times = getattr(trajectory, "times", None)
    poses = getattr(trajectory, "poses", trajectory)
    return poses, (None if times is None else np.asarray(times, dtype=float))


def _along(worst, status, poses, times, parts):
    ok = np.asarray(status) == Status.OK
    if not ok.any():
        raise SingularityError("no pose with a regular Jacobian along the trajectory", what="J", rcond=0.0)
    w = np.where(ok[:, None], worst, -np.inf)
    arg = np.argmax(w, axis=0)
    return AccuracyAlong(poses, worst, w.max(axis=0), arg, status, times, parts)


def cable_accuracy_along(robot, trajectory, dl=0.10, dp=0.01, *, threads=None, **kw):
    """Bound along a trajectory (a :class:`parakin.Trajectory`, anything with ``.poses``
    and ``.times``, or an (N, 6) pose array / grid) and its component-wise maximum
    ``emax`` with ``argmax`` (and ``argmax_time``): Su's E_max (Eq. 53) when evaluated
    over the tracking workspace."""
    poses, times = _poses_times(trajectory)
    P, _ = V.poses(np.atleast_2d(V.as_float_array(poses, "poses")), 6)
    b = cable_accuracy_bound(robot, P, dl, dp, threads=threads, **kw)
    return _along(b.worst, b.status, P, times, {"from_lengths": b.from_lengths, "from_anchors": b.from_anchors})


def _jl_inv(robot, pose):
    J = robot.jacobian(pose)
    return np.linalg.inv(J) if J.shape[0] == 6 else np.linalg.pinv(J)


def cable_linear_rms(robot, pose, sigma_l, sigma_platform, sigma_base):
    """Analytic RMS (k,) of the linear error model for independent zero-mean errors:
    ``Cov = J_l⁻¹ diag(σ_l,i² + Σ_c (Rᵀu_i)_c² σ_b,ic² + Σ_c u_ic² σ_a,ic²) J_l⁻ᵀ``."""
    from .reference.kinematics import rotation_zyx

    pose = np.asarray(pose, dtype=float)
    ik = robot.ik_full(pose)
    R = rotation_zyx(*pose[3:])
    uR = ik.units @ R
    var = (sigma_l**2 + np.sum(uR**2 * sigma_platform.reshape(-1, 3) ** 2, 1)
           + np.sum(ik.units**2 * sigma_base.reshape(-1, 3) ** 2, 1))
    Ji = _jl_inv(robot, pose)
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
    the perturbed robot by Newton from the nominal pose. ``requirement_rms`` [m] is checked
    against the RMS position error (FAST: 0.010). Returns :class:`MonteCarloAccuracy`; the
    draws (n, 7m) ``[δl, δb (m×3), δa (m×3)]`` with ``return_draws=True``.
    """
    _check_choice(method, ("linear", "fk"), "method")
    _check_choice(distribution, ("normal", "uniform"), "distribution")
    n = int(n)
    if n < 1 or n > 10_000_000:
        raise InputError(f"n must be in [1, 1e7], got {n}", name="n")
    pose = V.fixed(pose, (6,), "pose")
    m = robot.n_cables
    sl = _nonneg(sigma_l, (m,), "sigma_l")
    sp = _anchor_tol(sigma_p if sigma_platform is None else sigma_platform, m, "sigma_platform")
    sb = _anchor_tol(sigma_p if sigma_base is None else sigma_base, m, "sigma_base")
    samples, status, draws = _core.cable_monte_carlo(robot._model, pose, n, sl, sp, sb, _seed(seed), distribution,
                                                     method, bool(return_draws), V.threads(threads))
    ok = status == Status.OK
    rms, rms_pos, pct, conv, meets, scale = _summarise(samples[ok], [0, 1, 2], percentiles, requirement_rms)
    lin = cable_linear_rms(robot, pose, sl, sp, sb)
    f = float(tolerance_factor)
    bound = cable_accuracy_bound(robot, pose, f * sl, dp_platform=(f * sp).reshape(m, 3), dp_base=(f * sb).reshape(m, 3))
    return MonteCarloAccuracy(samples, status, rms, rms_pos, pct, conv, lin, bound, method, int(seed), requirement_rms,
                              meets, scale, draws if return_draws else None)


# --------------------------------------------------------------------------------------
# the effect of straight cables where the cables sag
# --------------------------------------------------------------------------------------
def sag_length_offset(robot, poses):
    """Sag model: catenary arc length minus chord (Su Eq. 13) per cable, (N, m) [m], and a
    per-pose status (SLACK where a cable is slack or drooping), for the robot's cable
    weight and platform weight.

    This is the single switch point of the sag model. It currently uses the pure-numpy
    reference ``parakin.reference.catenary.catenary_statics`` (inextensible catenaries,
    Eqs. 1-7, exactly 6 cables); when the Rust ``CableRobot.catenary_statics`` is
    available it is used instead (its ``.lengths`` minus the straight lengths)."""
    P = np.atleast_2d(np.asarray(poses, dtype=float))
    native = getattr(robot, "catenary_statics", None)
    if native is not None:
        st = native(P)
        delta = np.asarray(st.lengths) - robot.ik(P)
        conv = np.asarray(getattr(st, "converged", np.ones(len(P), bool)))
        status = np.where(conv, Status.OK, Status.NOT_CONVERGED).astype(np.uint8)
        if hasattr(st, "status"):
            s = np.asarray(st.status)
            if s.shape == status.shape and s.dtype.kind in "ui":
                status = s.astype(np.uint8)
        return delta, status, "parakin catenary_statics"
    from .reference import catenary as cat

    if robot.n_cables != 6:
        raise InputError("the reference sag model needs exactly 6 cables")
    st = cat.catenary_statics(robot.base, robot.platform, robot.mass, robot.cable_mass * robot.g, P, g=robot.g,
                              com=robot.com)
    delta = np.atleast_2d(st.delta)
    s = np.atleast_2d(st.status)
    conv = np.atleast_1d(st.converged)
    status = np.where(~conv, Status.NOT_CONVERGED, np.where((s != cat.OK).any(axis=1), Status.SLACK, Status.OK))
    return delta, status.astype(np.uint8), "reference catenary (parakin.reference.catenary)"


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
    lin = -np.linalg.solve(J, delta[..., None])[..., 0] if robot.n_cables == 6 else \
        -np.einsum("nij,nj->ni", np.linalg.pinv(J), delta)
    L = robot.ik(P)
    fkp, _, fst = _core.accuracy_cable_fk(robot._model, np.ascontiguousarray(L - delta), P, 50, V.threads(threads))
    from .reference.trajectory import pose_error

    perr = pose_error(fkp, P)
    perr[fst != Status.OK] = np.nan
    dlmax = np.abs(delta).max(axis=1)
    bound = np.full((len(P), 6), np.nan)
    for k in range(len(P)):
        if np.isfinite(dlmax[k]):
            bound[k] = cable_accuracy_bound(robot, P[k], dlmax[k], 0.0).worst
    return SagEffect(P, delta, lin, perr, bound, status, name)


# --------------------------------------------------------------------------------------
# H4
# --------------------------------------------------------------------------------------
def _h4_tol(dq, dM, dP):
    return (_nonneg(dq, (4,), "dq"), _nonneg(dM, (4,), "dM"), _anchor_tol(dP, 4, "dP"))


def h4_accuracy_bound(robot, pose, dq=0.01, dM=0.01, dP=0.01, branch=1, *, threads=None):
    """Worst-case H4 pose error ``[x, y, z, θ]`` over error signs: actuator positions
    |δq_i| ≤ dq, rod lengths |δM_i| ≤ dM, rail-origin coordinates |δP_ic| ≤ dP (scalars,
    (4,) or (4, 3) for dP), through ``δX = J_x⁻¹[diag(J_q) δq + diag(M) δM + A_iB_iᵀ δP]``
    (Eq. 34). Robot units (chapter preset: as printed) and rad. One pose raises on an
    unreachable pose or singular J_x; (N, 4) returns a status per pose."""
    from .h4 import _branch

    P, single = V.poses(pose, 4)
    tq, tm, tp = _h4_tol(dq, dM, dP)
    w, a, r, p, st = _core.h4_accuracy_bound(robot._model, P, _branch(branch), tq, tm, tp, V.threads(threads))
    if single:
        s = int(st[0])
        if s == Status.UNREACHABLE:
            robot.ik_full(P[0], branch)
            raise UnreachablePoseError("pose unreachable", chain=0)
        if s != Status.OK:
            raise SingularityError(f"J_x (Eq. 34) is singular at pose {P[0].tolist()}", what="J_x", rcond=0.0)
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
    from .h4 import _branch

    _check_choice(method, ("linear", "fk"), "method")
    _check_choice(distribution, ("normal", "uniform"), "distribution")
    n = int(n)
    if n < 1 or n > 10_000_000:
        raise InputError(f"n must be in [1, 1e7], got {n}", name="n")
    pose = V.fixed(pose, (4,), "pose")
    sq, sm, sp = _h4_tol(sigma_q, sigma_M, sigma_P)
    samples, status, draws = _core.h4_monte_carlo(robot._model, pose, _branch(branch), n, sq, sm, sp, _seed(seed),
                                                  distribution, method, bool(return_draws), V.threads(threads))
    ok = status == Status.OK
    rms, rms_pos, pct, conv, meets, scale = _summarise(samples[ok], [0, 1, 2], percentiles, requirement_rms)
    lin = h4_linear_rms(robot, pose, sq, sm, sp, branch)
    f = float(tolerance_factor)
    bound = h4_accuracy_bound(robot, pose, f * sq, f * sm, (f * sp).reshape(4, 3), branch)
    return MonteCarloAccuracy(samples, status, rms, rms_pos, pct, conv, lin, bound, method, int(seed), requirement_rms,
                              meets, scale, draws if return_draws else None)


__all__ = [
    "AccuracyBound",
    "AccuracyAlong",
    "MonteCarloAccuracy",
    "H4AccuracyBound",
    "SagEffect",
    "SU2001_EMAX_PRINTED",
    "SU2001_EMAX_SI",
    "sag_length_offset",
    "sag_effect",
]
