//! Kinematic accuracy: the worst-case error bound of Su et al. (2001) §5 (Eqs. 47-53) and
//! Monte Carlo estimates, for cable robots and H4 robots (chapter §3, Eqs. 13-14, 34).
//!
//! Derivations: `docs/derivations/accuracy_control.md` §2; the pure-numpy oracle is
//! `tests/reference/accuracy.py`.
//!
//! **Cable robot, linear error model** (Eqs. 49-51, reconstructed). Commanded lengths are
//! the straight-line IK of the nominal geometry at the nominal pose. Real cable i is longer
//! by `δl_i`, real joint centres are `a_i + δa_i` (world) and `b_i + δb_i` (platform frame).
//! Linearising `|p + R (b_i + δb_i) − a_i − δa_i| = l_i + δl_i`:
//! `J_l δx + D δp = δl` with `D_i = [u_iᵀ R (δb_i), −u_iᵀ (δa_i)]`, so
//! `δx = J_l⁻¹ δl + J_p δp`, `J_p = −J_l⁻¹ D` (Eq. 51), `δx = [δp_xyz; φ]` with φ the small
//! rotation vector in the world frame (`R_actual = exp([φ]×) R`). The worst case over error
//! signs (Eq. 49 read as a bound) is, per component k,
//! `E_k = Σ_i |J_l⁻¹|_ki δl_i + Σ_j |J_p|_kj δp_j`. For m > 6 cables `J_l⁻¹` is the
//! pseudo-inverse `(J_lᵀ J_l)⁻¹ J_lᵀ` (least-squares pose).
//!
//! **H4, linear error model**: differentiating `|P_i + q_i z_i − B_i(X)|² = M_i²` gives
//! `J_x δX = diag(J_q) δq + diag(M) δM + blockdiag(A_iB_iᵀ) δP` (Eq. 34), hence
//! `δX = J_x⁻¹ [...]`.
//!
//! **Monte Carlo**: samples are generated here from a seed with a counter-based generator
//! (SplitMix64 keyed by `(seed, sample index)`), so sample k is the same whatever the
//! thread count or chunking; method "fk" solves the exact straight-line (resp. closure)
//! forward kinematics of the perturbed robot by Newton from the nominal pose; for 6 cables
//! from the first-order solution instead, two Newton steps whose Taylor-remainder bound
//! replaces a confirming residual evaluation, four samples per AVX2 register (each lane
//! bitwise the scalar path), Newton from the nominal pose when the bound misses.

use crate::lane_num::{dot3, Num};
use crate::batch::{self, rows_of, Done, Exec, Fixed, Flat, Index, RowInput, Threads};
use crate::cable::kinematics::{inverse_kinematics, jacobian_into, CableData};
use crate::cable::CableModel;
use crate::error::{check_finite, Error, Result};
use crate::geometry::rotation_zyx;
use crate::h4::kinematics::{ball_joint, ball_joint_dtheta, inverse_kinematics as h4_ik};
use crate::h4::H4Model;
use crate::small;
use crate::status::Status;
#[cfg(target_arch = "x86_64")]
use crate::lanes::F4;
use nalgebra::{DMatrix, Matrix3, Matrix4, Matrix6, Rotation3, Vector3, Vector4, Vector6};

/// Reciprocal-condition threshold (estimated as 1/(‖J‖₁‖J⁻¹‖₁)) under which a Jacobian is
/// treated as singular.
pub const RCOND_MIN: f64 = 1e-12;

// ---------------------------------------------------------------------------------------
// counter-based random numbers
// ---------------------------------------------------------------------------------------

#[inline]
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random stream of one Monte Carlo sample: SplitMix64 started from a hash of
/// `(seed, index)`. Deterministic and independent of the thread count.
#[derive(Debug, Clone)]
pub struct SampleRng {
    state: u64,
}

/// Layers of the ziggurat ([`SampleRng::normal`]).
const ZIG_C: usize = 256;
/// Start of the tail, `x₁ = R`, and the common area `V` of the 256 layers of
/// `f(x) = exp(−x²/2)` (Marsaglia & Tsang 2000; the layout of Doornik 2005, "An improved
/// ziggurat method to generate normal random samples", ZIGNOR): `V = R f(R) + ∫_R^∞ f`,
/// and `R` is the root that makes the top layer's area `x_{C−1}(1 − f(x_{C−1}))` equal
/// `V` (solved to 40 digits with mpmath: R = 3.6541528853610087716, V =
/// 4.9286732339746553474e-3; the f64 recursion reproduces the top area to 1e-13).
const ZIG_R: f64 = 3.654_152_885_361_008_8;
const ZIG_V: f64 = 4.928_673_233_974_655_3e-3;

/// Layer edges `x_i` (x_0 = V/f(R) for the base strip with the tail, x_1 = R, x_C = 0),
/// ratios `x_{i+1}/x_i` and heights `f(x_i)` of the ziggurat, computed once.
struct Zig {
    x: [f64; ZIG_C + 1],
    ratio: [f64; ZIG_C],
    f: [f64; ZIG_C + 1],
    /// `[x_i, ratio_i]` side by side: one 16-byte load per lane in [`fill_normal4`].
    x_ratio: [[f64; 2]; ZIG_C],
}

fn zig() -> &'static Zig {
    static Z: std::sync::OnceLock<Zig> = std::sync::OnceLock::new();
    Z.get_or_init(|| {
        let mut x = [0.0f64; ZIG_C + 1];
        let mut f = (-0.5 * ZIG_R * ZIG_R).exp();
        x[0] = ZIG_V / f;
        x[1] = ZIG_R;
        for i in 2..ZIG_C {
            x[i] = (-2.0 * (ZIG_V / x[i - 1] + f).ln()).sqrt();
            f = (-0.5 * x[i] * x[i]).exp();
        }
        x[ZIG_C] = 0.0;
        let ratio = std::array::from_fn(|i| x[i + 1] / x[i]);
        let f = std::array::from_fn(|i| (-0.5 * x[i] * x[i]).exp());
        let x_ratio = std::array::from_fn(|i| [x[i], ratio[i]]);
        Zig { x, ratio, f, x_ratio }
    })
}

/// The bits of 1.0 and 2⁻⁵² of [`SampleRng::layer_and_sign`].
const ONE_BITS: u64 = 0x3FF0_0000_0000_0000;
const HALF_ULP: f64 = 1.0 / (1u64 << 52) as f64;

impl SampleRng {
    /// Stream of sample `index` for `seed`.
    pub fn new(seed: u64, index: u64) -> Self {
        let mut s = seed ^ 0x5851_F42D_4C95_7F2D;
        let a = splitmix64(&mut s);
        let mut t = a ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let state = splitmix64(&mut t);
        SampleRng { state }
    }
    /// Uniform in the open interval (0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        ((splitmix64(&mut self.state) >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }
    /// Standard normal by the ziggurat method (Marsaglia & Tsang 2000 in Doornik's ZIGNOR
    /// form, 256 layers): one 64-bit draw gives the layer (its low 8 bits) and a uniform
    /// on (−1, 1) (its high 52 bits, independent of the layer bits, which ZIGNOR
    /// requires); ≈ 98.5 % of draws return from the rectangle test with one multiply, the
    /// wedges (one exponential against the tabulated layer heights) and the tail
    /// (|z| > R, Marsaglia's exponential method) are exact. About ten times cheaper than
    /// Box–Muller's logarithm, square root and sine/cosine.
    #[inline(always)]
    pub fn normal(&mut self) -> f64 {
        let z = zig();
        let (i, u) = self.layer_and_sign();
        if u.abs() < z.ratio[i] {
            return u * z.x[i];
        }
        self.normal_rare(z, i, u)
    }

    /// `out[j] = σ_j · (a draw of dist)` for the standard deviations `sig` (the draws of
    /// [`Distribution::draw`] in order; the ziggurat's table fetched once).
    #[inline]
    pub fn fill(&mut self, dist: Distribution, sig: &[f64], out: &mut [f64]) {
        match dist {
            Distribution::Normal => {
                let z = zig();
                for (x, s) in out.iter_mut().zip(sig) {
                    let (i, u) = self.layer_and_sign();
                    let v = if u.abs() < z.ratio[i] { u * z.x[i] } else { self.normal_rare(z, i, u) };
                    *x = *s * v;
                }
            }
            Distribution::Uniform => {
                for (x, s) in out.iter_mut().zip(sig) {
                    *x = dist.draw(self, *s);
                }
            }
        }
    }

    /// One 64-bit draw split into a ziggurat layer (low 8 bits) and a uniform on (−1, 1)
    /// (high 52 bits `h`: `v = 1 + h 2⁻⁵²` by the exponent bits of 1, then
    /// `2 (v − 1.5) + 2⁻⁵² = (2h + 1) 2⁻⁵² − 1`, every operation exact: the 2⁵² values are
    /// symmetric about 0).
    #[inline(always)]
    fn layer_and_sign(&mut self) -> (usize, f64) {
        let bits = splitmix64(&mut self.state);
        let i = (bits & (ZIG_C as u64 - 1)) as usize;
        let v = f64::from_bits((bits >> 12) | ONE_BITS);
        (i, (v - 1.5) * 2.0 + HALF_ULP)
    }

    /// The rest of [`SampleRng::normal`] after a draw `(i, u)` missed the rectangle of its
    /// layer (≈ 1.2 % of draws): the tail or wedge test, then new draws until one is
    /// accepted. Out of line, so that the common path stays a few instructions.
    #[cold]
    #[inline(never)]
    fn normal_rare(&mut self, z: &Zig, mut i: usize, mut u: f64) -> f64 {
        loop {
            if i == 0 {
                // the tail beyond R, on the side of u's sign
                loop {
                    let x = self.uniform().ln() / ZIG_R;
                    let y = self.uniform().ln();
                    if -2.0 * y >= x * x {
                        return if u < 0.0 { x - ZIG_R } else { ZIG_R - x };
                    }
                }
            }
            // the wedge of layer i: accept a height uniform between the layer's edges
            // f(x_i) < f(x_{i+1}) under the density f(x)
            let x = u * z.x[i];
            let fx = (-0.5 * x * x).exp();
            if z.f[i + 1] + self.uniform() * (z.f[i] - z.f[i + 1]) < fx {
                return x;
            }
            (i, u) = self.layer_and_sign();
            if u.abs() < z.ratio[i] {
                return u * z.x[i];
            }
        }
    }
}

/// Error distribution of a Monte Carlo run (both with the given standard deviation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Distribution {
    /// Gaussian N(0, σ²).
    Normal,
    /// Uniform on (−√3 σ, √3 σ) (standard deviation σ).
    Uniform,
}

impl Distribution {
    #[inline(always)]
    fn draw(self, rng: &mut SampleRng, sigma: f64) -> f64 {
        match self {
            Distribution::Normal => sigma * rng.normal(),
            Distribution::Uniform => sigma * 3f64.sqrt() * (2.0 * rng.uniform() - 1.0),
        }
    }
}

/// How a Monte Carlo sample is mapped to a pose error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum McMethod {
    /// Through the linear error model (one matrix-vector product).
    Linear,
    /// Exact forward kinematics of the perturbed robot (Newton from the nominal pose).
    Fk,
}

// ---------------------------------------------------------------------------------------
// cable robot: error Jacobians
// ---------------------------------------------------------------------------------------

/// `J_l⁻¹` (6 × m, row-major into `out`) of the pose last passed to IK; inverse for m = 6,
/// pseudo-inverse `(JᵀJ)⁻¹Jᵀ` for m > 6. Returns [`Status::Singular`] when J is singular.
fn jl_inverse(data: &CableData, m: usize, jac: &mut [f64], out: &mut [f64]) -> Status {
    jacobian_into(data, jac);
    if jac.iter().any(|v| !v.is_finite()) {
        return Status::Singular;
    }
    // reciprocal condition estimate with the entrywise 1-norm (a proxy of ‖J‖‖J⁻¹‖)
    if m == 6 {
        let j6 = Matrix6::from_row_slice(jac);
        return match j6.try_inverse() {
            Some(i) => {
                let rc = 1.0 / (j6.lp_norm(1).max(1e-300) * i.lp_norm(1));
                if !(rc > RCOND_MIN) || i.iter().any(|v| !v.is_finite()) {
                    return Status::Singular;
                }
                for k in 0..6 {
                    for c in 0..6 {
                        out[k * 6 + c] = i[(k, c)];
                    }
                }
                Status::Ok
            }
            None => Status::Singular,
        };
    }
    let inv = {
        let j = DMatrix::from_row_slice(m, 6, jac);
        let jtj = j.transpose() * &j;
        match jtj.clone().try_inverse() {
            Some(i) => {
                let rc = 1.0 / (jtj.lp_norm(1).max(1e-300) * i.lp_norm(1));
                if !(rc > RCOND_MIN * RCOND_MIN) || i.iter().any(|v| !v.is_finite()) {
                    return Status::Singular;
                }
                i * j.transpose()
            }
            None => return Status::Singular,
        }
    };
    for k in 0..6 {
        for i in 0..m {
            out[k * m + i] = inv[(k, i)];
        }
    }
    Status::Ok
}

/// Tolerances of the cable bound: per cable length tolerance (m,), per-coordinate anchor
/// tolerances (m × 3, row-major) of the platform (platform frame) and base (world) anchors.
#[derive(Debug, Clone, PartialEq)]
pub struct CableTolerances {
    pub dl: Vec<f64>,
    pub dp_platform: Vec<f64>,
    pub dp_base: Vec<f64>,
}

impl CableTolerances {
    fn check(&self, m: usize) -> Result<()> {
        for (name, v, k) in [("dl", &self.dl, m), ("dp_platform", &self.dp_platform, 3 * m), ("dp_base", &self.dp_base, 3 * m)] {
            if v.len() != k {
                return Err(Error::shape(name, format!("({k},)"), &[v.len()]));
            }
            check_finite(name, v)?;
            if v.iter().any(|x| *x < 0.0) {
                return Err(Error::Invalid(format!("{name}: tolerances must be >= 0")));
            }
        }
        Ok(())
    }
}

crate::row_outputs! {
    /// Output of [`cable_bound_into`]: (N, 6) arrays (NaN where the status is not OK).
    pub struct CableBoundOut / CableBound () {
        /// Worst case `from_lengths + from_anchors` (m, rad).
        worst: f64 = [6],
        /// `Σ_i |J_l⁻¹|_ki dl_i`.
        from_lengths: f64 = [6],
        /// `Σ_j |J_p|_kj dp_j`.
        from_anchors: f64 = [6],
    }
}

/// Per-thread scratch of the cable accuracy kernels.
struct CableScratch {
    data: CableData,
    jac: Vec<f64>,
    jinv: Vec<f64>,
    anchor: Vec<f64>,
}

impl CableScratch {
    fn new(model: &CableModel) -> Self {
        let m = model.n_cables();
        CableScratch { data: CableData::new(model), jac: vec![0.0; 6 * m], jinv: vec![0.0; 6 * m], anchor: Vec::with_capacity(m) }
    }
}

/// Worst-case bound of one pose (Su Eq. 49 with Eqs. 50-51); writes the two parts.
fn cable_bound_one(
    model: &CableModel,
    s: &mut CableScratch,
    pose: &[f64; 6],
    tol: &CableTolerances,
    from_l: &mut [f64],
    from_p: &mut [f64],
) -> Status {
    let m = model.n_cables();
    let st = inverse_kinematics(model, &mut s.data, pose);
    if st != Status::Ok {
        return st;
    }
    let st = jl_inverse(&s.data, m, &mut s.jac, &mut s.jinv);
    if st != Status::Ok {
        return st;
    }
    // per-cable anchor weight: Σ_c |(Rᵀu_i)_c| dpp_ic + Σ_c |u_ic| dpb_ic  (|D| row sums),
    // the same for every output component k: computed once per cable
    let rt = s.data.rot.transpose();
    s.anchor.clear();
    for i in 0..m {
        let u = s.data.u[i];
        let ur = rt * u;
        let mut anchor = 0.0;
        for c in 0..3 {
            anchor += ur[c].abs() * tol.dp_platform[3 * i + c] + u[c].abs() * tol.dp_base[3 * i + c];
        }
        s.anchor.push(anchor);
    }
    for k in 0..6 {
        let (mut a, mut b) = (0.0, 0.0);
        for i in 0..m {
            let w = s.jinv[k * m + i].abs();
            a += w * tol.dl[i];
            b += w * s.anchor[i];
        }
        // the bound is linear in the tolerances: a sum beyond the float range has no
        // finite answer, and is reported, never returned as inf with status OK
        if !(a + b).is_finite() {
            return Status::OutOfBounds;
        }
        from_l[k] = a;
        from_p[k] = b;
    }
    Status::Ok
}

/// Worst-case accuracy bound of `(N, 6)` poses into caller buffers, Su et al. Eqs.
/// (49)-(51). Rows that are non-finite get [`Status::InvalidInput`], singular Jacobians
/// [`Status::Singular`], a bound beyond the float range (absurd tolerances)
/// [`Status::OutOfBounds`]; their outputs are NaN.
pub fn cable_bound_into(exec: &Exec<'_>, model: &CableModel, poses: &[f64], tol: &CableTolerances, out: CableBoundOut<'_>, status: &mut [u8]) -> Result<Done> {
    tol.check(model.n_cables())?;
    let input = Fixed::<6>::new("poses", poses)?;
    batch::run(exec, &input, out, status, || CableScratch::new(model), |s, pose, mut o| {
        let mut fl = [0.0; 6];
        let mut fp = [0.0; 6];
        let st = cable_bound_one(model, s, pose, tol, &mut fl, &mut fp);
        let ok = st == Status::Ok;
        for k in 0..6 {
            o.worst[k] = if ok { fl[k] + fp[k] } else { f64::NAN };
            o.from_lengths[k] = if ok { fl[k] } else { f64::NAN };
            o.from_anchors[k] = if ok { fp[k] } else { f64::NAN };
        }
        st
    })
}

/// Worst-case accuracy bound of `N` poses (row-major `(N, 6)`); see [`cable_bound_into`].
pub fn cable_bound_batch(model: &CableModel, poses: &[f64], tol: &CableTolerances, threads: Threads) -> Result<CableBound> {
    let n = rows_of("poses", poses, 6)?;
    tol.check(model.n_cables())?;
    let mut b = CableBound::alloc(n)?;
    let (v, st) = b.view();
    cable_bound_into(&threads.into(), model, poses, tol, v, st)?;
    Ok(b)
}

// ---------------------------------------------------------------------------------------
// cable robot: Newton forward kinematics of the straight-line model
// ---------------------------------------------------------------------------------------

/// Result of [`cable_fk_newton`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkOut {
    pub p: Vector3<f64>,
    pub rot: Matrix3<f64>,
    /// max |residual| (m).
    pub residual: f64,
    pub iterations: usize,
    pub status: Status,
}

/// Straight-line FK by Newton (Gauss-Newton for m > 6): solves `|p + R b_i − a_i| = L_i`
/// from `(p0, R0)`, updating `p += δp`, `R ← exp([φ]×) R` (no Euler singularity). Stops
/// when max |residual| ≤ `1e-13 · scale` (scale = max(1, max L)); converged when
/// ≤ `1e-9 · scale`; at most `max_iter` iterations.
#[allow(clippy::too_many_arguments)]
pub fn cable_fk_newton(
    base: &[Vector3<f64>],
    platform: &[Vector3<f64>],
    lengths: &[f64],
    p0: Vector3<f64>,
    r0: Matrix3<f64>,
    max_iter: usize,
) -> FkOut {
    let m = base.len().min(platform.len()).min(lengths.len());
    let scale = lengths.iter().fold(1.0f64, |s, v| s.max(v.abs()));
    let mut p = p0;
    let mut rot = r0;
    let mut it = 0;
    let mut rmax;
    loop {
        let mut jtj = Matrix6::<f64>::zeros();
        let mut jtr = Vector6::<f64>::zeros();
        let mut j6 = Matrix6::<f64>::zeros();
        let mut r6 = Vector6::<f64>::zeros();
        rmax = 0.0f64;
        let mut bad = false;
        for i in 0..m {
            let rb = rot * platform[i];
            let l = p + rb - base[i];
            let nl = l.norm();
            if !(nl > 0.0) || !nl.is_finite() {
                bad = true;
                break;
            }
            let u = l / nl;
            let c = rb.cross(&u);
            let res = nl - lengths[i];
            rmax = rmax.max(res.abs());
            let row = Vector6::new(u.x, u.y, u.z, c.x, c.y, c.z);
            if m == 6 {
                j6.set_row(i, &row.transpose());
                r6[i] = res;
            } else {
                jtj += row * row.transpose();
                jtr += row * res;
            }
        }
        if bad || !rmax.is_finite() {
            return FkOut { p, rot, residual: f64::NAN, iterations: it, status: Status::Singular };
        }
        if rmax <= 1e-13 * scale || it >= max_iter {
            break;
        }
        let step = if m == 6 { j6.lu().solve(&(-r6)) } else { jtj.cholesky().map(|c| c.solve(&(-jtr))) };
        let d = match step {
            Some(d) if d.iter().all(|v| v.is_finite()) => d,
            _ => return FkOut { p, rot, residual: rmax, iterations: it, status: Status::Singular },
        };
        p += Vector3::new(d[0], d[1], d[2]);
        rot = Rotation3::new(Vector3::new(d[3], d[4], d[5])).into_inner() * rot;
        it += 1;
    }
    let status = if rmax <= 1e-9 * scale { Status::Ok } else { Status::NotConverged };
    FkOut { p, rot, residual: rmax, iterations: it, status }
}

/// A 3 × 3 matrix as rows (stack, no nalgebra wrapper).
type Rows3 = [[f64; 3]; 3];

#[inline(always)]
fn rows_of_matrix(m: &Matrix3<f64>) -> Rows3 {
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// Straight-line FK of a 6-cable robot near a pose whose Jacobian inverse `jinv` (6 × 6,
/// row-major, world-frame rotation coordinates as in [`cable_fk_newton`]) is known: one
/// chord step `x₁ = x₀ − J₀⁻¹ r(x₀)` from `(p0, r0)`, then [`cable_fk6_newton`] (at most
/// `max_newton` bounded Newton steps, then [`cable_fk_newton`] if they have not met its
/// stopping test).
pub fn cable_fk_chord6(
    base: &[Vector3<f64>],
    platform: &[Vector3<f64>],
    lengths: &[f64],
    p0: Vector3<f64>,
    r0: Matrix3<f64>,
    jinv: &[f64],
    max_newton: usize,
) -> FkOut {
    let m = base.len().min(platform.len()).min(lengths.len());
    if m != 6 || jinv.len() != 36 {
        return cable_fk_newton(base, platform, lengths, p0, r0, 50);
    }
    let a: [[f64; 3]; 6] = std::array::from_fn(|i| base[i].into());
    let b: [[f64; 3]; 6] = std::array::from_fn(|i| platform[i].into());
    let len: [f64; 6] = std::array::from_fn(|i| lengths[i]);
    let rot = rows_of_matrix(&r0);
    let p = [p0.x, p0.y, p0.z];
    let r: [f64; 6] = std::array::from_fn(|i| {
        let rb = mat_vec(&rot, &b[i]);
        norm3(&[p[0] + rb[0] - a[i][0], p[1] + rb[1] - a[i][1], p[2] + rb[2] - a[i][2]]) - len[i]
    });
    let d: [f64; 6] = std::array::from_fn(|k| -(0..6).map(|i| jinv[6 * k + i] * r[i]).sum::<f64>());
    let p = [p[0] + d[0], p[1] + d[1], p[2] + d[2]];
    let rot = mat_mul(&exp_so3(&[d[3], d[4], d[5]]), &rot);
    cable_fk6_newton(&a, &b, &len, &p, &rot, max_newton)
}

/// Straight-line FK `|p + R b_i − a_i| = L_i` of a 6-cable robot by Newton steps (exact
/// Jacobian, stack LU with partial pivoting) from `(p, R)`, each stopped by a bound rather
/// than by another residual evaluation: along the step `t ↦ (p + t δp, exp(t[φ]×) R)` the
/// cable vector `l_i(t)` has `|l_i'| ≤ |δp| + |φ| s`, `|l_i''| ≤ |φ|² s` (`s = max |b_i|`),
/// so Taylor's remainder gives, for the new pose,
/// `|r_i| ≤ |r + J d|_i + ½ (|φ|² s + (|δp| + |φ| s)² / (min_i |l_i| − |δp| − |φ| s))`
/// ([`step_bound`]); the step is accepted as converged when that bound is ≤ the stopping
/// tolerance `1e-13 · scale` of [`cable_fk_newton`] (scale = max(1, max L)), and
/// [`FkOut::residual`] is then the bound. A pose whose evaluated residual already meets
/// the tolerance is returned as is. After `max_newton` steps without that (or a singular /
/// non-finite step), [`cable_fk_newton`] continues from the last pose.
#[allow(clippy::needless_range_loop)]
pub fn cable_fk6_newton(a: &[[f64; 3]; 6], b: &[[f64; 3]; 6], len: &[f64; 6], p: &[f64; 3], rot: &Rows3, max_newton: usize) -> FkOut {
    let tol = 1e-13 * len.iter().fold(1.0f64, |s, v| s.max(v.abs()));
    let s = anchor_reach(b);
    let (mut p, mut rot) = (*p, *rot);
    for it in 0..max_newton {
        let ev = residual_rows(a, b, len, &p, &rot);
        let rmax = ev.r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if !(rmax.is_finite() && ev.lmin > 0.0) {
            break;
        }
        if rmax <= tol {
            return fk_out(&p, &rot, rmax, it, Status::Ok);
        }
        let step = match small::solve6(ev.j, ev.r) {
            Some(x) if x.iter().all(|v| v.is_finite()) => x,
            _ => break,
        };
        let bound = step_bound(&ev, &step, s, f64::INFINITY);
        p = [p[0] + step[0], p[1] + step[1], p[2] + step[2]];
        rot = mat_mul(&exp_so3(&[step[3], step[4], step[5]]), &rot);
        if bound <= tol {
            return fk_out(&p, &rot, bound, it + 1, Status::Ok);
        }
    }
    let base: [Vector3<f64>; 6] = std::array::from_fn(|i| a[i].into());
    let plat: [Vector3<f64>; 6] = std::array::from_fn(|i| b[i].into());
    let start = fk_out(&p, &rot, 0.0, 0, Status::Ok);
    cable_fk_newton(&base, &plat, len, start.p, start.rot, 50)
}

fn fk_out(p: &[f64; 3], rot: &Rows3, residual: f64, iterations: usize, status: Status) -> FkOut {
    FkOut {
        p: Vector3::new(p[0], p[1], p[2]),
        rot: Matrix3::new(rot[0][0], rot[0][1], rot[0][2], rot[1][0], rot[1][1], rot[1][2], rot[2][0], rot[2][1], rot[2][2]),
        residual,
        iterations,
        status,
    }
}

// The 6-cable FK kernels below are written once for one sample (`f64`) and four (`F4`,
// one sample per lane) over `crate::lane_num::Num`.

// The generic kernels below use loops, not closures: a closure would not inherit the
// AVX2 target feature of its caller, and the lane operations inside it would be calls.

#[inline(always)]
fn mat_vec<T: Num>(m: &[[T; 3]; 3], v: &[T; 3]) -> [T; 3] {
    let mut out = *v;
    for r in 0..3 {
        out[r] = m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2];
    }
    out
}

#[inline(always)]
fn mat_mul<T: Num>(a: &[[T; 3]; 3], b: &[[T; 3]; 3]) -> [[T; 3]; 3] {
    let mut out = *b;
    for r in 0..3 {
        for c in 0..3 {
            out[r][c] = a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c];
        }
    }
    out
}

#[inline(always)]
fn norm3<T: Num>(v: &[T; 3]) -> T {
    dot3(v, v).sqrt()
}

/// `s = max_i |b_i|` of the bound of [`step_bound`].
#[inline(always)]
fn anchor_reach<T: Num>(b: &[[T; 3]; 6]) -> T {
    let mut s = dot3(&b[0], &b[0]);
    for v in &b[1..] {
        s = dot3(v, v).max_(s);
    }
    s.sqrt()
}

/// Residuals (negated, `L_i − |l_i|`), Jacobian rows `[u_i, (R b_i) × u_i]` and
/// `min_i |l_i|` of the straight-line model at `(p, R)`.
struct Rows6<T> {
    r: [T; 6],
    j: [[T; 6]; 6],
    lmin: T,
}

#[inline(always)]
fn residual_rows<T: Num>(a: &[[T; 3]; 6], b: &[[T; 3]; 6], len: &[T; 6], p: &[T; 3], rot: &[[T; 3]; 3]) -> Rows6<T> {
    let one = p[0].c(1.0);
    let mut lmin = p[0].c(f64::INFINITY);
    let mut r = [p[0]; 6];
    let mut j = [[p[0]; 6]; 6];
    for i in 0..6 {
        let rb = mat_vec(rot, &b[i]);
        let l = [p[0] + rb[0] - a[i][0], p[1] + rb[1] - a[i][1], p[2] + rb[2] - a[i][2]];
        let nl = norm3(&l);
        let inv = one / nl;
        let u = [l[0] * inv, l[1] * inv, l[2] * inv];
        r[i] = len[i] - nl;
        lmin = nl.min_(lmin);
        j[i] = [u[0], u[1], u[2], rb[1] * u[2] - rb[2] * u[1], rb[2] * u[0] - rb[0] * u[2], rb[0] * u[1] - rb[1] * u[0]];
    }
    Rows6 { r, j, lmin }
}

/// Bound of max |residual| after the step `d` (with `J d ≈ r` of `ev`, at the pose of
/// `ev`) (see [`cable_fk6_newton`]): the solve's defect `|r − J d|` plus Taylor's
/// remainder; `far` (∞ in lanes' type) when the step may reach a zero-length cable.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn step_bound<T: Num>(ev: &Rows6<T>, d: &[T; 6], s: T, far: T) -> T {
    let dp = norm3(&[d[0], d[1], d[2]]);
    let phi = norm3(&[d[3], d[4], d[5]]);
    let reach = dp + phi * s;
    let mut defect = d[0].c(0.0);
    for i in 0..6 {
        let mut jd = ev.j[i][0] * d[0];
        for c in 1..6 {
            jd = jd + ev.j[i][c] * d[c];
        }
        defect = (ev.r[i] - jd).abs().max_(defect);
    }
    let taylor = d[0].c(0.5) * (phi * phi * s + reach * reach / (ev.lmin - reach));
    reach.if_lt(ev.lmin, defect + taylor, far)
}

/// `exp([φ]×)` of a small rotation (θ = |φ| < 0.1) by Rodrigues' formula with the Taylor
/// series of `a = sin θ/θ`, `b = (1 − cos θ)/θ²` to θ⁸ (truncation below 3e-18): `I + a K
/// + b (φφᵀ − θ² I)`, `K = [φ]×`. Also returns θ².
#[inline(always)]
fn exp_so3_small<T: Num>(phi: &[T; 3]) -> ([[T; 3]; 3], T) {
    let t2 = dot3(phi, phi);
    let one = t2.c(1.0);
    let a = one - t2 / t2.c(6.0) * (one - t2 / t2.c(20.0) * (one - t2 / t2.c(42.0) * (one - t2 / t2.c(72.0))));
    let b = t2.c(0.5) * (one - t2 / t2.c(12.0) * (one - t2 / t2.c(30.0) * (one - t2 / t2.c(56.0) * (one - t2 / t2.c(90.0)))));
    let (x, y, z) = (phi[0] * a, phi[1] * a, phi[2] * a);
    let c = one - b * t2;
    let mut e = [[c; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            e[i][j] = b * phi[i] * phi[j];
        }
        e[i][i] = c + e[i][i];
    }
    e[0][1] = e[0][1] - z;
    e[0][2] = e[0][2] + y;
    e[1][0] = e[1][0] + z;
    e[1][2] = e[1][2] - x;
    e[2][0] = e[2][0] - y;
    e[2][1] = e[2][1] + x;
    (e, t2)
}

/// `exp([φ]×)`: [`exp_so3_small`] for θ < 0.1 (the FK's steps), nalgebra's Rodrigues
/// formula (sine and cosine) beyond.
#[inline]
fn exp_so3(phi: &[f64; 3]) -> Rows3 {
    match exp_so3_small(phi) {
        (e, t2) if t2 < 1e-2 => e,
        _ => rows_of_matrix(&Rotation3::new(Vector3::new(phi[0], phi[1], phi[2])).into_inner()),
    }
}

/// Rotation vector φ with `exp([φ]×) = ra · rbᵀ` (world frame).
#[inline]
pub fn rotation_error(ra: &Matrix3<f64>, rb: &Matrix3<f64>) -> Vector3<f64> {
    Rotation3::from_matrix_unchecked(ra * rb.transpose()).scaled_axis()
}

/// ZYX angles of a rotation matrix (`R = Rz(α) Ry(β) Rx(γ)`, gimbal lock → γ = 0).
pub fn rotation_to_zyx(r: &Matrix3<f64>) -> [f64; 3] {
    let s = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let cb = r[(0, 0)].hypot(r[(1, 0)]);
    if cb < 1e-10 {
        [(-r[(0, 1)]).atan2(r[(1, 1)]), s.signum() * std::f64::consts::FRAC_PI_2, 0.0]
    } else {
        [r[(1, 0)].atan2(r[(0, 0)]), s.atan2(cb), r[(2, 1)].atan2(r[(2, 2)])]
    }
}

crate::row_outputs! {
    /// Output of [`cable_fk_into`].
    pub struct CableFkOut / CableFkBatch () {
        /// (N, 6) poses.
        poses: f64 = [6],
        /// (N,) max |residual| (m).
        residual: f64 = [],
    }
}

/// Batched straight-line FK into caller buffers: lengths `(N, m)`, start poses `(N, 6)`
/// (or one start pose `(1, 6)` for all rows).
pub fn cable_fk_into(exec: &Exec<'_>, model: &CableModel, lengths: &[f64], pose0: &[f64], max_iter: usize, out: CableFkOut<'_>, status: &mut [u8]) -> Result<Done> {
    let m = model.n_cables();
    let n = rows_of("lengths", lengths, m)?;
    let n0 = rows_of("pose0", pose0, 6)?;
    if n0 != n && n0 != 1 {
        return Err(Error::shape("pose0", format!("(6,) or ({n}, 6)"), &[n0, 6]));
    }
    let p0 = Fixed::<6>::new("pose0", pose0)?;
    let input = (Index(n), Flat::with_rows("lengths", lengths, n, m)?);
    batch::run(exec, &input, out, status, || (), |_, (g, lv), mut o| {
        let q0 = p0.row(if n0 == 1 { 0 } else { g });
        if lv.iter().chain(q0.iter()).any(|v| !v.is_finite()) {
            o.poses.fill(f64::NAN);
            o.residual[0] = f64::NAN;
            return Status::InvalidInput;
        }
        let fk = cable_fk_newton(
            &model.base,
            &model.platform,
            lv,
            Vector3::new(q0[0], q0[1], q0[2]),
            rotation_zyx(q0[3], q0[4], q0[5]),
            max_iter,
        );
        let ang = rotation_to_zyx(&fk.rot);
        o.poses.copy_from_slice(&[fk.p.x, fk.p.y, fk.p.z, ang[0], ang[1], ang[2]]);
        o.residual[0] = fk.residual;
        fk.status
    })
}

/// Batched straight-line FK: lengths `(N, m)`, start poses `(N, 6)` (or one start pose
/// `(6,)` for all rows) → `((N, 6) poses, (N,) residuals, (N,) status)`.
pub fn cable_fk_batch(model: &CableModel, lengths: &[f64], pose0: &[f64], max_iter: usize, threads: Threads) -> Result<(Vec<f64>, Vec<f64>, Vec<u8>)> {
    let n = rows_of("lengths", lengths, model.n_cables())?;
    let mut b = CableFkBatch::alloc(n)?;
    let (v, st) = b.view();
    cable_fk_into(&threads.into(), model, lengths, pose0, max_iter, v, st)?;
    Ok((b.poses, b.residual, b.status))
}

// ---------------------------------------------------------------------------------------
// cable robot: Monte Carlo
// ---------------------------------------------------------------------------------------

/// Standard deviations of a cable Monte Carlo run (same layout as [`CableTolerances`]).
pub type CableSigmas = CableTolerances;

crate::row_outputs! {
    /// Output of a Monte Carlo run: `(n, k)` pose errors and optionally the drawn errors
    /// `(n, w)` (cable: `[δl (m), δb (m × 3), δa (m × 3)]`; H4: `[δq (4), δM (4),
    /// δP (4 × 3)]`; `w = 0` when not asked for).
    pub struct McOut / McBatch (k: usize, w: usize) {
        /// (n, k) pose errors.
        samples: f64 = [k],
        /// (n, w) draws.
        draws: f64 = [w],
    }
}

/// Monte Carlo accuracy of a cable robot at one pose: `n` samples of independent length
/// errors and anchor-coordinate errors (std `sig`), mapped to pose errors `[δp, φ]` by the
/// linear model or the exact FK. Sample `k` depends only on `(seed, k)`.
#[allow(clippy::too_many_arguments)]
pub fn cable_monte_carlo_exec(
    model: &CableModel,
    pose: &[f64; 6],
    n: usize,
    sig: &CableSigmas,
    seed: u64,
    dist: Distribution,
    method: McMethod,
    return_draws: bool,
    exec: &Exec<'_>,
) -> Result<McBatch> {
    let m = model.n_cables();
    sig.check(m)?;
    check_finite("pose", pose)?;
    let mut s0 = CableScratch::new(model);
    let st = inverse_kinematics(model, &mut s0.data, pose);
    if st != Status::Ok {
        return Err(Error::Singular { what: "cable direction (zero-length cable)".into(), rcond: 0.0 });
    }
    if jl_inverse(&s0.data, m, &mut s0.jac, &mut s0.jinv) != Status::Ok {
        return Err(Error::Singular { what: "J_l (Eq. 50) at the nominal pose".into(), rcond: 0.0 });
    }
    let nominal = s0;
    let w = 7 * m;
    // the standard deviations in draw order (δl, δb, δa), so one loop draws a sample
    let sigmas: Vec<f64> = sig.dl.iter().chain(&sig.dp_platform).chain(&sig.dp_base).copied().collect();
    let mut out = McBatch::alloc(n, 6, if return_draws { w } else { 0 })?;
    let (v, st) = out.view();
    let p0 = Vector3::new(pose[0], pose[1], pose[2]);
    let r0 = nominal.data.rot;
    if method == McMethod::Fk && m == 6 {
        let nom = Nominal6::new(model, &nominal.data, &nominal.jinv, pose);
        cable_mc_fk6(&nom, n, &sigmas, seed, dist, return_draws, exec, v, st)?;
        return Ok(out);
    }
    batch::run(
        exec,
        &Index(n),
        v,
        st,
        || (vec![0.0; w], model.base.clone(), model.platform.clone(), vec![0.0; m]),
        |(e, base, plat, lens), g, mut o| {
            let mut rng = SampleRng::new(seed, g as u64);
            rng.fill(dist, &sigmas, e);
            let (sample, st) = match method {
                McMethod::Linear => {
                    // δx = J_l⁻¹ (δl − u_i·(R δb_i) + u_i·δa_i)
                    // lens is scratch here: the length mismatch of each cable
                    for i in 0..m {
                        let u = nominal.data.u[i];
                        let db = Vector3::new(e[m + 3 * i], e[m + 3 * i + 1], e[m + 3 * i + 2]);
                        let da = Vector3::new(e[4 * m + 3 * i], e[4 * m + 3 * i + 1], e[4 * m + 3 * i + 2]);
                        lens[i] = e[i] - u.dot(&(r0 * db)) + u.dot(&da);
                    }
                    let mut x = [0.0; 6];
                    for (k, xk) in x.iter_mut().enumerate() {
                        *xk = (0..m).map(|i| nominal.jinv[k * m + i] * lens[i]).sum();
                    }
                    (x, Status::Ok)
                }
                McMethod::Fk => {
                    // more than 6 cables: Gauss-Newton from the nominal pose (a fixed
                    // pseudo-inverse would converge to J₀ᵀr = 0, not to the least-squares
                    // pose)
                    for i in 0..m {
                        base[i] = model.base[i] + Vector3::new(e[4 * m + 3 * i], e[4 * m + 3 * i + 1], e[4 * m + 3 * i + 2]);
                        plat[i] = model.platform[i] + Vector3::new(e[m + 3 * i], e[m + 3 * i + 1], e[m + 3 * i + 2]);
                        lens[i] = nominal.data.lengths[i] + e[i];
                    }
                    let fk = cable_fk_newton(base, plat, lens, p0, r0, 50);
                    let phi = rotation_error(&fk.rot, &r0);
                    let dp = fk.p - p0;
                    let x = [dp.x, dp.y, dp.z, phi.x, phi.y, phi.z];
                    if fk.status == Status::Singular {
                        ([f64::NAN; 6], fk.status)
                    } else {
                        (x, fk.status)
                    }
                }
            };
            o.samples.copy_from_slice(&sample);
            if return_draws {
                o.draws.copy_from_slice(e);
            }
            st
        },
    )?;
    Ok(out)
}

/// The exact-FK Monte Carlo run of a 6-cable robot: per chunk of rows, the draws of each
/// sample ([`SampleRng::fill`]), [`Nominal6::two_steps`] four samples per AVX2 register
/// (the rest one by one; bitwise the same), then each sample's bound check, fallback and
/// pose error.
#[allow(clippy::too_many_arguments)]
fn cable_mc_fk6(nom: &Nominal6, n: usize, sigmas: &[f64], seed: u64, dist: Distribution, return_draws: bool, exec: &Exec<'_>, v: McOut<'_>, st: &mut [u8]) -> Result<Done> {
    let avx2 = small::has_avx2();
    let zero = Fk6 { x: [0.0; 6], log_ok: 0.0, rot: [[0.0; 3]; 3], bound: 0.0, tol: 0.0 };
    let init = || (vec![[[0.0f64; 4]; 42]; batch::CHUNK.div_ceil(4)], vec![zero; batch::CHUNK]);
    let sig: &[f64; 42] = sigmas.try_into().map_err(|_| Error::Invalid("internal: 42 standard deviations".into()))?;
    batch::run_chunks(exec, &Index(n), v, st, init, |(es, fks), first, mut o, st| {
        let rows = st.len();
        // draw j of row 4q + k in es[q][j][k]
        let lanes = |q: usize| (rows - 4 * q).min(4);
        let sample = |es: &[[[f64; 4]; 42]], r: usize| -> [f64; 42] { std::array::from_fn(|j| es[r / 4][j][r % 4]) };
        for (q, e4) in es.iter_mut().enumerate().take(rows.div_ceil(4)) {
            let r = first + 4 * q;
            #[cfg(target_arch = "x86_64")]
            if avx2 && lanes(q) == 4 && dist == Distribution::Normal {
                let mut states = [0, 1, 2, 3].map(|k| SampleRng::new(seed, (r + k) as u64).state);
                // SAFETY: `avx2` is the run-time detection result
                unsafe { fill_normal4(&mut states, sig, e4) };
                continue;
            }
            for k in 0..lanes(q) {
                let mut e = [0.0; 42];
                SampleRng::new(seed, (r + k) as u64).fill(dist, sig, &mut e);
                for (slot, v) in e4.iter_mut().zip(e) {
                    slot[k] = v;
                }
            }
        }
        let _ = avx2;
        for q in 0..rows.div_ceil(4) {
            let out = &mut fks[4 * q..4 * q + lanes(q)];
            #[cfg(target_arch = "x86_64")]
            if avx2 && lanes(q) == 4 {
                // SAFETY: `avx2` is the run-time detection result
                unsafe { nom.two_steps_quad(&es[q], out) };
                continue;
            }
            for (k, fk) in out.iter_mut().enumerate() {
                *fk = nom.two_steps_one(&sample(es, 4 * q + k));
            }
        }
        let samples = o.samples.values();
        let draws = o.draws.values();
        for (r, fk) in fks[..rows].iter().enumerate() {
            let (x, code) = nom.finish(|| sample(es, r), fk);
            samples[6 * r..6 * r + 6].copy_from_slice(&x);
            if return_draws {
                draws[42 * r..42 * r + 42].copy_from_slice(&sample(es, r));
            }
            st[r] = code.code();
        }
    })
}

/// [`SampleRng::fill`] (normal draws) of four streams at once, one per AVX2 lane: stream
/// k starts at `states[k]`, draw j goes to `out[j][k]`; bitwise the scalar draws (the
/// 64-bit products of SplitMix64 from 32-bit halves, the uniform by the same exact
/// operations); lanes that miss their layer's rectangle finish the draw with
/// [`SampleRng::normal_rare`] on their own state.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn fill_normal4(states: &mut [u64; 4], sig: &[f64; 42], out: &mut [[f64; 4]; 42]) {
    use std::arch::x86_64::*;
    #[inline(always)]
    unsafe fn mul64(a: __m256i, b: __m256i, b_hi: __m256i) -> __m256i {
        let lo = _mm256_mul_epu32(a, b);
        let cross = _mm256_add_epi64(_mm256_mul_epu32(_mm256_srli_epi64::<32>(a), b), _mm256_mul_epu32(a, b_hi));
        _mm256_add_epi64(lo, _mm256_slli_epi64::<32>(cross))
    }
    let z = zig();
    let mut st = _mm256_loadu_si256(states.as_ptr() as *const __m256i);
    let gamma = _mm256_set1_epi64x(0x9E37_79B9_7F4A_7C15u64 as i64);
    let m1 = _mm256_set1_epi64x(0xBF58_476D_1CE4_E5B9u64 as i64);
    let m2 = _mm256_set1_epi64x(0x94D0_49BB_1331_11EBu64 as i64);
    let (m1_hi, m2_hi) = (_mm256_srli_epi64::<32>(m1), _mm256_srli_epi64::<32>(m2));
    let low = _mm256_set1_epi64x(ZIG_C as i64 - 1);
    let one_bits = _mm256_set1_epi64x(ONE_BITS as i64);
    let (c15, two, half_ulp) = (_mm256_set1_pd(1.5), _mm256_set1_pd(2.0), _mm256_set1_pd(HALF_ULP));
    let sign = _mm256_set1_pd(-0.0);
    for (s, o) in sig.iter().zip(out.iter_mut()) {
        st = _mm256_add_epi64(st, gamma);
        let mut x = mul64(_mm256_xor_si256(st, _mm256_srli_epi64::<30>(st)), m1, m1_hi);
        x = mul64(_mm256_xor_si256(x, _mm256_srli_epi64::<27>(x)), m2, m2_hi);
        x = _mm256_xor_si256(x, _mm256_srli_epi64::<31>(x));
        let idx = _mm256_and_si256(x, low);
        let v = _mm256_castsi256_pd(_mm256_or_si256(_mm256_srli_epi64::<12>(x), one_bits));
        let u = _mm256_add_pd(_mm256_mul_pd(_mm256_sub_pd(v, c15), two), half_ulp);
        // the layer's edge and ratio of each lane: one 16-byte load per lane (cheaper than
        // two gathers), lanes 0/2 and 1/3 paired, then split into [x₀..x₃] and [r₀..r₃]
        let (lo, hi) = (_mm256_castsi256_si128(idx), _mm256_extracti128_si256::<1>(idx));
        let at = |i: i64| z.x_ratio[i as usize & (ZIG_C - 1)].as_ptr();
        let p0 = _mm_loadu_pd(at(_mm_cvtsi128_si64(lo)));
        let p1 = _mm_loadu_pd(at(_mm_extract_epi64::<1>(lo)));
        let p2 = _mm_loadu_pd(at(_mm_cvtsi128_si64(hi)));
        let p3 = _mm_loadu_pd(at(_mm_extract_epi64::<1>(hi)));
        let (even, odd) = (_mm256_set_m128d(p2, p0), _mm256_set_m128d(p3, p1));
        let xs = _mm256_unpacklo_pd(even, odd);
        let ratio = _mm256_unpackhi_pd(even, odd);
        let hit = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_andnot_pd(sign, u), ratio));
        let vals = _mm256_mul_pd(_mm256_set1_pd(*s), _mm256_mul_pd(u, xs));
        _mm256_storeu_pd(o.as_mut_ptr(), vals);
        if hit != 0xF {
            let (mut sts, mut us, mut is) = ([0u64; 4], [0.0f64; 4], [0u64; 4]);
            _mm256_storeu_si256(sts.as_mut_ptr() as *mut __m256i, st);
            _mm256_storeu_pd(us.as_mut_ptr(), u);
            _mm256_storeu_si256(is.as_mut_ptr() as *mut __m256i, idx);
            for k in 0..4 {
                if hit & (1 << k) == 0 {
                    let mut rng = SampleRng { state: sts[k] };
                    o[k] = *s * rng.normal_rare(z, is[k] as usize, us[k]);
                    sts[k] = rng.state;
                }
            }
            st = _mm256_loadu_si256(sts.as_ptr() as *const __m256i);
        }
    }
    _mm256_storeu_si256(states.as_mut_ptr() as *mut __m256i, st);
}

/// The nominal 6-cable robot of a Monte Carlo run with the exact FK, on the stack.
struct Nominal6 {
    /// Base anchors (world), platform anchors (platform frame), straight lengths.
    a: [[f64; 3]; 6],
    b: [[f64; 3]; 6],
    len: [f64; 6],
    /// Unit cable vectors and `R₀ᵀ u_i`.
    u: [[f64; 3]; 6],
    w: [[f64; 3]; 6],
    /// `J_l⁻¹` (rows).
    jinv: [[f64; 6]; 6],
    /// Row order of the partial pivoting of `J_l` (used for the perturbed Jacobians).
    perm: [usize; 6],
    p: [f64; 3],
    rot: Rows3,
}

/// [`Fk6`] in lanes.
struct Fk6Lanes<T> {
    x: [T; 6],
    log_ok: T,
    rot: [[T; 3]; 3],
    bound: T,
    tol: T,
}

/// `φ` with `exp([φ]×) = R R₀ᵀ` for a rotation by less than about 0.1 rad: with
/// `E = R R₀ᵀ`, `v = vee(E − Eᵀ)/2 = sin θ · axis` and `φ = v · asin(s)/s`, `s = |v|`, from
/// the series of `asin(s)/s` to s¹⁴ (truncation below 2e-18 for s < 0.1). Also returns 1
/// where that holds (s² < 0.01 and trace E > 2, i.e. θ < 60°), else 0 (then φ is not used).
#[inline(always)]
fn small_log<T: Num>(rot: &[[T; 3]; 3], rot0: &[[T; 3]; 3]) -> ([T; 3], T) {
    let mut e = *rot;
    for i in 0..3 {
        for j in 0..3 {
            e[i][j] = rot[i][0] * rot0[j][0] + rot[i][1] * rot0[j][1] + rot[i][2] * rot0[j][2];
        }
    }
    let h = e[0][0].c(0.5);
    let v = [(e[2][1] - e[1][2]) * h, (e[0][2] - e[2][0]) * h, (e[1][0] - e[0][1]) * h];
    let s2 = dot3(&v, &v);
    // asin(s)/s = Σ (2n)! / (4ⁿ (n!)² (2n + 1)) s²ⁿ, by Horner from the s¹⁴ term
    let coef = [1.0, 1.0 / 6.0, 3.0 / 40.0, 5.0 / 112.0, 35.0 / 1152.0, 63.0 / 2816.0, 231.0 / 13312.0, 143.0 / 10240.0];
    let mut f = s2.c(coef[7]);
    for c in coef[..7].iter().rev() {
        f = s2.c(*c) + s2 * f;
    }
    let trace = e[0][0] + e[1][1] + e[2][2];
    let (one, zero) = (s2.c(1.0), s2.c(0.0));
    let ok = s2.if_lt(s2.c(1e-2), s2.c(2.0).if_lt(trace, one, zero), zero);
    ([v[0] * f, v[1] * f, v[2] * f], ok)
}

/// A pose from [`Nominal6::two_steps`] and the bound of its residual.
#[derive(Clone, Copy)]
struct Fk6 {
    /// `[p − p₀, φ]` (φ from [`small_log`], valid where `log_ok` is 1).
    x: [f64; 6],
    log_ok: f64,
    rot: Rows3,
    bound: f64,
    /// The stopping tolerance `1e-13 · max(1, max L)`.
    tol: f64,
}

/// Row order `P` of LU with partial pivoting of `j` (the pivot choice of
/// [`small::solve6`]): `P j` factors without pivoting.
#[allow(clippy::needless_range_loop)]
fn pivot_order(mut j: [[f64; 6]; 6]) -> [usize; 6] {
    let mut perm = [0, 1, 2, 3, 4, 5];
    for k in 0..6 {
        let mut p = k;
        for i in (k + 1)..6 {
            if j[i][k].abs() > j[p][k].abs() {
                p = i;
            }
        }
        j.swap(p, k);
        perm.swap(p, k);
        if j[k][k] != 0.0 {
            for i in (k + 1)..6 {
                let f = j[i][k] / j[k][k];
                for c in k..6 {
                    j[i][c] -= f * j[k][c];
                }
            }
        }
    }
    perm
}

/// `j d = r` by LU without pivoting on the rows in the order `perm` (straight-line code,
/// the same in lanes); a zero pivot gives non-finite values.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn solve6_in_order<T: Num>(j: &[[T; 6]; 6], r: &[T; 6], perm: &[usize; 6]) -> [T; 6] {
    // the rows in pivot order, copied once
    let mut a = [j[perm[0]], j[perm[1]], j[perm[2]], j[perm[3]], j[perm[4]], j[perm[5]]];
    let mut b = [r[perm[0]], r[perm[1]], r[perm[2]], r[perm[3]], r[perm[4]], r[perm[5]]];
    let one = b[0].c(1.0);
    for k in 0..6 {
        let inv = one / a[k][k];
        for i in (k + 1)..6 {
            let f = a[i][k] * inv;
            for c in (k + 1)..6 {
                a[i][c] = a[i][c] - a[k][c] * f;
            }
            b[i] = b[i] - b[k] * f;
        }
    }
    for i in (0..6).rev() {
        let x = b[i] / a[i][i];
        b[i] = x;
        for r in 0..i {
            b[r] = b[r] - x * a[r][i];
        }
    }
    b
}

impl Nominal6 {
    fn new(model: &CableModel, data: &CableData, jinv: &[f64], pose: &[f64; 6]) -> Self {
        let r0 = data.rot;
        let mut j = [[0.0f64; 6]; 6];
        let mut flat = vec![0.0; 36];
        jacobian_into(data, &mut flat);
        for (i, row) in j.iter_mut().enumerate() {
            row.copy_from_slice(&flat[6 * i..6 * i + 6]);
        }
        Nominal6 {
            a: std::array::from_fn(|i| model.base[i].into()),
            b: std::array::from_fn(|i| model.platform[i].into()),
            len: std::array::from_fn(|i| data.lengths[i]),
            u: std::array::from_fn(|i| data.u[i].into()),
            w: std::array::from_fn(|i| (r0.transpose() * data.u[i]).into()),
            jinv: std::array::from_fn(|k| std::array::from_fn(|i| jinv[6 * k + i])),
            perm: pivot_order(j),
            p: [pose[0], pose[1], pose[2]],
            rot: rows_of_matrix(&r0),
        }
    }

    /// The exact FK of the robot perturbed by the draws `e = [δl (6), δb (18), δa (18)]`
    /// (one sample per lane), as a fixed sequence of operations: the first-order solution
    /// `J_l⁻¹ (δl − (R₀ᵀu_i)·δb_i + u_i·δa_i)` (the linear model, no residual evaluation),
    /// then two Newton steps (exact Jacobian, LU in the nominal pivot order) and the bound
    /// of [`step_bound`] after the second. The bound is ∞ / NaN where a step was too large
    /// for the series of [`exp_so3_small`] or not finite; such samples take
    /// [`Nominal6::fk_fallback`].
    #[inline(always)]
    #[allow(clippy::needless_range_loop)]
    fn two_steps<T: Num>(&self, e: &[T; 42]) -> Fk6Lanes<T> {
        let z = e[0];
        let (mut a, mut b, mut len, mut mis) = ([[z; 3]; 6], [[z; 3]; 6], [z; 6], [z; 6]);
        for i in 0..6 {
            let mut w_db = z.c(self.w[i][0]) * e[6 + 3 * i];
            let mut u_da = z.c(self.u[i][0]) * e[24 + 3 * i];
            for k in 0..3 {
                a[i][k] = z.c(self.a[i][k]) + e[24 + 3 * i + k];
                b[i][k] = z.c(self.b[i][k]) + e[6 + 3 * i + k];
                if k > 0 {
                    w_db = w_db + z.c(self.w[i][k]) * e[6 + 3 * i + k];
                    u_da = u_da + z.c(self.u[i][k]) * e[24 + 3 * i + k];
                }
            }
            len[i] = z.c(self.len[i]) + e[i];
            mis[i] = e[i] - w_db + u_da;
        }
        let mut d = [z; 6];
        for k in 0..6 {
            d[k] = z.c(self.jinv[k][0]) * mis[0];
            for i in 1..6 {
                d[k] = d[k] + z.c(self.jinv[k][i]) * mis[i];
            }
        }
        let mut rot0 = [[z; 3]; 3];
        for r in 0..3 {
            for c in 0..3 {
                rot0[r][c] = z.c(self.rot[r][c]);
            }
        }
        let lim = z.c(1e-2);
        let inf = z.c(f64::INFINITY);
        let (e1, t2) = exp_so3_small(&[d[3], d[4], d[5]]);
        let mut valid = t2.if_lt(lim, z.c(0.0), inf);
        let mut p = [z.c(self.p[0]) + d[0], z.c(self.p[1]) + d[1], z.c(self.p[2]) + d[2]];
        let mut rot = mat_mul(&e1, &rot0);
        let s = anchor_reach(&b);
        let mut bound = inf;
        for _ in 0..2 {
            let ev = residual_rows(&a, &b, &len, &p, &rot);
            let step = solve6_in_order(&ev.j, &ev.r, &self.perm);
            bound = step_bound(&ev, &step, s, inf);
            let (e, t2) = exp_so3_small(&[step[3], step[4], step[5]]);
            valid = t2.if_lt(lim, valid, inf);
            p = [p[0] + step[0], p[1] + step[1], p[2] + step[2]];
            rot = mat_mul(&e, &rot);
        }
        let mut scale = z.c(1.0);
        for l in len {
            scale = l.abs().max_(scale);
        }
        let (phi, log_ok) = small_log(&rot, &rot0);
        let x = [p[0] - z.c(self.p[0]), p[1] - z.c(self.p[1]), p[2] - z.c(self.p[2]), phi[0], phi[1], phi[2]];
        Fk6Lanes { x, log_ok, rot, bound: bound + valid, tol: z.c(1e-13) * scale }
    }

    /// [`Nominal6::two_steps`] of one sample.
    #[inline]
    fn two_steps_one(&self, e: &[f64; 42]) -> Fk6 {
        let f = self.two_steps(e);
        Fk6 { x: f.x, log_ok: f.log_ok, rot: f.rot, bound: f.bound, tol: f.tol }
    }

    /// [`Nominal6::two_steps`] of four samples in one AVX2 register (draw j of lane k in
    /// `e4[j][k]`; each lane bitwise [`Nominal6::two_steps_one`]).
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn two_steps_quad(&self, e4: &[[f64; 4]; 42], o4: &mut [Fk6]) {
        {
            // the lanes written once (no zeroing of the 42 registers first)
            let mut lanes = [std::mem::MaybeUninit::<F4>::uninit(); 42];
            for (xj, ej) in lanes.iter_mut().zip(e4) {
                xj.write(F4::new(*ej));
            }
            // SAFETY: all 42 elements were written; MaybeUninit<F4> has F4's layout
            let x: [F4; 42] = unsafe { std::mem::transmute::<[std::mem::MaybeUninit<F4>; 42], [F4; 42]>(lanes) };
            let f = self.two_steps(&x);
            let (bound, tol, ok) = (f.bound.to_array(), f.tol.to_array(), f.log_ok.to_array());
            for (lane, o) in o4.iter_mut().enumerate() {
                o.bound = bound[lane];
                o.tol = tol[lane];
                o.log_ok = ok[lane];
            }
            for c in 0..6 {
                let xc = f.x[c].to_array();
                for (lane, o) in o4.iter_mut().enumerate() {
                    o.x[c] = xc[lane];
                }
            }
            for c in 0..3 {
                for k in 0..3 {
                    let rk = f.rot[c][k].to_array();
                    for (lane, o) in o4.iter_mut().enumerate() {
                        o.rot[c][k] = rk[lane];
                    }
                }
            }
        }
    }

    /// The FK of a sample whose [`Nominal6::two_steps`] bound misses the tolerance (large
    /// errors): [`cable_fk_newton`] from the nominal pose.
    #[cold]
    fn fk_fallback(&self, e: &[f64; 42]) -> FkOut {
        let base: [Vector3<f64>; 6] = std::array::from_fn(|i| Vector3::new(self.a[i][0] + e[24 + 3 * i], self.a[i][1] + e[25 + 3 * i], self.a[i][2] + e[26 + 3 * i]));
        let plat: [Vector3<f64>; 6] = std::array::from_fn(|i| Vector3::new(self.b[i][0] + e[6 + 3 * i], self.b[i][1] + e[7 + 3 * i], self.b[i][2] + e[8 + 3 * i]));
        let len: [f64; 6] = std::array::from_fn(|i| self.len[i] + e[i]);
        let r0 = fk_out(&self.p, &self.rot, 0.0, 0, Status::Ok);
        cable_fk_newton(&base, &plat, &len, r0.p, r0.rot, 50)
    }

    /// The pose error `[δp, φ]` and status of a sample from its [`Fk6`].
    #[inline]
    fn finish(&self, e: impl Fn() -> [f64; 42], fk: &Fk6) -> ([f64; 6], Status) {
        let r0 = || fk_out(&self.p, &self.rot, 0.0, 0, Status::Ok).rot;
        if fk.bound <= fk.tol {
            let mut x = fk.x;
            if fk.log_ok != 1.0 {
                let r0 = r0();
                let phi = rotation_error(&fk_out(&self.p, &fk.rot, 0.0, 0, Status::Ok).rot, &r0);
                x[3..].copy_from_slice(phi.as_slice());
            }
            return (x, Status::Ok);
        }
        let out = self.fk_fallback(&e());
        let phi = rotation_error(&out.rot, &r0());
        let dp = [out.p.x - self.p[0], out.p.y - self.p[1], out.p.z - self.p[2]];
        if out.status == Status::Singular {
            ([f64::NAN; 6], out.status)
        } else {
            ([dp[0], dp[1], dp[2], phi.x, phi.y, phi.z], out.status)
        }
    }
}

// ---------------------------------------------------------------------------------------
// H4
// ---------------------------------------------------------------------------------------

/// H4 tolerances: actuator positions (4,), rod lengths (4,), rail-origin coordinates
/// (4 × 3, chain-major).
#[derive(Debug, Clone, PartialEq)]
pub struct H4Tolerances {
    pub dq: [f64; 4],
    pub dm: [f64; 4],
    pub dp: [f64; 12],
}

impl H4Tolerances {
    fn check(&self) -> Result<()> {
        for (name, v) in [("dq", &self.dq[..]), ("dM", &self.dm[..]), ("dP", &self.dp[..])] {
            check_finite(name, v)?;
            if v.iter().any(|x| *x < 0.0) {
                return Err(Error::Invalid(format!("{name}: tolerances must be >= 0")));
            }
        }
        Ok(())
    }
}

/// `(J_x⁻¹, J_q diagonal, A_iB_i)` at a pose with actuator positions `q` (Eq. 34).
fn h4_error_maps(model: &H4Model, pose: &[f64; 4], q: &[f64; 4]) -> Option<(Matrix4<f64>, [f64; 4], [Vector3<f64>; 4])> {
    let mut jx = Matrix4::zeros();
    let mut jq = [0.0; 4];
    let mut ab = [Vector3::zeros(); 4];
    for i in 0..4 {
        let a = model.rail_origins[i] + q[i] * model.rail_dirs[i];
        let v = ball_joint(model, pose, i) - a;
        ab[i] = v;
        jq[i] = v.dot(&model.rail_dirs[i]);
        jx[(i, 0)] = v.x;
        jx[(i, 1)] = v.y;
        jx[(i, 2)] = v.z;
        jx[(i, 3)] = v.dot(&ball_joint_dtheta(model, pose, i));
    }
    if crate::h4::kinematics::rcond4(&jx) < crate::h4::kinematics::RCOND_MIN {
        return None;
    }
    jx.try_inverse().map(|inv| (inv, jq, ab))
}

crate::row_outputs! {
    /// Output of [`h4_bound_into`]: (N, 4) arrays (NaN where the status is not OK).
    pub struct H4BoundOut / H4Bound () {
        /// Worst case, the sum of the three parts.
        worst: f64 = [4],
        /// From the actuator tolerances.
        actuator: f64 = [4],
        /// From the rod-length tolerances.
        rod_length: f64 = [4],
        /// From the rail-position tolerances.
        rail_position: f64 = [4],
    }
}

/// Worst-case H4 pose error `[x, y, z, θ]` over error signs for |δq_i| ≤ dq_i, |δM_i| ≤ dM_i,
/// |δP_ic| ≤ dP_ic: row sums of |J_x⁻¹| weighted by `|J_q,i| dq_i`, `M_i dM_i` and
/// `Σ_c |A_iB_i,c| dP_ic`. Unreachable poses → [`Status::Unreachable`], singular `J_x`
/// → [`Status::Singular`], a bound beyond the float range → [`Status::OutOfBounds`]
/// (NaN outputs).
pub fn h4_bound_into(exec: &Exec<'_>, model: &H4Model, poses: &[f64], branch: &[f64; 4], tol: &H4Tolerances, out: H4BoundOut<'_>, status: &mut [u8]) -> Result<Done> {
    tol.check()?;
    let input = Fixed::<4>::new("poses", poses)?;
    batch::run(exec, &input, out, status, || (), |_, pose, mut o| {
        let ik = h4_ik(model, pose, branch);
        let res = if ik.status != Status::Ok {
            Err(ik.status)
        } else {
            h4_error_maps(model, pose, &ik.q).ok_or(Status::Singular)
        };
        match res {
            Ok((inv, jq, ab)) => {
                for k in 0..4 {
                    let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
                    for i in 0..4 {
                        let w = inv[(k, i)].abs();
                        a += w * jq[i].abs() * tol.dq[i];
                        b += w * model.rod_lengths[i] * tol.dm[i];
                        c += w * (0..3).map(|j| ab[i][j].abs() * tol.dp[3 * i + j]).sum::<f64>();
                    }
                    if !(a + b + c).is_finite() {
                        // linear in the tolerances: beyond the float range there is no
                        // finite bound (reported, never inf with status OK)
                        o.worst.fill(f64::NAN);
                        o.actuator.fill(f64::NAN);
                        o.rod_length.fill(f64::NAN);
                        o.rail_position.fill(f64::NAN);
                        return Status::OutOfBounds;
                    }
                    o.worst[k] = a + b + c;
                    o.actuator[k] = a;
                    o.rod_length[k] = b;
                    o.rail_position[k] = c;
                }
                Status::Ok
            }
            Err(st) => {
                o.worst.fill(f64::NAN);
                o.actuator.fill(f64::NAN);
                o.rod_length.fill(f64::NAN);
                o.rail_position.fill(f64::NAN);
                st
            }
        }
    })
}

/// Worst-case H4 bound of `N` poses (see [`h4_bound_into`]).
pub fn h4_bound_batch(model: &H4Model, poses: &[f64], branch: &[f64; 4], tol: &H4Tolerances, threads: Threads) -> Result<H4Bound> {
    let n = rows_of("poses", poses, 4)?;
    tol.check()?;
    let mut b = H4Bound::alloc(n)?;
    let (v, st) = b.view();
    h4_bound_into(&threads.into(), model, poses, branch, tol, v, st)?;
    Ok(b)
}

/// H4 FK by Newton on the closure equations (chapter Eq. 14) for perturbed geometry:
/// `F_i = |B_i(X) − P_i − q_i z_i|² − M_i²`, `2 J_x δX = −F` (Eq. 34). Stops when
/// max |F| ≤ 1e-14 · M_max², converged when ≤ 1e-9 · M_max²; at most `max_iter` steps.
pub fn h4_fk_newton(
    model: &H4Model,
    origins: &[Vector3<f64>; 4],
    rods: &[f64; 4],
    q: &[f64; 4],
    x0: &[f64; 4],
    max_iter: usize,
) -> ([f64; 4], Status) {
    let scale = rods.iter().fold(1.0f64, |s, v| s.max(v * v));
    let mut x = *x0;
    let mut it = 0;
    loop {
        let mut jx = Matrix4::zeros();
        let mut f = Vector4::zeros();
        for i in 0..4 {
            let a = origins[i] + q[i] * model.rail_dirs[i];
            let v = ball_joint(model, &x, i) - a;
            f[i] = v.norm_squared() - rods[i] * rods[i];
            jx[(i, 0)] = 2.0 * v.x;
            jx[(i, 1)] = 2.0 * v.y;
            jx[(i, 2)] = 2.0 * v.z;
            jx[(i, 3)] = 2.0 * v.dot(&ball_joint_dtheta(model, &x, i));
        }
        let fmax = f.amax();
        if !fmax.is_finite() {
            return ([f64::NAN; 4], Status::Singular);
        }
        if fmax <= 1e-14 * scale || it >= max_iter {
            let st = if fmax <= 1e-9 * scale { Status::Ok } else { Status::NotConverged };
            return (x, st);
        }
        match jx.lu().solve(&(-f)) {
            Some(d) if d.iter().all(|v| v.is_finite()) => {
                for k in 0..4 {
                    x[k] += d[k];
                }
            }
            _ => return (x, Status::Singular),
        }
        it += 1;
    }
}

/// Monte Carlo accuracy of an H4 at one pose: actuator readings `q_i + δq_i`, rod lengths
/// `M_i + δM_i`, rail origins `P_i + δP_i`; samples are `[δx, δy, δz, δθ]`.
#[allow(clippy::too_many_arguments)]
pub fn h4_monte_carlo_exec(
    model: &H4Model,
    pose: &[f64; 4],
    branch: &[f64; 4],
    n: usize,
    sig: &H4Tolerances,
    seed: u64,
    dist: Distribution,
    method: McMethod,
    return_draws: bool,
    exec: &Exec<'_>,
) -> Result<McBatch> {
    sig.check()?;
    check_finite("pose", pose)?;
    let ik = h4_ik(model, pose, branch);
    if ik.status != Status::Ok {
        return Err(Error::Unreachable { chain: ik.chain, reason: "the nominal pose cannot be reached".into() });
    }
    let (inv, jq, ab) = h4_error_maps(model, pose, &ik.q)
        .ok_or_else(|| Error::Singular { what: "J_x (Eq. 34) at the nominal pose".into(), rcond: 0.0 })?;
    let w = 20;
    let mut out = McBatch::alloc(n, 4, if return_draws { w } else { 0 })?;
    let (v, st) = out.view();
    batch::run(exec, &Index(n), v, st, || [0.0f64; 20], |e, g, mut o| {
        let mut rng = SampleRng::new(seed, g as u64);
        for i in 0..4 {
            e[i] = dist.draw(&mut rng, sig.dq[i]);
        }
        for i in 0..4 {
            e[4 + i] = dist.draw(&mut rng, sig.dm[i]);
        }
        for j in 0..12 {
            e[8 + j] = dist.draw(&mut rng, sig.dp[j]);
        }
        let (x, st) = match method {
            McMethod::Linear => {
                let mut rhs = Vector4::zeros();
                for i in 0..4 {
                    let dp = Vector3::new(e[8 + 3 * i], e[9 + 3 * i], e[10 + 3 * i]);
                    rhs[i] = jq[i] * e[i] + model.rod_lengths[i] * e[4 + i] + ab[i].dot(&dp);
                }
                let d = inv * rhs;
                ([d[0], d[1], d[2], d[3]], Status::Ok)
            }
            McMethod::Fk => {
                let mut origins = model.rail_origins;
                let mut rods = model.rod_lengths;
                let mut q = ik.q;
                for i in 0..4 {
                    origins[i] += Vector3::new(e[8 + 3 * i], e[9 + 3 * i], e[10 + 3 * i]);
                    rods[i] += e[4 + i];
                    q[i] += e[i];
                }
                let (xs, st) = h4_fk_newton(model, &origins, &rods, &q, pose, 50);
                ([xs[0] - pose[0], xs[1] - pose[1], xs[2] - pose[2], xs[3] - pose[3]], st)
            }
        };
        o.samples.copy_from_slice(&x);
        if return_draws {
            o.draws.copy_from_slice(&e[..]);
        }
        st
    })?;
    Ok(out)
}

/// [`cable_monte_carlo_exec`] on `threads` (no cancellation).
#[allow(clippy::too_many_arguments)]
pub fn cable_monte_carlo(
    model: &CableModel,
    pose: &[f64; 6],
    n: usize,
    sig: &CableSigmas,
    seed: u64,
    dist: Distribution,
    method: McMethod,
    return_draws: bool,
    threads: Threads,
) -> Result<McBatch> {
    cable_monte_carlo_exec(model, pose, n, sig, seed, dist, method, return_draws, &threads.into())
}

/// [`h4_monte_carlo_exec`] on `threads` (no cancellation).
#[allow(clippy::too_many_arguments)]
pub fn h4_monte_carlo(
    model: &H4Model,
    pose: &[f64; 4],
    branch: &[f64; 4],
    n: usize,
    sig: &H4Tolerances,
    seed: u64,
    dist: Distribution,
    method: McMethod,
    return_draws: bool,
    threads: Threads,
) -> Result<McBatch> {
    h4_monte_carlo_exec(model, pose, branch, n, sig, seed, dist, method, return_draws, &threads.into())
}

/// Summary statistics of a Monte Carlo run (see [`mc_summary`]).
#[derive(Debug, Clone, PartialEq)]
pub struct McSummary {
    /// OK samples summarised.
    pub n_ok: usize,
    /// `√mean(x²)` per component (k,).
    pub rms: Vec<f64>,
    /// `√mean |δp|²` over the position columns.
    pub rms_position: f64,
    /// Percentiles of `|x|` per component, row-major (q, k).
    pub percentiles: Vec<f64>,
    /// Percentiles of `|δp|` (q,).
    pub percentiles_position: Vec<f64>,
    /// Running RMS at the checkpoints, row-major (c, k).
    pub conv_rms: Vec<f64>,
    /// Its delta-method standard error (c, k).
    pub conv_stderr: Vec<f64>,
    /// Running position RMS (c,).
    pub conv_rms_position: Vec<f64>,
    /// Its standard error (c,).
    pub conv_stderr_position: Vec<f64>,
}

/// numpy's pairwise summation of a contiguous `float64` array (`np.sum`: blocks of 128,
/// eight accumulators), so that a mean matches numpy's bit for bit.
fn pairwise_sum(a: &[f64]) -> f64 {
    let n = a.len();
    if n < 8 {
        let mut r = 0.0;
        for &x in a {
            r += x;
        }
        r
    } else if n <= 128 {
        let mut r = [a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]];
        let mut i = 8;
        while i < n - n % 8 {
            for j in 0..8 {
                r[j] += a[i + j];
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        while i < n {
            res += a[i];
            i += 1;
        }
        res
    } else {
        let mut n2 = n / 2;
        n2 -= n2 % 8;
        pairwise_sum(&a[..n2]) + pairwise_sum(&a[n2..])
    }
}

/// Percentiles `qs` (in [0, 100]) of the non-negative values whose bits are `v`
/// (`f64::to_bits` of values ≥ 0: their order is the order of the integers) by numpy's
/// default (`method="linear"`, Hyndman & Fan type 7), with numpy's interpolation formula,
/// so the values match `np.percentile` bit for bit; NaN if `v` holds a NaN (or a negative
/// value's bits, which are not accepted). `v` is reordered.
///
/// The floor positions of all `qs` are placed by one multi-selection ([`multi_select`]:
/// the position nearest the middle first, then each side with its own, so the 50/95/99 %
/// of a Monte Carlo summary cost ≈ 1.55 n element visits instead of three full
/// selections), on the integer keys (one compare per visit instead of `total_cmp`'s bit
/// twiddling of two floats); the next order statistic above a floor position is the
/// minimum of the block up to the next placed position, that position included. Order
/// statistics do not depend on how they are found, so the values are the same, bit for
/// bit.
#[cfg(test)]
fn percentiles_linear(v: &mut [u64], qs: &[f64], out: &mut [f64]) {
    let inf = f64::INFINITY.to_bits();
    if v.is_empty() || v.iter().fold(0u64, |m, &x| m.max(x)) > inf {
        out.fill(f64::NAN);
        return;
    }
    percentiles_of_keys(v, qs, out);
}

/// [`percentiles_linear`] of keys known to be the bits of non-negative, non-NaN values
/// (at least one).
fn percentiles_of_keys(v: &mut [u64], qs: &[f64], out: &mut [f64]) {
    let n = v.len();
    let floor_of = |q: f64| {
        let virt = (n as f64 - 1.0) * (q / 100.0);
        let lo = if virt >= n as f64 - 1.0 { n - 1 } else if virt < 0.0 { 0 } else { virt.floor() as usize };
        (lo, virt)
    };
    let mut pos: Vec<usize> = qs.iter().map(|&q| floor_of(q).0).collect();
    pos.sort_unstable();
    pos.dedup();
    multi_select(v, &pos);
    for (o, &q) in out.iter_mut().zip(qs) {
        let (lo, virt) = floor_of(q);
        let a = f64::from_bits(v[lo]);
        // above the end (and the unreachable below-zero case) numpy takes one order
        // statistic for both neighbours: the interpolation returns it unchanged
        *o = if virt >= n as f64 - 1.0 || virt < 0.0 {
            a
        } else {
            // v[lo + 1 ..= next placed position] holds the next order statistic (its minimum)
            let k = pos.partition_point(|&p| p <= lo);
            let end = pos.get(k).map_or(n, |&p| p + 1);
            let b = f64::from_bits(v[lo + 1..end].iter().fold(u64::MAX, |m, &x| m.min(x)));
            let t = virt - lo as f64;
            let d = b - a;
            if t >= 0.5 {
                b - d * (1.0 - t)
            } else {
                a + d * t
            }
        };
    }
}

/// Places the order statistics at the sorted, distinct positions `pos`: `v[p]` is then the
/// `p`-th smallest, everything left of it is ≤ it and everything right of it ≥ it. The
/// position nearest the middle of a block is selected first and each side is then done
/// with its own positions (a work list, not recursion: a caller's long list of
/// percentiles cannot exhaust the stack).
fn multi_select(v: &mut [u64], pos: &[usize]) {
    // (block start, block end, first position, end of positions)
    let mut work = vec![(0, v.len(), 0, pos.len())];
    while let Some((s, e, p0, p1)) = work.pop() {
        if p0 == p1 {
            continue;
        }
        let ps = &pos[p0..p1];
        let centre = s + (e - s) / 2;
        let m = ps.partition_point(|&p| p < centre);
        let m = if m == ps.len() || (m > 0 && centre - ps[m - 1] < ps[m] - centre) { m - 1 } else { m };
        let at = ps[m];
        v[s..e].select_nth_unstable(at - s);
        work.push((s, at, p0, p0 + m));
        work.push((at + 1, e, p0 + m + 1, p1));
    }
}

/// The running statistics of one summarised quantity (a component, or the position's
/// squared norm) at the checkpoints: `(rms, stderr)` from the sums of `s` and `s²` over
/// the first `c` OK samples (`s = x²`, resp. `|δp|²`).
#[inline]
fn running_rms(sum: f64, sum2: f64, c: usize) -> (f64, f64) {
    let kf = c as f64;
    let sk = kf.sqrt();
    let ms = sum / kf;
    let r = ms.sqrt();
    let se = if c > 1 {
        let var = (sum2 - kf * (ms * ms)) / (kf - 1.0);
        nan_max0(var).sqrt() / (2.0 * r * sk)
    } else {
        f64::NAN
    };
    (r, se)
}

/// The statistics of one summarised column (a component or the position): `rms`, the
/// keys of its percentiles (`f64::to_bits` of `|x|` resp. `|δp|` of the OK rows, in sample
/// order), whether its sum of squares is NaN, the running RMS and its standard error at
/// the checkpoints.
struct ColumnSummary {
    rms: f64,
    keys: Vec<u64>,
    nan: bool,
    conv_rms: Vec<f64>,
    conv_stderr: Vec<f64>,
}

/// One pass over the OK rows of `samples` (row-major, `k` components) for the `K` columns
/// `cols` and (when `with_pos`) the position: per column the keys of the percentiles and
/// the sums of `s` and `s²` in sample order (`s = x²` from `|x|`: the same square; the
/// position's `s = Σ_{c ∈ pos_cols} x_c²`), cut at the checkpoints. The `K` columns' sums
/// are independent chains of one loop (each in the order of numpy's cumulative sum), so
/// the pass is not bound by the latency of one addition chain. The position's RMS is from
/// numpy's pairwise sum of `s` (its `mean()` of a 1-D array). Returns the position first
/// (when asked for), then the columns.
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
fn summary_pass<const K: usize>(samples: &[f64], k: usize, status: &[u8], cols: [usize; K], with_pos: bool, pos_cols: &[usize], checkpoints: &[usize], n_ok: usize) -> Vec<ColumnSummary> {
    let ok = Status::Ok as u8;
    let nc = checkpoints.len();
    let nf = n_ok as f64;
    let np = if with_pos { n_ok } else { 0 };
    // the outputs written into their spare capacity (no zeroing first, no length
    // bookkeeping in the loop); their lengths are set to the rows written after it
    let mut keys: [Vec<u64>; K] = std::array::from_fn(|_| Vec::with_capacity(n_ok));
    let (mut pos_keys, mut pos_sq) = (Vec::<u64>::with_capacity(np), Vec::<f64>::with_capacity(np));
    let (mut conv, mut pos_conv) = (vec![[(0.0, 0.0); K]; nc], vec![(0.0, 0.0); nc]);
    let written;
    let (mut sum, mut sum2) = ([0.0f64; K], [0.0f64; K]);
    let (mut psum, mut psum2) = (0.0f64, 0.0f64);
    {
        let ks: [&mut [std::mem::MaybeUninit<u64>]; K] = keys.each_mut().map(|v| v.spare_capacity_mut());
        let (pk, psq) = (pos_keys.spare_capacity_mut(), pos_sq.spare_capacity_mut());
        let (mut seen, mut next) = (0usize, 0usize);
        let mut at = checkpoints.first().copied().unwrap_or(usize::MAX);
        for (row, &st) in samples.chunks_exact(k).zip(status) {
            if st != ok || seen >= n_ok {
                continue;
            }
            for j in 0..K {
                let x = row[cols[j]].abs();
                ks[j][seen].write(x.to_bits());
                let s = x * x;
                sum[j] += s;
                sum2[j] += s * s;
            }
            if with_pos {
                let mut ps = 0.0;
                for &c in pos_cols {
                    ps += row[c] * row[c];
                }
                psq[seen].write(ps);
                pk[seen].write(ps.sqrt().to_bits());
                psum += ps;
                psum2 += ps * ps;
            }
            seen += 1;
            if seen == at {
                for j in 0..K {
                    conv[next][j] = running_rms(sum[j], sum2[j], seen);
                }
                pos_conv[next] = running_rms(psum, psum2, seen);
                next += 1;
                at = checkpoints.get(next).copied().unwrap_or(usize::MAX);
            }
        }
        written = seen;
    }
    // SAFETY: the first `written` elements of each vector's spare capacity were written
    // above (`seen` counts the rows written; `written` ≤ n_ok, the capacity; the position's
    // vectors only when `with_pos`, else `np` = 0 and nothing is claimed)
    unsafe {
        for v in keys.iter_mut() {
            v.set_len(written);
        }
        if with_pos {
            pos_keys.set_len(written);
            pos_sq.set_len(written);
        }
    }
    let mut out: Vec<ColumnSummary> = Vec::with_capacity(K + 1);
    if with_pos {
        out.push(ColumnSummary {
            rms: (pairwise_sum(&pos_sq) / nf).sqrt(),
            keys: pos_keys,
            // a NaN value makes the sum of squares NaN (all terms are >= 0), and only then
            nan: psum.is_nan(),
            conv_rms: pos_conv.iter().map(|c| c.0).collect(),
            conv_stderr: pos_conv.iter().map(|c| c.1).collect(),
        });
    }
    for (j, key) in keys.into_iter().enumerate() {
        out.push(ColumnSummary {
            rms: (sum[j] / nf).sqrt(),
            keys: key,
            nan: sum[j].is_nan(),
            conv_rms: conv.iter().map(|c| c[j].0).collect(),
            conv_stderr: conv.iter().map(|c| c[j].1).collect(),
        });
    }
    out
}

/// The percentiles of one column from its keys (NaN where its values hold a NaN).
fn column_percentiles(c: &mut ColumnSummary, percentiles: &[f64]) -> Vec<f64> {
    let mut out = vec![f64::NAN; percentiles.len()];
    if !c.nan {
        percentiles_of_keys(&mut c.keys, percentiles, &mut out);
    }
    out
}

/// Monte Carlo summary of `samples` (row-major `(n, k)`) over the rows whose `status` is
/// OK, in sample order: RMS per component and of the position (`pos_cols`), the
/// `percentiles` of `|x|` and of `|δp|` (numpy's linear interpolation), and the running
/// RMS with its delta-method standard error over the first `checkpoints[j]` OK samples
/// (`se = sd(x²) / (2 rms √c)`; NaN for c = 1). The same arithmetic, in the same order, as
/// the numpy expressions it replaces (cumulative sums, `mean(0)`, pairwise `mean()` of the
/// position, `np.percentile`), so the values are bitwise numpy's. Serial; see
/// [`mc_summary_on`].
pub fn mc_summary(
    samples: &[f64],
    k: usize,
    status: &[u8],
    pos_cols: &[usize],
    percentiles: &[f64],
    checkpoints: &[usize],
) -> Result<McSummary> {
    mc_summary_on(samples, k, status, pos_cols, percentiles, checkpoints, Threads::Exactly(1))
}

/// [`mc_summary`] on up to `threads` threads: one pass over the samples for the sums,
/// the running values and the keys of the percentiles of every column (the columns'
/// sums as independent chains; components in groups of six), then one multi-selection
/// per column and the position, one task each; the values are bitwise the serial ones
/// whatever the thread count.
pub fn mc_summary_on(
    samples: &[f64],
    k: usize,
    status: &[u8],
    pos_cols: &[usize],
    percentiles: &[f64],
    checkpoints: &[usize],
    threads: Threads,
) -> Result<McSummary> {
    let n = status.len();
    if k == 0 || samples.len() != n * k {
        return Err(Error::Shape { name: "samples".into(), expected: format!("({n}, k >= 1)"), got: vec![samples.len()] });
    }
    if let Some(&c) = pos_cols.iter().find(|&&c| c >= k) {
        return Err(Error::Invalid(format!("pos_cols: column {c} out of range for {k} components")));
    }
    if let Some(q) = percentiles.iter().find(|q| !(0.0..=100.0).contains(*q)) {
        return Err(Error::Invalid(format!("percentiles must be in [0, 100], got {q}")));
    }
    let ok = Status::Ok as u8;
    let n_ok = status.iter().filter(|&&s| s == ok).count();
    if n_ok == 0 {
        return Err(Error::Invalid("no converged Monte Carlo sample to summarise".into()));
    }
    if checkpoints.iter().any(|&c| c == 0 || c > n_ok) || checkpoints.windows(2).any(|w| w[0] >= w[1]) {
        return Err(Error::Invalid(format!("checkpoints must increase within 1..={n_ok}")));
    }
    // the position first, then the components in order
    let pass = |first: usize, with_pos: bool| -> Vec<ColumnSummary> {
        let left = k - first;
        let p = |c| summary_pass::<1>(samples, k, status, [c], with_pos, pos_cols, checkpoints, n_ok);
        match left {
            l if l >= 6 => summary_pass::<6>(samples, k, status, std::array::from_fn(|j| first + j), with_pos, pos_cols, checkpoints, n_ok),
            4 => summary_pass::<4>(samples, k, status, std::array::from_fn(|j| first + j), with_pos, pos_cols, checkpoints, n_ok),
            _ => p(first),
        }
    };
    let mut done: Vec<ColumnSummary> = Vec::with_capacity(k + 1);
    while done.len() < k + 1 {
        let first = done.len().saturating_sub(1);
        done.extend(pass(first, done.is_empty()));
    }
    let workers = threads.workers(done.len());
    let pct: Vec<Vec<f64>> = if workers <= 1 {
        done.iter_mut().map(|c| column_percentiles(c, percentiles)).collect()
    } else {
        let cells: Vec<std::sync::Mutex<(&mut ColumnSummary, Vec<f64>)>> = done.iter_mut().map(|c| std::sync::Mutex::new((c, Vec::new()))).collect();
        let next = std::sync::atomic::AtomicUsize::new(0);
        rayon::scope(|sc| {
            for _ in 0..workers {
                sc.spawn(|_| loop {
                    let t = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(cell) = cells.get(t) else { break };
                    let mut g = cell.lock().unwrap_or_else(|e| e.into_inner());
                    let (c, out) = &mut *g;
                    *out = column_percentiles(c, percentiles);
                });
            }
        });
        cells.into_iter().map(|c| c.into_inner().unwrap_or_else(|e| e.into_inner()).1).collect()
    };
    let nc = checkpoints.len();
    let nq = percentiles.len();
    let mut out = McSummary {
        n_ok,
        rms: vec![0.0; k],
        rms_position: done[0].rms,
        percentiles: vec![0.0; nq * k],
        percentiles_position: pct[0].clone(),
        conv_rms: vec![0.0; nc * k],
        conv_stderr: vec![0.0; nc * k],
        conv_rms_position: done[0].conv_rms.clone(),
        conv_stderr_position: done[0].conv_stderr.clone(),
    };
    for (j, (c, p)) in done[1..].iter().zip(&pct[1..]).enumerate() {
        out.rms[j] = c.rms;
        for q in 0..nq {
            out.percentiles[q * k + j] = p[q];
        }
        for i in 0..nc {
            out.conv_rms[i * k + j] = c.conv_rms[i];
            out.conv_stderr[i * k + j] = c.conv_stderr[i];
        }
    }
    Ok(out)
}

/// The checkpoints of the running estimates of `n` OK samples: the distinct values of
/// `clip(round(geomspace(min(10, n), n, 16)), 1, n)` with numpy's end points (exact) and
/// inner points `10^(log10 a + k (log10 n − log10 a) / 15)`, rounded half to even as
/// Python's `round` (the same libm `log10` / `pow` as CPython's `math.log10` and `**`).
pub fn mc_checkpoints(n: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let a = n.min(10);
    let (la, ln) = ((a as f64).log10(), (n as f64).log10());
    let step = (ln - la) / 15.0;
    let mut v: Vec<usize> = std::iter::once(a as f64)
        .chain((1..15).map(|k| 10f64.powf(k as f64 * step + la)))
        .chain(std::iter::once(n as f64))
        .map(|x| (x.round_ties_even() as usize).clamp(1, n))
        .collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// Everything a cable Monte Carlo call returns besides the samples (see
/// [`cable_monte_carlo_summary`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CableMcExtras {
    /// The summary of the OK samples.
    pub summary: McSummary,
    /// Its checkpoints ([`mc_checkpoints`] of the OK count).
    pub checkpoints: Vec<usize>,
    /// Analytic RMS (6,) of the linear error model.
    pub linear_rms: [f64; 6],
    /// Su's bound at `factor` × σ: worst, from the lengths, from the anchors (6 each).
    pub bound: CableBound,
}

/// Analytic RMS of the linear error model for independent zero-mean errors with standard
/// deviations `sig` at the pose last passed to IK in `s` (`J_l⁻¹` in `s.jinv`):
/// `√diag(J_l⁻¹ diag(σ_l,i² + Σ_c (Rᵀu_i)_c² σ_b,ic² + Σ_c u_ic² σ_a,ic²) J_l⁻ᵀ)`.
fn cable_linear_rms(s: &CableScratch, m: usize, sig: &CableSigmas) -> [f64; 6] {
    let rt = s.data.rot.transpose();
    let var: Vec<f64> = (0..m)
        .map(|i| {
            let u = s.data.u[i];
            let w = rt * u;
            let (mut vp, mut vb) = (0.0, 0.0);
            for c in 0..3 {
                vp += w[c] * w[c] * (sig.dp_platform[3 * i + c] * sig.dp_platform[3 * i + c]);
                vb += u[c] * u[c] * (sig.dp_base[3 * i + c] * sig.dp_base[3 * i + c]);
            }
            sig.dl[i] * sig.dl[i] + vp + vb
        })
        .collect();
    std::array::from_fn(|k| (0..m).map(|i| s.jinv[k * m + i] * var[i] * s.jinv[k * m + i]).sum::<f64>().sqrt())
}

/// The rest of a cable Monte Carlo call after its samples: the summary of the OK samples
/// (`pos_cols` 0..3, [`mc_checkpoints`]; [`mc_summary_on`]), the analytic RMS of the linear
/// model at `pose` and Su's bound at `factor` × σ ([`cable_bound_batch`] of the pose), so
/// that a caller crosses into Rust once. No OK sample is an error (that of
/// [`mc_summary_on`]); errors of the bound's tolerances (`factor` × σ
/// beyond the float range) are those of [`cable_bound_batch`].
#[allow(clippy::too_many_arguments)]
pub fn cable_monte_carlo_summary(
    model: &CableModel,
    pose: &[f64; 6],
    sig: &CableSigmas,
    mc: &McBatch,
    percentiles: &[f64],
    factor: f64,
    threads: Threads,
) -> Result<CableMcExtras> {
    let m = model.n_cables();
    sig.check(m)?;
    let ok = Status::Ok as u8;
    let n_ok = mc.status.iter().filter(|&&s| s == ok).count();
    let checkpoints = mc_checkpoints(n_ok);
    // no OK sample: the error of mc_summary_on, before the bound's
    let summary = mc_summary_on(&mc.samples, 6, &mc.status, &[0, 1, 2], percentiles, &checkpoints, threads)?;
    let mut s = CableScratch::new(model);
    let mut linear_rms = [f64::NAN; 6];
    if inverse_kinematics(model, &mut s.data, pose) == Status::Ok && jl_inverse(&s.data, m, &mut s.jac, &mut s.jinv) == Status::Ok {
        linear_rms = cable_linear_rms(&s, m, sig);
    }
    let scaled = |v: &[f64]| v.iter().map(|x| factor * x).collect::<Vec<f64>>();
    let tol = CableTolerances { dl: scaled(&sig.dl), dp_platform: scaled(&sig.dp_platform), dp_base: scaled(&sig.dp_base) };
    let bound = cable_bound_batch(model, pose, &tol, Threads::Exactly(1))?;
    Ok(CableMcExtras { summary, checkpoints, linear_rms, bound })
}

/// `max(v, 0)` propagating NaN (numpy's `np.maximum`, Python's `max(v, 0.0)`).
fn nan_max0(v: f64) -> f64 {
    if v.is_nan() || v >= 0.0 {
        v
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_by_multi_selection_match_a_full_sort() {
        // order statistics from a full sort (an independent way), numpy's type-7 formula
        let mut st = 7u64;
        let mut next = || {
            st = st.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (st >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [1usize, 2, 3, 5, 17, 100, 1000, 1001, 4000] {
            let qsets: Vec<Vec<f64>> = vec![
                vec![50.0, 95.0, 99.0],
                vec![99.0, 0.0, 100.0, 50.0, 50.0],
                (0..=200).map(|i| i as f64 * 0.5).collect(),
                (0..40).map(|_| 100.0 * next()).collect(),
            ];
            for qs in qsets {
                // with ties (a coarse grid) and without
                let grid = n % 2 == 1;
                let v: Vec<f64> = (0..n).map(|_| if grid { (next() * 20.0).floor() * 0.25 } else { next() }).collect();
                let mut sorted = v.clone();
                sorted.sort_by(|a, b| a.total_cmp(b));
                let mut work: Vec<u64> = v.iter().map(|x| x.to_bits()).collect();
                let mut got = vec![0.0; qs.len()];
                percentiles_linear(&mut work, &qs, &mut got);
                for (g, &q) in got.iter().zip(&qs) {
                    let virt = (n as f64 - 1.0) * (q / 100.0);
                    let lo = (virt.floor() as usize).min(n - 1);
                    let a = sorted[lo];
                    let want = if lo + 1 >= n {
                        a
                    } else {
                        let (b, t) = (sorted[lo + 1], virt - lo as f64);
                        if t >= 0.5 { b - (b - a) * (1.0 - t) } else { a + (b - a) * t }
                    };
                    assert_eq!(g.to_bits(), want.to_bits(), "n {n} q {q}: {g} vs {want}");
                }
            }
        }
        for bad in [f64::NAN, -1.0] {
            let mut v = vec![1f64.to_bits(), bad.to_bits(), 2f64.to_bits()];
            let mut out = [0.0; 2];
            percentiles_linear(&mut v, &[10.0, 90.0], &mut out);
            assert!(out.iter().all(|x| x.is_nan()));
        }
    }

    #[test]
    fn mc_summary_threads_agree_bitwise_and_with_a_sort() {
        // heavy-tailed values with ties and failed rows; every thread count gives the serial
        // bits, and the percentiles are those of a full sort of |x| (an independent way)
        let mut st = 11u64;
        let mut next = || {
            st = st.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (st >> 11) as f64 / (1u64 << 53) as f64
        };
        let (n, k) = (3001, 5);
        let s: Vec<f64> = (0..n * k).map(|i| if i % 7 == 0 { 0.5 } else { (next() - 0.5) / (next() + 1e-3) }).collect();
        let status: Vec<u8> = (0..n).map(|r| if r % 13 == 4 { Status::NotConverged as u8 } else { 0 }).collect();
        let qs = [99.0, 0.0, 50.0, 12.5, 100.0, 95.0];
        let ck = [1, 2, 10, 100, 2000];
        let serial = mc_summary(&s, k, &status, &[0, 2, 4], &qs, &ck).unwrap();
        for t in [Threads::Exactly(2), Threads::Exactly(3), Threads::All] {
            let par = mc_summary_on(&s, k, &status, &[0, 2, 4], &qs, &ck, t).unwrap();
            let bits = |v: &McSummary| {
                let mut b: Vec<u64> = [&v.rms, &v.percentiles, &v.percentiles_position, &v.conv_rms, &v.conv_stderr, &v.conv_rms_position, &v.conv_stderr_position]
                    .iter()
                    .flat_map(|x| x.iter().map(|y| y.to_bits()))
                    .collect();
                b.push(v.rms_position.to_bits());
                b
            };
            assert_eq!(bits(&serial), bits(&par), "{t:?}");
        }
        let okrows: Vec<usize> = (0..n).filter(|&r| status[r] == 0).collect();
        let m = okrows.len();
        for j in 0..k {
            let mut col: Vec<f64> = okrows.iter().map(|&r| s[r * k + j].abs()).collect();
            col.sort_by(|a, b| a.total_cmp(b));
            for (qi, &q) in qs.iter().enumerate() {
                let virt = (m as f64 - 1.0) * (q / 100.0);
                let lo = (virt.floor() as usize).min(m - 1);
                let want = if lo + 1 >= m { col[lo] } else { col[lo] + (col[lo + 1] - col[lo]) * (virt - lo as f64) };
                let got = serial.percentiles[qi * k + j];
                assert!((got - want).abs() <= 1e-12 * want.abs().max(1.0), "{j} {q}: {got} vs {want}");
            }
            let ms: f64 = okrows.iter().map(|&r| s[r * k + j] * s[r * k + j]).sum::<f64>() / m as f64;
            assert!((serial.rms[j] - ms.sqrt()).abs() <= 1e-12 * ms.sqrt());
        }
    }

    #[test]
    fn mc_summary_order_statistics_and_moments() {
        // |x| = 0, 1, ..., 10 shuffled in column 0 (linear-interpolation percentiles
        // q/10 at q %), constant ±2 in the others (rms 2, zero spread); row 3 failed
        let vals = [7.0, -3.0, 10.0, 99.0, 0.0, 5.0, -1.0, 9.0, 2.0, -8.0, 4.0, 6.0];
        let n = vals.len();
        let mut s = Vec::new();
        let mut st = Vec::new();
        for (r, v) in vals.iter().enumerate() {
            let sign = if r % 2 == 0 { 1.0 } else { -1.0 };
            s.extend_from_slice(&[*v, 2.0 * sign, -2.0, 2.0]);
            st.push(if r == 3 { Status::NotConverged as u8 } else { 0 });
        }
        let out = mc_summary(&s, 4, &st, &[1, 2], &[0.0, 25.0, 50.0, 95.0, 100.0], &[1, 2, 11]).unwrap();
        assert_eq!(out.n_ok, n - 1);
        for (qi, want) in [0.0, 2.5, 5.0, 9.5, 10.0].iter().enumerate() {
            assert!((out.percentiles[qi * 4] - want).abs() < 1e-12, "{qi}: {}", out.percentiles[qi * 4]);
            assert_eq!(out.percentiles[qi * 4 + 1], 2.0);
            assert!((out.percentiles_position[qi] - 8f64.sqrt()).abs() < 1e-15);
        }
        let ms0: f64 = vals.iter().enumerate().filter(|(r, _)| *r != 3).map(|(_, v)| v * v).sum::<f64>() / 11.0;
        assert!((out.rms[0] - ms0.sqrt()).abs() < 1e-14);
        assert_eq!(&out.rms[1..], &[2.0, 2.0, 2.0]);
        assert_eq!(out.rms_position, 8f64.sqrt());
        // running values: after 1 sample no standard error; constant columns have none
        assert!(out.conv_stderr[0].is_nan() && out.conv_stderr_position[0].is_nan());
        assert_eq!(out.conv_rms[0], 7.0);
        assert_eq!(out.conv_stderr[2 * 4 + 1], 0.0);
        assert_eq!(out.conv_stderr_position[2], 0.0);
        assert_eq!(out.conv_rms[2 * 4], out.rms[0]);
        // bad checkpoints / columns / percentiles / nothing OK
        assert!(mc_summary(&s, 4, &st, &[1], &[50.0], &[12]).is_err());
        assert!(mc_summary(&s, 4, &st, &[1], &[50.0], &[3, 2]).is_err());
        assert!(mc_summary(&s, 4, &st, &[4], &[50.0], &[2]).is_err());
        assert!(mc_summary(&s, 4, &st, &[1], &[-1.0], &[2]).is_err());
        assert!(mc_summary(&s, 4, &[3; 12], &[1], &[50.0], &[]).is_err());
    }

    #[test]
    fn pairwise_sum_is_a_sum() {
        let v: Vec<f64> = (0..1000).map(|k| k as f64).collect();
        assert_eq!(pairwise_sum(&v), 499_500.0);
        assert_eq!(pairwise_sum(&v[..5]), 10.0);
        assert_eq!(pairwise_sum(&[]), 0.0);
    }

    fn fast_tol(dl: f64, dp: f64) -> CableTolerances {
        CableTolerances { dl: vec![dl; 6], dp_platform: vec![dp; 18], dp_base: vec![dp; 18] }
    }

    #[test]
    fn rng_is_deterministic_and_roughly_normal() {
        let mut a = SampleRng::new(7, 3);
        let mut b = SampleRng::new(7, 3);
        let xa: Vec<f64> = (0..10).map(|_| a.normal()).collect();
        let xb: Vec<f64> = (0..10).map(|_| b.normal()).collect();
        assert_eq!(xa, xb);
        let mut c = SampleRng::new(7, 4);
        assert_ne!(xa[0], c.normal());
        // mean ~ 0, variance ~ 1 over 40000 draws (5 sigma limits)
        let n = 40000;
        let (mut s, mut s2) = (0.0, 0.0);
        for k in 0..n {
            let z = SampleRng::new(1, k).normal();
            s += z;
            s2 += z * z;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 5.0 / (n as f64).sqrt());
        assert!((var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt());
    }

    /// Standard normal CDF from the complementary error function (Numerical Recipes'
    /// Chebyshev `erfc`, |error| < 1.2e-7): an independent check of the ziggurat.
    fn phi(x: f64) -> f64 {
        let z = x.abs() / std::f64::consts::SQRT_2;
        let t = 1.0 / (1.0 + 0.5 * z);
        let c = [-1.26551223, 1.00002368, 0.37409196, 0.09678418, -0.18628806, 0.27886807, -1.13520398, 1.48851587, -0.82215223, 0.17087277];
        let poly = c.iter().rev().fold(0.0, |acc, &k| acc * t + k);
        let erfc = t * (-z * z + poly).exp();
        if x >= 0.0 {
            1.0 - 0.5 * erfc
        } else {
            0.5 * erfc
        }
    }

    #[test]
    fn exp_so3_matches_rodrigues_on_both_branches() {
        for &t in &[0.0, 1e-12, 1e-6, 1e-3, 0.0099, 0.0101, 0.05, 0.0999, 0.1001, 0.3, 2.0] {
            let phi = Vector3::new(0.48, -0.6, 0.64) * t; // unit direction
            let r = Matrix3::from_fn(|i, j| exp_so3(&[phi.x, phi.y, phi.z])[i][j]);
            let want = Rotation3::new(phi).into_inner();
            assert!((r - want).abs().max() < 4e-16, "θ = {t}: {}", (r - want).abs().max());
            assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 4e-16);
        }
    }

    #[test]
    fn chord_fk_meets_the_newton_tolerance_and_falls_back_when_far() {
        let model = CableModel::fast_2001();
        let pose = [1.0, -2.0, -148.0, 0.02, -0.01, 0.03];
        let mut data = CableData::new(&model);
        assert_eq!(inverse_kinematics(&model, &mut data, &pose), Status::Ok);
        let (mut jac, mut jinv) = (vec![0.0; 36], vec![0.0; 36]);
        assert_eq!(jl_inverse(&data, 6, &mut jac, &mut jinv), Status::Ok);
        let p0 = Vector3::new(pose[0], pose[1], pose[2]);
        let r0 = data.rot;
        // perturbed geometry and lengths (cm-level): the chord reaches Newton's answer
        let base: Vec<Vector3<f64>> = model.base.iter().enumerate().map(|(i, a)| a + Vector3::new(0.003, -0.002, 0.001) * (i as f64 - 2.5)).collect();
        let lens: Vec<f64> = data.lengths.iter().enumerate().map(|(i, l)| l + 0.03 * (i as f64 - 2.0)).collect();
        let c = cable_fk_chord6(&base, &model.platform, &lens, p0, r0, &jinv, 8);
        let n = cable_fk_newton(&base, &model.platform, &lens, p0, r0, 50);
        assert_eq!(c.status, Status::Ok);
        let scale = lens.iter().fold(1.0f64, |s, v| s.max(*v));
        assert!(c.residual <= 1e-13 * scale, "{} vs {}", c.residual, 1e-13 * scale);
        assert!(c.iterations <= 8);
        assert!((c.p - n.p).abs().max() < 1e-9 && (c.rot - n.rot).abs().max() < 1e-9, "{} {} {:?}", (c.p - n.p).abs().max(), (c.rot - n.rot).abs().max(), (n.status, n.residual));
        // far from the start (10 m): the chord stalls, Newton takes over and converges
        let far: Vec<f64> = data.lengths.iter().enumerate().map(|(i, l)| l + 10.0 * ((i % 3) as f64 - 1.0)).collect();
        let c = cable_fk_chord6(&base, &model.platform, &far, p0, r0, &jinv, 2);
        let n = cable_fk_newton(&base, &model.platform, &far, p0, r0, 50);
        assert_eq!(c.status, n.status);
        if n.status == Status::Ok {
            assert!((c.p - n.p).abs().max() < 1e-8);
        }
    }

    #[test]
    fn ziggurat_normals_pass_kolmogorov_smirnov_and_fill_the_tails() {
        // 200 000 draws over many streams (several per stream: the layer/uniform bits of
        // consecutive draws must be independent too)
        let mut z: Vec<f64> = (0..50_000u64).flat_map(|k| {
            let mut r = SampleRng::new(3, k);
            [r.normal(), r.normal(), r.normal(), r.normal()]
        }).collect();
        z.sort_by(f64::total_cmp);
        let n = z.len() as f64;
        let d = z.iter().enumerate().map(|(i, &x)| {
            let f = phi(x);
            (f - i as f64 / n).abs().max(((i + 1) as f64 / n - f).abs())
        }).fold(0.0, f64::max);
        // KS critical value at significance 1e-3: 1.95 / √n
        assert!(d < 1.95 / n.sqrt(), "KS distance {d}");
        // tails (erfc(t/√2) by mpmath): P(|z| > R = 3.6542) = 2.581e-4 (the tail branch),
        // P(|z| > 4) = 6.33e-5
        let beyond = |t: f64| z.iter().filter(|v| v.abs() > t).count() as f64 / n;
        for (t, p) in [(ZIG_R, 2.581e-4), (4.0, 6.334e-5), (2.0, 0.0455)] {
            let sd = (p * (1.0 - p) / n).sqrt();
            assert!((beyond(t) - p).abs() < 5.0 * sd, "P(|z| > {t}) = {} vs {p}", beyond(t));
        }
        // symmetric, and the 4th moment of a normal
        let m4 = z.iter().map(|v| v.powi(4)).sum::<f64>() / n;
        assert!((m4 - 3.0).abs() < 0.1, "kurtosis {m4}");
        assert!(z.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn lower_bound_dl_holds_for_position_components() {
        // Σ_i |J_l⁻¹|_ki ≥ 1 / max_i |J_l[i, k]| ≥ 1 for position (docs §2.3)
        let model = CableModel::fast_2001();
        let b = cable_bound_batch(&model, &[0.0, 0.0, -150.0, 0.0, 0.0, 0.0], &fast_tol(0.1, 0.0), Threads::Exactly(1)).unwrap();
        for k in 0..3 {
            assert!(b.worst[k] >= 0.1 - 1e-12);
        }
        for k in 3..6 {
            assert!(b.worst[k] >= 0.1 / 3.0 - 1e-12);
        }
    }

    #[test]
    fn fk_inverts_ik_and_bad_rows_are_flagged() {
        let model = CableModel::fast_2001();
        let pose = [1.0, -2.0, -148.0, 0.05, -0.03, 0.02];
        let mut d = CableData::new(&model);
        inverse_kinematics(&model, &mut d, &pose);
        let mut l = d.lengths.clone();
        l.extend_from_slice(&[f64::NAN; 6]);
        let (p, _, st) = cable_fk_batch(&model, &l, &[0.0, 0.0, -150.0, 0.0, 0.0, 0.0], 50, Threads::Exactly(1)).unwrap();
        assert_eq!(st, vec![0, Status::InvalidInput.code()]);
        for k in 0..6 {
            assert!((p[k] - pose[k]).abs() < 1e-9);
        }
    }

    #[test]
    fn fill_draws_what_draw_draws() {
        let sig: Vec<f64> = (0..5000).map(|k| 0.5 + (k % 7) as f64).collect();
        for dist in [Distribution::Normal, Distribution::Uniform] {
            let (mut a, mut b) = (SampleRng::new(3, 9), SampleRng::new(3, 9));
            let mut got = vec![0.0; sig.len()];
            a.fill(dist, &sig, &mut got);
            let want: Vec<f64> = sig.iter().map(|s| dist.draw(&mut b, *s)).collect();
            assert_eq!(got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), want.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
            assert_eq!(a.uniform().to_bits(), b.uniform().to_bits());
        }
        // four streams per AVX2 register: bitwise the scalar streams (2000 quads × 42
        // draws: about a thousand lanes take the wedge / tail path)
        #[cfg(target_arch = "x86_64")]
        if small::has_avx2() {
            let sig: [f64; 42] = std::array::from_fn(|j| 0.01 + j as f64);
            let mut rare = 0;
            for q in 0..2000u64 {
                let mut states = [0, 1, 2, 3].map(|k| SampleRng::new(5, 4 * q + k).state);
                let mut out = [[0.0; 4]; 42];
                unsafe { fill_normal4(&mut states, &sig, &mut out) };
                for k in 0..4 {
                    let mut rng = SampleRng::new(5, 4 * q + k as u64);
                    let mut want = [0.0; 42];
                    rng.fill(Distribution::Normal, &sig, &mut want);
                    for j in 0..42 {
                        assert_eq!(out[j][k].to_bits(), want[j].to_bits(), "quad {q} lane {k} draw {j}");
                        rare += usize::from((out[j][k] / sig[j]).abs() > 3.0);
                    }
                    assert_eq!(states[k], rng.state);
                }
            }
            assert!(rare > 500, "{rare}");
        }
    }

    /// The exact-FK Monte Carlo samples (6 cables: first-order start, bounded Newton in
    /// lanes, fallback) against Gauss-Newton of the same perturbed robot from the nominal
    /// pose, and the residual of the perturbed robot at the returned pose (recomputed
    /// with nalgebra from the sample itself).
    #[test]
    fn monte_carlo_fk6_matches_newton_on_the_same_draws() {
        let model = CableModel::fast_2001();
        let pose = [1.0, -2.0, -148.0, 0.02, -0.01, 0.03];
        let mut data = CableData::new(&model);
        assert_eq!(inverse_kinematics(&model, &mut data, &pose), Status::Ok);
        let (mut jac, mut jinv) = (vec![0.0; 36], vec![0.0; 36]);
        assert_eq!(jl_inverse(&data, 6, &mut jac, &mut jinv), Status::Ok);
        let nom = Nominal6::new(&model, &data, &jinv, &pose);
        let p0 = Vector3::new(pose[0], pose[1], pose[2]);
        let r0 = data.rot;
        // Su's tolerances as 3 sigma, then errors 9 × larger (some samples take the
        // fallback); 403 samples: the last 3 go one by one
        for (dl, dp, dist) in [(0.1 / 3.0, 0.01 / 3.0, Distribution::Normal), (0.3, 0.03, Distribution::Normal), (0.1 / 3.0, 0.01 / 3.0, Distribution::Uniform)] {
            let mc = cable_monte_carlo(&model, &pose, 403, &fast_tol(dl, dp), 7, dist, McMethod::Fk, true, Threads::Exactly(1)).unwrap();
            let mut compared = 0;
            for k in 0..403 {
                let e = &mc.draws[42 * k..42 * k + 42];
                let base: Vec<Vector3<f64>> = (0..6).map(|i| model.base[i] + Vector3::new(e[24 + 3 * i], e[25 + 3 * i], e[26 + 3 * i])).collect();
                let plat: Vec<Vector3<f64>> = (0..6).map(|i| model.platform[i] + Vector3::new(e[6 + 3 * i], e[7 + 3 * i], e[8 + 3 * i])).collect();
                let lens: Vec<f64> = (0..6).map(|i| data.lengths[i] + e[i]).collect();
                let newton = cable_fk_newton(&base, &plat, &lens, p0, r0, 50);
                let x = &mc.samples[6 * k..6 * k + 6];
                // where Newton from the nominal pose converges, the same pose (Newton can
                // fail to converge on the largest errors; then the sample's residual is
                // checked alone)
                if newton.status == Status::Ok {
                    assert_eq!(mc.status[k], 0, "sample {k} ({dl})");
                    compared += 1;
                    let phi = rotation_error(&newton.rot, &r0);
                    let want = [newton.p.x - p0.x, newton.p.y - p0.y, newton.p.z - p0.z, phi.x, phi.y, phi.z];
                    for c in 0..6 {
                        assert!((x[c] - want[c]).abs() < 1e-9, "sample {k}: {x:?} vs {want:?}");
                    }
                }
                if mc.status[k] != 0 {
                    continue;
                }
                let p = p0 + Vector3::new(x[0], x[1], x[2]);
                let rot = Rotation3::new(Vector3::new(x[3], x[4], x[5])).into_inner() * r0;
                let scale = lens.iter().fold(1.0f64, |s, v| s.max(*v));
                let res = (0..6).map(|i| ((p + rot * plat[i] - base[i]).norm() - lens[i]).abs()).fold(0.0, f64::max);
                assert!(res <= 2e-13 * scale, "sample {k}: residual {res}");
            }
            assert!(compared > 300, "{compared}");
            // the large errors exercise the fallback: some samples miss the two-step bound
            if dl > 0.1 {
                let fb = (0..403).filter(|&k| {
                    let e: [f64; 42] = mc.draws[42 * k..42 * k + 42].try_into().unwrap();
                    let f = nom.two_steps_one(&e);
                    !(f.bound <= f.tol)
                });
                assert!(fb.count() > 0);
            }
        }
    }

    #[test]
    fn fk6_lanes_are_bitwise_the_scalar_path() {
        if !small::has_avx2() {
            return;
        }
        let model = CableModel::fast_2001();
        let pose = [0.5, 1.0, -149.0, -0.01, 0.02, 0.0];
        let mut s0 = CableScratch::new(&model);
        assert_eq!(inverse_kinematics(&model, &mut s0.data, &pose), Status::Ok);
        assert_eq!(jl_inverse(&s0.data, 6, &mut s0.jac, &mut s0.jinv), Status::Ok);
        let nom = Nominal6::new(&model, &s0.data, &s0.jinv, &pose);
        // small, large and huge errors (the last give non-finite or infinite bounds)
        let sig: Vec<f64> = [0.03; 6].into_iter().chain([0.003; 36]).collect();
        let es: Vec<[f64; 42]> = (0..96)
            .map(|k| {
                let mut e = [0.0; 42];
                SampleRng::new(1, k).fill(Distribution::Normal, &sig, &mut e);
                e.map(|v| v * [1.0, 30.0, 1e4][k as usize % 3])
            })
            .collect();
        let mut quads = vec![Fk6 { x: [0.0; 6], log_ok: 0.0, rot: [[0.0; 3]; 3], bound: 0.0, tol: 0.0 }; 96];
        for (e, o) in es.chunks_exact(4).zip(quads.chunks_exact_mut(4)) {
            let e4: [[f64; 4]; 42] = std::array::from_fn(|j| std::array::from_fn(|k| e[k][j]));
            unsafe { nom.two_steps_quad(&e4, o) };
        }
        let bits = |f: &Fk6| (f.x.map(f64::to_bits), f.log_ok.to_bits(), f.rot.map(|r| r.map(f64::to_bits)), f.bound.to_bits(), f.tol.to_bits());
        let mut ok = 0;
        for (e, q) in es.iter().zip(&quads) {
            let one = nom.two_steps_one(e);
            assert_eq!(bits(q), bits(&one));
            ok += usize::from(one.bound <= 3e-11);
        }
        assert!(ok >= 32, "{ok}");
    }

    #[test]
    fn small_log_inverts_exp_and_flags_large_angles() {
        let r0 = rotation_zyx(0.3, -0.2, 0.1);
        let r0 = rows_of_matrix(&r0);
        for &t in &[0.0, 1e-9, 1e-4, 0.02, 0.06, 0.0999, 0.1003, 1.2, 3.0, 3.1] {
            let phi = Vector3::new(0.48, -0.6, 0.64) * t;
            // rotation by φ (nalgebra's Rodrigues) after R₀
            let rot = mat_mul(&rows_of_matrix(&Rotation3::new(phi).into_inner()), &r0);
            let (got, ok) = small_log(&rot, &r0);
            assert_eq!(ok == 1.0, t < 0.1002, "θ = {t}"); // sin θ < 0.1
            if ok == 1.0 {
                let err = (Vector3::from(got) - phi).abs().max();
                assert!(err < 2e-16 + 4e-16 * t, "θ = {t}: {err}");
            }
        }
    }

    #[test]
    fn monte_carlo_threads_agree_bitwise() {
        let model = CableModel::fast_2001();
        let pose = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0];
        let sig = fast_tol(0.03, 0.003);
        for method in [McMethod::Linear, McMethod::Fk] {
            let a = cable_monte_carlo(&model, &pose, 600, &sig, 5, Distribution::Normal, method, true, Threads::Exactly(1)).unwrap();
            let b = cable_monte_carlo(&model, &pose, 600, &sig, 5, Distribution::Normal, method, true, Threads::Exactly(2)).unwrap();
            assert_eq!(a.samples.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), b.samples.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
            assert_eq!(a.draws, b.draws);
            assert!(a.status.iter().all(|&s| s == 0));
        }
        let h4 = H4Model::chapter_example();
        let hs = H4Tolerances { dq: [0.003; 4], dm: [0.003; 4], dp: [0.003; 12] };
        let a = h4_monte_carlo(&h4, &[5.0, -5.0, -30.0, 0.5], &[1.0; 4], 700, &hs, 1, Distribution::Uniform, McMethod::Fk, false, Threads::Exactly(1)).unwrap();
        let b = h4_monte_carlo(&h4, &[5.0, -5.0, -30.0, 0.5], &[1.0; 4], 700, &hs, 1, Distribution::Uniform, McMethod::Fk, false, Threads::Exactly(2)).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn a_bound_beyond_the_float_range_is_a_status() {
        // Eq. (49) is linear in the tolerances: 1e300 gives 1e301 times the bound of 0.1
        // (finite), 1e308 overflows the sum and is OUT_OF_BOUNDS with NaN, never inf + OK
        let model = CableModel::fast_2001();
        let home = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0];
        let b1 = cable_bound_batch(&model, &home, &fast_tol(0.1, 0.1), Threads::Exactly(1)).unwrap();
        let big = cable_bound_batch(&model, &home, &fast_tol(0.1, 1e300), Threads::Exactly(1)).unwrap();
        assert_eq!(big.status, vec![0]);
        for k in 0..6 {
            assert!(big.worst[k].is_finite() && (big.from_anchors[k] / b1.from_anchors[k] - 1e301).abs() < 1e289);
        }
        let over = cable_bound_batch(&model, &home, &fast_tol(0.1, 1e308), Threads::Exactly(1)).unwrap();
        assert_eq!(over.status, vec![Status::OutOfBounds.code()]);
        assert!(over.worst.iter().all(|v| v.is_nan()));
        let h4 = H4Model::chapter_example();
        let tol = H4Tolerances { dq: [1e308; 4], dm: [1e308; 4], dp: [1e308; 12] };
        let b = h4_bound_batch(&h4, &[0.0, 0.0, -42.0, 0.0], &[1.0; 4], &tol, Threads::Exactly(1)).unwrap();
        assert_eq!(b.status, vec![Status::OutOfBounds.code()]);
        assert!(b.worst.iter().all(|v| v.is_nan()));
    }

    #[test]
    fn h4_bound_flags_unreachable() {
        let h4 = H4Model::chapter_example();
        let tol = H4Tolerances { dq: [0.01; 4], dm: [0.01; 4], dp: [0.01; 12] };
        let b = h4_bound_batch(&h4, &[0.0, 0.0, -42.0, 0.0, 500.0, 0.0, -42.0, 0.0], &[1.0; 4], &tol, Threads::Exactly(1)).unwrap();
        assert_eq!(b.status, vec![0, Status::Unreachable.code()]);
        assert!(b.worst[4].is_nan() && b.worst[0] > 0.0);
    }
}
