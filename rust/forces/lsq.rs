//! Small dense least-squares kernels: Lawson–Hanson NNLS, Stark–Parker BVLS, and the
//! Householder least-squares solve on a column subset they share.
//!
//! Matrices are **column-major** `m × n` slices (`a[j * m + i]` = A[i, j]): for the cable
//! statics `A = Jᵀ` (6 × m), whose column j is row j of the row-major Jacobian, so no copy
//! is needed. Follows `reference.forces` step by step, with the same tolerances (see
//! `docs/derivations/forces.md` §4.1–4.2), plus three safeguards for arbitrary input:
//!
//! * **Scaling.** Every column and `b` are scaled by powers of two (exact) to norms near 1
//!   (norms computed without overflow or underflow), the scaled problem is solved and the
//!   answer scaled back (`x_j = x̃_j 2^(e_b − e_j)`). The iterates, the tolerances and `rnorm` are therefore
//!   invariant under `A → αA`, `b → βb` and column scaling, anywhere in the double range.
//! * **Rank-revealing subset solves.** Householder QR with column pivoting: a column whose
//!   remaining norm is at rounding level is dependent and gets `z_j = 0` (a basic optimal
//!   solution), whatever its position. Any number of free variables (more than m, zero or
//!   duplicated columns) is handled, never a panic.
//! * **Feasible start for BVLS.** A variable starts at the point of `[lo, hi]` nearest 0
//!   (free when `lo < 0 < hi`), so huge finite bounds never enter the residual.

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
    /// Scaled copy of A (m × n, column-major).
    a: Vec<f64>,
    /// Scaled b (m).
    b: Vec<f64>,
    /// Binary exponents of the column scales of A (n).
    cs: Vec<f64>,
    /// Column norms of the scaled A (in [0.5, 2), or 0).
    cn: Vec<f64>,
    /// Scaled bounds (n).
    lo: Vec<f64>,
    hi: Vec<f64>,
    q: Vec<f64>,
    rhs: Vec<f64>,
    z: Vec<f64>,
    zs: Vec<f64>,
    x: Vec<f64>,
    r: Vec<f64>,
    w: Vec<f64>,
    cols: Vec<usize>,
    perm: Vec<usize>,
    passive: Vec<bool>,
    cand: Vec<bool>,
    state: Vec<i8>,
    tmp: Vec<f64>,
}

impl LsqWork {
    fn size(&mut self, m: usize, n: usize) {
        let mn = m * n;
        for v in [&mut self.a, &mut self.q] {
            if v.len() < mn {
                v.resize(mn, 0.0);
            }
        }
        for v in [&mut self.b, &mut self.rhs, &mut self.r, &mut self.tmp] {
            if v.len() < m {
                v.resize(m, 0.0);
            }
        }
        for v in [&mut self.cs, &mut self.cn, &mut self.lo, &mut self.hi, &mut self.z, &mut self.zs, &mut self.x, &mut self.w] {
            if v.len() < n {
                v.resize(n, 0.0);
            }
        }
        if self.passive.len() < n {
            self.passive.resize(n, false);
            self.cand.resize(n, false);
            self.state.resize(n, 0);
        }
        if self.perm.len() < n {
            self.perm.resize(n, 0);
        }
    }
}

/// Euclidean norm without overflow or underflow: the plain sum of squares when it lies
/// in `(1e-290, 1e290)` (no term can have overflowed, and terms that underflowed are
/// below ε² of the sum), else scaled by the largest modulus. The solvers work on
/// problems scaled to unit column norms, so the division-free path is the common one.
#[inline]
pub fn scaled_norm(v: &[f64]) -> f64 {
    let mut s = 0.0;
    for &x in v {
        s += x * x;
    }
    if s > 1e-290 && s < 1e290 {
        return s.sqrt();
    }
    scaled_norm_slow(v)
}

fn scaled_norm_slow(v: &[f64]) -> f64 {
    let mx = v.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
    if mx == 0.0 || !mx.is_finite() {
        return mx;
    }
    let s: f64 = v.iter().map(|&x| (x / mx) * (x / mx)).sum();
    mx * s.sqrt()
}

/// `x` is finite (`x − x` is 0 exactly then, NaN for ±∞ and NaN): as `f64::is_finite`,
/// but one subtraction and one comparison, which the compiler does not merge with the
/// comparisons around it into an integer classification of the bits (longer).
#[inline(always)]
fn finite(x: f64) -> bool {
    x - x == 0.0
}

/// Dependence threshold of a unit-norm column's remaining part.
const DEP: f64 = 100.0 * EPS;

/// Least squares `min ‖A_S z − rhs‖` on the columns `cols` of the scaled `a` (unit-norm
/// or zero columns) by Householder QR with column pivoting. With `last_fixed` the last
/// column is kept out of the pivoting and reduced after all the others, and the norm of
/// its part orthogonal to their span is returned (the independence test of NNLS/BVLS);
/// otherwise 0 is returned. Columns whose remaining norm is ≤ [`DEP`] are dependent and
/// get `z = 0`. Writes `z` (len `cols.len()`, in the order of `cols`).
#[allow(clippy::too_many_arguments)]
fn subset_lstsq(a: &[f64], m: usize, cols: &[usize], rhs_in: &[f64], last_fixed: bool, q: &mut [f64], rhs: &mut [f64], z: &mut [f64], perm: &mut [usize]) -> f64 {
    let k = cols.len();
    for zc in z[..k].iter_mut() {
        *zc = 0.0;
    }
    if k == 0 || m == 0 {
        return 0.0;
    }
    for (c, &j) in cols.iter().enumerate() {
        q[c * m..(c + 1) * m].copy_from_slice(&a[j * m..(j + 1) * m]);
        perm[c] = c;
    }
    rhs[..m].copy_from_slice(&rhs_in[..m]);
    let npiv = if last_fixed { k - 1 } else { k };
    let mut rank = 0usize;
    // pivoted Householder steps on the first npiv columns
    for c in 0..npiv.min(m) {
        let mut best = c;
        let mut bn = -1.0f64;
        for p in c..npiv {
            let nrm = scaled_norm(&q[p * m + c..(p + 1) * m]);
            if nrm > bn {
                bn = nrm;
                best = p;
            }
        }
        if !(bn > DEP) {
            break;
        }
        swap_cols(q, m, c, best);
        perm.swap(c, best);
        if !householder(q, m, k, c, rhs) {
            break;
        }
        rank = c + 1;
    }
    let mut last_diag = 0.0;
    if last_fixed {
        // bring the fixed last column next to the independent ones and reduce it
        let lc = k - 1;
        if rank < lc {
            swap_cols(q, m, rank, lc);
            perm.swap(rank, lc);
        }
        if rank < m {
            last_diag = scaled_norm(&q[rank * m + rank..(rank + 1) * m]);
            if last_diag > DEP && householder(q, m, rank + 1, rank, rhs) {
                rank += 1;
            }
        }
    }
    // back substitution on the independent columns
    for c in (0..rank).rev() {
        let mut sum = rhs[c];
        for d in (c + 1)..rank {
            sum -= q[d * m + c] * z[perm[d]];
        }
        let dgl = q[c * m + c];
        z[perm[c]] = if dgl != 0.0 && dgl.is_finite() { sum / dgl } else { 0.0 };
        if !z[perm[c]].is_finite() {
            z[perm[c]] = 0.0;
        }
    }
    last_diag
}

fn swap_cols(q: &mut [f64], m: usize, i: usize, j: usize) {
    if i == j {
        return;
    }
    let (lo, hi) = if i < j { (i, j) } else { (j, i) };
    let (left, right) = q.split_at_mut(hi * m);
    left[lo * m..(lo + 1) * m].swap_with_slice(&mut right[..m]);
}

/// Householder reflector zeroing column `c` below row `c`, applied to columns `c+1..k`
/// and to `rhs`; stores the diagonal at `q[c*m + c]`. False if the column is zero.
fn householder(q: &mut [f64], m: usize, k: usize, c: usize, rhs: &mut [f64]) -> bool {
    let sn = scaled_norm(&q[c * m + c..(c + 1) * m]);
    if !(sn > 0.0) || !sn.is_finite() {
        return false;
    }
    let xc = q[c * m + c];
    let alpha = if xc >= 0.0 { -sn } else { sn };
    let v0 = xc - alpha;
    // |v|² = |x|² − xc² + v0² = 2 sn (sn + |xc|)
    let vn2 = 2.0 * sn * (sn + xc.abs());
    if !(vn2 > 0.0) {
        return false;
    }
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
    true
}

/// `r = b − A x`, `w = Aᵀ r` on the scaled problem.
fn residual_dual(a: &[f64], m: usize, n: usize, b: &[f64], x: &[f64], r: &mut [f64], w: &mut [f64]) {
    let r = &mut r[..m];
    r.copy_from_slice(&b[..m]);
    // the same operations in the same order, on column slices (no per-element bounds checks)
    for (col, &xj) in a[..m * n].chunks_exact(m).zip(&x[..n]) {
        if xj != 0.0 {
            for (ri, &aij) in r.iter_mut().zip(col) {
                *ri -= aij * xj;
            }
        }
    }
    for (col, wj) in a[..m * n].chunks_exact(m).zip(w[..n].iter_mut()) {
        let mut s = 0.0;
        for (&aij, &ri) in col.iter().zip(r.iter()) {
            s += aij * ri;
        }
        *wj = s;
    }
}

/// Scale-aware dual tolerance `10 max(m, n) ε max_j‖a_j‖ (‖b‖ + Σ_j ‖a_j‖ |x_j|)` (on
/// the scaled problem; the same rule on the original one up to the powers of two).
fn dual_tol(cn: &[f64], b: &[f64], x: &[f64], m: usize, n: usize) -> f64 {
    let amax = cn[..n].iter().fold(0.0f64, |s, &v| s.max(v));
    let bn = scaled_norm(&b[..m]);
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

/// `x · 2^e`, exact whenever the result is a normal number (applied in steps so that no
/// intermediate power of two over- or underflows).
pub fn mul_pow2(x: f64, e: i32) -> f64 {
    let mut x = x;
    let mut e = e;
    while e != 0 && x != 0.0 && x.is_finite() {
        let step = e.clamp(-1000, 1000);
        x *= f64::from_bits(((step + 1023) as u64) << 52);
        e -= step;
    }
    x
}

/// Binary exponent that brings a positive finite `v` near 1 (`v · 2^−e ∈ [2^−½, 2^½)`,
/// `e = round(log2 v)`); 0 for zero or non-finite values. Read off the bits for normal
/// numbers (`v = f 2^E`, f ∈ [1, 2): e = E, or E + 1 when f ≥ √2).
fn pow2_exponent(v: f64) -> i32 {
    if !(f64::MIN_POSITIVE..=f64::MAX).contains(&v) {
        return if v > 0.0 && v.is_finite() { v.log2().round() as i32 } else { 0 };
    }
    // f ≥ √2 exactly when the mantissa bits are ≥ those of `SQRT_2`: adding their
    // complement to 2^52 then carries into the exponent field (no branch)
    const ROUND: u64 = (1 << 52) - (std::f64::consts::SQRT_2.to_bits() & 0x000f_ffff_ffff_ffff);
    ((v.to_bits() + ROUND) >> 52) as i32 - 1023
}

/// Scale the problem into the workspace by powers of two (exact): `ws.a` = A with
/// columns of norm in [0.5, 2) (zero columns stay zero), `ws.b` = b likewise. Column
/// exponents go to `ws.cs` (as f64), the exponent of b is returned. `a` is column-major,
/// or row-major with `row_major` (then transposed on the way into `ws.a`).
#[inline(always)]
fn scale_problem_layout(a: &[f64], m: usize, n: usize, row_major: bool, b: &[f64], ws: &mut LsqWork) -> i32 {
    for j in 0..n {
        let dst = &mut ws.a[j * m..(j + 1) * m];
        if row_major {
            for (i, d) in dst.iter_mut().enumerate() {
                *d = a[i * n + j];
            }
        } else {
            dst.copy_from_slice(&a[j * m..(j + 1) * m]);
        }
        let e = pow2_exponent(scaled_norm(dst));
        ws.cs[j] = e as f64;
        scale_pow2_in_place(dst, -e);
        ws.cn[j] = scaled_norm(dst);
    }
    ws.b[..m].copy_from_slice(&b[..m]);
    let eb = pow2_exponent(scaled_norm(&ws.b[..m]));
    scale_pow2_in_place(&mut ws.b[..m], -eb);
    eb
}

/// [`scale_pow2`] in place.
#[inline]
fn scale_pow2_in_place(v: &mut [f64], e: i32) {
    if e == 0 {
        return;
    }
    if (-1000..=1000).contains(&e) {
        let f = f64::from_bits(((e + 1023) as u64) << 52);
        for x in v.iter_mut() {
            *x *= f;
        }
    } else {
        for x in v.iter_mut() {
            *x = mul_pow2(*x, e);
        }
    }
}

/// `x_j = x̃_j 2^(e_b − e_j)`.
#[inline]
fn unscale(xt: f64, eb: i32, ej: f64) -> f64 {
    let e = eb - ej as i32;
    if (-1000..=1000).contains(&e) {
        // what `mul_pow2` does in one step, bitwise
        xt * f64::from_bits(((e + 1023) as u64) << 52)
    } else {
        mul_pow2(xt, e)
    }
}

/// Per-column dual threshold of the scaled problem: the user's `tol` (original units,
/// on `w_j = a_jᵀ r`) becomes `tol 2^−(e_j + e_b)`; else the scale-aware default.
#[inline]
fn col_tol(tol: Option<f64>, default: f64, eb: i32, ej: f64) -> f64 {
    match tol {
        Some(t) => mul_pow2(t, -(ej as i32) - eb),
        None => default,
    }
}

/// Lawson–Hanson NNLS `min ‖A x − b‖₂, x ≥ 0` (Lawson & Hanson 1974, Ch. 23, with the
/// independence and z-test safeguards of their Fortran code, as kept by scipy), on the
/// column- and b-scaled problem (see the module doc).
///
/// `a` column-major `m × n`, `b` (m), solution into `x` (n). `maxiter` caps the inner
/// passes (default `3 n`, as scipy); `tol` overrides the scale-aware dual tolerance (in
/// the units of `Aᵀ r`). Inputs are assumed finite (callers check).
///
/// The QR factorisation of the passive columns is updated, not recomputed: the workspace
/// holds `Ã = Qᵀ A` (all n columns) and `c = Qᵀ b`, whose first k rows of the passive
/// columns are the triangular R (in the order the columns entered). A column t enters by
/// one Householder reflection of rows k..m (its remaining norm `‖Ã[k.., t]‖` is the
/// independence test, the sign of `Ã[k.., t]·c[k..]` the z-test, before anything is
/// changed), and leaves by deleting its column of R and re-triangularising the
/// Hessenberg rest with Givens rotations of adjacent rows. The dual of the current
/// solution is `w_j = Ã[k.., j]·c[k..]` (= `a_jᵀ (b − A_P z)`), O((m − k)(n − k)).
#[allow(clippy::too_many_arguments)]
pub fn nnls(a: &[f64], m: usize, n: usize, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork) -> LsqInfo {
    nnls_layout(a, m, n, false, b, x, maxiter, tol, ws)
}

/// [`nnls`] on a row-major `m × n` matrix (`a[i * n + j]` = A[i, j]), transposed while
/// it is scaled (no separate copy).
#[allow(clippy::too_many_arguments)]
pub fn nnls_row_major(a: &[f64], m: usize, n: usize, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork) -> LsqInfo {
    nnls_layout(a, m, n, true, b, x, maxiter, tol, ws)
}

/// Dispatch to [`nnls_core`] with the common sizes as constants (the statics and the
/// benchmarks' 6 × 6 and 6 × 8), so its loops are unrolled; the same operations in the
/// same order as the general case, hence the same results bitwise.
#[allow(clippy::too_many_arguments)]
fn nnls_layout(a: &[f64], m: usize, n: usize, row_major: bool, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork) -> LsqInfo {
    let info = nnls_layout_checked(a, m, n, row_major, b, x, maxiter, tol, ws, false);
    // never `None` without the check
    info.unwrap_or(LsqInfo { rnorm: f64::NAN, iterations: 0, status: LsqStatus::Converged })
}

/// [`nnls_layout`]; with `check_finite`, `None` (and `x` unspecified) when an entry of
/// `a` or `b` is not finite. The fixed sizes look at the entries only when a column's
/// sum of squares is not finite.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn nnls_layout_checked(a: &[f64], m: usize, n: usize, row_major: bool, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork, check_finite: bool) -> Option<LsqInfo> {
    let sized = a.len() >= m * n && b.len() >= m && x.len() >= n;
    let avx2 = crate::small::has_avx2();
    match (m, n) {
        (6, 6) if sized => nnls_fixed_checked::<6, 6>(avx2, a, row_major, b, x, maxiter, tol, check_finite),
        (6, 7) if sized => nnls_fixed_checked::<6, 7>(avx2, a, row_major, b, x, maxiter, tol, check_finite),
        (6, 8) if sized => nnls_fixed_checked::<6, 8>(avx2, a, row_major, b, x, maxiter, tol, check_finite),
        _ if check_finite && (any_non_finite(&a[..(m * n).min(a.len())]) || any_non_finite(&b[..m.min(b.len())])) => None,
        _ => Some(nnls_core(a, m, n, row_major, b, x, maxiter, tol, ws)),
    }
}

/// [`nnls_row_major`], or `None` (and `x` unspecified) when an entry of `a` (its first
/// `m n`) or `b` (its first `m`) is not finite.
#[allow(clippy::too_many_arguments)]
pub fn nnls_row_major_finite(a: &[f64], m: usize, n: usize, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork) -> Option<LsqInfo> {
    nnls_layout_checked(a, m, n, true, b, x, maxiter, tol, ws, true)
}

/// Any non-finite value (no short circuit, integer lanes, so the test vectorises): the
/// exponent field is all ones exactly when `(bits & EXP) + 2^52` carries into bit 63.
#[inline]
pub(crate) fn any_non_finite(v: &[f64]) -> bool {
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    v.iter().fold(0u64, |acc, x| acc | ((x.to_bits() & EXP) + (1 << 52))) >> 63 != 0
}

/// [`nnls`] through the general, workspace-based path whatever the size (the reference of
/// the fixed-size path in the tests).
#[cfg(test)]
#[allow(clippy::too_many_arguments)]
fn nnls_general(a: &[f64], m: usize, n: usize, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork) -> LsqInfo {
    nnls_core(a, m, n, false, b, x, maxiter, tol, ws)
}

/// `f::<…, K>(args)` with the run-time `k` as the constant `K` (0..=7; the loops over the
/// rows `K..M` then have constant bounds and unroll), else `f::<…, { usize::MAX }>`, the
/// run-time form.
macro_rules! with_k {
    (rt $k:expr, $f:ident::<$($g:ident),*>($($a:expr),*)) => {
        $f::<$($g,)* { usize::MAX }>($k, $($a),*)
    };
    ($k:expr, $f:ident::<$($g:ident),*>($($a:expr),*)) => {
        match $k {
            0 => $f::<$($g,)* 0>($k, $($a),*),
            1 => $f::<$($g,)* 1>($k, $($a),*),
            2 => $f::<$($g,)* 2>($k, $($a),*),
            3 => $f::<$($g,)* 3>($k, $($a),*),
            4 => $f::<$($g,)* 4>($k, $($a),*),
            5 => $f::<$($g,)* 5>($k, $($a),*),
            6 => $f::<$($g,)* 6>($k, $($a),*),
            7 => $f::<$($g,)* 7>($k, $($a),*),
            _ => $f::<$($g,)* { usize::MAX }>($k, $($a),*),
        }
    };
}

/// The first row `K` of a lane loop (`k` itself when `K` is `usize::MAX`).
#[inline(always)]
fn row0<const K: usize>(k: usize) -> usize {
    if K == usize::MAX {
        k
    } else {
        K
    }
}

/// The dual `w_j = Σ_{i ≥ k} Ã[i, j] c_i` of every column, row by row (each lane in the
/// order of the scalar dot product, from 0).
#[inline(always)]
fn dual_rows<const M: usize, const N: usize, const K: usize>(k: usize, q: &[[f64; N]; M], c: &[f64; M]) -> [f64; N] {
    let k = row0::<K>(k);
    let mut w = [0.0f64; N];
    for i in k..M {
        let ci = c[i];
        for j in 0..N {
            w[j] += q[i][j] * ci;
        }
    }
    w
}

/// [`entering_reflector`] at step `k` (as the constant `K`).
#[inline(always)]
fn enter_rows<const M: usize, const K: usize>(k: usize, u: &[f64; M], c: &[f64; M]) -> Option<Reflector> {
    entering_reflector(u, c, row0::<K>(k))
}

/// [`reflect`] of the right-hand side at step `k` (as the constant `K`).
#[inline(always)]
fn reflect_rhs<const M: usize, const K: usize>(k: usize, c: &mut [f64; M], vt: &[f64; M], h: &Reflector) {
    reflect(c, vt, row0::<K>(k), M, h)
}

/// [`reflect`] on every column of the row-stored `Ã` (rows k..M), lane by lane.
#[inline(always)]
fn reflect_rows<const M: usize, const N: usize, const K: usize>(k: usize, q: &mut [[f64; N]; M], vt: &[f64; M], h: &Reflector) {
    let k = row0::<K>(k);
    if k >= M {
        return;
    }
    let mut tau = [0.0f64; N];
    for j in 0..N {
        tau[j] = h.v0 * q[k][j];
    }
    for i in (k + 1)..M {
        for j in 0..N {
            tau[j] += vt[i] * q[i][j];
        }
    }
    for tj in tau.iter_mut() {
        *tj = 2.0 * *tj / h.vn2;
    }
    for j in 0..N {
        q[k][j] -= tau[j] * h.v0;
    }
    for i in (k + 1)..M {
        for j in 0..N {
            q[i][j] -= tau[j] * vt[i];
        }
    }
}

/// The Euclidean norms of the columns of a row-stored `M × N` matrix (each as
/// [`scaled_norm`], the sums of squares lane by lane), and whether every sum of squares
/// is finite (false when an entry is not).
#[inline(always)]
fn col_norms<const M: usize, const N: usize>(q: &[[f64; N]; M]) -> ([f64; N], bool) {
    let mut s = [0.0f64; N];
    for row in q {
        for j in 0..N {
            s[j] += row[j] * row[j];
        }
    }
    norms_from_sums::<M, N>(q, s)
}

/// [`col_norms`] from the sums of squares `s` of the columns of `q`.
#[inline(always)]
fn norms_from_sums<const M: usize, const N: usize>(q: &[[f64; N]; M], s: [f64; N]) -> ([f64; N], bool) {
    let mut nrm = s.map(f64::sqrt);
    if !s.iter().fold(true, |ok, &v| ok & (v > 1e-290) & (v < 1e290)) {
        for j in 0..N {
            if !(s[j] > 1e-290 && s[j] < 1e290) {
                nrm[j] = scaled_norm_slow(&std::array::from_fn::<f64, M, _>(|i| q[i][j]));
            }
        }
    }
    (nrm, s.iter().fold(true, |ok, &v| ok & v.is_finite()))
}

/// The first index of the largest of `key` (none of them NaN; ±0 compare equal), none
/// when every key is −∞: the index the scan `if v > best` from index 0 keeps. On
/// x86-64 with N ≤ 8: the maximum as a tree of lane maxima (no key is NaN, so it does
/// not depend on the order it is taken in; it is one of the keys), then the first lane
/// equal to it from the comparison mask.
#[inline(always)]
fn first_argmax<const N: usize>(key: &[f64; N]) -> Option<usize> {
    #[cfg(target_arch = "x86_64")]
    if N <= 8 {
        use std::arch::x86_64::*;
        let p: [f64; 8] = std::array::from_fn(|j| if j < N { key[j] } else { f64::NEG_INFINITY });
        // SAFETY: SSE2 is part of the x86-64 baseline; the loads read p[0..8]
        let (best, hit) = unsafe {
            let pp = p.as_ptr();
            let (a0, a1, a2, a3) = (_mm_loadu_pd(pp), _mm_loadu_pd(pp.add(2)), _mm_loadu_pd(pp.add(4)), _mm_loadu_pd(pp.add(6)));
            let m = _mm_max_pd(_mm_max_pd(a0, a2), _mm_max_pd(a1, a3));
            let m = _mm_max_pd(m, _mm_unpackhi_pd(m, m));
            let b = _mm_unpacklo_pd(m, m);
            let hit = _mm_movemask_pd(_mm_cmpeq_pd(a0, b))
                | (_mm_movemask_pd(_mm_cmpeq_pd(a1, b)) << 2)
                | (_mm_movemask_pd(_mm_cmpeq_pd(a2, b)) << 4)
                | (_mm_movemask_pd(_mm_cmpeq_pd(a3, b)) << 6);
            (_mm_cvtsd_f64(b), hit as u32)
        };
        let t = (hit | (1 << 8)).trailing_zeros() as usize;
        return if best == f64::NEG_INFINITY || t >= N { None } else { Some(t) };
    }
    let mut best = key[0];
    let mut t = 0;
    for (j, &v) in key.iter().enumerate().skip(1) {
        if v > best {
            best = v;
            t = j;
        }
    }
    if best == f64::NEG_INFINITY {
        None
    } else {
        Some(t)
    }
}

/// One outer pass of [`nnls_fixed_body`] at step `k` (as the constant `K`): the duals,
/// the entering column (by decreasing dual, the first index of a tie first), its
/// reflection on every column and the right-hand side, and the passive solution with it
/// (as [`solve_rows`] at `k + 1`). `None` when no column enters.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn outer_step<const M: usize, const N: usize, const K: usize>(k: usize, q: &mut [[f64; N]; M], c: &mut [f64; M], thr: &[f64; N], thr_nonneg: bool, passive: &mut [bool; N], cols: &mut [usize; M], z: &mut [f64; N], zs: &mut [f64; M]) -> Option<bool> {
    // the dual w_j = Ã[k.., j]·c[k..] of every column, row by row
    let w = dual_rows::<M, N, K>(k, q, c);
    // the candidates' duals (−∞ elsewhere: a candidate's dual exceeds its threshold, so
    // it is > −∞ and not NaN); tried by decreasing dual, the first index of a tie first
    // (as `argmax_masked`)
    let mut key = [f64::NEG_INFINITY; N];
    if thr_nonneg {
        // a passive column is zero in rows k.. (see `nnls_fixed_body`), so its dual is ±0
        // and never exceeds a threshold ≥ 0 (nor a NaN one)
        for j in 0..N {
            key[j] = if w[j] > thr[j] { w[j] } else { f64::NEG_INFINITY };
        }
    } else {
        for j in 0..N {
            key[j] = if !passive[j] & (w[j] > thr[j]) { w[j] } else { f64::NEG_INFINITY };
        }
    }
    let (t, vt, refl) = loop {
        // the largest key, then the first index holding it (none when every key is −∞)
        let t = first_argmax::<N>(&key)?;
        key[t] = f64::NEG_INFINITY;
        let u: [f64; M] = std::array::from_fn(|i| q[i][t]);
        if let Some(refl) = enter_rows::<M, K>(k, &u, c) {
            break (t, u, refl);
        }
    };
    // bring column t in (as `apply_entering`, on every column, then column t set)
    reflect_rows::<M, N, K>(k, q, &vt, &refl);
    reflect_rhs::<M, K>(k, c, &vt, &refl);
    let k = row0::<K>(k);
    q[k][t] = refl.alpha;
    for row in q[k + 1..].iter_mut() {
        row[t] = 0.0;
    }
    passive[t] = true;
    cols[k] = t;
    Some(solve_at(k + 1, q, c, cols, z, zs))
}

/// `z` from `R z_P = c[..k]` on the row-stored `Ã` (as [`solve_passive`]); whether every
/// passive `z_j` (the only entries not set to 0) is > 0.
#[inline(always)]
fn solve_rows<const M: usize, const N: usize, const K: usize>(k: usize, q: &[[f64; N]; M], c: &[f64; M], cols: &[usize; M], z: &mut [f64; N], zs: &mut [f64; M]) -> bool {
    solve_at(row0::<K>(k), q, c, cols, z, zs)
}

/// [`solve_rows`] at the run-time `k` (constant where it is inlined with one).
#[inline(always)]
fn solve_at<const M: usize, const N: usize>(k: usize, q: &[[f64; N]; M], c: &[f64; M], cols: &[usize; M], z: &mut [f64; N], zs: &mut [f64; M]) -> bool {
    *z = [0.0; N];
    let mut pos = true;
    for p in (0..k.min(M)).rev() {
        let mut sum = c[p];
        for d in (p + 1)..k.min(M) {
            sum -= q[p][cols[d]] * zs[d];
        }
        let dgl = q[p][cols[p]];
        // sum / dgl when dgl ≠ 0 is finite and so is the quotient, else 0 (a zero dgl
        // makes the quotient ±∞ or NaN)
        let zq = sum / dgl;
        let zp = if finite(dgl) & finite(zq) { zq } else { 0.0 };
        zs[p] = zp;
        z[cols[p]] = zp;
        pos &= zp > 0.0;
    }
    pos
}

/// [`nnls_fixed_body`] compiled for AVX2 (the same IEEE operations, no FMA contraction:
/// bitwise the same values; the lane loops over the columns in wider registers).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn nnls_fixed_avx2<const M: usize, const N: usize>(a: &[f64], row_major: bool, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, check_finite: bool) -> Option<LsqInfo> {
    nnls_fixed_body::<M, N>(a, row_major, b, x, maxiter, tol, check_finite)
}

/// [`nnls_fixed_body`] for the baseline target.
#[inline(never)]
fn nnls_fixed_base<const M: usize, const N: usize>(a: &[f64], row_major: bool, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, check_finite: bool) -> Option<LsqInfo> {
    nnls_fixed_body::<M, N>(a, row_major, b, x, maxiter, tol, check_finite)
}

/// [`nnls_fixed_body`], on AVX2 when `avx2` (the result of [`crate::small::has_avx2`]).
/// With `check_finite`, `None` when an entry of `a` or `b` is not finite (else always
/// `Some`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn nnls_fixed_checked<const M: usize, const N: usize>(avx2: bool, a: &[f64], row_major: bool, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, check_finite: bool) -> Option<LsqInfo> {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is the run-time detection result
        return unsafe { nnls_fixed_avx2::<M, N>(a, row_major, b, x, maxiter, tol, check_finite) };
    }
    let _ = avx2;
    nnls_fixed_base::<M, N>(a, row_major, b, x, maxiter, tol, check_finite)
}

/// Whether `m × n` has a fixed-size kernel ([`nnls_rows_fixed`]).
pub(crate) fn has_fixed_size(m: usize, n: usize) -> bool {
    matches!((m, n), (6, 6) | (6, 7) | (6, 8))
}

/// [`nnls_row_major_finite`] on consecutive row-major problems of a size with a
/// fixed-size kernel ([`has_fixed_size`]), in one call (the size and the CPU dispatch
/// once, not per problem): `a` holds `m n` values per problem, `b` m, `x` n, `rnorm`
/// and `status` one; `finish(info, x, rnorm)` gives each problem's status code (`None`:
/// an entry is not finite). The same results as per problem, bitwise. False (nothing
/// written) for another size or buffers of mismatched sizes.
#[allow(clippy::too_many_arguments)]
pub(crate) fn nnls_rows_fixed<F: Fn(Option<LsqInfo>, &mut [f64], &mut f64) -> u8>(
    avx2: bool,
    a: &[f64],
    m: usize,
    n: usize,
    b: &[f64],
    x: &mut [f64],
    rnorm: &mut [f64],
    status: &mut [u8],
    maxiter: Option<usize>,
    tol: Option<f64>,
    finish: F,
) -> bool {
    let rows = status.len();
    let sized = Some(a.len()) == rows.checked_mul(m * n) && Some(b.len()) == rows.checked_mul(m) && Some(x.len()) == rows.checked_mul(n) && rnorm.len() == rows;
    if !sized {
        return false;
    }
    let args = RowsArgs { a, b, x, rnorm, status, maxiter, tol };
    match (m, n) {
        (6, 6) => rows_checked::<6, 6, F>(avx2, args, finish),
        (6, 7) => rows_checked::<6, 7, F>(avx2, args, finish),
        (6, 8) => rows_checked::<6, 8, F>(avx2, args, finish),
        _ => return false,
    }
    true
}

/// The buffers and options of [`nnls_rows_fixed`].
struct RowsArgs<'a> {
    a: &'a [f64],
    b: &'a [f64],
    x: &'a mut [f64],
    rnorm: &'a mut [f64],
    status: &'a mut [u8],
    maxiter: Option<usize>,
    tol: Option<f64>,
}

/// [`rows_body`] on AVX2 when `avx2`.
#[inline(always)]
fn rows_checked<const M: usize, const N: usize, F: Fn(Option<LsqInfo>, &mut [f64], &mut f64) -> u8>(avx2: bool, args: RowsArgs<'_>, finish: F) {
    #[cfg(target_arch = "x86_64")]
    if avx2 {
        // SAFETY: `avx2` is the run-time detection result
        return unsafe { rows_avx2::<M, N, F>(args, finish) };
    }
    let _ = avx2;
    rows_base::<M, N, F>(args, finish)
}

/// [`rows_body`] compiled for AVX2 (as [`nnls_fixed_avx2`]).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline(never)]
unsafe fn rows_avx2<const M: usize, const N: usize, F: Fn(Option<LsqInfo>, &mut [f64], &mut f64) -> u8>(args: RowsArgs<'_>, finish: F) {
    rows_body::<M, N, F>(args, finish)
}

/// [`rows_body`] for the baseline target.
#[inline(never)]
fn rows_base<const M: usize, const N: usize, F: Fn(Option<LsqInfo>, &mut [f64], &mut f64) -> u8>(args: RowsArgs<'_>, finish: F) {
    rows_body::<M, N, F>(args, finish)
}

/// [`nnls_fixed_body`] (row-major, checked) on every problem of `args`.
#[inline(always)]
fn rows_body<const M: usize, const N: usize, F: Fn(Option<LsqInfo>, &mut [f64], &mut f64) -> u8>(args: RowsArgs<'_>, finish: F) {
    let RowsArgs { a, b, x, rnorm, status, maxiter, tol } = args;
    let it = a.chunks_exact(M * N).zip(b.chunks_exact(M)).zip(x.chunks_exact_mut(N)).zip(rnorm.iter_mut()).zip(status.iter_mut());
    for ((((ar, br), xr), rn), st) in it {
        let info = nnls_fixed_body::<M, N>(ar, true, br, xr, maxiter, tol, true);
        *st = finish(info, xr, rn);
    }
}

/// [`nnls_fixed_checked`] without the check.
#[cfg(test)]
fn nnls_fixed<const M: usize, const N: usize>(avx2: bool, a: &[f64], row_major: bool, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>) -> LsqInfo {
    let info = nnls_fixed_checked::<M, N>(avx2, a, row_major, b, x, maxiter, tol, false);
    info.unwrap_or(LsqInfo { rnorm: f64::NAN, iterations: 0, status: LsqStatus::Converged })
}

/// The `M × N` matrix `a` (column-major, or row-major with `row_major`) into `q`, by rows.
#[inline(always)]
fn load_rows<const M: usize, const N: usize>(q: &mut [[f64; N]; M], a: &[f64], row_major: bool) {
    if row_major {
        for (i, row) in q.iter_mut().enumerate() {
            row.copy_from_slice(&a[i * N..(i + 1) * N]);
        }
    } else {
        for (i, row) in q.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = a[j * M + i];
            }
        }
    }
}

/// Column j of the row-stored `q` times `fac[j]`, then (when `wide`) the columns whose
/// exponent `e[j]` is beyond ±1000 by [`mul_pow2`] (as `scale_pow2_in_place`); the
/// sums of squares of the columns after the multiplication (in the order of
/// [`col_norms`]; not of the `wide` columns' final values).
#[inline(always)]
fn scale_rows<const M: usize, const N: usize>(q: &mut [[f64; N]; M], fac: &[f64; N], wide: bool, e: &[i64; N]) -> [f64; N] {
    let mut s2 = [0.0f64; N];
    for row in q.iter_mut() {
        for j in 0..N {
            row[j] *= fac[j];
            s2[j] += row[j] * row[j];
        }
    }
    if wide {
        for j in 0..N {
            let e = e[j] as i32;
            if e != 0 && !(-1000..=1000).contains(&-e) {
                for row in q.iter_mut() {
                    row[j] = mul_pow2(row[j], -e);
                }
            }
        }
    }
    s2
}

/// [`nnls_core`] for a constant size `M × N` on the stack: the same operations in the
/// same order on every column (so the same results, bitwise), on fixed-size arrays (no
/// workspace, no slice bounds checks in the loops of constant length). `Ã` is stored by
/// rows (`q[i][j]` = Ã[i, j]), so the column operations (scaling norms, the dual, the
/// entering reflection, the Givens rotations) run as lane loops across the N columns,
/// each lane doing the scalar operation sequence of its column. The reflection is also
/// applied to the passive columns, which are exactly zero in the rows it touches (they
/// stay zero, at most with the sign of a zero changed, which no later step can see).
/// Requires `a.len() ≥ M N`, `b.len() ≥ M`, `x.len() ≥ N` and `M, N ≥ 1`.
#[inline(always)]
fn nnls_fixed_body<const M: usize, const N: usize>(a: &[f64], row_major: bool, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, check_finite: bool) -> Option<LsqInfo> {
    let a = &a[..M * N];
    // scaling (as `scale_problem_layout`): the columns' sums of squares lane by lane, in
    // the order of `scaled_norm`
    let mut q: [[f64; N]; M] = if row_major {
        std::array::from_fn(|i| std::array::from_fn(|j| a[i * N + j]))
    } else {
        std::array::from_fn(|i| std::array::from_fn(|j| a[j * M + i]))
    };
    let mut s = [0.0f64; N];
    for row in &q {
        for j in 0..N {
            s[j] += row[j] * row[j];
        }
    }
    // every sum of squares in the range of `scaled_norm`'s plain path (the common case):
    // the norms are normal numbers, their exponents in ±482, read off the bits lane by
    // lane (as `pow2_exponent`); else column by column, as `scale_problem_layout`
    let plain = s.iter().fold(true, |ok, &v| ok & (v > 1e-290) & (v < 1e290));
    let mut csi = [0i64; N];
    let mut fac = [1.0f64; N];
    let mut wide = false;
    let finite_a;
    // scaled, with the sums of squares of the scaled columns on the way (in the order of
    // `col_norms`), then their norms (each branch scales by itself: the lane loops of
    // the common one stay full width)
    let cn;
    if plain {
        finite_a = true;
        const ROUND: u64 = (1 << 52) - (std::f64::consts::SQRT_2.to_bits() & 0x000f_ffff_ffff_ffff);
        for j in 0..N {
            let be = (s[j].sqrt().to_bits() + ROUND) >> 52;
            csi[j] = be as i64 - 1023;
            // 2^−e (1 for e = 0: x · 1 = x, as `scale_pow2_in_place` leaving it alone)
            fac[j] = f64::from_bits((2046 - be) << 52);
        }
        // with every sum in range, the scaled columns' norms are in [0.5, 2): their sums
        // of squares are in range too
        cn = scale_rows::<M, N>(&mut q, &fac, false, &csi).map(f64::sqrt);
    } else {
        let (n0, fin) = norms_from_sums::<M, N>(&q, s);
        finite_a = fin;
        for j in 0..N {
            let e = pow2_exponent(n0[j]);
            csi[j] = e as i64;
            if e != 0 && (-1000..=1000).contains(&-e) {
                fac[j] = f64::from_bits(((-e + 1023) as u64) << 52);
            } else if e != 0 {
                wide = true;
            }
        }
        let s2 = scale_rows::<M, N>(&mut q, &fac, wide, &csi);
        cn = if wide { col_norms::<M, N>(&q).0 } else { norms_from_sums::<M, N>(&q, s2).0 };
    }
    let mut sb = [0.0f64; M];
    sb.copy_from_slice(&b[..M]);
    // b's sum of squares, in the order of `scaled_norm`
    let sbb = sb.iter().fold(0.0f64, |s, &v| s + v * v);
    if check_finite {
        // a non-finite entry makes its column's (or b's) sum of squares non-finite; only
        // then (or on overflow) the entries themselves are looked at
        if !(finite_a && sbb.is_finite()) && (any_non_finite(a) || any_non_finite(&sb)) {
            return None;
        }
    }
    let eb = pow2_exponent(if sbb > 1e-290 && sbb < 1e290 { sbb.sqrt() } else { scaled_norm_slow(&sb) });
    scale_pow2_in_place(&mut sb, -eb);
    let maxiter = maxiter.unwrap_or(3 * N);
    // per-column dual thresholds of a user tolerance (fixed for the whole solve)
    let tolc: [f64; N] = std::array::from_fn(|j| col_tol(tol, 0.0, eb, csi[j] as f64));
    // the default threshold is ≥ 0, and so is a user one scaled from `tol ≥ 0` (or NaN)
    let thr_nonneg = !tol.is_some_and(|t| t < 0.0);
    let mut passive = [false; N];
    let mut xs = [0.0f64; N];
    let mut z = [0.0f64; N];
    let mut zs = [0.0f64; M];
    // Ã = A, c = b (Q = I); the passive order in `cols[..k]`
    let mut c = sb;
    let mut cols = [0usize; M];
    let mut k = 0usize;
    let amax = cn.iter().fold(0.0f64, |s, &v| s.max(v));
    let bn = scaled_norm(&sb);
    let mut it = 0usize;
    let mut status = LsqStatus::Converged;
    let kmax = M.min(N);
    for outer in 0..(maxiter + N + 1) {
        if k >= kmax {
            break;
        }
        let td = {
            // x̃ = +0 in the first pass: every term cn_j |x̃_j| is +0 when the norms are
            // finite, and the sum adds nothing to ‖b‖
            let mag = if outer == 0 && finite_a { bn } else { bn + (0..N).map(|j| cn[j] * xs[j].abs()).sum::<f64>() };
            10.0 * (M.max(N) as f64) * EPS * amax * mag
        };
        let thr = if tol.is_none() { [td; N] } else { tolc };
        // one pass at step k (as the constant K): the dual, the entering column, its
        // reflection and the new passive solution
        let Some(mut pos) = with_k!(k, outer_step::<M, N>(&mut q, &mut c, &thr, thr_nonneg, &mut passive, &mut cols, &mut z, &mut zs)) else { break };
        k += 1;
        loop {
            it += 1;
            if it > maxiter {
                status = LsqStatus::MaxIter;
                break;
            }
            // every passive z_j > 0 (the passive set is `cols[..k]`)
            if pos {
                xs = z;
                break;
            }
            let mut ja = usize::MAX;
            let mut alpha = f64::INFINITY;
            for j in 0..N {
                if passive[j] && z[j] <= 0.0 {
                    let ratio = xs[j] / (xs[j] - z[j]);
                    if ratio < alpha {
                        alpha = ratio;
                        ja = j;
                    }
                }
            }
            let alpha = if alpha.is_finite() { alpha.clamp(0.0, 1.0) } else { 0.0 };
            for j in 0..N {
                xs[j] += alpha * (z[j] - xs[j]);
            }
            if ja < N {
                xs[ja] = 0.0;
            }
            for j in 0..N {
                if passive[j] && xs[j] <= 0.0 {
                    passive[j] = false;
                }
                if !passive[j] {
                    xs[j] = 0.0;
                }
            }
            // delete the columns that left, last first (as `delete_column`)
            for p in (0..k).rev() {
                if passive[cols[p]] {
                    continue;
                }
                for i in p..k - 1 {
                    cols[i] = cols[i + 1];
                }
                k -= 1;
                for i in p..k {
                    let jc = cols[i];
                    let (ai, bi) = (q[i][jc], q[i + 1][jc]);
                    if bi == 0.0 {
                        continue;
                    }
                    let mut r = (ai * ai + bi * bi).sqrt();
                    if !(r > 1e-150) {
                        r = scaled_norm(&[ai, bi]);
                    }
                    if !(r > 0.0) || !r.is_finite() {
                        continue;
                    }
                    let (gc, gs) = (ai / r, bi / r);
                    let (lo, hi) = q.split_at_mut(i + 1);
                    let (yi, yn) = (&mut lo[i], &mut hi[0]);
                    for j in 0..N {
                        let (u, v) = (yi[j], yn[j]);
                        yi[j] = gc * u + gs * v;
                        yn[j] = gc * v - gs * u;
                    }
                    let (u, v) = (c[i], c[i + 1]);
                    c[i] = gc * u + gs * v;
                    c[i + 1] = gc * v - gs * u;
                    q[i][jc] = r;
                    q[i + 1][jc] = 0.0;
                }
            }
            pos = with_k!(k, solve_rows::<M, N>(&q, &c, &cols, &mut z, &mut zs));
        }
        if status == LsqStatus::MaxIter {
            break;
        }
    }
    // (x̃_j = +0 for every non-passive j already: it is so from the start, a column leaves
    // with x̃_j set to 0, and `xs = z` and the step keep it)
    // ‖b − A x‖: ‖c[k..]‖ when converged (as `nnls_core`), else directly (as
    // `residual_norm`)
    let rs = if status == LsqStatus::Converged {
        scaled_norm(&c[k.min(M)..])
    } else {
        // the scaled A again (as it was scaled above)
        let mut sa = [[0.0f64; N]; M];
        load_rows::<M, N>(&mut sa, a, row_major);
        scale_rows::<M, N>(&mut sa, &fac, wide, &csi);
        let mut r = sb;
        for j in 0..N {
            if xs[j] != 0.0 {
                for i in 0..M {
                    r[i] -= sa[i][j] * xs[j];
                }
            }
        }
        scaled_norm(&r)
    };
    let rnorm = mul_pow2(rs, eb);
    // x_j = x̃_j 2^(e_b − e_j) (as `unscale`: one multiplication when every exponent is
    // in range)
    let mut xo = [0.0f64; N];
    let mut in_range = true;
    for j in 0..N {
        let e = eb as i64 - csi[j];
        in_range &= (-1000..=1000).contains(&e);
        xo[j] = xs[j] * f64::from_bits(((e + 1023) as u64) << 52);
    }
    if !in_range {
        for j in 0..N {
            xo[j] = unscale(xs[j], eb, csi[j] as f64);
        }
    }
    for j in 0..N {
        x[j] = xo[j].max(0.0);
    }
    Some(LsqInfo { rnorm, iterations: it, status })
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn nnls_core(a: &[f64], m: usize, n: usize, row_major: bool, b: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork) -> LsqInfo {
    if m == 0 || n == 0 || a.len() < m * n || b.len() < m || x.len() < n {
        x.iter_mut().for_each(|v| *v = 0.0);
        return LsqInfo { rnorm: scaled_norm(&b[..m.min(b.len())]), iterations: 0, status: LsqStatus::Converged };
    }
    ws.size(m, n);
    let eb = scale_problem_layout(a, m, n, row_major, b, ws);
    let maxiter = maxiter.unwrap_or(3 * n);
    for j in 0..n {
        ws.passive[j] = false;
        ws.x[j] = 0.0;
    }
    // Ã = A, c = b (Q = I)
    ws.q[..m * n].copy_from_slice(&ws.a[..m * n]);
    ws.rhs[..m].copy_from_slice(&ws.b[..m]);
    ws.cols.clear();
    // the parts of the dual tolerance that do not change
    let amax = ws.cn[..n].iter().fold(0.0f64, |s, &v| s.max(v));
    let bn = scaled_norm(&ws.b[..m]);
    let mut it = 0usize;
    let mut status = LsqStatus::Converged;
    let kmax = m.min(n);
    // outer loop: each pass adds one column; bounded by the inner cap (every outer pass
    // performs at least one inner pass) plus a hard guard.
    for _outer in 0..(maxiter + n + 1) {
        let k = ws.cols.len();
        if k >= kmax {
            break;
        }
        let td = {
            let mag = bn + (0..n).map(|j| ws.cn[j] * ws.x[j].abs()).sum::<f64>();
            10.0 * (m.max(n) as f64) * EPS * amax * mag
        };
        let c = &ws.rhs[..m];
        for (j, col) in ws.q[..m * n].chunks_exact(m).enumerate() {
            ws.cand[j] = false;
            if ws.passive[j] {
                continue;
            }
            let mut s = 0.0;
            for (&aij, &ci) in col[k..].iter().zip(&c[k..]) {
                s += aij * ci;
            }
            ws.w[j] = s;
            ws.cand[j] = s > if tol.is_none() { td } else { col_tol(tol, td, eb, ws.cs[j]) };
        }
        // candidates by decreasing dual; the first independent one with z_t > 0 enters
        let mut accepted = None;
        while let Some(t) = argmax_masked(&ws.w[..n], &ws.cand[..n]) {
            ws.cand[t] = false;
            if let Some(refl) = entering_reflector(&ws.q[t * m..(t + 1) * m], &ws.rhs[..m], k) {
                accepted = Some((t, refl));
                break;
            }
        }
        let Some((t, refl)) = accepted else { break };
        apply_entering(&mut ws.q, &mut ws.rhs, m, n, k, t, &refl, &ws.passive);
        ws.passive[t] = true;
        ws.cols.push(t);
        solve_passive(ws, m, n);
        loop {
            it += 1;
            if it > maxiter {
                status = LsqStatus::MaxIter;
                break;
            }
            if ws.cols.iter().all(|&j| ws.z[j] > 0.0) {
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
            let alpha = if alpha.is_finite() { alpha.clamp(0.0, 1.0) } else { 0.0 };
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
            // delete the columns that left, last first (fewer rotations)
            for p in (0..ws.cols.len()).rev() {
                if !ws.passive[ws.cols[p]] {
                    delete_column(&mut ws.q, &mut ws.rhs, &mut ws.cols, m, n, p);
                }
            }
            solve_passive(ws, m, n);
        }
        if status == LsqStatus::MaxIter {
            break;
        }
    }
    for j in 0..n {
        if !ws.passive[j] {
            ws.x[j] = 0.0;
        }
    }
    // converged: x is the least-squares solution on the passive columns, whose residual
    // is `Q [0; c[k..]]`, so ‖b − A x‖ = ‖c[k..]‖ (no pass over A); else directly
    let rs = if status == LsqStatus::Converged {
        scaled_norm(&ws.rhs[ws.cols.len().min(m)..m])
    } else {
        residual_norm(&ws.a, m, n, &ws.b, &ws.x, &mut ws.r)
    };
    let rnorm = mul_pow2(rs, eb);
    for j in 0..n {
        x[j] = unscale(ws.x[j], eb, ws.cs[j]).max(0.0);
    }
    LsqInfo { rnorm, iterations: it, status }
}

/// Householder reflection `H = I − τ v vᵀ` (rows k..m, `v = (v0, u[k+1..m])`) that maps
/// the entering column's remaining part `u[k..m]` to `(alpha, 0, …)`.
#[derive(Debug, Clone, Copy)]
struct Reflector {
    alpha: f64,
    v0: f64,
    vn2: f64,
}

/// The reflector of an entering column `u = Ã[.., t]` at step k, if the column passes
/// NNLS's two tests: independent of the passive columns (remaining norm > [`DEP`]) and
/// a positive coefficient `z_t = (Hc)_k / alpha` in the least-squares solution with it.
#[inline(always)]
fn entering_reflector(u: &[f64], c: &[f64], k: usize) -> Option<Reflector> {
    let m = u.len();
    if k >= m {
        return None;
    }
    let sn = scaled_norm(&u[k..m]);
    if !(sn > DEP && finite(sn)) {
        return None;
    }
    let xc = u[k];
    let alpha = if xc >= 0.0 { -sn } else { sn };
    let v0 = xc - alpha;
    // |v|² = |x|² − xc² + v0² = 2 sn (sn + |xc|)
    let vn2 = 2.0 * sn * (sn + xc.abs());
    if !(vn2 > 0.0) {
        return None;
    }
    let mut dot = v0 * c[k];
    for i in (k + 1)..m {
        dot += u[i] * c[i];
    }
    let ck = c[k] - 2.0 * dot / vn2 * v0;
    let zt = ck / alpha;
    if !(zt > 0.0 && finite(zt)) {
        return None;
    }
    Some(Reflector { alpha, v0, vn2 })
}

/// Apply the entering reflector of column `t` (rows k..m) to the non-passive columns of
/// `Ã` and to `c`; column t becomes `(R[..k, t], alpha, 0, …)`. Passive columns are zero
/// in rows k..m and are left alone.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn apply_entering(q: &mut [f64], c: &mut [f64], m: usize, n: usize, k: usize, t: usize, h: &Reflector, passive: &[bool]) {
    let (vt, rest_lo, rest_hi) = {
        // split off column t so it can be read while the others are written
        let (lo, hi) = q[..m * n].split_at_mut(t * m);
        let (vt, hi) = hi.split_at_mut(m);
        (vt, lo, hi)
    };
    let apply = |y: &mut [f64], vt: &[f64]| reflect(y, vt, k, m, h);
    for (j, y) in rest_lo.chunks_exact_mut(m).enumerate() {
        if !passive[j] {
            apply(y, vt);
        }
    }
    for (jj, y) in rest_hi.chunks_exact_mut(m).enumerate() {
        if !passive[t + 1 + jj] {
            apply(y, vt);
        }
    }
    apply(&mut c[..m], vt);
    vt[k] = h.alpha;
    for v in vt[k + 1..m].iter_mut() {
        *v = 0.0;
    }
}

/// `y ← H y` for the entering reflector (`v = (v0, vt[k+1..m])`), in the operation order
/// of [`householder`].
#[inline(always)]
fn reflect(y: &mut [f64], vt: &[f64], k: usize, m: usize, h: &Reflector) {
    let (y, vt) = (&mut y[..m], &vt[..m]);
    let mut dot = h.v0 * y[k];
    for i in (k + 1)..m {
        dot += vt[i] * y[i];
    }
    let tau = 2.0 * dot / h.vn2;
    y[k] -= tau * h.v0;
    for i in (k + 1)..m {
        y[i] -= tau * vt[i];
    }
}

/// Remove position p of the passive order `cols` from the factorisation: the columns
/// after it shift left, and Givens rotations of rows (i, i + 1), i = p..k−2, zero their
/// subdiagonal (applied to every column of `Ã` and to `c`, so `Ã = Qᵀ A` stays exact).
#[inline(always)]
fn delete_column(q: &mut [f64], c: &mut [f64], cols: &mut Vec<usize>, m: usize, n: usize, p: usize) {
    cols.remove(p);
    for i in p..cols.len() {
        let jc = cols[i];
        let (a, b) = (q[jc * m + i], q[jc * m + i + 1]);
        if b == 0.0 {
            continue;
        }
        // |a|, |b| ≤ 2 (scaled unit columns): the plain hypotenuse cannot over/underflow
        // unless both are tiny, then the scaled one
        let mut r = (a * a + b * b).sqrt();
        if !(r > 1e-150) {
            r = scaled_norm(&[a, b]);
        }
        if !(r > 0.0) || !r.is_finite() {
            continue;
        }
        let (cs, sn) = (a / r, b / r);
        for y in q[..m * n].chunks_exact_mut(m) {
            let (u, v) = (y[i], y[i + 1]);
            y[i] = cs * u + sn * v;
            y[i + 1] = cs * v - sn * u;
        }
        let (u, v) = (c[i], c[i + 1]);
        c[i] = cs * u + sn * v;
        c[i + 1] = cs * v - sn * u;
        q[jc * m + i] = r;
        q[jc * m + i + 1] = 0.0;
    }
}

/// `z` (full length, 0 off the passive set) from `R z_P = c[..k]` by back substitution.
#[inline(always)]
fn solve_passive(ws: &mut LsqWork, m: usize, n: usize) {
    let k = ws.cols.len();
    ws.z[..n].iter_mut().for_each(|v| *v = 0.0);
    for p in (0..k).rev() {
        let mut sum = ws.rhs[p];
        for d in (p + 1)..k {
            sum -= ws.q[ws.cols[d] * m + p] * ws.zs[d];
        }
        let dgl = ws.q[ws.cols[p] * m + p];
        let mut zp = if dgl != 0.0 && finite(dgl) { sum / dgl } else { 0.0 };
        if !finite(zp) {
            zp = 0.0;
        }
        ws.zs[p] = zp;
        ws.z[ws.cols[p]] = zp;
    }
}

/// `‖b − A x‖` on the scaled problem (`r` receives the residual).
#[inline(always)]
fn residual_norm(a: &[f64], m: usize, n: usize, b: &[f64], x: &[f64], r: &mut [f64]) -> f64 {
    let r = &mut r[..m];
    r.copy_from_slice(&b[..m]);
    for (col, &xj) in a[..m * n].chunks_exact(m).zip(&x[..n]) {
        if xj != 0.0 {
            for (ri, &aij) in r.iter_mut().zip(col) {
                *ri -= aij * xj;
            }
        }
    }
    scaled_norm(r)
}

/// Stark–Parker BVLS `min ‖A x − b‖₂, lo ≤ x ≤ hi` (Stark & Parker 1995), bounds may be
/// ±∞ (`lo = 0, hi = ∞` is NNLS). Same scaling, safeguards and tolerances as [`nnls`];
/// default cap `10 n + 10` inner passes. Requires `lo ≤ hi`, `lo < ∞`, `hi > −∞` (callers
/// check). Every variable starts at the point of its box nearest 0 (free when
/// `lo < 0 < hi`); rank-deficient free sets get a basic least-squares solution.
#[allow(clippy::too_many_arguments)]
pub fn bvls(a: &[f64], m: usize, n: usize, b: &[f64], lo: &[f64], hi: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork) -> LsqInfo {
    bvls_layout(a, m, n, false, b, lo, hi, x, maxiter, tol, ws)
}

/// [`bvls`] on a row-major `m × n` matrix (`a[i * n + j]` = A[i, j]).
#[allow(clippy::too_many_arguments)]
pub fn bvls_row_major(a: &[f64], m: usize, n: usize, b: &[f64], lo: &[f64], hi: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork) -> LsqInfo {
    bvls_layout(a, m, n, true, b, lo, hi, x, maxiter, tol, ws)
}

#[allow(clippy::too_many_arguments)]
fn bvls_layout(a: &[f64], m: usize, n: usize, row_major: bool, b: &[f64], lo: &[f64], hi: &[f64], x: &mut [f64], maxiter: Option<usize>, tol: Option<f64>, ws: &mut LsqWork) -> LsqInfo {
    if m == 0 || n == 0 || a.len() < m * n || b.len() < m || x.len() < n || lo.len() < n || hi.len() < n {
        x.iter_mut().for_each(|v| *v = 0.0);
        return LsqInfo { rnorm: f64::NAN, iterations: 0, status: LsqStatus::Converged };
    }
    ws.size(m, n);
    let eb = scale_problem_layout(a, m, n, row_major, b, ws);
    let maxiter = maxiter.unwrap_or(10 * n + 10);
    for j in 0..n {
        // scaled bounds (a bound overflowing to ±∞ is beyond any representable optimum)
        let f = ws.cs[j] as i32 - eb;
        ws.lo[j] = mul_pow2(lo[j], f);
        ws.hi[j] = mul_pow2(hi[j], f);
        let (l, h) = (ws.lo[j], ws.hi[j]);
        if l >= 0.0 || l == h {
            ws.state[j] = -1;
            ws.x[j] = l;
        } else if h <= 0.0 {
            ws.state[j] = 1;
            ws.x[j] = h;
        } else {
            ws.state[j] = 0;
            ws.x[j] = 0.0;
        }
    }
    // solve for the free variables given the bound ones; result into ws.z (full length)
    fn solve_free(m: usize, n: usize, ws: &mut LsqWork) {
        for i in 0..m {
            ws.tmp[i] = ws.b[i];
        }
        for j in 0..n {
            if ws.state[j] != 0 && ws.x[j] != 0.0 {
                for i in 0..m {
                    ws.tmp[i] -= ws.a[j * m + i] * ws.x[j];
                }
            }
        }
        ws.cols.clear();
        ws.cols.extend((0..n).filter(|&j| ws.state[j] == 0));
        subset_lstsq(&ws.a, m, &ws.cols, &ws.tmp, false, &mut ws.q, &mut ws.rhs, &mut ws.zs, &mut ws.perm);
        ws.z[..n].copy_from_slice(&ws.x[..n]);
        for (c, &j) in ws.cols.iter().enumerate() {
            ws.z[j] = ws.zs[c];
        }
    }
    let mut it = 0usize;
    let mut status = LsqStatus::Converged;
    // with free variables at the start, begin with an inner pass (the LS step from the
    // feasible start, cut back at the box)
    let mut have_z = false;
    if (0..n).any(|j| ws.state[j] == 0) {
        solve_free(m, n, ws);
        have_z = true;
    }
    for _outer in 0..(maxiter + n + 2) {
        if !have_z {
            residual_dual(&ws.a, m, n, &ws.b, &ws.x, &mut ws.r, &mut ws.w);
            let td = dual_tol(&ws.cn, &ws.b, &ws.x, m, n);
            for j in 0..n {
                let score = match ws.state[j] {
                    -1 => ws.w[j],
                    1 => -ws.w[j],
                    _ => f64::NEG_INFINITY,
                };
                ws.cand[j] = ws.state[j] != 0 && ws.lo[j] != ws.hi[j] && score > col_tol(tol, td, eb, ws.cs[j]);
                // store the score in w for argmax
                ws.w[j] = score;
            }
            let mut accepted = false;
            while let Some(t) = argmax_masked(&ws.w[..n], &ws.cand[..n]) {
                let old = ws.state[t];
                // independence of column t from the free ones: QR with t last
                ws.state[t] = 0;
                for i in 0..m {
                    ws.tmp[i] = ws.b[i];
                }
                for j in 0..n {
                    if ws.state[j] != 0 && ws.x[j] != 0.0 {
                        for i in 0..m {
                            ws.tmp[i] -= ws.a[j * m + i] * ws.x[j];
                        }
                    }
                }
                ws.cols.clear();
                ws.cols.extend((0..n).filter(|&j| ws.state[j] == 0 && j != t));
                ws.cols.push(t);
                let d = subset_lstsq(&ws.a, m, &ws.cols, &ws.tmp, true, &mut ws.q, &mut ws.rhs, &mut ws.zs, &mut ws.perm);
                let k = ws.cols.len();
                let zt = ws.zs[k - 1];
                let moves_in = if old == -1 { zt > ws.lo[t] } else { zt < ws.hi[t] };
                if d <= DEP || !moves_in {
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
        }
        have_z = false;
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
                let below = ws.z[j] <= ws.lo[j];
                let above = ws.z[j] >= ws.hi[j];
                if below || above {
                    any = true;
                    let bound = if below { ws.lo[j] } else { ws.hi[j] };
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
                ws.x[ja] = if ja_below { ws.lo[ja] } else { ws.hi[ja] };
            }
            for j in 0..n {
                if ws.state[j] == 0 {
                    if ws.x[j] <= ws.lo[j] {
                        ws.x[j] = ws.lo[j];
                        ws.state[j] = -1;
                    } else if ws.x[j] >= ws.hi[j] {
                        ws.x[j] = ws.hi[j];
                        ws.state[j] = 1;
                    }
                }
            }
            solve_free(m, n, ws);
        }
        if status == LsqStatus::MaxIter {
            break;
        }
    }
    residual_dual(&ws.a, m, n, &ws.b, &ws.x, &mut ws.r, &mut ws.w);
    let rnorm = mul_pow2(scaled_norm(&ws.r[..m]), eb);
    for j in 0..n {
        x[j] = unscale(ws.x[j], eb, ws.cs[j]).clamp(lo[j], hi[j]);
        if ws.state[j] == -1 && lo[j].is_finite() && ws.x[j] == ws.lo[j] {
            x[j] = lo[j]; // exactly at the bound, not a rounded image of it
        } else if ws.state[j] == 1 && hi[j].is_finite() && ws.x[j] == ws.hi[j] {
            x[j] = hi[j];
        }
    }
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

    /// KKT conditions of `min ‖A x − b‖, lo ≤ x ≤ hi` (an optimality certificate that
    /// shares nothing with the solver): feasible, and the gradient g = Aᵀ(Ax − b) vanishes
    /// on free variables, is ≥ 0 at a lower and ≤ 0 at an upper bound.
    fn kkt_ok(a: &[f64], m: usize, n: usize, b: &[f64], lo: &[f64], hi: &[f64], x: &[f64], rel: f64) -> Result<(), String> {
        let mut r = b.iter().map(|v| -v).collect::<Vec<f64>>();
        for j in 0..n {
            for i in 0..m {
                r[i] += a[j * m + i] * x[j];
            }
        }
        let nrm = |v: &[f64]| {
            let mx = v.iter().fold(0.0f64, |s, x| s.max(x.abs()));
            if mx == 0.0 { 0.0 } else { mx * v.iter().map(|x| (x / mx).powi(2)).sum::<f64>().sqrt() }
        };
        let (an, bn, xn) = (nrm(a), nrm(b), nrm(x));
        let tol = rel * an * (bn + an * xn) + 1e-300;
        for j in 0..n {
            if !(x[j] >= lo[j] && x[j] <= hi[j]) {
                return Err(format!("x[{j}] = {} outside [{}, {}]", x[j], lo[j], hi[j]));
            }
            let g: f64 = (0..m).map(|i| a[j * m + i] * r[i]).sum();
            let at_lo = x[j] == lo[j];
            let at_hi = x[j] == hi[j];
            let ok = if at_lo && at_hi { true } else if at_lo { g >= -tol } else if at_hi { g <= tol } else { g.abs() <= tol };
            if !ok {
                return Err(format!("KKT fails at {j}: g = {g}, x = {}, tol {tol}", x[j]));
            }
        }
        Ok(())
    }

    #[test]
    fn bvls_many_free_variables_no_panic() {
        // more than m + 1 free variables: used to index past the QR buffer
        let inf = f64::INFINITY;
        let (a, m, n) = colmajor(&[&[1.0, 1.0, 1.0]]);
        let mut x = vec![0.0; 3];
        let mut ws = LsqWork::default();
        let info = bvls(&a, m, n, &[1.0], &[-inf; 3], &[inf; 3], &mut x, None, None, &mut ws);
        assert_eq!(info.status, LsqStatus::Converged);
        assert!((x.iter().sum::<f64>() - 1.0).abs() < 1e-15 && info.rnorm < 1e-15, "{x:?} {info:?}");
        let rows: Vec<Vec<f64>> = (0..3).map(|i| (0..10).map(|j| ((i * 7 + j * 3) % 5) as f64 - 2.0).collect()).collect();
        let rr: Vec<&[f64]> = rows.iter().map(|r| &r[..]).collect();
        let (a, m, n) = colmajor(&rr);
        let mut x = vec![0.0; n];
        let b = [1.0, -2.0, 0.5];
        let info = bvls(&a, m, n, &b, &vec![-inf; n], &vec![inf; n], &mut x, None, None, &mut ws);
        assert_eq!(info.status, LsqStatus::Converged);
        kkt_ok(&a, m, n, &b, &vec![-inf; n], &vec![inf; n], &x, 1e-12).unwrap();
    }

    #[test]
    fn bvls_zero_or_dependent_free_column_is_optimal() {
        let inf = f64::INFINITY;
        let (a, m, n) = colmajor(&[&[0.0, 1.0]]);
        let mut x = vec![0.0; 2];
        let mut ws = LsqWork::default();
        let info = bvls(&a, m, n, &[10.0], &[-inf; 2], &[inf; 2], &mut x, None, None, &mut ws);
        assert_eq!(x, vec![0.0, 10.0]);
        assert_eq!(info.rnorm, 0.0);
        // duplicated free column followed by an independent one
        let (a, m, n) = colmajor(&[&[1.0, 1.0, 0.0], &[0.0, 0.0, 1.0]]);
        let mut x = vec![0.0; 3];
        let info = bvls(&a, m, n, &[2.0, 3.0], &[-inf; 3], &[inf; 3], &mut x, None, None, &mut ws);
        assert!((x[0] + x[1] - 2.0).abs() < 1e-15 && (x[2] - 3.0).abs() < 1e-15 && info.rnorm < 1e-15, "{x:?}");
    }

    #[test]
    fn scale_invariance_and_huge_bounds() {
        let (a, m, n) = colmajor(&[&[1.0, 2.0, 0.5], &[0.3, -1.0, 2.0], &[1.5, 0.2, -0.7], &[0.1, 0.4, 1.0]]);
        let b = [1.0, -0.5, 2.0, 0.3];
        let mut ws = LsqWork::default();
        let mut x0 = vec![0.0; n];
        let i0 = nnls(&a, m, n, &b, &mut x0, None, None, &mut ws);
        assert!(i0.rnorm > 0.1 && x0.iter().any(|v| *v > 0.0));
        for (sa, sb) in [(1e200, 1e200), (1e-190, 1.0), (1e-300, 1e-300), (1e150, 1e-150), (3.0, 7.0)] {
            let a2: Vec<f64> = a.iter().map(|v| v * sa).collect();
            let b2: Vec<f64> = b.iter().map(|v| v * sb).collect();
            let mut x = vec![0.0; n];
            let info = nnls(&a2, m, n, &b2, &mut x, None, None, &mut ws);
            for j in 0..n {
                let want = x0[j] * (sb / sa);
                assert!((x[j] - want).abs() <= 1e-12 * want.abs().max(x0.iter().fold(0.0f64, |s, v| s.max(v.abs())) * (sb / sa)), "{sa} {sb}: {x:?}");
            }
            assert!((info.rnorm - i0.rnorm * sb).abs() <= 1e-12 * i0.rnorm * sb, "{sa} {sb}: {} vs {}", info.rnorm, i0.rnorm * sb);
        }
        // huge finite bounds behave as no bounds
        let inf = f64::INFINITY;
        let mut xf = vec![0.0; n];
        let mut xb = vec![0.0; n];
        bvls(&a, m, n, &b, &[-inf; 3], &[inf; 3], &mut xf, None, None, &mut ws);
        bvls(&a, m, n, &b, &[-1e308; 3], &[1e308; 3], &mut xb, None, None, &mut ws);
        for j in 0..n {
            assert!((xf[j] - xb[j]).abs() <= 1e-13 * xf[j].abs().max(1.0), "{xf:?} {xb:?}");
        }
        kkt_ok(&a, m, n, &b, &[-1e308; 3], &[1e308; 3], &xb, 1e-12).unwrap();
    }

    proptest::proptest! {
        #![proptest_config(crate::testutil::proptest_config(512))]
        #[test]
        fn bvls_and_nnls_satisfy_kkt(m in 1usize..7, n in 1usize..11, vals in proptest::collection::vec(-3.0..3.0f64, 66 + 7 + 22),
                                     kinds in proptest::collection::vec(0u8..6, 11), lsc in -200.0..200.0f64, dep in 0u8..4) {
            let mut a: Vec<f64> = vals[..m * n].iter().map(|v| v * 10f64.powf(lsc)).collect();
            if dep == 1 && n >= 2 {
                // a duplicated column
                for i in 0..m { a[m + i] = a[i]; }
            } else if dep == 2 {
                for i in 0..m { a[i] = 0.0; } // a zero column
            }
            let b: Vec<f64> = vals[66..66 + m].to_vec();
            let mut lo = vec![0.0; n];
            let mut hi = vec![0.0; n];
            for j in 0..n {
                let (u, v) = (vals[73 + 2 * j], vals[74 + 2 * j]);
                let (l, h) = (u.min(v), u.max(v));
                let inf = f64::INFINITY;
                (lo[j], hi[j]) = match kinds[j] {
                    0 => (-inf, inf),
                    1 => (0.0, inf),
                    2 => (l, h),
                    3 => (-inf, h),
                    4 => (l, l),
                    _ => (-1e300, 1e300),
                };
            }
            // the bounds live in the units of x: scale them with the problem
            let xs = 10f64.powf(-lsc);
            for j in 0..n {
                lo[j] *= xs;
                hi[j] *= xs;
            }
            let mut ws = LsqWork::default();
            let mut x = vec![0.0; n];
            let info = bvls(&a, m, n, &b, &lo, &hi, &mut x, None, None, &mut ws);
            proptest::prop_assert_eq!(info.status, LsqStatus::Converged);
            if let Err(e) = kkt_ok(&a, m, n, &b, &lo, &hi, &x, 1e-9) {
                return Err(proptest::test_runner::TestCaseError::fail(format!("bvls: {e}; x {x:?}")));
            }
            let mut xn = vec![0.0; n];
            let inf_hi = vec![f64::INFINITY; n];
            let zero = vec![0.0; n];
            let info = nnls(&a, m, n, &b, &mut xn, None, None, &mut ws);
            proptest::prop_assert_eq!(info.status, LsqStatus::Converged);
            if let Err(e) = kkt_ok(&a, m, n, &b, &zero, &inf_hi, &xn, 1e-9) {
                return Err(proptest::test_runner::TestCaseError::fail(format!("nnls: {e}; x {xn:?}")));
            }
        }
    }

    /// Independent oracle for small NNLS: the optimum is the least-squares solution on
    /// its support, so the best of the strictly positive subset solutions (normal
    /// equations by Gaussian elimination with partial pivoting) over all 2^n subsets.
    fn brute_nnls(a: &[f64], m: usize, n: usize, b: &[f64]) -> (Vec<f64>, f64) {
        let mut best = (vec![0.0; n], b.iter().map(|v| v * v).sum::<f64>().sqrt());
        for mask in 1u32..(1 << n) {
            let s: Vec<usize> = (0..n).filter(|j| mask >> j & 1 == 1).collect();
            let k = s.len();
            let mut g = vec![0.0; k * (k + 1)];
            for (p, &jp) in s.iter().enumerate() {
                for (q, &jq) in s.iter().enumerate() {
                    g[p * (k + 1) + q] = (0..m).map(|i| a[jp * m + i] * a[jq * m + i]).sum();
                }
                g[p * (k + 1) + k] = (0..m).map(|i| a[jp * m + i] * b[i]).sum();
            }
            let mut ok = true;
            for c in 0..k {
                let piv = (c..k).max_by(|&x, &y| g[x * (k + 1) + c].abs().total_cmp(&g[y * (k + 1) + c].abs())).unwrap_or(c);
                if g[piv * (k + 1) + c].abs() < 1e-12 {
                    ok = false;
                    break;
                }
                for q in 0..=k {
                    g.swap(c * (k + 1) + q, piv * (k + 1) + q);
                }
                for r in 0..k {
                    if r != c {
                        let f = g[r * (k + 1) + c] / g[c * (k + 1) + c];
                        for q in 0..=k {
                            g[r * (k + 1) + q] -= f * g[c * (k + 1) + q];
                        }
                    }
                }
            }
            if !ok {
                continue;
            }
            let z: Vec<f64> = (0..k).map(|p| g[p * (k + 1) + k] / g[p * (k + 1) + p]).collect();
            if z.iter().any(|v| *v <= 0.0) {
                continue;
            }
            let mut x = vec![0.0; n];
            for (p, &j) in s.iter().enumerate() {
                x[j] = z[p];
            }
            let rn = (0..m).map(|i| b[i] - (0..n).map(|j| a[j * m + i] * x[j]).sum::<f64>()).map(|v| v * v).sum::<f64>().sqrt();
            if rn < best.1 {
                best = (x, rn);
            }
        }
        best
    }

    #[test]
    fn nnls_columns_leaving_the_passive_set_match_brute_force() {
        // fixed-seed random 6 × 6 and 6 × 8 problems; the ones whose inner passes
        // outnumber the final support had a column leave the passive set
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut ws = LsqWork::default();
        let mut leaving = 0;
        for trial in 0..400 {
            let n = if trial % 2 == 0 { 6 } else { 8 };
            let m = 6;
            let a: Vec<f64> = (0..m * n).map(|_| rnd()).collect();
            let b: Vec<f64> = (0..m).map(|_| rnd()).collect();
            let mut x = vec![0.0; n];
            let info = nnls(&a, m, n, &b, &mut x, None, None, &mut ws);
            assert_eq!(info.status, LsqStatus::Converged);
            let nnz = x.iter().filter(|v| **v > 0.0).count();
            if info.iterations > nnz {
                leaving += 1;
            }
            let (xb, rb) = brute_nnls(&a, m, n, &b);
            assert!((info.rnorm - rb).abs() <= 1e-12 * rb.max(1.0), "trial {trial}: rnorm {} vs {rb}", info.rnorm);
            // x is unique for full column rank, or (generically) when b is outside the
            // cone; with n > m and rnorm = 0 any nonnegative solution of A x = b is optimal
            if n == m || rb > 1e-8 {
                for j in 0..n {
                    assert!((x[j] - xb[j]).abs() <= 1e-9 * (1.0 + xb[j].abs()), "trial {trial}: x {x:?} vs {xb:?}");
                }
            }
        }
        assert!(leaving >= 10, "only {leaving} problems had a column leave");
    }

    #[test]
    fn nnls_zero_b_rank_deficient_and_ties() {
        let mut ws = LsqWork::default();
        // b = 0: x = 0, rnorm 0, no inner pass
        let (a, m, n) = colmajor(&[&[1.0, -2.0, 0.5], &[0.3, 1.0, -1.0]]);
        let mut x = vec![1.0; n];
        let info = nnls(&a, m, n, &[0.0, 0.0], &mut x, None, None, &mut ws);
        assert_eq!((x.clone(), info.rnorm, info.iterations), (vec![0.0; 3], 0.0, 0));
        // rank-deficient: column 1 = 2 × column 0, column 2 = −column 0, column 3 zero;
        // b on column 0: any x0 + 2 x1 = 3 (x2 = x3 = 0) is optimal
        let (a, m, n) = colmajor(&[&[1.0, 2.0, -1.0, 0.0], &[1.0, 2.0, -1.0, 0.0], &[0.0, 0.0, 0.0, 0.0]]);
        let mut x = vec![0.0; n];
        let info = nnls(&a, m, n, &[3.0, 3.0, 0.0], &mut x, None, None, &mut ws);
        assert_eq!(info.status, LsqStatus::Converged);
        assert!((x[0] + 2.0 * x[1] - 3.0).abs() < 1e-14 && x[2] == 0.0 && x[3] == 0.0, "{x:?}");
        assert!(info.rnorm < 1e-14);
        // b outside the cone of a rank-deficient A: projection onto column 0's ray
        let mut x = vec![0.0; n];
        let info = nnls(&a, m, n, &[1.0, 3.0, 4.0], &mut x, None, None, &mut ws);
        assert!((x[0] + 2.0 * x[1] - 2.0).abs() < 1e-14 && x[2] == 0.0, "{x:?}");
        assert!((info.rnorm - (2.0f64 + 16.0).sqrt()).abs() < 1e-14);
        // ties: equal duals for every column; A = I gives x = b
        let (a, m, n) = colmajor(&[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0]]);
        let mut x = vec![0.0; n];
        let info = nnls(&a, m, n, &[2.0, 2.0, 2.0], &mut x, None, None, &mut ws);
        assert_eq!(x, vec![2.0, 2.0, 2.0]);
        assert_eq!(info.rnorm, 0.0);
        // a tie between two identical columns and a third at 45°: b = (1, 1) is reached
        // by the third alone (x = (0, 0, √2)) or by the pair with the first; rnorm 0
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let (a, m, n) = colmajor(&[&[1.0, 1.0, h], &[0.0, 0.0, h]]);
        let mut x = vec![0.0; n];
        let info = nnls(&a, m, n, &[1.0, 1.0], &mut x, None, None, &mut ws);
        assert!(info.rnorm < 1e-15 && (x[0] + x[1] + h * x[2] - 1.0).abs() < 1e-15 && (h * x[2] - 1.0).abs() < 1e-15, "{x:?}");
        // row-major entry: the same answer as the column-major one, bitwise
        let (a, m, n) = colmajor(&[&[1.0, 2.0, 0.5], &[0.3, -1.0, 2.0], &[1.5, 0.2, -0.7], &[0.1, 0.4, 1.0]]);
        let rm: Vec<f64> = (0..m).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| a[j * m + i]).collect();
        let b = [1.0, -0.5, 2.0, 0.3];
        let (mut x1, mut x2) = (vec![0.0; n], vec![0.0; n]);
        let i1 = nnls(&a, m, n, &b, &mut x1, None, None, &mut ws);
        let i2 = nnls_row_major(&rm, m, n, &b, &mut x2, None, None, &mut ws);
        assert_eq!((x1, i1), (x2, i2));
    }

    /// Seeded 6 × n problems of the kinds the fixed-size path must treat like the general
    /// one: random, rank-deficient (duplicated, zero, dependent columns), ties (repeated
    /// columns and unit columns), tiny caps (MaxIter) and user tolerances, wide scales.
    fn fixed_size_cases(n: usize, count: usize, seed0: u64) -> Vec<(Vec<f64>, Vec<f64>, Option<usize>, Option<f64>)> {
        let mut seed = seed0;
        let mut rnd = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
        };
        let m = 6;
        (0..count)
            .map(|trial| {
                let mut a: Vec<f64> = (0..m * n).map(|_| rnd()).collect();
                let mut b: Vec<f64> = (0..m).map(|_| rnd()).collect();
                match trial % 8 {
                    1 => a.copy_within(0..m, m),                                      // duplicated column
                    2 => a[2 * m..3 * m].iter_mut().for_each(|v| *v = 0.0),           // zero column
                    3 => {
                        // column 3 = column 0 − 2 column 1 (rank-deficient)
                        for i in 0..m {
                            a[3 * m + i] = a[i] - 2.0 * a[m + i];
                        }
                    }
                    4 => {
                        // identity block and b with ties
                        a.iter_mut().for_each(|v| *v = 0.0);
                        for j in 0..n {
                            a[j * m + j % m] = 1.0;
                        }
                        b = vec![1.0, 1.0, -1.0, 1.0, 0.5, 0.5];
                    }
                    5 => {
                        let sc = 10f64.powf(150.0 * rnd());
                        a.iter_mut().for_each(|v| *v *= sc);
                    }
                    6 => b = (0..m).map(|i| (0..n).map(|j| a[j * m + i] * (rnd() + 1.0)).sum()).collect(), // b in the cone
                    _ => {}
                }
                let maxiter = if trial % 5 == 0 { Some(1 + trial % 3) } else { None };
                let tol = match (trial % 7, trial % 11) {
                    (0, _) => Some(1e-3 * (rnd() + 1.0)),
                    (_, 3) => Some(-1e-3 * (rnd() + 1.0)), // negative: every non-passive column is a candidate
                    (_, 5) => Some(0.0),
                    _ => None,
                };
                (a, b, maxiter, tol)
            })
            .collect()
    }

    #[test]
    fn nnls_fixed_size_path_is_the_general_one_bitwise() {
        let mut ws = LsqWork::default();
        let (mut caps, mut leaving) = (0, 0);
        for n in [6usize, 7, 8] {
            for (trial, (a, b, maxiter, tol)) in fixed_size_cases(n, 3000, 17 + n as u64).into_iter().enumerate() {
                let (mut x1, mut x2) = (vec![0.0; n], vec![0.0; n]);
                let i1 = nnls(&a, 6, n, &b, &mut x1, maxiter, tol, &mut ws);
                let i2 = nnls_general(&a, 6, n, &b, &mut x2, maxiter, tol, &mut ws);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
                assert_eq!((bits(&x1), i1.rnorm.to_bits(), i1.iterations, i1.status), (bits(&x2), i2.rnorm.to_bits(), i2.iterations, i2.status), "n {n} trial {trial}");
                caps += (i1.status == LsqStatus::MaxIter) as usize;
                leaving += (i1.iterations > x1.iter().filter(|v| **v > 0.0).count()) as usize;
                // row-major entry through the fixed path: the same answer
                let rm: Vec<f64> = (0..6).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| a[j * 6 + i]).collect();
                let mut x3 = vec![0.0; n];
                let i3 = nnls_row_major(&rm, 6, n, &b, &mut x3, maxiter, tol, &mut ws);
                assert_eq!((bits(&x3), i3), (bits(&x1), i1), "n {n} trial {trial} row-major");
                // both builds of the fixed path (baseline and AVX2 where the CPU has it)
                for avx2 in [false, crate::small::has_avx2()] {
                    for (row_major, aa) in [(false, &a), (true, &rm)] {
                        let mut x4 = vec![0.0; n];
                        let i4 = match n {
                            6 => nnls_fixed::<6, 6>(avx2, aa, row_major, &b, &mut x4, maxiter, tol),
                            7 => nnls_fixed::<6, 7>(avx2, aa, row_major, &b, &mut x4, maxiter, tol),
                            _ => nnls_fixed::<6, 8>(avx2, aa, row_major, &b, &mut x4, maxiter, tol),
                        };
                        assert_eq!((bits(&x4), i4), (bits(&x1), i1), "n {n} trial {trial} avx2 {avx2} row-major {row_major}");
                    }
                }
            }
        }
        assert!(caps > 100 && leaving > 100, "caps {caps}, leaving {leaving}");
    }

    #[test]
    fn nnls_rows_fixed_is_the_per_problem_entry_bitwise() {
        // the chunk entry of the batched NNLS (one size and CPU dispatch for many
        // problems) against the per-problem entry, on both builds, with non-finite
        // problems mixed in and the options of `fixed_size_cases` (caps, tolerances)
        let mut ws = LsqWork::default();
        let code = |info: Option<LsqInfo>| info.map_or(0u8, |i| 1 + 2 * i.iterations as u8 + (i.status == LsqStatus::MaxIter) as u8);
        let (mut invalid, mut capped) = (0, 0);
        for n in [6usize, 7, 8] {
            let cases = fixed_size_cases(n, 600, 5 + n as u64);
            let rows = cases.len();
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for (k, (ac, bc, _, _)) in cases.iter().enumerate() {
                let mut rm: Vec<f64> = (0..6).flat_map(|i| (0..n).map(move |j| ac[j * 6 + i])).collect();
                let mut bb = bc.clone();
                if k % 97 == 5 {
                    rm[k % (6 * n)] = f64::NAN;
                }
                if k % 101 == 7 {
                    bb[k % 6] = f64::NEG_INFINITY;
                }
                a.extend(rm);
                b.extend(bb);
            }
            assert!(!has_fixed_size(6, n + 3) && has_fixed_size(6, n));
            for (maxiter, tol) in [(None, None), (Some(2), None), (None, Some(1e-3))] {
                let mut want_x = vec![0.0; rows * n];
                let mut want = Vec::new();
                for r in 0..rows {
                    let info = nnls_row_major_finite(&a[r * 6 * n..(r + 1) * 6 * n], 6, n, &b[r * 6..(r + 1) * 6], &mut want_x[r * n..(r + 1) * n], maxiter, tol, &mut ws);
                    want.push((code(info), info.map(|i| i.rnorm.to_bits())));
                }
                invalid += want.iter().filter(|w| w.0 == 0).count();
                capped += want.iter().filter(|w| w.0 > 0 && w.0 % 2 == 0).count();
                for avx2 in [false, crate::small::has_avx2()] {
                    let (mut x, mut rn, mut st) = (vec![0.0; rows * n], vec![0.0; rows], vec![9u8; rows]);
                    let finish = |info: Option<LsqInfo>, _: &mut [f64], rnorm: &mut f64| {
                        *rnorm = info.map_or(f64::NAN, |i| i.rnorm);
                        code(info)
                    };
                    assert!(nnls_rows_fixed(avx2, &a, 6, n, &b, &mut x, &mut rn, &mut st, maxiter, tol, finish));
                    for r in 0..rows {
                        assert_eq!(st[r], want[r].0, "n {n} row {r} avx2 {avx2}");
                        if let Some(bits) = want[r].1 {
                            assert_eq!(rn[r].to_bits(), bits, "n {n} row {r} avx2 {avx2}");
                            let xb = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
                            assert_eq!(xb(&x[r * n..(r + 1) * n]), xb(&want_x[r * n..(r + 1) * n]), "n {n} row {r} avx2 {avx2}");
                        }
                    }
                }
                // another size, or buffers that do not match the row count: nothing done
                let (mut x, mut rn, mut st) = (vec![0.0; rows * n], vec![0.0; rows], vec![9u8; rows]);
                assert!(!nnls_rows_fixed(true, &a, 6, n + 3, &b, &mut x, &mut rn, &mut st, maxiter, tol, |_, _, _| 0));
                assert!(!nnls_rows_fixed(true, &a[1..], 6, n, &b, &mut x, &mut rn, &mut st, maxiter, tol, |_, _, _| 0));
                assert!(st.iter().all(|&s| s == 9));
            }
        }
        assert!(invalid > 30 && capped > 100, "invalid {invalid}, capped {capped}");
    }

    #[test]
    fn nnls_rnorm_from_the_factorisation_is_the_residual_norm() {
        // a converged run reports ‖c[k..]‖ of the factorisation, a capped one the direct
        // norm: both must be ‖b − A x‖ of the returned x (computed here, in long form),
        // on the seeded kinds of `fixed_size_cases` (rank-deficient, zero and duplicated
        // columns, ties, b in the cone, caps, wide scales) and on b = 0
        let mut ws = LsqWork::default();
        let (mut conv, mut capped) = (0, 0);
        for n in [6usize, 7, 8] {
            let mut cases = fixed_size_cases(n, 400, 91 + n as u64);
            cases.push((cases[1].0.clone(), vec![0.0; 6], None, None));
            for (trial, (a, b, maxiter, tol)) in cases.into_iter().enumerate() {
                for general in [false, true] {
                    let mut x = vec![0.0; n];
                    let info = if general { nnls_general(&a, 6, n, &b, &mut x, maxiter, tol, &mut ws) } else { nnls(&a, 6, n, &b, &mut x, maxiter, tol, &mut ws) };
                    // in units of the largest term, so that wide scales do not overflow
                    let big = a.iter().chain(&b).fold(0.0f64, |s, v| s.max(v.abs())).max(f64::MIN_POSITIVE);
                    let xb = x.iter().fold(0.0f64, |s, v| s.max(v.abs())).max(1.0);
                    let mut r2 = 0.0;
                    for i in 0..6 {
                        let mut ri = b[i] / big;
                        for j in 0..n {
                            ri -= (a[j * 6 + i] / big) * (x[j] / xb) * xb;
                        }
                        r2 += ri * ri;
                    }
                    let direct = r2.sqrt();
                    let bn = b.iter().map(|v| (v / big) * (v / big)).sum::<f64>().sqrt();
                    let scale = bn + a.iter().map(|v| (v / big).abs()).sum::<f64>() * xb;
                    let rn = info.rnorm / big;
                    assert!((rn - direct).abs() <= 1e-12 * scale.max(f64::MIN_POSITIVE), "n {n} trial {trial} general {general}: {rn} vs {direct}");
                    if info.status == LsqStatus::Converged {
                        conv += 1;
                    } else {
                        capped += 1;
                    }
                }
            }
        }
        assert!(conv > 1000 && capped > 100, "converged {conv}, capped {capped}");
        // b = 0 exactly: rnorm 0 exactly
        let mut x = vec![0.0; 8];
        let a: Vec<f64> = (0..48).map(|i| ((i * 7) % 11) as f64 - 5.0).collect();
        assert_eq!(nnls(&a, 6, 8, &[0.0; 6], &mut x, None, None, &mut ws).rnorm, 0.0);
    }

    #[test]
    fn nnls_fixed_size_ties_enter_by_first_index() {
        // A = [I₆ | e₀ | e₁], b = 1: every dual is 1 (a tie of all eight columns); the
        // first index of a tie enters, so columns 0..6 enter in order and the duplicates
        // 6 and 7 are then dependent (x = (1, …, 1, 0, 0), rnorm 0; any split of x₀ + x₆
        // = 1 would be optimal, the tie rule picks this one), on both builds and layouts
        let mut a = vec![0.0; 48];
        for j in 0..8 {
            a[j * 6 + j % 6] = 1.0;
        }
        let rm: Vec<f64> = (0..6).flat_map(|i| (0..8).map(move |j| (i, j))).map(|(i, j)| a[j * 6 + i]).collect();
        let b = [1.0; 6];
        for avx2 in [false, crate::small::has_avx2()] {
            for (row_major, aa) in [(false, &a), (true, &rm)] {
                let mut x = vec![0.0; 8];
                let info = nnls_fixed::<6, 8>(avx2, aa, row_major, &b, &mut x, None, None);
                assert_eq!(x, vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0], "avx2 {avx2} row-major {row_major}");
                assert_eq!((info.rnorm, info.iterations, info.status), (0.0, 6, LsqStatus::Converged));
            }
        }
    }

    #[test]
    fn pow2_exponent_is_round_log2() {
        for v in [1.0, 1.4142135623730950, 1.4142135623730951, 0.70710678118654746, 0.7071067811865476, 3.0, 1e-300, 1e300, 5e-320, 0.5, 2.0] {
            assert_eq!(pow2_exponent(v), v.log2().round() as i32, "{v}");
        }
        assert_eq!((pow2_exponent(0.0), pow2_exponent(f64::INFINITY), pow2_exponent(f64::NAN)), (0, 0, 0));
        // the rule itself: v = f 2^E (f ∈ [1, 2)) → E, or E + 1 from f = √2 (rounded) on
        let r2 = std::f64::consts::SQRT_2;
        let below = f64::from_bits(r2.to_bits() - 1);
        for e in [-1022, -1000, -1, 0, 1, 500, 1023] {
            let p = |f: f64| f * 2f64.powi(e);
            assert_eq!((pow2_exponent(p(1.0)), pow2_exponent(p(below)), pow2_exponent(p(r2)), pow2_exponent(p(f64::from_bits(2f64.to_bits() - 1)))), (e, e, e + 1, e + 1), "{e}");
        }
        assert_eq!((pow2_exponent(f64::MAX), pow2_exponent(f64::MIN_POSITIVE)), (1024, -1022));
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
