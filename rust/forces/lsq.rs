//! Small dense least-squares kernels: Lawson–Hanson NNLS, Stark–Parker BVLS, and the
//! Householder least-squares solve on a column subset they share.
//!
//! Matrices are **column-major** `m × n` slices (`a[j * m + i]` = A[i, j]): for the cable
//! statics `A = Jᵀ` (6 × m), whose column j is row j of the row-major Jacobian, so no copy
//! is needed. Follows `parakin.reference.forces` step by step, with the same tolerances
//! (see `docs/derivations/forces.md` §4.1–4.2).

/// Machine epsilon.
pub const EPS: f64 = f64::EPSILON;

/// Outcome of one NNLS / BVLS solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LsqStatus {
    /// KKT point reached.
    Converged,
    /// The iteration cap was hit; the iterate is feasible but not optimal.
    MaxIter,
}

/// Scratch buffers (reused across problems of the same size; never reallocated in the
/// hot loop once sized).
#[derive(Debug, Clone, Default)]
pub struct LsqWork {
    q: Vec<f64>,
    rhs: Vec<f64>,
    z: Vec<f64>,
    zs: Vec<f64>,
    x: Vec<f64>,
    r: Vec<f64>,
    w: Vec<f64>,
    cn: Vec<f64>,
    cols: Vec<usize>,
    passive: Vec<bool>,
    cand: Vec<bool>,
    state: Vec<i8>,
    tmp: Vec<f64>,
}

impl LsqWork {
    fn size(&mut self, m: usize, n: usize) {
        let mk = m * n.min(m).max(1) + m;
        if self.q.len() < mk {
            self.q.resize(mk, 0.0);
        }
        for v in [&mut self.rhs, &mut self.r, &mut self.tmp] {
            if v.len() < m {
                v.resize(m, 0.0);
            }
        }
        for v in [&mut self.z, &mut self.zs, &mut self.x, &mut self.w, &mut self.cn] {
            if v.len() < n {
                v.resize(n, 0.0);
            }
        }
        if self.passive.len() < n {
            self.passive.resize(n, false);
            self.cand.resize(n, false);
            self.state.resize(n, 0);
        }
    }
}

/// Least squares `min ‖A_S z − rhs‖` on the columns `cols` of `a` (Householder QR,
/// column order as given). Writes `z` (len `cols.len()`), returns `|R_kk|` of the last
/// column (the norm of the part of that column orthogonal to the span of the others).
/// A column whose Householder diagonal is ≤ 100 ε ‖a_j‖ (numerically dependent on the
/// earlier ones) gets `z_j = 0` (a basic least-squares solution).
fn subset_lstsq(a: &[f64], m: usize, cols: &[usize], rhs_in: &[f64], cn: &[f64], q: &mut [f64], rhs: &mut [f64], z: &mut [f64]) -> f64 {
    let k = cols.len();
    if k == 0 {
        return 0.0;
    }
    for (c, &j) in cols.iter().enumerate() {
        q[c * m..(c + 1) * m].copy_from_slice(&a[j * m..(j + 1) * m]);
    }
    rhs[..m].copy_from_slice(&rhs_in[..m]);
    let mut last_diag = 0.0;
    let kk = k.min(m);
    for c in 0..kk {
        let col = &q[c * m..(c + 1) * m];
        let s = col[c..].iter().map(|v| v * v).sum::<f64>().sqrt();
        let thr = 100.0 * EPS * cn[cols[c]];
        if c == k - 1 {
            last_diag = s;
        }
        if s <= thr || s == 0.0 {
            // dependent column: no reflector, z_c = 0 (diagonal marked 0)
            q[c * m + c] = 0.0;
            continue;
        }
        let xc = col[c];
        let alpha = if xc >= 0.0 { -s } else { s };
        // v = col[c..] with v0 = xc - alpha; |v|² = s² − xc² + (xc − alpha)²
        let v0 = xc - alpha;
        let vn2 = s * s - xc * xc + v0 * v0;
        if vn2 <= 0.0 {
            q[c * m + c] = 0.0;
            continue;
        }
        // apply to later columns and rhs
        for d in (c + 1)..k {
            let (left, right) = q.split_at_mut(d * m);
            let v = &left[c * m..(c + 1) * m];
            let y = &mut right[..m];
            let mut dot = v0 * y[c];
            for i in (c + 1)..m {
                dot += v[i] * y[i];
            }
            let tau = 2.0 * dot / vn2;
            y[c] -= tau * v0;
            for i in (c + 1)..m {
                y[i] -= tau * v[i];
            }
        }
        {
            let v = &q[c * m..(c + 1) * m];
            let mut dot = v0 * rhs[c];
            for i in (c + 1)..m {
                dot += v[i] * rhs[i];
            }
            let tau = 2.0 * dot / vn2;
            rhs[c] -= tau * v0;
            for i in (c + 1)..m {
                rhs[i] -= tau * v[i];
            }
        }
        q[c * m + c] = alpha;
    }
    // back substitution (columns beyond m, if any, stay 0)
    for c in (0..k).rev() {
        if c >= kk {
            z[c] = 0.0;
            continue;
        }
        let mut s = rhs[c];
        for d in (c + 1)..kk {
            s -= q[d * m + c] * z[d];
        }
        let dgl = q[c * m + c];
        z[c] = if dgl != 0.0 { s / dgl } else { 0.0 };
    }
    last_diag
}

fn residual_dual(a: &[f64], m: usize, n: usize, b: &[f64], x: &[f64], r: &mut [f64], w: &mut [f64]) {
    r[..m].copy_from_slice(&b[..m]);
    for j in 0..n {
        let xj = x[j];
        if xj != 0.0 {
            for i in 0..m {
                r[i] -= a[j * m + i] * xj;
            }
        }
    }
    for j in 0..n {
        let mut s = 0.0;
        for i in 0..m {
            s += a[j * m + i] * r[i];
        }
        w[j] = s;
    }
}

/// Scale-aware dual tolerance `10 max(m, n) ε max_j‖a_j‖ (‖b‖ + Σ_j ‖a_j‖ |x_j|)`.
fn dual_tol(cn: &[f64], b: &[f64], x: &[f64], m: usize, n: usize) -> f64 {
    let amax = cn[..n].iter().fold(0.0f64, |s, &v| s.max(v));
    let bn = b[..m].iter().map(|v| v * v).sum::<f64>().sqrt();
    let mag = bn + (0..n).map(|j| cn[j] * x[j].abs()).sum::<f64>();
    10.0 * (m.max(n) as f64) * EPS * amax * mag
}

fn argmax_masked(v: &[f64], mask: &[bool]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (j, (&val, &ok)) in v.iter().zip(mask).enumerate() {
        if ok && best.is_none_or(|b| val > v[b]) {
            best = Some(j);
        }
    }
    best
}

/// Result of [`nnls`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LsqInfo {
    pub rnorm: f64,
    pub iterations: usize,
    pub status: LsqStatus,
}

/// Lawson–Hanson NNLS `min ‖A x − b‖₂, x ≥ 0` (Lawson & Hanson 1974, Ch. 23, with the
/// independence and z-test safeguards of their Fortran code, as kept by scipy).
///
/// `a` column-major `m × n`, `b` (m), solution into `x` (n). `maxiter` caps the inner
/// passes (default `3 n`, as scipy); `tol` overrides the scale-aware dual tolerance.
/// Inputs are assumed finite (callers check).
pub fn nnls(a: &[f64], m: usize, n: usize, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork) -> LsqInfo {
    ws.size(m, n);
    let maxiter = maxiter.unwrap_or(3 * n);
    for j in 0..n {
        ws.cn[j] = a[j * m..(j + 1) * m].iter().map(|v| v * v).sum::<f64>().sqrt();
        ws.passive[j] = false;
        ws.x[j] = 0.0;
    }
    let mut it = 0usize;
    let mut status = LsqStatus::Converged;
    let kmax = m.min(n);
    // outer loop: each pass adds one column; bounded by the inner cap (every outer pass
    // performs at least one inner pass) plus a hard guard.
    for _outer in 0..(maxiter + n + 1) {
        residual_dual(a, m, n, b, &ws.x, &mut ws.r, &mut ws.w);
        let tj = match tol {
            Some(t) => t,
            None => dual_tol(&ws.cn, b, &ws.x, m, n),
        };
        let np = ws.passive[..n].iter().filter(|&&p| p).count();
        if np >= kmax {
            break;
        }
        for j in 0..n {
            ws.cand[j] = !ws.passive[j] && ws.w[j] > tj;
        }
        let mut accepted = None;
        while let Some(t) = argmax_masked(&ws.w[..n], &ws.cand[..n]) {
            ws.cols.clear();
            ws.cols.extend((0..n).filter(|&j| ws.passive[j]));
            ws.cols.push(t);
            let d = subset_lstsq(a, m, &ws.cols, b, &ws.cn, &mut ws.q, &mut ws.rhs, &mut ws.zs);
            let k = ws.cols.len();
            if d <= 100.0 * EPS * ws.cn[t] || ws.zs[k - 1] <= 0.0 {
                ws.cand[t] = false;
                continue;
            }
            accepted = Some(t);
            break;
        }
        let Some(t) = accepted else { break };
        ws.passive[t] = true;
        ws.z[..n].iter_mut().for_each(|v| *v = 0.0);
        for (c, &j) in ws.cols.iter().enumerate() {
            ws.z[j] = ws.zs[c];
        }
        loop {
            it += 1;
            if it > maxiter {
                status = LsqStatus::MaxIter;
                break;
            }
            if (0..n).all(|j| !ws.passive[j] || ws.z[j] > 0.0) {
                ws.x[..n].copy_from_slice(&ws.z[..n]);
                break;
            }
            let mut ja = usize::MAX;
            let mut alpha = f64::INFINITY;
            for j in 0..n {
                if ws.passive[j] && ws.z[j] <= 0.0 {
                    let ratio = ws.x[j] / (ws.x[j] - ws.z[j]);
                    if ratio < alpha {
                        alpha = ratio;
                        ja = j;
                    }
                }
            }
            for j in 0..n {
                ws.x[j] += alpha * (ws.z[j] - ws.x[j]);
            }
            if ja < n {
                ws.x[ja] = 0.0;
            }
            for j in 0..n {
                if ws.passive[j] && ws.x[j] <= 0.0 {
                    ws.passive[j] = false;
                }
                if !ws.passive[j] {
                    ws.x[j] = 0.0;
                }
            }
            ws.cols.clear();
            ws.cols.extend((0..n).filter(|&j| ws.passive[j]));
            subset_lstsq(a, m, &ws.cols, b, &ws.cn, &mut ws.q, &mut ws.rhs, &mut ws.zs);
            ws.z[..n].iter_mut().for_each(|v| *v = 0.0);
            for (c, &j) in ws.cols.iter().enumerate() {
                ws.z[j] = ws.zs[c];
            }
        }
        if status == LsqStatus::MaxIter {
            break;
        }
    }
    for j in 0..n {
        x[j] = if ws.passive[j] { ws.x[j] } else { 0.0 };
    }
    residual_dual(a, m, n, b, x, &mut ws.r, &mut ws.w);
    let rnorm = ws.r[..m].iter().map(|v| v * v).sum::<f64>().sqrt();
    LsqInfo { rnorm, iterations: it, status }
}

/// Stark–Parker BVLS `min ‖A x − b‖₂, lo ≤ x ≤ hi` (Stark & Parker 1995), bounds may be
/// ±∞ (`lo = 0, hi = ∞` is NNLS). Same safeguards and tolerances as [`nnls`]; default cap
/// `10 n + 10` inner passes. Requires `lo ≤ hi` (callers check). A variable with both
/// bounds infinite starts free; rank-deficient free sets get a basic LS solution.
#[allow(clippy::too_many_arguments)]
pub fn bvls(a: &[f64], m: usize, n: usize, b: &[f64], lo: &[f64], hi: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork) -> LsqInfo {
    ws.size(m, n);
    let maxiter = maxiter.unwrap_or(10 * n + 10);
    for j in 0..n {
        ws.cn[j] = a[j * m..(j + 1) * m].iter().map(|v| v * v).sum::<f64>().sqrt();
        ws.state[j] = if lo[j].is_finite() { -1 } else if hi[j].is_finite() { 1 } else { 0 };
        ws.x[j] = match ws.state[j] {
            -1 => lo[j],
            1 => hi[j],
            _ => 0.0,
        };
    }
    // solve for the free variables given the bound ones; result into ws.z (full length)
    fn solve_free(a: &[f64], m: usize, n: usize, b: &[f64], ws: &mut LsqWork) {
        for i in 0..m {
            ws.tmp[i] = b[i];
        }
        for j in 0..n {
            if ws.state[j] != 0 {
                for i in 0..m {
                    ws.tmp[i] -= a[j * m + i] * ws.x[j];
                }
            }
        }
        ws.cols.clear();
        ws.cols.extend((0..n).filter(|&j| ws.state[j] == 0));
        let tmp = std::mem::take(&mut ws.tmp);
        subset_lstsq(a, m, &ws.cols, &tmp, &ws.cn, &mut ws.q, &mut ws.rhs, &mut ws.zs);
        ws.tmp = tmp;
        ws.z[..n].copy_from_slice(&ws.x[..n]);
        for (c, &j) in ws.cols.iter().enumerate() {
            ws.z[j] = ws.zs[c];
        }
    }
    if (0..n).any(|j| ws.state[j] == 0) {
        solve_free(a, m, n, b, ws);
        ws.x[..n].copy_from_slice(&ws.z[..n]);
    }
    let mut it = 0usize;
    let mut status = LsqStatus::Converged;
    for _outer in 0..(maxiter + n + 1) {
        residual_dual(a, m, n, b, &ws.x, &mut ws.r, &mut ws.w);
        let tj = match tol {
            Some(t) => t,
            None => dual_tol(&ws.cn, b, &ws.x, m, n),
        };
        for j in 0..n {
            let score = match ws.state[j] {
                -1 => ws.w[j],
                1 => -ws.w[j],
                _ => f64::NEG_INFINITY,
            };
            ws.cand[j] = ws.state[j] != 0 && lo[j] != hi[j] && score > tj;
            // store the score in w for argmax
            ws.w[j] = score;
        }
        let mut accepted = false;
        while let Some(t) = argmax_masked(&ws.w[..n], &ws.cand[..n]) {
            let old = ws.state[t];
            // independence of column t from the free ones: QR with t last
            ws.state[t] = 0;
            // put t last in the column list
            for i in 0..m {
                ws.tmp[i] = b[i];
            }
            for j in 0..n {
                if ws.state[j] != 0 {
                    for i in 0..m {
                        ws.tmp[i] -= a[j * m + i] * ws.x[j];
                    }
                }
            }
            ws.cols.clear();
            ws.cols.extend((0..n).filter(|&j| ws.state[j] == 0 && j != t));
            ws.cols.push(t);
            let tmp = std::mem::take(&mut ws.tmp);
            let d = subset_lstsq(a, m, &ws.cols, &tmp, &ws.cn, &mut ws.q, &mut ws.rhs, &mut ws.zs);
            ws.tmp = tmp;
            let k = ws.cols.len();
            let zt = ws.zs[k - 1];
            let moves_in = if old == -1 { zt > lo[t] } else { zt < hi[t] };
            if d <= 100.0 * EPS * ws.cn[t] || !moves_in {
                ws.state[t] = old;
                ws.cand[t] = false;
                continue;
            }
            ws.z[..n].copy_from_slice(&ws.x[..n]);
            for (c, &j) in ws.cols.iter().enumerate() {
                ws.z[j] = ws.zs[c];
            }
            accepted = true;
            break;
        }
        if !accepted {
            break;
        }
        loop {
            it += 1;
            if it > maxiter {
                status = LsqStatus::MaxIter;
                break;
            }
            let mut ja = usize::MAX;
            let mut alpha = f64::INFINITY;
            let mut ja_below = false;
            let mut any = false;
            for j in 0..n {
                if ws.state[j] != 0 {
                    continue;
                }
                let below = ws.z[j] <= lo[j];
                let above = ws.z[j] >= hi[j];
                if below || above {
                    any = true;
                    let bound = if below { lo[j] } else { hi[j] };
                    let ratio = (bound - ws.x[j]) / (ws.z[j] - ws.x[j]);
                    if ratio < alpha || ja == usize::MAX {
                        alpha = ratio;
                        ja = j;
                        ja_below = below;
                    }
                }
            }
            if !any {
                ws.x[..n].copy_from_slice(&ws.z[..n]);
                break;
            }
            let alpha = if alpha.is_nan() { 0.0 } else { alpha.clamp(0.0, 1.0) };
            for j in 0..n {
                if ws.state[j] == 0 {
                    ws.x[j] += alpha * (ws.z[j] - ws.x[j]);
                }
            }
            if ja < n {
                ws.x[ja] = if ja_below { lo[ja] } else { hi[ja] };
            }
            for j in 0..n {
                if ws.state[j] == 0 {
                    if ws.x[j] <= lo[j] {
                        ws.x[j] = lo[j];
                        ws.state[j] = -1;
                    } else if ws.x[j] >= hi[j] {
                        ws.x[j] = hi[j];
                        ws.state[j] = 1;
                    }
                }
            }
            solve_free(a, m, n, b, ws);
        }
        if status == LsqStatus::MaxIter {
            break;
        }
    }
    x[..n].copy_from_slice(&ws.x[..n]);
    residual_dual(a, m, n, b, x, &mut ws.r, &mut ws.w);
    let rnorm = ws.r[..m].iter().map(|v| v * v).sum::<f64>().sqrt();
    LsqInfo { rnorm, iterations: it, status }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn colmajor(rows: &[&[f64]]) -> (Vec<f64>, usize, usize) {
        let m = rows.len();
        let n = rows[0].len();
        let mut a = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                a[j * m + i] = rows[i][j];
            }
        }
        (a, m, n)
    }

    #[test]
    fn nnls_known_solution() {
        // A = I, b = (1, -2, 3) → x = (1, 0, 3), rnorm 2
        let (a, m, n) = colmajor(&[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0]]);
        let mut x = vec![0.0; 3];
        let mut ws = LsqWork::default();
        let info = nnls(&a, m, n, &[1.0, -2.0, 3.0], &mut x, None, None, &mut ws);
        assert_eq!(info.status, LsqStatus::Converged);
        assert!((x[0] - 1.0).abs() < 1e-15 && x[1] == 0.0 && (x[2] - 3.0).abs() < 1e-15);
        assert!((info.rnorm - 2.0).abs() < 1e-15);
    }

    #[test]
    fn nnls_duplicate_and_zero_columns() {
        let (a, m, n) = colmajor(&[&[1.0, 1.0, 0.0], &[1.0, 1.0, 0.0]]);
        let mut x = vec![0.0; 3];
        let mut ws = LsqWork::default();
        let info = nnls(&a, m, n, &[2.0, 2.0], &mut x, None, None, &mut ws);
        assert!((x[0] + x[1] - 2.0).abs() < 1e-14);
        assert_eq!(x[2], 0.0);
        assert!(info.rnorm < 1e-14);
    }

    #[test]
    fn bvls_box() {
        // A = I, b = (5, -5, 0.5), bounds [0, 1] → x = (1, 0, 0.5)
        let (a, m, n) = colmajor(&[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0]]);
        let mut x = vec![0.0; 3];
        let mut ws = LsqWork::default();
        let info = bvls(&a, m, n, &[5.0, -5.0, 0.5], &[0.0; 3], &[1.0; 3], &mut x, None, None, &mut ws);
        assert_eq!(info.status, LsqStatus::Converged);
        assert_eq!(x, vec![1.0, 0.0, 0.5]);
        let r = (16.0f64 + 25.0).sqrt();
        assert!((info.rnorm - r).abs() < 1e-14);
    }
}
