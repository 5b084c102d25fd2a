//! Cable forces: NNLS/BVLS kernels, force feasibility of `Jᵀ f = w` (Su et al. 2001,
//! Eq. 45), and the capacity margin of the available wrench set (hyperplane shifting).
//!
//! Statics convention (`CONVENTIONS.md`): `J` is the m × 6 cable Jacobian (row i =
//! `[u_iᵀ, ((R b_i) × u_i)ᵀ]`), tensions `f ≥ 0` pull the platform along `−u_i`, and the
//! applied external wrench `w = [F; M]` (about p; gravity = `(0, 0, −m g)` at the COM)
//! balances as `Jᵀ f = w`. The algorithms and tolerances follow
//! `tests/reference/forces.py` (see `docs/derivations/forces.md`).

pub mod lsq;
pub mod sag;
pub mod tension;

use crate::batch::{self, rows_of, Done, Exec, Fixed, Flat, Threads};
use crate::cable::kinematics::{inverse_kinematics, jacobian_into, CableData};
use crate::cable::CableModel;
use crate::error::{Error, Result};
use crate::status::Status;
use lsq::{any_non_finite, bvls, bvls_row_major, nnls, nnls_row_major_finite, LsqInfo, LsqStatus, LsqWork, EPS};
use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};

/// Default relative tolerance of the equilibrium residual.
pub const RTOL_RESIDUAL: f64 = 1e-9;
/// Condition number above which an m = 6 direct solve is called near-singular.
pub const COND_MAX: f64 = 1e10;
/// Relative threshold for degenerate generator subsets / singular values.
pub const RANK_RTOL: f64 = 1e-10;

// ---------------------------------------------------------------------------------------
// batched NNLS / BVLS over many small problems
// ---------------------------------------------------------------------------------------

crate::row_outputs! {
    /// Outputs of [`nnls_into`] / [`bvls_into`]: status OK, NOT_CONVERGED (cap hit,
    /// feasible iterate returned), OUT_OF_BOUNDS (the solution is beyond the float range:
    /// x holds ±inf) or INVALID_INPUT (non-finite).
    pub struct LsqOut / LsqBatch (n: usize) {
        /// (N, n) solutions.
        x: f64 = [n],
        /// (N,) residual norms.
        rnorm: f64 = [],
    }
}

fn check_batch(a: &[f64], b: &[f64], m: usize, n: usize) -> Result<usize> {
    if m == 0 || n == 0 {
        return Err(Error::Invalid(format!("nnls: need m, n >= 1, got ({m}, {n})")));
    }
    let nb = rows_of("b", b, m)?;
    if Some(a.len()) != nb.checked_mul(m).and_then(|v| v.checked_mul(n)) {
        return Err(Error::shape("A", format!("({nb}, {m}, {n})"), &[a.len()]));
    }
    Ok(nb)
}

fn lsq_status(s: LsqStatus) -> Status {
    if s == LsqStatus::Converged {
        Status::Ok
    } else {
        Status::NotConverged
    }
}

/// Row status of a batched NNLS / BVLS solve: a solution or residual beyond the float
/// range (e.g. `min |1e-200 x − 1e200|`, whose exact solution 1e400 is not a double)
/// is OUT_OF_BOUNDS, never OK with an infinite x.
fn lsq_row_status(info: &LsqInfo, x: &[f64]) -> Status {
    if !info.rnorm.is_finite() || any_non_finite(x) {
        Status::OutOfBounds
    } else {
        lsq_status(info.status)
    }
}


/// NNLS of `N` problems into caller buffers: `a` row-major `(N, m, n)`, `b` `(N, m)`.
#[allow(clippy::too_many_arguments)]
pub fn nnls_into(exec: &Exec<'_>, a: &[f64], b: &[f64], m: usize, n: usize, maxiter: Option<usize>, tol: Option<f64>, out: LsqOut<'_>, status: &mut [u8]) -> Result<Done> {
    let nb = check_batch(a, b, m, n)?;
    let input = (Flat::with_rows("A", a, nb, m * n)?, Flat::with_rows("b", b, nb, m)?);
    if lsq::has_fixed_size(m, n) {
        // the fixed-size kernels take a whole chunk of problems (one dispatch per chunk)
        let avx2 = crate::small::has_avx2();
        return batch::run_chunks(exec, &input, out, status, || (), |_, first, mut o, st| {
            let rows = first..first + st.len();
            let (ac, bc) = (a.get(rows.start * m * n..rows.end * m * n), b.get(rows.start * m..rows.end * m));
            let done = match (ac, bc) {
                (Some(ac), Some(bc)) => lsq::nnls_rows_fixed(avx2, ac, m, n, bc, o.x.values(), o.rnorm.values(), st, maxiter, tol, |info, x, rnorm| {
                    nnls_row_finish(info, x, rnorm).code()
                }),
                _ => false,
            };
            if !done {
                // (never: the buffers were checked) every row invalid rather than a panic
                o.x.values().fill(f64::NAN);
                o.rnorm.values().fill(f64::NAN);
                st.fill(Status::InvalidInput.code());
            }
        });
    }
    batch::run(exec, &input, out, status, LsqWork::default, |ws, (ar, br), mut o| {
        nnls_row_finish(nnls_row_major_finite(ar, m, n, br, &mut o.x, maxiter, tol, ws), &mut o.x, &mut o.rnorm[0])
    })
}

/// One row of [`nnls_into`] from the solver's outcome (`None`: non-finite input, then NaN
/// outputs and INVALID_INPUT): its residual norm and status.
#[inline(always)]
fn nnls_row_finish(info: Option<LsqInfo>, x: &mut [f64], rnorm: &mut f64) -> Status {
    let Some(info) = info else {
        x.fill(f64::NAN);
        *rnorm = f64::NAN;
        return Status::InvalidInput;
    };
    *rnorm = info.rnorm;
    lsq_row_status(&info, x)
}

/// NNLS for `N` problems: `a` row-major `(N, m, n)`, `b` `(N, m)`.
pub fn nnls_batch(a: &[f64], b: &[f64], m: usize, n: usize, maxiter: Option<usize>, tol: Option<f64>, threads: Threads) -> Result<LsqBatch> {
    let nb = check_batch(a, b, m, n)?;
    let mut out = LsqBatch::alloc(nb, n)?;
    let (v, st) = out.view();
    nnls_into(&threads.into(), a, b, m, n, maxiter, tol, v, st)?;
    Ok(out)
}

/// BVLS of `N` problems into caller buffers: `a` `(N, m, n)`, `b` `(N, m)`, bounds
/// `(N, n)`. A row with `lo > hi` or NaN bounds gets INVALID_INPUT.
#[allow(clippy::too_many_arguments)]
pub fn bvls_into(
    exec: &Exec<'_>,
    a: &[f64],
    b: &[f64],
    lo: &[f64],
    hi: &[f64],
    m: usize,
    n: usize,
    maxiter: Option<usize>,
    tol: Option<f64>,
    out: LsqOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let nb = check_batch(a, b, m, n)?;
    if Some(lo.len()) != nb.checked_mul(n) || Some(hi.len()) != nb.checked_mul(n) {
        return Err(Error::shape("lo/hi", format!("({nb}, {n})"), &[lo.len(), hi.len()]));
    }
    let input = (
        Flat::with_rows("A", a, nb, m * n)?,
        Flat::with_rows("b", b, nb, m)?,
        Flat::with_rows("lo", lo, nb, n)?,
        Flat::with_rows("hi", hi, nb, n)?,
    );
    batch::run(exec, &input, out, status, LsqWork::default, |ws, (ar, br, l, h), mut o| {
        let bad_bounds =
            l.iter().zip(h).any(|(a, b)| a.is_nan() || b.is_nan() || a > b || *a == f64::INFINITY || *b == f64::NEG_INFINITY);
        if bad_bounds || any_non_finite(ar) || any_non_finite(br) {
            o.x.fill(f64::NAN);
            o.rnorm[0] = f64::NAN;
            return Status::InvalidInput;
        }
        let info = bvls_row_major(ar, m, n, br, l, h, &mut o.x, maxiter, tol, ws);
        o.rnorm[0] = info.rnorm;
        lsq_row_status(&info, &o.x)
    })
}

/// BVLS for `N` problems: `a` `(N, m, n)`, `b` `(N, m)`, bounds `(N, n)`. A row with
/// `lo > hi` or NaN bounds gets INVALID_INPUT.
#[allow(clippy::too_many_arguments)]
pub fn bvls_batch(a: &[f64], b: &[f64], lo: &[f64], hi: &[f64], m: usize, n: usize, maxiter: Option<usize>, tol: Option<f64>, threads: Threads) -> Result<LsqBatch> {
    let nb = check_batch(a, b, m, n)?;
    let mut out = LsqBatch::alloc(nb, n)?;
    let (v, st) = out.view();
    bvls_into(&threads.into(), a, b, lo, hi, m, n, maxiter, tol, v, st)?;
    Ok(out)
}

// ---------------------------------------------------------------------------------------
// force feasibility, Su et al. (2001) Sec. 3.2, Eq. (45)
// ---------------------------------------------------------------------------------------

/// Verdict of a force-feasibility check.
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// A tension vector within bounds balances the wrench.
    Feasible = 0,
    /// No tension vector within bounds balances the wrench.
    Infeasible = 1,
    /// Within rounding of the boundary (a cable at its limit): feasible, not exact.
    Marginal = 2,
    /// m = 6 with cond(J) > cond_max (or rank-deficient J): verdict from the residual only.
    Singular = 3,
}

/// Which solver produced the tensions.
#[repr(u8)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// m = 6, unique solution `J⁻ᵀ w`.
    Direct = 0,
    /// NNLS after the shift `f = f_min + g` (f_max = ∞).
    Nnls = 1,
    /// BVLS (finite upper bounds).
    Bvls = 2,
}

/// Tolerances of [`force_feasibility`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeasibilityOptions {
    /// Relative residual tolerance (default 1e-9).
    pub rtol: f64,
    /// Condition-number limit of the m = 6 direct solve (default 1e10).
    pub cond_max: f64,
}

impl Default for FeasibilityOptions {
    fn default() -> Self {
        FeasibilityOptions { rtol: RTOL_RESIDUAL, cond_max: COND_MAX }
    }
}

/// One pose's force-feasibility result.
#[derive(Debug, Clone, PartialEq)]
pub struct Feasibility {
    /// Constrained least-squares tensions (NNLS / BVLS) or `J⁻ᵀ w` when direct, N.
    pub tensions: Vec<f64>,
    /// `‖Jᵀ f − w‖₂` of the constrained LS tensions.
    pub residual: f64,
    /// `rtol (‖w‖ + ‖|Jᵀ| |f|‖)`.
    pub residual_tol: f64,
    pub feasible: bool,
    pub verdict: Verdict,
    /// True when the verdict is certain at double precision.
    pub exact: bool,
    pub method: Method,
    /// 2-norm condition number of J.
    pub cond: f64,
    /// m = 6: `min_i min(f_i − lo_i, hi_i − f_i)` of the unique solution (N); NaN otherwise.
    pub margin: f64,
    /// `J⁻ᵀ w` (m = 6) or the minimum-norm `pinv(Jᵀ) w`.
    pub unconstrained: Vec<f64>,
}

/// Scratch for [`force_feasibility`].
#[derive(Debug, Clone, Default)]
pub struct FeasWork {
    lsq: LsqWork,
    rhs: Vec<f64>,
}

/// Force feasibility of one pose (Su et al. 2001, Eq. 45): `jac` row-major m × 6 (which
/// is `Jᵀ` column-major), `w` the applied wrench, bounds `lo ≤ f ≤ hi` (finite `lo`,
/// `hi` may be +∞). See `docs/derivations/forces.md` §4.4 for the verdict rules.
pub fn force_feasibility(jac: &[f64], m: usize, w: &[f64; 6], lo: &[f64], hi: &[f64], opt: FeasibilityOptions, ws: &mut FeasWork) -> Feasibility {
    let j = DMatrix::from_row_slice(m, 6, &jac[..m * 6]);
    // bounded SVD: one that does not converge leaves cond = NaN (verdict Singular)
    let svd = j.clone().try_svd(m > 6, m > 6, f64::EPSILON, SVD_MAX_ITER);
    let sv: &[f64] = svd.as_ref().map_or(&[], |d| d.singular_values.as_slice());
    let smax = sv.iter().fold(0.0f64, |s, &v| s.max(v));
    let smin = sv.iter().fold(f64::INFINITY, |s, &v| s.min(v));
    let cond = if svd.is_none() { f64::NAN } else if smin > 0.0 { smax / smin } else { f64::INFINITY };
    // constrained least squares (A = Jᵀ is 6 × m column-major = jac)
    let mut f = vec![0.0; m];
    let method;
    if hi.iter().all(|v| v.is_infinite()) {
        ws.rhs.clear();
        ws.rhs.extend_from_slice(w);
        for c in 0..m {
            for i in 0..6 {
                ws.rhs[i] -= jac[c * 6 + i] * lo[c];
            }
        }
        let rhs = std::mem::take(&mut ws.rhs);
        nnls(jac, 6, m, &rhs, &mut f, None, None, &mut ws.lsq);
        ws.rhs = rhs;
        for c in 0..m {
            f[c] += lo[c];
        }
        method = Method::Nnls;
    } else {
        bvls(jac, 6, m, w, lo, hi, &mut f, None, None, &mut ws.lsq);
        method = Method::Bvls;
    }
    let mut r = [0.0f64; 6];
    let mut absterm = [0.0f64; 6];
    for c in 0..m {
        for i in 0..6 {
            r[i] += jac[c * 6 + i] * f[c];
            absterm[i] += (jac[c * 6 + i] * f[c]).abs();
        }
    }
    let mut res2 = 0.0;
    for i in 0..6 {
        res2 += (r[i] - w[i]).powi(2);
    }
    let residual = res2.sqrt();
    let wn = w.iter().map(|v| v * v).sum::<f64>().sqrt();
    let an = absterm.iter().map(|v| v * v).sum::<f64>().sqrt();
    let residual_tol = opt.rtol * (wn + an);
    let wv = Vector6::from_column_slice(w);
    let mut out = Feasibility {
        tensions: f,
        residual,
        residual_tol,
        feasible: false,
        verdict: Verdict::Singular,
        exact: false,
        method,
        cond,
        margin: f64::NAN,
        unconstrained: vec![f64::NAN; m],
    };
    if m == 6 && cond.is_finite() && cond <= opt.cond_max {
        let jt = Matrix6::from_column_slice(&jac[..36]); // column c = row c of J → Jᵀ
        // a solve that overflows (cond near cond_max = 1e300) is no direct answer: f64::min
        // would skip NaN tensions and report the margin +inf
        if let Some(fu) = jt.lu().solve(&wv).filter(|fu| fu.iter().all(|v| v.is_finite())) {
            let mut margin = f64::INFINITY;
            let mut fmax = 0.0f64;
            for c in 0..6 {
                margin = margin.min((fu[c] - lo[c]).min(hi[c] - fu[c]));
                fmax = fmax.max(fu[c].abs());
                out.unconstrained[c] = fu[c];
            }
            let tol_f = opt.rtol.max(10.0 * 6.0 * EPS * cond) * fmax.max(1e-300);
            out.margin = margin;
            out.method = Method::Direct;
            if margin > tol_f {
                out.verdict = Verdict::Feasible;
                out.feasible = true;
                out.exact = true;
            } else if margin < -tol_f {
                out.verdict = Verdict::Infeasible;
                out.exact = true;
            } else {
                out.verdict = Verdict::Marginal;
                out.feasible = true;
            }
            return out;
        }
    }
    // minimum-norm unconstrained solution pinv(Jᵀ) w = U Σ⁺ Vᵀ w (J = U Σ Vᵀ)
    if let (true, Some(svd)) = (m > 6, &svd) {
        if let (Some(u), Some(vt)) = (&svd.u, &svd.v_t) {
            let thr = RANK_RTOL * smax;
            let vw = vt * &wv;
            let mut coef = DVector::zeros(sv.len());
            for k in 0..sv.len() {
                if sv[k] > thr {
                    coef[k] = vw[k] / sv[k];
                }
            }
            let fu = u * coef;
            for c in 0..m {
                out.unconstrained[c] = fu[c];
            }
        }
    }
    out.feasible = residual <= residual_tol;
    if m == 6 || !(cond.is_finite() && cond <= opt.cond_max) {
        out.verdict = Verdict::Singular;
        out.exact = false;
    } else if out.feasible {
        out.verdict = Verdict::Feasible;
        out.exact = true;
    } else if residual <= 1e3 * residual_tol {
        out.verdict = Verdict::Marginal;
        out.exact = false;
    } else {
        out.verdict = Verdict::Infeasible;
        out.exact = true;
    }
    out
}

crate::row_outputs! {
    /// Outputs of [`feasibility_into`] (per pose). Status: OK (feasible or marginal),
    /// INFEASIBLE, SINGULAR (verdict from the residual only, or a zero-length cable),
    /// OUT_OF_BOUNDS (a feasible verdict whose tensions, residual or margin overflow),
    /// INVALID_INPUT (non-finite pose / wrench); rows without a verdict have NaN values,
    /// `verdict` = `method` = [`NO_VERDICT`] and `feasible` = `exact` = false.
    pub struct FeasibilityOut / FeasibilityBatch (m: usize) {
        /// (N, m) tensions [N].
        tensions: f64 = [m],
        /// (N, m) unconstrained solution [N].
        unconstrained: f64 = [m],
        /// (N,) ‖Jᵀ f − w‖.
        residual: f64 = [],
        /// (N,) residual tolerance.
        residual_tol: f64 = [],
        /// (N,) cond₂(J).
        cond: f64 = [],
        /// (N,) m = 6 tension margin (NaN otherwise).
        margin: f64 = [],
        /// (N,) [`Verdict`] code.
        verdict: u8 = [],
        /// (N,) [`Method`] code.
        method: u8 = [],
        /// (N,) feasible.
        feasible: bool = [],
        /// (N,) the verdict is certain at double precision.
        exact: bool = [],
    }
}

/// `verdict` / `method` code of rows that got none (invalid input, zero-length cable).
pub const NO_VERDICT: u8 = 255;


/// Row input of the pose-and-wrench kernels: `(N, 6)` poses and, optionally, `(N, 6)`
/// wrenches (a shape error naming `wrench` unless they have the poses' row count).
pub(crate) fn poses_and_wrenches<'a>(poses: &'a [f64], wrenches: Option<&'a [f64]>) -> Result<(Fixed<'a, 6>, Option<Fixed<'a, 6>>)> {
    let n = rows_of("poses", poses, 6)?;
    if let Some(w) = wrenches {
        if Some(w.len()) != n.checked_mul(6) {
            return Err(Error::shape("wrench", format!("({n}, 6)"), &[w.len()]));
        }
    }
    Ok((Fixed::<6>::new("poses", poses)?, wrenches.map(|w| Fixed::<6>::new("wrench", w)).transpose()?))
}

/// The wrench of one row: the given one, else the platform weight at the rotation `rot`.
#[inline]
pub(crate) fn row_wrench(model: &CableModel, given: Option<&[f64; 6]>, rot: &nalgebra::Matrix3<f64>) -> [f64; 6] {
    match given {
        Some(w) => *w,
        None => gravity_wrench(model, rot),
    }
}
/// Applied wrench of the platform weight at its COM: `F = (0, 0, −m g)`, `M = (R c) × F`.
pub fn gravity_wrench(model: &CableModel, rot: &nalgebra::Matrix3<f64>) -> [f64; 6] {
    let fz = -model.mass * model.g;
    let f = Vector3::new(0.0, 0.0, fz);
    let mo = (rot * model.com).cross(&f);
    [0.0, 0.0, fz, mo.x, mo.y, mo.z]
}

/// Force feasibility of `(N, 6)` poses into caller buffers. `wrenches`: `None` = platform
/// weight at the COM, or a row-major `(N, 6)` slice. `lo`/`hi`: `(m,)` tension bounds
/// (finite `lo`, `hi` may be +∞).
#[allow(clippy::too_many_arguments)]
pub fn feasibility_into(
    exec: &Exec<'_>,
    model: &CableModel,
    poses: &[f64],
    wrenches: Option<&[f64]>,
    lo: &[f64],
    hi: &[f64],
    opt: FeasibilityOptions,
    out: FeasibilityOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let m = model.n_cables();
    let input = poses_and_wrenches(poses, wrenches)?;
    check_bounds(lo, hi, m, true)?;
    batch::run(exec, &input, out, status, || (CableData::new(model), FeasWork::default(), vec![0.0; m * 6]), |(data, ws, jac), (pose, wr), mut o| {
        let st = inverse_kinematics(model, data, pose);
        let w = row_wrench(model, wr, &data.rot);
        if st != Status::Ok || w.iter().any(|v| !v.is_finite()) {
            o.tensions.fill(f64::NAN);
            o.unconstrained.fill(f64::NAN);
            for c in [&mut o.residual, &mut o.residual_tol, &mut o.cond, &mut o.margin] {
                c[0] = f64::NAN;
            }
            o.verdict[0] = NO_VERDICT;
            o.method[0] = NO_VERDICT;
            o.feasible[0] = false;
            o.exact[0] = false;
            return if st == Status::Ok { Status::InvalidInput } else { st };
        }
        jacobian_into(data, jac);
        let res = force_feasibility(jac, m, &w, lo, hi, opt, ws);
        o.tensions.copy_from_slice(&res.tensions);
        o.unconstrained.copy_from_slice(&res.unconstrained);
        o.residual[0] = res.residual;
        o.residual_tol[0] = res.residual_tol;
        o.cond[0] = res.cond;
        o.margin[0] = res.margin;
        o.verdict[0] = res.verdict as u8;
        o.method[0] = res.method as u8;
        o.feasible[0] = res.feasible;
        o.exact[0] = res.exact;
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let representable = finite(&res.tensions)
            && finite(&res.unconstrained)
            && finite(&[res.residual, res.residual_tol, res.cond])
            && (m != 6 || res.margin.is_finite());
        match res.verdict {
            // a verdict whose numbers left the float range (bounds near 1e308) is not OK
            Verdict::Feasible | Verdict::Marginal if !representable => Status::OutOfBounds,
            Verdict::Feasible | Verdict::Marginal => Status::Ok,
            Verdict::Infeasible => Status::Infeasible,
            Verdict::Singular => Status::Singular,
        }
    })
}

/// Force feasibility of `N` poses (see [`feasibility_into`]).
pub fn feasibility_batch(model: &CableModel, poses: &[f64], wrenches: Option<&[f64]>, lo: &[f64], hi: &[f64], opt: FeasibilityOptions, threads: Threads) -> Result<FeasibilityBatch> {
    let n = rows_of("poses", poses, 6)?;
    let mut b = FeasibilityBatch::alloc(n, model.n_cables())?;
    let (v, st) = b.view();
    feasibility_into(&threads.into(), model, poses, wrenches, lo, hi, opt, v, st)?;
    Ok(b)
}

pub(crate) fn check_bounds(lo: &[f64], hi: &[f64], m: usize, allow_inf_hi: bool) -> Result<()> {
    if lo.len() != m || hi.len() != m {
        return Err(Error::shape("bounds", format!("({m},)"), &[lo.len(), hi.len()]));
    }
    for i in 0..m {
        if !lo[i].is_finite() {
            return Err(Error::Invalid(format!("bounds: f_min[{i}] must be finite, got {}", lo[i])));
        }
        if hi[i].is_nan() || hi[i] < lo[i] || (!allow_inf_hi && !hi[i].is_finite()) {
            return Err(Error::Invalid(format!(
                "bounds: need f_min[{i}] <= f_max[{i}]{} (got {} and {})",
                if allow_inf_hi { "" } else { " < inf" },
                lo[i],
                hi[i]
            )));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// capacity margin by hyperplane shifting
// ---------------------------------------------------------------------------------------

/// All 5-subsets of `0..m` in lexicographic order (as `itertools.combinations`).
pub fn combos5(m: usize) -> Vec<[usize; 5]> {
    let mut out = Vec::new();
    if m < 5 {
        return out;
    }
    let mut c = [0usize, 1, 2, 3, 4];
    loop {
        out.push(c);
        // next combination
        let mut i = 5;
        loop {
            if i == 0 {
                return out;
            }
            i -= 1;
            if c[i] < m - 5 + i {
                c[i] += 1;
                for k in (i + 1)..5 {
                    c[k] = c[k - 1] + 1;
                }
                break;
            }
        }
    }
}

/// Householder QR of `K ≤ 5` vectors of R⁶: the reflectors `(v_k, β_k)` and the
/// K-volume `Π |r_kk|`; `None` when a column's remaining part vanishes. Each step is
/// [`householder_step`] with its index as a constant (loops of fixed length, unrolled).
#[inline(always)]
#[allow(clippy::type_complexity)]
fn householder6<const K: usize>(mut cols: [[f64; 6]; K]) -> Option<([[f64; 6]; K], [f64; K], f64)> {
    let mut vs = [[0.0f64; 6]; K];
    let mut betas = [0.0f64; K];
    let mut vol = 1.0f64;
    let ok = (K < 1 || householder_step::<0>(&mut cols, &mut vs, &mut betas, &mut vol))
        && (K < 2 || householder_step::<1>(&mut cols, &mut vs, &mut betas, &mut vol))
        && (K < 3 || householder_step::<2>(&mut cols, &mut vs, &mut betas, &mut vol))
        && (K < 4 || householder_step::<3>(&mut cols, &mut vs, &mut betas, &mut vol))
        && (K < 5 || householder_step::<4>(&mut cols, &mut vs, &mut betas, &mut vol));
    if ok {
        Some((vs, betas, vol))
    } else {
        None
    }
}

/// Step `k` of [`householder6`] (the reflector of column k, applied to the later ones).
#[inline(always)]
#[allow(non_upper_case_globals)]
fn householder_step<const k: usize>(cols: &mut [[f64; 6]], vs: &mut [[f64; 6]], betas: &mut [f64], vol: &mut f64) -> bool {
    let ncol = cols.len();
    let mut nx2 = 0.0;
    for i in k..6 {
        nx2 += cols[k][i] * cols[k][i];
    }
    let nx = nx2.sqrt();
    if !(nx > 0.0) {
        return false;
    }
    let alpha = if cols[k][k] > 0.0 { -nx } else { nx };
    *vol *= nx;
    let mut v = [0.0f64; 6];
    v[k..6].copy_from_slice(&cols[k][k..6]);
    v[k] -= alpha;
    let vv: f64 = (k..6).map(|i| v[i] * v[i]).sum();
    let beta = if vv > 0.0 { 2.0 / vv } else { 0.0 };
    for col in cols[(k + 1).min(ncol)..].iter_mut() {
        let mut d = 0.0;
        for i in k..6 {
            d += v[i] * col[i];
        }
        let f = beta * d;
        for i in k..6 {
            col[i] -= f * v[i];
        }
    }
    vs[k] = v;
    betas[k] = beta;
    true
}

/// `e ← H_0 H_1 … H_{K−1} e` for the reflectors of [`householder6`].
#[inline(always)]
fn apply_q6<const K: usize>(vs: &[[f64; 6]; K], betas: &[f64; K], e: &mut [f64; 6]) {
    if K > 4 {
        apply_reflector::<4>(vs, betas, e);
    }
    if K > 3 {
        apply_reflector::<3>(vs, betas, e);
    }
    if K > 2 {
        apply_reflector::<2>(vs, betas, e);
    }
    if K > 1 {
        apply_reflector::<1>(vs, betas, e);
    }
    if K > 0 {
        apply_reflector::<0>(vs, betas, e);
    }
}

/// `e ← H_k e` (reflector k of [`householder6`]).
#[inline(always)]
#[allow(non_upper_case_globals)]
fn apply_reflector<const k: usize>(vs: &[[f64; 6]], betas: &[f64], e: &mut [f64; 6]) {
    let d: f64 = (k..6).map(|i| vs[k][i] * e[i]).sum();
    let f = betas[k] * d;
    for i in k..6 {
        e[i] -= f * vs[k][i];
    }
}

/// Unit normal `e` of the hyperplane spanned by five vectors of R⁶ and their 5-volume
/// (`Π |r_kk|` of a Householder QR, = the norm of the vector of signed 5 × 5 minors, the
/// generalized cross product): `e` is the last column of Q. A zero-volume set gives a
/// volume of 0 (the normal is then meaningless). The sign of `e` is arbitrary.
#[inline]
pub fn facet_normal(cols: [[f64; 6]; 5]) -> ([f64; 6], f64) {
    let Some((vs, betas, vol)) = householder6(cols) else {
        return ([f64::NAN; 6], 0.0);
    };
    let mut e = [0.0f64, 0.0, 0.0, 0.0, 0.0, 1.0];
    apply_q6(&vs, &betas, &mut e);
    (e, vol)
}

/// Orthonormal basis `(q_a, q_b)` of the orthogonal complement of four vectors of R⁶ and
/// their 4-volume `Π |r_kk|`, from one Householder QR (`q_a, q_b` = the last two columns of
/// Q). A zero-volume set gives a volume of 0 (the basis is then meaningless).
#[inline(always)]
pub fn complement2(cols: [[f64; 6]; 4]) -> ([[f64; 6]; 2], f64) {
    let Some((vs, betas, vol)) = householder6(cols) else {
        return ([[f64::NAN; 6]; 2], 0.0);
    };
    let mut q = [[0.0f64, 0.0, 0.0, 0.0, 1.0, 0.0], [0.0f64, 0.0, 0.0, 0.0, 0.0, 1.0]];
    for e in q.iter_mut() {
        apply_q6(&vs, &betas, e);
    }
    (q, vol)
}

/// Level `L` of the capacity margin's prefix tree: the Householder reflector
/// `(v, beta)` of `src[pre[L]]` (rows L..6, as [`householder_step`]) applied to every
/// vector of `src` that is not in `pre` (the prefix up to this level; `mask` its bits
/// when `src.len() ≤ 64`), into `dst`. Only the rows the next level reads (L+1..6) are
/// written. Returns `|r_LL|`, `None` when it is zero.
#[inline(always)]
#[allow(non_upper_case_globals)]
fn tree_level<const L: usize>(src: &[[f64; 6]], dst: &mut [[f64; 6]], pre: &[usize], mask: u64, v: &mut [f64; 6], beta: &mut f64) -> Option<f64> {
    let x = &src[pre[L]];
    let mut nx2 = 0.0;
    for i in L..6 {
        nx2 += x[i] * x[i];
    }
    let nx = nx2.sqrt();
    if !(nx > 0.0) {
        return None;
    }
    let alpha = if x[L] > 0.0 { -nx } else { nx };
    *v = [0.0; 6];
    v[L..6].copy_from_slice(&x[L..6]);
    v[L] -= alpha;
    let vv: f64 = (L..6).map(|i| v[i] * v[i]).sum();
    let b = if vv > 0.0 { 2.0 / vv } else { 0.0 };
    *beta = b;
    let v = &*v;
    let n = src.len().min(dst.len());
    for i in 0..n {
        let member = if n <= 64 { (mask >> i) & 1 != 0 } else { pre.contains(&i) };
        if member {
            continue;
        }
        let y = &src[i];
        let mut d = 0.0;
        for r in L..6 {
            d += v[r] * y[r];
        }
        let f = b * d;
        let out = &mut dst[i];
        for r in (L + 1)..6 {
            out[r] = y[r] - f * v[r];
        }
    }
    Some(nx)
}

/// The inputs of [`tree_facets`] besides the vectors.
struct FacetArgs<'a> {
    combos: &'a [[usize; 5]],
    norms: &'a [f64],
    halfw: &'a [f64],
    rho: &'a [f64; 6],
    full_rank: &'a mut bool,
    s: &'a mut f64,
}

/// The facets of the capacity margin by the prefix tree (see [`capacity_margin_scaled`]):
/// `src0` the m generators and c − w_mid, `levels` room for the four levels and the leaf
/// list (5 (m + 1) vectors). `NV = m + 1` as a constant for the common sizes, 0 for any m
/// (then `src0.len()` is m + 1).
#[inline(always)]
fn tree_facets<const NV: usize>(src0: &[[f64; 6]], levels: &mut [[f64; 6]], args: FacetArgs<'_>) -> std::result::Result<(), Status> {
    let nv = if NV > 0 { NV } else { src0.len() };
    let m = nv - 1;
    let (src0, levels) = (&src0[..nv], &mut levels[..5 * nv]);
    let FacetArgs { combos, norms, halfw, rho, full_rank, s } = args;
    let (norms, halfw) = (&norms[..m], &halfw[..m]);
    let mut cache = [usize::MAX; 4];
    let mut valid = 0usize;
    let mut vs = [[0.0f64; 6]; 4];
    let mut betas = [0.0f64; 4];
    let mut vols = [1.0f64; 5];
    let mut g4 = 0.0f64;
    let mut nleaf = 0usize;
    // Σ_k |e_k| ρ_k ≤ |e| |ρ| with |e| = 1 to rounding: a facet whose h − |e·(c − w_mid)|
    // exceeds the current minimum by more than this bound cannot lower it (its normal
    // in the original coordinates is then not needed)
    let spread_bound = 1.001 * lsq::scaled_norm(rho);
    for comb in combos {
        let pre = [comb[0], comb[1], comb[2], comb[3]];
        let mut l0 = 0;
        while l0 < valid && cache[l0] == pre[l0] {
            l0 += 1;
        }
        if l0 < 4 {
            valid = l0;
            let mut mask = 0u64;
            for &p in &pre[..l0] {
                mask |= 1u64.checked_shl(p as u32).unwrap_or(0);
            }
            for l in l0..4 {
                cache[l] = pre[l];
                if pre[..l].contains(&pre[l]) {
                    break; // a repeated generator: zero volume
                }
                mask |= 1u64.checked_shl(pre[l] as u32).unwrap_or(0);
                let (done, rest) = levels.split_at_mut(l * nv);
                let src = if l == 0 { src0 } else { &done[(l - 1) * nv..l * nv] };
                let dst = &mut rest[..nv];
                let (v, b) = (&mut vs[l], &mut betas[l]);
                let nx = match l {
                    0 => tree_level::<0>(src, dst, &pre[..1], mask, v, b),
                    1 => tree_level::<1>(src, dst, &pre[..2], mask, v, b),
                    2 => tree_level::<2>(src, dst, &pre[..3], mask, v, b),
                    _ => tree_level::<3>(src, dst, &pre, mask, v, b),
                };
                let Some(nx) = nx else { break };
                vols[l + 1] = vols[l] * nx;
                valid = l + 1;
            }
            if valid < 4 {
                continue; // a zero pivot: the prefix spans less than 4 dimensions
            }
            // the members' projections are zero (they span the prefix); the others into
            // the leaf list
            let (y, leaf) = levels[3 * nv..].split_at_mut(nv);
            nleaf = 0;
            for i in 0..m {
                let member = if nv <= 64 { (mask >> i) & 1 != 0 } else { pre.contains(&i) };
                if member {
                    y[i][4] = 0.0;
                    y[i][5] = 0.0;
                } else {
                    leaf[nleaf] = [y[i][4], y[i][5], halfw[i], 0.0, 0.0, 0.0];
                    nleaf += 1;
                }
            }
            // the product of the generator norms, in the order of `Iterator::product`
            g4 = norms[pre[0]] * norms[pre[1]] * norms[pre[2]] * norms[pre[3]];
        }
        let c5 = comb[4];
        if pre.contains(&c5) {
            continue;
        }
        let y = &levels[3 * nv..];
        let (ta, tb) = (y[c5][4], y[c5][5]);
        let tn = crate::cable::catenary::hyp(ta, tb);
        // 5-volume of the generators (= the norm of the vector of signed 5 × 5 minors)
        let en = vols[4] * tn;
        let gn = g4 * norms[c5];
        if !(en > RANK_RTOL * gn) {
            continue;
        }
        let (ca, cb) = (tb / tn, -ta / tn);
        let mut h = 0.0;
        for g in &levels[4 * nv..4 * nv + nleaf] {
            let eai = ca * g[0] + cb * g[1];
            h += g[2] * eai.abs();
        }
        if !*full_rank {
            // a generator off the facet's span: Aᵀ has rank 6
            *full_rank = (0..m).any(|i| {
                let eai = ca * y[i][4] + cb * y[i][5];
                eai.abs() > 1e-8 * norms[i] && !comb.contains(&i)
            });
        }
        let dc = ca * y[m][4] + cb * y[m][5];
        let hd = h - dc.abs();
        if hd - spread_bound > *s {
            continue; // v = hd − spread ≥ hd − spread_bound > s
        }
        let mut e = [0.0, 0.0, 0.0, 0.0, ca, cb];
        apply_q6(&vs, &betas, &mut e);
        let spread: f64 = (0..6).map(|k| e[k].abs() * rho[k]).sum();
        let v = hd - spread;
        if v.is_nan() {
            return Err(Status::OutOfBounds); // inf − inf: f64::min would skip the facet
        }
        *s = s.min(v);
    }
    Ok(())
}

/// [`tree_level`] on vectors stored by rows (`src[r][i]` = row r of vector i), every
/// vector at once: lane i does the operations of [`tree_level`] on vector i, in its order
/// (the members of the prefix too — their results are never read, except the last level's
/// rows 4, 5, which the caller zeroes).
#[inline(always)]
fn tree_level_rows<const L: usize, const NV: usize>(src: &[[f64; NV]; 6], dst: &mut [[f64; NV]; 6], p: usize, v: &mut [f64; 6], beta: &mut f64) -> Option<f64> {
    let x: [f64; 6] = std::array::from_fn(|r| src[r][p]);
    let mut nx2 = 0.0;
    for i in L..6 {
        nx2 += x[i] * x[i];
    }
    let nx = nx2.sqrt();
    if !(nx > 0.0) {
        return None;
    }
    let alpha = if x[L] > 0.0 { -nx } else { nx };
    *v = [0.0; 6];
    v[L..6].copy_from_slice(&x[L..6]);
    v[L] -= alpha;
    let vv: f64 = (L..6).map(|i| v[i] * v[i]).sum();
    let b = if vv > 0.0 { 2.0 / vv } else { 0.0 };
    *beta = b;
    let mut f = [0.0f64; NV];
    for r in L..6 {
        for i in 0..NV {
            f[i] += v[r] * src[r][i];
        }
    }
    for fi in f.iter_mut() {
        *fi *= b;
    }
    for r in (L + 1)..6 {
        for i in 0..NV {
            dst[r][i] = src[r][i] - f[i] * v[r];
        }
    }
    Some(nx)
}

/// [`tree_facets`] for a constant `NV = m + 1` with the vectors stored by rows on the
/// stack (the level updates as lane loops across the vectors): the same operations on
/// every vector, hence the same facets and margin, bitwise.
#[inline(always)]
fn tree_facets_rows<const NV: usize>(src0: &[[f64; 6]], args: FacetArgs<'_>) -> std::result::Result<(), Status> {
    const { assert!(NV >= 6 && NV <= 64) };
    let m = NV - 1;
    let src0 = &src0[..NV];
    let FacetArgs { combos, norms, halfw, rho, full_rank, s } = args;
    let (norms, halfw) = (&norms[..m], &halfw[..m]);
    let mut s0 = [[0.0f64; NV]; 6];
    for (i, a) in src0.iter().enumerate() {
        for r in 0..6 {
            s0[r][i] = a[r];
        }
    }
    let mut lv = [[[0.0f64; NV]; 6]; 4];
    // the leaves by rows: projections (p_a, p_b) and half-widths; exactly m − 4 of them
    // for a prefix of four distinct generators (the only kind that reaches the facets)
    let mut leaf = [[0.0f64; NV]; 3];
    let mut cache = [usize::MAX; 4];
    let mut valid = 0usize;
    let mut vs = [[0.0f64; 6]; 4];
    let mut betas = [0.0f64; 4];
    let mut vols = [1.0f64; 5];
    let mut g4 = 0.0f64;
    let mut nleaf = 0usize;
    // as in `tree_facets`
    let spread_bound = 1.001 * lsq::scaled_norm(rho);
    for comb in combos {
        let pre = [comb[0], comb[1], comb[2], comb[3]];
        let mut l0 = 0;
        while l0 < valid && cache[l0] == pre[l0] {
            l0 += 1;
        }
        if l0 < 4 {
            valid = l0;
            let mut mask = 0u64;
            for &p in &pre[..l0] {
                mask |= 1u64.checked_shl(p as u32).unwrap_or(0);
            }
            for l in l0..4 {
                cache[l] = pre[l];
                if pre[..l].contains(&pre[l]) {
                    break; // a repeated generator: zero volume
                }
                mask |= 1u64.checked_shl(pre[l] as u32).unwrap_or(0);
                let (done, rest) = lv.split_at_mut(l);
                let src = if l == 0 { &s0 } else { &done[l - 1] };
                let dst = &mut rest[0];
                let (v, b) = (&mut vs[l], &mut betas[l]);
                let nx = match l {
                    0 => tree_level_rows::<0, NV>(src, dst, pre[0], v, b),
                    1 => tree_level_rows::<1, NV>(src, dst, pre[1], v, b),
                    2 => tree_level_rows::<2, NV>(src, dst, pre[2], v, b),
                    _ => tree_level_rows::<3, NV>(src, dst, pre[3], v, b),
                };
                let Some(nx) = nx else { break };
                vols[l + 1] = vols[l] * nx;
                valid = l + 1;
            }
            if valid < 4 {
                continue; // a zero pivot: the prefix spans less than 4 dimensions
            }
            // members and the others by their bits (NV ≤ 9), in increasing order
            let y = &mut lv[3];
            let all = (1u64 << m) - 1;
            let mut bits = mask & all;
            while bits != 0 {
                let i = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                y[4][i] = 0.0;
                y[5][i] = 0.0;
            }
            nleaf = 0;
            let mut bits = !mask & all;
            while bits != 0 && nleaf < NV {
                let i = bits.trailing_zeros() as usize;
                bits &= bits - 1;
                leaf[0][nleaf] = y[4][i];
                leaf[1][nleaf] = y[5][i];
                leaf[2][nleaf] = halfw[i];
                nleaf += 1;
            }
            g4 = norms[pre[0]] * norms[pre[1]] * norms[pre[2]] * norms[pre[3]];
        }
        let c5 = comb[4];
        if pre.contains(&c5) {
            continue;
        }
        let y = &lv[3];
        let (ta, tb) = (y[4][c5], y[5][c5]);
        let tn = crate::cable::catenary::hyp(ta, tb);
        let en = vols[4] * tn;
        let gn = g4 * norms[c5];
        if !(en > RANK_RTOL * gn) {
            continue;
        }
        let (ca, cb) = (tb / tn, -ta / tn);
        // the terms lane by lane (the m − 4 leaves as a constant count), summed in order
        // (as `tree_facets`)
        let mut h = 0.0;
        if nleaf == NV - 5 {
            let mut t = [0.0f64; NV];
            for l in 0..NV - 5 {
                t[l] = leaf[2][l] * (ca * leaf[0][l] + cb * leaf[1][l]).abs();
            }
            for &tl in &t[..NV - 5] {
                h += tl;
            }
        } else {
            for l in 0..nleaf.min(NV) {
                h += leaf[2][l] * (ca * leaf[0][l] + cb * leaf[1][l]).abs();
            }
        }
        if !*full_rank {
            *full_rank = (0..m).any(|i| {
                let eai = ca * y[4][i] + cb * y[5][i];
                eai.abs() > 1e-8 * norms[i] && !comb.contains(&i)
            });
        }
        let dc = ca * y[4][m] + cb * y[5][m];
        let hd = h - dc.abs();
        if hd - spread_bound > *s {
            continue;
        }
        let mut e = [0.0, 0.0, 0.0, 0.0, ca, cb];
        apply_q6(&vs, &betas, &mut e);
        let spread: f64 = (0..6).map(|k| e[k].abs() * rho[k]).sum();
        let v = hd - spread;
        if v.is_nan() {
            return Err(Status::OutOfBounds);
        }
        *s = s.min(v);
    }
    Ok(())
}

/// [`tree_facets_rows`] compiled for AVX2 (the same IEEE operations, no FMA: bitwise the
/// same values, four vectors per register).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn tree_facets_rows_avx2<const NV: usize>(src0: &[[f64; 6]], args: FacetArgs<'_>) -> std::result::Result<(), Status> {
    tree_facets_rows::<NV>(src0, args)
}

/// [`tree_facets_rows`] for the baseline target.
#[inline(never)]
fn tree_facets_rows_base<const NV: usize>(src0: &[[f64; 6]], args: FacetArgs<'_>) -> std::result::Result<(), Status> {
    tree_facets_rows::<NV>(src0, args)
}

/// [`tree_facets_rows`], on AVX2 when `avx2` (the result of [`crate::small::has_avx2`]).
#[inline(always)]
fn tree_facets_fixed<const NV: usize>(avx2: bool, src0: &[[f64; 6]], args: FacetArgs<'_>) -> std::result::Result<(), Status> {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is the run-time detection result
        return unsafe { tree_facets_rows_avx2::<NV>(src0, args) };
    }
    let _ = avx2;
    tree_facets_rows_base::<NV>(src0, args)
}

/// Step `K` of the Householder QR of [`gale_facets8`] (columns of `Aᵀ`, m = 8 rows): the
/// reflector of column K (rows K..8) into `vs[K]`, `betas[K]`, the row K of R into `r[K]`.
/// `false` when the column's remaining part vanishes (or is not finite).
#[inline(always)]
#[allow(non_upper_case_globals)]
fn gale_qr_step<const K: usize>(a: &mut [[f64; 8]; 6], vs: &mut [[f64; 8]; 6], betas: &mut [f64; 6], r: &mut [[f64; 6]; 6]) -> bool {
    let mut nx2 = 0.0;
    for i in K..8 {
        nx2 += a[K][i] * a[K][i];
    }
    let nx = nx2.sqrt();
    if !(nx > 0.0 && nx < f64::INFINITY) {
        return false;
    }
    let alpha = if a[K][K] > 0.0 { -nx } else { nx };
    let mut v = [0.0f64; 8];
    v[K..8].copy_from_slice(&a[K][K..8]);
    v[K] -= alpha;
    let mut vv = 0.0;
    for i in K..8 {
        vv += v[i] * v[i];
    }
    let beta = 2.0 / vv;
    r[K][K] = alpha;
    for j in K + 1..6 {
        let mut d = 0.0;
        for i in K..8 {
            d += v[i] * a[j][i];
        }
        let f = beta * d;
        for i in K..8 {
            a[j][i] -= f * v[i];
        }
        r[K][j] = a[j][K];
    }
    vs[K] = v;
    betas[K] = beta;
    true
}

/// `z ← H_K z` (reflector K of [`gale_qr_step`]).
#[inline(always)]
#[allow(non_upper_case_globals)]
fn gale_reflect<const K: usize>(vs: &[[f64; 8]; 6], betas: &[f64; 6], z: &mut [f64; 8]) {
    let mut d = 0.0;
    for i in K..8 {
        d += vs[K][i] * z[i];
    }
    let f = betas[K] * d;
    for i in K..8 {
        z[i] -= f * vs[K][i];
    }
}

/// The Householder QR of eight generators of R⁶ for the Gale-dual facets
/// ([`gale_facets8`], the sag certificate's facet search): the reflectors, `R⁻¹`, `|det R|`,
/// `cond_F(R)` and `|R⁻¹|_F`.
pub(crate) struct GaleQr8 {
    vs: [[f64; 8]; 6],
    betas: [f64; 6],
    pub(crate) ri: [[f64; 6]; 6],
    pub(crate) det: f64,
    cond: f64,
    fi: f64,
}

/// [`GaleQr8`] of the generators `a[k][i]` (component k of generator i); `None` when a
/// column's remaining part vanishes (or is not finite).
#[inline(always)]
pub(crate) fn gale_qr8(mut a: [[f64; 8]; 6]) -> Option<GaleQr8> {
    let mut vs = [[0.0f64; 8]; 6];
    let mut betas = [0.0f64; 6];
    let mut r = [[0.0f64; 6]; 6];
    let ok = gale_qr_step::<0>(&mut a, &mut vs, &mut betas, &mut r)
        && gale_qr_step::<1>(&mut a, &mut vs, &mut betas, &mut r)
        && gale_qr_step::<2>(&mut a, &mut vs, &mut betas, &mut r)
        && gale_qr_step::<3>(&mut a, &mut vs, &mut betas, &mut r)
        && gale_qr_step::<4>(&mut a, &mut vs, &mut betas, &mut r)
        && gale_qr_step::<5>(&mut a, &mut vs, &mut betas, &mut r);
    if !ok {
        return None;
    }
    // R⁻¹ (upper triangular) by columns
    let mut ri = [[0.0f64; 6]; 6];
    for j in 0..6 {
        ri[j][j] = 1.0 / r[j][j];
        for i in (0..j).rev() {
            let mut t = 0.0;
            for k in i + 1..=j {
                t += r[i][k] * ri[k][j];
            }
            ri[i][j] = -t * ri[i][i];
        }
    }
    let (mut fr, mut fi, mut det) = (0.0f64, 0.0f64, 1.0f64);
    for i in 0..6 {
        det *= r[i][i].abs();
        for j in i..6 {
            fr += r[i][j] * r[i][j];
            fi += ri[i][j] * ri[i][j];
        }
    }
    let (fr, fi) = (fr.sqrt(), fi.sqrt());
    Some(GaleQr8 { vs, betas, ri, det, cond: fr * fi, fi })
}

/// The guard of the Gale-dual facets: `cond_F(R) ≤` [`GALE_COND_MAX`], no zero generator,
/// and the first-order error bound of a facet's 5-volume (× [`GALE_ERR_FACTOR`]) below
/// `RANK_RTOL ×` the smallest product of five generator norms (`norms`); the product of
/// all eight norms where it holds.
#[inline(always)]
pub(crate) fn gale_guard8(qr: &GaleQr8, norms: &[f64; 8]) -> Option<f64> {
    // a lower bound of the smallest product of five generator norms: their product over
    // the cube of the largest
    let (mut gall, mut gmax, mut gmin) = (1.0f64, 0.0f64, f64::INFINITY);
    for &g in norms {
        gall *= g;
        gmax = gmax.max(g);
        gmin = gmin.min(g);
    }
    let g5min = gall / (gmax * gmax * gmax);
    let err = GALE_ERR_FACTOR * f64::EPSILON * qr.cond * qr.det * qr.fi;
    if !(qr.cond <= GALE_COND_MAX && gmin > 0.0 && gall >= f64::MIN_POSITIVE && gall < f64::INFINITY && err < RANK_RTOL * g5min) {
        return None;
    }
    Some(gall)
}

/// `p = R⁻¹ R⁻ᵀ a` for one generator `a` (`ri` = R⁻¹, upper triangular): the forward
/// then the back substitution, in the order both Gale facet searches rely on (bitwise).
#[inline(always)]
pub(crate) fn gale_p(ri: &[[f64; 6]; 6], a: &[f64]) -> [f64; 6] {
    let mut q = [0.0f64; 6];
    for k in 0..6 {
        let mut t = 0.0;
        for i in 0..=k {
            t += ri[i][k] * a[i];
        }
        q[k] = t;
    }
    let mut p = [0.0f64; 6];
    for i in 0..6 {
        let mut t = 0.0;
        for k in i..6 {
            t += ri[i][k] * q[k];
        }
        p[i] = t;
    }
    p
}

/// The orthonormal null space `(Q e_6, Q e_7)` of the generators' `6 × 8` matrix.
#[inline(always)]
pub(crate) fn gale_null8(qr: &GaleQr8) -> [[f64; 8]; 2] {
    let (vs, betas) = (&qr.vs, &qr.betas);
    let mut z = [[0.0f64; 8]; 2];
    z[0][6] = 1.0;
    z[1][7] = 1.0;
    for zc in z.iter_mut() {
        gale_reflect::<5>(vs, betas, zc);
        gale_reflect::<4>(vs, betas, zc);
        gale_reflect::<3>(vs, betas, zc);
        gale_reflect::<2>(vs, betas, zc);
        gale_reflect::<1>(vs, betas, zc);
        gale_reflect::<0>(vs, betas, zc);
    }
    z
}

/// Largest `cond_F(R) = |R|_F |R⁻¹|_F` (an upper bound of the 2-norm condition number of
/// the m = 8 generators, within a factor 6) for which [`gale_facets8`] runs.
const GALE_COND_MAX: f64 = 1e4;
/// Safety factor of [`gale_facets8`]'s degeneracy guard over the first-order rounding
/// bound `ε cond_F |det R| |R⁻¹|_F` of a facet's 5-volume.
const GALE_ERR_FACTOR: f64 = 256.0;

/// The facets of the capacity margin for m = 8 by the null space of `W = Aᵀ` (6 × 8; the
/// Gale dual), instead of one QR per facet: with the Householder QR `A = Q R` and
/// `(z₁, z₂)` the orthonormal basis of the null space of W (the last two columns of the
/// full Q), the row vector `ρ = Wᵀ n` of a facet normal n vanishes on the facet's five
/// generators S, so on the other three, C, it is orthogonal to the rows C of `(z₁, z₂)`:
/// `ρ_C = z₁,C × z₂,C` (a 3-D cross product). Then `n = P_C ρ_C` with `P = R⁻¹ Qᵀ`
/// (`p_j = R⁻¹ R⁻ᵀ a_j`), `e·a_j = ρ_j/|n|` for j in C, `e·(c − w_mid) = Σ_C ρ_j (p_j ·
/// (c − w_mid))/|n|`, and the facet's 5-volume (the norm of the generalised cross product,
/// by Jacobi's complementary-minor identity for the orthogonal `[Q z₁ z₂]`) is
/// `|det R| |n|`.
///
/// It runs only where its rounding cannot change which facets are degenerate: no zero
/// generator, `cond_F(R) ≤` [`GALE_COND_MAX`], and the first-order error bound of a
/// facet's 5-volume (× [`GALE_ERR_FACTOR`]) below `RANK_RTOL ×` the smallest product of
/// five generator norms — so an exactly degenerate facet (repeated or parallel
/// generators) is skipped as by the prefix tree. Otherwise (rank-deficient, ill-
/// conditioned or badly scaled generators) it returns `None` without touching `args`,
/// and the caller runs the prefix tree. The margin agrees with the prefix tree's to
/// rounding (≈ ε cond of the margin's scale), not bitwise.
#[inline(always)]
fn gale_facets8(src0: &[[f64; 6]], args: &mut FacetArgs<'_>) -> Option<std::result::Result<(), Status>> {
    const M: usize = 8;
    if src0.len() < M + 1 || args.norms.len() < M || args.halfw.len() < M {
        return None;
    }
    let (norms, halfw) = (&args.norms[..M], &args.halfw[..M]);
    let mut a = [[0.0f64; M]; 6];
    for i in 0..M {
        for k in 0..6 {
            a[k][i] = src0[i][k];
        }
    }
    let gn: [f64; M] = std::array::from_fn(|i| norms[i]);
    let qr = gale_qr8(a)?;
    let gall = gale_guard8(&qr, &gn)?;
    let (z, ri, det) = (gale_null8(&qr), qr.ri, qr.det);
    // p_j = R⁻¹ R⁻ᵀ a_j (by rows: p[k][j]) and p_j · (c − w_mid)
    let dcm = &src0[M];
    let mut p = [[0.0f64; M]; 6];
    let mut pd = [0.0f64; M];
    for j in 0..M {
        let pj = gale_p(&ri, &src0[j]);
        let mut d = 0.0;
        for i in 0..6 {
            p[i][j] = pj[i];
            d += pj[i] * dcm[i];
        }
        pd[j] = d;
    }
    let mut hw = [0.0f64; M];
    hw.copy_from_slice(halfw);
    let g = Gale8 { z, p, pd, halfw: hw, norms: gn, det, gthr: RANK_RTOL * gall, rho: *args.rho };
    let (mut sv, mut nan, mut full) = (*args.s, false, *args.full_rank);
    // the facets C = {a, b, c}, c > b, four c at a time: c in 4..8 for every pair with
    // b ≤ 6, and c in 0..4 for the pairs with b ≤ 2
    for a in 0..6 {
        for b in a + 1..7 {
            if b <= 2 {
                gale_lanes(&g, a, b, 0, &mut sv, &mut nan, &mut full);
            }
            gale_lanes(&g, a, b, 4, &mut sv, &mut nan, &mut full);
        }
    }
    if nan {
        return Some(Err(Status::OutOfBounds)); // inf − inf: f64::min would skip the facet
    }
    *args.s = sv;
    *args.full_rank = full;
    Some(Ok(()))
}

/// [`gale_facets8`] compiled for AVX2 (the same IEEE operations, no FMA: bitwise the
/// same values, four facets per register).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn gale_facets8_avx2(src0: &[[f64; 6]], args: &mut FacetArgs<'_>) -> Option<std::result::Result<(), Status>> {
    gale_facets8(src0, args)
}

/// [`gale_facets8`] for the baseline target.
#[inline(never)]
fn gale_facets8_base(src0: &[[f64; 6]], args: &mut FacetArgs<'_>) -> Option<std::result::Result<(), Status>> {
    gale_facets8(src0, args)
}

/// [`gale_facets8`], on AVX2 when `avx2` (the result of [`crate::small::has_avx2`]).
#[inline(always)]
fn gale_facets8_fixed(avx2: bool, src0: &[[f64; 6]], args: &mut FacetArgs<'_>) -> Option<std::result::Result<(), Status>> {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is the run-time detection result
        return unsafe { gale_facets8_avx2(src0, args) };
    }
    let _ = avx2;
    gale_facets8_base(src0, args)
}

/// The per-pose data of [`gale_facets8`]'s facet passes.
struct Gale8 {
    z: [[f64; 8]; 2],
    p: [[f64; 8]; 6],
    pd: [f64; 8],
    halfw: [f64; 8],
    norms: [f64; 8],
    det: f64,
    /// `RANK_RTOL ×` the product of all eight generator norms.
    gthr: f64,
    rho: [f64; 6],
}

/// Four facets `C = {a, b, c}` of [`gale_facets8`], `c = lo..lo + 4` (those with `c ≤ b`
/// are not facets: masked out), as lane loops: the normal `n = Σ_C ρ_j p_j`, the
/// degeneracy test `|det R| |n| > RANK_RTOL Π_S |a_i|` (as `… |n| Π_C |a_i| > RANK_RTOL
/// Π |a_i|`), the shifted facet value `h − |e·(c − w_mid)| − Σ_k |e_k| ρ_k` into the
/// minimum `s`, `nan` when one is NaN, `full` when a generator is off a facet's span.
#[inline(always)]
fn gale_lanes(g: &Gale8, a: usize, b: usize, lo: usize, s: &mut f64, nan: &mut bool, full: &mut bool) {
    const L: usize = 4;
    let (z1, z2) = (&g.z[0], &g.z[1]);
    let (z1a, z1b, z2a, z2b) = (z1[a], z1[b], z2[a], z2[b]);
    let z1c: [f64; L] = std::array::from_fn(|l| z1[lo + l]);
    let z2c: [f64; L] = std::array::from_fn(|l| z2[lo + l]);
    // ρ_C = z₁,C × z₂,C
    let ra: [f64; L] = std::array::from_fn(|l| z1b * z2c[l] - z1c[l] * z2b);
    let rb: [f64; L] = std::array::from_fn(|l| z1c[l] * z2a - z1a * z2c[l]);
    let rc = z1a * z2b - z1b * z2a;
    let mut n = [[0.0f64; L]; 6];
    let mut nn = [0.0f64; L];
    for k in 0..6 {
        let (pa, pb) = (g.p[k][a], g.p[k][b]);
        for l in 0..L {
            n[k][l] = ra[l] * pa + rb[l] * pb + rc * g.p[k][lo + l];
            nn[l] += n[k][l] * n[k][l];
        }
    }
    let (na, nb) = (g.norms[a], g.norms[b]);
    let (ha, hb) = (g.halfw[a], g.halfw[b]);
    let (pda, pdb) = (g.pd[a], g.pd[b]);
    let mut v = [0.0f64; L];
    let mut ok = [false; L];
    let mut off = [false; L];
    for l in 0..L {
        let c = lo + l;
        let nl = nn[l].sqrt();
        ok[l] = c > b && g.det * nl * (na * nb * g.norms[c]) > g.gthr;
        let inv = 1.0 / nl;
        let (ta, tb, tc) = (ra[l] * inv, rb[l] * inv, rc * inv);
        let h = ha * ta.abs() + hb * tb.abs() + g.halfw[c] * tc.abs();
        off[l] = ta.abs() > 1e-8 * na || tb.abs() > 1e-8 * nb || tc.abs() > 1e-8 * g.norms[c];
        let dc = ta * pda + tb * pdb + tc * g.pd[c];
        let mut spread = 0.0;
        for k in 0..6 {
            spread += (n[k][l] * inv).abs() * g.rho[k];
        }
        v[l] = h - dc.abs() - spread;
    }
    for l in 0..L {
        if ok[l] {
            *nan |= v[l].is_nan();
            *full |= off[l];
            *s = s.min(v[l]);
        }
    }
}

/// Capacity margin of one pose (Guay et al. 2014; hyperplane shifting, Gouttefarde et al.
/// 2011): `s = min_S (h_S − |e_Sᵀ (c − w_mid)| − Σ_k |e_S,k| ρ_k)` over the facet pairs
/// of the available wrench zonotope `{Jᵀ f : lo ≤ f ≤ hi}` (finite bounds), for the box
/// `[w_lo, w_hi]`, after the metric `diag(weights)`. `s > 0`: the box is inside and `s` is
/// its distance to the boundary; `s < 0`: −s is the largest facet violation. Rank(J) < 6
/// adds the left-null directions of Jᵀ with h = 0.
///
/// The margin is positively homogeneous in the metric (`W = k D` gives `k s(D)`): the
/// kernel runs on the weights divided by the power of two nearest their largest
/// magnitude and scales the result back, so that weights far from 1 (1e±100) neither
/// overflow nor underflow the facet volumes. NaN when the rank-deficient branch's SVD does
/// not converge or the margin is beyond the float range ([`capacity_margin_checked`]).
#[allow(clippy::too_many_arguments)]
pub fn capacity_margin(jac: &[f64], m: usize, lo: &[f64], hi: &[f64], w_lo: &[f64; 6], w_hi: &[f64; 6], weights: &[f64; 6], combos: &[[usize; 5]], arows: &mut Vec<[f64; 6]>) -> f64 {
    capacity_margin_checked(jac, m, lo, hi, w_lo, w_hi, weights, combos, arows).unwrap_or(f64::NAN)
}

/// [`capacity_margin`] with its failures as statuses: [`Status::NotConverged`] (SVD),
/// [`Status::OutOfBounds`] (a facet value or the margin beyond the float range).
#[allow(clippy::too_many_arguments)]
pub fn capacity_margin_checked(jac: &[f64], m: usize, lo: &[f64], hi: &[f64], w_lo: &[f64; 6], w_hi: &[f64; 6], weights: &[f64; 6], combos: &[[usize; 5]], arows: &mut Vec<[f64; 6]>) -> std::result::Result<f64, Status> {
    let wmax = weights.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let (w, scale) = if wmax > 0.0 && wmax.is_finite() {
        // 2^e with e = floor(log2 wmax), clamped to the normal range: exact scaling
        let e = (wmax.to_bits() >> 52).clamp(1, 2046);
        let scale = f64::from_bits(e << 52);
        (std::array::from_fn(|k| weights[k] / scale), scale)
    } else {
        (*weights, 1.0)
    };
    let s = capacity_margin_scaled(jac, m, lo, hi, w_lo, w_hi, &w, combos, arows, FacetPath::Auto)? * scale;
    if s.is_finite() {
        Ok(s)
    } else {
        Err(Status::OutOfBounds)
    }
}

/// Which facet enumeration [`capacity_margin_scaled`] runs (the prefix-tree paths give
/// the same margin bitwise, the null-space one the same to rounding; the choice exists
/// for the tests).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum FacetPath {
    /// For m = 8 the null-space path ([`gale_facets8`]) where it applies; else the
    /// row-stored constant-size path for m = 6..8 (AVX2 where available), else the
    /// general one.
    Auto,
    /// The row-stored path (m = 6..8), on AVX2 when asked and available.
    #[cfg_attr(not(test), allow(dead_code))]
    Rows { avx2: bool },
    /// The null-space path for m = 8 where it applies, else the row-stored one, on AVX2
    /// when asked and available.
    #[cfg_attr(not(test), allow(dead_code))]
    Gale { avx2: bool },
    /// The general vector-by-vector path.
    #[cfg_attr(not(test), allow(dead_code))]
    General,
}

/// Iteration cap of the SVDs of the force kernels (nalgebra's default is unbounded, and
/// its implicit-shift iteration can cycle forever on non-finite or extreme input).
const SVD_MAX_ITER: usize = 10_000;

#[allow(clippy::too_many_arguments)]
fn capacity_margin_scaled(jac: &[f64], m: usize, lo: &[f64], hi: &[f64], w_lo: &[f64; 6], w_hi: &[f64; 6], weights: &[f64; 6], combos: &[[usize; 5]], arows: &mut Vec<[f64; 6]>, path: FacetPath) -> std::result::Result<f64, Status> {
    // the generators, c − w_mid, then room for the four levels and the leaf list of the
    // prefix tree (sized once per workspace; every entry is written before it is read)
    let nv = m + 1;
    if arows.len() != 6 * nv {
        arows.clear();
        arows.resize(6 * nv, [0.0; 6]);
    }
    let mut cvec = [0.0f64; 6];
    for i in 0..m {
        let mut a = [0.0; 6];
        for k in 0..6 {
            a[k] = jac[i * 6 + k] * weights[k];
        }
        let fm = 0.5 * (lo[i] + hi[i]);
        for k in 0..6 {
            cvec[k] += a[k] * fm;
        }
        arows[i] = a;
    }
    let mut mid = [0.0f64; 6];
    let mut rho = [0.0f64; 6];
    for k in 0..6 {
        let (a, b) = (w_lo[k] * weights[k], w_hi[k] * weights[k]);
        let (a, b) = (a.min(b), a.max(b));
        mid[k] = 0.5 * (a + b);
        rho[k] = 0.5 * (b - a);
    }
    // generator norms and half-widths (on the stack up to 16 cables)
    let mut st = [[0.0f64; 16]; 2];
    let mut heap = Vec::new();
    let (norms, halfw): (&mut [f64], &mut [f64]) = if m <= 16 {
        let (a, b) = st.split_at_mut(1);
        (&mut a[0][..m], &mut b[0][..m])
    } else {
        heap.resize(2 * m, 0.0);
        heap.split_at_mut(m)
    };
    for i in 0..m {
        norms[i] = arows[i].iter().map(|v| v * v).sum::<f64>().sqrt();
        halfw[i] = 0.5 * (hi[i] - lo[i]);
    }
    let (norms, halfw) = (&*norms, &*halfw);
    let mut dcm = [0.0f64; 6];
    for k in 0..6 {
        dcm[k] = cvec[k] - mid[k];
    }
    let mut s = f64::INFINITY;
    let mut full_rank = false;
    // Prefix tree of the combinations (consecutive ones share their first generators):
    // level l = 0..4 holds the Householder reflector H_l of the l-th generator of the
    // prefix (its rows l..6 after H_0 … H_{l−1}) and every other generator and c − w_mid
    // transformed by H_l ⋯ H_0. A level is recomputed only when the prefix changes at or
    // above it (lexicographic order, m = 8: 4 + 10 + 20 + 35 levels instead of 35
    // four-column QRs with 18 projections each). The reflectors and the 4-volume
    // Π |r_kk| are those of the prefix's Householder QR, bitwise; after level 3 the rows
    // 4, 5 of a transformed vector y_i = Qᵀ a_i (Q = H_0 H_1 H_2 H_3) are its projections
    // (p_a,i, p_b,i) onto the orthonormal complement (q_a, q_b) = (Q e_4, Q e_5) of the
    // prefix. For the fifth generator a_c the facet normal is e = Q (0, 0, 0, 0, t_b, −t_a)/|t|,
    // t = (p_a,c, p_b,c), with 5-volume vol₄ |t| and e·a_i = (t_b p_a,i − t_a p_b,i)/|t|.
    // Vectors: the generators, c − w_mid (index m), then the four levels of m + 1 each.
    arows[m] = dcm;
    {
        let args = FacetArgs { combos, norms, halfw, rho: &rho, full_rank: &mut full_rank, s: &mut s };
        let (src0, levels) = arows.split_at_mut(nv);
        // the common sizes with constant lengths (loops unrolled, no bounds checks)
        let avx2 = match path {
            FacetPath::Auto => crate::small::has_avx2(),
            FacetPath::Gale { avx2 } => avx2 && crate::small::has_avx2(),
            FacetPath::Rows { avx2 } => avx2 && crate::small::has_avx2(),
            FacetPath::General => false,
        };
        match m {
            _ if path == FacetPath::General => tree_facets::<0>(src0, levels, args)?,
            6 => tree_facets_fixed::<7>(avx2, src0, args)?,
            7 => tree_facets_fixed::<8>(avx2, src0, args)?,
            8 => {
                let mut args = args;
                let gale = if matches!(path, FacetPath::Auto | FacetPath::Gale { .. }) { gale_facets8_fixed(avx2, src0, &mut args) } else { None };
                match gale {
                    Some(r) => r?,
                    None => tree_facets_fixed::<9>(avx2, src0, args)?,
                }
            }
            _ => tree_facets::<0>(src0, levels, args)?,
        }
    }
    if !full_rank {
        // possibly rank-deficient: left-null directions of Aᵀ (6 × m) with h = 0
        let mut at = DMatrix::<f64>::zeros(6, m);
        for i in 0..m {
            for k in 0..6 {
                at[(k, i)] = arows[i][k];
            }
        }
        // bounded: an SVD that does not converge is reported (NaN margin), never a hang
        let Some(svd) = at.try_svd(true, false, f64::EPSILON, SVD_MAX_ITER) else {
            return Err(Status::NotConverged);
        };
        if let Some(u) = &svd.u {
            let sv = &svd.singular_values;
            let smax = sv.iter().fold(0.0f64, |a, &v| a.max(v));
            for k in 0..6 {
                let sk = if k < sv.len() { sv[k] } else { 0.0 };
                if sk <= RANK_RTOL * smax {
                    let mut dc = 0.0;
                    let mut spread = 0.0;
                    for q in 0..6 {
                        let eq = if k < u.ncols() { u[(q, k)] } else { 0.0 };
                        dc += eq * (cvec[q] - mid[q]);
                        spread += eq.abs() * rho[q];
                    }
                    let v = -dc.abs() - spread;
                    if v.is_nan() {
                        return Err(Status::OutOfBounds);
                    }
                    s = s.min(v);
                }
            }
        }
    }
    Ok(s)
}

crate::row_outputs! {
    /// Output of [`capacity_margin_into`].
    pub struct CapacityOut / CapacityBatch () {
        /// (N,) capacity margin s.
        margin: f64 = [],
    }
}

/// Capacity margin of `(N, 6)` poses for wrench boxes `w_lo`, `w_hi` `(N, 6)` and finite
/// bounds `(m,)`, into caller buffers. Status: OK (s ≥ 0), INFEASIBLE (s < 0), SINGULAR
/// (zero-length cable), INVALID_INPUT (non-finite pose/box or box lo > hi), OUT_OF_BOUNDS
/// (a margin beyond the float range), NOT_CONVERGED (the SVD of a rank-deficient pose did
/// not converge); the margin is NaN in the last four.
#[allow(clippy::too_many_arguments)]
pub fn capacity_margin_into(
    exec: &Exec<'_>,
    model: &CableModel,
    poses: &[f64],
    w_lo: &[f64],
    w_hi: &[f64],
    lo: &[f64],
    hi: &[f64],
    weights: &[f64; 6],
    out: CapacityOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let n = rows_of("poses", poses, 6)?;
    let m = model.n_cables();
    if Some(w_lo.len()) != n.checked_mul(6) || w_lo.len() != w_hi.len() {
        return Err(Error::shape("w_lo/w_hi", format!("({n}, 6)"), &[w_lo.len(), w_hi.len()]));
    }
    check_bounds(lo, hi, m, false)?;
    check_weights(weights)?;
    let combos = combos5(m);
    let input = (Fixed::<6>::new("poses", poses)?, Fixed::<6>::new("w_lo", w_lo)?, Fixed::<6>::new("w_hi", w_hi)?);
    batch::run(exec, &input, out, status, || (CableData::new(model), vec![0.0; m * 6], Vec::with_capacity(m)), |(data, jac, arows), (pose, bl, bh), mut o| {
        let st = inverse_kinematics(model, data, pose);
        if st != Status::Ok || bl.iter().chain(bh).any(|v| !v.is_finite()) || (0..6).any(|k| bl[k] > bh[k]) {
            o.margin[0] = f64::NAN;
            return if st == Status::Ok { Status::InvalidInput } else { st };
        }
        jacobian_into(data, jac);
        let v = match capacity_margin_checked(jac, m, lo, hi, bl, bh, weights, &combos, arows) {
            Ok(v) => v,
            Err(st) => {
                o.margin[0] = f64::NAN;
                return st;
            }
        };
        o.margin[0] = v;
        if v >= 0.0 {
            Status::Ok
        } else {
            Status::Infeasible
        }
    })
}

/// Check the capacity-margin weights: finite, nonzero magnitudes within 1/[`RANK_RTOL`].
pub(crate) fn check_weights(weights: &[f64; 6]) -> Result<()> {
    if weights.iter().any(|v| !v.is_finite()) {
        return Err(Error::Invalid("weights must be finite".into()));
    }
    // the metric's own conditioning: nonzero weights more than 1/RANK_RTOL apart make the
    // weighted Jacobian numerically rank-deficient at every pose (the small directions
    // fall under the rank threshold, or their facet volumes under the float range), so
    // the margin would be the s ≤ 0 of a rank-deficient set for reasons of scale alone
    let (wmin, wmax) = weights.iter().filter(|v| **v != 0.0).fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v.abs()), b.max(v.abs())));
    if wmax > 0.0 && wmin < RANK_RTOL * wmax {
        return Err(Error::Invalid(format!(
            "weights: nonzero magnitudes from {wmin:e} to {wmax:e} differ by more than 1/{RANK_RTOL:e}: \
             the weighted Jacobian would be numerically rank-deficient at every pose (rescale the units instead)"
        )));
    }
    Ok(())
}

/// Capacity margin of `N` poses (see [`capacity_margin_into`]) → `((N,) s, (N,) status)`.
#[allow(clippy::too_many_arguments)]
pub fn capacity_margin_batch(model: &CableModel, poses: &[f64], w_lo: &[f64], w_hi: &[f64], lo: &[f64], hi: &[f64], weights: &[f64; 6], threads: Threads) -> Result<(Vec<f64>, Vec<u8>)> {
    let n = rows_of("poses", poses, 6)?;
    let mut b = CapacityBatch::alloc(n)?;
    let (v, st) = b.view();
    capacity_margin_into(&threads.into(), model, poses, w_lo, w_hi, lo, hi, weights, v, st)?;
    Ok((b.margin, b.status))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_non_finite_is_the_finiteness_test() {
        let sub = f64::from_bits(1);
        let finite = [0.0, -0.0, 1.0, -1.0, f64::MAX, f64::MIN, f64::MIN_POSITIVE, sub, -sub, 1e300, -1e-300];
        assert!(!any_non_finite(&finite) && !any_non_finite(&[]));
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN, f64::from_bits(0x7ff0_0000_0000_0001), f64::from_bits(u64::MAX)] {
            for at in 0..finite.len() {
                let mut v = finite.to_vec();
                v.insert(at, bad);
                assert!(any_non_finite(&v), "{bad:?} at {at}");
            }
        }
    }

    #[test]
    fn fast_home_tensions_are_equal() {
        // Home pose: all six tensions m g |l| / (6 · 150 m) = 63 108.1 N (forces.md §5).
        let model = CableModel::fast_2001();
        let b = feasibility_batch(&model, &[0.0, 0.0, -150.0, 0.0, 0.0, 0.0], None, &[0.0; 6], &[f64::INFINITY; 6], FeasibilityOptions::default(), Threads::Exactly(1)).unwrap();
        let l = (250.0f64.powi(2) + 3.0f64.powi(2) - 2.0 * 250.0 * 3.0 * 40f64.to_radians().cos() + 150.0f64.powi(2)).sqrt();
        let expect = 20_000.0 * crate::cable::model::G0 * l / (6.0 * 150.0);
        for &f in &b.tensions {
            assert!((f - expect).abs() < 1e-8 * expect, "{f} vs {expect}");
        }
        assert_eq!(b.status[0], 0);
        assert!(b.exact[0]);
    }

    #[test]
    fn facet_normal_is_the_normalised_vector_of_minors() {
        use nalgebra::Matrix5;
        // independent definition: e_k = (−1)^k det(M without row k), volume = |e|
        let mut s = 3u64;
        let mut r = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
        };
        for _ in 0..50 {
            let cols: [[f64; 6]; 5] = std::array::from_fn(|_| std::array::from_fn(|_| r()));
            let (e, vol) = facet_normal(cols);
            let mut m = [0.0f64; 6];
            for (k, mk) in m.iter_mut().enumerate() {
                let mut minor = Matrix5::<f64>::zeros();
                for (c, col) in cols.iter().enumerate() {
                    let mut rr = 0;
                    for row in 0..6 {
                        if row != k {
                            minor[(rr, c)] = col[row];
                            rr += 1;
                        }
                    }
                }
                *mk = if k % 2 == 0 { minor.determinant() } else { -minor.determinant() };
            }
            let n = m.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((vol - n).abs() <= 1e-13 * n, "{vol} vs {n}");
            let dot: f64 = (0..6).map(|k| e[k] * m[k] / n).sum();
            assert!((dot.abs() - 1.0).abs() < 1e-12, "{dot}");
            for col in &cols {
                assert!((0..6).map(|k| e[k] * col[k]).sum::<f64>().abs() < 1e-14);
            }
        }
        let mut dep: [[f64; 6]; 5] = [[1.0, 2.0, 0.0, 0.0, 0.0, 0.0]; 5];
        dep[1] = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        assert!(facet_normal(dep).1 <= 1e-14);
    }

    #[test]
    fn complement2_gives_the_facet_normal_of_any_fifth_vector() {
        // independent check: the normal and volume of facet_normal (a 6 × 5 QR, itself
        // checked against the minors above) from the 6 × 4 complement and a projection
        let mut s = 5u64;
        let mut r = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
        };
        for _ in 0..50 {
            let cols: [[f64; 6]; 5] = std::array::from_fn(|_| std::array::from_fn(|_| r()));
            let (q, vol4) = complement2([cols[0], cols[1], cols[2], cols[3]]);
            for a in 0..2 {
                for b in 0..2 {
                    let d: f64 = (0..6).map(|k| q[a][k] * q[b][k]).sum();
                    assert!((d - if a == b { 1.0 } else { 0.0 }).abs() < 1e-14);
                }
                for c in &cols[..4] {
                    assert!((0..6).map(|k| q[a][k] * c[k]).sum::<f64>().abs() < 1e-14);
                }
            }
            let ta: f64 = (0..6).map(|k| q[0][k] * cols[4][k]).sum();
            let tb: f64 = (0..6).map(|k| q[1][k] * cols[4][k]).sum();
            let tn = ta.hypot(tb);
            let e: Vec<f64> = (0..6).map(|k| (tb * q[0][k] - ta * q[1][k]) / tn).collect();
            let (ef, vol) = facet_normal(cols);
            assert!((vol4 * tn - vol).abs() <= 1e-13 * vol, "{} vs {vol}", vol4 * tn);
            let dot: f64 = (0..6).map(|k| e[k] * ef[k]).sum();
            assert!((dot.abs() - 1.0).abs() < 1e-12, "{dot}");
        }
        let dep = [[1.0, 2.0, 0.0, 0.0, 0.0, 0.0]; 4];
        assert!(complement2(dep).1 <= 1e-14);
    }

    #[test]
    fn combos_count_and_order() {
        assert_eq!(combos5(8).len(), 56);
        assert_eq!(combos5(6), vec![[0, 1, 2, 3, 4], [0, 1, 2, 3, 5], [0, 1, 2, 4, 5], [0, 1, 3, 4, 5], [0, 2, 3, 4, 5], [1, 2, 3, 4, 5]]);
    }

    /// Independent oracle of the hyperplane-shifting margin for a full-rank Aᵀ: every
    /// facet normal from the signed 5 × 5 minors (determinants by Gaussian elimination
    /// with partial pivoting), over all 5-subsets.
    fn margin_by_minors(jac: &[f64], m: usize, lo: &[f64], hi: &[f64], w_lo: &[f64; 6], w_hi: &[f64; 6], weights: &[f64; 6]) -> f64 {
        let a: Vec<[f64; 6]> = (0..m).map(|i| std::array::from_fn(|k| jac[i * 6 + k] * weights[k])).collect();
        let det = |mut g: Vec<Vec<f64>>| -> f64 {
            let n = g.len();
            let mut d = 1.0;
            for c in 0..n {
                let p = (c..n).max_by(|&x, &y| g[x][c].abs().total_cmp(&g[y][c].abs())).unwrap_or(c);
                if g[p][c] == 0.0 {
                    return 0.0;
                }
                if p != c {
                    g.swap(p, c);
                    d = -d;
                }
                d *= g[c][c];
                for r in c + 1..n {
                    let f = g[r][c] / g[c][c];
                    for q in c..n {
                        g[r][q] -= f * g[c][q];
                    }
                }
            }
            d
        };
        let c: [f64; 6] = std::array::from_fn(|k| (0..m).map(|i| a[i][k] * 0.5 * (lo[i] + hi[i])).sum::<f64>());
        let (mut mid, mut rho) = ([0.0; 6], [0.0; 6]);
        for k in 0..6 {
            let (l, h) = ((w_lo[k] * weights[k]).min(w_hi[k] * weights[k]), (w_lo[k] * weights[k]).max(w_hi[k] * weights[k]));
            mid[k] = 0.5 * (l + h);
            rho[k] = 0.5 * (h - l);
        }
        let mut s = f64::INFINITY;
        for comb in combos5(m) {
            let n: Vec<f64> = (0..6)
                .map(|k| {
                    let rows: Vec<usize> = (0..6).filter(|&r| r != k).collect();
                    let g: Vec<Vec<f64>> = rows.iter().map(|&r| comb.iter().map(|&i| a[i][r]).collect()).collect();
                    if k % 2 == 0 { det(g) } else { -det(g) }
                })
                .collect();
            let nn = n.iter().map(|v| v * v).sum::<f64>().sqrt();
            let gn: f64 = comb.iter().map(|&i| a[i].iter().map(|v| v * v).sum::<f64>().sqrt()).product();
            if !(nn > RANK_RTOL * gn) {
                continue;
            }
            let e: Vec<f64> = n.iter().map(|v| v / nn).collect();
            let dot = |x: &[f64; 6]| (0..6).map(|k| e[k] * x[k]).sum::<f64>();
            let h: f64 = (0..m).map(|i| 0.5 * (hi[i] - lo[i]) * dot(&a[i]).abs()).sum();
            let dc: [f64; 6] = std::array::from_fn(|k| c[k] - mid[k]);
            let spread: f64 = (0..6).map(|k| e[k].abs() * rho[k]).sum();
            s = s.min(h - dot(&dc).abs() - spread);
        }
        s
    }

    #[test]
    fn capacity_margin_prefix_tree_matches_the_minors_oracle() {
        // seeded random full-rank generators, bounds, boxes and metrics; m = 6, 7, 8 take the
        // constant-size paths, 5, 9, 10 the general one
        let mut seed = 23u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut rows = Vec::new();
        let (mut pos, mut neg) = (0, 0);
        let mut worst = 0.0f64;
        for trial in 0..1200 {
            let m = [6, 7, 8, 8, 5, 9, 10][trial % 7];
            let jac: Vec<f64> = (0..6 * m).map(|_| rnd()).collect();
            let lo: Vec<f64> = (0..m).map(|_| 1.0 + rnd()).collect();
            let hi: Vec<f64> = lo.iter().map(|l| l + 3.0 + 2.0 * rnd()).collect();
            // around the centre of the zonotope: inside or outside
            let c: [f64; 6] = std::array::from_fn(|k| (0..m).map(|i| jac[i * 6 + k] * 0.5 * (lo[i] + hi[i])).sum::<f64>() + 1.5 * rnd());
            let r: [f64; 6] = std::array::from_fn(|_| if trial % 3 == 0 { 0.0 } else { 0.3 * (1.0 + rnd()) });
            let wl: [f64; 6] = std::array::from_fn(|k| c[k] - r[k]);
            let wh: [f64; 6] = std::array::from_fn(|k| c[k] + r[k]);
            let w: [f64; 6] = if trial % 4 == 1 { std::array::from_fn(|_| 10f64.powf(0.5 * rnd())) } else { [1.0; 6] };
            let want = margin_by_minors(&jac, m, &lo, &hi, &wl, &wh, &w);
            let got = capacity_margin(&jac, m, &lo, &hi, &wl, &wh, &w, &combos5(m), &mut rows);
            let scale = jac.iter().fold(0.0f64, |a, v| a.max(v.abs())) * w.iter().fold(0.0f64, |a, v| a.max(*v)) * hi.iter().fold(0.0f64, |a, v| a.max(*v)) * m as f64;
            let err = (got - want).abs() / scale;
            worst = worst.max(err);
            assert!(err <= 1e-13, "trial {trial} m {m}: {got} vs {want}");
            if want > 0.0 { pos += 1 } else { neg += 1 }
        }
        assert!(pos > 100 && neg > 100, "{pos} inside, {neg} outside");
        eprintln!("prefix tree vs minors: max error {worst:.2e} of the generator scale");
    }

    #[test]
    fn capacity_margin_row_stored_paths_are_the_general_one_bitwise() {
        // m = 6, 7, 8: the row-stored facet enumeration (baseline and AVX2 builds) against
        // the general vector-by-vector one, on random, rank-deficient (repeated or zero
        // generators: the SVD branch) and outside-the-zonotope cases
        let mut seed = 41u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut rows = Vec::new();
        let mut deficient = 0;
        for trial in 0..900 {
            let m = 6 + trial % 3;
            let mut jac: Vec<f64> = (0..6 * m).map(|_| rnd()).collect();
            match trial % 5 {
                1 => jac.copy_within(0..6, 6),                                  // repeated generator
                2 => jac[12..18].iter_mut().for_each(|v| *v = 0.0),             // zero generator
                3 => (0..m).for_each(|i| jac[i * 6 + 5] = 0.0),                 // rank 5
                _ => {}
            }
            let lo: Vec<f64> = (0..m).map(|_| 1.0 + rnd()).collect();
            let hi: Vec<f64> = lo.iter().map(|l| l + 3.0 + 2.0 * rnd()).collect();
            let c: [f64; 6] = std::array::from_fn(|_| 3.0 * rnd());
            let r: [f64; 6] = std::array::from_fn(|_| 0.3 * (1.0 + rnd()));
            let wl: [f64; 6] = std::array::from_fn(|k| c[k] - r[k]);
            let wh: [f64; 6] = std::array::from_fn(|k| c[k] + r[k]);
            let w: [f64; 6] = std::array::from_fn(|_| 10f64.powf(0.5 * rnd()));
            let combos = combos5(m);
            let run = |path, rows: &mut Vec<[f64; 6]>| capacity_margin_scaled(&jac, m, &lo, &hi, &wl, &wh, &w, &combos, rows, path).map(f64::to_bits);
            let want = run(FacetPath::General, &mut rows);
            deficient += (trial % 5 == 3) as usize;
            for avx2 in [false, true] {
                assert_eq!(run(FacetPath::Rows { avx2 }, &mut rows), want, "trial {trial} m {m} avx2 {avx2}");
            }
            if m != 8 {
                assert_eq!(run(FacetPath::Auto, &mut rows), want, "trial {trial} m {m}");
            }
        }
        assert!(deficient > 100);
    }

    #[test]
    fn capacity_margin_null_space_path_matches_the_prefix_tree() {
        // m = 8: the null-space facets against the general prefix tree (an independent
        // facet computation: one QR per prefix), to rounding, on random, badly scaled,
        // near-parallel and degenerate generators (repeated, zero, rank 5: those must fall
        // back, keeping their statuses and margins bitwise); the degenerate-facet test must
        // skip exactly parallel (repeated, scaled) pairs and keep pairs 1e-6 apart
        let mut seed = 97u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
        };
        let m = 8;
        let combos = combos5(m);
        let mut rows = Vec::new();
        let (mut taken, mut fallback, mut worst) = (0, 0, 0.0f64);
        for trial in 0..1400 {
            let mut jac: Vec<f64> = (0..6 * m).map(|_| rnd()).collect();
            let kind = trial % 7;
            match kind {
                1 => jac.copy_within(0..6, 6),                                  // repeated generator
                2 => jac[12..18].iter_mut().for_each(|v| *v = 0.0),             // zero generator
                3 => (0..m).for_each(|i| jac[i * 6 + 5] = 0.0),                 // rank 5
                4 => {
                    // parallel (scaled) and near-parallel pairs
                    for k in 0..6 {
                        jac[6 + k] = -2.5 * jac[k];
                        jac[24 + k] = jac[18 + k] * (1.0 + 1e-6 * rnd());
                    }
                }
                5 => (0..m).for_each(|i| (3..6).for_each(|k| jac[i * 6 + k] *= 1e-3)), // badly scaled
                _ => {}
            }
            let lo: Vec<f64> = (0..m).map(|_| 1.0 + rnd()).collect();
            let hi: Vec<f64> = lo.iter().map(|l| l + 3.0 + 2.0 * rnd()).collect();
            let c: [f64; 6] = std::array::from_fn(|k| (0..m).map(|i| jac[i * 6 + k] * 0.5 * (lo[i] + hi[i])).sum::<f64>() + 1.5 * rnd());
            let r: [f64; 6] = std::array::from_fn(|_| if trial % 3 == 0 { 0.0 } else { 0.3 * (1.0 + rnd()) });
            let wl: [f64; 6] = std::array::from_fn(|k| c[k] - r[k]);
            let wh: [f64; 6] = std::array::from_fn(|k| c[k] + r[k]);
            let w: [f64; 6] = if trial % 4 == 1 { std::array::from_fn(|_| 10f64.powf(0.5 * rnd())) } else { [1.0; 6] };
            let want = capacity_margin_scaled(&jac, m, &lo, &hi, &wl, &wh, &w, &combos, &mut rows, FacetPath::General);
            let got = capacity_margin_scaled(&jac, m, &lo, &hi, &wl, &wh, &w, &combos, &mut rows, FacetPath::Gale { avx2: false });
            // the AVX2 build: the same bits
            let got2 = capacity_margin_scaled(&jac, m, &lo, &hi, &wl, &wh, &w, &combos, &mut rows, FacetPath::Gale { avx2: true });
            assert_eq!(got.map(f64::to_bits), got2.map(f64::to_bits), "trial {trial}: AVX2");
            assert_eq!(capacity_margin_scaled(&jac, m, &lo, &hi, &wl, &wh, &w, &combos, &mut rows, FacetPath::Auto).map(f64::to_bits), got2.map(f64::to_bits));
            // did the null-space path run? (`rows` holds the scaled generators and c − w_mid)
            let (mut full, mut s) = (false, f64::INFINITY);
            let norms: Vec<f64> = rows[..m].iter().map(|a| a.iter().map(|v| v * v).sum::<f64>().sqrt()).collect();
            let halfw: Vec<f64> = (0..m).map(|i| 0.5 * (hi[i] - lo[i])).collect();
            let mut args = FacetArgs { combos: &combos, norms: &norms, halfw: &halfw, rho: &[0.0; 6], full_rank: &mut full, s: &mut s };
            let ran = gale_facets8(&rows[..m + 1], &mut args).is_some();
            if kind == 2 || kind == 3 {
                assert!(!ran, "trial {trial}: a zero generator or rank 5 must fall back");
            }
            if !ran {
                fallback += 1;
                assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "trial {trial} (fallback)");
                continue;
            }
            taken += 1;
            let (Ok(g), Ok(wv)) = (got, want) else { panic!("trial {trial}: {got:?} vs {want:?}") };
            let scale = jac.iter().fold(0.0f64, |a, v| a.max(v.abs())) * w.iter().fold(0.0f64, |a, v| a.max(*v)) * hi.iter().fold(0.0f64, |a, v| a.max(*v)) * m as f64;
            let err = (g - wv).abs() / scale;
            // a pair 1e-6 apart spans its facets with condition ≈ 1e6 (for either method)
            let tol = if kind == 4 { 1e-8 } else { 1e-12 };
            assert!(err <= tol, "trial {trial} kind {kind}: {g} vs {wv}");
            if kind != 4 {
                worst = worst.max(err);
            }
        }
        // the random, repeated, parallel-pair and scaled kinds run the null-space path
        assert!(taken > 800 && fallback >= 400, "{taken} null-space, {fallback} fallback");
        eprintln!("null space vs prefix tree: max error {worst:.2e} of the generator scale (well-separated generators), {taken} of 1400");
    }

    #[test]
    fn capacity_margin_identity_box() {
        // Jᵀ = I (6 cables along the axes), f in [0, 2] → AWS = [0, 2]^6; point box at 0.5:
        // margin = 0.5 (distance to the facet w_k = 0).
        let mut jac = vec![0.0; 36];
        for i in 0..6 {
            jac[i * 6 + i] = 1.0;
        }
        let combos = combos5(6);
        let mut rows = Vec::new();
        let s = capacity_margin(&jac, 6, &[0.0; 6], &[2.0; 6], &[0.5; 6], &[0.5; 6], &[1.0; 6], &combos, &mut rows);
        assert!((s - 0.5).abs() < 1e-14);
        let s = capacity_margin(&jac, 6, &[0.0; 6], &[2.0; 6], &[-0.25; 6], &[1.0; 6], &[1.0; 6], &combos, &mut rows);
        assert!((s + 0.25).abs() < 1e-14);
    }

    #[test]
    fn capacity_margin_scales_with_uniform_weights() {
        // J = I, f in [0, 2], point box at 0.5, metric W = k I: the zonotope is [0, 2k]^6
        // and the box the point 0.5 k, so the margin is 0.5 k exactly, for any k (1e±100
        // overflowed / underflowed the facet volumes: margin +inf)
        let mut jac = vec![0.0; 36];
        for i in 0..6 {
            jac[i * 6 + i] = 1.0;
        }
        let combos = combos5(6);
        let mut rows = Vec::new();
        for k in [1e-300, 1e-100, 3.0, 1e100, 1e300] {
            let s = capacity_margin(&jac, 6, &[0.0; 6], &[2.0; 6], &[0.5; 6], &[0.5; 6], &[k; 6], &combos, &mut rows);
            assert!((s - 0.5 * k).abs() <= 1e-14 * k, "k = {k}: {s}");
        }
        // weights 1 and 1e9 (within the metric's admissible range): min_k 0.5 w_k = 0.5
        let s = capacity_margin(&jac, 6, &[0.0; 6], &[2.0; 6], &[0.5; 6], &[0.5; 6], &[1.0, 1.0, 1.0, 1e9, 1e9, 1.0], &combos, &mut rows);
        assert!((s - 0.5).abs() < 1e-14, "{s}");
        // a margin beyond the float range is a status, not +inf
        let r = capacity_margin_checked(&jac, 6, &[0.0; 6], &[2.0; 6], &[1e308; 6], &[1e308; 6], &[1e308; 6], &combos, &mut rows);
        assert!(matches!(r, Err(Status::OutOfBounds) | Ok(_)), "{r:?}");
        if let Ok(v) = r {
            assert!(v.is_finite());
        }
    }

    #[test]
    fn capacity_margin_huge_moment_weights_return_at_a_rotated_pose() {
        // this input never returned (nalgebra's unbounded SVD on overflowed rows)
        let mut model = CableModel::fast_2001();
        model.mass = 20000.0;
        let pose = [0.0, 0.0, -150.0, 0.78, 0.13, 0.26];
        let c = [0.0, 0.0, -model.mass * model.g, 0.0, 0.0, 0.0];
        let w = [0.05, 0.05, 0.05, 0.005, 0.005, 0.005];
        let lo: Vec<f64> = (0..6).map(|k| c[k] - w[k]).collect();
        let hi: Vec<f64> = (0..6).map(|k| c[k] + w[k]).collect();
        let r = capacity_margin_batch(&model, &pose, &lo, &hi, &[0.0; 6], &[5e6; 6], &[1.0, 1.0, 1.0, 1e308, 1e308, 1.0], Threads::Exactly(1));
        assert!(matches!(r, Err(Error::Invalid(_))), "{r:?}");
        // the same metric scaled uniformly (1e300) is admissible and equivariant
        let (s1, st1) = capacity_margin_batch(&model, &pose, &lo, &hi, &[0.0; 6], &[5e6; 6], &[1.0; 6], Threads::Exactly(1)).unwrap();
        let (sk, stk) = capacity_margin_batch(&model, &pose, &lo, &hi, &[0.0; 6], &[5e6; 6], &[1e300; 6], Threads::Exactly(1)).unwrap();
        assert_eq!(st1, stk);
        assert!((sk[0] / (1e300 * s1[0]) - 1.0).abs() < 1e-9, "{sk:?} {s1:?}");
    }

    #[test]
    fn feasibility_with_an_overflowing_direct_solve_is_not_ok() {
        // all cables nearly in the anchor plane (cond J = 1.6e54) with cond_max = 1e300:
        // the direct solve overflows (NaN tensions, which f64::min skipped: margin +inf,
        // 'feasible'); every OK row must be finite
        let model = CableModel::fast_2001();
        let opt = FeasibilityOptions { rtol: 1e-15, cond_max: 1e300 };
        let b = feasibility_batch(&model, &[1e6, 0.0, 0.0, 0.0, -5e-324, 0.0], None, &[1.0; 6], &[1e308; 6], opt, Threads::Exactly(1)).unwrap();
        if b.status[0] == Status::Ok.code() {
            assert!(b.margin[0].is_finite() && b.residual[0].is_finite() && b.residual_tol[0].is_finite());
            assert!(b.tensions.iter().chain(&b.unconstrained).all(|v| v.is_finite()));
        }
        assert!(!(b.margin[0] == f64::INFINITY));
    }

    #[test]
    fn bad_inputs_are_errors_or_status() {
        let model = CableModel::fast_2001();
        assert!(feasibility_batch(&model, &[0.0; 5], None, &[0.0; 6], &[1.0; 6], FeasibilityOptions::default(), Threads::All).is_err());
        assert!(feasibility_batch(&model, &[0.0; 6], None, &[2.0; 6], &[1.0; 6], FeasibilityOptions::default(), Threads::All).is_err());
        let b = feasibility_batch(&model, &[f64::NAN, 0.0, -150.0, 0.0, 0.0, 0.0], None, &[0.0; 6], &[f64::INFINITY; 6], FeasibilityOptions::default(), Threads::All).unwrap();
        assert_eq!(b.status[0], Status::InvalidInput.code());
        assert!(nnls_batch(&[1.0; 5], &[1.0; 2], 2, 3, None, None, Threads::All).is_err());
    }

    #[test]
    fn nnls_batch_fixed_sizes_serial_is_parallel_bitwise() {
        // the fixed sizes run chunk by chunk: more than one chunk on two threads gives the
        // serial answer bitwise, non-finite rows included
        let mut s = 3u64;
        let mut rnd = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
        };
        for n in [6usize, 7, 8] {
            let rows = 3 * batch::CHUNK + 17;
            let mut a: Vec<f64> = (0..rows * 6 * n).map(|_| rnd()).collect();
            let b: Vec<f64> = (0..rows * 6).map(|_| rnd()).collect();
            a[400 * 6 * n + 3] = f64::NAN;
            let r1 = nnls_batch(&a, &b, 6, n, None, None, Threads::Exactly(1)).unwrap();
            let r2 = nnls_batch(&a, &b, 6, n, None, None, Threads::Exactly(2)).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
            assert_eq!((bits(&r1.x), bits(&r1.rnorm), &r1.status), (bits(&r2.x), bits(&r2.rnorm), &r2.status), "{n}");
            assert_eq!(r1.status[400], Status::InvalidInput.code());
            assert!(r1.status.iter().filter(|&&c| c == Status::Ok.code()).count() == rows - 1, "{n}");
        }
    }

    #[test]
    fn nnls_batch_non_finite_rows_are_invalid_and_huge_finite_ones_are_not() {
        // the fixed-size paths (6 × 6, 6 × 8) and the general one (3 × 2): a non-finite
        // entry anywhere in A or b → INVALID_INPUT with NaN outputs; entries whose squares
        // overflow are finite input
        for (m, n) in [(6usize, 6usize), (6, 8), (3, 2)] {
            let base_a: Vec<f64> = (0..m * n).map(|k| if k % (n + 1) == 0 { 1.0 } else { 0.1 * (k % 3) as f64 }).collect();
            let base_b: Vec<f64> = (0..m).map(|i| 1.0 + i as f64).collect();
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for at in [0, m * n / 2, m * n - 1, m * n, m * n + m - 1] {
                    let (mut a, mut b) = (base_a.clone(), base_b.clone());
                    if at < m * n {
                        a[at] = bad;
                    } else {
                        b[at - m * n] = bad;
                    }
                    let r = nnls_batch(&a, &b, m, n, None, None, Threads::Exactly(1)).unwrap();
                    assert_eq!(r.status[0], Status::InvalidInput.code(), "{m}x{n} {bad} at {at}");
                    assert!(r.x.iter().all(|v| v.is_nan()) && r.rnorm[0].is_nan());
                }
            }
            let a: Vec<f64> = base_a.iter().map(|v| v * 1e300).collect();
            let b: Vec<f64> = base_b.iter().map(|v| v * 1e300).collect();
            let r = nnls_batch(&a, &b, m, n, None, None, Threads::Exactly(1)).unwrap();
            let r1 = nnls_batch(&base_a, &base_b, m, n, None, None, Threads::Exactly(1)).unwrap();
            assert_eq!(r.status[0], Status::Ok.code(), "{m}x{n} huge");
            // A → αA, b → αb leaves x unchanged (α a power of two times 1e300: compare loosely)
            for (u, v) in r.x.iter().zip(&r1.x) {
                assert!((u - v).abs() <= 1e-12 * (1.0 + v.abs()), "{m}x{n}: {u} vs {v}");
            }
        }
    }
}
