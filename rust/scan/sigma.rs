//! Singular values of the cable scan's `M × 6` Jacobians (M = 6, 8) by one-sided
//! (Hestenes) Jacobi rotations: [`jacobi_sv`] for one matrix and [`jacobi_sv_x4`] for four
//! at once, one matrix per lane of an AVX2 register.
//!
//! Both run the same algorithm in the same IEEE operations (no FMA contraction), so every
//! lane of [`jacobi_sv_x4`] carries bitwise the value [`jacobi_sv`] gives for that matrix
//! alone: a pose's singular values never depend on the poses it shares a register with,
//! and the portable and AVX2 builds agree bit for bit.
//!
//! Algorithm (one matrix): the columns `c_0 … c_5` are rotated pairwise in the tournament
//! order [`ROUNDS6`] (five rounds of three disjoint pairs; every sweep visits each pair
//! once). A pair is rotated unless `g = c_pᵀc_q` is 0 or `|g| ≤ TOL √(α β)` (α, β the
//! squared column norms, `TOL = 2.4e-14`); the rotation zeroes `g` (Rutishauser's
//! `t = sign ζ / (|ζ| + √(1 + ζ²))`, `ζ = (β − α) / 2g`) and updates α, β by the exact
//! identities `max(α − t g, 0)`, `max(β + t g, 0)` (the step
//! [`crate::small::jacobi_rotate`] shared by the core's Jacobi SVDs). The norms are
//! recomputed from the columns after every sweep; after the first sweep without a rotation
//! the singular values are the column norms. `None` for non-finite input or no
//! convergence in 40 sweeps (the caller falls back to a general SVD).
//!
//! Tiny-rotation stop (from the fifth sweep on, `TINY_FROM`): a sweep whose rotations
//! are all tiny — each rotated pair had `|g| ≤ 2^-30 √(α β)` and its rotation
//! `ρ = |t| √(max(α, β) / min(α, β)) ≤ 2^-30` — also ends the sweeps, the singular values
//! being the refreshed column norms; the checking sweep that would follow (a sweep without
//! a rotation, or with rotations at the rounding level) is not run. Why the columns are
//! then orthogonal to `TOL` up to rounding: every cosine measured in that sweep is at most
//! `C = 2^-30` (the rotated pairs by the test, the others by `TOL`), and a cosine moves
//! only when one of its two columns is rotated, at most 8 times in a sweep; a rotation of
//! `(p, r)` replaces `c_p` by `cs c_p − sn c_r`, which moves `cos ∠(c_p, c_q)` by at most
//! `|t| |cos ∠(c_r, c_q)| √(α_r / α_p) + t² ≤ ρ · 2C + 2^-60` (so every cosine stays
//! below `2C` within the sweep; `α_p` itself moves by `|t g| ≤ ρ C α_p`) plus the rounding
//! of the new column, `2ε`. At exit a pair skipped at its visit therefore has
//! `|cos| ≤ TOL + γ_M + 8 (2^-59 + 2^-60 + 2ε) < TOL + 6e-15` (`γ_M ≈ M ε`: the rounding
//! of the measured cosine) and a pair rotated there less (its rotation leaves the
//! rounding `γ_M + 2ε` only) — against `TOL + γ_M` after a checking sweep.
//!
//! Accuracy guarantee: at exit every pair of columns has `|cos ∠(c_p, c_q)| ≤ TOL + 6e-15
//! < 1.25 TOL`, i.e. the Gram matrix is `D^½ (I + E) D^½` with `D` the squared column norms
//! and `‖E‖₂ ≤ 6.25 TOL`; so the returned σ_i (the column norms) differ from the singular
//! values of the rotated matrix by at most `≈ 3.1 TOL ≈ 7.5e-14` relative each (relative
//! perturbation theory of `D^½ H D^½`, Demmel–Veselić 1992). The rotations' rounding adds
//! `O(ε κ(B))` relative, `B` the matrix with unit columns (one-sided Jacobi is accurate
//! in that sense, unlike bidiagonalisation): relative accuracy for every matrix well
//! conditioned up to a column scaling, and in all cases an absolute error of a few
//! `ε σ_max` + `7.5e-14 σ_i` — what the tests demand against LAPACK's SVD (numpy):
//! `rtol 1e-12` where `σ_max / σ_min < 1e3`, `1e-13 σ_max` absolute near singular poses.
//!
//! Four lanes: each lane keeps its own rotations and convergence test; a lane that has
//! converged (a sweep without a rotation, or with tiny rotations only) is frozen — its
//! result is taken at that sweep, exactly when [`jacobi_sv`] returns — and the register
//! keeps sweeping until every lane has converged. A lane that does not rotate a pair gets
//! the identity rotation (`cs = 1, sn = 0, t = 0`), which leaves every non-zero entry and
//! norm unchanged
//! (`1·x − 0·y = x`, `α − 0·g = α`) and can at most flip the sign of a zero entry; zero
//! signs never reach a decision (the tests compare `g` with 0 and `|g|` with a norm) nor a
//! singular value (sums of squares). Matrices that [`jacobi_sv`] rescales (largest entry
//! outside `[2^-200, 2^200]`) or rejects (non-finite) are handed to it outside the
//! register: inside that range no product, dot product or rotated entry can overflow, so
//! `0·g = ±0` holds above.

/// Round-robin (tournament) order of the 15 column pairs of six columns: five rounds of
/// three disjoint pairs. The three rotations of a round are independent, so their long
/// latency chains (square roots and divisions) overlap in the CPU; a sweep still visits
/// every pair once (cyclic Jacobi with a parallel ordering converges as the row-cyclic
/// one).
pub const ROUNDS6: [[(usize, usize); 3]; 5] = [
    [(0, 1), (2, 3), (4, 5)],
    [(0, 2), (1, 4), (3, 5)],
    [(0, 3), (1, 5), (2, 4)],
    [(0, 4), (1, 3), (2, 5)],
    [(0, 5), (1, 2), (3, 4)],
];

/// [`ROUNDS6`] flattened: the visiting order of the pairs in a sweep.
const PAIRS: [(usize, usize); 15] = {
    let mut out = [(0, 0); 15];
    let mut k = 0;
    while k < 15 {
        out[k] = ROUNDS6[k / 3][k % 3];
        k += 1;
    }
    out
};

/// Orthogonality tolerance of a column pair (cosine of the angle), `4e-15 · 6`.
const TOL: f64 = 4e-15 * 6.0;
/// Sweep cap.
const MAX_SWEEPS: usize = 40;

/// `xᵀy` of two columns, summed in index order from 0.
#[inline(always)]
fn dot<const M: usize>(x: &[f64; M], y: &[f64; M]) -> f64 {
    let mut s = x[0] * y[0];
    for k in 1..M {
        s += x[k] * y[k];
    }
    s
}

/// Singular values (unsorted, in column order) of the `M × 6` matrix whose columns are
/// `c`, by one-sided Jacobi rotations (see the module docs for the algorithm and its
/// accuracy). `None` for non-finite input or no convergence in 40 sweeps. `c` is
/// overwritten by the rotated columns (scaled by a power of two if its largest entry is
/// outside `[2^-200, 2^200]`: exact, and the singular values are scaled back).
#[inline(always)]
pub fn jacobi_sv<const M: usize>(c: &mut [[f64; M]; 6]) -> Option<[f64; 6]> {
    let mx = max_abs_finite(c)?;
    if mx > HI || (mx < LO && mx > 0.0) {
        return jacobi_scaled(c, mx);
    }
    jacobi_in_range(c)
}

/// Largest entry magnitude, `None` if an entry is not finite (out of line: keeps the
/// sweeps' register allocation as without the check).
#[inline(never)]
fn max_abs_finite<const M: usize>(c: &[[f64; M]; 6]) -> Option<f64> {
    let (mut mx, mut finite) = (0.0f64, true);
    for v in c.iter().flatten() {
        let a = v.abs();
        finite &= a < f64::INFINITY; // false for ±∞ and NaN
        mx = if a > mx { a } else { mx };
    }
    finite.then_some(mx)
}

/// [`jacobi_sv`] of a matrix whose largest entry `mx` is outside the range: scaled into it
/// by a power of two, the singular values scaled back.
#[cold]
#[inline(never)]
fn jacobi_scaled<const M: usize>(c: &mut [[f64; M]; 6], mx: f64) -> Option<[f64; 6]> {
    let e = floor_log2(mx);
    c.iter_mut().flatten().for_each(|v| *v = mul_pow2(*v, -e));
    jacobi_in_range(c).map(|sv| sv.map(|s| mul_pow2(s, e)))
}

/// Largest entry magnitude of the range the sweeps run in unscaled (2^200); below it no
/// product, dot product, rotated entry or product of two squared norms can overflow.
const HI: f64 = 1.6069380442589903e60;
/// Smallest nonzero largest entry magnitude run unscaled (2^-200).
const LO: f64 = 6.223015277861142e-61;

/// `⌊log₂ x⌋` of a positive finite `x` (subnormals included).
fn floor_log2(x: f64) -> i32 {
    if x < f64::MIN_POSITIVE {
        return floor_log2(x * pow2(600)) - 600;
    }
    ((x.to_bits() >> 52) & 0x7ff) as i32 - 1023
}

/// `2^k` for `|k| ≤ 1000`.
fn pow2(k: i32) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// `x · 2^k` in exact steps (rounded only where the result leaves the normal range).
fn mul_pow2(mut x: f64, mut k: i32) -> f64 {
    while k > 1000 {
        x *= pow2(1000);
        k -= 1000;
    }
    while k < -1000 {
        x *= pow2(-1000);
        k += 1000;
    }
    x * pow2(k)
}

/// The sweeps of [`jacobi_sv`] on a finite matrix with entries in range.
#[inline(always)]
fn jacobi_in_range<const M: usize>(c: &mut [[f64; M]; 6]) -> Option<[f64; 6]> {
    sweeps_in_range(c).map(|(sv, _)| sv)
}

/// [`jacobi_in_range`] with the way it ended: `Some(true)` the tiny-rotation stop,
/// `Some(false)` a sweep without a rotation.
#[inline(always)]
fn sweeps_in_range<const M: usize>(c: &mut [[f64; M]; 6]) -> Option<([f64; 6], bool)> {
    let mut nrm = [0.0f64; 6];
    for j in 0..6 {
        nrm[j] = dot(&c[j], &c[j]);
    }
    for sweep in 0..MAX_SWEEPS {
        let mut rotated = false;
        // every rotation of this sweep tiny (module docs; tested from sweep TINY_FROM on)
        let mut tiny = true;
        for round in &ROUNDS6 {
            for &(p, q) in round {
                if sweep < TINY_FROM {
                    rotated |= crate::small::jacobi_rotate(c, &mut nrm, p, q, TOL);
                } else {
                    let (al, be) = (nrm[p], nrm[q]);
                    if let Some((t, g)) = crate::small::jacobi_rotation(c, &mut nrm, p, q, TOL) {
                        rotated = true;
                        tiny &= is_tiny(g, t, al, be);
                    }
                }
            }
        }
        if !rotated {
            // no rotation in this sweep: the norms are still the columns' dot products
            return Some((nrm.map(f64::sqrt), false));
        }
        // refresh the norms once per sweep (no drift from the updates)
        for j in 0..6 {
            nrm[j] = dot(&c[j], &c[j]);
        }
        if sweep >= TINY_FROM && tiny {
            // only tiny rotations: every pair is orthogonal to TOL + 6e-15 (module docs)
            return Some((nrm.map(f64::sqrt), true));
        }
    }
    None
}

/// First sweep (0-based) whose rotations are tested for the tiny-rotation stop: in the
/// first four sweeps of the scan's Jacobians the rotations are large (cosines of about
/// 0.7, 0.4, 0.04, 1e-6 at the FAST benchmark poses), so the four-lane build spends no
/// test there.
const TINY_FROM: usize = 4;
/// Bound on a tiny rotation's measured cosine `|g| / √(α β)` (2^-30).
const TINY_COS: f64 = 9.313225746154785e-10;
/// Bound on a tiny rotation's `ρ² = t² max(α, β) / min(α, β)` (2^-60).
const TINY_RHO2: f64 = 8.673617379884035e-19;

/// A rotation by `t` of a pair with dot product `g` and squared norms `α`, `β` is tiny:
/// `|g| ≤ 2^-30 √(α β)` and `t² max(α, β) ≤ 2^-60 min(α, β)` (the operations of the
/// four-lane build, in the same order).
#[inline(always)]
fn is_tiny(g: f64, t: f64, al: f64, be: f64) -> bool {
    g.abs() <= TINY_COS * (al * be).sqrt() && (t * t) * al.max(be) <= TINY_RHO2 * al.min(be)
}

/// [`jacobi_sv`] of four matrices at once: `c[j][i][l]` is entry `(i, j)` of matrix `l`.
/// Lane `l` of the result is bitwise `jacobi_sv` of matrix `l` (module docs). `avx2`
/// selects the four-lane AVX2 build and must only be true when the CPU has AVX2
/// ([`crate::small::has_avx2`]); otherwise the four matrices run one after the other.
#[inline]
pub fn jacobi_sv_x4<const M: usize>(c: &[[[f64; 4]; M]; 6], avx2: bool) -> [Option<[f64; 6]>; 4] {
    #[cfg(target_arch = "x86_64")]
    if avx2 && crate::small::has_avx2() {
        // SAFETY: the CPU has AVX2 (run-time detection just above)
        return unsafe { x4_avx2(c) };
    }
    let _ = avx2;
    std::array::from_fn(|l| {
        jacobi_sv::<M>(&mut std::array::from_fn(|j| {
            std::array::from_fn(|i| c[j][i][l])
        }))
    })
}

/// The four-lane build of [`jacobi_sv`] (module docs: per-lane rotations, identity
/// rotation where a lane does not rotate, per-lane freeze at convergence).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn x4_avx2<const M: usize>(c: &[[[f64; 4]; M]; 6]) -> [Option<[f64; 6]>; 4] {
    use std::arch::x86_64::*;
    let mut col = [[_mm256_setzero_pd(); M]; 6];
    for j in 0..6 {
        for i in 0..M {
            col[j][i] = _mm256_loadu_pd(c[j][i].as_ptr());
        }
    }
    x4_cols::<M>(col)
}

/// [`jacobi_sv_x4`] of four matrices whose Jacobian rows are in AVX2 lanes:
/// `rows[i][j]` holds entry `(i, j)` of the four matrices (lane `l` = matrix `l`), the
/// layout of a four-pose IK + Jacobian kernel. Lane `l` of the result is bitwise
/// [`jacobi_sv`] of matrix `l`.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub unsafe fn jacobi_sv_rows4<const M: usize>(
    rows: &[[std::arch::x86_64::__m256d; 6]; M],
) -> [Option<[f64; 6]>; 4] {
    x4_cols::<M>(std::array::from_fn(|j| std::array::from_fn(|i| rows[i][j])))
}

/// A compiler barrier on `v`: its value is in memory before this point and read from
/// memory after it (an empty `asm!` that receives the address and may read or write
/// memory). No instruction is emitted; it keeps the sweeps from holding all 36 column
/// entries in registers across pairs (more than the 16 AVX registers: spilled twice
/// over) — each pair loads its two columns and stores them back.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn spill<T>(v: &mut T) {
    // SAFETY: the assembly is empty (it only names the register holding the address)
    unsafe { std::arch::asm!("/* {0} */", in(reg) v as *mut T, options(nostack, preserves_flags)) };
}

/// The four-lane sweeps on columns in lanes (`col[j][i]` = entry `(i, j)`).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn x4_cols<const M: usize>(
    mut col: [[std::arch::x86_64::__m256d; M]; 6],
) -> [Option<[f64; 6]>; 4] {
    use std::arch::x86_64::*;
    let absmask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fff_ffff_ffff_ffff));
    let signmask = _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MIN));
    let hi = _mm256_set1_pd(HI);
    // lanes in the register: every entry finite and at most 2^200 in magnitude, the
    // largest at least 2^-200 or zero (the range `jacobi_sv` runs unscaled)
    let mut inside = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    let mut mx = _mm256_setzero_pd();
    for cj in &col {
        for &v in cj {
            let a = _mm256_and_pd(v, absmask);
            inside = _mm256_and_pd(inside, _mm256_cmp_pd::<_CMP_LE_OQ>(a, hi));
            mx = _mm256_max_pd(mx, a);
        }
    }
    let in_lo = _mm256_or_pd(
        _mm256_cmp_pd::<_CMP_GE_OQ>(mx, _mm256_set1_pd(LO)),
        _mm256_cmp_pd::<_CMP_EQ_OQ>(mx, _mm256_setzero_pd()),
    );
    let inside_bits = _mm256_movemask_pd(_mm256_and_pd(inside, in_lo));
    let inside = _mm256_and_pd(inside, in_lo);
    // non-finite, huge or tiny entries (rare): the one-matrix path decides those lanes,
    // on the input (before the sweeps rotate it)
    let mut out: [Option<[f64; 6]>; 4] = [None; 4];
    if inside_bits != 0b1111 {
        outside_lanes(&col, inside_bits, &mut out);
    }
    #[inline(always)]
    unsafe fn vdot<const M: usize>(x: &[__m256d; M], y: &[__m256d; M]) -> __m256d {
        // started at the first product, not at 0 + it (as `dot`): the sums differ at most
        // in the sign of a zero, which no decision or singular value sees
        let mut s = _mm256_mul_pd(x[0], y[0]);
        for k in 1..M {
            s = _mm256_add_pd(s, _mm256_mul_pd(x[k], y[k]));
        }
        s
    }
    let zero = _mm256_setzero_pd();
    let one = _mm256_set1_pd(1.0);
    let two = _mm256_set1_pd(2.0);
    let tol = _mm256_set1_pd(TOL);
    let tiny_cos = _mm256_set1_pd(TINY_COS);
    let tiny_rho2 = _mm256_set1_pd(TINY_RHO2);
    let mut nrm = [zero; 6];
    for j in 0..6 {
        nrm[j] = vdot(&col[j], &col[j]);
    }
    let mut sv = [zero; 6];
    let mut act = inside; // lanes still sweeping
    let mut done = 0i32; // lanes converged
    if inside_bits != 0 {
        // lanes that rotated / made a rotation that is not tiny, in the current sweep
        let (mut rot, mut bad);
        macro_rules! pair {
            ($k:expr, $tiny:expr) => {{
                let (p, q) = PAIRS[$k];
                let g = vdot(&col[p], &col[q]);
                let (al, be) = (nrm[p], nrm[q]);
                // rotate where |g| > TOL √(αβ): the complement of `jacobi_sv`'s skip test
                // `g == 0 || |g| ≤ TOL √(αβ)` (g = 0 passes the second clause anyway, as
                // α, β ≥ 0 are finite; g, α, β are finite inside the range, so no NaN)
                let sab = _mm256_sqrt_pd(_mm256_mul_pd(al, be));
                let absg = _mm256_and_pd(g, absmask);
                let doit = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(absg, _mm256_mul_pd(tol, sab)), act);
                if _mm256_movemask_pd(doit) != 0 {
                    rot = _mm256_or_pd(rot, doit);
                    let zeta = _mm256_div_pd(_mm256_sub_pd(be, al), _mm256_mul_pd(two, g));
                    // f64::signum: ±1 by the sign bit (ζ is finite where the lane rotates:
                    // g is a finite nonzero and β − α finite inside the range)
                    let sgn = _mm256_or_pd(_mm256_and_pd(zeta, signmask), one);
                    let t = _mm256_div_pd(
                        sgn,
                        _mm256_add_pd(
                            _mm256_and_pd(zeta, absmask),
                            _mm256_sqrt_pd(_mm256_add_pd(one, _mm256_mul_pd(zeta, zeta))),
                        ),
                    );
                    // the identity rotation in the lanes that do not rotate this pair: t = +0
                    // gives cs = 1/√(1 + 0) = 1 and sn = 1 · 0 = +0 exactly
                    let t = _mm256_and_pd(t, doit);
                    let cs = _mm256_div_pd(
                        one,
                        _mm256_sqrt_pd(_mm256_add_pd(one, _mm256_mul_pd(t, t))),
                    );
                    let sn = _mm256_mul_pd(cs, t);
                    if $tiny {
                        // `is_tiny`, the lanes rotating here that fail it marked in `bad`
                        let ok = _mm256_and_pd(
                            _mm256_cmp_pd::<_CMP_LE_OQ>(absg, _mm256_mul_pd(tiny_cos, sab)),
                            _mm256_cmp_pd::<_CMP_LE_OQ>(
                                _mm256_mul_pd(_mm256_mul_pd(t, t), _mm256_max_pd(al, be)),
                                _mm256_mul_pd(tiny_rho2, _mm256_min_pd(al, be)),
                            ),
                        );
                        bad = _mm256_or_pd(bad, _mm256_andnot_pd(ok, doit));
                    }
                    // the two columns reloaded from memory for the rotation (as
                    // operands, instead of held from the dot product and spilled)
                    spill(&mut col);
                    for k in 0..M {
                        let (x, y) = (col[p][k], col[q][k]);
                        col[p][k] = _mm256_sub_pd(_mm256_mul_pd(cs, x), _mm256_mul_pd(sn, y));
                        col[q][k] = _mm256_add_pd(_mm256_mul_pd(sn, x), _mm256_mul_pd(cs, y));
                    }
                    let tg = _mm256_mul_pd(t, g);
                    let np = _mm256_sub_pd(al, tg);
                    let nq = _mm256_add_pd(be, tg);
                    // max(x, 0) as f64::max: x where x > 0, else +0 (also for NaN; a norm is
                    // never −0, so the two agree)
                    nrm[p] = _mm256_and_pd(np, _mm256_cmp_pd::<_CMP_GT_OQ>(np, zero));
                    nrm[q] = _mm256_and_pd(nq, _mm256_cmp_pd::<_CMP_GT_OQ>(nq, zero));
                }
                // the columns and norms back in memory between pairs (see `spill`)
                spill(&mut col);
                spill(&mut nrm);
            }};
        }
        // one sweep (the 15 pairs unrolled: constant column indices, no index arithmetic
        // or bounds checks per pair); `$tiny`: mark the lanes with a rotation that is not
        // tiny in `bad`
        macro_rules! sweep {
            ($tiny:expr) => {{
                pair!(0, $tiny);
                pair!(1, $tiny);
                pair!(2, $tiny);
                pair!(3, $tiny);
                pair!(4, $tiny);
                pair!(5, $tiny);
                pair!(6, $tiny);
                pair!(7, $tiny);
                pair!(8, $tiny);
                pair!(9, $tiny);
                pair!(10, $tiny);
                pair!(11, $tiny);
                pair!(12, $tiny);
                pair!(13, $tiny);
                pair!(14, $tiny);
            }};
        }
        for sweep in 0..MAX_SWEEPS {
            (rot, bad) = (zero, zero);
            if sweep < TINY_FROM {
                sweep!(false);
            } else {
                sweep!(true);
            }
            // lanes without a rotation in this sweep have converged: take their values now
            let conv = _mm256_andnot_pd(rot, act);
            if _mm256_movemask_pd(conv) != 0 {
                // a lane's norms are unchanged by a sweep without its rotations (identity
                // rotations: `α − 0·g = α`), so they still are the columns' dot products
                for j in 0..6 {
                    sv[j] = _mm256_blendv_pd(sv[j], _mm256_sqrt_pd(nrm[j]), conv);
                }
                done |= _mm256_movemask_pd(conv);
            }
            act = _mm256_and_pd(act, rot);
            if _mm256_movemask_pd(act) == 0 {
                break;
            }
            for j in 0..6 {
                nrm[j] = vdot(&col[j], &col[j]);
            }
            if sweep >= TINY_FROM {
                // lanes whose rotations in this sweep were all tiny have converged too:
                // their values from the refreshed norms (as `jacobi_sv`)
                let stop = _mm256_andnot_pd(bad, act);
                if _mm256_movemask_pd(stop) != 0 {
                    for j in 0..6 {
                        sv[j] = _mm256_blendv_pd(sv[j], _mm256_sqrt_pd(nrm[j]), stop);
                    }
                    done |= _mm256_movemask_pd(stop);
                    act = _mm256_and_pd(act, bad);
                    if _mm256_movemask_pd(act) == 0 {
                        break;
                    }
                }
            }
        }
    }
    let mut lanes = [[0.0f64; 4]; 6];
    for j in 0..6 {
        _mm256_storeu_pd(lanes[j].as_mut_ptr(), sv[j]);
    }
    for (l, o) in out.iter_mut().enumerate() {
        if inside_bits & done & (1 << l) != 0 {
            *o = Some([lanes[0][l], lanes[1][l], lanes[2][l], lanes[3][l], lanes[4][l], lanes[5][l]]);
        }
    }
    out
}

/// [`jacobi_sv`] of the lanes of `col` not in `inside_bits`, into `out`.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[cold]
#[inline(never)]
unsafe fn outside_lanes<const M: usize>(
    col: &[[std::arch::x86_64::__m256d; M]; 6],
    inside_bits: i32,
    out: &mut [Option<[f64; 6]>; 4],
) {
    let mut lanes = [[[0.0f64; 4]; M]; 6];
    for j in 0..6 {
        for i in 0..M {
            // SAFETY: AVX2 (this function's precondition); the slot holds 4 f64
            unsafe { std::arch::x86_64::_mm256_storeu_pd(lanes[j][i].as_mut_ptr(), col[j][i]) };
        }
    }
    for (l, o) in out.iter_mut().enumerate() {
        if inside_bits & (1 << l) == 0 {
            let mut one: [[f64; M]; 6] = std::array::from_fn(|j| std::array::from_fn(|i| lanes[j][i][l]));
            *o = jacobi_sv::<M>(&mut one);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(s: &mut u64) -> f64 {
        *s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*s >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
    }

    fn bits(v: &Option<[f64; 6]>) -> Option<[u64; 6]> {
        v.map(|a| a.map(f64::to_bits))
    }

    /// Matrices of every kind the lanes must keep apart: random, graded, nearly rank
    /// deficient, a zero column, exactly orthogonal (no rotation at all), NaN/inf, huge
    /// (outside the register), tiny and subnormal entries, repeated columns, ±0.
    fn zoo<const M: usize>(s: &mut u64, n: usize) -> Vec<[[f64; M]; 6]> {
        (0..n)
            .map(|t| {
                let mut c: [[f64; M]; 6] = std::array::from_fn(|_| std::array::from_fn(|_| lcg(s)));
                match t % 13 {
                    1 => c.iter_mut().enumerate().for_each(|(j, cj)| {
                        cj.iter_mut().for_each(|v| *v *= 10f64.powi(-2 * j as i32))
                    }),
                    2 => {
                        let (a, b) = (c[0], c[1]);
                        c[5].iter_mut()
                            .enumerate()
                            .for_each(|(i, v)| *v = a[i] - 2.0 * b[i] + 1e-9 * *v);
                    }
                    3 => c[t % 6] = [0.0; M],
                    4 => {
                        c = [[0.0; M]; 6];
                        for j in 0..6 {
                            c[j][j] = (j as f64 - 2.5) * 3.0;
                        }
                    }
                    5 => c[t % 6][0] = f64::NAN,
                    6 => c[(t / 13) % 6][M - 1] = f64::INFINITY,
                    7 => c[2][1] = 1e200,
                    8 => c.iter_mut().flatten().for_each(|v| *v *= 1e-160),
                    9 => c.iter_mut().flatten().for_each(|v| *v *= 5e-310),
                    10 => c[4] = c[1],
                    11 => c
                        .iter_mut()
                        .flatten()
                        .for_each(|v| *v = (*v * 4.0).round() * 0.0),
                    12 => c.iter_mut().flatten().for_each(|v| *v = (*v * 6.0).round()),
                    0 if t % 5 == 0 => c.iter_mut().flatten().for_each(|v| *v *= 1e55),
                    0 if t % 5 == 1 => c.iter_mut().flatten().for_each(|v| *v *= 1e-55),
                    _ => {}
                }
                c
            })
            .collect()
    }

    fn lanes_equal_one_matrix<const M: usize>(seed: u64) {
        let mut s = seed;
        let z = zoo::<M>(&mut s, 520);
        let mut idx = 7u64;
        for b in 0..400 {
            // four matrices drawn from the zoo (neighbours of every kind)
            let pick: [usize; 4] = std::array::from_fn(|l| {
                idx = idx
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                if b < 130 {
                    4 * b + l
                } else {
                    ((idx >> 33) as usize) % z.len()
                }
            });
            let x4: [[[f64; 4]; M]; 6] = std::array::from_fn(|j| {
                std::array::from_fn(|i| std::array::from_fn(|l| z[pick[l]][j][i]))
            });
            let want: [Option<[u64; 6]>; 4] =
                std::array::from_fn(|l| bits(&jacobi_sv(&mut z[pick[l]].clone())));
            let portable = jacobi_sv_x4(&x4, false).map(|v| bits(&v));
            assert_eq!(portable, want);
            let fast = jacobi_sv_x4(&x4, crate::small::has_avx2()).map(|v| bits(&v));
            assert_eq!(fast, want, "lanes {pick:?}");
            #[cfg(target_arch = "x86_64")]
            if crate::small::has_avx2() {
                // the row-major lane layout of a four-pose IK + Jacobian kernel
                use std::arch::x86_64::{__m256d, _mm256_loadu_pd};
                // SAFETY: the CPU has AVX2 (checked above); each load reads 4 f64
                let rows: [[__m256d; 6]; M] = std::array::from_fn(|i| {
                    std::array::from_fn(|j| unsafe { _mm256_loadu_pd(x4[j][i].as_ptr()) })
                });
                // SAFETY: as above
                assert_eq!(unsafe { jacobi_sv_rows4(&rows) }.map(|v| bits(&v)), want);
            }
        }
    }

    #[test]
    fn range_constants_are_the_powers_of_two() {
        assert_eq!(HI, 2f64.powi(200));
        assert_eq!(LO, 2f64.powi(-200));
        assert_eq!(pow2(-1000), 2f64.powi(-1000));
        assert_eq!(floor_log2(5e-324), -1074);
        assert_eq!(floor_log2(f64::MAX), 1023);
        assert_eq!(floor_log2(0.75), -1);
        assert_eq!(mul_pow2(3.0, -1075), 5e-324 * 2.0);
    }

    #[test]
    fn scaled_matrices_give_the_scaled_singular_values() {
        // a power-of-two scale commutes with every operation of the sweeps
        let mut s = 17u64;
        for c in zoo::<6>(&mut s, 40).iter().filter(|c| {
            c.iter()
                .flatten()
                .all(|v| v.is_finite() && v.abs() < 1e3 && v.abs() > 1e-3 || *v == 0.0)
        }) {
            let want = jacobi_sv(&mut c.clone()).unwrap();
            for k in [-900, -300, 250, 900] {
                let mut cs = *c;
                cs.iter_mut().flatten().for_each(|v| *v = mul_pow2(*v, k));
                let got = jacobi_sv(&mut cs).unwrap();
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!(*g, mul_pow2(*w, k), "{k}");
                }
            }
        }
    }

    #[test]
    fn every_lane_is_bitwise_the_one_matrix_result_6x6() {
        lanes_equal_one_matrix::<6>(3);
    }

    #[test]
    fn every_lane_is_bitwise_the_one_matrix_result_8x6() {
        lanes_equal_one_matrix::<8>(4);
    }

    #[test]
    fn tiny_rotation_stop_fires_and_keeps_the_columns_orthogonal() {
        // the stop is taken on a good part of the random and graded matrices; at exit every
        // pair of the returned columns has |cos| ≤ TOL + 6e-15 (module docs; recomputed
        // here in f64, ±γ_6 ≈ 1.4e-15, so 1.25 TOL bounds it), and the singular values
        // agree with nalgebra's bidiagonal SVD (an independent oracle) to 1e-13 σ_max
        use nalgebra::DMatrix;
        let mut s = 21u64;
        let (mut stops, mut n) = (0, 0);
        for c in zoo::<6>(&mut s, 650) {
            let fine = c.iter().flatten().all(|v| v.is_finite() && v.abs() <= 1e3);
            let mx = c.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            if !fine || mx < 1e-3 {
                continue;
            }
            let mut r = c;
            let Some((sv, tiny)) = sweeps_in_range(&mut r) else { panic!("{c:?}") };
            n += 1;
            stops += tiny as usize;
            for p in 0..6 {
                for q in p + 1..6 {
                    let (a, b) = (dot(&r[p], &r[p]), dot(&r[q], &r[q]));
                    if a > 0.0 && b > 0.0 {
                        let cos = dot(&r[p], &r[q]).abs() / (a * b).sqrt();
                        assert!(cos <= 1.25 * TOL, "{tiny} {p} {q} {cos:e}");
                    }
                }
            }
            let m = DMatrix::from_fn(6, 6, |i, j| c[j][i]);
            let mut want = m.try_svd(false, false, f64::EPSILON, 1000).unwrap().singular_values.as_slice().to_vec();
            let mut got = sv.to_vec();
            got.sort_by(|x, y| x.total_cmp(y));
            want.sort_by(|x, y| x.total_cmp(y));
            for (x, y) in got.iter().zip(&want) {
                assert!((x - y).abs() <= 1e-13 * want[5], "{got:?} vs {want:?}");
            }
        }
        assert!(n > 300 && stops * 6 > n, "{stops} tiny stops of {n}");
    }

    #[test]
    fn singular_values_match_nalgebra_and_flag_bad_input() {
        // oracle: nalgebra's bidiagonal QR SVD (shares no code with the Jacobi sweeps)
        use nalgebra::DMatrix;
        let mut s = 9u64;
        let z = zoo::<6>(&mut s, 260);
        for (t, c) in z.iter().enumerate() {
            let finite = c.iter().flatten().all(|v| v.is_finite());
            let got = jacobi_sv(&mut c.clone());
            if !finite {
                assert!(got.is_none());
                continue;
            }
            if got.is_none() {
                // one entry 1e200 beside entries 0.3: the squared norms of the other
                // columns underflow beside it; reported (the scan falls back to a general
                // SVD), never a wrong value
                assert_eq!(t % 13, 7, "{c:?}");
                continue;
            }
            let mut got = got.unwrap().to_vec();
            let m = DMatrix::from_fn(6, 6, |i, j| c[j][i]);
            let mut want = m
                .try_svd(false, false, f64::EPSILON, 1000)
                .unwrap()
                .singular_values
                .as_slice()
                .to_vec();
            got.sort_by(|x, y| x.total_cmp(y));
            want.sort_by(|x, y| x.total_cmp(y));
            for (x, y) in got.iter().zip(&want) {
                assert!((x - y).abs() <= 1e-13 * want[5], "{got:?} vs {want:?}");
            }
        }
    }
}
