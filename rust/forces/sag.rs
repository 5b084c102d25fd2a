//! Sag-aware statics of the platform: force feasibility, tension distribution and capacity
//! margin with catenary (inextensible or elastic) cables, m ≥ 6 (derivation in
//! `docs/derivations/sag_statics.md`).
//!
//! With a heavy cable the force it exerts on the platform is not along the chord: for a
//! cable whose shape through its two fixed ends is the catenary of horizontal tension H
//! the platform-end force is `f = −H e + V(H) ẑ` (`statics.rs` convention), of magnitude
//! `T_p(H)`. Its unit direction `d = (H e − V ẑ)/T_p` replaces the chord direction `u` in
//! the structure matrix, which becomes load dependent: `W(H)ᵀ t = w` with `t = T_p`.
//!
//! Tension limits hold at both ends ([`crate::cable::statics::cable_status_code`]): with
//! `δ = T_base − T_p` (= −q h for the inextensible catenary) the platform-end tension must
//! lie in `[f_min − min(δ, 0), f_max − max(δ, 0)]`. Cables are kept on the taut branch
//! `u = q s/(2H) ≤ U_MAX` (the platform tension has a minimum over H; below it a
//! catenary through the two ends needs *more* tension): `T_p(H_floor)` is a further lower
//! bound.
//!
//! Method: fixed point on the horizontal tensions. Start from the straight-cable
//! tensions; at each iterate the shapes give `W`, the bounds and the ratio `H/T_p`; the
//! straight-cable kernel (feasibility BVLS/direct, tension distribution, or the
//! minimum-distance closed form for the capacity margin's operating point) is re-solved
//! with them and `H ← t · H/T_p`. Stops when the relative change of H is ≤ `tol`;
//! `max_iter` iterates without that (or a stall, [`stalls`]): NOT_CONVERGED, unless the
//! infeasibility certificate (`sag/cert.rs`, inextensible catenary, tried after `CERT_AT`
//! (20) iterations and again where the accelerated pass ends without a fixed point) proves
//! that no admissible tensions exist: INFEASIBLE. `Cables::Straight` never enters this
//! module (the callers keep the straight kernels, bitwise unchanged).

mod cert;

use super::lsq::{bvls, LsqWork};
use super::tension::{min_norm_direct, min_norm_tensions, tension_row, TdInputs, TdMethod, TdOptions, TdOutcome, TdRow, TensionWork};
use super::{capacity_margin_checked, check_bounds, combos5, force_feasibility, poses_and_wrenches, row_wrench, FeasWork, Feasibility, FeasibilityOptions, Verdict, NO_VERDICT};
use crate::batch::{self, rows_of, Done, Exec, Fixed, Threads};
use crate::cable::catenary::{catenary_from_h, elastic_endpoint, elastic_jacobian, hyp, CableState};
use crate::cable::kinematics::{inverse_kinematics, CableData};
use crate::cable::CableModel;
use crate::error::{Error, Result};
use crate::small::max_abs;
use crate::status::Status;
use nalgebra::Vector3;

/// Cable model of the sag-aware statics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cables {
    /// Massless straight cables (the straight kernels).
    Straight,
    /// Inextensible catenary.
    Catenary,
    /// Elastic catenary (Irvine) with the model's EA.
    Elastic,
}

impl Cables {
    /// `"straight" | "catenary" | "elastic"`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "straight" => Ok(Cables::Straight),
            "catenary" => Ok(Cables::Catenary),
            "elastic" => Ok(Cables::Elastic),
            _ => Err(Error::Invalid(format!("cables must be 'straight', 'catenary' or 'elastic', got {s:?}"))),
        }
    }
}

/// Largest catenary parameter `u = q s/(2H)` allowed (the taut branch; the platform
/// tension of a level span is smallest at u ≈ 1.2).
pub const U_MAX: f64 = 1.0;

/// Iterations after which the fixed-point update is halved (damped).
const DAMP_AFTER: usize = 40;

/// Options of the fixed point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagOptions {
    /// Relative change of H at which the fixed point stops (default 1e-10).
    pub tol: f64,
    /// Iteration cap (default 200).
    pub max_iter: usize,
}

impl Default for SagOptions {
    fn default() -> Self {
        SagOptions { tol: 1e-10, max_iter: 200 }
    }
}

/// Check the model and options for a sag-aware solve.
pub fn check_sag(model: &CableModel, cables: Cables, opt: &SagOptions) -> Result<()> {
    if cables == Cables::Elastic && model.ea.is_none() {
        return Err(Error::Invalid("cables='elastic' needs the cable stiffness EA (the robot is inextensible)".into()));
    }
    if !(opt.tol > 0.0 && opt.tol < 1.0) {
        return Err(Error::Invalid(format!("tol must be in (0, 1), got {}", opt.tol)));
    }
    if opt.max_iter == 0 || opt.max_iter > 100_000 {
        return Err(Error::Invalid(format!("max_iter must be in 1..=100000, got {}", opt.max_iter)));
    }
    Ok(())
}

/// End forces `(V, V_base, length)` of the inextensible catenary with horizontal tension H
/// through (0, 0) and (s, h): the same operations as [`catenary_from_h`] (bitwise the same
/// values) without its shape parameters; `None` where that function has no finite answer.
#[inline]
fn end_forces(s: f64, h: f64, big_h: f64, q: f64) -> Option<(f64, f64, f64)> {
    crate::cable::catenary::catenary_end_forces(s, h, big_h, q)
}

/// Platform-end shape of one cable through fixed ends (span s > 0, height h of the
/// platform end) at horizontal tension H: `(V, V_base)` (forces on the platform / base,
/// + up). Elastic: the unstretched length `l0` (in: guess, out: solution) adjusts so that
/// the Irvine catenary with H ends at (s, h). `None`: no such shape in doubles.
pub fn cable_end(cables: Cables, s: f64, h: f64, big_h: f64, q: f64, ea: f64, l0: &mut f64) -> Option<(f64, f64)> {
    let (cv, cvb, clen) = end_forces(s, h, big_h, q)?;
    if cables != Cables::Elastic || !ea.is_finite() {
        *l0 = clen;
        return Some((cv, cvb));
    }
    let c = catenary_from_h(s, h, big_h, q);
    if !matches!(c.state, CableState::Ok | CableState::Drooping | CableState::Taut) {
        return None;
    }
    // Newton on (V, L0): elastic_endpoint(H, V, L0) = (s, h), from the inextensible shape
    // (or the previous L0 when it is a sensible guess)
    let mut v = c.v;
    let mut l = if l0.is_finite() && *l0 > 0.0 { *l0 } else { c.length / (1.0 + c.t_platform / ea) };
    let scale = c.chord;
    for _ in 0..60 {
        let (se, he) = elastic_endpoint(big_h, v, l, q, ea);
        let (r0, r1) = (se - s, he - h);
        if !(r0.is_finite() && r1.is_finite()) {
            return None;
        }
        let jac = elastic_jacobian(big_h, v, l, q, ea);
        let (a, b, cc, d) = (jac[0][1], jac[0][2], jac[1][1], jac[1][2]);
        let det = a * d - b * cc;
        if !(det.is_finite() && det != 0.0) {
            return None;
        }
        let dv = -(d * r0 - b * r1) / det;
        let dl = -(-cc * r0 + a * r1) / det;
        v += dv;
        l += dl;
        if !(l > 0.0) {
            return None;
        }
        if r0.hypot(r1) <= 4.0 * f64::EPSILON * scale || dl.abs() <= 4.0 * f64::EPSILON * l && dv.abs() <= 4.0 * f64::EPSILON * big_h.hypot(v) {
            *l0 = l;
            return Some((v, -v - q * l));
        }
    }
    let (se, he) = elastic_endpoint(big_h, v, l, q, ea);
    if (se - s).hypot(he - h) <= 1e-10 * scale {
        *l0 = l;
        Some((v, -v - q * l))
    } else {
        None
    }
}

/// Scratch and per-pose state of the sag-aware solves.
#[derive(Debug, Clone)]
pub struct SagWork {
    data: CableData,
    q: Vec<f64>,
    ea: Vec<f64>,
    s: Vec<f64>,
    h: Vec<f64>,
    e: Vec<Vector3<f64>>,
    /// Horizontal tensions H [N].
    pub big_h: Vec<f64>,
    h_floor: Vec<f64>,
    t_floor: Vec<f64>,
    l0: Vec<f64>,
    /// Platform-end tensions T_p(H) [N].
    pub tp: Vec<f64>,
    /// Base-end tensions [N].
    pub tb: Vec<f64>,
    /// Structure matrix rows `[d_i; R b_i × d_i]` (row-major m × 6).
    pub jac: Vec<f64>,
    /// Effective bounds of the platform-end tension.
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    t: Vec<f64>,
    straight: Vec<f64>,
    feas: FeasWork,
    tw: TensionWork,
    cert: cert::CertWork,
    combos: Vec<[usize; 5]>,
    aa: Anderson,
    /// Scratch of the Feasibility / Tension steps (no allocation per iteration).
    step: StepWork,
}

/// History of the Anderson acceleration of the fixed point `H ← g(H)` (depth
/// [`AA_DEPTH`]): the last iterates `x_j` and their images `g(x_j)`, newest first.
#[derive(Debug, Clone)]
struct Anderson {
    x: Vec<Vec<f64>>,
    g: Vec<Vec<f64>>,
    /// Residuals `f_j = g(x_j) − x_j` and their max-norms.
    f: Vec<Vec<f64>>,
    fnorm: Vec<f64>,
    len: usize,
    /// Scratch of the fixed point: g(H) and the next iterate.
    gx: Vec<f64>,
    nx: Vec<f64>,
}

/// Depth of the Anderson acceleration (differences kept).
const AA_DEPTH: usize = 2;

impl Anderson {
    fn new(m: usize) -> Self {
        let h = || vec![vec![0.0; m]; AA_DEPTH + 1];
        Anderson { x: h(), g: h(), f: h(), fnorm: vec![0.0; AA_DEPTH + 1], len: 0, gx: vec![0.0; m], nx: vec![0.0; m] }
    }

    /// Push `(x, g(x))` and return in `out` the next iterate: Anderson's
    /// `g_k − ΔG γ` with `γ = argmin ‖f_k − ΔF γ‖₂` (`f = g − x`, differences to the older
    /// entries), or plain `g_k` when the history is short, the residual grew (the
    /// history restarts) or the small least-squares system is ill-conditioned.
    fn next(&mut self, x: &[f64], g: &[f64], out: &mut [f64]) {
        let m = x.len();
        let fnorm = g.iter().zip(x).fold(0.0f64, |s, (g, x)| s.max((g - x).abs()));
        if self.len > 0 && fnorm > self.fnorm[0] {
            self.len = 0;
        }
        // shift the history, newest at 0 (a rotation by adjacent swaps)
        for j in (1..=AA_DEPTH).rev() {
            self.x.swap(j - 1, j);
            self.g.swap(j - 1, j);
            self.f.swap(j - 1, j);
            self.fnorm.swap(j - 1, j);
        }
        self.x[0].copy_from_slice(x);
        self.g[0].copy_from_slice(g);
        for ((f, g), x) in self.f[0].iter_mut().zip(g).zip(x) {
            *f = g - x;
        }
        self.fnorm[0] = fnorm;
        self.len = (self.len + 1).min(AA_DEPTH + 1);
        out.copy_from_slice(g);
        let n = self.len - 1;
        if n == 0 {
            return;
        }
        // normal equations of min ‖f_0 − Σ_j γ_j (f_0 − f_j)‖ (n ≤ 2 unknowns)
        // (the residuals as stored: the same differences `g − x` as computed afresh)
        let mut a = [[0.0f64; AA_DEPTH]; AA_DEPTH];
        let mut b = [0.0f64; AA_DEPTH];
        let f = &self.f;
        for i in 0..m {
            let f0 = f[0][i];
            let mut d = [0.0f64; AA_DEPTH];
            for (r, dr) in d.iter_mut().enumerate().take(n) {
                *dr = f0 - f[r + 1][i];
            }
            for r in 0..n {
                b[r] += d[r] * f0;
                for c in 0..n {
                    a[r][c] += d[r] * d[c];
                }
            }
        }
        let gamma = if n == 1 {
            if !(a[0][0] > 0.0) {
                return;
            }
            [b[0] / a[0][0], 0.0]
        } else {
            let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
            if !(det.abs() > 1e-12 * a[0][0] * a[1][1]) || !(a[0][0] > 0.0) {
                // nearly dependent differences: use the newest one only
                if !(a[0][0] > 0.0) {
                    return;
                }
                [b[0] / a[0][0], 0.0]
            } else {
                [(b[0] * a[1][1] - b[1] * a[0][1]) / det, (a[0][0] * b[1] - a[1][0] * b[0]) / det]
            }
        };
        if !gamma.iter().all(|v| v.is_finite()) {
            return;
        }
        for i in 0..m {
            let mut v = self.g[0][i];
            for (j, gm) in gamma.iter().enumerate().take(n) {
                v -= gm * (self.g[0][i] - self.g[j + 1][i]);
            }
            out[i] = v;
        }
    }
}

impl SagWork {
    /// Scratch sized for `model`.
    pub fn new(model: &CableModel) -> Self {
        let m = model.n_cables();
        let z = vec![0.0; m];
        SagWork {
            data: CableData::new(model),
            q: model.cable_mass.iter().map(|r| r * model.g).collect(),
            ea: model.ea.clone().unwrap_or_else(|| vec![f64::INFINITY; m]),
            s: z.clone(),
            h: z.clone(),
            e: vec![Vector3::zeros(); m],
            big_h: z.clone(),
            h_floor: z.clone(),
            t_floor: z.clone(),
            l0: z.clone(),
            tp: z.clone(),
            tb: z.clone(),
            jac: vec![0.0; 6 * m],
            lo: z.clone(),
            hi: z.clone(),
            t: z.clone(),
            straight: vec![0.0; 6 * m],
            feas: FeasWork::default(),
            tw: TensionWork::new(m),
            aa: Anderson::new(m),
            cert: cert::CertWork::default(),
            combos: Vec::new(),
            step: StepWork::new(m),
        }
    }

    fn m(&self) -> usize {
        self.s.len()
    }
}

/// What the fixed point re-solves at each iterate.
#[derive(Debug, Clone, Copy)]
enum Step<'a> {
    /// Force feasibility (direct `W⁻ᵀ w` for m = 6, else the BVLS/NNLS tensions).
    Feasibility(FeasibilityOptions),
    /// Tension distribution (falls back to the feasibility tensions while it fails).
    Tension(&'a TdOptions),
    /// Operating point of the capacity margin: `min ‖t − t_m‖` subject to `Wᵀ t = w`.
    MinDistance,
}

/// Result of the fixed point of one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SagPoint {
    pub status: Status,
    pub converged: bool,
    pub iterations: u32,
    /// `max_i |t_i − T_p(H_i)|` of the last solve [N].
    pub consistency: f64,
    /// Not converged, but certified INFEASIBLE (`status` Infeasible): no admissible
    /// tensions of the catenary cables balance the wrench (capacity margin: some wrench of
    /// the box), whatever their sag (`cert.rs`, derivation §6).
    pub certified: bool,
}

/// Geometry of a pose; the straight Jacobian goes to `ws.straight`.
fn setup(model: &CableModel, ws: &mut SagWork, pose: &[f64; 6], cables: Cables) -> Status {
    let st = inverse_kinematics(model, &mut ws.data, pose);
    if st != Status::Ok {
        return st;
    }
    let m = ws.m();
    for i in 0..m {
        let l = ws.data.l[i];
        let s = l.x.hypot(l.y);
        if !(s > 1e-12 * ws.data.lengths[i]) {
            return Status::Singular; // a vertical cable has no catenary plane
        }
        ws.s[i] = s;
        ws.h[i] = l.z;
        ws.e[i] = Vector3::new(l.x / s, l.y / s, 0.0);
        let u = ws.data.u[i];
        let c = ws.data.rb[i].cross(&u);
        ws.straight[6 * i..6 * i + 6].copy_from_slice(&[u.x, u.y, u.z, c.x, c.y, c.z]);
        // taut-branch floor of H and the platform tension there
        let hf = if ws.q[i] != 0.0 { (ws.q[i] * s / (2.0 * U_MAX)).abs() } else { 0.0 };
        ws.h_floor[i] = hf;
        ws.l0[i] = f64::NAN;
        if hf > 0.0 {
            let mut l0 = f64::NAN;
            match cable_end(cables, s, l.z, hf, ws.q[i], ws.ea[i], &mut l0) {
                Some((v, _)) => ws.t_floor[i] = hf.hypot(v),
                None => return Status::Singular,
            }
        } else {
            ws.t_floor[i] = 0.0;
        }
    }
    Status::Ok
}

/// Shapes at the current H: structure matrix, platform/base tensions and effective
/// bounds. `false` if a shape does not exist in doubles.
fn shapes(model: &CableModel, ws: &mut SagWork, cables: Cables, flo: &[f64], fhi: &[f64]) -> bool {
    let _ = model;
    for i in 0..ws.m() {
        let hh = ws.big_h[i];
        let mut l0 = ws.l0[i];
        let Some((v, vb)) = cable_end(cables, ws.s[i], ws.h[i], hh, ws.q[i], ws.ea[i], &mut l0) else {
            return false;
        };
        ws.l0[i] = l0;
        let tp = hyp(hh, v);
        let tb = hyp(hh, vb);
        if !(tp.is_finite() && tb.is_finite() && tp > 0.0) {
            return false;
        }
        ws.tp[i] = tp;
        ws.tb[i] = tb;
        let d = (hh * ws.e[i] - Vector3::new(0.0, 0.0, v)) / tp;
        let c = ws.data.rb[i].cross(&d);
        ws.jac[6 * i..6 * i + 6].copy_from_slice(&[d.x, d.y, d.z, c.x, c.y, c.z]);
        let delta = tb - tp;
        ws.lo[i] = (flo[i] - delta.min(0.0)).max(ws.t_floor[i]);
        ws.hi[i] = fhi[i] - delta.max(0.0);
    }
    true
}

/// Scratch of the Feasibility and Tension steps and of [`regularized_lsq`], sized once
/// per workspace.
#[derive(Debug, Clone)]
struct StepWork {
    /// The tension-distribution inputs (bounds and mid-range rewritten each iteration).
    inp: TdInputs,
    /// The kernel's tensions.
    f: Vec<f64>,
    /// [`regularized_lsq`]'s column-major `(6 + m) × m` matrix, right-hand side, bounds.
    a: Vec<f64>,
    b: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    lsq: LsqWork,
}

impl StepWork {
    fn new(m: usize) -> Self {
        let z = vec![0.0; m];
        let inp = TdInputs { m, lo: z.clone(), hi: z.clone(), fm: z.clone(), opt: TdOptions::default() };
        StepWork { inp, f: z.clone(), a: vec![0.0; (6 + m) * m], b: vec![0.0; 6 + m], lo: z.clone(), hi: z, lsq: LsqWork::default() }
    }
}

/// `inp ← (m, ws.lo, ws.hi, (lo + hi)/2, opt)` in place (the values the fresh inputs had).
fn fill_inputs(inp: &mut TdInputs, lo: &[f64], hi: &[f64], opt: TdOptions) {
    inp.m = lo.len();
    inp.lo.clear();
    inp.lo.extend_from_slice(lo);
    inp.hi.clear();
    inp.hi.extend_from_slice(hi);
    inp.fm.clear();
    inp.fm.extend(lo.iter().zip(hi).map(|(l, h)| 0.5 * (l + h)));
    inp.opt = opt;
}

/// Bounds usable by the kernels (`lo ≤ hi`): an empty interval is collapsed to its lower
/// end; returns the largest emptiness `max(lo − hi)` (> 0: some cable has no admissible
/// tension at this shape).
fn collapse(ws: &mut SagWork) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for i in 0..ws.m() {
        worst = worst.max(ws.lo[i] - ws.hi[i]);
        if ws.hi[i] < ws.lo[i] {
            ws.hi[i] = ws.lo[i];
        }
    }
    worst
}

/// One kernel solve on the current shapes into `ws.t`; returns the feasibility result
/// (Feasibility step) and the tension-distribution row (Tension step).
fn solve_step(ws: &mut SagWork, step: Step<'_>, w: &[f64; 6], last: bool) -> (Option<Feasibility>, Option<TdRow>) {
    let m = ws.m();
    match step {
        Step::Feasibility(opt) => {
            // m > 6 with finite bounds: iterate on the unique least-deviation tensions
            // (continuous in W, so the fixed point is well defined); the verdict is that
            // of the feasibility kernel on the final shapes
            if m > 6 && ws.hi.iter().all(|v| v.is_finite()) {
                let td = TdOptions { method: TdMethod::Qp, fallback: None, rtol: opt.rtol };
                let sw = &mut ws.step;
                fill_inputs(&mut sw.inp, &ws.lo, &ws.hi, td);
                sw.f.resize(m, 0.0);
                sw.f.fill(0.0);
                let row = tension_row(&sw.inp, &mut ws.tw, &ws.jac, w, &mut sw.f);
                if row.outcome.success() && sw.f.iter().all(|x| x.is_finite()) {
                    ws.t.copy_from_slice(&sw.f);
                    if !last {
                        return (None, None);
                    }
                    let r = force_feasibility(&ws.jac, m, w, &ws.lo, &ws.hi, opt, &mut ws.feas);
                    return (Some(r), None);
                }
            }
            let r = if last || m == 6 { Some(force_feasibility(&ws.jac, m, w, &ws.lo, &ws.hi, opt, &mut ws.feas)) } else { None };
            match &r {
                Some(r) if m == 6 && r.unconstrained.iter().all(|x| x.is_finite()) => ws.t.copy_from_slice(&r.unconstrained),
                _ => regularized_lsq(ws, w),
            }
            (r, None)
        }
        Step::Tension(opt) => {
            let sw = &mut ws.step;
            fill_inputs(&mut sw.inp, &ws.lo, &ws.hi, *opt);
            if !opt.method.needs_finite_bounds() {
                sw.inp.fm.iter_mut().for_each(|v| if !v.is_finite() { *v = f64::NAN });
            }
            sw.f.resize(m, 0.0);
            sw.f.fill(0.0);
            let row = tension_row(&sw.inp, &mut ws.tw, &ws.jac, w, &mut sw.f);
            if row.outcome.success() && sw.f.iter().all(|x| x.is_finite()) {
                ws.t.copy_from_slice(&sw.f);
            } else {
                regularized_lsq(ws, w);
            }
            (None, Some(row))
        }
        Step::MinDistance => {
            // t = t_m + pinv(Wᵀ)(w − Wᵀ t_m)
            let mut rhs = *w;
            for i in 0..m {
                let tm = 0.5 * (ws.lo[i] + ws.hi[i]);
                for k in 0..6 {
                    rhs[k] -= ws.jac[6 * i + k] * tm;
                }
            }
            // six cables: Wᵀ is square, the unique solution by the stack LU; the QR's
            // minimum-norm solution (with its rank threshold) where the LU solution is
            // large against ‖rhs‖ / ‖W‖ (W ill-conditioned: cond ≳ 1e10) or singular
            let direct = if m == 6 {
                let a: [[f64; 6]; 6] = std::array::from_fn(|k| std::array::from_fn(|i| ws.jac[6 * i + k]));
                let (wn, rn) = (max_abs(&ws.jac), max_abs(&rhs));
                crate::small::solve6(a, rhs).filter(|x| {
                    let xn = max_abs(x);
                    xn.is_finite() && xn * wn <= LU_GROWTH * rn
                })
            } else {
                None
            };
            match direct {
                Some(x) => ws.t[..6].copy_from_slice(&x),
                None => {
                    // seven / eight cables: the same QR on stack arrays where it solves
                    // directly (bitwise the general path), else the general path
                    let done = match m {
                        7 => min_norm_direct::<7>(&ws.jac, &rhs, &mut ws.t),
                        8 => min_norm_direct::<8>(&ws.jac, &rhs, &mut ws.t),
                        _ => false,
                    };
                    if !done {
                        min_norm_tensions(&ws.jac, m, &rhs, &mut ws.t, &mut ws.tw);
                    }
                }
            }
            for i in 0..m {
                ws.t[i] += 0.5 * (ws.lo[i] + ws.hi[i]);
            }
            (None, None)
        }
    }
}

/// Largest `‖t‖ ‖W‖ / ‖rhs‖` (∞-norms) for which the six-cable minimum-distance step keeps
/// the LU solution (it is bounded by a multiple of cond(W)).
const LU_GROWTH: f64 = 1e10;

/// Relative weight of the mid-range regularisation of [`regularized_lsq`].
const REG: f64 = 1e-6;

/// Bounded least squares `min ‖Wᵀ t − w‖² + ε ‖t − t_m‖²` (ε = [`REG`] times the squared
/// scale of W) into `ws.t`: unique and continuous in W, so the fixed point stays defined
/// where no bounded tensions balance the wrench (the verdict is decided on the final
/// shapes by the feasibility kernel).
fn regularized_lsq(ws: &mut SagWork, w: &[f64; 6]) {
    let m = ws.m();
    let rows = 6 + m;
    let scale = ws.jac.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(f64::MIN_POSITIVE);
    let eps = REG.sqrt() * scale;
    let sw = &mut ws.step;
    let (a, b, lo, hi) = (&mut sw.a, &mut sw.b, &mut sw.lo, &mut sw.hi);
    a.clear();
    a.resize(rows * m, 0.0);
    b.clear();
    b.resize(rows, 0.0);
    b[..6].copy_from_slice(w);
    lo.clear();
    lo.extend_from_slice(&ws.lo);
    hi.clear();
    hi.extend_from_slice(&ws.hi);
    for c in 0..m {
        a[c * rows..c * rows + 6].copy_from_slice(&ws.jac[6 * c..6 * c + 6]);
        a[c * rows + 6 + c] = eps;
        let tm = if hi[c].is_finite() { 0.5 * (lo[c] + hi[c]) } else { lo[c] };
        b[6 + c] = eps * tm;
        if !hi[c].is_finite() {
            hi[c] = f64::INFINITY;
        }
        lo[c] = lo[c].min(hi[c]);
    }
    bvls(a, rows, m, b, lo, hi, &mut ws.t, None, None, &mut sw.lsq);
}

/// The fixed point of one pose (after [`setup`]); leaves the converged shapes in `ws`.
///
/// `cert`: the half-widths of the wrench box about `w` for the infeasibility certificate
/// (zeros: the wrench `w` itself), tried after `CERT_AT` (20) iterations without
/// convergence and again where the accelerated pass ends without a fixed point (its budget
/// or a stall), before the relaxed pass (inextensible catenary only); None: no certificate.
#[allow(clippy::too_many_arguments)]
fn fixed_point(model: &CableModel, ws: &mut SagWork, cables: Cables, step: Step<'_>, w: &[f64; 6], flo: &[f64], fhi: &[f64], opt: &SagOptions, cert: Option<&[f64; 6]>) -> (SagPoint, Option<Feasibility>, Option<TdRow>) {
    let cert = cert.filter(|_| cables == Cables::Catenary);
    // the stall test may end the accelerated pass early only where the relaxed pass does not
    // depend on where it ended (the inextensible catenary; the elastic shapes warm-start
    // their Newton from the last unstretched lengths)
    let stall = if cables == Cables::Catenary { Some(STALL_ACCELERATED) } else { None };
    let (first, exhausted) = fixed_point_relaxed(model, ws, cables, step, w, flo, fhi, opt, None, cert, stall);
    if first.0.converged || first.0.certified || !exhausted {
        return first;
    }
    let it0 = first.0.iterations;
    if let Some(half) = cert {
        // the accelerated pass ended without a fixed point (budget or stall): the
        // certificate once more, on the directions of its last iterate (those of the
        // straight start failed at CERT_AT and do not depend on the iterate)
        if cert::certify(ws, w, half, flo, fhi, false) {
            return (SagPoint { status: Status::Infeasible, converged: false, iterations: it0, consistency: f64::NAN, certified: true }, None, None);
        }
    }
    // the accelerated / half-damped map oscillates where the fixed point is repelling
    // (an 8-cable pose near the feasibility boundary: a cable's tension swings through
    // zero from one iterate to the next); the same fixed point by an under-relaxed map
    // `H ← H + ω (g(H) − H)`, ω = 0.2, from the straight start again
    let (mut second, _) = fixed_point_relaxed(model, ws, cables, step, w, flo, fhi, opt, Some(RELAX), None, Some(STALL_RELAXED));
    second.0.iterations += it0;
    second
}

/// Window (iterations) of the stall test of the fixed point.
const STALL_WINDOW: usize = 20;

/// First iteration of the stall test in the accelerated pass: 80 iterations into its
/// half-damped phase (which starts after [`DAMP_AFTER`]); a pass of the test corpora
/// plateaued for 60 of them (three windows) before it converged.
const STALL_ACCELERATED: usize = 120;

/// First iteration of the stall test in the relaxed pass (its first two windows).
const STALL_RELAXED: usize = 40;

/// Factor over the tolerance by which the extrapolated change must miss it for a stall.
const STALL_SAFETY: f64 = 100.0;

/// Stall test at the end of a window of [`STALL_WINDOW`] iterations (iteration `k`):
/// `b` the smallest relative change of H in this window, `a` in the previous one. A stall
/// when the change did not shrink (`b ≥ a`), or when shrinking by `b/a` per window for the
/// remaining `max_iter − k` iterations still leaves it above `STALL_SAFETY · tol`: at its
/// observed rate the pass cannot converge within its budget.
fn stalls(a: f64, b: f64, k: usize, opt: &SagOptions) -> bool {
    if !(b < a) {
        return true;
    }
    let left = opt.max_iter.saturating_sub(k) as f64 / STALL_WINDOW as f64;
    b * (b / a).powf(left) > STALL_SAFETY * opt.tol
}

/// Iterations without convergence after which the infeasibility certificate is tried.
const CERT_AT: usize = 20;

/// Under-relaxation factor of the fixed point's fallback.
const RELAX: f64 = 0.2;

/// The fixed point from the straight start: Anderson-accelerated, then half-damped after
/// [`DAMP_AFTER`] iterations (`relax` None), or under-relaxed by `relax` throughout.
/// `stall`: end the pass early (from that iteration on, at the ends of the windows of
/// [`STALL_WINDOW`] iterations) when [`stalls`] says it cannot converge within its budget. The flag returned: the pass ran out of
/// iterations or stalled (not converged, not certified, no failed shape or step).
#[allow(clippy::too_many_arguments)]
fn fixed_point_relaxed(model: &CableModel, ws: &mut SagWork, cables: Cables, step: Step<'_>, w: &[f64; 6], flo: &[f64], fhi: &[f64], opt: &SagOptions, relax: Option<f64>, cert: Option<&[f64; 6]>, stall: Option<usize>) -> ((SagPoint, Option<Feasibility>, Option<TdRow>), bool) {
    let m = ws.m();
    // straight start: tensions of the straight kernel, H = t s/|l|
    ws.jac.copy_from_slice(&ws.straight);
    for i in 0..m {
        ws.lo[i] = flo[i].max(ws.t_floor[i]);
        ws.hi[i] = fhi[i].max(ws.lo[i]);
    }
    // six cables: the straight tensions that also carry half of each cable's weight at
    // its platform anchor (the first-order catenary: the platform-end force is the chord
    // force plus −q|l|/2 ẑ), ≈ 2 fewer iterations on FAST (10.7 → 8.4 on the benchmark's
    // poses; the converged margins within the fixed point's tolerance). m > 6 keeps the
    // plain straight start: there the start selects among the clamped fixed points of
    // infeasible poses (docs/derivations/sag_statics.md), and the iteration gain is small.
    let mut w0 = *w;
    if m == 6 {
        for i in 0..m {
            let hw = 0.5 * ws.q[i] * ws.data.lengths[i];
            let r = ws.data.rb[i];
            w0[2] -= hw;
            w0[3] -= r.y * hw;
            w0[4] += r.x * hw;
        }
    }
    solve_step(ws, step, &w0, false);
    for i in 0..m {
        let t = ws.t[i];
        let t = if t.is_finite() { t.max(ws.t_floor[i]) } else { ws.t_floor[i] };
        ws.big_h[i] = (t * ws.s[i] / ws.data.lengths[i]).max(ws.h_floor[i]).max(f64::MIN_POSITIVE);
    }
    let mut converged = false;
    let mut it = 0u32;
    let mut last = (None, None);
    ws.aa.len = 0;
    let mut gx = std::mem::take(&mut ws.aa.gx);
    let mut nx = std::mem::take(&mut ws.aa.nx);
    let mut shaped = true;
    let mut failed = false;
    let mut stalled = false;
    // smallest relative change of H in the current / previous stall window
    let (mut win, mut prev) = (f64::INFINITY, f64::INFINITY);
    for k in 1..=opt.max_iter {
        it = k as u32;
        if !shapes(model, ws, cables, flo, fhi) {
            shaped = false;
            break;
        }
        collapse(ws);
        last = solve_step(ws, step, w, k == opt.max_iter);
        let mut dh = 0.0f64;
        let mut hmax = 0.0f64;
        let mut bad = false;
        for i in 0..m {
            let t = ws.t[i];
            if !t.is_finite() {
                bad = true;
                break;
            }
            let mut hn = (t.max(ws.t_floor[i]) * ws.big_h[i] / ws.tp[i]).max(ws.h_floor[i]).max(f64::MIN_POSITIVE);
            if let Some(om) = relax {
                // converged on the change of the map itself, not of the relaxed step
                dh = dh.max((hn - ws.big_h[i]).abs());
                hn = ws.big_h[i] + om * (hn - ws.big_h[i]);
            } else if k > DAMP_AFTER {
                // a slowly contracting or cycling iteration: damp it
                hn = 0.5 * (hn + ws.big_h[i]);
            }
            dh = dh.max((hn - ws.big_h[i]).abs());
            hmax = hmax.max(hn);
            gx[i] = hn;
        }
        if bad {
            failed = true;
            break;
        }
        if dh <= opt.tol * hmax {
            ws.big_h.copy_from_slice(&gx);
            converged = true;
            break;
        }
        if k == CERT_AT {
            if let Some(half) = cert {
                // not converged after CERT_AT iterations: try to prove that no admissible
                // tensions exist (reads the current shapes only; on failure the fixed point
                // goes on unchanged)
                if cert::certify(ws, w, half, flo, fhi, true) {
                    ws.aa.gx = gx;
                    ws.aa.nx = nx;
                    return ((SagPoint { status: Status::Infeasible, converged: false, iterations: it, consistency: f64::NAN, certified: true }, None, None), false);
                }
            }
        }
        win = win.min(dh / hmax);
        if k % STALL_WINDOW == 0 {
            if stall.is_some_and(|from| k >= from.max(2 * STALL_WINDOW)) && k < opt.max_iter && stalls(prev, win, k, opt) {
                // the shapes in `ws` are those of this iterate (H not yet updated)
                stalled = true;
                break;
            }
            prev = win;
            win = f64::INFINITY;
        }
        if k <= DAMP_AFTER && relax.is_none() {
            // Anderson acceleration of H ← g(H) (the plain map contracts linearly)
            ws.aa.next(&ws.big_h, &gx, &mut nx);
            for i in 0..m {
                ws.big_h[i] = if nx[i].is_finite() { nx[i].max(ws.h_floor[i]).max(f64::MIN_POSITIVE) } else { gx[i] };
            }
        } else {
            ws.big_h.copy_from_slice(&gx);
        }
    }
    ws.aa.gx = gx;
    ws.aa.nx = nx;
    if !shaped {
        return ((SagPoint { status: Status::NotConverged, converged: false, iterations: it, consistency: f64::NAN, certified: false }, None, None), false);
    }
    if converged {
        // final shapes at the converged H, and the kernel on them
        if !shapes(model, ws, cables, flo, fhi) {
            return ((SagPoint { status: Status::NotConverged, converged: false, iterations: it, consistency: f64::NAN, certified: false }, None, None), false);
        }
        collapse(ws);
        last = solve_step(ws, step, w, true);
    } else if stalled {
        // the kernel's full answer on the shapes of the last iterate (as at max_iter)
        last = solve_step(ws, step, w, true);
    }
    let mut cons = 0.0f64;
    for i in 0..m {
        let d = (ws.t[i].max(ws.t_floor[i]) - ws.tp[i]).abs();
        cons = if d.is_nan() { f64::NAN } else { cons.max(d) };
    }
    let status = if converged { Status::Ok } else { Status::NotConverged };
    ((SagPoint { status, converged, iterations: it, consistency: cons, certified: false }, last.0, last.1), !converged && !failed)
}

// ---------------------------------------------------------------------------------------
// batched drivers
// ---------------------------------------------------------------------------------------

crate::row_outputs! {
    /// Outputs of [`sag_feasibility_into`] (per pose): as
    /// [`super::FeasibilityOut`] for the converged structure matrix, plus the horizontal
    /// tensions, the fixed-point iterations and its consistency `max |t − T_p(H)|`.
    /// Status: OK (feasible / marginal), INFEASIBLE, SINGULAR, NOT_CONVERGED (the fixed
    /// point; verdict of the last iterate kept, `feasible` false), INVALID_INPUT.
    pub struct SagFeasOut / SagFeasBatch (m: usize) {
        /// (N, m) platform-end tensions [N].
        tensions: f64 = [m],
        /// (N, m) horizontal tensions H [N].
        horizontal: f64 = [m],
        /// (N, m) base-end tensions [N].
        tensions_base: f64 = [m],
        /// (N, m) unconstrained solution [N].
        unconstrained: f64 = [m],
        /// (N,) ‖Wᵀ t − w‖.
        residual: f64 = [],
        /// (N,) residual tolerance.
        residual_tol: f64 = [],
        /// (N,) cond₂(W).
        cond: f64 = [],
        /// (N,) m = 6 tension margin against the effective bounds (NaN otherwise).
        margin: f64 = [],
        /// (N,) [`Verdict`] code.
        verdict: u8 = [],
        /// (N,) [`super::Method`] code.
        method: u8 = [],
        /// (N,) feasible.
        feasible: bool = [],
        /// (N,) the verdict is certain at double precision (for the converged W).
        exact: bool = [],
        /// (N,) fixed-point iterations.
        iterations: u32 = [],
        /// (N,) max |t − T_p(H)| [N].
        consistency: f64 = [],
    }
}

fn nan_feas(o: &mut SagFeasOut<'_>) {
    for c in [&mut o.tensions, &mut o.horizontal, &mut o.tensions_base, &mut o.unconstrained] {
        c.fill(f64::NAN);
    }
    for c in [&mut o.residual, &mut o.residual_tol, &mut o.cond, &mut o.margin, &mut o.consistency] {
        c[0] = f64::NAN;
    }
    o.verdict[0] = NO_VERDICT;
    o.method[0] = NO_VERDICT;
    o.feasible[0] = false;
    o.exact[0] = false;
    o.iterations[0] = 0;
}

fn check_common(model: &CableModel, cables: Cables, opt: &SagOptions) -> Result<()> {
    if cables == Cables::Straight {
        return Err(Error::Invalid("the sag-aware kernels take cables='catenary' or 'elastic' (straight cables use the straight kernels)".into()));
    }
    check_sag(model, cables, opt)
}

/// Sag-aware force feasibility of `(N, 6)` poses (wrenches as [`super::feasibility_into`]).
#[allow(clippy::too_many_arguments)]
pub fn sag_feasibility_into(
    exec: &Exec<'_>,
    model: &CableModel,
    poses: &[f64],
    wrenches: Option<&[f64]>,
    lo: &[f64],
    hi: &[f64],
    cables: Cables,
    fopt: FeasibilityOptions,
    opt: SagOptions,
    out: SagFeasOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let m = model.n_cables();
    let input = poses_and_wrenches(poses, wrenches)?;
    check_bounds(lo, hi, m, true)?;
    check_common(model, cables, &opt)?;
    batch::run(exec, &input, out, status, || SagWork::new(model), |ws, (pose, wr), mut o| {
        let st = setup(model, ws, pose, cables);
        let w = row_wrench(model, wr, &ws.data.rot);
        if st != Status::Ok || w.iter().any(|v| !v.is_finite()) {
            nan_feas(&mut o);
            return if st == Status::Ok { Status::InvalidInput } else { st };
        }
        let (pt, res, _) = fixed_point(model, ws, cables, Step::Feasibility(fopt), &w, lo, hi, &opt, Some(&[0.0; 6]));
        if pt.certified {
            // INFEASIBLE by the certificate: no tensions or shapes to report
            nan_feas(&mut o);
            o.iterations[0] = pt.iterations;
            o.verdict[0] = Verdict::Infeasible as u8;
            o.exact[0] = true;
            return Status::Infeasible;
        }
        o.iterations[0] = pt.iterations;
        o.consistency[0] = pt.consistency;
        let Some(res) = res else {
            nan_feas(&mut o);
            o.iterations[0] = pt.iterations;
            return pt.status;
        };
        o.tensions.copy_from_slice(&res.tensions);
        o.horizontal.copy_from_slice(&ws.big_h);
        // base-end tension of the returned tensions: T_b = t + (T_b − T_p) of the shape
        for i in 0..m {
            o.tensions_base[i] = res.tensions[i] + (ws.tb[i] - ws.tp[i]);
        }
        o.unconstrained.copy_from_slice(&res.unconstrained);
        o.residual[0] = res.residual;
        o.residual_tol[0] = res.residual_tol;
        o.cond[0] = res.cond;
        o.margin[0] = res.margin;
        o.verdict[0] = res.verdict as u8;
        o.method[0] = res.method as u8;
        // an empty admissible interval of some cable (its catenary needs more tension at
        // one end than f_max allows at the other) is infeasible whatever the kernel says
        let empty = (0..m).any(|i| ws.lo[i] > fhi_eff(ws, i, hi));
        let feasible = pt.converged && res.feasible && !empty;
        o.feasible[0] = feasible;
        o.exact[0] = pt.converged && res.exact;
        if !pt.converged {
            return Status::NotConverged;
        }
        if empty {
            o.verdict[0] = Verdict::Infeasible as u8;
            return Status::Infeasible;
        }
        match res.verdict {
            Verdict::Feasible | Verdict::Marginal => Status::Ok,
            Verdict::Infeasible => Status::Infeasible,
            Verdict::Singular => Status::Singular,
        }
    })
}

/// The uncollapsed effective upper bound of cable i at the current shape.
fn fhi_eff(ws: &SagWork, i: usize, hi: &[f64]) -> f64 {
    hi[i] - (ws.tb[i] - ws.tp[i]).max(0.0)
}

/// Sag-aware force feasibility of `N` poses (see [`sag_feasibility_into`]).
#[allow(clippy::too_many_arguments)]
pub fn sag_feasibility_batch(model: &CableModel, poses: &[f64], wrenches: Option<&[f64]>, lo: &[f64], hi: &[f64], cables: Cables, fopt: FeasibilityOptions, opt: SagOptions, threads: Threads) -> Result<SagFeasBatch> {
    let n = rows_of("poses", poses, 6)?;
    let mut b = SagFeasBatch::alloc(n, model.n_cables())?;
    let (v, st) = b.view();
    sag_feasibility_into(&threads.into(), model, poses, wrenches, lo, hi, cables, fopt, opt, v, st)?;
    Ok(b)
}

crate::row_outputs! {
    /// Outputs of [`sag_capacity_margin_into`]. Status as
    /// [`super::capacity_margin_into`], plus NOT_CONVERGED for the fixed point of the
    /// operating point (margin NaN), and INFEASIBLE with a NaN margin where that fixed
    /// point had not converged after `CERT_AT` (20) iterations (or at the end of its
    /// accelerated pass) and the certificate of
    /// `cert.rs` proved that some wrench of the box has no admissible tensions (a finite
    /// negative margin is always the linearised margin of a converged operating point).
    pub struct SagCapOut / SagCapBatch () {
        /// (N,) capacity margin s of the converged structure matrix.
        margin: f64 = [],
        /// (N,) fixed-point iterations.
        iterations: u32 = [],
    }
}

/// Sag-aware capacity margin of `(N, 6)` poses: the hyperplane-shifting margin of the box
/// `[w_lo, w_hi]` for the zonotope `{Wᵀ t : lo_eff ≤ t ≤ hi_eff}` of the structure matrix
/// and effective bounds at the operating point of the box centre (linearisation about the
/// operating load; `docs/derivations/sag_statics.md`).
#[allow(clippy::too_many_arguments)]
pub fn sag_capacity_margin_into(
    exec: &Exec<'_>,
    model: &CableModel,
    poses: &[f64],
    w_lo: &[f64],
    w_hi: &[f64],
    lo: &[f64],
    hi: &[f64],
    weights: &[f64; 6],
    cables: Cables,
    opt: SagOptions,
    out: SagCapOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    let n = rows_of("poses", poses, 6)?;
    let m = model.n_cables();
    if Some(w_lo.len()) != n.checked_mul(6) || w_lo.len() != w_hi.len() {
        return Err(Error::shape("w_lo/w_hi", format!("({n}, 6)"), &[w_lo.len(), w_hi.len()]));
    }
    check_bounds(lo, hi, m, false)?;
    check_common(model, cables, &opt)?;
    super::check_weights(weights)?;
    let combos = combos5(m);
    let input = (Fixed::<6>::new("poses", poses)?, Fixed::<6>::new("w_lo", w_lo)?, Fixed::<6>::new("w_hi", w_hi)?);
    batch::run(exec, &input, out, status, || (SagWork::new(model), Vec::with_capacity(m)), |(ws, arows), (pose, bl, bh), mut o| {
        let st = setup(model, ws, pose, cables);
        o.iterations[0] = 0;
        if st != Status::Ok || bl.iter().chain(bh).any(|v| !v.is_finite()) || (0..6).any(|k| bl[k] > bh[k]) {
            o.margin[0] = f64::NAN;
            return if st == Status::Ok { Status::InvalidInput } else { st };
        }
        let wref: [f64; 6] = std::array::from_fn(|k| 0.5 * (bl[k] + bh[k]));
        let half: [f64; 6] = std::array::from_fn(|k| 0.5 * (bh[k] - bl[k]));
        let (pt, _, _) = fixed_point(model, ws, cables, Step::MinDistance, &wref, lo, hi, &opt, Some(&half));
        o.iterations[0] = pt.iterations;
        if !pt.converged {
            // NOT_CONVERGED, or INFEASIBLE by the certificate: no margin value either way
            // (no operating point to linearise about)
            o.margin[0] = f64::NAN;
            return pt.status;
        }
        // effective bounds before collapsing: an empty interval bounds the margin by
        // its (negative) width
        let mut empty = f64::INFINITY;
        for i in 0..m {
            empty = empty.min(fhi_eff(ws, i, hi) - ws.lo[i]);
        }
        let v = match capacity_margin_checked(&ws.jac, m, &ws.lo, &ws.hi, bl, bh, weights, &combos, arows) {
            Ok(v) => if empty < 0.0 { v.min(empty) } else { v },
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

/// Sag-aware capacity margin of `N` poses → `((N,) s, (N,) iterations, (N,) status)`.
#[allow(clippy::too_many_arguments)]
pub fn sag_capacity_margin_batch(model: &CableModel, poses: &[f64], w_lo: &[f64], w_hi: &[f64], lo: &[f64], hi: &[f64], weights: &[f64; 6], cables: Cables, opt: SagOptions, threads: Threads) -> Result<SagCapBatch> {
    let n = rows_of("poses", poses, 6)?;
    let mut b = SagCapBatch::alloc(n)?;
    let (v, st) = b.view();
    sag_capacity_margin_into(&threads.into(), model, poses, w_lo, w_hi, lo, hi, weights, cables, opt, v, st)?;
    Ok(b)
}

crate::row_outputs! {
    /// Outputs of [`sag_tension_into`]: tensions of the converged tension distribution.
    /// Status: the tension-distribution outcome's status (OK optimal/feasible,
    /// INFEASIBLE, NOT_CONVERGED for "not found" or the fixed point), SINGULAR,
    /// INVALID_INPUT.
    pub struct SagTdOut / SagTdBatch (m: usize) {
        /// (N, m) platform-end tensions [N] (NaN where none was found).
        tensions: f64 = [m],
        /// (N, m) horizontal tensions [N].
        horizontal: f64 = [m],
        /// (N,) ‖Wᵀ t − w‖.
        residual: f64 = [],
        /// (N,) TdOutcome code (255: none).
        outcome: u8 = [],
        /// (N,) TdMethod code (255: none).
        method: u8 = [],
        /// (N,) dropped cables of the improved closed form.
        dropped: u32 = [],
        /// (N,) fixed-point iterations.
        iterations: u32 = [],
    }
}

/// Sag-aware tension distribution of `(N, 6)` poses (bounds and options as
/// [`super::tension::tension_batch_poses`]).
#[allow(clippy::too_many_arguments)]
pub fn sag_tension_into(
    exec: &Exec<'_>,
    model: &CableModel,
    poses: &[f64],
    wrenches: Option<&[f64]>,
    lo: &[f64],
    hi: &[f64],
    td: TdOptions,
    cables: Cables,
    opt: SagOptions,
    out: SagTdOut<'_>,
    status: &mut [u8],
) -> Result<Done> {
    rows_of("poses", poses, 6)?;
    let m = model.n_cables();
    TdInputs::new(m, lo, hi, td)?; // validation of bounds and options
    let input = poses_and_wrenches(poses, wrenches)?;
    check_common(model, cables, &opt)?;
    batch::run(exec, &input, out, status, || SagWork::new(model), |ws, (pose, wr), mut o| {
        let st = setup(model, ws, pose, cables);
        let w = row_wrench(model, wr, &ws.data.rot);
        let fail = |mut o: SagTdOut<'_>, it: u32| {
            o.tensions.fill(f64::NAN);
            o.horizontal.fill(f64::NAN);
            o.residual[0] = f64::NAN;
            o.outcome[0] = NO_VERDICT;
            o.method[0] = NO_VERDICT;
            o.dropped[0] = 0;
            o.iterations[0] = it;
        };
        if st != Status::Ok || w.iter().any(|v| !v.is_finite()) {
            fail(o, 0);
            return if st == Status::Ok { Status::InvalidInput } else { st };
        }
        let (pt, _, row) = fixed_point(model, ws, cables, Step::Tension(&td), &w, lo, hi, &opt, Some(&[0.0; 6]));
        if pt.certified {
            // INFEASIBLE by the certificate: no tensions
            o.tensions.fill(f64::NAN);
            o.horizontal.fill(f64::NAN);
            o.residual[0] = f64::NAN;
            o.outcome[0] = TdOutcome::Infeasible as u8;
            o.method[0] = NO_VERDICT;
            o.dropped[0] = 0;
            o.iterations[0] = pt.iterations;
            return Status::Infeasible;
        }
        let Some(row) = row.filter(|_| pt.converged) else {
            let it = pt.iterations;
            fail(o, it);
            return Status::NotConverged;
        };
        let ok = row.outcome.success();
        let empty = (0..m).any(|i| ws.lo[i] > fhi_eff(ws, i, hi));
        if ok && !empty {
            o.tensions.copy_from_slice(&ws.t);
            o.horizontal.copy_from_slice(&ws.big_h);
        } else {
            o.tensions.fill(f64::NAN);
            o.horizontal.fill(f64::NAN);
        }
        o.residual[0] = row.residual;
        o.outcome[0] = if empty { TdOutcome::Infeasible as u8 } else { row.outcome as u8 };
        o.method[0] = row.method as u8;
        o.dropped[0] = row.dropped;
        o.iterations[0] = pt.iterations;
        if empty {
            Status::Infeasible
        } else {
            row.outcome.status()
        }
    })
}

/// Unstretched lengths that hold the platform of `model` at `pose` under its own weight
/// with sagging cables, any m ≥ 6: the sag-aware tension distribution (default options,
/// the model's tension limits; for m > 6 a choice among the equilibria) and each cable's
/// unstretched length at its horizontal tension (the inextensible arc, or Irvine's
/// unstretched length); an infinite f_max is replaced by f_min + 10 × the weight of the
/// platform and the cable chords. `Err`: the status of a pose with no such distribution
/// (INFEASIBLE, NOT_CONVERGED, SINGULAR, INVALID_INPUT).
pub fn sag_unstretched(model: &CableModel, pose: &[f64; 6], cables: Cables) -> std::result::Result<Vec<f64>, Status> {
    let m = model.n_cables();
    if cables == Cables::Straight || check_common(model, cables, &SagOptions::default()).is_err() {
        return Err(Status::InvalidInput);
    }
    let td = TdOptions::default();
    let mut ws = SagWork::new(model);
    let st = setup(model, &mut ws, pose, cables);
    if st != Status::Ok {
        return Err(st);
    }
    // an unbounded f_max: 10 times the weight of platform and chords above f_min (the
    // closed-form distribution needs finite bounds; the choice is a choice either way)
    let load = (model.mass * model.g).abs() + (0..m).map(|i| (model.cable_mass[i] * model.g * ws.data.lengths[i]).abs()).sum::<f64>();
    let fhi: Vec<f64> = (0..m).map(|i| if model.f_max[i].is_finite() { model.f_max[i] } else { model.f_min[i].max(0.0) + 10.0 * load.max(1.0) }).collect();
    if TdInputs::new(m, &model.f_min, &fhi, td).is_err() {
        return Err(Status::InvalidInput);
    }
    let w = row_wrench(model, None, &ws.data.rot);
    let (pt, _, row) = fixed_point(model, &mut ws, cables, Step::Tension(&td), &w, &model.f_min, &fhi, &SagOptions::default(), None);
    let Some(row) = row.filter(|_| pt.converged) else {
        return Err(Status::NotConverged);
    };
    if !row.outcome.success() || (0..m).any(|i| ws.lo[i] > fhi_eff(&ws, i, &fhi)) {
        return Err(if row.outcome.success() { Status::Infeasible } else { row.outcome.status() });
    }
    if !ws.l0.iter().all(|l| l.is_finite() && *l > 0.0) {
        return Err(Status::NotConverged);
    }
    Ok(ws.l0.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cable::statics::{statics, CableKind, StaticsOptions};

    fn fast() -> CableModel {
        CableModel::fast_2001()
    }

    fn feas(model: &CableModel, pose: &[f64; 6], cables: Cables) -> SagFeasBatch {
        let m = model.n_cables();
        sag_feasibility_batch(model, pose, None, &vec![0.0; m], &vec![f64::INFINITY; m], cables, FeasibilityOptions::default(), SagOptions::default(), Threads::Exactly(1)).unwrap()
    }

    #[test]
    fn m6_fixed_point_matches_the_newton_equilibrium() {
        // for m = 6 the sag-aware tensions are the platform equilibrium of catenary_statics
        let model = fast();
        for pose in [[0.0, 0.0, -150.0, 0.0, 0.0, 0.0], [20.0, -35.0, -140.0, 0.02, -0.03, 0.05]] {
            let st = statics(&model, &pose, &StaticsOptions { kind: CableKind::Catenary, ..Default::default() }).unwrap();
            assert!(st.converged);
            let b = feas(&model, &pose, Cables::Catenary);
            assert_eq!(b.status[0], Status::Ok.code(), "{:?}", b.status);
            for i in 0..6 {
                let rel = (b.unconstrained[i] - st.t_platform[i]).abs() / st.t_platform[i];
                assert!(rel < 1e-8, "cable {i}: {} vs {}", b.unconstrained[i], st.t_platform[i]);
                assert!((b.horizontal[i] - st.big_h[i]).abs() / st.big_h[i] < 1e-8);
            }
        }
    }

    #[test]
    fn lean_end_forces_equal_catenary_from_h() {
        for &(s, h, hh, q) in &[(200.0, -120.0, 5.0e4, 61.6), (3.0, 1.0, 20.0, 0.98), (10.0, 0.0, 1.0, 0.0), (5.0, -2.0, 0.3, 2.0)] {
            let c = catenary_from_h(s, h, hh, q);
            let (v, vb, len) = end_forces(s, h, hh, q).unwrap();
            assert_eq!((v.to_bits(), vb.to_bits(), len.to_bits()), (c.v.to_bits(), c.v_base.to_bits(), c.length.to_bits()));
        }
        assert!(end_forces(1.0, 0.0, 0.0, 1.0).is_none() && end_forces(0.0, 1.0, 1.0, 1.0).is_none());
    }

    #[test]
    fn elastic_end_tends_to_the_inextensible_one() {
        let (s, h, hh, q) = (200.0, -120.0, 5.0e4, 61.6);
        let c = catenary_from_h(s, h, hh, q);
        let mut l0 = f64::NAN;
        let (v, vb) = cable_end(Cables::Elastic, s, h, hh, q, 1e14, &mut l0).unwrap();
        assert!((v - c.v).abs() < 1e-6 * c.t_platform && (vb - c.v_base).abs() < 1e-6 * c.t_platform);
        assert!((l0 - c.length).abs() < 1e-6);
        // a finite EA: the end point of the solved shape is (s, h)
        let mut l1 = f64::NAN;
        let (v1, _) = cable_end(Cables::Elastic, s, h, hh, q, 1e8, &mut l1).unwrap();
        let (se, he) = elastic_endpoint(hh, v1, l1, q, 1e8);
        assert!((se - s).abs() < 1e-9 && (he - h).abs() < 1e-9);
        assert!(l1 < c.length);
    }

    #[test]
    fn light_cables_reproduce_the_straight_verdict() {
        let mut model = fast();
        model.cable_mass = vec![1e-9; 6];
        let pose = [20.0, -35.0, -140.0, 0.02, -0.03, 0.05];
        let b = feas(&model, &pose, Cables::Catenary);
        let s = super::super::feasibility_batch(&model, &pose, None, &[0.0; 6], &[f64::INFINITY; 6], FeasibilityOptions::default(), Threads::Exactly(1)).unwrap();
        for i in 0..6 {
            assert!((b.unconstrained[i] - s.unconstrained[i]).abs() < 1e-6 * s.unconstrained[i].abs());
        }
    }

    #[test]
    fn serial_equals_parallel_bitwise() {
        let model = fast();
        let mut poses = Vec::new();
        for k in 0..40 {
            let a = k as f64 * 0.37;
            poses.extend_from_slice(&[30.0 * a.cos(), 30.0 * a.sin(), -150.0 + 10.0 * (2.0 * a).sin(), 0.01 * a.sin(), 0.0, 0.0]);
        }
        let lo = [1.0e3; 6];
        let hi = [5.0e5; 6];
        let bl = vec![0.0; poses.len()];
        let mut wl = bl.clone();
        let mut wh = bl.clone();
        for r in 0..40 {
            wl[6 * r + 2] = -2.1e5;
            wh[6 * r + 2] = -1.9e5;
        }
        let w = [1.0; 6];
        let a = sag_capacity_margin_batch(&model, &poses, &wl, &wh, &lo, &hi, &w, Cables::Catenary, SagOptions::default(), Threads::Exactly(1)).unwrap();
        let b = sag_capacity_margin_batch(&model, &poses, &wl, &wh, &lo, &hi, &w, Cables::Catenary, SagOptions::default(), Threads::Exactly(2)).unwrap();
        assert!(a.margin.iter().zip(&b.margin).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert!(a.status.iter().all(|s| *s == Status::Ok.code() || *s == Status::Infeasible.code()), "{:?}", a.status);
    }

    #[test]
    fn stall_test_extrapolates_the_observed_rate() {
        let opt = SagOptions::default(); // tol 1e-10, 200 iterations
        // no decrease (or no number): a stall
        assert!(stalls(1e-3, 1e-3, 120, &opt) && stalls(1e-3, 2e-3, 120, &opt) && stalls(f64::NAN, 1e-3, 120, &opt));
        // ten times smaller per window: 1e-5 · 0.1⁴ = 1e-9 ≤ 100 tol in the 4 windows left
        assert!(!stalls(1e-4, 1e-5, 120, &opt));
        // halving per window: 1e-3 · 0.5⁴ ≫ 100 tol, a stall; with 500 iterations the same
        // rate gets there (1e-3 · 0.5¹⁹ ≈ 1.9e-9)
        assert!(stalls(2e-3, 1e-3, 120, &opt));
        assert!(!stalls(2e-3, 1e-3, 120, &SagOptions { tol: 1e-10, max_iter: 500 }));
    }

    #[test]
    fn bad_options_are_typed_errors() {
        let model = fast();
        let p = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0];
        let r = sag_feasibility_batch(&model, &p, None, &[0.0; 6], &[f64::INFINITY; 6], Cables::Elastic, FeasibilityOptions::default(), SagOptions::default(), Threads::Exactly(1));
        assert!(r.is_err());
        let r = sag_feasibility_batch(&model, &p, None, &[0.0; 6], &[f64::INFINITY; 6], Cables::Catenary, FeasibilityOptions::default(), SagOptions { tol: 0.0, max_iter: 10 }, Threads::Exactly(1));
        assert!(r.is_err());
        assert!(Cables::parse("sagging").is_err());
    }
}

#[cfg(test)]
mod cert_tests {
    use super::*;

    pub(super) fn cube8() -> CableModel {
        let mut base = Vec::new();
        let mut plat = Vec::new();
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    base.push(Vector3::new(2.0 * sx, 2.0 * sy, 2.0 * sz));
                    plat.push(if sz > 0.0 { Vector3::new(-0.15 * sx, 0.10 * sy, 0.05 * sz) } else { Vector3::new(0.15 * sx, -0.10 * sy, 0.05 * sz) });
                }
            }
        }
        CableModel { base, platform: plat, mass: 5.0, com: Vector3::zeros(), cable_mass: vec![0.1; 8], ea: None, f_min: vec![10.0; 8], f_max: vec![1000.0; 8], g: 9.81 }
    }

    #[test]
    fn certificate_turns_non_converging_cube_poses_into_infeasible() {
        // benchmark cube poses whose operating point has no fixed point (the straight
        // cables are infeasible there too): INFEASIBLE with a NaN margin after 20
        // iterations, the same bits on 1 and 2 threads; the elastic model is not certified
        let model = cube8();
        let poses = [0.1674728, -0.12453757, 0.31819836, -0.06259571, -0.14921864, -0.11715592, 0.28733066, 0.2699821, 0.21992644, -0.15331157, 0.18279705, -0.00445758, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let wl = [-20.0, -20.0, -80.0, -2.0, -2.0, -2.0].repeat(3);
        let wh: Vec<f64> = wl.iter().map(|v| -v).collect();
        let run = |threads, model: &CableModel, cables| sag_capacity_margin_batch(model, &poses, &wl, &wh, &[10.0; 8], &[1000.0; 8], &[1.0; 6], cables, SagOptions::default(), threads).unwrap();
        let a = run(Threads::Exactly(1), &model, Cables::Catenary);
        let b = run(Threads::Exactly(2), &model, Cables::Catenary);
        assert_eq!(&a.status[..2], &[Status::Infeasible.code(); 2]);
        assert!(a.margin[0].is_nan() && a.margin[1].is_nan());
        assert_eq!(&a.iterations[..2], &[CERT_AT as u32; 2]);
        // the centre pose converges: a finite margin, OK
        assert_eq!(a.status[2], Status::Ok.code());
        assert!(a.margin[2] > 0.0 && a.iterations[2] < CERT_AT as u32);
        assert!(a.margin.iter().zip(&b.margin).all(|(x, y)| x.to_bits() == y.to_bits()) && a.status == b.status);
        let mut el = model.clone();
        el.ea = Some(vec![1e5; 8]);
        let e = run(Threads::Exactly(1), &el, Cables::Elastic);
        assert_eq!(&e.status[..2], &[Status::NotConverged.code(); 2]);
    }

    #[test]
    fn certificate_after_a_stalled_accelerated_pass() {
        // seeded cube poses (tests/test_sag_statics.py, rows 94, 370, 22 of its 400) whose
        // accelerated fixed point neither converges nor is certified at CERT_AT: the first two
        // stall at STALL_ACCELERATED and are certified there (they ran both passes to
        // NOT_CONVERGED before; the oracle's sampled curves cannot reach the box there); the
        // third is not certified, stalls in the relaxed pass too: NOT_CONVERGED early, NaN
        let mut model = super::cert_tests::cube8();
        model.g = 9.80665;
        let poses = [
            0.33107013413853037, -0.019082342424997567, 0.2910289928776679, -0.022714704934930163, -0.17781506867371122, -0.0718872305960856,
            0.26444185322305236, -0.08225374323667173, 0.2923800608573901, -0.17381111807865246, 0.04699423859592047, 0.12579425793015875,
            -0.24038764482542938, 0.35369048840519823, -0.10791186540413716, 0.01782969708872023, 0.06300104205990148, -0.054721510378983096,
        ];
        let wl = [-20.0, -20.0, -80.0, -2.0, -2.0, -2.0].repeat(3);
        let wh: Vec<f64> = wl.iter().map(|v| -v).collect();
        let run = |threads| sag_capacity_margin_batch(&model, &poses, &wl, &wh, &[10.0; 8], &[1000.0; 8], &[1.0; 6], Cables::Catenary, SagOptions::default(), threads).unwrap();
        let (a, b) = (run(Threads::Exactly(1)), run(Threads::Exactly(2)));
        assert_eq!(a.status, vec![Status::Infeasible.code(), Status::Infeasible.code(), Status::NotConverged.code()]);
        assert_eq!(&a.iterations[..2], &[STALL_ACCELERATED as u32; 2]);
        assert!(a.iterations[2] >= (STALL_ACCELERATED + STALL_RELAXED) as u32 && a.iterations[2] < 2 * SagOptions::default().max_iter as u32);
        assert!(a.margin.iter().all(|v| v.is_nan()));
        assert!(a.status == b.status && a.iterations == b.iterations);
    }
}
