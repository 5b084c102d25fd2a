//! Tension distribution for m ≥ 6 cables: tensions `f` with `Jᵀ f = w` and
//! `f_min ≤ f ≤ f_max` (`docs/derivations/forces.md` §4.5).
//!
//! Methods (the same as the numpy oracle `reference.forces.tension_distribution`):
//!
//! * **closed form** (Pott, Bruckmann & Mikelsons 2009): `f = f_m + pinv(Jᵀ)(w − Jᵀ f_m)`,
//!   `f_m = (f_min + f_max)/2`, the minimiser of `‖f − f_m‖₂` on `Jᵀ f = w`; within the
//!   bounds it is the exact bounded optimum (`exact`/`optimal`), else `not-found`;
//! * **improved closed form** (Pott 2014): fix the most violating cable at its violated
//!   bound, drop it and repeat while the free cables keep the rank (`heuristic`/`feasible`
//!   after a drop);
//! * **exact QP** `min ‖f − f_m‖₂` with the bounds: null-space parametrisation
//!   `f = f₀ + N λ` and least-distance programming through NNLS (Lawson & Hanson Ch. 23),
//!   optimal or certified infeasible;
//! * **LP** `min Σ f` (`lp-sum`) or `min max f` (`lp-max`): a dense bounded-variable
//!   two-phase primal simplex on the scaled problem (the oracle uses HiGHS); optimal or
//!   certified infeasible; `f_max` may be +∞;
//! * **auto**: improved closed form, then the fallback (QP by default).
//!
//! The pseudo-inverse solves use a Householder QR of the free rows of `J` (k × 6) with an
//! explicit 6 × 6 triangular inverse for a 1-norm condition estimate; only when that
//! estimate exceeds 1e12 (or fewer than 6 rows are free) the minimum-norm solution comes
//! from the SVD of the 6 × 6 factor `R` (fixed size, on the stack), with numpy's `lstsq`
//! threshold `max(6, k) ε σ_max`. All scratch is sized once per thread
//! ([`TensionWork::new`]); a row performs no heap allocation.
//!
//! The row kernel is [`tension_row`]: `(inputs, scratch, J row, w) → (tensions, TdRow)`;
//! [`tension_batch`] and [`tension_batch_poses`] drive it through [`crate::batch::run_rows`].

use super::lsq::{nnls, LsqWork, EPS};
use super::{gravity_wrench, RANK_RTOL, RTOL_RESIDUAL};
use crate::batch::{rows_of, run_rows, Out, Threads};
use crate::cable::kinematics::{inverse_kinematics, jacobian_into, CableData};
use crate::cable::CableModel;
use crate::error::{Error, Result};
use crate::status::Status;
use nalgebra::Matrix6;

/// 1-norm condition estimate of `R` under which the triangular solve is used directly.
const COND_DIRECT: f64 = 1e12;
/// Largest number of cables accepted (the scratch of the QP/LP grows as m²).
pub const MAX_CABLES: usize = 64;
/// Relative tolerance of the LDP verdict (as the reference `ldp`).
const LDP_TOL: f64 = 1e-10;

// ---------------------------------------------------------------------------------------
// options and per-row result codes
// ---------------------------------------------------------------------------------------

/// A tension-distribution method (the numeric values are the `method` codes returned to
/// Python; never renumber).
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TdMethod {
    ClosedForm = 0,
    Improved = 1,
    Qp = 2,
    LpSum = 3,
    LpMax = 4,
    Auto = 5,
}

impl TdMethod {
    /// All methods in code order.
    pub const ALL: [TdMethod; 6] = [TdMethod::ClosedForm, TdMethod::Improved, TdMethod::Qp, TdMethod::LpSum, TdMethod::LpMax, TdMethod::Auto];
    /// Name as in the reference ("closed-form", "improved", "qp", "lp-sum", "lp-max", "auto").
    pub fn name(self) -> &'static str {
        match self {
            TdMethod::ClosedForm => "closed-form",
            TdMethod::Improved => "improved",
            TdMethod::Qp => "qp",
            TdMethod::LpSum => "lp-sum",
            TdMethod::LpMax => "lp-max",
            TdMethod::Auto => "auto",
        }
    }
    /// Parse a name (`"exact"` is an alias of `"qp"`).
    pub fn parse(s: &str) -> Option<TdMethod> {
        if s == "exact" {
            return Some(TdMethod::Qp);
        }
        TdMethod::ALL.iter().copied().find(|m| m.name() == s)
    }
    /// Does the method need the mid-range tension `f_m` (finite `f_max`)?
    pub fn needs_finite_bounds(self) -> bool {
        !matches!(self, TdMethod::LpSum | TdMethod::LpMax)
    }
}

/// Outcome of one row (numeric values are the `outcome` codes returned to Python).
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TdOutcome {
    /// Exact optimum of the method's objective.
    Optimal = 0,
    /// A feasible distribution, not proven optimal (improved closed form after a drop).
    Feasible = 1,
    /// Certified: no `f` within the bounds satisfies `Jᵀ f = w`.
    Infeasible = 2,
    /// The heuristic (or the LP, numerically) found nothing: no proof of infeasibility.
    NotFound = 3,
    /// Non-finite input row (or a zero-length cable): nothing computed.
    Invalid = 4,
}

impl TdOutcome {
    /// Name as in the reference ("optimal", "feasible", "infeasible", "not-found", "invalid").
    pub fn name(self) -> &'static str {
        match self {
            TdOutcome::Optimal => "optimal",
            TdOutcome::Feasible => "feasible",
            TdOutcome::Infeasible => "infeasible",
            TdOutcome::NotFound => "not-found",
            TdOutcome::Invalid => "invalid",
        }
    }
    /// The per-row [`Status`] of a batched call.
    pub fn status(self) -> Status {
        match self {
            TdOutcome::Optimal | TdOutcome::Feasible => Status::Ok,
            TdOutcome::Infeasible => Status::Infeasible,
            TdOutcome::NotFound => Status::NotConverged,
            TdOutcome::Invalid => Status::InvalidInput,
        }
    }
    /// `true` for a feasible result.
    pub fn success(self) -> bool {
        matches!(self, TdOutcome::Optimal | TdOutcome::Feasible)
    }
    /// "exact" (certain verdict: optimal or certified infeasible) vs "heuristic".
    pub fn exact(self) -> bool {
        matches!(self, TdOutcome::Optimal | TdOutcome::Infeasible)
    }
}

/// Options of a tension distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TdOptions {
    pub method: TdMethod,
    /// Used by [`TdMethod::Auto`] when the improved closed form finds nothing
    /// (`Qp`, `LpSum`, `LpMax` or `None`).
    pub fallback: Option<TdMethod>,
    /// Relative tolerance of the equilibrium residual and of the bound violations.
    pub rtol: f64,
}

impl Default for TdOptions {
    fn default() -> Self {
        TdOptions { method: TdMethod::Auto, fallback: Some(TdMethod::Qp), rtol: RTOL_RESIDUAL }
    }
}

/// Per-row result besides the tensions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TdRow {
    pub outcome: TdOutcome,
    /// The method that produced the result ("closed-form" when the improved method
    /// needed no drop, the fallback when it was used).
    pub method: TdMethod,
    /// Cables fixed at a bound by the improved closed form.
    pub dropped: u32,
    /// `‖Jᵀ f − w‖₂` of the returned tensions (of the last closed-form iterate when
    /// nothing was found; NaN when the LP failed).
    pub residual: f64,
}

/// Validated problem data shared by all rows.
#[derive(Debug, Clone)]
pub struct TdInputs {
    pub m: usize,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    /// `(lo + hi)/2` (NaN entries when `hi` is infinite: only the LP methods run then).
    pub fm: Vec<f64>,
    pub opt: TdOptions,
}

impl TdInputs {
    /// Check bounds (finite `lo ≤ hi`; `hi` may be +∞ only for the LP methods), the
    /// fallback and `rtol`.
    pub fn new(m: usize, lo: &[f64], hi: &[f64], opt: TdOptions) -> Result<Self> {
        if !(6..=MAX_CABLES).contains(&m) {
            return Err(Error::Invalid(format!("tension_distribution needs 6 <= m <= {MAX_CABLES} cables, got {m}")));
        }
        if lo.len() != m || hi.len() != m {
            return Err(Error::shape("bounds", format!("({m},)"), &[lo.len(), hi.len()]));
        }
        if !(opt.rtol.is_finite() && opt.rtol > 0.0) {
            return Err(Error::Invalid(format!("rtol must be finite and > 0, got {}", opt.rtol)));
        }
        if let Some(fb) = opt.fallback {
            if !matches!(fb, TdMethod::Qp | TdMethod::LpSum | TdMethod::LpMax) {
                return Err(Error::Invalid(format!("fallback must be 'qp', 'lp-sum', 'lp-max' or None, got {:?}", fb.name())));
            }
        }
        let need = opt.method.needs_finite_bounds();
        for i in 0..m {
            if !lo[i].is_finite() {
                return Err(Error::Invalid(format!("bounds: f_min[{i}] must be finite, got {}", lo[i])));
            }
            if hi[i].is_nan() || hi[i] < lo[i] {
                return Err(Error::Invalid(format!("bounds: need f_min[{i}] <= f_max[{i}] (got {} and {})", lo[i], hi[i])));
            }
            if need && !hi[i].is_finite() {
                return Err(Error::Invalid(format!(
                    "tension_distribution(method={:?}) needs finite f_max (got f_max[{i}] = {}): use an LP method or finite bounds",
                    opt.method.name(),
                    hi[i]
                )));
            }
        }
        let fm = lo.iter().zip(hi).map(|(a, b)| 0.5 * (a + b)).collect();
        Ok(TdInputs { m, lo: lo.to_vec(), hi: hi.to_vec(), fm, opt })
    }
}

// ---------------------------------------------------------------------------------------
// Householder QR of the free rows of J (k × 6) and minimum-norm solves of J_Fᵀ x = r
// ---------------------------------------------------------------------------------------

#[derive(Debug, Clone)]
struct Qr6 {
    k: usize,
    kk: usize,
    /// k × 6 column-major; below the diagonal: the Householder vectors (v0 separate).
    a: Vec<f64>,
    v0: [f64; 6],
    tau: [f64; 6],
    /// R (kk × 6 upper trapezoidal, padded to 6 × 6 with zero rows).
    r: [[f64; 6]; 6],
    /// R⁻¹ when `direct`.
    rinv: [[f64; 6]; 6],
    /// 1-norm condition estimate ‖R‖₁‖R⁻¹‖₁ (∞ when not invertible / k < 6).
    cond1: f64,
    direct: bool,
    rows: Vec<usize>,
}

impl Qr6 {
    fn new(m: usize) -> Self {
        Qr6 {
            k: 0,
            kk: 0,
            a: vec![0.0; 6 * m],
            v0: [0.0; 6],
            tau: [0.0; 6],
            r: [[0.0; 6]; 6],
            rinv: [[0.0; 6]; 6],
            cond1: f64::INFINITY,
            direct: false,
            rows: Vec::with_capacity(m),
        }
    }

    /// Factor the rows `free[i] == true` of the row-major m × 6 `jac`.
    fn factor(&mut self, jac: &[f64], free: &[bool]) {
        self.rows.clear();
        self.rows.extend(free.iter().enumerate().filter(|(_, &f)| f).map(|(i, _)| i));
        let k = self.rows.len();
        self.k = k;
        self.kk = k.min(6);
        let a = &mut self.a[..6 * k];
        for (i, &r) in self.rows.iter().enumerate() {
            let row = &jac[r * 6..r * 6 + 6];
            for c in 0..6 {
                a[c * k + i] = row[c];
            }
        }
        let mut diag = [0.0f64; 6];
        for c in 0..self.kk {
            let (left, right) = a.split_at_mut((c + 1) * k);
            let col = &left[c * k..];
            let x0 = col[c];
            let v = &col[c + 1..];
            let tail: f64 = v.iter().map(|x| x * x).sum();
            let s = (x0 * x0 + tail).sqrt();
            if s == 0.0 || !s.is_finite() {
                self.tau[c] = 0.0;
                self.v0[c] = 0.0;
                diag[c] = if s.is_finite() { 0.0 } else { f64::NAN };
                continue;
            }
            let alpha = if x0 >= 0.0 { -s } else { s };
            let v0 = x0 - alpha;
            let tau = 2.0 / (tail + v0 * v0);
            self.v0[c] = v0;
            self.tau[c] = tau;
            diag[c] = alpha;
            for y in right.chunks_exact_mut(k) {
                let (yh, yt) = y[c..].split_at_mut(1);
                let dot = v0 * yh[0] + v.iter().zip(yt.iter()).map(|(p, q)| p * q).sum::<f64>();
                let t = tau * dot;
                yh[0] -= t * v0;
                for (yi, vi) in yt.iter_mut().zip(v) {
                    *yi -= t * vi;
                }
            }
        }
        self.r = [[0.0; 6]; 6];
        for i in 0..self.kk {
            self.r[i][i] = diag[i];
            for d in (i + 1)..6 {
                self.r[i][d] = a[d * k + i];
            }
        }
        // explicit inverse of the upper-triangular R and a 1-norm condition estimate
        self.direct = false;
        self.cond1 = f64::INFINITY;
        if k >= 6 && (0..6).all(|i| self.r[i][i] != 0.0 && self.r[i][i].is_finite()) {
            let mut inv = [[0.0f64; 6]; 6];
            for j in 0..6 {
                inv[j][j] = 1.0 / self.r[j][j];
                for i in (0..j).rev() {
                    let mut s = 0.0;
                    for l in (i + 1)..=j {
                        s += self.r[i][l] * inv[l][j];
                    }
                    inv[i][j] = -s / self.r[i][i];
                }
            }
            let mut n1 = 0.0f64;
            let mut ni = 0.0f64;
            for j in 0..6 {
                let (mut c1, mut ci) = (0.0, 0.0);
                for i in 0..=j {
                    c1 += self.r[i][j].abs();
                    ci += inv[i][j].abs();
                }
                n1 = n1.max(c1);
                ni = ni.max(ci);
            }
            let cond = n1 * ni;
            if cond.is_finite() {
                self.cond1 = cond;
                self.rinv = inv;
                self.direct = cond < COND_DIRECT;
            }
        }
    }

    /// `y ← Q y` (y has k entries).
    fn apply_q(&self, y: &mut [f64]) {
        let k = self.k;
        for c in (0..self.kk).rev() {
            let tau = self.tau[c];
            if tau == 0.0 {
                continue;
            }
            let v0 = self.v0[c];
            let v = &self.a[c * k + c + 1..(c + 1) * k];
            let (yh, yt) = y[c..k].split_at_mut(1);
            let dot = v0 * yh[0] + v.iter().zip(yt.iter()).map(|(p, q)| p * q).sum::<f64>();
            let t = tau * dot;
            yh[0] -= t * v0;
            for (yi, vi) in yt.iter_mut().zip(v) {
                *yi -= t * vi;
            }
        }
    }

    fn r6(&self) -> Matrix6<f64> {
        Matrix6::from_fn(|i, j| self.r[i][j])
    }

    /// Minimum-norm least-squares `x` (k entries) of `J_Fᵀ x = rhs` (numpy `lstsq`
    /// semantics); returns the numerical rank of `J_F` (numpy `matrix_rank` threshold).
    fn min_norm(&self, rhs: &[f64; 6], x: &mut [f64]) -> usize {
        let k = self.k;
        if self.direct {
            // Rᵀ y = rhs  ⇔  y = R⁻ᵀ rhs
            for i in 0..6 {
                let mut s = 0.0;
                for l in 0..=i {
                    s += self.rinv[l][i] * rhs[l];
                }
                x[i] = s;
            }
            x[6..k].iter_mut().for_each(|v| *v = 0.0);
            self.apply_q(&mut x[..k]);
            return 6;
        }
        let r = self.r6();
        if r.iter().any(|v| !v.is_finite()) {
            x[..k].iter_mut().for_each(|v| *v = f64::NAN);
            return 0;
        }
        let Some(svd) = r.try_svd(true, true, f64::EPSILON, crate::small::SVD_MAX_ITER) else {
            x[..k].iter_mut().for_each(|v| *v = f64::NAN);
            return 0;
        };
        let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
            x[..k].iter_mut().for_each(|v| *v = f64::NAN);
            return 0;
        };
        let s = svd.singular_values;
        let smax = s.iter().fold(0.0f64, |a, &b| a.max(b));
        let thr = smax * (k.max(6) as f64) * EPS;
        // R = U S Vᵀ  ⇒  J_Fᵀ = V S Uᵀ Qᵀ,  x = Q [U S⁺ Vᵀ rhs]
        let mut z = [0.0f64; 6];
        let mut rank = 0;
        for c in 0..6 {
            if s[c] > thr && smax > 0.0 {
                rank += 1;
                let mut vr = 0.0;
                for i in 0..6 {
                    vr += vt[(c, i)] * rhs[i];
                }
                let coef = vr / s[c];
                for i in 0..6 {
                    z[i] += u[(i, c)] * coef;
                }
            }
        }
        for i in 0..k {
            x[i] = if i < self.kk { z[i] } else { 0.0 };
        }
        self.apply_q(&mut x[..k]);
        rank
    }

    /// Numerical rank with numpy's `matrix_rank` threshold.
    fn rank(&self) -> usize {
        if self.direct {
            return 6;
        }
        let r = self.r6();
        if r.iter().any(|v| !v.is_finite()) {
            return 0;
        }
        let Some(s) = r.try_svd(false, false, f64::EPSILON, crate::small::SVD_MAX_ITER).map(|d| d.singular_values) else {
            return 0;
        };
        let smax = s.iter().fold(0.0f64, |a, &b| a.max(b));
        let thr = smax * (self.k.max(6) as f64) * EPS;
        if smax == 0.0 {
            return 0;
        }
        s.iter().filter(|&&v| v > thr).count()
    }
}

// ---------------------------------------------------------------------------------------
// dense bounded-variable primal simplex (two phases) for the LP methods
// ---------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LpResult {
    Optimal,
    Infeasible,
    Failed,
}

/// `min cᵀx  s.t.  A x = b,  lo ≤ x ≤ hi` (finite `lo`), `p` rows, `n` structural columns;
/// artificial columns `n..n+p`. Tableau `t` = B⁻¹ [A | D] row-major `p × (n + p)`.
#[derive(Debug, Clone, Default)]
pub(crate) struct Simplex {
    p: usize,
    n: usize,
    pub(crate) a: Vec<f64>,
    pub(crate) b: Vec<f64>,
    pub(crate) c: Vec<f64>,
    pub(crate) lo: Vec<f64>,
    pub(crate) hi: Vec<f64>,
    t: Vec<f64>,
    xb: Vec<f64>,
    pub(crate) x: Vec<f64>,
    basis: Vec<usize>,
    state: Vec<i8>,
    cost: Vec<f64>,
    y: Vec<f64>,
    sign: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
}

const LP_DTOL: f64 = 1e-10;
const LP_PTOL: f64 = 1e-10;
const LP_FEAS: f64 = 1e-9;

impl Simplex {
    /// Size the problem (`a` row-major p × n, `b`, `c`, `lo`, `hi` are filled by the caller).
    pub(crate) fn reset(&mut self, p: usize, n: usize) {
        self.p = p;
        self.n = n;
        let nc = n + p;
        for (v, len) in [(&mut self.a, p * n), (&mut self.t, p * nc), (&mut self.lu, p * p)] {
            v.clear();
            v.resize(len, 0.0);
        }
        for (v, len) in [(&mut self.b, p), (&mut self.xb, p), (&mut self.y, p), (&mut self.sign, p)] {
            v.clear();
            v.resize(len, 0.0);
        }
        for v in [&mut self.c, &mut self.lo, &mut self.hi, &mut self.x, &mut self.cost] {
            v.clear();
            v.resize(nc, 0.0);
        }
        self.basis.clear();
        self.basis.resize(p, 0);
        self.piv.clear();
        self.piv.resize(p, 0);
        self.state.clear();
        self.state.resize(nc, -1);
    }

    fn pivot(&mut self, r: usize, j: usize) {
        let nc = self.n + self.p;
        let pv = self.t[r * nc + j];
        for v in &mut self.t[r * nc..(r + 1) * nc] {
            *v /= pv;
        }
        for i in 0..self.p {
            if i == r {
                continue;
            }
            let f = self.t[i * nc + j];
            if f != 0.0 {
                for q in 0..nc {
                    self.t[i * nc + q] -= f * self.t[r * nc + q];
                }
                self.t[i * nc + j] = 0.0;
            }
        }
    }

    /// Simplex iterations with the current `cost`. `Err` on unboundedness / iteration cap.
    fn iterate(&mut self, max_iter: usize) -> std::result::Result<(), ()> {
        let (p, n) = (self.p, self.n);
        let nc = n + p;
        let mut bland = false;
        let mut degenerate = 0usize;
        for _ in 0..max_iter {
            for i in 0..p {
                self.y[i] = self.cost[self.basis[i]];
            }
            // entering variable
            let mut enter = usize::MAX;
            let mut best = 0.0f64;
            for j in 0..nc {
                let st = self.state[j];
                if st == 0 || self.lo[j] == self.hi[j] {
                    continue;
                }
                let mut d = self.cost[j];
                for i in 0..p {
                    d -= self.y[i] * self.t[i * nc + j];
                }
                let gain = if st < 0 { -d } else { d };
                if gain > LP_DTOL && (enter == usize::MAX || (!bland && gain > best)) {
                    enter = j;
                    best = gain;
                    if bland {
                        break;
                    }
                }
            }
            if enter == usize::MAX {
                return Ok(());
            }
            let j = enter;
            let dir = if self.state[j] < 0 { 1.0 } else { -1.0 };
            // ratio test
            let mut theta = self.hi[j] - self.lo[j];
            let mut leave = usize::MAX;
            let mut leave_hi = false;
            let mut leave_alpha = 0.0f64;
            for i in 0..p {
                let alpha = dir * self.t[i * nc + j];
                let bi = self.basis[i];
                let (lim, to_hi) = if alpha > LP_PTOL {
                    ((self.xb[i] - self.lo[bi]) / alpha, false)
                } else if alpha < -LP_PTOL && self.hi[bi].is_finite() {
                    ((self.hi[bi] - self.xb[i]) / (-alpha), true)
                } else {
                    continue;
                };
                let lim = lim.max(0.0);
                let better = if leave == usize::MAX {
                    lim < theta
                } else if bland {
                    lim < theta || (lim == theta && bi < self.basis[leave])
                } else {
                    lim < theta || (lim == theta && alpha.abs() > leave_alpha)
                };
                if better {
                    theta = lim;
                    leave = i;
                    leave_hi = to_hi;
                    leave_alpha = alpha.abs();
                }
            }
            if !theta.is_finite() {
                return Err(());
            }
            if theta <= 1e-14 {
                degenerate += 1;
                if degenerate > 2 * nc {
                    bland = true;
                }
            } else {
                degenerate = 0;
            }
            for i in 0..p {
                self.xb[i] -= theta * dir * self.t[i * nc + j];
            }
            let xj = self.x[j] + dir * theta;
            if leave == usize::MAX {
                // bound flip
                if self.state[j] < 0 {
                    self.state[j] = 1;
                    self.x[j] = self.hi[j];
                } else {
                    self.state[j] = -1;
                    self.x[j] = self.lo[j];
                }
                continue;
            }
            let out = self.basis[leave];
            self.state[out] = if leave_hi { 1 } else { -1 };
            self.x[out] = if leave_hi { self.hi[out] } else { self.lo[out] };
            self.pivot(leave, j);
            self.basis[leave] = j;
            self.state[j] = 0;
            self.xb[leave] = xj;
            self.x[j] = xj;
        }
        Err(())
    }

    /// Solve; the structural solution is `x[..n]`.
    pub(crate) fn solve(&mut self) -> LpResult {
        let (p, n) = (self.p, self.n);
        let nc = n + p;
        for j in 0..n {
            self.state[j] = -1;
            self.x[j] = self.lo[j];
        }
        for i in 0..p {
            let mut r = self.b[i];
            for j in 0..n {
                r -= self.a[i * n + j] * self.lo[j];
            }
            let s = if r >= 0.0 { 1.0 } else { -1.0 };
            self.sign[i] = s;
            for j in 0..n {
                self.t[i * nc + j] = s * self.a[i * n + j];
            }
            for q in 0..p {
                self.t[i * nc + n + q] = if q == i { 1.0 } else { 0.0 };
            }
            self.xb[i] = r.abs();
            self.basis[i] = n + i;
            self.state[n + i] = 0;
            self.lo[n + i] = 0.0;
            self.hi[n + i] = f64::INFINITY;
            self.x[n + i] = 0.0;
        }
        let max_iter = 50 * nc + 100;
        // phase 1: minimise the sum of the artificials
        for j in 0..nc {
            self.cost[j] = if j >= n { 1.0 } else { 0.0 };
        }
        if self.iterate(max_iter).is_err() {
            return LpResult::Failed;
        }
        let infeas: f64 = (0..p).filter(|&i| self.basis[i] >= n).map(|i| self.xb[i].abs()).sum();
        let bscale = self.b.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        if infeas > LP_FEAS * bscale {
            return LpResult::Infeasible;
        }
        // drive basic artificials out where possible, then fix every artificial at 0
        for r in 0..p {
            if self.basis[r] < n {
                continue;
            }
            let mut jbest = usize::MAX;
            let mut vbest = 1e-9;
            for j in 0..n {
                if self.state[j] != 0 && self.t[r * nc + j].abs() > vbest {
                    vbest = self.t[r * nc + j].abs();
                    jbest = j;
                }
            }
            if jbest != usize::MAX {
                let out = self.basis[r];
                let xj = self.x[jbest];
                // degenerate pivot: the artificial (≈ 0) leaves, x_j keeps its bound value
                let delta = self.xb[r] / self.t[r * nc + jbest];
                for i in 0..p {
                    self.xb[i] -= delta * self.t[i * nc + jbest];
                }
                self.pivot(r, jbest);
                self.basis[r] = jbest;
                self.state[jbest] = 0;
                self.xb[r] = xj + delta;
                self.x[jbest] = xj + delta;
                self.state[out] = -1;
                self.x[out] = 0.0;
            }
        }
        for q in 0..p {
            self.hi[n + q] = 0.0;
        }
        // phase 2
        for j in 0..nc {
            self.cost[j] = if j < n { self.c[j] } else { 0.0 };
        }
        if self.iterate(max_iter).is_err() {
            return LpResult::Failed;
        }
        self.refine();
        for i in 0..p {
            self.x[self.basis[i]] = self.xb[i];
        }
        LpResult::Optimal
    }

    /// Recompute the basic values from the original data: `B x_B = b − N x_N`
    /// (LU with partial pivoting); kept as they are if B is numerically singular.
    fn refine(&mut self) {
        let (p, n) = (self.p, self.n);
        for i in 0..p {
            let mut r = self.b[i];
            for j in 0..n {
                if self.state[j] != 0 {
                    r -= self.a[i * n + j] * self.x[j];
                }
            }
            self.y[i] = r;
            for (c, &bj) in self.basis.iter().enumerate() {
                self.lu[i * p + c] = if bj < n { self.a[i * n + bj] } else if bj - n == i { self.sign[i] } else { 0.0 };
            }
        }
        // LU with partial pivoting in place
        for c in 0..p {
            let mut pr = c;
            let mut pv = self.lu[c * p + c].abs();
            for i in (c + 1)..p {
                if self.lu[i * p + c].abs() > pv {
                    pv = self.lu[i * p + c].abs();
                    pr = i;
                }
            }
            if !(pv > 1e-13) {
                return;
            }
            self.piv[c] = pr;
            if pr != c {
                for q in 0..p {
                    self.lu.swap(c * p + q, pr * p + q);
                }
                self.y.swap(c, pr);
            }
            let d = self.lu[c * p + c];
            for i in (c + 1)..p {
                let f = self.lu[i * p + c] / d;
                if f != 0.0 {
                    for q in c..p {
                        self.lu[i * p + q] -= f * self.lu[c * p + q];
                    }
                    self.y[i] -= f * self.y[c];
                }
            }
        }
        for c in (0..p).rev() {
            let mut s = self.y[c];
            for q in (c + 1)..p {
                s -= self.lu[c * p + q] * self.y[q];
            }
            self.y[c] = s / self.lu[c * p + c];
        }
        if self.y[..p].iter().all(|v| v.is_finite()) {
            self.xb[..p].copy_from_slice(&self.y[..p]);
        }
    }
}

// ---------------------------------------------------------------------------------------
// scratch and the row kernel
// ---------------------------------------------------------------------------------------

/// Per-thread scratch of [`tension_row`], sized once for m cables.
#[derive(Debug, Clone)]
pub struct TensionWork {
    m: usize,
    qr: Qr6,
    free: Vec<bool>,
    f: Vec<f64>,
    x: Vec<f64>,
    null: Vec<f64>,
    g: Vec<f64>,
    h: Vec<f64>,
    e: Vec<f64>,
    u: Vec<f64>,
    fv: Vec<f64>,
    rv: Vec<f64>,
    lsq: LsqWork,
    lp: Simplex,
}

impl TensionWork {
    /// Scratch for m cables.
    pub fn new(m: usize) -> Self {
        TensionWork {
            m,
            qr: Qr6::new(m),
            free: vec![true; m],
            f: vec![0.0; m],
            x: vec![0.0; m],
            null: vec![0.0; m * m],
            g: vec![0.0; 2 * m * m],
            h: vec![0.0; 2 * m],
            e: vec![0.0; 2 * m * (m + 1)],
            u: vec![0.0; 2 * m],
            fv: vec![0.0; m + 1],
            rv: vec![0.0; m + 1],
            lsq: LsqWork::default(),
            // sized by the first LP row, then reused
            lp: Simplex::default(),
        }
    }
}

fn norm6(v: &[f64; 6]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// `(‖Jᵀ f − w‖, rtol (‖w‖ + ‖|Jᵀ| |f|‖))`.
fn residual(jac: &[f64], m: usize, f: &[f64], w: &[f64; 6], rtol: f64) -> (f64, f64) {
    let mut r = [0.0f64; 6];
    let mut a = [0.0f64; 6];
    for c in 0..m {
        for i in 0..6 {
            let v = jac[c * 6 + i] * f[c];
            r[i] += v;
            a[i] += v.abs();
        }
    }
    for i in 0..6 {
        r[i] -= w[i];
    }
    (norm6(&r), rtol * (norm6(w) + norm6(&a)))
}

/// Closed form / improved closed form; tensions in `ws.f`. Returns (found, dropped, residual).
fn closed_form(inp: &TdInputs, ws: &mut TensionWork, jac: &[f64], w: &[f64; 6], improved: bool) -> (bool, u32, f64) {
    let m = inp.m;
    let (lo, hi, fm) = (&inp.lo, &inp.hi, &inp.fm);
    let rtol = inp.opt.rtol;
    let scale = lo.iter().chain(hi.iter()).chain(fm.iter()).fold(1e-300f64, |s, v| s.max(v.abs()));
    let tol_f = rtol * scale;
    ws.free[..m].iter_mut().for_each(|v| *v = true);
    ws.f[..m].copy_from_slice(fm);
    let mut dropped = 0u32;
    ws.qr.factor(jac, &ws.free[..m]);
    let rank = ws.qr.rank();
    loop {
        // rhs = w − Σ_{fixed} a_j f_j − Σ_{free} a_j fm_j
        let mut rhs = *w;
        for c in 0..m {
            let v = if ws.free[c] { fm[c] } else { ws.f[c] };
            for i in 0..6 {
                rhs[i] -= jac[c * 6 + i] * v;
            }
        }
        let k = ws.qr.k;
        ws.qr.min_norm(&rhs, &mut ws.x[..k]);
        for (q, &c) in ws.qr.rows.iter().enumerate() {
            ws.f[c] = fm[c] + ws.x[q];
        }
        let (res, res_tol) = residual(jac, m, &ws.f, w, rtol);
        let res_ok = res <= res_tol;
        let mut worst = usize::MAX;
        let mut vmax = f64::NEG_INFINITY;
        for c in 0..m {
            if !ws.free[c] {
                continue;
            }
            let v = (lo[c] - ws.f[c]).max(ws.f[c] - hi[c]);
            if v > vmax || worst == usize::MAX {
                vmax = v;
                worst = c;
            }
        }
        if res_ok && vmax <= tol_f {
            for c in 0..m {
                ws.f[c] = ws.f[c].clamp(lo[c], hi[c]);
            }
            return (true, dropped, res);
        }
        if !improved || !res_ok || worst == usize::MAX {
            return (false, dropped, res);
        }
        let i = worst;
        ws.f[i] = if lo[i] - ws.f[i] >= ws.f[i] - hi[i] { lo[i] } else { hi[i] };
        ws.free[i] = false;
        dropped += 1;
        let nfree = ws.free[..m].iter().filter(|&&v| v).count();
        if nfree < rank {
            return (false, dropped, res);
        }
        ws.qr.factor(jac, &ws.free[..m]);
        if ws.qr.rank() < rank {
            return (false, dropped, res);
        }
    }
}

/// Least-distance programming `min ‖λ‖ s.t. G λ ≥ h` (G row-major `rows × d` in `ws.g`,
/// `h` in `ws.h`), Lawson–Hanson Ch. 23 through NNLS, as the reference `ldp`. The
/// solution goes to `ws.u[..d]`; `false` = infeasible.
fn ldp(ws: &mut TensionWork, rows: usize, d: usize) -> bool {
    let TensionWork { g, h, e, u, lsq, fv, rv, .. } = ws;
    // keep finite h; h = −∞ is always satisfied
    let mut gmax = 0.0f64;
    let mut hmax = 0.0f64;
    let mut any_pos = false;
    for j in 0..rows {
        if !h[j].is_finite() {
            continue;
        }
        let gn = g[j * d..(j + 1) * d].iter().map(|v| v * v).sum::<f64>().sqrt();
        gmax = gmax.max(gn);
        hmax = hmax.max(h[j].abs());
        any_pos |= h[j] > 0.0;
    }
    if !any_pos {
        u[..d].iter_mut().for_each(|v| *v = 0.0);
        return true;
    }
    let zthr = RANK_RTOL * gmax.max(1e-300);
    // rows kept for the NNLS: scaled [G_j/|G_j|; h_j/|G_j|]
    let mut kept = 0usize;
    let mut smax = 0.0f64;
    let mut any_pos_nz = false;
    for j in 0..rows {
        if !h[j].is_finite() {
            continue;
        }
        let gn = g[j * d..(j + 1) * d].iter().map(|v| v * v).sum::<f64>().sqrt();
        if gn <= zthr {
            if h[j] > 0.0 && h[j] > LDP_TOL * hmax {
                return false; // 0 ≥ h_j > 0
            }
            continue;
        }
        let col = &mut e[kept * (d + 1)..(kept + 1) * (d + 1)];
        for i in 0..d {
            col[i] = g[j * d + i] / gn;
        }
        col[d] = h[j] / gn;
        smax = smax.max(col[d].abs());
        any_pos_nz |= h[j] > 0.0;
        kept += 1;
    }
    if kept == 0 || !any_pos_nz {
        u[..d].iter_mut().for_each(|v| *v = 0.0);
        return true;
    }
    for q in 0..kept {
        e[q * (d + 1) + d] /= smax;
    }
    fv[..=d].iter_mut().for_each(|v| *v = 0.0);
    fv[d] = 1.0;
    nnls(&e[..kept * (d + 1)], d + 1, kept, &fv[..=d], &mut u[..kept], None, None, lsq);
    // r = E u − F
    let mut rn2 = 0.0;
    for i in 0..=d {
        let mut s = -fv[i];
        for q in 0..kept {
            s += e[q * (d + 1) + i] * u[q];
        }
        rn2 += s * s;
        rv[i] = s;
    }
    let rn = rn2.sqrt();
    let rd = rv[d];
    if rn <= LDP_TOL || -rd <= LDP_TOL * LDP_TOL {
        return false;
    }
    for i in 0..d {
        u[i] = -rv[i] / rd * smax;
    }
    true
}

/// Exact QP `min ‖f − f_m‖` s.t. `Jᵀ f = w`, bounds. Tensions in `ws.f` (clipped).
/// Returns (found, residual).
fn qp(inp: &TdInputs, ws: &mut TensionWork, jac: &[f64], w: &[f64; 6]) -> (bool, f64) {
    let m = inp.m;
    let (lo, hi, fm) = (&inp.lo, &inp.hi, &inp.fm);
    let rtol = inp.opt.rtol;
    ws.free[..m].iter_mut().for_each(|v| *v = true);
    ws.qr.factor(jac, &ws.free[..m]);
    let mut rhs = *w;
    for c in 0..m {
        for i in 0..6 {
            rhs[i] -= jac[c * 6 + i] * fm[c];
        }
    }
    ws.qr.min_norm(&rhs, &mut ws.x[..m]);
    for c in 0..m {
        ws.f[c] = fm[c] + ws.x[c];
    }
    let (res, res_tol) = residual(jac, m, &ws.f, w, rtol);
    if !(res <= res_tol) {
        return (false, res);
    }
    // orthonormal basis of null(Jᵀ): Q e_j (j ≥ 6) and Q [u_c; 0] for σ_c ≤ 1e-10 σ_max
    let mut d = 0usize;
    let direct_rank6 = ws.qr.direct && ws.qr.cond1 < 1e9;
    if !direct_rank6 {
        let r = ws.qr.r6();
        if r.iter().any(|v| !v.is_finite()) {
            return (false, res);
        }
        let Some(svd) = r.try_svd(true, false, f64::EPSILON, crate::small::SVD_MAX_ITER) else { return (false, res) };
        let Some(u) = svd.u else { return (false, res) };
        let s = svd.singular_values;
        let smax = s.iter().fold(0.0f64, |a, &b| a.max(b));
        for c in 0..6 {
            if !(smax > 0.0) || s[c] <= RANK_RTOL * smax {
                let col = &mut ws.null[d * m..(d + 1) * m];
                col.iter_mut().for_each(|v| *v = 0.0);
                for i in 0..6 {
                    col[i] = u[(i, c)];
                }
                ws.qr.apply_q(col);
                d += 1;
            }
        }
    }
    for j in 6..m {
        let col = &mut ws.null[d * m..(d + 1) * m];
        col.iter_mut().for_each(|v| *v = 0.0);
        col[j] = 1.0;
        ws.qr.apply_q(col);
        d += 1;
    }
    // LDP: [N; −N] λ ≥ [lo − f0; f0 − hi]
    for i in 0..m {
        for q in 0..d {
            let v = ws.null[q * m + i];
            ws.g[i * d + q] = v;
            ws.g[(m + i) * d + q] = -v;
        }
        ws.h[i] = lo[i] - ws.f[i];
        ws.h[m + i] = ws.f[i] - hi[i];
    }
    if !ldp(ws, 2 * m, d) {
        return (false, res);
    }
    for i in 0..m {
        let mut s = ws.f[i];
        for q in 0..d {
            s += ws.null[q * m + i] * ws.u[q];
        }
        ws.f[i] = s.clamp(lo[i], hi[i]);
    }
    let (res, _) = residual(jac, m, &ws.f, w, rtol);
    (true, res)
}

/// LP methods: `lp-sum` (`min Σ f`) and `lp-max` (`min t, f_i ≤ t`) on the scaled problem
/// (equality rows to unit norm, forces to O(1)). Tensions in `ws.f` (clipped).
fn lp(inp: &TdInputs, ws: &mut TensionWork, jac: &[f64], w: &[f64; 6], max: bool) -> (LpResult, f64) {
    let m = inp.m;
    let (lo, hi) = (&inp.lo, &inp.hi);
    let mut rn = [0.0f64; 6];
    for (i, rni) in rn.iter_mut().enumerate() {
        let s = (0..m).map(|c| jac[c * 6 + i] * jac[c * 6 + i]).sum::<f64>().sqrt();
        *rni = if s == 0.0 { 1.0 } else { s };
    }
    let mut s = 1e-300f64;
    for i in 0..6 {
        s = s.max((w[i] / rn[i]).abs());
    }
    for c in 0..m {
        s = s.max(lo[c].abs());
        if hi[c].is_finite() {
            s = s.max(hi[c].abs());
        }
    }
    let sp = &mut ws.lp;
    let (p, n) = if max { (6 + m, 2 * m + 1) } else { (6, m) };
    sp.reset(p, n);
    for i in 0..6 {
        for c in 0..m {
            sp.a[i * n + c] = jac[c * 6 + i] / rn[i];
        }
        sp.b[i] = w[i] / rn[i] / s;
    }
    for c in 0..m {
        sp.lo[c] = lo[c] / s;
        sp.hi[c] = hi[c] / s;
        sp.c[c] = if max { 0.0 } else { 1.0 };
    }
    if max {
        // variables [f (m), t, slack (m)]: f_c − t + s_c = 0
        let tl = (0..m).fold(f64::NEG_INFINITY, |a, c| a.max(sp.lo[c]));
        sp.lo[m] = tl;
        sp.hi[m] = f64::INFINITY;
        sp.c[m] = 1.0;
        for c in 0..m {
            let row = 6 + c;
            sp.a[row * n + c] = 1.0;
            sp.a[row * n + m] = -1.0;
            sp.a[row * n + m + 1 + c] = 1.0;
            sp.b[row] = 0.0;
            sp.lo[m + 1 + c] = 0.0;
            sp.hi[m + 1 + c] = f64::INFINITY;
        }
    }
    let out = sp.solve();
    if out != LpResult::Optimal {
        return (out, f64::NAN);
    }
    for c in 0..m {
        ws.f[c] = (ws.lp.x[c] * s).clamp(lo[c], hi[c]);
    }
    let (res, _) = residual(jac, m, &ws.f, w, inp.opt.rtol);
    (LpResult::Optimal, res)
}

/// The row kernel: tension distribution of one Jacobian `jac` (row-major m × 6, i.e. `Jᵀ`
/// column-major) and applied wrench `w`. Tensions go to `f` (NaN when none was found).
/// Non-finite input gives [`TdOutcome::Invalid`].
pub fn tension_row(inp: &TdInputs, ws: &mut TensionWork, jac: &[f64], w: &[f64; 6], f: &mut [f64]) -> TdRow {
    let m = inp.m;
    let nan_row = |f: &mut [f64], outcome, method, dropped, residual| {
        f[..m].iter_mut().for_each(|v| *v = f64::NAN);
        TdRow { outcome, method, dropped, residual }
    };
    if ws.m != m || jac.len() < 6 * m || f.len() < m {
        return nan_row(f, TdOutcome::Invalid, inp.opt.method, 0, f64::NAN);
    }
    if jac[..6 * m].iter().chain(w.iter()).any(|v| !v.is_finite()) {
        return nan_row(f, TdOutcome::Invalid, inp.opt.method, 0, f64::NAN);
    }
    let mut method = inp.opt.method;
    let mut dropped = 0u32;
    if matches!(method, TdMethod::ClosedForm | TdMethod::Improved | TdMethod::Auto) {
        let (ok, dr, res) = closed_form(inp, ws, jac, w, method != TdMethod::ClosedForm);
        dropped = dr;
        if ok {
            f[..m].copy_from_slice(&ws.f[..m]);
            let (outcome, used) = if dr == 0 { (TdOutcome::Optimal, TdMethod::ClosedForm) } else { (TdOutcome::Feasible, TdMethod::Improved) };
            return TdRow { outcome, method: used, dropped, residual: res };
        }
        match (method, inp.opt.fallback) {
            (TdMethod::Auto, Some(fb)) => method = fb,
            _ => return nan_row(f, TdOutcome::NotFound, method, dropped, res),
        }
    }
    match method {
        TdMethod::Qp => {
            let (ok, res) = qp(inp, ws, jac, w);
            if ok {
                f[..m].copy_from_slice(&ws.f[..m]);
                TdRow { outcome: TdOutcome::Optimal, method, dropped, residual: res }
            } else {
                nan_row(f, TdOutcome::Infeasible, method, dropped, res)
            }
        }
        TdMethod::LpSum | TdMethod::LpMax => {
            let (out, res) = lp(inp, ws, jac, w, method == TdMethod::LpMax);
            match out {
                LpResult::Optimal => {
                    f[..m].copy_from_slice(&ws.f[..m]);
                    TdRow { outcome: TdOutcome::Optimal, method, dropped, residual: res }
                }
                LpResult::Infeasible => nan_row(f, TdOutcome::Infeasible, method, dropped, f64::NAN),
                LpResult::Failed => nan_row(f, TdOutcome::NotFound, method, dropped, f64::NAN),
            }
        }
        // closed-form / improved / auto without fallback were handled above
        _ => nan_row(f, TdOutcome::NotFound, method, dropped, f64::NAN),
    }
}

/// Minimum-norm solution of `Jᵀ f = w` (numpy `lstsq`/`pinv` semantics) into `f[..m]`;
/// returns the numerical rank of `J`.
pub fn min_norm_tensions(jac: &[f64], m: usize, w: &[f64; 6], f: &mut [f64], ws: &mut TensionWork) -> usize {
    ws.free[..m].iter_mut().for_each(|v| *v = true);
    ws.qr.factor(jac, &ws.free[..m]);
    ws.qr.min_norm(w, &mut f[..m])
}

/// [`min_norm_tensions`] of all `K ≥ 6` rows on stack arrays (the same operations in the
/// same order as [`Qr6::factor`] / [`Qr6::min_norm`]: bitwise the same tensions) when
/// that path solves directly (R invertible, 1-norm condition estimate below
/// `COND_DIRECT`); `false` (nothing written) otherwise: the caller takes the general path.
/// On AVX2 the same code compiled for it (the same IEEE operations, no FMA: bitwise the
/// same tensions).
pub fn min_norm_direct<const K: usize>(jac: &[f64], w: &[f64; 6], x: &mut [f64]) -> bool {
    #[cfg(target_arch = "x86_64")]
    if crate::small::has_avx2() {
        // SAFETY: AVX2 is supported (run-time detection)
        return unsafe { min_norm_direct_avx2::<K>(jac, w, x) };
    }
    min_norm_direct_body::<K>(jac, w, x)
}

/// [`min_norm_direct_body`] compiled for AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn min_norm_direct_avx2<const K: usize>(jac: &[f64], w: &[f64; 6], x: &mut [f64]) -> bool {
    min_norm_direct_body::<K>(jac, w, x)
}

/// The body of [`min_norm_direct`].
#[inline(always)]
fn min_norm_direct_body<const K: usize>(jac: &[f64], w: &[f64; 6], x: &mut [f64]) -> bool {
    if K < 6 || jac.len() < 6 * K || x.len() < K {
        return false;
    }
    // column-major K × 6
    let mut a = [[0.0f64; K]; 6];
    for i in 0..K {
        for c in 0..6 {
            a[c][i] = jac[i * 6 + c];
        }
    }
    let mut v0s = [0.0f64; 6];
    let mut taus = [0.0f64; 6];
    let mut diag = [0.0f64; 6];
    for c in 0..6 {
        let (left, right) = a.split_at_mut(c + 1);
        let col = &left[c];
        let x0 = col[c];
        let v = &col[c + 1..];
        let tail: f64 = v.iter().map(|x| x * x).sum();
        let s = (x0 * x0 + tail).sqrt();
        if s == 0.0 || !s.is_finite() {
            return false; // a zero or non-finite diagonal of R: not the direct path
        }
        let alpha = if x0 >= 0.0 { -s } else { s };
        let v0 = x0 - alpha;
        let tau = 2.0 / (tail + v0 * v0);
        v0s[c] = v0;
        taus[c] = tau;
        diag[c] = alpha;
        for y in right.iter_mut() {
            let (yh, yt) = y[c..].split_at_mut(1);
            let dot = v0 * yh[0] + v.iter().zip(yt.iter()).map(|(p, q)| p * q).sum::<f64>();
            let t = tau * dot;
            yh[0] -= t * v0;
            for (yi, vi) in yt.iter_mut().zip(v) {
                *yi -= t * vi;
            }
        }
    }
    let mut r = [[0.0f64; 6]; 6];
    for i in 0..6 {
        r[i][i] = diag[i];
        for d in (i + 1)..6 {
            r[i][d] = a[d][i];
        }
    }
    if !(0..6).all(|i| r[i][i] != 0.0 && r[i][i].is_finite()) {
        return false;
    }
    let mut inv = [[0.0f64; 6]; 6];
    for j in 0..6 {
        inv[j][j] = 1.0 / r[j][j];
        for i in (0..j).rev() {
            let mut s = 0.0;
            for l in (i + 1)..=j {
                s += r[i][l] * inv[l][j];
            }
            inv[i][j] = -s / r[i][i];
        }
    }
    let mut n1 = 0.0f64;
    let mut ni = 0.0f64;
    for j in 0..6 {
        let (mut c1, mut ci) = (0.0, 0.0);
        for i in 0..=j {
            c1 += r[i][j].abs();
            ci += inv[i][j].abs();
        }
        n1 = n1.max(c1);
        ni = ni.max(ci);
    }
    let cond = n1 * ni;
    if !(cond.is_finite() && cond < COND_DIRECT) {
        return false;
    }
    // Rᵀ y = w  ⇔  y = R⁻ᵀ w, then x = Q [y; 0]
    let mut y = [0.0f64; K];
    for i in 0..6 {
        let mut s = 0.0;
        for l in 0..=i {
            s += inv[l][i] * w[l];
        }
        y[i] = s;
    }
    for c in (0..6).rev() {
        let tau = taus[c];
        if tau == 0.0 {
            continue;
        }
        let v0 = v0s[c];
        let v = &a[c][c + 1..];
        let (yh, yt) = y[c..].split_at_mut(1);
        let dot = v0 * yh[0] + v.iter().zip(yt.iter()).map(|(p, q)| p * q).sum::<f64>();
        let t = tau * dot;
        yh[0] -= t * v0;
        for (yi, vi) in yt.iter_mut().zip(v) {
            *yi -= t * vi;
        }
    }
    x[..K].copy_from_slice(&y);
    true
}

// ---------------------------------------------------------------------------------------
// batched drivers
// ---------------------------------------------------------------------------------------

/// Output of [`tension_batch`] / [`tension_batch_poses`] (row-major, typed).
#[derive(Debug, Clone, PartialEq)]
pub struct TensionBatch {
    /// (N, m) tensions [N] (NaN where none was found).
    pub tensions: Vec<f64>,
    /// (N,) `‖Jᵀ f − w‖`.
    pub residual: Vec<f64>,
    /// (N,) [`TdOutcome`] codes.
    pub outcome: Vec<u8>,
    /// (N,) [`TdMethod`] codes of the method used.
    pub method: Vec<u8>,
    /// (N,) cables fixed at a bound by the improved closed form.
    pub dropped: Vec<u32>,
    /// (N,) [`Status`]: OK (found), INFEASIBLE (certified), NOT_CONVERGED (not found),
    /// INVALID_INPUT (non-finite row), SINGULAR (zero-length cable, pose input only).
    pub status: Vec<u8>,
}

const CODES: usize = 3;

fn finish(n: usize, tensions: Vec<f64>, residual: Vec<f64>, codes: Vec<f64>, status: Vec<u8>) -> TensionBatch {
    // the row driver carries f64 outputs only: unpack the codes into typed arrays
    let mut outcome = Vec::with_capacity(n);
    let mut method = Vec::with_capacity(n);
    let mut dropped = Vec::with_capacity(n);
    for r in 0..n {
        outcome.push(codes[CODES * r] as u8);
        method.push(codes[CODES * r + 1] as u8);
        dropped.push(codes[CODES * r + 2] as u32);
    }
    TensionBatch { tensions, residual, outcome, method, dropped, status }
}

fn store(row: &TdRow, codes: &mut [f64]) -> u8 {
    codes[0] = row.outcome as u8 as f64;
    codes[1] = row.method as u8 as f64;
    codes[2] = row.dropped as f64;
    row.outcome.status().code()
}

/// Tension distribution of `N` problems: `jac` row-major `(N, m, 6)`, `w` `(N, 6)`,
/// bounds `(m,)`.
pub fn tension_batch(jac: &[f64], w: &[f64], m: usize, lo: &[f64], hi: &[f64], opt: TdOptions, threads: Threads) -> Result<TensionBatch> {
    let inp = TdInputs::new(m, lo, hi, opt)?;
    let n = rows_of("w", w, 6)?;
    if jac.len() != n * m * 6 {
        return Err(Error::shape("J", format!("({n}, {m}, 6)"), &[jac.len()]));
    }
    let mut tensions = vec![0.0; n * m];
    let mut residual = vec![0.0; n];
    let mut codes = vec![0.0; n * CODES];
    let mut status = vec![0u8; n];
    run_rows(
        n,
        threads,
        vec![Out { data: &mut tensions, width: m }, Out { data: &mut residual, width: 1 }, Out { data: &mut codes, width: CODES }],
        &mut status,
        || TensionWork::new(m),
        |ws, c| {
            for r in 0..c.len {
                let g = c.start + r;
                let mut wr = [0.0; 6];
                wr.copy_from_slice(&w[6 * g..6 * g + 6]);
                let row = tension_row(&inp, ws, &jac[g * m * 6..(g + 1) * m * 6], &wr, &mut c.outs[0][r * m..(r + 1) * m]);
                c.outs[1][r] = row.residual;
                c.status[r] = store(&row, &mut c.outs[2][CODES * r..CODES * (r + 1)]);
            }
        },
    )?;
    Ok(finish(n, tensions, residual, codes, status))
}

/// Tension distribution at `N` poses of a cable robot: Jacobian from the straight-line
/// kinematics, `wrenches` `(N, 6)` or `None` (platform weight at the COM).
pub fn tension_batch_poses(model: &CableModel, poses: &[f64], wrenches: Option<&[f64]>, lo: &[f64], hi: &[f64], opt: TdOptions, threads: Threads) -> Result<TensionBatch> {
    let m = model.n_cables();
    let inp = TdInputs::new(m, lo, hi, opt)?;
    let n = rows_of("poses", poses, 6)?;
    super::poses_and_wrenches(poses, wrenches)?; // the wrenches' shape
    let mut tensions = vec![0.0; n * m];
    let mut residual = vec![0.0; n];
    let mut codes = vec![0.0; n * CODES];
    let mut status = vec![0u8; n];
    run_rows(
        n,
        threads,
        vec![Out { data: &mut tensions, width: m }, Out { data: &mut residual, width: 1 }, Out { data: &mut codes, width: CODES }],
        &mut status,
        || (CableData::new(model), TensionWork::new(m), vec![0.0; 6 * m]),
        |(data, ws, jac), c| {
            for r in 0..c.len {
                let g = c.start + r;
                let mut pose = [0.0; 6];
                pose.copy_from_slice(&poses[6 * g..6 * g + 6]);
                let st = inverse_kinematics(model, data, &pose);
                let w: [f64; 6] = match wrenches {
                    Some(wr) => {
                        let mut a = [0.0; 6];
                        a.copy_from_slice(&wr[6 * g..6 * g + 6]);
                        a
                    }
                    None => gravity_wrench(model, &data.rot),
                };
                let fo = &mut c.outs[0][r * m..(r + 1) * m];
                if st != Status::Ok {
                    fo.iter_mut().for_each(|v| *v = f64::NAN);
                    c.outs[1][r] = f64::NAN;
                    let row = TdRow { outcome: TdOutcome::Invalid, method: opt.method, dropped: 0, residual: f64::NAN };
                    store(&row, &mut c.outs[2][CODES * r..CODES * (r + 1)]);
                    c.status[r] = st.code();
                    continue;
                }
                jacobian_into(data, jac);
                let row = tension_row(&inp, ws, jac, &w, fo);
                c.outs[1][r] = row.residual;
                c.status[r] = store(&row, &mut c.outs[2][CODES * r..CODES * (r + 1)]);
            }
        },
    )?;
    Ok(finish(n, tensions, residual, codes, status))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// The stack-array minimum-norm solve is bitwise the general QR path where it
    /// answers, declines the rank-deficient and non-finite cases, and its tensions solve
    /// `Jᵀ x = w` (checked against nalgebra's SVD pseudo-inverse, an independent solver).
    #[test]
    fn min_norm_direct_is_bitwise_the_general_path() {
        fn check<const K: usize>(seed: u64) {
            let mut s = seed;
            let mut ws = TensionWork::new(K);
            let mut answered = 0;
            for trial in 0..200 {
                let mut jac: Vec<f64> = (0..6 * K).map(|_| lcg(&mut s)).collect();
                let w: [f64; 6] = std::array::from_fn(|_| 10.0 * lcg(&mut s));
                if trial % 20 == 7 {
                    // rank deficient: two equal rows of the 6 × K Jᵀ
                    for i in 0..K {
                        jac[6 * i + 5] = jac[6 * i + 4];
                    }
                }
                if trial % 20 == 11 {
                    jac[3] = f64::NAN;
                }
                let mut a = vec![0.0; K];
                let mut b = vec![0.0; K];
                min_norm_tensions(&jac, K, &w, &mut a, &mut ws);
                if min_norm_direct::<K>(&jac, &w, &mut b) {
                    answered += 1;
                    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()), "{a:?} vs {b:?}");
                    if trial % 20 == 7 {
                        continue;
                    }
                    let jt = DMatrix::from_fn(6, K, |r, c| jac[6 * c + r]);
                    let x = jt.clone().pseudo_inverse(1e-14).map(|p| p * DVector::from_column_slice(&w));
                    let x = x.expect("pseudo-inverse");
                    for i in 0..K {
                        assert!((x[i] - b[i]).abs() <= 1e-9 * (1.0 + x.amax()), "{i}: {} vs {}", x[i], b[i]);
                    }
                } else {
                    assert!(trial % 20 == 7 || trial % 20 == 11, "declined a generic matrix (trial {trial})");
                }
            }
            assert!(answered >= 180);
        }
        check::<6>(3);
        check::<7>(5);
        check::<8>(7);
    }

    /// 8-cable cube robot (base at the corners of [−2, 2]³, crossed box platform) —
    /// the test robot of the derivation note.
    fn cube8() -> CableModel {
        let mut base = Vec::new();
        let mut platform = Vec::new();
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0f64, 1.0] {
                    base.push([2.0 * sx, 2.0 * sy, 2.0 * sz]);
                    platform.push(if sz > 0.0 { [-0.15 * sx, 0.1 * sy, 0.05 * sz] } else { [0.15 * sx, -0.1 * sy, 0.05 * sz] });
                }
            }
        }
        CableModel::new(crate::cable::CableParams {
            base,
            platform,
            mass: 5.0,
            com: [0.0; 3],
            cable_mass: vec![0.0; 8],
            ea: None,
            f_min: vec![10.0; 8],
            f_max: vec![1000.0; 8],
            g: 9.80665,
        })
        .unwrap()
    }

    fn problem(seed: u64) -> (Vec<f64>, [f64; 6]) {
        let model = cube8();
        let mut s = seed;
        let pose = [0.3 * lcg(&mut s), 0.3 * lcg(&mut s), 0.3 * lcg(&mut s), 0.2 * lcg(&mut s), 0.2 * lcg(&mut s), 0.2 * lcg(&mut s)];
        let mut data = CableData::new(&model);
        assert_eq!(inverse_kinematics(&model, &mut data, &pose), Status::Ok);
        let mut jac = vec![0.0; 48];
        jacobian_into(&data, &mut jac);
        let mut w = [0.0; 6];
        for v in w.iter_mut().take(3) {
            *v = 400.0 * lcg(&mut s);
        }
        for v in w.iter_mut().skip(3) {
            *v = 40.0 * lcg(&mut s);
        }
        (jac, w)
    }

    /// min ‖f_F − fm_F‖ on J_Fᵀ f_F = rhs for a subset, by the KKT system (independent of
    /// the QR code): [[I, J_F], [J_Fᵀ, 0]] [f; μ] = [fm; rhs].
    fn kkt(jac: &[f64], rows: &[usize], fm: &[f64], rhs: &[f64; 6]) -> Option<Vec<f64>> {
        let k = rows.len();
        let mut a = DMatrix::zeros(k + 6, k + 6);
        let mut b = DVector::zeros(k + 6);
        for (q, &c) in rows.iter().enumerate() {
            a[(q, q)] = 1.0;
            b[q] = fm[c];
            for i in 0..6 {
                a[(q, k + i)] = jac[c * 6 + i];
                a[(k + i, q)] = jac[c * 6 + i];
            }
        }
        for i in 0..6 {
            b[k + i] = rhs[i];
        }
        let x = a.lu().solve(&b)?;
        Some(x.iter().take(k).copied().collect())
    }

    #[test]
    fn closed_form_equals_the_kkt_solve() {
        let lo = [10.0; 8];
        let hi = [1000.0; 8];
        let inp = TdInputs::new(8, &lo, &hi, TdOptions { method: TdMethod::ClosedForm, ..Default::default() }).unwrap();
        let mut ws = TensionWork::new(8);
        let mut n_ok = 0;
        for seed in 0..200u64 {
            let (jac, w) = problem(seed);
            let mut f = [0.0; 8];
            let row = tension_row(&inp, &mut ws, &jac, &w, &mut f);
            let fk = kkt(&jac, &(0..8).collect::<Vec<_>>(), &inp.fm, &w).unwrap();
            if row.outcome == TdOutcome::Optimal {
                n_ok += 1;
                for c in 0..8 {
                    assert!((f[c] - fk[c]).abs() <= 1e-9 * 1000.0, "seed {seed}: {f:?} vs {fk:?}");
                }
                assert!(row.residual <= 1e-9 * 1000.0);
            } else {
                assert_eq!(row.outcome, TdOutcome::NotFound);
                assert!(fk.iter().zip(&lo).zip(&hi).any(|((v, l), h)| v < l || v > h));
            }
        }
        assert!(n_ok > 20 && n_ok < 200, "{n_ok}");
    }

    /// Exact QP optimum by enumerating every active set (each cable free, at its lower or at
    /// its upper bound): the optimum is the feasible reduced closed form of least distance.
    fn qp_brute(jac: &[f64], w: &[f64; 6], lo: &[f64], hi: &[f64], fm: &[f64]) -> Option<Vec<f64>> {
        let m = lo.len();
        let mut best: Option<(f64, Vec<f64>)> = None;
        let mut code = vec![0usize; m];
        loop {
            let rows: Vec<usize> = (0..m).filter(|&c| code[c] == 0).collect();
            let mut f = vec![0.0; m];
            let mut rhs = *w;
            for c in 0..m {
                if code[c] != 0 {
                    f[c] = if code[c] == 1 { lo[c] } else { hi[c] };
                    for i in 0..6 {
                        rhs[i] -= jac[c * 6 + i] * f[c];
                    }
                }
            }
            let sol = if rows.len() >= 6 {
                kkt(jac, &rows, fm, &rhs)
            } else {
                None
            };
            if let Some(x) = sol {
                for (q, &c) in rows.iter().enumerate() {
                    f[c] = x[q];
                }
                let feas = (0..m).all(|c| f[c] >= lo[c] - 1e-9 && f[c] <= hi[c] + 1e-9);
                let mut r = [0.0; 6];
                for c in 0..m {
                    for i in 0..6 {
                        r[i] += jac[c * 6 + i] * f[c];
                    }
                }
                let eq = (0..6).all(|i| (r[i] - w[i]).abs() <= 1e-7 * 1000.0);
                if feas && eq {
                    let dist: f64 = (0..m).map(|c| (f[c] - fm[c]).powi(2)).sum();
                    if best.as_ref().is_none_or(|(d, _)| dist < *d) {
                        best = Some((dist, f));
                    }
                }
            }
            // next code
            let mut i = 0;
            while i < m {
                code[i] += 1;
                if code[i] < 3 {
                    break;
                }
                code[i] = 0;
                i += 1;
            }
            if i == m {
                break;
            }
        }
        best.map(|b| b.1)
    }

    #[test]
    fn qp_equals_active_set_enumeration_and_certifies_infeasibility() {
        let lo = [10.0; 8];
        let hi = [1000.0; 8];
        let inp = TdInputs::new(8, &lo, &hi, TdOptions { method: TdMethod::Qp, ..Default::default() }).unwrap();
        let mut ws = TensionWork::new(8);
        let (mut n_feas, mut n_inf) = (0, 0);
        for seed in 0..60u64 {
            let (jac, mut w) = problem(1000 + seed);
            if seed % 2 == 0 {
                for v in w.iter_mut() {
                    *v *= 3.0;
                }
            }
            let mut f = [0.0; 8];
            let row = tension_row(&inp, &mut ws, &jac, &w, &mut f);
            let brute = qp_brute(&jac, &w, &lo, &hi, &inp.fm);
            match brute {
                Some(fb) => {
                    assert_eq!(row.outcome, TdOutcome::Optimal, "seed {seed}");
                    for c in 0..8 {
                        assert!((f[c] - fb[c]).abs() <= 1e-6, "seed {seed}: {f:?} vs {fb:?}");
                    }
                    n_feas += 1;
                }
                None => {
                    assert_eq!(row.outcome, TdOutcome::Infeasible, "seed {seed}");
                    n_inf += 1;
                }
            }
        }
        assert!(n_feas > 5 && n_inf > 5, "{n_feas} {n_inf}");
    }

    /// LP optimum by enumerating the basic solutions (6 basic cables, the others at a bound).
    fn lp_brute(jac: &[f64], w: &[f64; 6], lo: &[f64], hi: &[f64], obj: impl Fn(&[f64]) -> f64) -> Option<f64> {
        let m = lo.len();
        let mut best: Option<f64> = None;
        for mask in 0u32..(1 << m) {
            if mask.count_ones() != 6 {
                continue;
            }
            let basic: Vec<usize> = (0..m).filter(|&c| mask & (1 << c) != 0).collect();
            let nonb: Vec<usize> = (0..m).filter(|&c| mask & (1 << c) == 0).collect();
            for bits in 0u32..(1 << nonb.len()) {
                let mut f = vec![0.0; m];
                let mut rhs = DVector::from_column_slice(w);
                for (q, &c) in nonb.iter().enumerate() {
                    f[c] = if bits & (1 << q) != 0 { hi[c] } else { lo[c] };
                    for i in 0..6 {
                        rhs[i] -= jac[c * 6 + i] * f[c];
                    }
                }
                let b = DMatrix::from_fn(6, 6, |i, q| jac[basic[q] * 6 + i]);
                let Some(x) = b.lu().solve(&rhs) else { continue };
                for (q, &c) in basic.iter().enumerate() {
                    f[c] = x[q];
                }
                if (0..m).all(|c| f[c] >= lo[c] - 1e-7 && f[c] <= hi[c] + 1e-7) {
                    let v = obj(&f);
                    if best.is_none_or(|b| v < b) {
                        best = Some(v);
                    }
                }
            }
        }
        best
    }

    #[test]
    fn lp_equals_the_best_basic_solution() {
        let lo = [10.0; 8];
        let hi = [1000.0; 8];
        for max in [false, true] {
            let method = if max { TdMethod::LpMax } else { TdMethod::LpSum };
            let inp = TdInputs::new(8, &lo, &hi, TdOptions { method, ..Default::default() }).unwrap();
            let mut ws = TensionWork::new(8);
            let (mut n_feas, mut n_inf) = (0, 0);
            for seed in 0..40u64 {
                let (jac, mut w) = problem(5000 + seed);
                if seed % 2 == 0 {
                    for v in w.iter_mut() {
                        *v *= 3.0;
                    }
                }
                let mut f = [0.0; 8];
                let row = tension_row(&inp, &mut ws, &jac, &w, &mut f);
                let obj = |f: &[f64]| if max { f.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b)) } else { f.iter().sum() };
                let brute = if max {
                    // min max f: bisection on a common upper bound with basic-solution feasibility
                    let feas = |t: f64| lp_brute(&jac, &w, &lo, &[t; 8], |_| 0.0).is_some();
                    if feas(1000.0) {
                        let (mut a, mut b) = (10.0, 1000.0);
                        if feas(a) {
                            b = a;
                        }
                        for _ in 0..60 {
                            let mid = 0.5 * (a + b);
                            if feas(mid) {
                                b = mid;
                            } else {
                                a = mid;
                            }
                        }
                        Some(b)
                    } else {
                        None
                    }
                } else {
                    lp_brute(&jac, &w, &lo, &hi, obj)
                };
                match brute {
                    Some(v) => {
                        assert_eq!(row.outcome, TdOutcome::Optimal, "max={max} seed {seed}");
                        assert!((obj(&f) - v).abs() <= 1e-6 * 1000.0, "max={max} seed {seed}: {} vs {v}", obj(&f));
                        assert!(row.residual <= 1e-8 * 1000.0, "{}", row.residual);
                        n_feas += 1;
                    }
                    None => {
                        assert_eq!(row.outcome, TdOutcome::Infeasible, "max={max} seed {seed}");
                        n_inf += 1;
                    }
                }
            }
            assert!(n_feas > 5 && n_inf > 5, "{n_feas} {n_inf}");
        }
    }

    #[test]
    fn auto_falls_back_and_batch_is_thread_independent() {
        let model = cube8();
        let mut s = 7u64;
        let n = 700;
        let mut poses = Vec::new();
        let mut wr = Vec::new();
        for _ in 0..n {
            for k in 0..6 {
                poses.push(if k < 3 { 0.3 } else { 0.2 } * lcg(&mut s));
            }
            for k in 0..6 {
                wr.push(if k < 3 { 600.0 } else { 60.0 } * lcg(&mut s));
            }
        }
        let lo = [10.0; 8];
        let hi = [1000.0; 8];
        let a = tension_batch_poses(&model, &poses, Some(&wr), &lo, &hi, TdOptions::default(), Threads::Exactly(1)).unwrap();
        let b = tension_batch_poses(&model, &poses, Some(&wr), &lo, &hi, TdOptions::default(), Threads::All).unwrap();
        assert_eq!(a.tensions.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), b.tensions.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
        assert_eq!(a.outcome, b.outcome);
        let used: Vec<u8> = a.method.clone();
        assert!(used.contains(&(TdMethod::ClosedForm as u8)) && used.contains(&(TdMethod::Qp as u8)));
        // every success satisfies the bounds and the equilibrium
        for r in 0..n {
            if TdOutcome::ALL_SUCCESS.contains(&a.outcome[r]) {
                let f = &a.tensions[r * 8..(r + 1) * 8];
                assert!(f.iter().all(|&v| (10.0..=1000.0).contains(&v)));
                assert!(a.residual[r] <= 1e-8 * 1000.0);
            }
        }
        // a single LP failure or infeasible row carries NaN tensions
        let bad = tension_batch(&[f64::NAN; 48], &[0.0; 6], 8, &lo, &hi, TdOptions::default(), Threads::Exactly(1)).unwrap();
        assert_eq!(bad.status[0], Status::InvalidInput.code());
        assert!(tension_batch(&[0.0; 48], &[0.0; 6], 8, &lo, &[f64::INFINITY; 8], TdOptions::default(), Threads::Exactly(1)).is_err());
        assert!(TdInputs::new(8, &lo, &[f64::INFINITY; 8], TdOptions { method: TdMethod::LpSum, ..Default::default() }).is_ok());
        assert!(TdInputs::new(65, &[0.0; 65], &[1.0; 65], TdOptions::default()).is_err());
    }

    impl TdOutcome {
        const ALL_SUCCESS: [u8; 2] = [TdOutcome::Optimal as u8, TdOutcome::Feasible as u8];
    }
}
