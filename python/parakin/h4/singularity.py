"""H4 singularity analysis: governing lines, singularity measures and the linear complex
approximation (chapter section 4, Eqs. 43-64). The methods ``H4.governing_lines``,
``H4.lcaa``, ``H4.singularities``, ``H4.project_to_singularity``, ``H4.lcaa_map`` and
``H4.constraint_surface`` are thin wrappers over this module.

Conventions (``CONVENTIONS.md``; derivations in ``docs/derivations/singularity.md``)
------------------------------------------------------------------------------------
* H4 pose ``[x, y, z, theta]``; nacelle centre ``B = (x, y, z)``; branch +1 of Eq. (11).
* Plucker lines ``(direction; moment about B)``. ``J_S`` (Eq. 51) columns
  ``[S_i; BC_k x S_i]`` (S_i unit from B_i towards A_i; k = 1 for chains 1-2, 2 for 3-4)
  and ``[0; S_C1]``, ``[0; S_C2]`` with ``S_C1 = unit((S_n1 x S_n2) x v)``,
  ``S_C2 = unit((S_n3 x S_n4) x v)``, ``S_ni = unit(A_iB_i x u_i)``. ``u_i = B_i1 B_i2`` are
  the parallelogram short-side directions: the H4 model does not store them, the default is
  the chapter's printed ``u = (-1,1,0), (1,1,0), (1,0,0), (0,-1,0)`` (section 3.2.2); pass
  ``u=`` (4, 3) for another design.
* LCAA: ``M = Omega J_S J_S^T Omega`` (Omega swaps the 3-blocks), ``D = diag(1,1,1,0,0,0)``
  handled by the exact 3x3 Schur-complement reduction, ``|c| = 1``, sign: largest ``|c_k|``
  positive; pitch ``c . cbar``; axis ``(c, cbar - p c)`` about B; ``sigma = sqrt(lambda)``
  (k = 6 lines) with lambda the sum of squared residuals. As a twist ``omega = c``,
  ``v_B = cbar``. Results do not depend on z.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import parakin._core as _core
import parakin._validate as V
from .._display import result_display
from .._results import build
from ..errors import InputError
from ..status import Status, raise_for_status
from .kinematics import branch_signs as _branch

#: The chapter's rod-pair directions u_i (section 3.2.2), normalised, (4, 3).
U_CHAPTER = np.array([[-1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
U_CHAPTER = U_CHAPTER / np.linalg.norm(U_CHAPTER, axis=1)[:, None]

#: Printed chapter poses (section 4.4, Eqs. 62-63), rounded to 4 decimals there; z = 0.
CHAPTER_ARCHITECTURE_POSE = np.array([-9.5812, -9.4130, 0.0, -1.5080])
CHAPTER_CONSTRAINT_POSE = np.array([-3.6683, 3.3709, 0.0, -2.3905])

#: Grassmann condition codes of the Rust classifier → names; chapter §4.3 types.
CONDITIONS = {0: "full", 1: "3a", 2: "3b", 3: "3c", 4: "3d", 5: "rank<=2"}
TYPES = {"3c": "Type I", "3b": "Type II", "3a": "regulus (3a)", "3d": "coplanar (3d)", "rank<=2": "rank<=2"}


# --------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------
@result_display
@dataclass(frozen=True)
class H4LCAA:
    """Closest linear complex of the six governing lines (Eqs. 58-60).

    ``axis`` (6,) Plucker line ``(c, cbar - p c)``, moments about the nacelle centre B;
    ``pitch`` (length units); ``sigma = sqrt(lambda)`` (length units; 0 at a
    singularity); ``eigenvalue`` lambda (sum of squared moment residuals, Eq. 60);
    ``complex`` (6,) ``(c, cbar)`` with ``|c| = 1`` (the free twist ``omega = c``,
    ``v_B = cbar`` at a singularity); ``eigenvalues`` (3,) the finite generalised
    eigenvalues, ascending (``eigenvalues[1] - eigenvalues[0]`` small = the axis is
    ill-defined); ``degenerate`` True when the rod directions are coplanar (cbar not
    unique); ``status``. Batched: leading N axis on every field."""

    axis: np.ndarray
    pitch: np.ndarray | float
    sigma: np.ndarray | float
    eigenvalue: np.ndarray | float
    complex: np.ndarray
    eigenvalues: np.ndarray
    degenerate: np.ndarray | bool
    status: np.ndarray | int


@result_display
@dataclass(frozen=True)
class H4Singularities:
    """Singularity measures of the H4 at a pose (chapter section 4; derivation note 4.2-4.3).

    * ``det``: det J_S = ``constraint * parallel`` (closed form; exact identity).
    * ``constraint``: ``(S_C1 x S_C2) . v`` (Eqs. 57, 64), zero at constraint singularities;
      ``constraint_raw`` the smooth product before normalising (root finding) and
      ``c_norms`` (2,) the norms it was normalised by (S_C undefined where one is 0).
    * ``parallel``: ``((S_1 x S_2) x (S_3 x S_4)) . ((C2 - C1) x v)``, zero iff the 4x4
      inverse Jacobian (Eq. 35) is singular (Type-II / parallel singularity).
    * ``architecture`` (2,): ``[(C2 - C1).(S_1 x S_2), (C1 - C2).(S_3 x S_4)]``, both zero
      iff the first four columns of J_S are rank deficient.
    * ``serial`` (4,): ``cos theta_i = z_i . S_i``, the diagonal of J_P (Eqs. 54-56);
      ``serial_singular``: some ``|cos theta_i| <= serial_tol``.
    * ``rod_singular_values`` (4,) of ``J_S[:, :4]``; ``rank`` (threshold ``rank_rtol``);
      ``rank_ratio`` sigma_4/sigma_1; ``condition`` Grassmann condition ("full", "3a",
      "3b", "3c", "3d", "rank<=2") and ``type`` the chapter's name ("Type I" = 3c,
      "Type II" = 3b; None when full). For this J_S lines 1, 2 meet at C1 and 3, 4 at C2
      (``|C1C2| = 2h``), so 3c (Type I) cannot occur.
    * ``klein_max``: largest ``|Klein form|`` of the columns (Eq. 53), ~1e-16 for real lines.

    Batched: leading N axis; ``condition``/``type`` become object arrays."""

    det: np.ndarray | float
    constraint: np.ndarray | float
    constraint_raw: np.ndarray | float
    c_norms: np.ndarray
    parallel: np.ndarray | float
    architecture: np.ndarray
    serial: np.ndarray
    serial_singular: np.ndarray | bool
    rod_singular_values: np.ndarray
    rank: np.ndarray | int
    rank_ratio: np.ndarray | float
    condition: np.ndarray | str
    type: np.ndarray | str | None
    klein_max: np.ndarray | float
    status: np.ndarray | int


@result_display
@dataclass(frozen=True)
class Projection:
    """Result of :meth:`parakin.H4.project_to_singularity`: the projected ``pose`` (4,),
    the ``residual`` of the singularity conditions there, ``iterations``, ``converged``
    (``max |residual| <= tol``), ``moved`` (Euclidean distance from the start in (x, y, theta))."""

    pose: np.ndarray
    residual: np.ndarray
    iterations: int
    converged: bool
    moved: float


@result_display(grid={"x": lambda r: r.x[:, 0], "y": lambda r: r.y[0, :]})
@dataclass(frozen=True)
class LCAAMap:
    """sigma and pitch of the closest linear complex over an (x, y) grid at fixed
    (theta, z) (chapter Figs. 21-22). Arrays (nx, ny), ``indexing="ij"``: ``x``, ``y``,
    ``sigma``, ``pitch``, ``eigenvalue``, ``det`` (det J_S), ``constraint``, ``parallel``,
    ``reachable`` (bool; every field NaN where a chain cannot reach, Eq. 11), and
    ``theta``, ``z``."""

    x: np.ndarray
    y: np.ndarray
    sigma: np.ndarray
    pitch: np.ndarray
    eigenvalue: np.ndarray
    det: np.ndarray
    constraint: np.ndarray
    parallel: np.ndarray
    reachable: np.ndarray
    theta: float
    z: float


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------
def _u(u) -> np.ndarray:
    if u is None:
        return np.ascontiguousarray(U_CHAPTER)
    a = V.fixed(u, (4, 3), "u")
    if np.any(np.linalg.norm(a, axis=1) == 0):
        raise InputError("u: every rod-pair direction must be nonzero", name="u")
    return a


#: Largest number of poses a map (``lcaa_map``, ``constraint_surface``) evaluates at once:
#: ~2 GB of pose and result arrays. Larger maps: split the grid, or use :func:`parakin.scan`.
MAX_MAP_POSES = 20_000_000


def _check_grid_size(n, what):
    if n > MAX_MAP_POSES:
        raise InputError(f"{what}: {n} poses exceed the limit of {MAX_MAP_POSES} evaluated at once "
                         "(split the grid or use parakin.scan)", name="grid")


def _raise_single(robot, pose, st, what):
    """Typed exception for a failed single-pose call."""
    if st == Status.UNREACHABLE:
        robot.ik_full(pose)  # raises UnreachablePoseError naming the chain
    raise_for_status(st, what, {
        Status.UNREACHABLE: f"pose {pose.tolist()} is unreachable",
        Status.INVALID_INPUT: f"pose: non-finite value: {pose.tolist()}",
        Status.SINGULAR: f"{what} undefined at pose {pose.tolist()}: a constraint direction S_C1/S_C2 vanishes "
                         "(S_n1 x S_n2 or S_n3 x S_n4 parallel to v) or a parallelogram plane is degenerate"},
        pose=pose.copy())
    raise_for_status(Status.SINGULAR, what, f"{what} failed at pose {pose.tolist()} (status {st})")


# --------------------------------------------------------------------------------------
# H4
# --------------------------------------------------------------------------------------
def h4_governing_lines(robot, pose, branch=1, *, u=None, threads=None, return_status=False):

    P, single = V.poses(pose, 4)
    return_status = V.flag(return_status, "return_status")
    J, st = _core.h4_governing_lines(robot._model, P, _branch(branch), _u(u), V.threads(threads))
    if single:
        if st[0] != Status.OK:
            _raise_single(robot, P[0], int(st[0]), "J_S")
        return (J[0], int(st[0])) if return_status else J[0]
    return (J, st) if return_status else J


def h4_lcaa(robot, pose, branch=1, *, u=None, threads=None) -> H4LCAA:

    P, single = V.poses(pose, 4)
    d = _core.h4_lcaa(robot._model, P, _branch(branch), _u(u), V.threads(threads))
    if single and d["status"][0] != Status.OK:
        _raise_single(robot, P[0], int(d["status"][0]), "LCAA")
    return build(H4LCAA, d, single)


def _sing_raw(robot, P, branch, u, threads, rank_rtol=1e-8, meet_atol=1e-8, classify=True):

    return _core.h4_singularities(robot._model, P, _branch(branch), _u(u), V.real(rank_rtol, "rank_rtol", 0.0),
                                  V.real(meet_atol, "meet_atol", 0.0), bool(classify), V.threads(threads))


def h4_singularities(robot, pose, branch=1, *, u=None, rank_rtol=1e-8, meet_atol=1e-8, serial_tol=1e-9,
                     threads=None) -> H4Singularities:
    P, single = V.poses(pose, 4)
    serial_tol = V.real(serial_tol, "serial_tol", 0.0)
    d = _sing_raw(robot, P, branch, u, threads, rank_rtol, meet_atol)
    st = d["status"]
    if single and st[0] != Status.OK:
        _raise_single(robot, P[0], int(st[0]), "singularity measures")
    cond = np.array([CONDITIONS.get(int(c)) for c in d["condition"]], dtype=object)
    d.update(condition=cond, type=np.array([TYPES.get(c) if c is not None else None for c in cond], dtype=object),
             serial_singular=(np.abs(d["serial"]).min(axis=1) <= serial_tol) & (st == Status.OK))
    return build(H4Singularities, d, single)


def h4_serial_jacobian(robot, pose, branch=1, *, u=None, threads=None):
    """``J_P = diag(cos theta_i)`` (Eqs. 54-56), (4, 4) or (N, 4, 4) (NaN rows where the
    status is not OK)."""
    P, single = V.poses(pose, 4)
    d = _sing_raw(robot, P, branch, u, threads, classify=False)
    JP = d["serial"][:, :, None] * np.eye(4)
    if single:
        if d["status"][0] != Status.OK:
            _raise_single(robot, P[0], int(d["status"][0]), "J_P")
        return JP[0]
    return JP


def _residual_fn(robot, kind, branch, u):
    if kind not in ("architecture", "constraint", "parallel"):
        raise InputError(f"kind must be 'architecture', 'constraint' or 'parallel', got {kind!r}", name="kind")

    def fun(P):
        d = _sing_raw(robot, np.ascontiguousarray(P, dtype=float), branch, u, 1, classify=False)
        r = d[kind].reshape(len(P), -1).copy()
        r[d["status"] != Status.OK] = np.nan
        return r

    return fun


def h4_project_to_singularity(robot, pose, kind="architecture", branch=1, *, u=None, free=(0, 1, 3),
                              tol=1e-14, maxiter=50, step=1e-7) -> Projection:
    """Minimum-norm Gauss-Newton projection onto a singular set (see the H4 method)."""
    pose0 = V.fixed(pose, (4,), "pose")
    try:
        free = [V.integer(i, "free", 0, 3) for i in free]
    except TypeError:  # not iterable
        raise InputError(f"free must list distinct coordinates among 0..3, got {free!r}", name="free") from None
    if not free or len(set(free)) != len(free):
        raise InputError(f"free must list distinct coordinates among 0..3, got {free}", name="free")
    tol = V.real(tol, "tol", 0.0)
    maxiter = V.integer(maxiter, "maxiter", 0, 100_000)
    step = V.real(step, "step", 0.0, open_lo=True)
    fun = _residual_fn(robot, kind, branch, u)
    x = pose0.copy()
    nf = len(free)
    it = 0
    f = fun(x[None])[0]
    for it in range(1, int(maxiter) + 1):
        if not np.all(np.isfinite(f)):
            break
        if np.max(np.abs(f)) <= tol:
            it -= 1
            break
        E = np.zeros((2 * nf, 4))
        for j, c in enumerate(free):
            E[2 * j, c] = step
            E[2 * j + 1, c] = -step
        F = fun(x[None] + E)
        Jm = ((F[0::2] - F[1::2]) / (2 * step)).T  # (n_res, nf)
        if not np.all(np.isfinite(Jm)):
            break
        x[free] = x[free] - np.linalg.pinv(Jm) @ f
        f = fun(x[None])[0]
    conv = bool(np.all(np.isfinite(f)) and np.max(np.abs(f)) <= max(tol, 1e3 * np.finfo(float).eps))
    moved = float(np.linalg.norm((x - pose0)[[0, 1, 3]]))
    return Projection(pose=x, residual=f, iterations=int(it), converged=conv, moved=moved)


def h4_lcaa_map(robot, xs, ys, theta=-1.5080, z=0.0, branch=1, *, u=None, threads=None) -> LCAAMap:
    xs = V.as_float_array(xs, "xs").ravel()
    ys = V.as_float_array(ys, "ys").ravel()
    for name, a in (("xs", xs), ("ys", ys)):
        if a.size == 0 or not np.all(np.isfinite(a)):
            raise InputError(f"{name}: expected a non-empty finite 1-D grid", name=name)
    theta, z = V.real(theta, "theta"), V.real(z, "z")
    _check_grid_size(xs.size * ys.size, "lcaa_map")
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    P = np.stack([X, Y, np.full_like(X, z), np.full_like(X, theta)], axis=-1).reshape(-1, 4)
    r = h4_lcaa(robot, P, branch, u=u, threads=threads)
    sv = _sing_raw(robot, P, branch, u, threads, classify=False)
    ok = r.status == Status.OK
    sh = X.shape

    def g(a):
        return np.where(ok, a, np.nan).reshape(sh)

    return LCAAMap(x=X, y=Y, sigma=g(r.sigma), pitch=g(r.pitch), eigenvalue=g(r.eigenvalue), det=g(sv["det"]),
                   constraint=g(sv["constraint"]), parallel=g(sv["parallel"]), reachable=ok.reshape(sh),
                   theta=theta, z=z)


def h4_constraint_surface(robot, xs, ys, n_theta=721, z=0.0, branch=1, *, u=None, max_roots=8, threads=None,
                          c_tol=1e-9, iterations=60):
    xs = V.as_float_array(xs, "xs").ravel()
    ys = V.as_float_array(ys, "ys").ravel()
    for name, a in (("xs", xs), ("ys", ys)):
        if a.size == 0 or not np.all(np.isfinite(a)):
            raise InputError(f"{name}: expected a non-empty finite 1-D grid", name=name)
    n_theta = V.integer(n_theta, "n_theta", 2, 10**7)
    if n_theta < 3:
        raise InputError(f"n_theta must be >= 3, got {n_theta}", name="n_theta")
    z = V.real(z, "z")
    max_roots = V.integer(max_roots, "max_roots", 0, 10_000)
    iterations = V.integer(iterations, "iterations", 0, 200)
    c_tol = V.real(c_tol, "c_tol", 0.0)
    nx, ny = xs.size, ys.size
    _check_grid_size(nx * ny * n_theta, "constraint_surface")
    th = np.linspace(-np.pi, np.pi, n_theta, endpoint=False)
    X, Y, T = np.meshgrid(xs, ys, th, indexing="ij")
    P = np.stack([X, Y, np.full_like(X, z), T], axis=-1).reshape(-1, 4)
    d = _sing_raw(robot, P, branch, u, threads, classify=False)
    f = np.where(d["status"] == Status.OK, d["constraint_raw"], np.nan).reshape(nx, ny, n_theta)
    fa = f
    fb = np.roll(f, -1, axis=2)  # periodic: last bracket is [th[-1], pi]
    ta = T
    tb = np.roll(T, -1, axis=2)
    tb[..., -1] = np.pi
    br = np.isfinite(fa) & np.isfinite(fb) & (fa * fb <= 0) & ~((fa == 0) & (fb == 0) & False)
    # drop the duplicate of an exact zero at a node (keep it as the left end of one bracket)
    br &= ~(fb == 0)
    idx = np.nonzero(br)
    a, b = ta[idx].copy(), tb[idx].copy()
    ga = fa[idx].copy()
    xi, yi = X[idx], Y[idx]
    exact = ga == 0
    for _ in range(int(iterations)):
        m = 0.5 * (a + b)
        Pm = np.stack([xi, yi, np.full_like(m, z), m], axis=-1)
        dm = _sing_raw(robot, Pm, branch, u, threads, classify=False)
        gm = np.where(dm["status"] == Status.OK, dm["constraint_raw"], np.nan)
        left = (ga * gm <= 0) | exact
        b = np.where(left, m, b)
        a = np.where(left, a, m)
        ga = np.where(left, ga, gm)
    root = np.where(exact, ta[idx], 0.5 * (a + b))
    Pr = np.stack([xi, yi, np.full_like(root, z), root], axis=-1)
    dr = _sing_raw(robot, Pr, branch, u, threads, classify=False)
    keep = (dr["status"] == Status.OK) & (dr["c_norms"].min(axis=1) >= c_tol)
    root = (root + np.pi) % (2 * np.pi) - np.pi
    out = np.full((nx, ny, int(max_roots)), np.nan)
    for (i, j, _), r, k in zip(zip(*idx), root, keep):
        if not k:
            continue
        row = out[i, j]
        have = row[np.isfinite(row)]
        if np.any(np.abs(have - r) <= 1e-9) or have.size >= max_roots:
            continue
        row[have.size] = r
        row[: have.size + 1] = np.sort(row[: have.size + 1])
    return out


__all__ = [
    "U_CHAPTER", "CHAPTER_ARCHITECTURE_POSE", "CHAPTER_CONSTRAINT_POSE", "H4LCAA", "H4Singularities",
    "Projection", "LCAAMap",
]
