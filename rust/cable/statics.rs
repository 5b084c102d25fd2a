//! Platform equilibrium with sagging cables, m = 6 (Su et al. 2001, Eq. 1; derivation in
//! `docs/derivations/catenary.md` §5).
//!
//! Force of cable i on the platform (world frame): `f_i = −H_i e_i + V_i ẑ`, `e_i` the
//! horizontal unit vector from the base anchor towards the platform anchor. Equilibrium
//! (Eq. 1): `Σ f_i + F = 0`, `Σ (R b_i) × f_i + M = 0` with the platform weight
//! `F = (0, 0, −m g)` at the centre of mass (`M = (R com) × F`, moments about p).
//!
//! Models: [`CableKind::Catenary`] (inextensible, unknowns H_i, Eqs. 4-7),
//! [`CableKind::Elastic`] (Irvine, unknowns (H_i, V_i, L0_i): the unstretched lengths a
//! winch must pay out), [`CableKind::Straight`] (massless straight cables, `Jᵀ f = w`;
//! linear-elastic when EA is given: unstretched `L0 = |l_i|/(1 + f_i/EA)`).
//!
//! Solvers: [`Method::Newton`] (analytic Jacobian, straight-line initial guess, step kept
//! H > 0, backtracking) and [`Method::Paper`] (the paper's fixed-point iteration: H →
//! shapes → cable-weight shares → new H from the linear system `A H = B`, with
//! `A = Jᵀ diag(|l_i|/s_i)` constant). The paper's iteration stops contracting next to a
//! drooping cable; it then reports non-convergence, never a wrong answer.
//!
//! Warm start ([`StaticsOptions::warm_start`]): within each fixed chunk of
//! [`crate::batch::CHUNK`] rows, row r starts from the converged solution of row r − 1
//! (the catenary: first from the secant prediction `2 H_{r−1} − H_{r−2}` when rows r − 1
//! and r − 2 both converged, then from `H_{r−1}`; the first row of each chunk, and any row
//! whose warm-started solves fail, start cold).
//! Chunk boundaries do not depend on the thread count, so serial and parallel results stay
//! bitwise identical; they differ from cold-started results by rounding only.

use super::catenary::{
    catenary_from_h, catenary_statics_outputs, catenary_statics_outputs_core, catenary_v_dv, catenary_v_dv_core, Core, elastic_endpoint, elastic_jacobian, elastic_stretched_length, state_of,
    CableState,
};
use super::kinematics::{inverse_kinematics, CableData};
use super::model::CableModel;
use crate::batch::{self, rows_of, Done, Exec, Fixed, Threads};
use crate::small::max_abs;
use crate::status::Status;
use crate::{Error, Result};
use nalgebra::{Matrix6, Vector3, Vector6};

/// Cable model used by [`solve_pose`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CableKind {
    /// Inextensible catenary (Su et al. Eqs. 4-7).
    Catenary,
    /// Elastic catenary (Irvine) with the model's EA.
    Elastic,
    /// Straight massless cable (linear-elastic if EA is given).
    Straight,
}

/// Solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Newton with the analytic Jacobian (default).
    Newton,
    /// The paper's fixed-point iteration `A H = B` (Eq. 1).
    Paper,
}

/// Options of the statics solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticsOptions {
    pub kind: CableKind,
    pub method: Method,
    /// Relative stopping tolerance (default 1e-12).
    pub tol: f64,
    /// Iteration cap (default 100).
    pub max_iter: usize,
    /// Warm-start row to row within fixed chunks (batched calls only).
    pub warm_start: bool,
}

impl Default for StaticsOptions {
    fn default() -> Self {
        StaticsOptions { kind: CableKind::Catenary, method: Method::Newton, tol: 1e-12, max_iter: 100, warm_start: false }
    }
}

/// Per-cable status codes reported by the statics (as [`Status`] codes): OK, SLACK
/// (slack: H ≤ 0, or drooping: V ≤ 0 at the platform end), OUT_OF_BOUNDS (a tension
/// outside [f_min, f_max]).
pub fn cable_status_code(state: CableState, t_platform: f64, t_base: f64, f_min: f64, f_max: f64) -> u8 {
    match state {
        CableState::Ok | CableState::Taut => {
            let lo = t_platform.min(t_base);
            let hi = t_platform.max(t_base);
            if lo < f_min || hi > f_max {
                Status::OutOfBounds.code()
            } else {
                Status::Ok.code()
            }
        }
        CableState::TooShort => Status::Unreachable.code(),
        _ => Status::Slack.code(),
    }
}

/// Result of one pose (vectors of length m).
#[derive(Debug, Clone, PartialEq)]
pub struct PoseStatics {
    /// Horizontal tension H_i [N].
    pub big_h: Vec<f64>,
    /// Vertical force on the platform (+ up) [N].
    pub v: Vec<f64>,
    /// Vertical force on the base anchor (+ up) [N].
    pub v_base: Vec<f64>,
    pub t_platform: Vec<f64>,
    pub t_base: Vec<f64>,
    /// Catenary (stretched) arc length [m].
    pub lengths: Vec<f64>,
    /// Unstretched length [m] (= lengths when inextensible).
    pub unstretched: Vec<f64>,
    /// Chord |l_i| (Eq. 12) [m].
    pub straight: Vec<f64>,
    /// lengths − straight (Eq. 13) [m].
    pub delta: Vec<f64>,
    /// Max vertical sag below the chord [m] (NaN for the elastic model).
    pub sag: Vec<f64>,
    /// Per-cable state.
    pub state: Vec<CableState>,
    /// Per-cable status code (see [`cable_status_code`]).
    pub cable_status: Vec<u8>,
    pub status: Status,
    pub converged: bool,
    pub iterations: usize,
    /// Max-norm of the equilibrium residual [N, N m] (elastic: max with the end-point
    /// residual [m]).
    pub residual: f64,
}

/// [`PoseStatics`] with fixed-size per-cable arrays: what the solvers build (no heap
/// allocation per pose); the batched path writes it straight into its output rows.
#[derive(Debug, Clone, Copy)]
struct Pose6 {
    big_h: [f64; 6],
    v: [f64; 6],
    v_base: [f64; 6],
    t_platform: [f64; 6],
    t_base: [f64; 6],
    lengths: [f64; 6],
    unstretched: [f64; 6],
    straight: [f64; 6],
    delta: [f64; 6],
    sag: [f64; 6],
    state: [CableState; 6],
    cable_status: [u8; 6],
    status: Status,
    converged: bool,
    iterations: usize,
    residual: f64,
}

impl Pose6 {
    fn nan(status: Status) -> Self {
        let n = [f64::NAN; 6];
        Pose6 {
            big_h: n,
            v: n,
            v_base: n,
            t_platform: n,
            t_base: n,
            lengths: n,
            unstretched: n,
            straight: n,
            delta: n,
            sag: n,
            state: [CableState::Slack; 6],
            cable_status: [status.code(); 6],
            status,
            converged: false,
            iterations: 0,
            residual: f64::NAN,
        }
    }
}

impl From<Pose6> for PoseStatics {
    fn from(o: Pose6) -> Self {
        PoseStatics {
            big_h: o.big_h.to_vec(),
            v: o.v.to_vec(),
            v_base: o.v_base.to_vec(),
            t_platform: o.t_platform.to_vec(),
            t_base: o.t_base.to_vec(),
            lengths: o.lengths.to_vec(),
            unstretched: o.unstretched.to_vec(),
            straight: o.straight.to_vec(),
            delta: o.delta.to_vec(),
            sag: o.sag.to_vec(),
            state: o.state.to_vec(),
            cable_status: o.cable_status.to_vec(),
            status: o.status,
            converged: o.converged,
            iterations: o.iterations,
            residual: o.residual,
        }
    }
}

/// Per-pose plane geometry (6 cables).
#[derive(Debug, Clone)]
pub struct Geometry {
    pub rb: [Vector3<f64>; 6],
    pub e: [Vector3<f64>; 6],
    pub s: [f64; 6],
    pub h: [f64; 6],
    pub chord: [f64; 6],
    /// Jᵀ (column i = [u_i; R b_i × u_i]).
    pub jt: Matrix6<f64>,
    /// External wrench (platform weight) [F; M] about p.
    pub w: Vector6<f64>,
    /// Scale of forces for tolerances: max(m g, Σ q |l_i|, 1).
    pub scale: f64,
}

/// Build the geometry of a pose; `Err(status)` for a non-finite pose or a degenerate cable.
pub fn geometry(model: &CableModel, data: &mut CableData, pose: &[f64; 6], q: &[f64]) -> std::result::Result<Geometry, Status> {
    let st = inverse_kinematics(model, data, pose);
    if st != Status::Ok {
        return Err(st);
    }
    let mut g = Geometry {
        rb: [Vector3::zeros(); 6],
        e: [Vector3::zeros(); 6],
        s: [0.0; 6],
        h: [0.0; 6],
        chord: [0.0; 6],
        jt: Matrix6::zeros(),
        w: Vector6::zeros(),
        scale: 1.0,
    };
    let f = Vector3::new(0.0, 0.0, -model.mass * model.g);
    let mm = (data.rot * model.com).cross(&f);
    g.w = Vector6::new(f.x, f.y, f.z, mm.x, mm.y, mm.z);
    let mut qsum = 0.0;
    for i in 0..6 {
        let l = data.l[i];
        let s = super::catenary::hyp(l.x, l.y);
        // a vertical cable has no catenary plane (H = 0): degenerate for this solver
        if !(s > 1e-12 * data.lengths[i]) {
            return Err(Status::Singular);
        }
        g.rb[i] = data.rb[i];
        g.e[i] = Vector3::new(l.x / s, l.y / s, 0.0);
        g.s[i] = s;
        g.h[i] = l.z;
        g.chord[i] = data.lengths[i];
        let u = data.u[i];
        let c = data.rb[i].cross(&u);
        for k in 0..3 {
            g.jt[(k, i)] = u[k];
            g.jt[(k + 3, i)] = c[k];
        }
        qsum += (q[i] * data.lengths[i]).abs();
    }
    g.scale = (model.mass * model.g).abs().max(qsum).max(1.0);
    Ok(g)
}

fn wrench_col(rb: &Vector3<f64>, d: &Vector3<f64>) -> Vector6<f64> {
    let m = rb.cross(d);
    Vector6::new(d.x, d.y, d.z, m.x, m.y, m.z)
}

/// Equilibrium residual `[Σ f_i + F; Σ rb_i × f_i + M]`, `f_i = −H_i e_i + V_i ẑ`.
pub fn equilibrium_residual(g: &Geometry, big_h: &[f64], v: &[f64]) -> Vector6<f64> {
    let mut r = g.w;
    for i in 0..6 {
        let f = -big_h[i] * g.e[i] + Vector3::new(0.0, 0.0, v[i]);
        r += wrench_col(&g.rb[i], &f);
    }
    r
}

/// Max-norm; NaN if any entry is NaN (`f64::max` would silently drop a NaN met earlier).
fn inf_norm(r: &Vector6<f64>) -> f64 {
    max_abs(r.as_slice())
}

/// `max` that propagates NaN.
#[inline]
fn nmax(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// True when every per-cable output of a solution is finite (a solution with an infinite
/// force or length is never converged).
fn all_finite(out: &Pose6) -> bool {
    [&out.big_h, &out.v, &out.v_base, &out.t_platform, &out.t_base, &out.lengths, &out.unstretched]
        .iter()
        .all(|v| v.iter().all(|x| x.is_finite()))
        && out.residual.is_finite()
}

/// The straight massless solution `Jᵀ f = w`; `None` if Jᵀ is singular.
fn straight_tensions(g: &Geometry) -> Option<Vector6<f64>> {
    let a: [[f64; 6]; 6] = std::array::from_fn(|r| std::array::from_fn(|c| g.jt[(r, c)]));
    let f = Vector6::from(crate::small::solve6(a, g.w.into())?);
    if f.iter().all(|x| x.is_finite()) {
        Some(f)
    } else {
        None
    }
}

struct Inext {
    big_h: [f64; 6],
    converged: bool,
    iterations: usize,
    /// The catenary cores at `big_h` (Newton: from its last evaluation), if evaluated.
    cores: Option<[Core; 6]>,
    /// The max-norm of the equilibrium residual at `big_h` (Newton: its last one).
    residual: Option<f64>,
}

fn v_of(g: &Geometry, big_h: &[f64; 6], q: &[f64]) -> [f64; 6] {
    let mut v = [0.0; 6];
    for i in 0..6 {
        v[i] = catenary_v_dv(g.s[i], g.h[i], big_h[i], q[i]).0;
    }
    v
}

/// `V_i`, `dV_i/dH_i` and the catenary core of every cable at `big_h` (one hyperbolic
/// evaluation per cable), into the caller's arrays.
#[inline(always)]
fn v_dv_into(g: &Geometry, big_h: &[f64; 6], q: &[f64], v: &mut [f64; 6], dv: &mut [f64; 6], c: &mut [Core; 6]) {
    for i in 0..6 {
        (v[i], dv[i], c[i]) = catenary_v_dv_core(g.s[i], g.h[i], big_h[i], q[i]);
    }
}

fn newton_inext(g: &Geometry, q: &[f64], h0: [f64; 6], tol: f64, max_iter: usize) -> Inext {
    // two buffers of (H, V, dV/dH, cores): the current iterate and the trial point; the
    // Jacobian reuses dV/dH of the accepted trial, the reported outputs its cores
    let mut hb = [h0; 2];
    let mut vb = [[0.0; 6]; 2];
    let mut db = [[0.0; 6]; 2];
    let mut cb = [[Core::default(); 6]; 2];
    let mut cur = 0usize;
    {
        let (v, d, c) = (&mut vb[0], &mut db[0], &mut cb[0]);
        v_dv_into(g, &hb[0], q, v, d, c);
    }
    let mut r = equilibrium_residual(g, &hb[0], &vb[0]);
    let mut rr = inf_norm(&r);
    let mut converged = false;
    let mut it = 0;
    for k in 1..=max_iter {
        if rr <= tol * g.scale {
            converged = true;
            break;
        }
        it = k;
        let nxt = 1 - cur;
        let (big_h, dvh) = (hb[cur], db[cur]);
        let mut jac = [[0.0; 6]; 6];
        for i in 0..6 {
            let col = wrench_col(&g.rb[i], &(-g.e[i] + Vector3::new(0.0, 0.0, dvh[i])));
            for k in 0..6 {
                jac[k][i] = col[k];
            }
        }
        let dh = match crate::small::solve6(jac, (-r).into()) {
            Some(d) if d.iter().all(|x| x.is_finite()) => d,
            _ => break,
        };
        let mut lam = 1.0f64;
        for i in 0..6 {
            if dh[i] < 0.0 {
                lam = lam.min(0.9 * big_h[i] / -dh[i]);
            }
        }
        let nr = rr;
        let mut rn = r;
        let mut rrn = rr;
        for _ in 0..60 {
            let mut hn = big_h;
            for i in 0..6 {
                hn[i] = big_h[i] + lam * dh[i];
            }
            hb[nxt] = hn;
            {
                let (v, d, c) = (&mut vb[nxt], &mut db[nxt], &mut cb[nxt]);
                v_dv_into(g, &hn, q, v, d, c);
            }
            rn = equilibrium_residual(g, &hn, &vb[nxt]);
            rrn = inf_norm(&rn);
            if rrn <= nr || nr <= tol * g.scale {
                break;
            }
            lam *= 0.5;
        }
        let step = (0..6).fold(0.0f64, |a, i| a.max((lam * dh[i]).abs()));
        cur = nxt;
        r = rn;
        rr = rrn;
        if rr <= tol * g.scale || step <= tol * max_abs(&hb[cur]) {
            converged = rr <= 1e-8 * g.scale;
            break;
        }
        if !rr.is_finite() {
            break;
        }
    }
    Inext { big_h: hb[cur], converged, iterations: it, cores: Some(cb[cur]), residual: Some(rr) }
}

fn paper_inext(g: &Geometry, q: &[f64], h0: [f64; 6], tol: f64, max_iter: usize) -> Inext {
    // A H = B: A = Jᵀ diag(|l|/s) (geometry only), B = w − Σ share_i [ẑ; rb_i × ẑ]
    let lu = g.jt.lu();
    let z = Vector3::z();
    let mut big_h = h0;
    let mut converged = false;
    let mut it = 0;
    for k in 1..=max_iter {
        it = k;
        let mut b = g.w;
        for i in 0..6 {
            let share = catenary_from_h(g.s[i], g.h[i], big_h[i], q[i]).platform_share;
            b -= share * wrench_col(&g.rb[i], &z);
        }
        let t = match lu.solve(&b) {
            Some(t) => t,
            None => break,
        };
        let mut dh = 0.0f64;
        let mut hn = [0.0; 6];
        for i in 0..6 {
            hn[i] = t[i] * g.s[i] / g.chord[i];
            dh = dh.max((hn[i] - big_h[i]).abs());
        }
        big_h = hn;
        if big_h.iter().any(|x| !(*x > 0.0)) {
            break;
        }
        if dh <= tol * max_abs(&big_h) {
            converged = true;
            break;
        }
    }
    if converged {
        let r = equilibrium_residual(g, &big_h, &v_of(g, &big_h, q));
        converged = inf_norm(&r) <= 1e-8 * g.scale;
    }
    Inext { big_h, converged, iterations: it, cores: None, residual: None }
}

/// The cold start: `(straight H, bad, start)`. The straight massless solution `Jᵀ f = w`
/// gives `H = f s/|l|` (`bad`: some H ≤ 0, then the start is [`clamp_guess`] of it). Else
/// the start is the solution with half of each cable's weight hung at its platform end
/// (`V ≈ −H h/s − q |l|/2`, the small-u catenary: `Jᵀ f = w − Σ (q_i |l_i|/2) [ẑ; rb_i × ẑ]`,
/// the same factorisation), unless that has a non-positive H: within O(u²) of the
/// catenary's H, one Newton step less than from the straight H.
fn cold_guess(g: &Geometry, q: &[f64]) -> Option<([f64; 6], bool, [f64; 6])> {
    let a: [[f64; 6]; 6] = std::array::from_fn(|r| std::array::from_fn(|c| g.jt[(r, c)]));
    let mut b = [[0.0; 2]; 6];
    for k in 0..6 {
        b[k][0] = g.w[k];
    }
    for i in 0..6 {
        // (q |l|/2) [ẑ; rb × ẑ], rb × ẑ = (rb_y, −rb_x, 0)
        let hw = 0.5 * q[i] * g.chord[i];
        b[2][1] -= hw;
        b[3][1] -= hw * g.rb[i].y;
        b[4][1] += hw * g.rb[i].x;
    }
    for k in 0..6 {
        b[k][1] += g.w[k];
    }
    let x = crate::small::solve_multi(a, b)?;
    // the straight solution: straight_tensions' (the same arithmetic)
    if !x.iter().all(|r| r[0].is_finite()) {
        return None;
    }
    let mut h = [0.0; 6];
    let mut hw = [0.0; 6];
    for i in 0..6 {
        h[i] = x[i][0] * g.s[i] / g.chord[i];
        hw[i] = x[i][1] * g.s[i] / g.chord[i];
    }
    let bad = h.iter().any(|x| !(*x > 0.0));
    let start = if bad {
        clamp_guess(&h)
    } else if hw.iter().all(|x| *x > 0.0 && x.is_finite()) {
        hw
    } else {
        h
    };
    Some((h, bad, start))
}

fn clamp_guess(h: &[f64; 6]) -> [f64; 6] {
    let mx = max_abs(h);
    let mut out = *h;
    for x in out.iter_mut() {
        if !(*x > 0.0) {
            *x = 0.05 * mx;
        }
    }
    out
}

/// Fill the per-cable results of an inextensible solution.
///
/// `cores` / `residual`: the catenary cores and the residual max-norm a solver already
/// evaluated at `big_h` (the same values as evaluated here: reused, not recomputed).
fn finish_inext(model: &CableModel, g: &Geometry, q: &[f64], big_h: &[f64; 6], cores: Option<&[Core; 6]>, residual: Option<f64>, converged: bool, iterations: usize) -> Pose6 {
    let mut out = Pose6::nan(Status::Ok);
    let mut all_pos = true;
    for i in 0..6 {
        // the outputs of catenary_from_h (bitwise), NaN where it has none
        let outs = match cores {
            Some(c) => catenary_statics_outputs_core(g.s[i], g.h[i], big_h[i], &c[i]),
            None => catenary_statics_outputs(g.s[i], g.h[i], big_h[i], q[i]),
        };
        let [v, v_base, t_platform, t_base, length, sag] = outs.unwrap_or([f64::NAN; 6]);
        out.big_h[i] = big_h[i];
        out.v[i] = v;
        out.v_base[i] = v_base;
        out.t_platform[i] = t_platform;
        out.t_base[i] = t_base;
        out.lengths[i] = length;
        out.unstretched[i] = length;
        out.straight[i] = g.chord[i];
        out.delta[i] = length - g.chord[i];
        out.sag[i] = sag;
        let st = state_of(big_h[i], v);
        out.state[i] = st;
        out.cable_status[i] = cable_status_code(st, t_platform, t_base, model.f_min[i], model.f_max[i]);
        all_pos &= big_h[i] > 0.0;
    }
    out.residual = if !all_pos {
        f64::INFINITY
    } else if let Some(r) = residual {
        r
    } else {
        inf_norm(&equilibrium_residual(g, big_h, &out.v))
    };
    out.converged = converged && all_pos && out.residual <= 1e-8 * g.scale;
    out.converged &= all_finite(&out);
    out.iterations = iterations;
    out.status = pose_status(&out);
    out
}

fn pose_status(out: &Pose6) -> Status {
    let any_slack = out.cable_status.iter().any(|&c| c == Status::Slack.code());
    let any_oob = out.cable_status.iter().any(|&c| c == Status::OutOfBounds.code());
    if !out.converged {
        Status::NotConverged
    } else if any_slack {
        Status::Slack
    } else if any_oob {
        Status::OutOfBounds
    } else {
        Status::Ok
    }
}

fn solve_inext(model: &CableModel, g: &Geometry, q: &[f64], opt: &StaticsOptions, warm: Option<&[f64]>) -> Pose6 {
    let run = |h0: [f64; 6]| match opt.method {
        Method::Newton => newton_inext(g, q, h0, opt.tol, opt.max_iter),
        Method::Paper => paper_inext(g, q, h0, opt.tol, opt.max_iter),
    };
    if let Some(w) = warm {
        // (H of row r − 1, H of row r − 2): first the secant prediction 2 H₁ − H₂ (one
        // Newton step on a smooth trajectory instead of two), then H₁ itself
        if w.len() >= 12 {
            let h0: [f64; 6] = std::array::from_fn(|i| 2.0 * w[i] - w[6 + i]);
            if h0.iter().all(|x| *x > 0.0 && x.is_finite()) {
                let r = run(h0);
                let out = finish_inext(model, g, q, &r.big_h, r.cores.as_ref(), r.residual, r.converged, r.iterations);
                if out.converged {
                    return out;
                }
            }
        }
        if w.len() >= 6 && w[..6].iter().all(|x| *x > 0.0 && x.is_finite()) {
            let mut h0 = [0.0; 6];
            h0.copy_from_slice(&w[..6]);
            let r = run(h0);
            let out = finish_inext(model, g, q, &r.big_h, r.cores.as_ref(), r.residual, r.converged, r.iterations);
            if out.converged {
                return out;
            }
        }
    }
    let (h0, bad, start) = match cold_guess(g, q) {
        Some(x) => x,
        None => return Pose6::nan(Status::Singular),
    };
    let r = run(start);
    let out = finish_inext(model, g, q, &r.big_h, r.cores.as_ref(), r.residual, r.converged, r.iterations);
    if bad && !out.converged {
        // report the straight massless H with its non-positive entries (slack), honestly
        let mut o = finish_inext(model, g, q, &h0, None, None, false, r.iterations);
        o.residual = f64::INFINITY;
        // the straight solution already needs a pushing cable: no taut equilibrium
        o.status = Status::Slack;
        return o;
    }
    out
}

// ---------------------------------------------------------------------------------------
// elastic (H, V, L0) per cable
// ---------------------------------------------------------------------------------------

struct Elastic {
    big_h: [f64; 6],
    v: [f64; 6],
    l0: [f64; 6],
    converged: bool,
    iterations: usize,
    residual: f64,
}

fn elastic_resid(g: &Geometry, q: &[f64], ea: &[f64], big_h: &[f64; 6], v: &[f64; 6], l0: &[f64; 6]) -> (Vector6<f64>, [f64; 6], [f64; 6]) {
    let req = equilibrium_residual(g, big_h, v) / g.scale;
    let mut rs = [0.0; 6];
    let mut rh = [0.0; 6];
    for i in 0..6 {
        let (sp, hp) = elastic_endpoint(big_h[i], v[i], l0[i], q[i], ea[i]);
        rs[i] = sp - g.s[i];
        rh[i] = hp - g.h[i];
    }
    (req, rs, rh)
}

fn enorm(r: &(Vector6<f64>, [f64; 6], [f64; 6])) -> f64 {
    nmax(nmax(inf_norm(&r.0), max_abs(&r.1)), max_abs(&r.2))
        + if r.0.iter().chain(r.1.iter()).chain(r.2.iter()).any(|x| !x.is_finite()) { f64::INFINITY } else { 0.0 }
}

fn newton_elastic(g: &Geometry, q: &[f64], ea: &[f64], x0: ([f64; 6], [f64; 6], [f64; 6]), tol: f64, max_iter: usize) -> Elastic {
    let (mut big_h, mut v, mut l0) = x0;
    let mut r = elastic_resid(g, q, ea, &big_h, &v, &l0);
    let mut converged = false;
    let mut it = 0;
    let z = Vector3::z();
    for k in 1..=max_iter {
        if enorm(&r) <= tol {
            converged = true;
            break;
        }
        it = k;
        // Schur complement: per cable, [∂s/∂V ∂s/∂L0; ∂h/∂V ∂h/∂L0] (dV, dL0) = −r_i − [∂s/∂H; ∂h/∂H] dH
        // ⇒ dV_i = α_i + β_i dH_i; then (E + Z diag β) dH = −r_eq − Z α.
        let mut alpha = [0.0; 6];
        let mut beta = [0.0; 6];
        let mut gam = [0.0; 6]; // dL0 = γ + δ dH
        let mut delt = [0.0; 6];
        let mut ok = true;
        for i in 0..6 {
            let j = elastic_jacobian(big_h[i], v[i], l0[i], q[i], ea[i]);
            let (a, b, c, d) = (j[0][1], j[0][2], j[1][1], j[1][2]);
            let det = a * d - b * c;
            if !(det.abs() > 0.0) || !det.is_finite() {
                ok = false;
                break;
            }
            // solve [a b; c d] y = rhs for rhs = (−r_s, −r_h) and (−∂s/∂H, −∂h/∂H)
            let sol = |p: f64, w: f64| ((p * d - b * w) / det, (a * w - c * p) / det);
            let (a0, g0) = sol(-r.1[i], -r.2[i]);
            let (a1, g1) = sol(-j[0][0], -j[1][0]);
            alpha[i] = a0;
            gam[i] = g0;
            beta[i] = a1;
            delt[i] = g1;
        }
        if !ok {
            break;
        }
        let mut m = Matrix6::zeros();
        let mut rhs = -r.0;
        for i in 0..6 {
            let zc = wrench_col(&g.rb[i], &z) / g.scale;
            let ec = wrench_col(&g.rb[i], &(-g.e[i])) / g.scale;
            m.set_column(i, &(ec + zc * beta[i]));
            rhs -= zc * alpha[i];
        }
        let dh = match m.lu().solve(&rhs) {
            Some(d) if d.iter().all(|x| x.is_finite()) => d,
            _ => break,
        };
        let mut dv = [0.0; 6];
        let mut dl = [0.0; 6];
        for i in 0..6 {
            dv[i] = alpha[i] + beta[i] * dh[i];
            dl[i] = gam[i] + delt[i] * dh[i];
        }
        let mut lam = 1.0f64;
        for i in 0..6 {
            if dh[i] < 0.0 {
                lam = lam.min(0.9 * big_h[i] / -dh[i]);
            }
            if dl[i] < 0.0 {
                lam = lam.min(0.9 * l0[i] / -dl[i]);
            }
        }
        let nr = enorm(&r);
        let (mut hn, mut vn, mut ln) = (big_h, v, l0);
        let mut rn = r;
        for _ in 0..60 {
            for i in 0..6 {
                hn[i] = big_h[i] + lam * dh[i];
                vn[i] = v[i] + lam * dv[i];
                ln[i] = l0[i] + lam * dl[i];
            }
            rn = elastic_resid(g, q, ea, &hn, &vn, &ln);
            if enorm(&rn) <= nr || nr <= tol {
                break;
            }
            lam *= 0.5;
        }
        let small = (0..6).all(|i| {
            (lam * dh[i]).abs() <= tol * (hn[i].abs() + 1.0)
                && (lam * dv[i]).abs() <= tol * (vn[i].abs() + 1.0)
                && (lam * dl[i]).abs() <= tol * (ln[i].abs() + 1.0)
        });
        big_h = hn;
        v = vn;
        l0 = ln;
        r = rn;
        let rr = enorm(&r);
        if rr <= tol || small {
            converged = true;
            break;
        }
        if !rr.is_finite() {
            break;
        }
    }
    let residual = nmax(nmax(inf_norm(&r.0) * g.scale, max_abs(&r.1)), max_abs(&r.2));
    let conv = converged && big_h.iter().all(|x| *x > 0.0) && enorm(&r) <= 1e-8;
    Elastic { big_h, v, l0, converged: conv, iterations: it, residual }
}

/// Given H_i, solve each cable's (V_i, L0_i) from its two end-point equations (2 × 2 Newton).
fn cable_vl(g: &Geometry, i: usize, q: f64, ea: f64, big_h: f64, v: &mut f64, l0: &mut f64) -> bool {
    for _ in 0..50 {
        let (sp, hp) = elastic_endpoint(big_h, *v, *l0, q, ea);
        let (rs, rh) = (sp - g.s[i], hp - g.h[i]);
        let j = elastic_jacobian(big_h, *v, *l0, q, ea);
        let (a, b, c, d) = (j[0][1], j[0][2], j[1][1], j[1][2]);
        let det = a * d - b * c;
        if !(det.abs() > 0.0) || !det.is_finite() {
            return false;
        }
        let dv = (-rs * d + b * rh) / det;
        let dl = (-a * rh + c * rs) / det;
        *v += dv;
        *l0 += dl;
        if !(v.is_finite() && l0.is_finite()) {
            return false;
        }
        if dv.abs().max(dl.abs()) <= 1e-15 * (v.abs().max(l0.abs()) + 1.0) {
            return true;
        }
    }
    // the 2 × 2 Newton did not settle to its step test: accept only a small end-point
    // residual (else the caller stops the fixed point and reports non-convergence)
    let (sp, hp) = elastic_endpoint(big_h, *v, *l0, q, ea);
    let r = (sp - g.s[i]).hypot(hp - g.h[i]);
    r <= 1e-10 * (g.s[i] + g.h[i].abs() + l0.abs())
}

fn paper_elastic(g: &Geometry, q: &[f64], ea: &[f64], x0: ([f64; 6], [f64; 6], [f64; 6]), tol: f64, max_iter: usize) -> Elastic {
    let (mut big_h, mut v, mut l0) = x0;
    let lu = g.jt.lu();
    let z = Vector3::z();
    let mut converged = false;
    let mut it = 0;
    for k in 1..=max_iter {
        it = k;
        let mut ok = true;
        for i in 0..6 {
            ok &= cable_vl(g, i, q[i], ea[i], big_h[i], &mut v[i], &mut l0[i]);
        }
        if !ok {
            break;
        }
        let mut b = g.w;
        for i in 0..6 {
            let share = -v[i] - big_h[i] * g.h[i] / g.s[i];
            b -= share * wrench_col(&g.rb[i], &z);
        }
        let t = match lu.solve(&b) {
            Some(t) => t,
            None => break,
        };
        let mut dh = 0.0f64;
        for i in 0..6 {
            let hn = t[i] * g.s[i] / g.chord[i];
            dh = dh.max((hn - big_h[i]).abs());
            big_h[i] = hn;
        }
        if big_h.iter().any(|x| !(*x > 0.0)) {
            break;
        }
        if dh <= tol * max_abs(&big_h) {
            converged = true;
            break;
        }
    }
    if big_h.iter().all(|x| *x > 0.0) {
        for i in 0..6 {
            cable_vl(g, i, q[i], ea[i], big_h[i], &mut v[i], &mut l0[i]);
        }
    }
    let r = elastic_resid(g, q, ea, &big_h, &v, &l0);
    let residual = nmax(nmax(inf_norm(&r.0) * g.scale, max_abs(&r.1)), max_abs(&r.2));
    let conv = converged && big_h.iter().all(|x| *x > 0.0) && enorm(&r) <= 1e-8;
    Elastic { big_h, v, l0, converged: conv, iterations: it, residual }
}

fn finish_elastic(model: &CableModel, g: &Geometry, q: &[f64], ea: &[f64], e: &Elastic) -> Pose6 {
    let mut out = Pose6::nan(Status::Ok);
    for i in 0..6 {
        let (hh, vv, ll) = (e.big_h[i], e.v[i], e.l0[i]);
        out.big_h[i] = hh;
        out.v[i] = vv;
        let vb = -(vv + q[i] * ll);
        out.v_base[i] = vb;
        out.t_platform[i] = hh.hypot(vv);
        out.t_base[i] = hh.hypot(vb);
        out.lengths[i] = if hh > 0.0 { elastic_stretched_length(hh, vv, ll, q[i], ea[i]) } else { f64::NAN };
        out.unstretched[i] = ll;
        out.straight[i] = g.chord[i];
        out.delta[i] = out.lengths[i] - g.chord[i];
        let st = state_of(hh, vv);
        out.state[i] = st;
        out.cable_status[i] = cable_status_code(st, out.t_platform[i], out.t_base[i], model.f_min[i], model.f_max[i]);
    }
    out.converged = e.converged;
    out.iterations = e.iterations;
    out.residual = e.residual;
    out.converged &= all_finite(&out);
    out.status = pose_status(&out);
    out
}

fn solve_elastic(model: &CableModel, g: &Geometry, q: &[f64], ea: &[f64], opt: &StaticsOptions, warm: Option<&[f64]>) -> Pose6 {
    let run = |x0| match opt.method {
        Method::Newton => newton_elastic(g, q, ea, x0, opt.tol, opt.max_iter),
        Method::Paper => paper_elastic(g, q, ea, x0, opt.tol, opt.max_iter),
    };
    if let Some(w) = warm {
        if w.len() >= 18 && w.iter().all(|x| x.is_finite()) && w[..6].iter().all(|x| *x > 0.0) {
            let mut x0 = ([0.0; 6], [0.0; 6], [0.0; 6]);
            x0.0.copy_from_slice(&w[..6]);
            x0.1.copy_from_slice(&w[6..12]);
            x0.2.copy_from_slice(&w[12..18]);
            let e = run(x0);
            if e.converged {
                return finish_elastic(model, g, q, ea, &e);
            }
        }
    }
    // initial guess: the inextensible solution, L0 shortened by the mean strain
    let ini = solve_inext(model, g, q, &StaticsOptions { method: Method::Newton, ..*opt }, None);
    if !ini.big_h.iter().all(|x| *x > 0.0 && x.is_finite()) {
        let mut o = ini;
        o.converged = false;
        o.sag = [f64::NAN; 6];
        o.status = pose_status(&o);
        return o;
    }
    let mut x0 = ([0.0; 6], [0.0; 6], [0.0; 6]);
    for i in 0..6 {
        x0.0[i] = ini.big_h[i];
        x0.1[i] = ini.v[i];
        x0.2[i] = ini.lengths[i] / (1.0 + 0.5 * (ini.t_platform[i] + ini.t_base[i]) / ea[i]);
    }
    let e = run(x0);
    finish_elastic(model, g, q, ea, &e)
}

// ---------------------------------------------------------------------------------------
// straight
// ---------------------------------------------------------------------------------------

fn solve_straight(model: &CableModel, g: &Geometry) -> Pose6 {
    let f = match straight_tensions(g) {
        Some(f) => f,
        None => return Pose6::nan(Status::Singular),
    };
    let mut out = Pose6::nan(Status::Ok);
    let mut hv = [0.0; 6];
    let mut vv = [0.0; 6];
    for i in 0..6 {
        let t = f[i];
        hv[i] = t * g.s[i] / g.chord[i];
        vv[i] = -t * g.h[i] / g.chord[i];
        out.big_h[i] = hv[i];
        out.v[i] = vv[i];
        out.v_base[i] = -vv[i];
        out.t_platform[i] = t;
        out.t_base[i] = t;
        out.lengths[i] = g.chord[i];
        out.unstretched[i] = match &model.ea {
            Some(ea) => g.chord[i] / (1.0 + t / ea[i]),
            None => g.chord[i],
        };
        out.straight[i] = g.chord[i];
        out.delta[i] = 0.0;
        out.sag[i] = 0.0;
        // a straight massless cable cannot droop: only T ≤ 0 is slack
        let st = if t > 0.0 { CableState::Ok } else { CableState::Slack };
        out.state[i] = st;
        out.cable_status[i] = cable_status_code(st, t, t, model.f_min[i], model.f_max[i]);
    }
    out.converged = true;
    out.iterations = 0;
    out.residual = inf_norm(&(g.jt * f - g.w));
    // Jᵀ numerically singular (e.g. all cables horizontal): the "solution" is meaningless
    let finite = hv.iter().chain(vv.iter()).all(|x| x.is_finite());
    if !finite || !(out.residual <= 1e-8 * g.scale) {
        let mut o = Pose6::nan(Status::Singular);
        o.residual = out.residual;
        return o;
    }
    out.status = pose_status(&out);
    out
}

/// Weight per length q_i = ρ_i g [N/m] of the model's cables.
pub fn cable_weights(model: &CableModel) -> Vec<f64> {
    model.cable_mass.iter().map(|r| r * model.g).collect()
}

/// Check that the model and options can be solved: m = 6, EA for the elastic model.
pub fn check_model(model: &CableModel, opt: &StaticsOptions) -> Result<()> {
    if model.n_cables() != 6 {
        return Err(Error::Invalid(format!(
            "catenary statics needs exactly 6 cables (a square equilibrium system), the robot has {}",
            model.n_cables()
        )));
    }
    if opt.kind == CableKind::Elastic && model.ea.is_none() {
        return Err(Error::Invalid("model='elastic' needs the cable stiffness EA (the robot is inextensible)".into()));
    }
    if !(opt.tol > 0.0 && opt.tol < 1.0) {
        return Err(Error::Invalid(format!("tol must be in (0, 1), got {}", opt.tol)));
    }
    if opt.max_iter == 0 || opt.max_iter > 100_000 {
        return Err(Error::Invalid(format!("max_iter must be in 1..=100000, got {}", opt.max_iter)));
    }
    Ok(())
}

/// Statics of one pose. `warm` is an optional initial guess (H (6) for the catenary,
/// (H, V, L0) (18) for the elastic model); it is used only if the solve from it converges.
pub fn solve_pose(
    model: &CableModel,
    data: &mut CableData,
    pose: &[f64; 6],
    opt: &StaticsOptions,
    warm: Option<&[f64]>,
) -> PoseStatics {
    solve_pose6(model, data, pose, opt, warm).into()
}

/// [`solve_pose`] without a heap allocation.
fn solve_pose6(model: &CableModel, data: &mut CableData, pose: &[f64; 6], opt: &StaticsOptions, warm: Option<&[f64]>) -> Pose6 {
    // the weights of cable_weights, on the stack
    let q: [f64; 6] = std::array::from_fn(|i| model.cable_mass.get(i).map_or(f64::NAN, |r| r * model.g));
    let g = match geometry(model, data, pose, &q) {
        Ok(g) => g,
        Err(st) => return Pose6::nan(st),
    };
    match opt.kind {
        CableKind::Catenary => solve_inext(model, &g, &q, opt, warm),
        CableKind::Straight => solve_straight(model, &g),
        CableKind::Elastic => match &model.ea {
            Some(ea) => solve_elastic(model, &g, &q, ea, opt, warm),
            None => Pose6::nan(Status::InvalidInput),
        },
    }
}

/// Statics of one pose as a `Result`: non-convergence → [`Error::Convergence`], singular
/// geometry → [`Error::Singular`], non-finite pose → [`Error::NonFinite`].
pub fn statics(model: &CableModel, pose: &[f64; 6], opt: &StaticsOptions) -> Result<PoseStatics> {
    check_model(model, opt)?;
    crate::error::check_finite("pose", pose)?;
    let mut data = CableData::new(model);
    let r = solve_pose(model, &mut data, pose, opt, None);
    match r.status {
        Status::Singular => Err(Error::Singular { what: "cable geometry (vertical or zero-length cable, or singular Jᵀ)".into(), rcond: 0.0 }),
        _ if !r.converged => Err(Error::Convergence {
            what: format!("catenary statics ({:?}, {:?})", opt.kind, opt.method),
            iterations: r.iterations,
            residual: r.residual,
        }),
        _ => Ok(r),
    }
}

crate::row_outputs! {
    /// Outputs of [`statics_into`] (per pose; the Python names are the dict keys).
    pub struct StaticsOut / StaticsBatch () {
        /// (N, 6) horizontal tensions H [N].
        big_h as "H": f64 = [6],
        /// (N, 6) vertical force on the platform V [N].
        v as "V": f64 = [6],
        /// (N, 6) vertical force on the base anchor [N].
        v_base as "V_base": f64 = [6],
        /// (N, 6) tension at the platform end [N].
        t_platform as "T_platform": f64 = [6],
        /// (N, 6) tension at the base end [N].
        t_base as "T_base": f64 = [6],
        /// (N, 6) stretched arc lengths [m].
        lengths: f64 = [6],
        /// (N, 6) unstretched lengths [m].
        unstretched: f64 = [6],
        /// (N, 6) chords [m].
        straight: f64 = [6],
        /// (N, 6) lengths − straight [m].
        delta: f64 = [6],
        /// (N, 6) sag below the chord [m].
        sag: f64 = [6],
        /// (N, 6) per-cable status codes.
        cable_status: u8 = [6],
        /// (N, 6) per-cable state codes ([`CableState::code`]).
        cable_state: u8 = [6],
        /// (N,) converged.
        converged: bool = [],
        /// (N,) iterations.
        iterations: u32 = [],
        /// (N,) residual.
        residual: f64 = [],
    }
}

/// Statics of `(N, 6)` poses into caller buffers (see [`StaticsOut`]; the warm start
/// restarts at every chunk of [`crate::batch::CHUNK`] poses, so results do not depend
/// on the threads).
pub fn statics_into(exec: &Exec<'_>, model: &CableModel, poses: &[f64], opt: &StaticsOptions, out: StaticsOut<'_>, status: &mut [u8]) -> Result<Done> {
    check_model(model, opt)?;
    let input = Fixed::<6>::new("poses", poses)?;
    let init = || (CableData::new(model), Vec::<f64>::with_capacity(18));
    let kernel = |(data, warm): &mut (CableData, Vec<f64>), pose: &[f64; 6], mut o: StaticsOut<'_>| {
        let w = if opt.warm_start && !warm.is_empty() { Some(&warm[..]) } else { None };
        let res = solve_pose6(model, data, pose, opt, w);
        // the catenary keeps the last two solutions (the secant start), if both converged
        let prev: Option<[f64; 6]> = (opt.kind == CableKind::Catenary && warm.len() >= 6).then(|| std::array::from_fn(|i| warm[i]));
        warm.clear();
        if opt.warm_start && res.converged {
            warm.extend_from_slice(&res.big_h);
            if let Some(p) = prev {
                warm.extend_from_slice(&p);
            }
            if opt.kind == CableKind::Elastic {
                warm.extend_from_slice(&res.v);
                warm.extend_from_slice(&res.unstretched);
            }
        }
        o.big_h.copy_from_slice(&res.big_h);
        o.v.copy_from_slice(&res.v);
        o.v_base.copy_from_slice(&res.v_base);
        o.t_platform.copy_from_slice(&res.t_platform);
        o.t_base.copy_from_slice(&res.t_base);
        o.lengths.copy_from_slice(&res.lengths);
        o.unstretched.copy_from_slice(&res.unstretched);
        o.straight.copy_from_slice(&res.straight);
        o.delta.copy_from_slice(&res.delta);
        o.sag.copy_from_slice(&res.sag);
        o.cable_status.copy_from_slice(&res.cable_status);
        for (d, s) in o.cable_state.iter_mut().zip(&res.state) {
            *d = s.code();
        }
        o.converged[0] = res.converged;
        o.iterations[0] = res.iterations.min(u32::MAX as usize) as u32;
        o.residual[0] = res.residual;
        res.status
    };
    if opt.warm_start {
        batch::run_reset(exec, &input, out, status, init, |(_, warm)| warm.clear(), kernel)
    } else {
        // cold starts: rows are independent, so short chunks spread a few hundred poses
        // over the threads (results do not depend on the chunking)
        batch::run_chunked(exec, COLD_CHUNK, &input, out, status, init, kernel)
    }
}

/// Rows per work item of cold-start statics batches (a pose costs microseconds).
const COLD_CHUNK: usize = 16;

/// Statics of `N` poses (row-major `(N, 6)`), batched on rayon (see the module doc for the
/// warm-start rule). Per-pose failures are status codes, never errors.
pub fn statics_batch(model: &CableModel, poses: &[f64], opt: &StaticsOptions, threads: Threads) -> Result<StaticsBatch> {
    check_model(model, opt)?;
    let n = rows_of("poses", poses, 6)?;
    let mut b = StaticsBatch::alloc(n)?;
    let (v, st) = b.view();
    statics_into(&threads.into(), model, poses, opt, v, st)?;
    Ok(b)
}

/// World-frame points along each cable at one solved pose: `(6, n, 3)` row-major, from
/// the base anchor (point 0) to the platform anchor (point n − 1). Catenary: Eq. (5) in
/// its stable form; elastic: sub-cables of unstretched length σ with platform-end vertical
/// force `V + q (L0 − σ)`; straight: the chord. Slack cables (H ≤ 0) give NaN.
pub fn cable_curves(model: &CableModel, pose: &[f64; 6], res: &PoseStatics, kind: CableKind, n: usize) -> Result<Vec<f64>> {
    if n < 2 || n > 1_000_000 {
        return Err(Error::Invalid(format!("n must be in 2..=1000000, got {n}")));
    }
    crate::error::check_finite("pose", pose)?;
    let q = cable_weights(model);
    let mut data = CableData::new(model);
    let g = geometry(model, &mut data, pose, &q)
        .map_err(|_| Error::Singular { what: "cable geometry".into(), rcond: 0.0 })?;
    let mut out = vec![f64::NAN; 6 * n * 3];
    for i in 0..6 {
        let a = model.base[i];
        let hh = res.big_h.get(i).copied().unwrap_or(f64::NAN);
        if !(hh > 0.0) && kind != CableKind::Straight {
            continue;
        }
        let cat = catenary_from_h(g.s[i], g.h[i], hh, q[i]);
        for k in 0..n {
            let t = k as f64 / (n - 1) as f64;
            let (x, z) = match kind {
                CableKind::Straight => (t * g.s[i], t * g.h[i]),
                CableKind::Catenary => {
                    let x = t * g.s[i];
                    (x, if k == n - 1 { g.h[i] } else { cat.z(x) })
                }
                CableKind::Elastic => {
                    let ea = model.ea.as_ref().and_then(|e| e.get(i).copied()).unwrap_or(f64::INFINITY);
                    let l0 = res.unstretched.get(i).copied().unwrap_or(f64::NAN);
                    let v = res.v.get(i).copied().unwrap_or(f64::NAN);
                    let sig = t * l0;
                    if k == 0 {
                        (0.0, 0.0)
                    } else {
                        elastic_endpoint(hh, v + q[i] * (l0 - sig), sig, q[i], ea)
                    }
                }
            };
            let p = a + x * g.e[i] + Vector3::new(0.0, 0.0, z);
            let o = (i * n + k) * 3;
            out[o] = p.x;
            out[o + 1] = p.y;
            out[o + 2] = p.z;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn home() -> [f64; 6] {
        [0.0, 0.0, -150.0, 0.0, 0.0, 0.0]
    }

    #[test]
    fn fast_home_pose_known_values() {
        // docs/derivations/catenary.md §6: H = 68.45 kN, V = m g/6 = 32.69 kN, ΔS = 0.439 m
        let model = CableModel::fast_2001();
        let r = statics(&model, &home(), &StaticsOptions::default()).unwrap();
        for i in 0..6 {
            assert!((r.v[i] - 20_000.0 * 9.80665 / 6.0).abs() < 1e-6 * r.v[i]);
            assert!((r.big_h[i] - 68.45e3).abs() < 0.01e3, "{}", r.big_h[i]);
            assert!((r.delta[i] - 0.439).abs() < 1e-3, "{}", r.delta[i]);
        }
        assert!(r.converged && r.iterations <= 10);
        let p = statics(&model, &home(), &StaticsOptions { method: Method::Paper, ..Default::default() }).unwrap();
        for i in 0..6 {
            assert!((p.big_h[i] - r.big_h[i]).abs() <= 1e-9 * r.big_h[i]);
        }
    }

    #[test]
    fn paper_iteration_fails_next_to_drooping_cable_newton_does_not() {
        let model = CableModel::fast_2001();
        let pose = [-10.0, -10.0, -150.0, 0.15, -0.15, 0.15];
        let r = statics(&model, &pose, &StaticsOptions::default()).unwrap();
        assert_eq!(r.status, Status::Slack);
        assert_eq!(r.state[3], CableState::Drooping);
        let p = statics(&model, &pose, &StaticsOptions { method: Method::Paper, ..Default::default() });
        assert!(matches!(p, Err(Error::Convergence { .. })));
    }

    #[test]
    fn batch_threads_bitwise_and_warm_start() {
        let model = CableModel::fast_2001();
        let n = 600;
        let poses: Vec<f64> = (0..n)
            .flat_map(|k| {
                let t = k as f64 / 3.0;
                let w = 0.00075;
                [0.01 * t, -0.01 * t, -150.0 - 0.005 * t, -w * t, -w * t, w * t]
            })
            .collect();
        for warm in [false, true] {
            let opt = StaticsOptions { warm_start: warm, ..Default::default() };
            let a = statics_batch(&model, &poses, &opt, Threads::Exactly(1)).unwrap();
            let b = statics_batch(&model, &poses, &opt, Threads::Exactly(2)).unwrap();
            assert_eq!(a, b);
            assert!(a.converged.iter().all(|&c| c));
        }
        let cold = statics_batch(&model, &poses, &StaticsOptions::default(), Threads::Exactly(1)).unwrap();
        let warm = statics_batch(&model, &poses, &StaticsOptions { warm_start: true, ..Default::default() }, Threads::Exactly(1)).unwrap();
        for (a, b) in cold.big_h.iter().zip(&warm.big_h) {
            assert!((a - b).abs() <= 1e-9 * a.abs());
        }
        let ic: u32 = cold.iterations.iter().sum();
        let iw: u32 = warm.iterations.iter().sum();
        // the cold start (the straight solution with half the cable weights hung at the
        // platform, within O(u²) of H) needs two Newton steps here (three from the
        // straight massless H); the warm start's secant prediction one
        assert!(iw < ic, "warm {iw} cold {ic}");
        assert!(cold.iterations.iter().all(|&k| k <= 2), "{:?}", cold.iterations);
    }

    #[test]
    fn elastic_tends_to_inextensible_and_straight_is_direct() {
        let mut p = CableModel::fast_2001();
        p.ea = Some(vec![1e16; 6]);
        let e = statics(&p, &home(), &StaticsOptions { kind: CableKind::Elastic, ..Default::default() }).unwrap();
        let c = statics(&CableModel::fast_2001(), &home(), &StaticsOptions::default()).unwrap();
        for i in 0..6 {
            assert!((e.big_h[i] - c.big_h[i]).abs() < 1e-6 * c.big_h[i]);
        }
        let s = statics(&CableModel::fast_2001(), &home(), &StaticsOptions { kind: CableKind::Straight, ..Default::default() }).unwrap();
        assert!(s.residual < 1e-6 && s.delta.iter().all(|d| *d == 0.0));
    }

    #[test]
    fn regression_non_finite_solution_is_never_converged() {
        // catenary_statics([0,0,-1e6,0,0,0]) reported converged=True with V = −inf, T = inf:
        // the cable weight overflows the catenary (sinh of ~900), and the max-norm of the
        // residual dropped the NaN of ∞ − ∞
        let model = CableModel::fast_2001();
        let b = statics_batch(&model, &[0.0, 0.0, -1e6, 0.0, 0.0, 0.0], &StaticsOptions::default(), Threads::Exactly(1)).unwrap();
        let finite = b.big_h.iter().chain(&b.v).chain(&b.lengths).chain(&b.t_platform).all(|x| x.is_finite());
        assert!(finite || (!b.converged[0] && b.status[0] != Status::Ok.code()), "{b:?}");
        if !finite {
            assert_eq!(b.status[0], Status::NotConverged.code());
        }
        assert!(matches!(statics(&model, &[0.0, 0.0, -1e6, 0.0, 0.0, 0.0], &StaticsOptions::default()), Err(Error::Convergence { .. })) || finite);
        let v = Vector6::new(1.0, f64::NAN, f64::INFINITY, 0.0, 0.0, 1e-14);
        assert!(inf_norm(&v).is_nan());
        assert!(max_abs(&[0.0, f64::NAN, 1.0]).is_nan());
    }

    #[test]
    fn bad_input_is_an_error_or_status() {
        let model = CableModel::fast_2001();
        assert!(matches!(statics(&model, &[f64::NAN, 0.0, -150.0, 0.0, 0.0, 0.0], &StaticsOptions::default()), Err(Error::NonFinite { .. })));
        assert!(statics(&model, &home(), &StaticsOptions { kind: CableKind::Elastic, ..Default::default() }).is_err());
        let b = statics_batch(&model, &[f64::NAN, 0.0, -150.0, 0.0, 0.0, 0.0], &StaticsOptions::default(), Threads::All).unwrap();
        assert_eq!(b.status, vec![Status::InvalidInput.code()]);
        assert!(statics_batch(&model, &[0.0; 5], &StaticsOptions::default(), Threads::All).is_err());
        // vertical cable: base anchor right above the platform anchor → singular geometry
        let a0 = model.base[0];
        let b0 = model.platform[0];
        let pose = [a0.x - b0.x, a0.y - b0.y, -100.0, 0.0, 0.0, 0.0];
        assert!(matches!(statics(&model, &pose, &StaticsOptions::default()), Err(Error::Singular { .. })));
    }
}
