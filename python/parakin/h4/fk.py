"""H4 forward kinematics, velocities, accelerations and dexterity (chapter §3.2-3.6).

The functions here take an :class:`parakin.H4` as first argument; the ``H4`` methods
``fk``, ``fk_polynomial``, ``fk_track``, ``twist``, ``joint_velocity``, ``acceleration``,
``forward_acceleration``, ``condition_number``, ``manipulability``,
``homogenised_inverse_jacobian``, ``optimal_characteristic_length`` and ``is_isotropic``
call them. Hot paths (polynomial, roots, back-substitution, Newton, tracking) are Rust
(``rust/h4/fk.rs``); the motion functions are numpy-vectorised over the Rust Jacobians.

Conventions (``CONVENTIONS.md``): pose ``[x, y, z, θ]``, θ counter-clockwise about +z;
``q̇ = J⁻¹ ẋ`` with ``J⁻¹ = J_q⁻¹ J_x`` (Eq. 35) whose 4th column is the velocity of B_i
under a counter-clockwise θ rate. The chapter's §3.4 example uses the opposite (clockwise)
θ sign; its §3.5 example (23 m/s², 2.5 rad/s²) comes from a wrong Eq. (39): the correct
values are 7.5 m/s² and 1.25 rad/s² (``docs/derivations/h4_fk.md`` §6-7).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field

import numpy as np

import parakin._core as _core
import parakin._validate as V
from .._display import result_display
from ..errors import InputError, NonFiniteError, ShapeError, SingularityError
from ..status import Status, raise_for_status
from . import fk_chapter as _chapter
from .kinematics import E1_CHAPTER, E2_CHAPTER

#: Largest number of real assembly modes per actuator vector in batched outputs.
MAX_MODES = 16

_REASONS = {
    int(Status.OK): "",
    int(Status.UNREACHABLE): "no real assembly mode: the degree-8 polynomial has no real root whose pose closes all four chains",
    int(Status.INVALID_INPUT): "q holds NaN or infinity",
    int(Status.SINGULAR): "the forward-kinematics polynomial vanishes identically (degenerate geometry)",
}


@result_display
@dataclass(frozen=True)
class H4FK:
    """All real assembly modes for joint coordinates ``q``.

    Single q: ``poses`` (k, 4) with θ in (−π, π], sorted by (θ, z); ``residuals`` (k, 4)
    ``||A_iB_i| − M_i|``; ``branches`` (k, 4) per chain of Eq. (11) (+1 actuator above its
    ball joint along the rail, the chapter's, −1 below, 0 serial singularity);
    ``near_singular`` (k,) bool (close roots / ill-conditioned closure Jacobian: near a
    parallel singularity); ``poly`` the direct polynomial in ``T = tan((θ − θ0)/2)``
    (highest power first, ``numpy.roots`` order); ``roots`` all its complex roots
    (:func:`parakin.roots`, computed on first access: the modes need only the real ones);
    ``theta0``; ``status`` (0 OK, 1 UNREACHABLE = no real mode, 5 INVALID_INPUT,
    2 SINGULAR) and ``reason``.
    Batch of N: ``poses`` (N, 16, 4), ``residuals``, ``branches`` (N, 16, 4),
    ``near_singular`` (N, 16), NaN/False-padded; ``count`` (N,) real modes per row;
    ``poly`` (N, 17) left-padded with zeros (NaN rows for non-finite q); ``roots`` (N, 16)
    complex NaN-padded; ``theta0``, ``status`` (N,), ``reason`` list.
    """

    poses: np.ndarray
    residuals: np.ndarray
    branches: np.ndarray
    near_singular: np.ndarray
    count: np.ndarray | int
    poly: np.ndarray = field(repr=False)
    theta0: np.ndarray | float = 0.0
    status: np.ndarray | int = 0
    reason: list | str = ""
    #: ``fk(q, certified=True)`` only: True when the number of real modes and each mode's
    #: enclosure are proved (per row for a batch); None when not requested.
    certified: np.ndarray | bool | None = None
    #: ``fk(q, certified=True)`` only: (k, 4, 2) boxes [lo, hi] per mode, each proved to
    #: hold exactly one solution of the closure equations (θ may be shifted by 2π into the
    #: certified period); NaN where not proved. A list of such arrays for a batch.
    enclosures: np.ndarray | list | None = field(default=None, repr=False)

    @property
    def n(self):
        """Number of real modes (single) or per row (batch)."""
        return self.count

    @functools.cached_property
    def roots(self) -> np.ndarray:
        """All complex roots T of :attr:`poly` (ascending real part, then imaginary part):
        (r,) for a single q (empty where the polynomial was not formed), (N, 16)
        NaN-padded for a batch."""
        P = np.asarray(self.poly, dtype=float)
        if P.ndim == 1:
            if P.size == 0 or not np.all(np.isfinite(P)):
                return np.empty(0, dtype=complex)
            return _core.poly_roots_one(P)[0]
        out = np.full(P.shape[:-1] + (P.shape[-1] - 1,), np.nan + 0j)
        ok = np.all(np.isfinite(P), axis=-1)
        if ok.any():
            re, im = _core.poly_roots(np.ascontiguousarray(P[ok]), V.threads(None))[:2]
            out[ok] = re + 1j * im
        return out

    @property
    def ok(self):
        return np.asarray(self.status) == Status.OK

    def complex_theta(self):
        """θ = θ0 + 2 atan(T) of every root (complex assembly modes included)."""
        t0 = np.asarray(self.theta0)[..., None] if np.ndim(self.theta0) else self.theta0
        return t0 + 2.0 * np.arctan(self.roots)


@result_display
@dataclass(frozen=True)
class H4Track:
    """Tracked forward kinematics along a trajectory.

    ``poses`` (N, 4) (θ continuous, not wrapped); ``iterations`` (N,) Newton iterations per
    step (0 = full polynomial solve used); ``fallback`` (N,) bool; ``branches`` (N, 4);
    ``label`` (4,) the assembly-mode label (branches of the first pose) kept along the
    trajectory."""

    poses: np.ndarray
    iterations: np.ndarray
    fallback: np.ndarray
    branches: np.ndarray
    label: np.ndarray


def _q(q, name="q"):
    return V.poses(q, 4, name)


_ONE = frozenset((np.ndarray, list, tuple))
_new = object.__new__


def _fk_one(robot, q):
    """Scalar fast path of :func:`fk`: one q (4,) straight to ``_core.h4_fk_one`` and an
    :class:`H4FK` built without re-validating the typed arrays. ``None`` when the input is
    refused (the batched path then raises exactly as it always has)."""
    try:
        poses, res, br, near, k, poly, th0, st = _core.h4_fk_one(robot._model, q)
    except Exception:  # noqa: BLE001 (the batched path raises the documented error)
        return None
    out = _new(H4FK)
    out.__dict__.update(poses=poses, residuals=res, branches=br, near_singular=near, count=k, poly=poly,
                        theta0=th0, status=st, reason=_REASONS.get(st, ""))
    return out


def fk(robot, q, *, threads=None, certified=False) -> H4FK:
    """Every real assembly mode for joint coordinates ``q`` (4,) or (N, 4) (chapter §3.2).

    The minimal (degree-8) polynomial in T = tan((θ − θ0)/2), all its roots, SVD
    back-substitution (with the line-sphere fallback for equal joint coordinates), Newton
    polishing on the four closure equations Eq. (14), de-duplication. Unreachable q gives
    an empty result with ``status`` UNREACHABLE and a ``reason`` (no exception, also in
    batches). A single non-finite q raises ``NonFiniteError``; in a batch it gets status
    INVALID_INPUT.

    ``certified=True``: verified branch and bound on the closure equations (Krawczyk,
    ``rust/certify/h4.rs``, ``docs/derivations/intervals.md``) proves the number of real
    modes and encloses each one; ``.certified`` and ``.enclosures`` report it."""
    if certified is False and threads is None and type(q) in _ONE and (out := _fk_one(robot, q)) is not None:
        return out
    certified = V.flag(certified, "certified")
    Q, single = _q(q)
    out = _fk_plain(robot, Q, single, threads)
    if not certified:
        return out
    return _certify(robot, Q, single, out)


def _certify(robot, Q, single, out):
    flags, encs = [], []
    for r in range(len(Q)):
        if single:
            modes = out.poses
        else:
            modes = out.poses[r, : int(out.count[r])]
        if not np.all(np.isfinite(Q[r])):
            flags.append(False)
            encs.append(np.full((len(modes), 4, 2), np.nan))
            continue
        enc, mode_box, ok, _undecided, _n, _ta = _core.h4_fk_certify(robot._model, np.ascontiguousarray(Q[r]),
                                                                    np.ascontiguousarray(modes, dtype=float))
        e = np.full((len(modes), 4, 2), np.nan)
        for i, b in enumerate(mode_box):
            if b >= 0:
                e[i] = enc[b]
        flags.append(bool(ok))
        encs.append(e)
    if single:
        return dataclasses.replace(out, certified=flags[0], enclosures=encs[0])
    return dataclasses.replace(out, certified=np.array(flags), enclosures=encs)


def _fk_plain(robot, Q, single, threads):
    poses, res, br, near, count, poly, th0, st = _core.h4_fk(robot._model, Q, V.threads(threads))
    reasons = [_REASONS.get(int(s), "") for s in st]
    if single:
        k = int(count[0])
        # the polynomial as the scalar path gives it: the padding's leading zeros stripped
        p = poly[0]
        p = p[np.argmax(p != 0):] if np.any(p != 0) else p[:0]
        return H4FK(poses[0, :k].copy(), res[0, :k].copy(), br[0, :k].astype(int), near[0, :k] == 1.0, k, p.copy(),
                    float(th0[0]), int(st[0]), reasons[0])
    return H4FK(poses, res, np.where(np.isnan(br), 0, br).astype(int), near == 1.0, count.astype(int), poly, th0, st,
                reasons)


def _is_chapter_pattern(robot):
    return np.array_equal(robot.e1, E1_CHAPTER) and np.array_equal(robot.e2, E2_CHAPTER)


def fk_polynomial(robot, q, method="direct", theta0=0.0):
    """Forward-kinematics polynomial in ``T = tan((θ − θ0)/2)``, coefficients highest power
    first (``numpy.roots`` order); (N, k) for (N, 4) q.

    ``method="direct"`` (Rust): the minimal elimination — three closure differences linear
    in (x, y, z), Cramer's rule, closure 1 — degree 8 for the chapter's E-pattern.
    ``method="chapter"``: the chapter's route, Eqs. (15)-(32), reduced to lowest terms:
    degree 12 = the degree-8 polynomial times a spurious quartic without real roots (the
    chapter's "only twelve solutions"); numpy (:mod:`parakin.h4.fk_chapter`), chapter
    E-pattern only. ``theta0=0`` is the chapter's variable (Eq. 32); ``theta0=None`` picks
    the rotation that keeps θ = θ0 + π (T = ∞) away from every solution (direct only)."""
    Q, single = _q(q)
    if method == "direct":
        if theta0 is None:
            c, _, st = _core.h4_fk_polynomial(robot._model, Q, None)
        else:
            c, _, st = _core.h4_fk_polynomial(robot._model, Q, V.real(theta0, "theta0"))
        return c[0] if single else c
    if method == "chapter":
        if not _is_chapter_pattern(robot):
            raise InputError("fk_polynomial(method='chapter') is written for the chapter's E-sign pattern only")
        if not np.all(np.isfinite(Q)):
            raise InputError("q: non-finite values (method='chapter' has no per-row status)")
        t0 = 0.0 if theta0 is None else V.real(theta0, "theta0")
        try:
            out = np.stack([_chapter.fk_polynomial_chapter(robot.h, robot.d, robot.rail_origins, robot.rod_lengths, qi,
                                                      robot.rail_dirs, t0) for qi in Q])
        except (ValueError, ArithmeticError) as exc:
            raise SingularityError(f"chapter route fails: {exc}", what="Delta_0 of Eqs. (22)-(23)", rcond=0.0) from None
        return out[0] if single else out
    raise InputError(f"method must be 'direct' or 'chapter', got {method!r}")


def fk_track(robot, q_traj, pose0, *, max_iter=12, max_dtheta=0.25, max_dx_rel=0.1, singular_rcond=1e-7) -> H4Track:
    """Real-time forward kinematics along ``q_traj`` (N, 4), following the assembly mode
    that contains (or is nearest to) ``pose0``.

    Per step: Newton on Eq. (14) from the linear prediction of the previous poses (analytic
    4×4 closure Jacobian, at most ``max_iter`` iterations, steps bounded by ``max_dtheta``
    [rad] and ``max_dx_rel``·max M, backtracking); automatic fallback to the full polynomial
    solve (nearest mode) when Newton fails, the closure Jacobian's rcond drops below
    ``singular_rcond`` (near a parallel singularity) or the branches change. Raises
    :class:`UnreachablePoseError` when no real mode continues the trajectory, ``ValueError``
    for NaN/inf or wrong shapes."""
    Q = V.as_float_array(q_traj, "q_traj")
    if Q.ndim != 2 or Q.shape[1] != 4:
        raise ShapeError(f"q_traj: expected shape (N, 4), got {Q.shape}", name="q_traj", expected="(N, 4)", got=Q.shape)
    Q = np.ascontiguousarray(Q)
    if not np.all(np.isfinite(Q)):
        idx = int(np.flatnonzero(~np.isfinite(Q.ravel()))[0])
        raise NonFiniteError(f"q_traj: non-finite value at flat index {idx}", name="q_traj", index=idx)
    p0, one = V.poses(pose0, 4, "pose0")
    if not one:
        raise ShapeError(f"pose0: expected one pose (4,), got {p0.shape}", name="pose0", expected="(4,)", got=p0.shape)
    p0 = p0[0]
    poses, it, fb, br, label = _core.h4_fk_track(robot._model, Q, p0, V.integer(max_iter, "max_iter", 1, 10_000),
                                                  V.real(max_dtheta, "max_dtheta", 0.0, open_lo=True),
                                                  V.real(max_dx_rel, "max_dx_rel", 0.0, open_lo=True),
                                                  V.real(singular_rcond, "singular_rcond", 0.0, 1.0))
    return H4Track(poses, it.astype(int), fb.astype(bool), br.astype(int), label.astype(int))


# ------------------------------------------------------------------------------------
# velocities (§3.3-3.4)
# ------------------------------------------------------------------------------------


def _inv_jac(robot, P, branch, single, what="J⁻¹ (Eq. 35)"):
    J, st = robot.inverse_jacobian(P, branch)
    if single:
        s = int(st[0])
        if s == Status.UNREACHABLE:
            robot.ik_full(P[0], branch)  # raises with the chain named
        raise_for_status(s, what, {Status.SINGULAR: f"{what} is singular at pose {P[0].tolist()}"})
    return J, st


def _rates(x, n, name):
    a = V.as_float_array(x, name)
    if a.shape == (4,):
        a = np.broadcast_to(a, (n, 4))
    if a.shape != (n, 4):
        raise ShapeError(f"{name}: expected shape (4,) or ({n}, 4), got {a.shape}", name=name,
                         expected=f"(4,) or ({n}, 4)", got=a.shape)
    if not np.all(np.isfinite(a)):
        raise NonFiniteError(f"{name}: non-finite values", name=name, index=int(np.flatnonzero(~np.isfinite(a.ravel()))[0]))
    return a


def _solve(J, b):
    """Batched solve with NaN for singular / non-finite systems."""
    out = np.full(b.shape, np.nan)
    ok = np.all(np.isfinite(J), axis=(1, 2))
    if np.any(ok):
        Jo, bo = J[ok], b[ok]
        det_ok = np.abs(np.linalg.det(Jo)) > 1e-300
        with np.errstate(all="ignore"):
            sol = np.full(bo.shape, np.nan)
            if np.any(det_ok):
                sol[det_ok] = np.linalg.solve(Jo[det_ok], bo[det_ok][..., None])[..., 0]
        out[ok] = sol
    return out


def joint_velocity(robot, pose, xdot, branch=1):
    """``q̇ = J⁻¹ ẋ`` (Eq. 35); ẋ = [ẋ, ẏ, ż, θ̇] (θ̇ counter-clockwise), (4,) or (N, 4)."""
    P, single = V.poses(pose, 4)
    X = _rates(xdot, P.shape[0], "xdot")
    J, _ = _inv_jac(robot, P, branch, single)
    with np.errstate(over="ignore", invalid="ignore"):
        qd = np.einsum("nij,nj->ni", J, X)
    if single and not np.all(np.isfinite(qd[0])):
        raise InputError(f"xdot {X[0].tolist()}: the joint velocity overflows (not representable)", name="xdot")
    qd[~np.isfinite(qd).all(axis=1)] = np.nan
    return qd[0] if single else qd


def twist(robot, pose, qdot, method="solve", branch=1, J0=None, tol=1e-12, maxiter=500):
    """Nacelle twist ``ẋ`` from joint rates ``q̇`` by solving ``J⁻¹ ẋ = q̇`` (Eq. 36).

    ``method="quasi-newton"``: the chapter's Eq. (37) as it should read,
    ``ẋ_{k+1} = ẋ_k + J_0 (q̇ − J⁻¹ ẋ_k)`` with ``J_0`` an approximate Jacobian (4, 4)
    (default the exact J = (J⁻¹)⁻¹ at ``pose``: one step); converges iff the spectral
    radius of ``I − J_0 J⁻¹`` is < 1, else ``ConvergenceError``. Both methods agree.
    Singular J⁻¹ (single pose): ``SingularityError``; batches: NaN rows."""
    P, single = V.poses(pose, 4)
    Qd = _rates(qdot, P.shape[0], "qdot")
    J, _ = _inv_jac(robot, P, branch, single)
    if method == "solve":
        x = _solve(J, Qd)
        if single and not np.all(np.isfinite(x[0])):
            raise_for_status(Status.SINGULAR, "J⁻¹", f"J⁻¹ is singular at pose {P[0].tolist()}")
        return x[0] if single else x
    if method not in ("quasi-newton", "quasi_newton"):
        raise InputError(f"method must be 'solve' or 'quasi-newton', got {method!r}")
    maxiter = V.integer(maxiter, "maxiter", 0, 1_000_000)
    tol = V.real(tol, "tol", 0.0, open_lo=True)
    ok = np.all(np.isfinite(J), axis=(1, 2))  # unreachable / singular rows: NaN, not an error
    if J0 is None:
        J0s = np.full_like(J, np.nan)
        if np.any(ok):
            det_ok = np.abs(np.linalg.det(J[ok])) > 1e-300
            idx = np.flatnonzero(ok)[det_ok]
            J0s[idx] = np.linalg.inv(J[idx])
            ok[np.flatnonzero(ok)[~det_ok]] = False
    else:
        J0s = np.broadcast_to(V.fixed(J0, (4, 4), "J0"), J.shape)
    x = np.zeros_like(Qd)
    x[~ok] = np.nan
    done = ~ok
    scale = tol * (1.0 + np.max(np.abs(Qd), axis=1))
    with np.errstate(all="ignore"):
        for _ in range(maxiter + 1):
            r = Qd - np.einsum("nij,nj->ni", J, x)
            done |= np.max(np.abs(r), axis=1) < scale
            if np.all(done):
                break
            act = ~done
            x[act] = x[act] + np.einsum("nij,nj->ni", J0s[act], r[act])
            diverged = act & ~np.all(np.isfinite(x), axis=1)
            x[diverged] = np.nan
            done |= diverged
    failed = ~np.all(np.isfinite(x), axis=1) & ok
    if single:
        if not ok[0]:
            raise_for_status(Status.SINGULAR, "J⁻¹", f"J⁻¹ is singular at pose {P[0].tolist()}")
        if failed[0] or not done[0]:
            raise_for_status(Status.NOT_CONVERGED, "Eq. (37)", "quasi-Newton iteration (Eq. 37) did not converge "
                             "(spectral radius of I - J0 J^-1 >= 1?)", iterations=maxiter, residual=float("nan"))
        return x[0]
    x[~done] = np.nan  # rows that did not converge within maxiter
    return x


# ------------------------------------------------------------------------------------
# accelerations (§3.5, derived from Eq. 12; replaces the printed Eqs. 39-41)
# ------------------------------------------------------------------------------------


def _accel_terms(robot, P, X, Xdd, branch, single):
    """q̈ from ``(u_i·z_i) q̈_i = u_i·B̈_i + |u̇_i|²`` (closure differentiated twice)."""
    q = robot.ik(P, branch)
    if single and np.any(np.isnan(q)):
        robot.ik_full(P[0], branch)
    Zr = robot.rail_dirs
    A = robot.rail_origins + q[..., None] * Zr
    B = robot.ball_joints(P)
    u = B - A  # (N, 4, 3)
    th = P[:, 3:4]
    he = robot.h * robot.e1  # (4,)
    dB = np.stack([-he * np.sin(th), he * np.cos(th), np.zeros((P.shape[0], 4))], axis=-1)
    d2B = np.stack([-he * np.cos(th), -he * np.sin(th), np.zeros((P.shape[0], 4))], axis=-1)
    Bd = X[:, None, :3] + X[:, 3, None, None] * dB
    Bdd = Xdd[:, None, :3] + Xdd[:, 3, None, None] * dB + (X[:, 3] ** 2)[:, None, None] * d2B
    uz = np.einsum("nia,ia->ni", u, Zr)
    with np.errstate(all="ignore"):
        qd = np.einsum("nia,nia->ni", u, Bd) / uz
        ud = Bd - qd[..., None] * Zr
        qdd = (np.einsum("nia,nia->ni", u, Bdd) + np.einsum("nia,nia->ni", ud, ud)) / uz
    return qdd


def acceleration(robot, pose, xdot, xddot, branch=1):
    """Joint accelerations ``q̈ = J⁻¹ ẍ + (d/dt J⁻¹) ẋ`` (Eq. 38 with Eq. 35 differentiated
    correctly from Eq. 12): per chain ``(u_i·z_i) q̈_i = u_i·B̈_i + |u̇_i|²`` with
    ``B̈_i = [ẍ − h E1i (sin θ θ̈ + cos θ θ̇²), ÿ + h E1i (cos θ θ̈ − sin θ θ̇²), z̈]``,
    ``u_i = B_i − A_i``, ``u̇_i = Ḃ_i − q̇_i z_i``. (4,) or (N, 4); NaN where unreachable or
    at a serial singularity (batch)."""
    P, single = V.poses(pose, 4)
    X = _rates(xdot, P.shape[0], "xdot")
    Xdd = _rates(xddot, P.shape[0], "xddot")
    out = _accel_terms(robot, P, X, Xdd, branch, single)
    if single and not np.all(np.isfinite(out[0])):
        raise_for_status(Status.SINGULAR, "J_q (serial singularity)", f"J_q is singular at pose {P[0].tolist()}")
    return out[0] if single else out


def forward_acceleration(robot, pose, xdot, qddot, branch=1):
    """Nacelle acceleration from joint accelerations: ``ẍ = J (q̈ − (d/dt J⁻¹) ẋ)``
    (inverse of :func:`acceleration`). (4,) or (N, 4)."""
    P, single = V.poses(pose, 4)
    X = _rates(xdot, P.shape[0], "xdot")
    Qdd = _rates(qddot, P.shape[0], "qddot")
    J, _ = _inv_jac(robot, P, branch, single)
    c = _accel_terms(robot, P, X, np.zeros_like(X), branch, single)
    out = _solve(J, Qdd - c)
    if single and not np.all(np.isfinite(out[0])):
        raise_for_status(Status.SINGULAR, "J⁻¹", f"J⁻¹ is singular at pose {P[0].tolist()}")
    return out[0] if single else out


# ------------------------------------------------------------------------------------
# dexterity (§3.6)
# ------------------------------------------------------------------------------------


def homogenised_inverse_jacobian(robot, pose, length=None, branch=1):
    """``J⁻¹ diag(1, 1, 1, 1/L)``: the speed ``L θ̇`` replaces θ̇ so every entry is
    dimensionless; ``length=None`` gives the raw J⁻¹ of Eq. (35). (4, 4) or
    ``(J (N, 4, 4), status)``."""
    P, single = V.poses(pose, 4)
    J, st = _inv_jac(robot, P, branch, single)
    if length is not None:
        J = J * np.array([1.0, 1.0, 1.0, 1.0 / _length(length)])
    return J[0] if single else (J, st)


def _length(length) -> float:
    """A characteristic length: a positive finite real (1/L must be finite too)."""
    L = V.real(length, "length", 0.0, open_lo=True)
    if not math.isfinite(1.0 / L):
        raise InputError(f"length must be a positive finite characteristic length, got {length!r}", name="length")
    return L


_ORDS = (None, 1, -1, 2, -2, math.inf, -math.inf, "fro")


def _check_ord(ord):
    """``ord`` of :func:`numpy.linalg.cond` (None, ±1, ±2, ±inf or "fro") as the plain
    Python value numpy accepts (``Decimal(2)`` or ``np.float32(2)`` become ``2``)."""
    if isinstance(ord, str):
        ok, val = ord == "fro", ord
    elif ord is None or isinstance(ord, (bool, np.bool_)):
        ok, val = ord is None, None
    else:
        try:
            val = float(ord)
            ok = val in (1.0, -1.0, 2.0, -2.0, math.inf, -math.inf)
        except (TypeError, ValueError, OverflowError):
            ok = False
        if ok and math.isfinite(val):
            val = int(val)
    if not ok:
        raise InputError(f"ord must be one of {_ORDS} (numpy.linalg.cond), got {ord!r}", name="ord")
    return val


def _cond(J, ord):
    out = np.full(J.shape[0], np.nan)
    ok = np.all(np.isfinite(J), axis=(1, 2))
    if np.any(ok):
        with np.errstate(all="ignore"):
            out[ok] = np.linalg.cond(J[ok], ord)
    return out


def condition_number(robot, pose, length=None, ord=2, branch=1):
    """Condition number ``κ = ‖J⁻¹‖ ‖J‖`` (Eq. 42), 2-norm by default, of the raw J⁻¹ of
    Eq. (35) (``length=None``; the chapter's ≈ 8.56 at the origin pose is this one: 8.559)
    or of the homogenised ``J⁻¹ diag(1, 1, 1, 1/L)``. Float for one pose (raises if
    unreachable), (N,) for a batch with NaN where unreachable / singular (inf at an exact
    parallel singularity)."""
    P, single = V.poses(pose, 4)
    ord = _check_ord(ord)
    L = None if length is None else _length(length)
    J, _ = robot.inverse_jacobian(P, branch)
    if single:
        robot.ik_full(P[0], branch)  # raises for an unreachable pose
    if L is not None:
        J = J * np.array([1.0, 1.0, 1.0, 1.0 / L])
    k = _cond(J, ord)
    return float(k[0]) if single else k


def manipulability(robot, pose, length=None, branch=1):
    """Yoshikawa's index ``√det(J Jᵀ) = |det J| = 1/|det J⁻¹|`` (§3.6.1), of the raw or
    homogenised J⁻¹. Float or (N,); NaN where unreachable."""
    P, single = V.poses(pose, 4)
    L = None if length is None else _length(length)
    J, _ = robot.inverse_jacobian(P, branch)
    if single:
        robot.ik_full(P[0], branch)
    if L is not None:
        J = J * np.array([1.0, 1.0, 1.0, 1.0 / L])
    with np.errstate(all="ignore"):
        m = 1.0 / np.abs(np.linalg.det(np.where(np.isfinite(J), J, 0.0)))
    m[~np.all(np.isfinite(J), axis=(1, 2))] = np.nan
    return float(m[0]) if single else m


def optimal_characteristic_length(robot, pose, bounds=(1e-2, 1e3), branch=1):
    """Characteristic length L minimising the homogenised 2-norm condition number at one
    pose (golden-section search in log L). Returns ``(L, κ)``."""
    P, single = V.poses(pose, 4)
    if not single:
        raise InputError("optimal_characteristic_length takes one pose")
    try:
        lo, hi = (_length(b) for b in bounds)
    except (TypeError, ValueError):  # not a pair (InputError is a ValueError)
        raise InputError(f"bounds must be a pair (L_min, L_max) of positive finite lengths, L_min < L_max, got "
                         f"{bounds!r}", name="bounds") from None
    if not lo < hi:
        raise InputError(f"bounds must satisfy L_min < L_max, got {bounds!r}", name="bounds")
    J = homogenised_inverse_jacobian(robot, P[0], None, branch)

    def f(lg):
        return float(np.linalg.cond(J * np.array([1.0, 1.0, 1.0, math.exp(-lg)]), 2))

    a, b = math.log(lo), math.log(hi)
    g = (math.sqrt(5) - 1) / 2
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(200):
        if b - a < 1e-10:
            break
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    lg = 0.5 * (a + b)
    kappa = f(lg)
    if not math.isfinite(kappa):
        raise_for_status(Status.SINGULAR, "J⁻¹",
                         f"J⁻¹ is singular at pose {P[0].tolist()}: no finite condition number at any length")
    return float(math.exp(lg)), kappa


def is_isotropic(robot, pose, length=None, tol=1e-9, branch=1):
    """Isotropy (§3.6.2): ``κ = 1`` within ``tol`` (``J⁻ᵀJ⁻¹`` a multiple of the identity).
    ``length="optimal"`` uses the best characteristic length at each pose. Bool or (N,)."""
    P, single = V.poses(pose, 4)
    tol = V.real(tol, "tol", 0.0)
    if isinstance(length, str):
        if length != "optimal":
            raise InputError(f"length must be a number, None or 'optimal', got {length!r}")
        k = np.array([optimal_characteristic_length(robot, p, branch=branch)[1] for p in P])
    else:
        k = np.atleast_1d(condition_number(robot, P if not single else P[0], length, 2, branch))
    iso = np.abs(k - 1.0) <= tol
    return bool(iso[0]) if single else iso


__all__ = [
    "H4FK",
    "H4Track",
    "MAX_MODES",
    "fk",
    "fk_polynomial",
    "fk_track",
    "joint_velocity",
    "twist",
    "acceleration",
    "forward_acceleration",
    "homogenised_inverse_jacobian",
    "condition_number",
    "manipulability",
    "optimal_characteristic_length",
    "is_isotropic",
]
