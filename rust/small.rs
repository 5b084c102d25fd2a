//! Small fixed-size dense kernels (stack arrays, no heap, loops the compiler unrolls).

/// Iteration cap for nalgebra's SVD (`svd()` / `singular_values()` iterate without a
/// limit, and never return on non-finite entries): every SVD on a path user input reaches
/// goes through `try_svd(.., f64::EPSILON, SVD_MAX_ITER)` and treats `None` as "no answer".
pub const SVD_MAX_ITER: usize = 1000;

/// Determinant of an `N × N` matrix (rows) by LU with partial pivoting — the same pivot
/// choice and operation order as nalgebra's `lu().determinant()` (first largest |pivot|;
/// an exactly zero pivot column gives 0).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub fn det<const N: usize>(mut a: [[f64; N]; N]) -> f64 {
    let mut det = 1.0;
    for k in 0..N {
        let mut p = k;
        let mut best = a[k][k].abs();
        for i in (k + 1)..N {
            let v = a[i][k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 {
            return 0.0;
        }
        if p != k {
            a.swap(p, k);
            det = -det;
        }
        let piv = a[k][k];
        det *= piv;
        for i in (k + 1)..N {
            let f = a[i][k] / piv;
            for j in (k + 1)..N {
                a[i][j] -= f * a[k][j];
            }
        }
    }
    det
}

/// Solve `a x = b` (`N × N`, rows) by LU with partial pivoting, in the arithmetic of
/// nalgebra's `lu().solve()` (first largest |pivot|, multipliers `a_rk · (1/pivot)`,
/// column-oriented substitutions) but on the stack. `None` when a pivot is exactly zero.
/// [`solve_multi`] with one right-hand side (its operations for that column).
#[inline(always)]
pub fn solve<const N: usize>(a: [[f64; N]; N], b: [f64; N]) -> Option<[f64; N]> {
    solve_multi(a, b.map(|v| [v])).map(|x| x.map(|[v]| v))
}

/// [`solve`] for `M` right-hand sides at once: one factorisation (the pivoting and
/// multipliers of [`solve`]), each column of `b` carried through the same substitutions,
/// so each solution is bitwise the one-column solve.
#[inline(always)]
pub fn solve_multi<const N: usize, const M: usize>(a: [[f64; N]; N], b: [[f64; M]; N]) -> Option<[[f64; M]; N]> {
    let (u, y) = lu_eliminate(a, b)?;
    Some(lu_back_substitute(&u, y))
}

/// The elimination of [`solve_multi`]: `U` in the upper triangle of the returned matrix
/// (the part below it is left as it was) and the right-hand sides carried through the
/// same row operations. `None` when a pivot is exactly zero.
#[inline(always)]
#[allow(clippy::needless_range_loop, clippy::type_complexity)]
pub(crate) fn lu_eliminate<const N: usize, const M: usize>(mut a: [[f64; N]; N], mut b: [[f64; M]; N]) -> Option<([[f64; N]; N], [[f64; M]; N])> {
    for k in 0..N {
        let mut p = k;
        let mut best = a[k][k].abs();
        for i in (k + 1)..N {
            let v = a[i][k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 {
            return None;
        }
        if p != k {
            a.swap(p, k);
            b.swap(p, k);
        }
        let inv = 1.0 / a[k][k];
        for i in (k + 1)..N {
            let f = a[i][k] * inv;
            for j in (k + 1)..N {
                a[i][j] += -a[k][j] * f;
            }
            for c in 0..M {
                b[i][c] += -b[k][c] * f;
            }
        }
    }
    Some((a, b))
}

/// The back substitution of [`solve_multi`] with the `U` of [`lu_eliminate`].
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub(crate) fn lu_back_substitute<const N: usize, const M: usize>(u: &[[f64; N]; N], mut b: [[f64; M]; N]) -> [[f64; M]; N] {
    for i in (0..N).rev() {
        for c in 0..M {
            let x = b[i][c] / u[i][i];
            b[i][c] = x;
            for r in 0..i {
                b[r][c] += -x * u[r][i];
            }
        }
    }
    b
}

/// One elimination step of [`solve6`] (constant loop bounds: fully unrolled).
macro_rules! solve_step {
    ($a:ident, $b:ident, $k:literal) => {{
        let mut p = $k;
        let mut best = $a[$k][$k].abs();
        for i in ($k + 1)..6 {
            let v = $a[i][$k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 {
            return None;
        }
        if p != $k {
            $a.swap(p, $k);
            $b.swap(p, $k);
        }
        let inv = 1.0 / $a[$k][$k];
        for i in ($k + 1)..6 {
            let f = $a[i][$k] * inv;
            for j in ($k + 1)..6 {
                $a[i][j] += -$a[$k][j] * f;
            }
            $b[i] += -$b[$k] * f;
        }
    }};
}

/// [`solve`] for 6 × 6 (the same arithmetic, unrolled).
#[inline(always)]
pub fn solve6(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    solve_step!(a, b, 0);
    solve_step!(a, b, 1);
    solve_step!(a, b, 2);
    solve_step!(a, b, 3);
    solve_step!(a, b, 4);
    solve_step!(a, b, 5);
    for i in (0..6).rev() {
        let c = b[i] / a[i][i];
        b[i] = c;
        for r in 0..i {
            b[r] += -c * a[r][i];
        }
    }
    Some(b)
}

/// True when the CPU has AVX2 (detected once by std, then a cached flag): kernels with an
/// AVX2 build of the same code (bitwise the same results, no FMA contraction) use it.
#[inline]
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Max-norm of a slice; NaN if any entry is NaN (`f64::max` would silently drop a NaN
/// met earlier).
#[inline]
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, &b| if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b.abs()) })
}

/// One elimination step of [`det6`] on a matrix held by value: the pivot search of
/// [`det`] (first largest |a_i0|), then the Schur complement of the pivot row, built by
/// selecting rows with constant indices (no row swap in memory, so the matrix can live in
/// registers). Returns `(|pivot|, pivot, swapped, complement)`; the caller stops at a zero
/// pivot column. The arithmetic is [`det`]'s, operation for operation.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn lu_reduce<const N: usize, const N1: usize>(a: &[[f64; N]; N]) -> (f64, f64, bool, [[f64; N1]; N1]) {
    let mut p = 0;
    let mut best = a[0][0].abs();
    for i in 1..N {
        let v = a[i][0].abs();
        if v > best {
            best = v;
            p = i;
        }
    }
    let mut pr = a[0];
    for i in 1..N {
        if p == i {
            pr = a[i];
        }
    }
    let piv = pr[0];
    let mut s = [[0.0; N1]; N1];
    for i in 1..N {
        // after the swap of rows 0 and p, row i is the old row 0 when i == p
        let row = if p == i { a[0] } else { a[i] };
        let f = row[0] / piv;
        for j in 1..N {
            s[i - 1][j - 1] = row[j] - f * pr[j];
        }
    }
    (best, piv, p != 0, s)
}

/// [`det`] for 6 × 6: the same arithmetic (bitwise the same value), as a chain of
/// by-value elimination steps (about a third of the instructions of the row-swapping loop).
#[inline(always)]
pub fn det6(a: [[f64; 6]; 6]) -> f64 {
    let mut det = 1.0;
    macro_rules! step {
        ($m:expr, $n:literal, $n1:literal) => {{
            let (best, piv, swapped, s) = lu_reduce::<$n, $n1>(&$m);
            if best == 0.0 {
                return 0.0;
            }
            if swapped {
                det = -det;
            }
            det *= piv;
            s
        }};
    }
    let a5 = step!(a, 6, 5);
    let a4 = step!(a5, 5, 4);
    let a3 = step!(a4, 4, 3);
    let a2 = step!(a3, 3, 2);
    let a1 = step!(a2, 2, 1);
    let a0 = a1[0][0];
    if a0.abs() == 0.0 {
        return 0.0;
    }
    det * a0
}

/// Singular values of the `R × C` matrix (R ≥ C) whose columns are `cols`, by one-sided
/// (Hestenes) Jacobi rotations, in column order (not sorted). High relative accuracy; for
/// small matrices much cheaper than a general SVD. `None` for non-finite input or no
/// convergence in 40 sweeps.
#[inline]
pub fn jacobi_singular_values<const R: usize, const C: usize>(mut cols: [[f64; R]; C]) -> Option<[f64; C]> {
    if !cols.iter().flatten().all(|v| v.is_finite()) {
        return None;
    }
    let tol = 4e-15 * C as f64;
    let mut nrm = [0.0f64; C];
    for _sweep in 0..40 {
        for j in 0..C {
            nrm[j] = dot(&cols[j], &cols[j]);
        }
        let mut rotated = false;
        for p in 0..C {
            for q in (p + 1)..C {
                rotated |= jacobi_rotate(&mut cols, &mut nrm, p, q, tol);
            }
        }
        if !rotated {
            let mut sv = [0.0; C];
            for j in 0..C {
                sv[j] = dot(&cols[j], &cols[j]).sqrt();
            }
            return Some(sv);
        }
    }
    None
}

/// `xᵀy` of two stack vectors.
#[inline(always)]
pub fn dot<const R: usize>(x: &[f64; R], y: &[f64; R]) -> f64 {
    let mut s = 0.0;
    for k in 0..R {
        s += x[k] * y[k];
    }
    s
}

/// One one-sided (Hestenes) Jacobi rotation of columns `p` and `q` of `cols`, with their
/// squared norms `nrm` updated by the exact rotation identities (`α' = α − t g`,
/// `β' = β + t g`; the rotation zeroes `g = c_pᵀc_q`). `false` (nothing changed) when
/// the pair is already orthogonal to `tol` (`|g| ≤ tol √(α β)`). The step shared by every
/// Jacobi SVD of the core, whatever order it visits the pairs in.
#[inline(always)]
pub fn jacobi_rotate<const R: usize, const C: usize>(
    cols: &mut [[f64; R]; C],
    nrm: &mut [f64; C],
    p: usize,
    q: usize,
    tol: f64,
) -> bool {
    jacobi_rotation(cols, nrm, p, q, tol).is_some()
}

/// [`jacobi_rotate`], returning `(t, g)` of the rotation made (`t` its tangent, `g` the
/// dot product it zeroed), `None` when the pair is already orthogonal to `tol`.
#[inline(always)]
pub fn jacobi_rotation<const R: usize, const C: usize>(
    cols: &mut [[f64; R]; C],
    nrm: &mut [f64; C],
    p: usize,
    q: usize,
    tol: f64,
) -> Option<(f64, f64)> {
    let g = dot(&cols[p], &cols[q]);
    let (al, be) = (nrm[p], nrm[q]);
    if g == 0.0 || g.abs() <= tol * (al * be).sqrt() {
        return None;
    }
    let zeta = (be - al) / (2.0 * g);
    let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
    let cs = 1.0 / (1.0 + t * t).sqrt();
    let sn = cs * t;
    let (cp, cq) = (cols[p], cols[q]);
    for k in 0..R {
        cols[p][k] = cs * cp[k] - sn * cq[k];
        cols[q][k] = sn * cp[k] + cs * cq[k];
    }
    nrm[p] = (al - t * g).max(0.0);
    nrm[q] = (be + t * g).max(0.0);
    Some((t, g))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nalgebra::Matrix6;

    #[test]
    fn solve_matches_nalgebra_lu() {
        // an independent implementation: nalgebra's LU solve, on seeded random systems
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..200 {
            let mut a = [[0.0; 6]; 6];
            let mut b = [0.0; 6];
            for r in 0..6 {
                for c in 0..6 {
                    a[r][c] = rnd();
                }
                b[r] = rnd();
            }
            let m = Matrix6::from_fn(|r, c| a[r][c]);
            let want = m.lu().solve(&nalgebra::Vector6::from_column_slice(&b)).unwrap();
            let got = solve(a, b).unwrap();
            assert_eq!(solve6(a, b).unwrap(), got);
            for i in 0..6 {
                assert!((got[i] - want[i]).abs() <= 1e-12 * want.amax().max(1.0), "{got:?} vs {want:?}");
            }
            // and it solves the system
            for r in 0..6 {
                let ax: f64 = (0..6).map(|c| a[r][c] * got[c]).sum();
                assert!((ax - b[r]).abs() <= 1e-10 * want.amax().max(1.0));
            }
        }
        let mut sing = [[1.0; 3]; 3];
        sing[2] = [0.0; 3];
        assert!(solve(sing, [1.0; 3]).is_none());
    }

    #[test]
    fn regression_subnormal_entries_give_a_finite_determinant() {
        // the FAST Jacobian at [0,0,0,0,5e-324,0]: a zero column and subnormal entries
        // (nalgebra's LU multiplies by the reciprocal of a subnormal pivot: NaN)
        let mut a = [[0.0; 6]; 6];
        for (i, row) in a.iter_mut().enumerate() {
            row[i] = 1.0;
            row[2] = 0.0;
            row[4] = 5e-324 * (i as f64 + 1.0);
        }
        assert_eq!(det6(a), 0.0);
        assert_eq!(det(a), 0.0);
        let mut b = [[0.0; 4]; 4];
        for (i, row) in b.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        b[3][3] = 5e-324;
        b[0][3] = 1e-310;
        assert_eq!(det(b), 5e-324);
    }

    #[test]
    fn jacobi_singular_values_match_nalgebra() {
        use nalgebra::Matrix4;
        let mut s = 5u64;
        let mut r = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
        };
        for t in 0..300 {
            let mut a: [[f64; 4]; 4] = std::array::from_fn(|_| std::array::from_fn(|_| r()));
            if t % 2 == 1 {
                for row in a.iter_mut() {
                    row[3] = row[0] + 1e-10 * row[3]; // nearly rank deficient
                }
            }
            let cols: [[f64; 4]; 4] = std::array::from_fn(|j| std::array::from_fn(|i| a[i][j]));
            let mut got = jacobi_singular_values(cols).unwrap().to_vec();
            let flat: Vec<f64> = a.iter().flatten().copied().collect();
            let mut want = Matrix4::from_row_slice(&flat).singular_values().as_slice().to_vec();
            got.sort_by(|x, y| x.total_cmp(y));
            want.sort_by(|x, y| x.total_cmp(y));
            for (x, y) in got.iter().zip(&want) {
                assert!((x - y).abs() <= 1e-14 * want[3], "{got:?} {want:?}");
            }
        }
        assert!(jacobi_singular_values([[f64::NAN; 4]; 4]).is_none());
    }

    #[test]
    fn det_matches_nalgebra_lu_and_known_values() {
        // known: det of a permuted diagonal
        let mut a = [[0.0; 6]; 6];
        for i in 0..6 {
            a[i][(i + 1) % 6] = (i + 1) as f64;
        }
        // a cyclic shift of 6 is an odd permutation: det = −6!
        assert_eq!(det(a), -720.0);
        assert_eq!(det6(a), -720.0);
        assert_eq!(det([[0.0; 6]; 6]), 0.0);
        let mut s = 9u64;
        for _ in 0..200 {
            let mut m = [[0.0; 6]; 6];
            for row in m.iter_mut() {
                for v in row.iter_mut() {
                    s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    *v = ((s >> 11) as f64) / ((1u64 << 53) as f64) - 0.5;
                }
            }
            let flat: Vec<f64> = m.iter().flatten().copied().collect();
            let r = Matrix6::from_row_slice(&flat).lu().determinant();
            let d = det(m);
            assert!((d - r).abs() <= 1e-13 * r.abs().max(1e-3), "{d} vs {r}");
            assert_eq!(det6(m).to_bits(), d.to_bits());
        }
    }

    #[test]
    fn det6_is_bitwise_det_on_ties_zero_columns_and_non_finite_entries() {
        // det6 (by-value elimination steps) against the row-swapping loop of det: equal
        // bits on matrices whose pivot search meets ties, zero pivot columns at every
        // step, signed zeros, rank deficiency, infinities and NaN
        for m in hard_matrices() {
            assert_eq!(det6(m).to_bits(), det(m).to_bits(), "{m:?}");
        }
    }

    /// 3000 seeded 6 × 6 matrices whose pivot search meets ties (small integers), equal
    /// rows, zero columns, NaN, ∞, signed zeros and subnormals.
    pub(crate) fn hard_matrices() -> Vec<[[f64; 6]; 6]> {
        let mut out = Vec::new();
        let mut s = 11u64;
        let mut r = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for t in 0..3000 {
            let mut m = [[0.0; 6]; 6];
            for row in m.iter_mut() {
                for v in row.iter_mut() {
                    let u = r();
                    // small integers make ties in |a_ik| frequent
                    *v = if t % 3 == 0 { (u * 7.0).floor() - 3.0 } else { u - 0.5 };
                }
            }
            match t % 11 {
                1 => m[t % 6] = m[(t + 1) % 6], // two equal rows
                2 => m.iter_mut().for_each(|row| row[t % 6] = 0.0), // a zero column
                3 => m[t % 6][(t / 6) % 6] = f64::NAN,
                4 => m[t % 6][(t / 6) % 6] = f64::INFINITY,
                5 => m.iter_mut().for_each(|row| row[(t / 6) % 6] = -0.0),
                6 => m[t % 6][(t / 6) % 6] = 5e-324,
                _ => {}
            }
            out.push(m);
        }
        out
    }
}
