"""H4 forward kinematics: reference implementation (chapter section 3.2, Eqs. 12-33).

Pure numpy; the ground truth that the Rust port is checked against. Read together with
``docs/derivations/h4_fk.md`` (derivations, degrees, misprints, porting guide).

Conventions (``CONVENTIONS.md``)
--------------------------------
* Pose ``[x, y, z, theta]``; theta is the nacelle rotation about v = +z, counter-clockwise.
* Ball-joint centres, Eq. (12): ``B_i = [x + h E1i cos(theta), y + h E1i sin(theta) + d E2i, z]``
  with E1 = (-1, -1, 1, 1), E2 = (-1, 1, 1, -1). The d-offset is along the *world* y axis
  (the links B1B2 and B3B4 only translate), only the h-offset turns with theta.
* Actuator points ``A_i = P_i + q_i z_i`` (rail origin P_i, unit rail direction z_i).
* Closure, Eq. (13)/(14): ``|B_i - A_i|^2 = M_i^2``.
* Polynomials are in ``T = tan((theta - theta0)/2)`` (Eq. 32; theta0 = 0 is the chapter's
  variable), coefficient arrays are highest power first (``numpy.roots`` order).

Results in one paragraph
------------------------
Writing the closure as ``X.X + 2 X.g_i(theta) + K_i(theta) = 0`` with ``X = (x, y, z)``,
``g_i = B_i - X - A_i`` and ``K_i = |g_i|^2 - M_i^2`` (both *linear* in cos, sin), the pairwise
differences are linear in X. Because E11 = E12 and E13 = E14, the differences (1,2) and (3,4)
have *constant* coefficients, so the 3x3 difference system has a determinant of
trigonometric degree 1, Cramer numerators of degree 2, and the single remaining closure
equation is a trigonometric polynomial of degree 4: **a degree-8 polynomial in T**
(``fk_polynomial_direct``). The chapter's route, Eqs. (20)-(30), is the Sylvester resultant
of two quadratics in z with the *same* leading coefficient lambda_0; reduced to lowest terms
it equals ``lambda_0-factor (degree 4, no real root) x direct polynomial (degree 8)``: degree
12, the "only twelve solutions" that the chapter found with Matlab. Cleared naively it carries
further factors ``(1+T^2)^8 Delta_0(T)^4`` (degree 36). The "16" of the chapter (after Choi et
al. 2003) is the bound suggested by the monomial support of Eq. (31); it is not attained. Proven exactly with sympy in
``tests/test_reference_h4_fk.py``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .kinematics import H4_E1, H4_E2, h4_ball_joints, h4_dB_dtheta, h4_ik

__all__ = [
    "chapter_geometry",
    "CHAPTER_FK_POSE",
    "DEGREE_DIRECT",
    "DEGREE_CHAPTER",
    "DEGREE_CHAPTER_RAW",
    "DEGREE_PUBLISHED",
    "actuator_points",
    "closure_residuals",
    "closure_jacobian",
    "closure_jacobian_q",
    "fk_polynomial_direct",
    "fk_polynomial_chapter",
    "choose_theta0",
    "positions_from_theta",
    "polish",
    "branches",
    "H4FKResult",
    "fk",
    "VALUES",
]

#: Degree in T of the minimal (direct) forward-kinematics polynomial (this file's finding).
DEGREE_DIRECT = 8
#: Degree of the chapter's Eq. (30) after Eq. (32), reduced to lowest terms (= 4 + 8).
DEGREE_CHAPTER = 12
#: Degree of the chapter's route when denominators are cleared without cancelling.
DEGREE_CHAPTER_RAW = 36
#: Degree claimed in chapter section 3.2.1 (after Choi et al. 2003).
DEGREE_PUBLISHED = 16

#: The chapter's forward-kinematics example pose (section 3.2.2).
CHAPTER_FK_POSE = np.array([5.0, -5.0, -30.0, np.pi / 6.0])


def chapter_geometry():
    """``(h, d, P, Z, M)`` of the chapter's example (section 3.2.2), numbers as printed:
    h = d = 6, Qz = 42, M1 = M2 = sqrt(3) Qz, M3 = M4 = sqrt(2) Qz, rail origins
    P_i = (a_i, b_i, 0) = (-48, -48), (-48, 48), (6, 48), (48, -6), rails along +z."""
    qz = 42.0
    P = np.array([[-48.0, -48.0, 0.0], [-48.0, 48.0, 0.0], [6.0, 48.0, 0.0], [48.0, -6.0, 0.0]])
    Z = np.tile([0.0, 0.0, 1.0], (4, 1))
    M = np.array([np.sqrt(3.0) * qz, np.sqrt(3.0) * qz, np.sqrt(2.0) * qz, np.sqrt(2.0) * qz])
    return 6.0, 6.0, P, Z, M


# ----------------------------------------------------------------------------------------
# small helpers
# ----------------------------------------------------------------------------------------


def _rails(P, Z):
    """Rail origins (4, 3) and unit directions (4, 3); P may be (4, 2) = (a_i, b_i)."""
    P = np.asarray(P, dtype=float)
    if P.shape[-1] == 2:
        P = np.concatenate([P, np.zeros(P.shape[:-1] + (1,))], axis=-1)
    if Z is None:
        Z = np.tile([0.0, 0.0, 1.0], (4, 1))
    Z = np.asarray(Z, dtype=float)
    Z = Z / np.linalg.norm(Z, axis=-1, keepdims=True)
    return P, np.broadcast_to(Z, P.shape)


def actuator_points(P, Z, q):
    """``A_i = P_i + q_i z_i`` (section 3.1.1), shape (..., 4, 3)."""
    P, Z = _rails(P, Z)
    q = np.asarray(q, dtype=float)
    return P + q[..., :, None] * Z


def closure_residuals(h, d, P, Z, M, q, pose):
    """Closure equations Eq. (14), ``Phi_i = |B_i - A_i|^2 - M_i^2``, shape (..., 4).

    ``q`` (..., 4) and ``pose`` (..., 4) broadcast against each other."""
    B = h4_ball_joints(h, d, pose)
    A = actuator_points(P, Z, q)
    r = B - A
    return np.einsum("...ij,...ij->...i", r, r) - np.asarray(M, dtype=float) ** 2


def closure_jacobian(h, d, P, Z, M, q, pose):
    """Analytic Jacobian of Eq. (14) with respect to the pose (x, y, z, theta), (..., 4, 4):
    ``dPhi_i/dpose = 2 (B_i - A_i) . [e_x, e_y, e_z, dB_i/dtheta]``.

    On the closure manifold this is ``2 J_x`` of Eq. (34) (4th column from the velocity of
    B_i under a counter-clockwise theta rate). Used for Newton polishing / tracking."""
    B = h4_ball_joints(h, d, pose)
    A = actuator_points(P, Z, q)
    r = B - A
    dth = np.einsum("...ij,...ij->...i", r, h4_dB_dtheta(h, pose))
    return 2.0 * np.concatenate([r, dth[..., None]], axis=-1)


def closure_jacobian_q(h, d, P, Z, M, q, pose):
    """Diagonal of ``dPhi_i/dq_i = -2 (B_i - A_i) . z_i`` (= -2 J_q of Eq. 34), (..., 4)."""
    B = h4_ball_joints(h, d, pose)
    A = actuator_points(P, Z, q)
    _, Zu = _rails(P, Z)
    return -2.0 * np.einsum("...ij,ij->...i", B - A, Zu)


def branches(h, d, P, Z, q, pose):
    """Per-chain branch of Eq. (11): ``sign((A_i - B_i) . z_i)``; +1 = actuator above its
    ball joint along the rail (the chapter's branch), -1 = below, 0 = serial singularity."""
    B = h4_ball_joints(h, d, pose)
    A = actuator_points(P, Z, q)
    _, Zu = _rails(P, Z)
    return np.sign(np.einsum("...ij,ij->...i", A - B, Zu)).astype(int)


# ----------------------------------------------------------------------------------------
# polynomials in T: "W-homogenised" trigonometric polynomials
# ----------------------------------------------------------------------------------------

_W = np.array([1.0, 0.0, 1.0])  # 1 + T^2


class _TrigPoly:
    """A trigonometric polynomial p(theta) stored as ``c(T) / (1 + T^2)^k`` with
    ``T = tan((theta - theta0)/2)``, ``cos = (1 - T^2)/(1 + T^2)``, ``sin = 2T/(1 + T^2)``
    (Eq. 32). ``c`` is highest power first, ``deg c <= 2k``. Products add weights, sums lift
    the lighter operand by powers of (1 + T^2): everything stays an exact polynomial."""

    __slots__ = ("c", "k")

    def __init__(self, c, k):
        self.c = np.atleast_1d(np.asarray(c, dtype=float))
        self.k = int(k)

    @staticmethod
    def const(v):
        return _TrigPoly([float(v)], 0)

    @staticmethod
    def lin(alpha, beta, gamma, theta0=0.0):
        """``alpha cos(theta) + beta sin(theta) + gamma`` with theta = theta0 + phi."""
        if alpha == 0.0 and beta == 0.0:
            return _TrigPoly.const(gamma)
        c0, s0 = np.cos(theta0), np.sin(theta0)
        a = alpha * c0 + beta * s0  # coefficient of cos(phi)
        b = -alpha * s0 + beta * c0  # coefficient of sin(phi)
        # a (1 - T^2) + b (2T) + gamma (1 + T^2)
        return _TrigPoly([gamma - a, 2.0 * b, gamma + a], 1)

    def lift(self, k):
        c = self.c
        for _ in range(k - self.k):
            c = np.polymul(c, _W)
        return _TrigPoly(c, k)

    def _coerce(self, o):
        return o if isinstance(o, _TrigPoly) else _TrigPoly.const(o)

    def __add__(self, o):
        o = self._coerce(o)
        k = max(self.k, o.k)
        return _TrigPoly(np.polyadd(self.lift(k).c, o.lift(k).c), k)

    __radd__ = __add__

    def __neg__(self):
        return _TrigPoly(-self.c, self.k)

    def __sub__(self, o):
        return self + (-self._coerce(o))

    def __rsub__(self, o):
        return self._coerce(o) - self

    def __mul__(self, o):
        if not isinstance(o, _TrigPoly):
            return _TrigPoly(self.c * float(o), self.k)
        return _TrigPoly(np.polymul(self.c, o.c), self.k + o.k)

    __rmul__ = __mul__

    def coeffs(self, k=None):
        """Coefficients of the weight-k numerator (default own weight), length 2k + 1."""
        k = self.k if k is None else k
        c = self.lift(k).c
        n = 2 * k + 1
        if c.size > n:  # only leading zeros may be dropped
            if np.any(c[: c.size - n] != 0.0):
                raise ValueError("numerator degree exceeds 2k")
            c = c[c.size - n :]
        return np.concatenate([np.zeros(n - c.size), c])

    def __call__(self, theta, theta0=0.0):
        t = np.tan((np.asarray(theta, dtype=float) - theta0) / 2.0)
        return np.polyval(self.c, t) / (1.0 + t * t) ** self.k


def _det3(R):
    return (
        R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1])
        - R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0])
        + R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0])
    )


def _closure_terms(h, d, A, M, theta0):
    """Eq. (14) as ``X.X + 2 X.g_i + K_i = 0`` with trigonometric-linear g_i, K_i.

    ``g_i = (h E1i c - A_ix, h E1i s + d E2i - A_iy, -A_iz)`` and, using c^2 + s^2 = 1,
    ``K_i = |g_i|^2 - M_i^2 = -2 h E1i A_ix c + 2 h E1i (d E2i - A_iy) s
    + h^2 + A_ix^2 + (d E2i - A_iy)^2 + A_iz^2 - M_i^2``. Returns the raw coefficients
    (lists of (alpha, beta, gamma) per component) so that differences stay exact."""
    M = np.asarray(M, dtype=float)
    g, K = [], []
    for i in range(4):
        e1, e2 = float(H4_E1[i]), float(H4_E2[i])
        ax, ay, az = (float(v) for v in A[i])
        g.append(((h * e1, 0.0, -ax), (0.0, h * e1, d * e2 - ay), (0.0, 0.0, -az)))
        K.append((-2 * h * e1 * ax, 2 * h * e1 * (d * e2 - ay), h * h + ax * ax + (d * e2 - ay) ** 2 + az * az - M[i] ** 2))
    return g, K


def _lin_diff(u, v, theta0, scale=1.0):
    """``scale * (u - v)`` for (alpha, beta, gamma) triples, as an exact _TrigPoly."""
    return _TrigPoly.lin(scale * (u[0] - v[0]), scale * (u[1] - v[1]), scale * (u[2] - v[2]), theta0)


#: Pairs of chains whose closure differences build the direct polynomial (0-based).
DIRECT_PAIRS = ((0, 1), (2, 3), (0, 2))


def _direct_trigpolys(h, d, A, M, theta0):
    """Pieces of the direct elimination: rows R, rhs r, det D3, numerators N, polynomial F."""
    g, K = _closure_terms(h, d, A, M, theta0)
    R, r = [], []
    for i, j in DIRECT_PAIRS:  # 2 X.(g_i - g_j) = -(K_i - K_j)
        R.append([_lin_diff(g[i][k], g[j][k], theta0, 2.0) for k in range(3)])
        r.append(_lin_diff(K[i], K[j], theta0, -1.0))
    D3 = _det3(R)
    N = []
    for k in range(3):  # Cramer: replace column k by the right-hand side
        Rk = [[r[m] if col == k else R[m][col] for col in range(3)] for m in range(3)]
        N.append(_det3(Rk))
    g1 = [_TrigPoly.lin(*g[0][k], theta0) for k in range(3)]
    K1 = _TrigPoly.lin(*K[0], theta0)
    # closure 1 times D3^2 with X = N / D3
    F = N[0] * N[0] + N[1] * N[1] + N[2] * N[2] + 2.0 * D3 * (N[0] * g1[0] + N[1] * g1[1] + N[2] * g1[2]) + D3 * D3 * K1
    return R, r, D3, N, F


def fk_polynomial_direct(h, d, P, M, q, Z=None, theta0=0.0):
    """Minimal forward-kinematics polynomial, degree 8 in ``T = tan((theta - theta0)/2)``.

    Elimination (see docs/derivations/h4_fk.md, section 2): the pairwise differences of
    Eq. (14) for the chain pairs (1,2), (3,4), (1,3) are linear in X = (x, y, z):
    ``2 (g_i - g_j) . X = -(K_i - K_j)``; Cramer's rule gives ``X = N(theta) / D3(theta)``;
    closure 1 multiplied by D3^2 gives

        F = N.N + 2 D3 N.g_1 + D3^2 K_1,      deg_trig F = 4  ->  deg_T F = 8,

    since rows (1,2) and (3,4) have constant coefficients (E11 = E12, E13 = E14). The
    coefficient of T^8 is F(theta0 + pi): it vanishes when theta0 + pi is a solution (the
    Weierstrass blind spot); rotate with ``theta0`` (see ``choose_theta0``).

    Parameters: h, d, rod lengths M (4,), rail origins P (4, 3) or (4, 2), joint
    coordinates q (4,) or (N, 4), rail directions Z (default +z). Returns the 9
    coefficients (highest power first), or (N, 9). The scale is that of the construction
    (compare normalised coefficients or roots)."""
    q = np.asarray(q, dtype=float)
    if q.ndim == 2:
        return np.stack([fk_polynomial_direct(h, d, P, M, qi, Z, theta0) for qi in q])
    A = actuator_points(P, Z, q)
    F = _direct_trigpolys(float(h), float(d), A, M, theta0)[4]
    return F.coeffs(4)


def _chapter_trigpolys(h, d, A, M, theta0):
    """The chapter's quantities, Eqs. (15)-(30), with denominators Delta_0 cleared:
    L0 = Delta_0^2 lambda_0, L1 = Delta_0^2 lambda_1, ... (all exact _TrigPolys)."""
    M = np.asarray(M, dtype=float)
    lin, const = _TrigPoly.lin, _TrigPoly.const
    At, Bt, Ct, Dt = [], [], [], []
    for i in range(4):
        Pi, Qi = h * float(H4_E1[i]), d * float(H4_E2[i])  # P_i = h E1i, Q_i = d E2i
        ai, bi, qi = (float(v) for v in A[i])  # a_i, b_i, q_i (general rails: A_i)
        At.append(lin(2 * Pi, 0.0, -2 * ai, theta0))  # A~_i = 2 (P_i c - a_i)
        Bt.append(lin(0.0, 2 * Pi, 2 * (Qi - bi), theta0))  # B~_i = 2 (P_i s + Q_i - b_i)
        Ct.append(const(-2 * qi))  # C~_i = -2 q_i
        # D~_i = a^2 + b^2 + q^2 - 2 P (a c + b s - Q s) - 2 Q b + P^2 + Q^2 - M^2
        Dt.append(lin(-2 * Pi * ai, -2 * Pi * (bi - Qi), ai**2 + bi**2 + qi**2 - 2 * Qi * bi + Pi**2 + Qi**2 - M[i] ** 2, theta0))
    # chains are 0-based: "2" -> 1, "3" -> 2, "4" -> 3
    dA23, dB23, dC23, dD23 = At[1] - At[2], Bt[1] - Bt[2], Ct[1] - Ct[2], Dt[1] - Dt[2]  # Eq. (20)
    dA24, dB24, dC24, dD24 = At[1] - At[3], Bt[1] - Bt[3], Ct[1] - Ct[3], Dt[1] - Dt[3]  # Eq. (21)
    D0 = dA23 * dB24 - dA24 * dB23  # Delta_0
    D11 = dB23 * dC24 - dB24 * dC23
    D12 = dB23 * dD24 - dB24 * dD23
    D21 = dA24 * dC23 - dA23 * dC24
    D22 = dA24 * dD23 - dA23 * dD24  # Eqs. (22)-(23): x = (D11 z + D12)/D0, y = (D21 z + D22)/D0

    def lam(i):  # Eq. (24) (i = 1 -> chain 2) and the primed set (i = 0 -> chain 1), times D0^2
        L1 = 2 * D11 * D12 + 2 * D21 * D22 + At[i] * D11 * D0 + Bt[i] * D21 * D0 + Ct[i] * D0 * D0
        L2 = D12 * D12 + D22 * D22 + At[i] * D12 * D0 + Bt[i] * D22 * D0 + Dt[i] * D0 * D0
        return L1, L2

    L0 = D11 * D11 + D21 * D21 + D0 * D0
    L1, L2 = lam(1)
    L1p, L2p = lam(0)
    dL1, dL2 = L1 - L1p, L2 - L2p
    G = L0 * (dL1 * (L1 * L2p - L1p * L2) + L0 * dL2 * dL2)  # Eq. (30) times Delta_0^8
    return dict(D0=D0, L0=L0, L1=L1, L2=L2, L1p=L1p, L2p=L2p, G=G)


def _chapter_eq30(h, d, A, M, c, s):
    """The chapter's Eqs. (15)-(30) evaluated literally (elementwise; c = cos, s = sin may
    be complex arrays). Returns ``(Eq. 30 value, Delta_0)``."""
    M = np.asarray(M, dtype=float)
    At, Bt, Ct, Dt = [], [], [], []
    for i in range(4):
        Pi, Qi = h * float(H4_E1[i]), d * float(H4_E2[i])
        ai, bi, qi = (float(v) for v in A[i])
        At.append(2 * (Pi * c - ai))  # Eq. (15)
        Bt.append(2 * (Pi * s + Qi - bi))
        Ct.append(-2 * qi)
        Dt.append(ai**2 + bi**2 + qi**2 - 2 * Pi * (ai * c + bi * s - Qi * s) - 2 * Qi * bi + Pi**2 + Qi**2 - M[i] ** 2)
    dA23, dB23, dC23, dD23 = At[1] - At[2], Bt[1] - Bt[2], Ct[1] - Ct[2], Dt[1] - Dt[2]  # Eq. (20)
    dA24, dB24, dC24, dD24 = At[1] - At[3], Bt[1] - Bt[3], Ct[1] - Ct[3], Dt[1] - Dt[3]  # Eq. (21)
    D0 = dA23 * dB24 - dA24 * dB23
    e1 = (dB23 * dC24 - dB24 * dC23) / D0  # Eqs. (22)-(23)
    e2 = (dB23 * dD24 - dB24 * dD23) / D0
    e3 = (dA24 * dC23 - dA23 * dC24) / D0
    e4 = (dA24 * dD23 - dA23 * dD24) / D0
    l0 = e1**2 + e3**2 + 1  # Eq. (24)
    l1 = 2 * e1 * e2 + 2 * e3 * e4 + At[1] * e1 + Bt[1] * e3 + Ct[1]
    l2 = e2**2 + e4**2 + At[1] * e2 + Bt[1] * e4 + Dt[1]
    l1p = 2 * e1 * e2 + 2 * e3 * e4 + At[0] * e1 + Bt[0] * e3 + Ct[0]  # Eq. (27)
    l2p = e2**2 + e4**2 + At[0] * e2 + Bt[0] * e4 + Dt[0]
    dl1, dl2 = l1 - l1p, l2 - l2p
    return l0 * (dl1 * (l1 * l2p - l1p * l2) + l0 * dl2**2), D0  # Eq. (30)


def fk_polynomial_chapter(h, d, P, M, q, Z=None, theta0=0.0, reduced=True):
    """The chapter's forward-kinematics polynomial, Eqs. (15)-(32).

    Route: Eqs. (20)-(21) (differences 2-3 and 2-4) give x, y linear in z, Eqs. (22)-(23);
    substituting in closures 2 and 1 gives two quadratics in z with the *same* leading
    coefficient lambda_0, Eqs. (24) and (27); eliminating z (Eqs. 25-29, i.e. their
    Sylvester resultant) gives Eq. (30), ``lambda_0 [dl1 (l1 l2' - l1' l2) + lambda_0 dl2^2]``;
    Eq. (32) turns it into a polynomial in T.

    ``reduced=True`` (default): the numerator of Eq. (30)(T) in lowest terms, degree 12:
    ``p(T) = Eq30(T) (1 + T^2)^2 Delta_0T(T)^4`` with ``Delta_0T = (1 + T^2) Delta_0``, which
    equals ``L0(T)`` (degree 4: the spurious common leading coefficient lambda_0, times
    Delta_0^2 (1+T^2)^2; no real roots) times the direct polynomial (degree 8) -- the "only
    twelve solutions" of section 3.2.2. Computed by evaluating Eqs. (15)-(30) literally on a
    circle in the complex T plane and interpolating (exact for a degree-12 polynomial,
    accurate to ~1e-14 against sympy).
    ``reduced=False``: the raw route as exact polynomial arithmetic with every lambda
    multiplied by Delta_0^2 and every trigonometric term homogenised by (1 + T^2): degree
    36 = ``(1+T^2)^8 Delta_0T^4 p(T)`` (up to a constant). It suffers heavy cancellation in
    floating point: use it to see the spurious factors, never to solve.

    Returns coefficients, highest power first (13 or 37 of them), (N, ...) for (N, 4) q.
    Raises ValueError if Delta_0 vanishes identically (then Eqs. 22-23 do not exist)."""
    q = np.asarray(q, dtype=float)
    if q.ndim == 2:
        return np.stack([fk_polynomial_chapter(h, d, P, M, qi, Z, theta0, reduced) for qi in q])
    A = actuator_points(P, Z, q)
    if not reduced:
        return _chapter_trigpolys(float(h), float(d), A, M, theta0)["G"].coeffs(18)
    # reduced: p(T) = Eq30(T) (1+T^2)^2 Delta_0T(T)^4 with Delta_0T = (1+T^2) Delta_0, a polynomial
    # of degree 12; sampled on a circle |T| = rho (away from the poles) and interpolated (FFT).
    # The circle is chosen as far as possible from the zeros of Delta_0T (Eq. 30 is evaluated
    # through 1/Delta_0 and cancels badly near them) and away from T = +-i (|T| = 1).
    n = 32
    best = None
    for rho in (0.8, 1.25, 0.6, 1.6, 0.45, 2.2):
        T = rho * np.exp(2j * np.pi * (np.arange(n) + 0.5) / n)
        W = 1.0 + T * T
        cphi, sphi = (1.0 - T * T) / W, 2.0 * T / W
        c = np.cos(theta0) * cphi - np.sin(theta0) * sphi
        s = np.sin(theta0) * cphi + np.cos(theta0) * sphi
        with np.errstate(all="ignore"):
            v, D0 = _chapter_eq30(float(h), float(d), A, M, c, s)
        D0T = W * D0
        if np.max(np.abs(D0T)) == 0.0:
            raise ValueError("Delta_0 = 0 identically: the chapter's Eqs. (22)-(23) do not exist")
        margin = np.min(np.abs(D0T)) / np.max(np.abs(D0T))
        if best is None or margin > best[0]:
            best = (margin, rho, T, v * W**2 * D0T**4)
    _, rho, T, p = best
    ck = np.array([np.mean(p * T ** (-k)) for k in range(n)])  # p(T) = sum_k c_k T^k
    scaled = np.abs(ck) * rho ** np.arange(n)  # size of each term on the circle
    if np.max(scaled[DEGREE_CHAPTER + 1 :]) > 1e-8 * np.max(scaled):
        raise ArithmeticError("chapter polynomial: degree > 12 (interpolation tail not negligible)")
    out = np.real(ck[: DEGREE_CHAPTER + 1])[::-1]
    return out


def choose_theta0(h, d, P, M, q, Z=None, candidates=(0.0, np.pi / 2, 1.0, -1.0, 2.0), rel=1e-6):
    """Pick the half-angle offset theta0 for ``T = tan((theta - theta0)/2)``.

    The leading coefficient of the direct polynomial equals F(theta0 + pi); if a solution
    sits at (or very near) theta0 + pi it is lost to T = infinity. Returns the first
    candidate whose |leading coefficient| / max|coefficient| exceeds ``rel`` (theta0 = 0,
    the chapter's variable, whenever possible), else the best candidate."""
    best, best_r = candidates[0], -1.0
    for t0 in candidates:
        c = fk_polynomial_direct(h, d, P, M, q, Z, t0)
        r = abs(c[0]) / max(np.max(np.abs(c)), 1e-300)
        if r > rel:
            return float(t0)
        if r > best_r:
            best, best_r = t0, r
    return float(best)


def positions_from_theta(h, d, P, Z, M, q, theta, rank_tol=1e-9, line_tol=1e-4):
    """Back-substitution: candidate positions X = (x, y, z) for a given theta.

    Solves the three independent closure differences (pairs (1,2), (1,3), (1,4)) by SVD:
    the (pseudo-)solution whenever sigma_3 > 1e-12 sigma_1; and, when sigma_3 <= line_tol
    sigma_1 (the Cramer determinant D3 vanishes or nearly, e.g. all q_i equal, where the two
    z-mirror solutions share theta), also the two intersections of the solution line
    X_p + t n with closure 1 (a quadratic in t). Rank <= 1: nothing. Candidates are not
    polished (``fk`` polishes and filters them); returns an array (k, 3), k in {0, ..., 3}."""
    A = actuator_points(P, Z, q)
    B0 = h4_ball_joints(h, d, np.array([0.0, 0.0, 0.0, theta]))  # B_i - X
    g = B0 - A  # X.X + 2 X.g_i + K_i = 0
    K = np.einsum("ij,ij->i", g, g) - np.asarray(M, dtype=float) ** 2
    R = 2.0 * (g[0] - g[1:])  # rows (1,2), (1,3), (1,4)
    r = -(K[0] - K[1:])
    U, S, Vt = np.linalg.svd(R)
    out = []
    if S[0] == 0.0 or S[1] < rank_tol * S[0]:
        return np.zeros((0, 3))
    if S[2] > 1e-12 * S[0]:
        out.append(Vt.T @ ((U.T @ r) / S))
    if S[2] <= line_tol * S[0]:
        # least-squares particular solution on the rank-2 part, plus the null direction
        Xp = Vt[:2].T @ ((U[:, :2].T @ r) / S[:2])
        n = Vt[2]
        bq = n @ (Xp + g[0])
        cq = Xp @ Xp + 2.0 * Xp @ g[0] + K[0]
        disc = bq * bq - cq
        if disc >= -1e-9 * max(bq * bq, abs(cq), 1.0):
            sq = np.sqrt(max(disc, 0.0))
            out.extend([Xp + (-bq + sq) * n, Xp + (-bq - sq) * n])
    return np.array(out).reshape(-1, 3)


def polish(h, d, P, Z, M, q, pose, tol=1e-13, maxiter=50):
    """Newton iteration on the four closure equations Eq. (14) in (x, y, z, theta), with
    the analytic ``closure_jacobian``. Returns ``(pose, converged)``."""
    p = np.array(pose, dtype=float)
    scale = float(np.max(np.asarray(M, dtype=float) ** 2))
    for _ in range(maxiter):
        F = closure_residuals(h, d, P, Z, M, q, p)
        Jc = closure_jacobian(h, d, P, Z, M, q, p)
        step = np.linalg.lstsq(Jc, -F, rcond=None)[0]
        p = p + step
        if not np.all(np.isfinite(p)):
            return p, False
        if np.max(np.abs(step)) < tol * (1.0 + np.max(np.abs(p[:3]))):
            break
    F = closure_residuals(h, d, P, Z, M, q, p)
    return p, bool(np.max(np.abs(F)) < 1e-9 * scale)


def _wrap(theta):
    """Wrap to (-pi, pi]."""
    w = np.mod(theta + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


@dataclass
class H4FKResult:
    """All real assembly modes for one set of joint coordinates.

    ``poses`` (k, 4) with theta in (-pi, pi]; ``residuals`` (k, 4) = ||A_iB_i| - M_i|;
    ``branches`` (k, 4) per-chain branch of Eq. (11) (+1 actuator above the ball joint along
    the rail, -1 below); ``roots`` all complex roots T of the polynomial; ``theta0`` the
    half-angle offset used; ``coefficients`` the direct polynomial (degree 8)."""

    poses: np.ndarray
    residuals: np.ndarray
    branches: np.ndarray
    roots: np.ndarray = field(repr=False)
    theta0: float = 0.0
    coefficients: np.ndarray = field(default=None, repr=False)

    @property
    def n(self):
        return int(self.poses.shape[0])


def fk(h, d, P, Z, M, q, theta0=None, imag_tol=1e-4, dedup_tol=1e-7):
    """H4 forward kinematics: all real assembly modes (chapter section 3.2).

    1. direct polynomial (degree 8) in T = tan((theta - theta0)/2), theta0 from
       ``choose_theta0`` unless given; 2. ``numpy.roots``; keep roots with
       |Im T| <= imag_tol (1 + |T|) (close/double roots come out as complex pairs);
    3. theta = theta0 + 2 atan(Re T), positions by ``positions_from_theta``;
    4. Newton polish on Eq. (14), keep converged ones; 5. de-duplicate (pose distance with
    theta wrapped). ``q`` (4,) gives an H4FKResult, (N, 4) a list of them."""
    q = np.asarray(q, dtype=float)
    if q.ndim == 2:
        return [fk(h, d, P, Z, M, qi, theta0, imag_tol, dedup_tol) for qi in q]
    if q.shape != (4,) or not np.all(np.isfinite(q)):
        raise ValueError(f"q must be 4 finite joint coordinates, got {q!r}")
    if theta0 is None:
        theta0 = choose_theta0(h, d, P, M, q, Z)
    coeffs = fk_polynomial_direct(h, d, P, M, q, Z, theta0)
    if np.max(np.abs(coeffs)) == 0.0:
        raise ValueError("forward-kinematics polynomial vanishes identically")
    roots = np.roots(coeffs)
    keep = np.abs(roots.imag) <= imag_tol * (1.0 + np.abs(roots))
    found = []
    scale = 1.0 + float(np.max(np.asarray(M, dtype=float)))
    for t in roots[keep].real:
        th = theta0 + 2.0 * np.arctan(t)
        for X in positions_from_theta(h, d, P, Z, M, q, th):
            p, ok = polish(h, d, P, Z, M, q, np.array([X[0], X[1], X[2], th]))
            if not ok:
                continue
            p[3] = _wrap(p[3])
            dup = False
            for f in found:
                dth = abs(_wrap(p[3] - f[3]))
                if np.max(np.abs(p[:3] - f[:3])) < dedup_tol * scale and dth < dedup_tol:
                    dup = True
                    break
            if not dup:
                found.append(p)
    found.sort(key=lambda p: (p[3], p[2]))
    poses = np.array(found).reshape(-1, 4)
    if poses.shape[0]:
        B = h4_ball_joints(h, d, poses)
        A = actuator_points(P, Z, q)
        res = np.abs(np.linalg.norm(B - A, axis=-1) - np.asarray(M, dtype=float))
        br = branches(h, d, P, Z, q, poses)
    else:
        res = np.zeros((0, 4))
        br = np.zeros((0, 4), dtype=int)
    return H4FKResult(poses=poses, residuals=res, branches=br, roots=roots, theta0=float(theta0), coefficients=coeffs)


# ----------------------------------------------------------------------------------------
# reproduction list (chapter numbers checked here; the motion ones live in h4_motion.py)
# ----------------------------------------------------------------------------------------


def _example_q():
    h, d, P, Z, M = chapter_geometry()
    return h4_ik(h, d, P, Z, M, CHAPTER_FK_POSE)


def _example_real_roots():
    h, d, P, Z, M = chapter_geometry()
    r = np.roots(fk_polynomial_direct(h, d, P, M, _example_q()))
    return sorted(r[np.abs(r.imag) < 1e-9].real.tolist(), reverse=True)


def _example_modes():
    h, d, P, Z, M = chapter_geometry()
    res = fk(h, d, P, Z, M, _example_q())
    return res.poses[np.argsort(-np.tan(res.poses[:, 3] / 2))].tolist()


def _chapter_degree_reduced():
    h, d, P, Z, M = chapter_geometry()
    c = fk_polynomial_chapter(h, d, P, M, _example_q())
    return int(c.size - 1 - np.argmax(np.abs(c) > 0))


def _direct_degree():
    h, d, P, Z, M = chapter_geometry()
    c = fk_polynomial_direct(h, d, P, M, _example_q())
    return int(c.size - 1 - np.argmax(np.abs(c) > 0))


_FK_VALUES = {
    "Eq. (33) q1..q4 (IK of (5, -5, -30, pi/6))": lambda: _example_q().tolist(),
    "Sec. 3.2.1 degree of the FK polynomial": _direct_degree,
    "Sec. 3.2.2 'only twelve solutions'": _chapter_degree_reduced,
    "Sec. 3.2.2 real roots T": _example_real_roots,
    "Sec. 3.2.2 assembly modes (x, y, z, theta)": _example_modes,
}


def __getattr__(name):
    """``VALUES`` = the FK entries above + ``h4_motion.MOTION_VALUES``, assembled on first
    access (h4_motion imports this module, so no import at load)."""
    if name == "VALUES":
        from . import h4_motion

        full = {**_FK_VALUES, **h4_motion.MOTION_VALUES}
        globals()["VALUES"] = full
        return full
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
