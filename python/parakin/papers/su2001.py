"""Su et al. (2001), the FAST feed cabin: printed values and the reproduction entries.

The printed numbers of the paper are the constants below (in the paper's units where the
paper gives units; SI twins end in ``_SI``). Every ``computed`` callable in
:data:`REPRODUCTIONS` evaluates the claim with the public parakin API
(``parakin.CableRobot.fast_2001()`` and its methods); a few paper formulas that parakin
has no function for (Eq. 39 written out as ten terms, the leg-1 frame of Eq. 17 needed to
apply the signs of Eqs. 36-37 as extracted, a single winch loop of Eq. 46) are written
here on top of product outputs, each marked where it is defined.

Conventions (``CONVENTIONS.md``): SI, z up; the FAST layout (Fig. 3 is missing) and the
Eq. (8) trajectory over t in [0, 200 s] are the preset's.
"""

from __future__ import annotations

import itertools
import math
from functools import lru_cache

import numpy as np

import parakin as pk

# --------------------------------------------------------------------------------------
# printed values
# --------------------------------------------------------------------------------------

#: Sec. 2 / Eq. (41): cabin mass "20 t" (kg) and its weight as printed (N, g = 9.8).
CABIN_MASS_PRINTED = 20_000.0
WEIGHT_PRINTED = 1.96e5
#: Sec. 2: cable load "q = 0.0628 kg/cm" (a mass per length, as printed).
CABLE_LOAD_PRINTED = 0.0628
#: Eq. (8): linear velocity (cm/s) and angular velocity (rad/s) in the paper's z-down frame.
EQ8_VELOCITY_PRINTED = np.array([1.0, 1.0, 0.5])
EQ8_OMEGA_PRINTED = np.array([0.00075, 0.00075, 0.00075])
#: The paper's frame is parakin's turned by a half turn about x: ``T = diag(1, -1, -1)``.
PAPER_FRAME_FLIP = np.diag([1.0, -1.0, -1.0])
#: Fig. 4 caption: the cable appearance "at time t = 200 min".
FIG4_TIME_PRINTED = "t = 200 min"
#: Eq. (13): the approximation error ``|S_i - S_li|`` stated as at most 10 cm (m).
APPROXIMATION_ERROR_PRINTED = 0.10
#: Eq. (40) as extracted: "det(J2)_min = 1.131 10 5" (the exponent's sign may be lost).
EQ40_DET_J2_MIN_PRINTED = 1.131e5
#: Eq. (53) as printed: E_max = [x, y, z (cm), three orientation errors (rad)].
EMAX_PRINTED = np.array([5.94, 12.79, 42.33, 0.1164, 0.0674, 0.0047])
EMAX_SI = EMAX_PRINTED * np.array([0.01, 0.01, 0.01, 1.0, 1.0, 1.0])
#: Eq. (47): generalised length error 10 cm; Eq. (48): anchor error 1 cm (m).
DL = 0.10
DP = 0.01
#: Sec. 5: the fine (Stewart) platform corrects errors below 50 cm.
FINE_PLATFORM_RANGE_CM = 50.0
#: Sec. 1: tracking requirement of the whole system.
TRACKING_REQUIREMENT_PRINTED = "< 4 mm (with the Stewart fine-tuning platform)"

#: The analysed span of the Eq. (8) trajectory (s): 200 s, not the caption's 200 min.
T_END = 200.0


# --------------------------------------------------------------------------------------
# helpers (also used by the report)
# --------------------------------------------------------------------------------------


@lru_cache(maxsize=1)
def _robot():
    return pk.CableRobot.fast_2001()


def _traj(t):
    return pk.fast_2001_trajectory(np.asarray(t, dtype=float))


def fast_2001_workspace_grid(xy=(-10.0, -5.0, 0.0, 5.0, 10.0), z=(-155.0, -150.0, -145.0),
                             angles=(-0.15, 0.0, 0.15)):
    """A stand-in for the paper's undefined "six-dimensional tracking workspace": every
    combination of x, y in ``xy`` (m), z in ``z`` (m) and alpha, beta, gamma each in
    ``angles`` (rad), the last coordinate varying fastest. The default 5 x 5 x 3 x 3^3 =
    2025 poses enclose the t in [0, 200 s] trajectory (offsets up to (2, -2, -1) m, angles
    up to 0.15 rad) with a margin. Returns (N, 6)."""
    axes = [xy, xy, z, angles, angles, angles]
    return np.array(list(itertools.product(*[[float(v) for v in a] for a in axes])), dtype=float).reshape(-1, 6)


def fast_workspace_box(kind="tracking"):
    """``(lo, hi)`` (6,) of a pose box. ``"tracking"``: the bounding box of the Eq. (8)
    trajectory over t in [0, 200 s] (the motion is monotone in every coordinate, so the end
    poses bound it); ``"wide"``: ``|x|, |y| <= 50`` m, z in [-170, -130] m, ``|angles| <= 0.3`` rad."""
    if kind == "tracking":
        a, b = _traj(0.0), _traj(T_END)
        return np.minimum(a, b), np.maximum(a, b)
    if kind == "wide":
        return (np.array([-50.0, -50.0, -170.0, -0.3, -0.3, -0.3]),
                np.array([50.0, 50.0, -130.0, 0.3, 0.3, 0.3]))
    raise ValueError(f"kind must be 'tracking' or 'wide', got {kind!r}")


def worst_case_lower_bounds(robot, pose, dl=DL):
    """Geometry-free lower bounds on any worst-case error bound from length errors ``|dl_i| <= dl``.

    Row k of J^-1 has ``r_k . J[:, k] = 1``, hence ``sum_i |r_ki| >= 1 / max_i |J_ik|``: the
    worst-case component k is at least ``dl / max_i |J_ik|`` (pose-specific). Position
    columns are unit-vector components (``|J_ik| <= 1``) and orientation columns are
    components of ``(R b_i) x u_i`` (``|J_ik| <= |b_i|``), so every position component is >= dl and
    every orientation component ``>= dl / max|b_i|`` whatever the pose (universal).
    Returns ``(pose_specific (..., 6), universal (6,))`` for a :class:`parakin.CableRobot`."""
    J = robot.jacobian(pose)
    pose_specific = dl / np.max(np.abs(J), axis=-2)
    bmax = float(np.max(np.linalg.norm(robot.platform, axis=1)))
    universal = np.array([dl] * 3 + [dl / bmax] * 3)
    return pose_specific, universal


def _vectors(robot, poses):
    """Cable vectors l_i = p + R b_i - a_i (N, 6, 3) and R b_i (N, 6, 3) from the product IK."""
    P = np.atleast_2d(np.asarray(poses, dtype=float))
    ik = robot.ik_full(P)
    rb = ik.vectors - P[:, None, :3] + robot.base[None]
    return ik.vectors, rb


def eq39_expansion(robot, poses):
    """Su Eq. (39) written out: ``det J2 = sum over the ten pairs j < k of legs 2..6 of
    (-1)^(1+j+k) [l_1 . (l_j x l_k)] [m_a . (m_b x m_c)]`` with ``m_i = b_1i x l_i``
    (``b_1i`` from B_1 to B_i) and {a < b < c} the other three legs, the Laplace expansion
    along the pdot columns of the matrix with rows ``[l_i^T, m_i^T]``. The signs are the
    Laplace signs (the extraction lost four minus signs). Cable vectors from
    ``robot.ik_full``. (N,)."""
    l, rb = _vectors(robot, poses)
    m = np.cross(rb - rb[:, :1], l)
    total = np.zeros(l.shape[0])
    legs = range(2, 7)
    for j, k in itertools.combinations(legs, 2):
        a, b, c = [i for i in legs if i not in (j, k)]
        t1 = np.einsum("ni,ni->n", l[:, 0], np.cross(l[:, j - 1], l[:, k - 1]))
        t2 = np.einsum("ni,ni->n", m[:, a - 1], np.cross(m[:, b - 1], m[:, c - 1]))
        total += (-1.0) ** (1 + j + k) * t1 * t2
    return total


def _rot_zyx(a, b, g):
    ca, sa, cb, sb, cg, sg = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(g), math.sin(g)
    Rz = np.array([[ca, -sa, 0.0], [sa, ca, 0.0], [0.0, 0.0, 1.0]])
    Ry = np.array([[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cg, -sg], [0.0, sg, cg]])
    return Rz @ Ry @ Rx


def _leg1_frame(robot, l1):
    """Leg-1 frame of Eq. (17), ``R_1 = Rz(alpha_1) Ry(beta_1) Rx(gamma_1)``, with the fixed
    ``alpha_1 = atan2(A_1y, A_1x)`` and (beta_1, gamma_1) the sensor angles for which
    ``R_1 e_z = l_1 / |l_1|``. Returns (n_1, s_1) = the first two columns."""
    a1 = robot.base[0]
    alpha = math.atan2(a1[1], a1[0])
    r = l1 / np.linalg.norm(l1)
    rl = _rot_zyx(-alpha, 0.0, 0.0) @ r  # = (sin b cos g, -sin g, cos b cos g)
    gamma = -math.asin(max(-1.0, min(1.0, rl[1])))
    beta = math.atan2(rl[0], rl[2])
    R1 = _rot_zyx(alpha, beta, gamma)
    return R1[:, 0], R1[:, 1]


def _elimination(q):
    """Row-operation matrix of the LSM elimination (Eqs. 36-37) for q = (q_1..q_7)."""
    Q = np.eye(6)
    Q[2, 1] = q[0]
    Q[3:6, 1] = q[1:4]
    Q[3:6, 2] = q[4:7]
    return Q


def lsm_as_extracted(robot, pose):
    """J2 with the signs of Eqs. (36)-(37) taken literally as extracted (all +):
    ``k_j = e_(j+2)/e_2``, ``q_1 = k_1``, ``q_(j+4) = (g_(j+3) + k_(j+1) g_2)/(g_3 + k_1 g_2)``,
    ``q_(j+1) = q_(j+4) q_1 + k_(j+1)`` with ``e_i = l_i . n_1``, ``g_i = l_i . s_1`` in the
    leg-1 frame of Eq. (17). The rows before elimination are recovered from the product's
    reconstructed LSM (``robot.lsm_jacobian``: ``J2 = Q J2_raw``). Returns the (6, 6) J2."""
    lsm = robot.lsm_jacobian(pose, frame="rpy")
    raw = np.linalg.solve(_elimination(lsm.q), lsm.J2)
    l, _ = _vectors(robot, pose)
    l = l[0]
    n1, s1 = _leg1_frame(robot, l[0])
    e, g = l @ n1, l @ s1
    k = e[2:6] / e[1]
    q1 = k[0]
    qb = (g[3:6] + k[1:4] * g[1]) / (g[2] + k[0] * g[1])
    qa = qb * q1 + k[1:4]
    return _elimination(np.concatenate([[q1], qa, qb])) @ raw


def _winch_loops(t, l_ref, l_ref_rate, l_init, gains, winch):
    """Six independent loops of Eq. (46) on the winch alone, the length measured exactly:
    ``u = K_P e + K_I sum(e dt) + K_D (ldot_ref - ldot_meas)`` (measured rate: backward
    difference, 0 at the first sample) driving a speed-controlled drum
    ``tau vdot + v = K u``, ``ldot = v``, integrated exactly under a zero-order hold. Only
    the unsaturated, noise-free, undelayed case (what the decoupling check needs)."""
    n, m = l_ref.shape
    dt = float(t[1] - t[0])
    a = math.exp(-dt / winch.tau) if winch.tau > 0 else 0.0
    kp, ki, kd = (np.broadcast_to(np.asarray(x, dtype=float), (m,)) for x in (gains.kp, gains.ki, gains.kd))
    L = np.zeros((n, m))
    L[0] = l_init
    v = np.zeros(m)
    integ = np.zeros(m)
    for i in range(n):
        rate = (L[i] - L[i - 1]) / dt if i > 0 else np.zeros(m)
        e = l_ref[i] - L[i]
        integ = integ + e * dt
        u = winch.gain * (kp * e + ki * integ + kd * (l_ref_rate[i] - rate))
        if i + 1 < n:
            L[i + 1] = L[i] + u * dt + (v - u) * winch.tau * (1.0 - a)
            v = a * v + (1.0 - a) * u
    return L


# --------------------------------------------------------------------------------------
# Sec. 2: sagging cables (Eqs. 1-13)
# --------------------------------------------------------------------------------------


@lru_cache(maxsize=1)
def _trajectory_statics():
    return _robot().catenary_statics(_traj(np.linspace(0.0, T_END, 201)))


@lru_cache(maxsize=1)
def _grid_statics():
    return _robot().catenary_statics(fast_2001_workspace_grid())


def _cable_weight_per_length():
    cr = _robot()
    return float(cr.cable_mass[0] * cr.g)


def _trajectory_H_positive():
    return bool(np.all(_trajectory_statics().H > 0))


def _grid_H_positive():
    return bool(np.all(_grid_statics().H > 0))


def _trajectory_max_delta():
    return float(np.max(np.abs(_trajectory_statics().delta)))


def _grid_max_delta_taut():
    st = _grid_statics()
    taut = np.all(st.cable_state == "ok", axis=1)
    return float(np.max(np.abs(st.delta[taut])))


# --------------------------------------------------------------------------------------
# Sec. 3: singularities (Eqs. 15-45)
# --------------------------------------------------------------------------------------

_T_SING = np.linspace(0.0, T_END, 401)


def _eq38_ratio():
    cr = _robot()
    poses = _traj(_T_SING[::50])
    lsm = cr.lsm_jacobian(poses)
    r = np.linalg.det(lsm.J1) / np.prod(cr.ik(poses), axis=-1)
    return float(np.max(np.abs(r - 1.0)) + 1.0)


def _eq39_ratio():
    cr = _robot()
    poses = _traj(_T_SING[::50])
    J2 = cr.lsm_jacobian(poses).J2
    blocks = np.linalg.det(J2[:, :3, :3]) * np.linalg.det(J2[:, 3:, 3:])
    return float(np.max(np.abs(blocks / eq39_expansion(cr, poses) - 1.0)) + 1.0)


def _lower_left_reconstructed():
    J2 = _robot().lsm_jacobian(_traj(100.0)).J2
    return float(np.max(np.abs(J2[3:, :3])) / np.max(np.abs(J2[:3, :3])))


def _lower_left_as_extracted():
    J2 = lsm_as_extracted(_robot(), _traj(100.0))
    return float(np.max(np.abs(J2[3:, :3])) / np.max(np.abs(J2[:3, :3])))


def _eq30_printed():
    cr = _robot()
    pose = _traj(100.0)
    P = cr.lsm_jacobian(pose).printed
    J = cr.jacobian(pose)
    Ji = np.linalg.inv(J)
    return {"|J1 J2^-1 - J| / |J|": float(np.linalg.norm(P - J) / np.linalg.norm(J)),
            "|J1 J2^-1 - J^-1| / |J^-1|": float(np.linalg.norm(P - Ji) / np.linalg.norm(Ji))}


def _eq30_reconstructed():
    cr = _robot()
    pose = _traj(100.0)
    J = cr.jacobian(pose)
    return float(np.linalg.norm(cr.lsm_jacobian(pose).jacobian - J) / np.linalg.norm(J))


def _eq40_values():
    cr = _robot()
    poses = _traj(_T_SING)
    d2 = cr.det_j2(poses)
    d = np.linalg.det(cr.jacobian(poses))
    return {"det_J2_min_m9": float(d2.min()), "det_J2_min_cm9": float(d2.min() * 1e18),
            "det_J_min_m3": float(d.min()), "det_J_min_cm3": float(d.min() * 1e6),
            "det_J_home_m3": float(d[0])}


def box_minimum(fun, lo, hi, n=512, n_refine=2, seed=0):
    """Global minimum of ``fun`` ((N, 6) poses -> (N,)) over the box [lo, hi]: a scrambled
    Sobol sample of ``n`` poses, then bounded L-BFGS-B from the ``n_refine`` best (in
    unit-box coordinates). A sampling search, not a proof. Returns ``(value, pose)``."""
    from scipy.optimize import minimize
    from scipy.stats import qmc

    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    span = hi - lo
    u = qmc.Sobol(6, scramble=True, seed=seed).random(n)
    vals = np.asarray(fun(lo + u * span), dtype=float)
    k = int(np.argmin(vals))
    best_v, best_p = float(vals[k]), lo + u[k] * span
    bounds = [(0.0, 1.0 if s > 0 else 0.0) for s in span]
    for i in np.argsort(vals)[:n_refine]:
        r = minimize(lambda x: float(fun((lo + x * span)[None])[0]), u[i], method="L-BFGS-B", bounds=bounds)
        if r.fun < best_v:
            best_v, best_p = float(r.fun), lo + r.x * span
    return best_v, best_p


def _tracking_box_min_det():
    cr = _robot()
    lo, hi = fast_workspace_box("tracking")
    return box_minimum(lambda P: np.linalg.det(cr.jacobian(P)), lo, hi)[0]


#: Budget of the certified tracking-box entries (the run takes well under a second; the
#: budget only bounds a slower machine).
CERTIFY_BUDGET = {"max_boxes": 20_000, "time_budget": 30.0}


@lru_cache(maxsize=1)
def tracking_box_certificate():
    """``pk.certify`` of "nonsingular" and "force_feasible" (cabin weight, tensions in
    ``[f_min, f_max]`` of the preset) over the tracking box (``fast_workspace_box("tracking")``,
    the bounding box of the Eq. (8) poses for t in [0, 200 s]), within
    :data:`CERTIFY_BUDGET`. Returns the :class:`parakin.CertifyResult`."""
    lo, hi = fast_workspace_box("tracking")
    return pk.certify(_robot(), lo, hi, ["nonsingular", "force_feasible"], **CERTIFY_BUDGET)


def _certified(prop):
    def f():
        r = tracking_box_certificate()
        w = r.witness[prop]
        return {"verdict": r.verdict[prop], **{k: float(v) for k, v in r.fraction[prop].items()},
                "witness": None if w is None else [float(v) for v in w]}

    return f


def _force_trajectory_residual():
    cr = _robot()
    ff = cr.force_feasibility(_traj(_T_SING[::4]))
    return float(np.max(ff.residual) / cr.weight)


def _first_singular_time_200min():
    from scipy.optimize import brentq

    cr = _robot()
    t = np.linspace(0.0, 200.0 * 60.0, 12001)
    d = np.linalg.det(cr.jacobian(_traj(t)))
    i = int(np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0])
    return float(brentq(lambda s: float(np.linalg.det(cr.jacobian(_traj(s)))), t[i], t[i + 1]))


def _eq45_physical_check():
    """Relative mismatch between the weight and the cable forces summed from the anchor
    geometry (force -f_i u_i at p + R b_i) with the tensions of ``force_feasibility``."""
    cr = _robot()
    pose = _traj(120.0)
    f = cr.force_feasibility(pose).tensions
    l, rb = _vectors(cr, pose)
    u = l[0] / np.linalg.norm(l[0], axis=1)[:, None]
    F = -(f[:, None] * u)
    total = np.r_[F.sum(axis=0), np.cross(rb[0], F).sum(axis=0)]
    weight = np.array([0.0, 0.0, -cr.weight, 0.0, 0.0, 0.0])
    return float(np.max(np.abs(total + weight)) / np.linalg.norm(weight))


def _trajectory_min_tension():
    return float(np.min(_robot().force_feasibility(_traj(np.linspace(0.0, T_END, 201))).tensions))


def _feasibility_loss_time():
    fa = _robot().feasibility_along(pk.fast_2001_trajectory, times=np.linspace(0.0, 3000.0, 3001))
    return math.inf if fa.loss_time is None else float(fa.loss_time)


# --------------------------------------------------------------------------------------
# Sec. 4: control (Eq. 46)
# --------------------------------------------------------------------------------------


def _decoupling_check():
    """Max |difference| (m) between the cabin simulation (exact geometry, ideal laser) and
    six independent winch loops fed with the same desired lengths and rates."""
    cr = _robot()
    dt = 0.05
    t = np.arange(0.0, 20.0 + dt / 2, dt)
    motion = pk.fast_2001_motion(20.0, dt)
    gains = pk.PIDGains(2.0, 0.5, 0.1)
    winch = pk.WinchModel("velocity", tau=0.2)
    start = motion.poses[0] + np.array([0.05, -0.03, 0.02, 0.001, 0.0, -0.001])
    sim = pk.simulate_tracking(cr, motion, gains=gains, winch=winch, initial_pose=start)
    rates = np.einsum("nij,nj->ni", cr.jacobian(motion.poses), motion.twists)
    siso = _winch_loops(t, sim.lengths_desired, rates, sim.lengths_actual[0], gains, winch)
    return float(np.max(np.abs(sim.lengths_actual - siso)))


def _fast_rms_position_mm():
    # a model output that depends on the noise realisation: the laser noise is fixed as
    # numpy's default_rng(0) draws (positions, then rotation vectors), as in the derivation
    # note, and passed to the loop (whose own seeded draws come from another generator)
    motion = pk.fast_2001_motion(60.0, 0.05)
    laser = pk.control.FAST_LASER
    rng = np.random.default_rng(0)
    n = len(motion.times)
    noise = np.c_[rng.standard_normal((n, 3)) * laser.sigma_position, rng.standard_normal((n, 3)) * laser.sigma_angle]
    sim = pk.simulate_tracking(_robot(), motion, winch=pk.control.FAST_WINCH, laser=laser, noise=noise)
    return float(sim.rms_position_error * 1000.0)


# --------------------------------------------------------------------------------------
# Sec. 2 / Eq. (8): the trajectory
# --------------------------------------------------------------------------------------


def _central_twist(t, h):
    """Twist [pdot, omega] at t by central differences over t -/+ h (``parakin.Trajectory``)."""
    ts = np.array([t - h, t, t + h])
    return pk.Trajectory(ts, _traj(ts)).twists[1]


def _eq8_linear_in_paper_frame_cm():
    return ((PAPER_FRAME_FLIP @ _central_twist(50.0, 1e-3)[:3]) * 100.0).tolist()


def _eq8_angular_in_paper_frame_t0():
    return (PAPER_FRAME_FLIP @ _central_twist(0.0, 1e-2)[3:]).tolist()


def _motion_at_200min():
    """[displacement of p (m), integral of |omega| dt (rad)] over t in [0, 200 min]."""
    tr = pk.fast_2001_motion(200.0 * 60.0, 0.6)
    disp = float(np.linalg.norm(tr.poses[-1, :3] - tr.poses[0, :3]))
    w = np.linalg.norm(tr.twists[:, 3:], axis=1)
    swept = float(np.sum(0.5 * (w[1:] + w[:-1]) * np.diff(tr.times)))
    return [disp, swept]


# --------------------------------------------------------------------------------------
# Sec. 5: accuracy (Eqs. 47-53)
# --------------------------------------------------------------------------------------


@lru_cache(maxsize=1)
def su2001_emax():
    """E_max of Eq. (53) as parakin computes it for the FAST preset (m, rad): the worst case
    over error signs of Eqs. (49)-(51) with dl = 10 cm, dp = 1 cm, maximised component-wise
    along the Eq. (8) trajectory on [0, 200 s] (201 samples)."""
    poses = _traj(np.linspace(0.0, T_END, 201))
    return _robot().accuracy_along(poses, dl=DL, dp=DP).emax


def _emax_component(k):
    return lambda: float(su2001_emax()[k] * (100.0 if k < 3 else 1.0))


def _within_50cm():
    return float(np.max(su2001_emax()[:3]) * 100.0)


def _lower_bound_component(k):
    def f():
        _, universal = worst_case_lower_bounds(_robot(), _traj(0.0))
        return float(universal[k] * (100.0 if k < 3 else 1.0))

    return f


# --------------------------------------------------------------------------------------
# reproduction entries
# --------------------------------------------------------------------------------------

_EMAX_NAMES = ["x (cm)", "y (cm)", "z (cm)", "orientation 1 (rad)", "orientation 2 (rad)", "orientation 3 (rad)"]
_LB_NOTE = {
    0: "Below the geometry-free lower bound dl = 10 cm on any worst-case position component "
    "(worst_case_lower_bounds): a printed 5.94 cm cannot be a worst-case bound with dl = 10 cm.",
    5: "Below the lower bound dl / |b| = 0.1 / 3 = 0.033 rad that any orientation component "
    "obeys for a 3 m cabin: impossible as a worst-case bound.",
}

_ACCURACY = [
    {
        "source": "Su2001",
        "item": f"Eq. (53) E_max {_EMAX_NAMES[k]}",
        "published": float(EMAX_PRINTED[k]),
        "computed": _emax_component(k),
        "status": "not-reproducible",
        "reason": (
            _LB_NOTE.get(k, "")
            + " Computed: worst case over error signs of Eqs. (49)-(51) with dl = 10 cm, dp = 1 cm, "
            "maximised along the Eq. (8) trajectory on [0, 200 s] with the CONVENTIONS layout "
            "(Fig. 3 is missing and the 'six-dimensional tracking workspace' is not defined); "
            "rotation-vector components about x, y, z. No reading tried (Euler angles, RSS, "
            "literal signed sum, 200 min, parts only; su2001_emax_variants) matches the print."
        ).strip(),
    }
    for k in range(6)
] + [
    {
        "source": "Su2001",
        "item": "Sec. 5: max position error component below the fine platform's 50 cm tolerance (cm)",
        "published": "< 50",
        "computed": _within_50cm,
        "status": "reproduced",
        "reason": "largest worst-case position component along [0, 200 s] is below 50 cm "
        "(the Euclidean norm of the three component bounds is not: they are not attained together).",
    },
    {
        "source": "Su2001",
        "item": "Eq. (49)-(53) consistency: lower bound on worst-case x error (cm) vs printed 5.94",
        "published": float(EMAX_PRINTED[0]),
        "computed": _lower_bound_component(0),
        "status": "not-reproducible",
        "reason": "any worst-case bound with dl = 10 cm has every position component >= 10 cm.",
    },
    {
        "source": "Su2001",
        "item": "Eq. (49)-(53) consistency: lower bound on worst-case orientation error (rad) vs printed 0.0047",
        "published": float(EMAX_PRINTED[5]),
        "computed": _lower_bound_component(5),
        "status": "not-reproducible",
        "reason": "any worst-case bound with dl = 10 cm and a 3 m cabin has every orientation "
        "component >= 0.033 rad.",
    },
]

_SINGULARITY = [
    {
        "source": "Su2001",
        "item": "Eq. (38): det(J1) = l1 l2 l3 l4 l5 l6 (ratio det J1 / prod l)",
        "published": 1.0,
        "computed": _eq38_ratio,
        "tolerance": 1e-12,
        "status": "reproduced",
        "reason": "J1 is lower triangular (the text says 'upper block-triangular') with the lengths on the diagonal.",
    },
    {
        "source": "Su2001",
        "item": "Eq. (39): det(J2) = det(J21) det(J22) = ten-term expansion (ratio)",
        "published": 1.0,
        "computed": _eq39_ratio,
        "tolerance": 1e-9,
        "status": "reproduced-under-convention",
        "reason": "Lost minus signs restored as the Laplace signs (-1)^(1+j+k): the (4,6), (3,5), "
                  "(2,6), (2,4) terms are negative; the expansion equals l1..l6 det J.",
    },
    {
        "source": "Su2001",
        "item": "Eqs. (36)-(37) with reconstructed signs: pdot block of rows 4-6 of J2 eliminated "
                "(max |J2[3:, :3]| / max |J21|)",
        "published": 0.0,
        "computed": _lower_left_reconstructed,
        "tolerance": 1e-12,
        "status": "reproduced-under-convention",
        "reason": "k_j = -e_(j+2)/e_2, q_(j+4) = -(g_(j+3) + k_(j+1) g_2)/(g_3 + k_1 g_2) "
                  "(minus signs lost in extraction).",
    },
    {
        "source": "Su2001",
        "item": "Eqs. (36)-(37) with the signs as extracted (all +): max |J2[3:, :3]| / max |J21|",
        "published": 0.0,
        "computed": _lower_left_as_extracted,
        "status": "not-reproducible",
        "reason": "Taken literally the q_j do not cancel the pdot terms, so J2 is not block triangular "
                  "and Eq. (39)'s factorisation fails; the extraction dropped minus signs.",
    },
    {
        "source": "Su2001",
        "item": "Eq. (30): J = J1 J2^-1 used as ldot = J Pdot (Eq. 14)",
        "published": "J1 J2^-1",
        "computed": _eq30_printed,
        "status": "not-reproducible",
        "reason": "J1 ldot = J2 Pdot, so ldot = J1^-1 J2 Pdot and Pdot = J2^-1 J1 ldot; J1 J2^-1 is "
                  "neither (both relative differences are O(1)). Singularity conclusions are unaffected.",
    },
    {
        "source": "Su2001",
        "item": "Eq. (30) read as J = J1^-1 J2: equals the standard Jacobian (relative difference)",
        "published": 0.0,
        "computed": _eq30_reconstructed,
        "tolerance": 1e-12,
        "status": "reproduced-under-convention",
        "reason": "Rates Pdot = [pdot; omega] with omega in the world frame (Eq. 23 uses bdot = omega x b).",
    },
    {
        "source": "Su2001",
        "item": "Eq. (40): det(J2)_min along the example trajectory = 1.131 x 10^5 (exponent sign "
                "possibly lost: 10^-5)",
        "published": EQ40_DET_J2_MIN_PRINTED,
        "computed": _eq40_values,
        "status": "not-reproducible",
        "reason": "The layout (Fig. 3) is missing, units and normalisation of Eq. (39) are not stated "
                  "and the exponent's sign is ambiguous in the extraction. With the preset layout "
                  "det J2 (Eq. 39 with full cable vectors) is ~1.86e16 m^9 (1.86e34 cm^9) and "
                  "det J ~ 31 m^3 along t in [0, 200 s]: no reading gives 1.131e+-5.",
    },
    {
        "source": "Su2001",
        "item": "Section 3.1: det(J2) > 0 over the six-dimensional tracking workspace (min det J, m^3)",
        "published": "> 0",
        "computed": _tracking_box_min_det,
        "status": "reproduced-under-convention",
        "reason": "Preset layout; 'tracking workspace' taken as the bounding box of the t in "
                  "[0, 200 s] trajectory (fast_workspace_box('tracking')); Sobol + L-BFGS-B search.",
    },
    {
        "source": "Su2001",
        "item": "Section 3.1: no kinematic singularity over the tracking box, certified "
                "(pk.certify 'nonsingular': verdict and volume shares proved/violated/undecided)",
        "published": "no singularity",
        "computed": _certified("nonsingular"),
        "status": "reproduced-under-convention",
        "reason": "Preset layout; tracking box = bounding box of the Eq. (8) poses for t in [0, 200 s]. "
                  "Interval arithmetic with outward rounding and bisection: det J != 0 is proved at every "
                  "pose of the box (not only at samples), 100 % of the volume proved, no witness.",
    },
    {
        "source": "Su2001",
        "item": "Section 3.2: force feasibility over the tracking box, certified (pk.certify "
                "'force_feasible', cabin weight: verdict and volume shares)",
        "published": "no force singularity found",
        "computed": _certified("force_feasible"),
        "status": "reproduced-under-convention",
        "reason": "Preset layout, weight at p; m = 6, so the tensions J^-T w are unique: their interval "
                  "enclosure over every sub-box lies in [f_min, f_max] (tensions > 0), proved on 100 % of "
                  "the tracking box. The 'whole six-dimensional workspace' is not defined in the paper.",
    },
    {
        "source": "Su2001",
        "item": "Section 3.2: no force singularity (Eq. 45 NNLS residual zero) along the trajectory",
        "published": 0.0,
        "computed": _force_trajectory_residual,
        "tolerance": 1e-9,
        "status": "reproduced-under-convention",
        "reason": "Preset layout, weight at p, t in [0, 200 s]. Over the wider exploratory box "
                  "(fast_workspace_box('wide')) about a third of the poses are force-singular.",
    },
    {
        "source": "Su2001",
        "item": "Eq. (41): cabin weight 1.96e5 N",
        "published": WEIGHT_PRINTED,
        "computed": lambda: float(_robot().weight),
        "tolerance": 1e3,
        "status": "reproduced",
        "reason": "20 t x 9.80665 = 1.9613e5 N (the paper used g = 9.8).",
    },
    {
        "source": "Su2001",
        "item": "Singularity-free example trajectory if 't = 200 min' (Fig. 4 caption) is taken "
                "literally: first time det J = 0 (s)",
        "published": "no singularity",
        "computed": _first_singular_time_200min,
        "status": "not-reproducible",
        "reason": "With t in minutes the trajectory reaches a kinematic singularity at t ~ 730 s "
                  "(and loses force feasibility at t ~ 275 s), contradicting section 3; this "
                  "supports reading t in seconds (CONVENTIONS).",
    },
]

_CATENARY = [
    dict(source="Su2001", item="Eq. (41) cabin weight w = 20 t as a force (N)",
         published=WEIGHT_PRINTED, computed=lambda: float(_robot().weight), status="reproduced",
         reason="20 000 kg x 9.80665 m/s^2 = 1.961e5 N, printed rounded to 1.96e5 N."),
    dict(source="Su2001", item="Sec. 2 cable load q = 0.0628 kg/cm as a weight per length (N/m)",
         published=CABLE_LOAD_PRINTED, computed=_cable_weight_per_length,
         status="reproduced-under-convention",
         reason="0.0628 kg/cm = 6.28 kg/m is a mass per length; parakin uses its weight "
                "6.28 x 9.80665 = 61.59 N/m."),
    dict(source="Su2001", item="Sec. 2 horizontal forces always positive along the trajectory",
         published=True, computed=_trajectory_H_positive, status="reproduced",
         reason="All six H_i > 0 and V_i > 0 (no slack or drooping cable) for t in [0, 200] s "
                "with the CONVENTIONS layout (H between 23.5 kN and 107 kN)."),
    dict(source="Su2001", item="Sec. 2 horizontal forces positive over the workspace grid",
         published=True, computed=_grid_H_positive, status="reproduced",
         reason="H_i > 0 at all 2025 poses of fast_2001_workspace_grid(), but 80 of them have a "
                "drooping cable (V_i <= 0: the cable reaches the cabin from below)."),
    dict(source="Su2001", item="Eq. (13) max approximation error |S_i - S_li| along the "
                               "trajectory (m)",
         published=APPROXIMATION_ERROR_PRINTED, computed=_trajectory_max_delta, status="not-reproducible",
         reason="The catenary exceeds the chord by 0.44 m on every cable at home and by up to "
                "3.64 m (cable 0, t = 200 s, H = 23.5 kN) along the trajectory, as "
                "q^2 s^4/(24 H^2 S_l) predicts; 10 cm would need a 7.3x lighter cable or a "
                "7.3x heavier cabin (0.42x / 2.4x at home); the layout is assumed (Fig. 3 "
                "missing), but the home value does not depend on it much."),
    dict(source="Su2001", item="Eq. (13) max approximation error over the workspace grid, "
                               "taut poses (m)",
         published=APPROXIMATION_ERROR_PRINTED, computed=_grid_max_delta_taut, status="not-reproducible",
         reason="Over fast_2001_workspace_grid() (x, y in +-10 m, z in [-155, -145] m, each "
                "angle in {-0.15, 0, 0.15} rad) the difference is 0.11-11 m where all cables "
                "are taut (0.17-1.47 m on a translation-only grid): far above 10 cm."),
]

_CONTROL = [
    {
        "source": "Su2001",
        "item": "Sec. 4 / Eq. (46): each winch controller is independent of the other five "
        "(max deviation, m, between the cabin simulation and six SISO loops)",
        "published": "independent per-winch PID loops",
        "computed": _decoupling_check,
        "status": "reproduced-under-convention",
        "reason": "with a quasi-static cabin, exact geometry and a noise-free laser the measured "
        "lengths IK(FK(l)) equal the actual ones, so the six loops decouple exactly; noise, "
        "delay, geometry errors or sag couple them through the pose measurement.",
    },
    {
        "source": "Su2001",
        "item": "Sec. 1: tracking requirement 'state error of less than 4 mm' vs the simulated "
        "coarse-loop RMS position error (mm) on Eq. (8), illustrative winch/laser",
        "published": TRACKING_REQUIREMENT_PRINTED,
        "computed": _fast_rms_position_mm,
        "status": "not-reproducible",
        "reason": "the paper gives no gains, winch, sensor data or control results; the 4 mm "
        "requirement applies to the whole system with the fine platform, the coarse loop "
        "need only stay within the fine platform's range. The value is a model output.",
    },
]

_FORCES = [
    dict(
        source="Su2001",
        item="Eq. (41): external wrench of the 20 t cabin, F = [0, 0, 1.96e5, 0, 0, 0] N",
        published=WEIGHT_PRINTED,
        computed=lambda: float(_robot().weight),
        status="reproduced-under-convention",
        reason="20 t x 9.8 m/s^2 = 1.96e5 N; parakin uses g = 9.80665 (1.96133e5 N, "
        "+0.07 %). The paper's frame has Z pointing down (weight +Z); in parakin's z-up "
        "frame the applied wrench is w = (0, 0, -m g, 0, 0, 0).",
    ),
    dict(
        source="Su2001",
        item="Eq. (45): J^T f = F with f >= 0 (virtual work, Eqs. 42-44); computed: "
        "relative mismatch between J^T f = w and the directly summed cable wrench "
        "(-f_i u_i at p + R b_i) plus the weight, at t = 120 s",
        published=0.0,
        computed=_eq45_physical_check,
        status="reproduced",
        reason="With u_i from base to platform anchor and f_i >= 0 pulling along -u_i, "
        "J^T f equals the applied external wrench (gravity itself, not minus it).",
    ),
    dict(
        source="Su2001",
        item="Sec. 3.2: no force singularity (NNLS residual zero, tensions positive) along "
        "the example trajectory; computed: min tension (N) over t in [0, 200 s]",
        published="no force singularity found",
        computed=_trajectory_min_tension,
        status="reproduced-under-convention",
        reason="Fig. 3 (layout) is missing: the CONVENTIONS semi-regular layout and the "
        "trajectory over t in [0, 200 s] are assumed. All 201 poses are feasible with "
        "exact verdicts (m = 6, cond(J) < 7); the smallest tension is cable 0 at "
        "t = 200 s, about 22.0 kN.",
    ),
    dict(
        source="Su2001",
        item="Sec. 3.2: the force singularity 'does not appear to happen' - where the "
        "extended example trajectory loses feasibility (s)",
        published="not stated",
        computed=_feasibility_loss_time,
        status="reproduced-under-convention",
        reason="Extending the trajectory beyond the default 200 s, cable 0 (base -10 deg) "
        "goes slack at t ~ 274.9 s (pose p0 + (2.75, -2.75, -1.37) m, angles ~ 0.206 rad); "
        "consistent with the paper, whose claim covers its tracking workspace only.",
    ),
    dict(
        source="Su2001",
        item="Sec. 3.2: no force singularity 'in the whole six-dimensional workspace'",
        published="no force singularity found",
        computed=lambda: None,
        status="not-reproducible",
        reason="The paper does not define the six-dimensional tracking workspace (ranges "
        "of position and orientation), so the claim cannot be checked.",
    ),
]

_TRAJECTORY = [
    {
        "source": "Su2001",
        "item": "Eq. (8) linear velocity V [cm/s] (paper's z-down frame)",
        "published": EQ8_VELOCITY_PRINTED.tolist(),
        "computed": _eq8_linear_in_paper_frame_cm,
        "status": "reproduced-under-convention",
        "reason": "central differences of fast_2001_trajectory mapped back by T = diag(1,-1,-1); "
        "the convention is that Eq. (8) is given in the paper's z-down frame.",
    },
    {
        "source": "Su2001",
        "item": "Eq. (8) angular velocity Omega [rad/s] at t = 0 (paper's frame)",
        "published": EQ8_OMEGA_PRINTED.tolist(),
        "computed": _eq8_angular_in_paper_frame_t0,
        "status": "reproduced-under-convention",
        "reason": "Omega is implemented as constant ZYX Euler-angle rates; the angular velocity "
        "equals the printed vector only at t = 0 (about 15 % off at t = 200 s).",
    },
    {
        "source": "Su2001",
        "item": "Fig. 4: cable appearance 'at time t = 200 min' "
        "([cabin displacement m, rotation swept rad] at that time)",
        "published": FIG4_TIME_PRINTED,
        "computed": _motion_at_200min,
        "status": "not-reproducible",
        "reason": "at 200 min the Eq. (8) motion has moved the cabin by 180 m and turned each "
        "Euler angle by 9 rad, sweeping about 14 rad of rotation (integral of |omega|); "
        "implausible for a feed cabin whose cables must not wrap, so 200 s is analysed by "
        "default (200 s moves the cabin 3 m and sweeps about 0.25 rad).",
    },
]

#: Every checked statement of the paper (same order as the report's sections).
REPRODUCTIONS = _ACCURACY + _SINGULARITY + _CATENARY + _CONTROL + _FORCES + _TRAJECTORY

__all__ = [
    "CABIN_MASS_PRINTED", "WEIGHT_PRINTED", "CABLE_LOAD_PRINTED", "EQ8_VELOCITY_PRINTED", "EQ8_OMEGA_PRINTED",
    "PAPER_FRAME_FLIP", "FIG4_TIME_PRINTED", "APPROXIMATION_ERROR_PRINTED", "EQ40_DET_J2_MIN_PRINTED",
    "EMAX_PRINTED", "EMAX_SI", "DL", "DP", "FINE_PLATFORM_RANGE_CM", "TRACKING_REQUIREMENT_PRINTED", "T_END",
    "fast_2001_workspace_grid", "fast_workspace_box", "worst_case_lower_bounds", "eq39_expansion",
    "lsm_as_extracted", "box_minimum", "su2001_emax", "CERTIFY_BUDGET", "tracking_box_certificate", "REPRODUCTIONS",
]
