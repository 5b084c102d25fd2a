//! The H4 LCAA of one pose fused with its line geometry, written once over a number type
//! that is one pose ([`f64`]) or four poses in one AVX2 register ([`F4`]), so each lane
//! of the four-pose kernel is bitwise the scalar single-pose path (the lanes do the same
//! IEEE operations in the same order; branches are per-lane selects and only decide
//! whether a pose is accepted).
//!
//! # The H4 Schur complement
//!
//! Lines of `J_S` (moments about B): `(S_i; m_i)`, `m_i = BC_i × S_i = h E1_i e × S_i`
//! (`e = (cos θ, sin θ, 0)`, i = 1..4) and `(0; S_Ck)` (k = 1, 2). With `[e]×` the cross
//! product matrix (`[e]×ᵀ c = c × e`) the Gram blocks of [`super::lcaa`] are
//!
//! - `M22 = P = Σ S_i S_iᵀ = A + B`, `A` the sum over the chains with `E1_i = −1`, `B`
//!   over those with `E1_i = +1` (the two pairs of parallel rods: chains 1-2 and 3-4);
//! - `M21 = h N [e]×ᵀ`, `N = Σ E1_i S_i S_iᵀ = B − A` (`M21 c = Σ S_i (m_i·c)` and
//!   `m_i·c = h E1_i S_i·(c × e)`);
//! - `M11 = h² [e]× P [e]×ᵀ + C`, `C = Σ S_Ck S_Ckᵀ`.
//!
//! So `S = M11 − M12 P⁻¹ M21 = C + h² [e]× (P − N P⁻¹ N) [e]×ᵀ`, and with `N = P − 2A`:
//! `P − N P⁻¹ N = 4A − 4A P⁻¹ A = 4 A P⁻¹ B` (four times the parallel sum of the two rod
//! pairs), hence
//!
//! `S = C + 4h² [e]× X [e]×ᵀ`, `X = A P⁻¹ B`.
//!
//! In the nacelle frame `(e, v × e, v)` (a rotation about v = z, which leaves the LCAA
//! equivariant) `e = (1, 0, 0)`, `[e]×ᵀ c = (0, c_z, −c_y)`, and `S_Ck` are horizontal:
//!
//! ```text
//!     | C_xx   C_xy            0        |
//! S = | C_xy   C_yy + 4h² X_zz  −4h² X_yz |
//!     | 0      −4h² X_yz        4h² X_yy  |
//! ```
//!
//! a tridiagonal matrix from three entries of `X` (rows y, z of `A` times `P⁻¹` times
//! columns y, z of `B`). Then `c̄ = −P⁻¹ M21 c = −h P⁻¹ (P − 2A) w = h (2 P⁻¹ A w − w)` with
//! `w = c × e = (0, c_z, −c_y)`, and the residuals are `S_i·(c̄ + h E1_i w)` (rods) and
//! `S_Ck·c` (constraint moments). Tested against the general formula of
//! [`super::lcaa`] (`h4_schur_is_the_general_schur_complement`).
//!
//! The kernel accepts a pose only where the fast path of [`super::lcaa`] applies (every
//! chain reaches, the directions are defined, `P` well conditioned, the smallest
//! eigenvalue of `S` separated, everything finite); the other poses take the general path
//! ([`super::lines::line_geometry`] and the Gram LCAA), lane by lane.

#[cfg(target_arch = "x86_64")]
use crate::lanes::{M4, F4};
pub(crate) use crate::lane_num::Num;
use crate::lane_num::dot3 as dot;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The constants of one robot and branch.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ctx {
    pub h: f64,
    /// `h E1_i`.
    pub he1: [f64; 4],
    /// `d E2_i`.
    pub de2: [f64; 4],
    pub rail_origins: [[f64; 3]; 4],
    pub rail_dirs: [[f64; 3]; 4],
    /// `M_i²`.
    pub l2: [f64; 4],
    pub branch: [f64; 4],
    pub u: [[f64; 3]; 4],
    /// `E1_i < 0` (the chain's rod is in `A`, else in `B`).
    pub neg: [bool; 4],
}

impl Ctx {
    pub fn new(model: &super::model::H4Model, u: &[nalgebra::Vector3<f64>; 4], branch: &[f64; 4]) -> Ctx {
        let v3 = |v: &nalgebra::Vector3<f64>| [v[0], v[1], v[2]];
        Ctx {
            h: model.h,
            he1: std::array::from_fn(|i| model.h * model.e1[i]),
            de2: std::array::from_fn(|i| model.d * model.e2[i]),
            rail_origins: std::array::from_fn(|i| v3(&model.rail_origins[i])),
            rail_dirs: std::array::from_fn(|i| v3(&model.rail_dirs[i])),
            l2: std::array::from_fn(|i| model.rod_lengths[i] * model.rod_lengths[i]),
            branch: *branch,
            u: std::array::from_fn(|i| v3(&u[i])),
            neg: std::array::from_fn(|i| model.e1[i] < 0.0),
        }
    }
}

/// Line geometry of a pose in the nacelle frame.
#[derive(Clone, Copy)]
pub(crate) struct Geo<T: Num> {
    /// `(sin θ, cos θ)`.
    pub sn: T,
    pub cs: T,
    /// Unit rod directions `S_i` (nacelle frame).
    pub s: [[T; 3]; 4],
    /// `S_C1`, `S_C2` (nacelle frame, horizontal: x, y).
    pub sc: [[T; 2]; 2],
    /// Accepted so far.
    pub ok: T::M,
}

/// The inverse kinematics and the directions `S_i`, `S_Ck` of `pose` (the expressions of
/// [`super::lines::line_geometry`], without the square roots of the singularity tests).
#[inline(always)]
pub(crate) fn geometry<T: Num>(k: &Ctx, pose: [T; 4]) -> Geo<T> {
    let p0 = pose[0];
    macro_rules! c {
        ($v:expr) => {
            p0.c($v)
        };
    }
    let (sn, cs) = pose[3].sin_cos();
    let mut ok = c!(0.0).le(c!(0.0));
    let tol2 = c!(super::lines::ZERO_RTOL * super::lines::ZERO_RTOL);
    let mut s = [[c!(0.0); 3]; 4];
    let mut w = [[c!(0.0); 3]; 4];
    let mut wn2 = [c!(0.0); 4];
    for i in 0..4 {
        let (o, z, u) = (k.rail_origins[i], k.rail_dirs[i], k.u[i]);
        let hx = c!(k.he1[i]);
        let b = [pose[0] + hx * cs, pose[1] + hx * sn + c!(k.de2[i]), pose[2]];
        let d = [b[0] - c!(o[0]), b[1] - c!(o[1]), b[2] - c!(o[2])];
        let dz = d[0] * c!(z[0]) + d[1] * c!(z[1]) + d[2] * c!(z[2]);
        let disc = dz * dz + c!(k.l2[i]) - (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        ok = T::and(ok, T::and(c!(0.0).le(disc), disc.lt(c!(f64::INFINITY))));
        let q = dz + c!(k.branch[i]) * disc.sqrt();
        let ab = [b[0] - (c!(o[0]) + q * c!(z[0])), b[1] - (c!(o[1]) + q * c!(z[1])), b[2] - (c!(o[2]) + q * c!(z[2]))];
        let m2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
        ok = T::and(ok, m2.gt(c!(0.0)));
        let f = c!(-1.0) / m2.sqrt();
        let sw = [ab[0] * f, ab[1] * f, ab[2] * f];
        s[i] = [cs * sw[0] + sn * sw[1], cs * sw[1] - sn * sw[0], sw[2]];
        w[i] = [ab[1] * c!(u[2]) - ab[2] * c!(u[1]), ab[2] * c!(u[0]) - ab[0] * c!(u[2]), ab[0] * c!(u[1]) - ab[1] * c!(u[0])];
        wn2[i] = w[i][0] * w[i][0] + w[i][1] * w[i][1] + w[i][2] * w[i][2];
        ok = T::and(ok, wn2[i].gt(tol2 * m2));
    }
    // S_Ck = unit((S_n,2k−1 × S_n,2k) × v): the horizontal part of w_a × w_b turned by
    // −90° (the positive factors 1/|w_a||w_b| of S_n do not change the direction)
    let mut sc = [[c!(0.0); 2]; 2];
    for (kk, o) in sc.iter_mut().enumerate() {
        let (a, b) = (w[2 * kk], w[2 * kk + 1]);
        let gx = a[1] * b[2] - a[2] * b[1];
        let gy = a[2] * b[0] - a[0] * b[2];
        let g2 = gx * gx + gy * gy;
        ok = T::and(ok, g2.gt(tol2 * wn2[2 * kk] * wn2[2 * kk + 1]));
        let f = c!(1.0) / g2.sqrt();
        let (x, y) = (gy * f, -(gx * f));
        *o = [cs * x + sn * y, cs * y - sn * x];
    }
    Geo { sn, cs, s, sc, ok }
}

/// Symmetric 3 × 3 as `[xx, xy, xz, yy, yz, zz]`.
type Sym<T> = [T; 6];

#[inline(always)]
fn sym_mul<T: Num>(m: &Sym<T>, v: [T; 3]) -> [T; 3] {
    [
        m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
        m[1] * v[0] + m[3] * v[1] + m[4] * v[2],
        m[2] * v[0] + m[4] * v[1] + m[5] * v[2],
    ]
}

/// The H4 Schur complement (module doc) of a pose's geometry.
#[derive(Clone, Copy)]
pub(crate) struct Schur<T: Num> {
    /// `S` (nacelle frame) as `[xx, xy, yy, yz, zz]` (`xz = 0`).
    pub s: [T; 5],
    /// `A` (the rods with `E1 = −1`) and `P⁻¹`.
    pub a: Sym<T>,
    pub pinv: Sym<T>,
    pub ok: T::M,
}

#[inline(always)]
pub(crate) fn schur<T: Num>(k: &Ctx, g: &Geo<T>) -> Schur<T> {
    let p0 = g.sn;
    macro_rules! c {
        ($v:expr) => {
            p0.c($v)
        };
    }
    let mut a = [c!(0.0); 6];
    let mut b = [c!(0.0); 6];
    for i in 0..4 {
        let s = g.s[i];
        let m = if k.neg[i] { &mut a } else { &mut b };
        m[0] = m[0] + s[0] * s[0];
        m[1] = m[1] + s[0] * s[1];
        m[2] = m[2] + s[0] * s[2];
        m[3] = m[3] + s[1] * s[1];
        m[4] = m[4] + s[1] * s[2];
        m[5] = m[5] + s[2] * s[2];
    }
    let p: Sym<T> = [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3], a[4] + b[4], a[5] + b[5]];
    // adjugate inverse when well conditioned (det vs (trace/3)³, as the general path)
    let adj = [
        p[3] * p[5] - p[4] * p[4],
        p[2] * p[4] - p[1] * p[5],
        p[1] * p[4] - p[2] * p[3],
        p[0] * p[5] - p[2] * p[2],
        p[1] * p[2] - p[0] * p[4],
        p[0] * p[3] - p[1] * p[1],
    ];
    let det = p[0] * adj[0] + p[1] * adj[1] + p[2] * adj[2];
    let t3 = (p[0] + p[3] + p[5]) * c!(1.0 / 3.0);
    let ok = T::and(g.ok, T::and(t3.gt(c!(0.0)), det.gt(c!(1e-6) * (t3 * t3 * t3))));
    let inv = c!(1.0) / det;
    let pinv: Sym<T> = [adj[0] * inv, adj[1] * inv, adj[2] * inv, adj[3] * inv, adj[4] * inv, adj[5] * inv];
    // rows y, z of A P⁻¹, times columns y, z of B
    let ty = sym_mul(&pinv, [a[1], a[3], a[4]]);
    let tz = sym_mul(&pinv, [a[2], a[4], a[5]]);
    let xyy = ty[0] * b[1] + ty[1] * b[3] + ty[2] * b[4];
    let xyz = ty[0] * b[2] + ty[1] * b[4] + ty[2] * b[5];
    let xzz = tz[0] * b[2] + tz[1] * b[4] + tz[2] * b[5];
    let h4 = c!(4.0 * k.h * k.h);
    let [u, v] = g.sc;
    let s = [
        u[0] * u[0] + v[0] * v[0],
        u[0] * u[1] + v[0] * v[1],
        (u[1] * u[1] + v[1] * v[1]) + h4 * xzz,
        -(h4 * xyz),
        h4 * xyy,
    ];
    Schur { s, a, pinv, ok }
}

/// One pose's (or four poses') LCAA values, as [`super::lcaa::Lcaa`].
#[derive(Clone, Copy)]
pub(crate) struct Out<T: Num> {
    pub complex: [T; 6],
    pub axis: [T; 6],
    pub pitch: T,
    pub eigenvalue: T,
    pub sigma: T,
    pub eigenvalues: [T; 3],
    pub ok: T::M,
}

/// A nacelle-frame vector in the world frame (turned by θ about z).
#[inline(always)]
fn world<T: Num>(sn: T, cs: T, v: [T; 3]) -> [T; 3] {
    [cs * v[0] - sn * v[1], sn * v[0] + cs * v[1], v[2]]
}

/// The fused LCAA of `pose`; `ok` false where the pose needs the general path.
#[inline(always)]
pub(crate) fn kernel<T: Num>(k: &Ctx, pose: [T; 4]) -> Out<T> {
    let g = geometry(k, pose);
    let sch = schur(k, &g);
    let p0 = pose[0];
    macro_rules! c {
        ($v:expr) => {
            p0.c($v)
        };
    }
    let mut ok = sch.ok;
    let [s00, s01, s11, s12, s22] = sch.s;
    // eigenvalues: the closed form of `super::lcaa` (s02 = 0)
    let p1 = s01 * s01 + s12 * s12;
    let q = (s00 + s11 + s22) * c!(1.0 / 3.0);
    let (d0, d1, d2) = (s00 - q, s11 - q, s22 - q);
    let p2 = d0 * d0 + d1 * d1 + d2 * d2 + c!(2.0) * p1;
    let p = (p2 * c!(1.0 / 6.0)).sqrt();
    ok = T::and(ok, T::and(p.gt(c!(0.0)), p.lt(c!(f64::INFINITY))));
    let ip = c!(1.0) / p;
    let (b00, b11, b22, b01, b12) = (d0 * ip, d1 * ip, d2 * ip, s01 * ip, s12 * ip);
    let r = (b00 * (b11 * b22 - b12 * b12) - b01 * b01 * b22) * c!(0.5);
    let r = T::sel(r.lt(c!(-1.0)), c!(-1.0), T::sel(r.gt(c!(1.0)), c!(1.0), r));
    // Newton on β³ − 3β − 2r from the left of the smallest root (see `super::lcaa`)
    let mut beta = c!(-1.0) - ((c!(1.0) - r) * c!(2.0 / 3.0)).sqrt();
    let mut active = c!(0.0).le(c!(0.0));
    for _ in 0..12 {
        let bb = beta * beta;
        let fp = c!(3.0) * (bb - c!(1.0));
        let f = (bb - c!(3.0)) * beta - c!(2.0) * r;
        active = T::and(active, fp.gt(c!(0.0)));
        let d = f / fp;
        beta = T::sel(active, beta - d, beta);
        active = T::and(active, d.abs().gt(c!(4.0 * f64::EPSILON)));
        if !T::any(active) {
            break;
        }
    }
    let disc = (c!(12.0) - c!(3.0) * beta * beta).max_(c!(0.0)).sqrt();
    let l_min = q + p * beta;
    let l_max = q + p * (c!(0.5) * (disc - beta));
    let l_mid = c!(3.0) * q - l_max - l_min;
    let scale = l_max.abs().max_(l_min.abs()).max_(c!(f64::MIN_POSITIVE));
    ok = T::and(ok, (l_mid - l_min).gt(c!(1e-4) * scale));
    // eigenvector: the longest cross product of two rows of S − λ_min I
    let (a00, a11, a22) = (s00 - l_min, s11 - l_min, s22 - l_min);
    let cands = [
        [s01 * s12, -(a00 * s12), a00 * a11 - s01 * s01],
        [s01 * a22, -(a00 * a22), a00 * s12],
        [a11 * a22 - s12 * s12, -(s01 * a22), s01 * s12],
    ];
    let mut best = cands[0];
    let mut bn = dot(&best, &best);
    for cd in &cands[1..] {
        let m = dot(cd, cd);
        let gt = m.gt(bn);
        best = [T::sel(gt, cd[0], best[0]), T::sel(gt, cd[1], best[1]), T::sel(gt, cd[2], best[2])];
        bn = T::sel(gt, m, bn);
    }
    let n = bn.sqrt();
    ok = T::and(ok, T::and(n.gt(c!(0.0)), n.lt(c!(f64::INFINITY))));
    let inv_n = c!(1.0) / n;
    let cn = [best[0] * inv_n, best[1] * inv_n, best[2] * inv_n];
    // c̄ = h (2 P⁻¹ A w − w), w = c × e
    let w = [c!(0.0), cn[2], -cn[1]];
    let y = sym_mul(&sch.pinv, sym_mul(&sch.a, w));
    let hh = c!(k.h);
    let cb = [hh * (c!(2.0) * y[0]), hh * (c!(2.0) * y[1] - w[1]), hh * (c!(2.0) * y[2] - w[2])];
    // λ = F(χ) from the residuals
    let wp = [cb[0], cb[1] + hh * w[1], cb[2] + hh * w[2]];
    let wm = [cb[0], cb[1] - hh * w[1], cb[2] - hh * w[2]];
    let mut f = c!(0.0);
    for i in 0..4 {
        let (s, t) = (g.s[i], if k.neg[i] { wm } else { wp });
        let r = s[0] * t[0] + s[1] * t[1] + s[2] * t[2];
        f = f + r * r;
    }
    for sc in &g.sc {
        let r = sc[0] * cn[0] + sc[1] * cn[1];
        f = f + r * r;
    }
    ok = T::and(ok, f.lt(c!(f64::INFINITY)));
    // back to the world frame; sign rule (largest |c_k| positive, first index on ties)
    let (sn, cs) = (g.sn, g.cs);
    let (mut cw, mut cbw) = (world(sn, cs, cn), world(sn, cs, cb));
    let mut lead = cw[0];
    let mut la = cw[0].abs();
    for cj in &cw[1..] {
        let gt = cj.abs().gt(la);
        lead = T::sel(gt, *cj, lead);
        la = T::sel(gt, cj.abs(), la);
    }
    let flip = lead.lt(c!(0.0));
    for j in 0..3 {
        cw[j] = T::sel(flip, -cw[j], cw[j]);
        cbw[j] = T::sel(flip, -cbw[j], cbw[j]);
    }
    let pitch = dot(&cw, &cbw) / dot(&cw, &cw);
    Out {
        complex: [cw[0], cw[1], cw[2], cbw[0], cbw[1], cbw[2]],
        axis: [cw[0], cw[1], cw[2], cbw[0] - pitch * cw[0], cbw[1] - pitch * cw[1], cbw[2] - pitch * cw[2]],
        pitch,
        eigenvalue: f,
        sigma: f.sqrt(),
        eigenvalues: [l_min, l_mid, l_max],
        ok,
    }
}

/// Eight poses: two [`F4`] registers side by side (two independent dependency chains for
/// the out-of-order core; each lane is still the scalar path, operation for operation).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub(crate) struct F8(pub [F4; 2]);

#[cfg(target_arch = "x86_64")]
macro_rules! f8_binop {
    ($tr:ident, $f:ident) => {
        impl $tr for F8 {
            type Output = F8;
            #[inline(always)]
            fn $f(self, o: F8) -> F8 {
                F8([self.0[0].$f(o.0[0]), self.0[1].$f(o.0[1])])
            }
        }
    };
}
#[cfg(target_arch = "x86_64")]
f8_binop!(Add, add);
#[cfg(target_arch = "x86_64")]
f8_binop!(Sub, sub);
#[cfg(target_arch = "x86_64")]
f8_binop!(Mul, mul);
#[cfg(target_arch = "x86_64")]
f8_binop!(Div, div);

#[cfg(target_arch = "x86_64")]
impl Neg for F8 {
    type Output = F8;
    #[inline(always)]
    fn neg(self) -> F8 {
        F8([-self.0[0], -self.0[1]])
    }
}

#[cfg(target_arch = "x86_64")]
impl Num for F8 {
    type M = [M4; 2];
    #[inline(always)]
    fn c(self, v: f64) -> F8 {
        let x = self.0[0].splat_like(v);
        F8([x, x])
    }
    #[inline(always)]
    fn sqrt(self) -> F8 {
        F8([self.0[0].sqrt(), self.0[1].sqrt()])
    }
    #[inline(always)]
    fn abs(self) -> F8 {
        F8([self.0[0].abs(), self.0[1].abs()])
    }
    #[inline(always)]
    fn gt(self, o: F8) -> [M4; 2] {
        [self.0[0].gt(o.0[0]), self.0[1].gt(o.0[1])]
    }
    #[inline(always)]
    fn lt(self, o: F8) -> [M4; 2] {
        [self.0[0].lt(o.0[0]), self.0[1].lt(o.0[1])]
    }
    #[inline(always)]
    fn le(self, o: F8) -> [M4; 2] {
        [self.0[0].le(o.0[0]), self.0[1].le(o.0[1])]
    }
    #[inline(always)]
    fn sel(m: [M4; 2], a: F8, b: F8) -> F8 {
        F8([m[0].select(a.0[0], b.0[0]), m[1].select(a.0[1], b.0[1])])
    }
    #[inline(always)]
    fn and(a: [M4; 2], b: [M4; 2]) -> [M4; 2] {
        [a[0].and(b[0]), a[1].and(b[1])]
    }
    #[inline(always)]
    fn any(m: [M4; 2]) -> bool {
        m[0].or(m[1]).bits() != 0
    }
    #[inline(always)]
    fn sin_cos(self) -> (F8, F8) {
        let (s0, c0) = crate::lanes::sin_cos4(self.0[0]);
        let (s1, c1) = crate::lanes::sin_cos4(self.0[1]);
        (F8([s0, s1]), F8([c0, c1]))
    }
}

/// Half `h` (poses `4h .. 4h + 4`) of an eight-pose result.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn half(o: &Out<F8>, h: usize) -> Out<F4> {
    Out {
        complex: o.complex.map(|x| x.0[h]),
        axis: o.axis.map(|x| x.0[h]),
        pitch: o.pitch.0[h],
        eigenvalue: o.eigenvalue.0[h],
        sigma: o.sigma.0[h],
        eigenvalues: o.eigenvalues.map(|x| x.0[h]),
        ok: o.ok[h],
    }
}
