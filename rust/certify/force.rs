//! Certified force feasibility for m > 6 cables (`docs/derivations/intervals.md` §3):
//! a feasible tension field over the whole box, `f_F(x) = f_F` constant for m − 6 cables
//! F and `f_S(x) = J_S(x)⁻ᵀ (w(x) − J_F(x)ᵀ f_F)` for the other six S, enclosed by the
//! same Krawczyk operator as the m = 6 test ([`super::tension_box`]). The box is proved
//! when the enclosure of `f_S` lies in the bounds (`f_F` lies in them by construction).
//!
//! Floats only choose the certificate (they do not affect its rigour): S among the
//! 6-subsets of largest `|det J_S(c)|` at the box centre c (a maximal-volume basis: the
//! coefficients of `J_S(c)⁻ᵀ J_F(c)ᵀ` are ≤ 1 in magnitude for the maximum), and the
//! tensions at c from an LP that maximises the margin of the cables of S to their bounds
//! minus a first-order model of the enclosure radius ([`lp_centre`]).

use super::kin::BoxKin;
use super::{contraction, inverse, tension_box, wrench_at, wrench_box, FloatAt, ForceSpec, PROVED, UNDECIDED};
use crate::interval::Interval as I;
use crate::cable::CableModel;
use crate::forces::tension::{tension_row, LpResult, Simplex, TdInputs, TdMethod, TdOptions, TensionWork};
use crate::forces::{force_feasibility, FeasWork, FeasibilityOptions, Verdict, RTOL_RESIDUAL};

/// Bases S tried per box and wrench (in decreasing `|det J_S(c)|`).
const N_BASES: usize = 3;
/// All 6-subsets are ranked up to this many (m ≤ 10); beyond, one greedy basis.
const MAX_SUBSETS: usize = 210;

fn flat(f: &FloatAt) -> Vec<f64> {
    f.jac.iter().flatten().copied().collect()
}

/// Scratch of the float witness test [`infeasible_at`].
pub(super) struct WitnessWork {
    feas: FeasWork,
    td: TensionWork,
    /// Improved closed form (finite bounds only): a cheap pre-test, a feasible answer
    /// skips the bounded least squares.
    pre: Option<TdInputs>,
}

impl WitnessWork {
    pub(super) fn new(spec: &ForceSpec, m: usize) -> Self {
        let opt = TdOptions { method: TdMethod::Improved, fallback: None, rtol: RTOL_RESIDUAL };
        WitnessWork { feas: FeasWork::default(), td: TensionWork::new(m), pre: TdInputs::new(m, &spec.f_min, &spec.f_max, opt).ok() }
    }
}

/// Float witness test at one sample: the bounded least squares says "infeasible" with
/// the residual more than 1e3 times its tolerance (an exact verdict at double precision).
pub(super) fn infeasible_at(f: &FloatAt, m: usize, w: &[f64; 6], spec: &ForceSpec, ws: &mut WitnessWork) -> bool {
    if !spec.f_min.iter().all(|v| v.is_finite()) {
        return false;
    }
    let jac = flat(f);
    if let Some(pre) = &ws.pre {
        let mut t = vec![0.0; m];
        if tension_row(pre, &mut ws.td, &jac, w, &mut t).outcome.success() {
            return false;
        }
    }
    let r = force_feasibility(&jac, m, w, &spec.f_min, &spec.f_max, FeasibilityOptions::default(), &mut ws.feas);
    r.verdict == Verdict::Infeasible
}

fn subsets6(m: usize) -> Vec<[usize; 6]> {
    let mut out = Vec::new();
    let mut s = [0, 1, 2, 3, 4, 5];
    loop {
        out.push(s);
        // next combination in lexicographic order
        let mut i = 6;
        while i > 0 && s[i - 1] == m - 6 + i - 1 {
            i -= 1;
        }
        if i == 0 {
            return out;
        }
        s[i - 1] += 1;
        for j in i..6 {
            s[j] = s[j - 1] + 1;
        }
    }
}

fn n_subsets(m: usize) -> usize {
    (0..6).fold(1usize, |acc, k| acc.saturating_mul(m - k) / (k + 1))
}

/// Greedy pivoted Gram–Schmidt on the rows of J(c) (each step the row of largest
/// residual norm): a basis of large volume when the subsets are too many to rank.
fn greedy_basis(jac: &[[f64; 6]]) -> Option<[usize; 6]> {
    let mut v: Vec<[f64; 6]> = jac.to_vec();
    let mut s = [usize::MAX; 6];
    let mut used = vec![false; v.len()];
    for step in 0..6 {
        let nrm = |r: &[f64; 6]| r.iter().map(|x| x * x).sum::<f64>();
        let p = (0..v.len()).filter(|&i| !used[i]).max_by(|&a, &b| nrm(&v[a]).total_cmp(&nrm(&v[b])).then(b.cmp(&a)))?;
        let n2 = nrm(&v[p]);
        if !(n2 > 0.0) || !n2.is_finite() {
            return None;
        }
        used[p] = true;
        s[step] = p;
        let q: [f64; 6] = std::array::from_fn(|k| v[p][k] / n2.sqrt());
        for i in 0..v.len() {
            if !used[i] {
                let d: f64 = (0..6).map(|k| v[i][k] * q[k]).sum();
                for k in 0..6 {
                    v[i][k] -= d * q[k];
                }
            }
        }
    }
    s.sort_unstable();
    Some(s)
}

/// Up to [`N_BASES`] candidate bases, largest `|det J_S(c)|` first (ties: lexicographic).
fn bases(jac: &[[f64; 6]]) -> Vec<[usize; 6]> {
    let m = jac.len();
    if n_subsets(m) > MAX_SUBSETS {
        return greedy_basis(jac).into_iter().collect();
    }
    let mut all: Vec<([usize; 6], f64)> = subsets6(m)
        .into_iter()
        .map(|s| (s, crate::small::det6(std::array::from_fn(|i| jac[s[i]])).abs()))
        .filter(|(_, d)| d.is_finite() && *d > 0.0)
        .collect();
    all.sort_by(|a, b| b.1.total_cmp(&a.1));
    all.into_iter().take(N_BASES).map(|(s, _)| s).collect()
}

/// Exact QP tension distribution at the centre within `[lo, hi]` (finite), or `None`.
fn qp_at(jac: &[f64], m: usize, w: &[f64; 6], lo: &[f64], hi: &[f64], ws: &mut TensionWork) -> Option<Vec<f64>> {
    let opt = TdOptions { method: TdMethod::Qp, fallback: None, rtol: RTOL_RESIDUAL };
    let inp = TdInputs::new(m, lo, hi, opt).ok()?;
    let mut f = vec![0.0; m];
    let row = tension_row(&inp, ws, jac, w, &mut f);
    (row.outcome.success() && f.iter().all(|v| v.is_finite())).then_some(f)
}

/// Finite upper bounds for the centring: the real ones, or for `f_max = ∞` twice the
/// min-max tension (LP) above `f_min` plus `‖w‖∞` (room for internal forces).
fn effective_hi(jac: &[f64], m: usize, w: &[f64; 6], spec: &ForceSpec, ws: &mut TensionWork) -> Option<Vec<f64>> {
    if spec.f_max.iter().all(|v| v.is_finite()) {
        return Some(spec.f_max.clone());
    }
    let opt = TdOptions { method: TdMethod::LpMax, fallback: None, rtol: RTOL_RESIDUAL };
    let inp = TdInputs::new(m, &spec.f_min, &spec.f_max, opt).ok()?;
    let mut f = vec![0.0; m];
    if !tension_row(&inp, ws, jac, w, &mut f).outcome.success() {
        return None;
    }
    let t = f.iter().fold(f64::NEG_INFINITY, |a, &v| a.max(v));
    let lo_min = spec.f_min.iter().fold(f64::INFINITY, |a, &v| a.min(v));
    let wn = w.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let room = 2.0 * (t - lo_min).max(0.0) + wn;
    let hi: Vec<f64> = (0..m).map(|c| if spec.f_max[c].is_finite() { spec.f_max[c] } else { spec.f_min[c] + room }).collect();
    hi.iter().all(|v| v.is_finite()).then_some(hi)
}

/// Centre tensions for the basis `s`, chosen for the proof: the LP
/// `max t` s.t. `J(c)ᵀ f = w(c)`, `f_min ≤ f ≤ f_max` and, for each cable i = s_j of S,
/// `f_i − ρ_j(f) ≥ f_min,i + t`, `f_i + ρ_j(f) ≤ f_max,i − t` with the first-order model of the
/// Krawczyk radius `ρ_j(f) = κ Σ_l |C_jl| (rad w_l + Σ_k rad(J_kl) f_k)` (C = J_S(c)⁻ᵀ,
/// κ = 1/(1 − β), rad over the box; linear in f since f ≥ f_min ≥ 0). Solved scaled (rows
/// of `Jᵀ` to unit norm, forces to O(1)) by the bounded simplex of
/// [`crate::forces::tension`]. `None` when `f_min < 0` or the LP fails.
#[allow(clippy::too_many_arguments)]
fn lp_centre(jac: &[[f64; 6]], w: &[f64; 6], lo: &[f64], hi: &[f64], s: &[usize; 6], c: &[Vec<f64>], kappa: f64, bk: &BoxKin, wbox: &[I; 6]) -> Option<Vec<f64>> {
    let m = jac.len();
    if lo.iter().any(|&v| !(v >= 0.0)) {
        return None;
    }
    let rad = |v: &I| 0.5 * v.width();
    // ρ_jk and ρ0_j
    let rho: Vec<Vec<f64>> = (0..6).map(|j| (0..m).map(|k| kappa * (0..6).map(|l| c[j][l].abs() * rad(&bk.jac[k][l])).sum::<f64>()).collect()).collect();
    let rho0: Vec<f64> = (0..6).map(|j| kappa * (0..6).map(|l| c[j][l].abs() * rad(&wbox[l])).sum::<f64>()).collect();
    if rho.iter().flatten().chain(&rho0).any(|v| !v.is_finite()) {
        return None;
    }
    let mut rn = [1.0f64; 6];
    for (l, r) in rn.iter_mut().enumerate() {
        let q = (0..m).map(|k| jac[k][l] * jac[k][l]).sum::<f64>().sqrt();
        if q > 0.0 {
            *r = q;
        }
    }
    let mut sc = 1e-300f64;
    for l in 0..6 {
        sc = sc.max((w[l] / rn[l]).abs());
    }
    for k in 0..m {
        sc = sc.max(lo[k].abs()).max(hi[k].abs());
    }
    let span = (0..m).fold(0.0f64, |a, k| a.max(hi[k] - lo[k])) / sc;
    // variables: f (m), t, slacks (12); rows: 6 equilibrium, 6 lower, 6 upper margins
    let (p, n) = (18, m + 13);
    let mut sp = Simplex::default();
    sp.reset(p, n);
    for l in 0..6 {
        for k in 0..m {
            sp.a[l * n + k] = jac[k][l] / rn[l];
        }
        sp.b[l] = w[l] / rn[l] / sc;
    }
    for j in 0..6 {
        let (rl, ru) = (6 + j, 12 + j);
        for k in 0..m {
            sp.a[rl * n + k] = -rho[j][k];
            sp.a[ru * n + k] = rho[j][k];
        }
        sp.a[rl * n + s[j]] += 1.0;
        sp.a[ru * n + s[j]] += 1.0;
        sp.a[rl * n + m] = -1.0;
        sp.a[ru * n + m] = 1.0;
        sp.a[rl * n + m + 1 + j] = -1.0;
        sp.a[ru * n + m + 7 + j] = 1.0;
        sp.b[rl] = (lo[s[j]] + rho0[j]) / sc;
        sp.b[ru] = (hi[s[j]] - rho0[j]) / sc;
    }
    for k in 0..m {
        sp.lo[k] = lo[k] / sc;
        sp.hi[k] = hi[k] / sc;
    }
    sp.lo[m] = -2.0 * span - 1.0;
    sp.hi[m] = f64::INFINITY;
    sp.c[m] = -1.0;
    for q in m + 1..n {
        sp.lo[q] = 0.0;
        sp.hi[q] = f64::INFINITY;
    }
    if sp.solve() != LpResult::Optimal {
        return None;
    }
    let f: Vec<f64> = (0..m).map(|k| (sp.x[k] * sc).clamp(lo[k], hi[k])).collect();
    f.iter().all(|v| v.is_finite()).then_some(f)
}

/// m > 6 box test for one wrench (see the module docs): PROVED or UNDECIDED.
pub(super) fn redundant_box(model: &CableModel, spec: &ForceSpec, wrench: Option<&[f64; 6]>, bk: &BoxKin, centre: &FloatAt) -> u8 {
    let m = model.n_cables();
    if !centre.ok || m <= 6 || !spec.f_min.iter().all(|v| v.is_finite()) {
        return UNDECIDED;
    }
    let jac = flat(centre);
    let wc = wrench_at(model, wrench, &centre.rb_com);
    let mut ws = TensionWork::new(m);
    let Some(hi) = effective_hi(&jac, m, &wc, spec, &mut ws) else { return UNDECIDED };
    let lo = &spec.f_min;
    // infeasible at the centre (no tension distribution at all): nothing to prove
    let Some(f0) = qp_at(&jac, m, &wc, lo, &hi, &mut ws) else { return UNDECIDED };
    let wbox = wrench_box(model, wrench, bk);
    for s in bases(&centre.jac) {
        let a: Vec<[I; 6]> = (0..6).map(|r| std::array::from_fn(|q| bk.jac[s[q]][r])).collect();
        let at: Vec<Vec<f64>> = (0..6).map(|r| (0..6).map(|q| centre.jac[s[q]][r]).collect()).collect();
        let Some(c) = inverse(&at) else { continue };
        let (beta, _) = contraction(&c, &a);
        if !(beta < 1.0) {
            continue;
        }
        let f = lp_centre(&centre.jac, &wc, lo, &hi, &s, &c, 1.0 / (1.0 - beta), bk, &wbox).unwrap_or_else(|| f0.clone());
        // the held tensions are floats inside the real bounds (exact comparisons)
        if !(0..m).filter(|k| !s.contains(k)).all(|k| spec.f_min[k] <= f[k] && f[k] <= spec.f_max[k]) {
            continue;
        }
        if let Some(x) = tension_box(model, wrench, bk, centre, &s, &f) {
            if (0..6).all(|j| spec.f_min[s[j]] <= x[j].lo && x[j].hi <= spec.f_max[s[j]]) {
                return PROVED;
            }
        }
    }
    UNDECIDED
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subsets_are_all_combinations() {
        for m in 6..=10 {
            let s = subsets6(m);
            assert_eq!(s.len(), n_subsets(m));
            assert!(s.windows(2).all(|p| p[0] < p[1]));
            assert!(s.iter().all(|c| c.windows(2).all(|p| p[0] < p[1]) && c[5] < m));
        }
        // binomial coefficients (known values)
        assert_eq!(n_subsets(8), 28);
        assert_eq!(n_subsets(12), 924);
    }
}

