//! Small fixed-size dense kernels (stack arrays, no heap, loops the compiler unrolls).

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

/// One elimination step of [`det6`], with constant loop bounds (fully unrolled).
macro_rules! lu_step {
    ($a:ident, $det:ident, $k:literal) => {{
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
            return 0.0;
        }
        if p != $k {
            $a.swap(p, $k);
            $det = -$det;
        }
        let piv = $a[$k][$k];
        $det *= piv;
        for i in ($k + 1)..6 {
            let f = $a[i][$k] / piv;
            for j in ($k + 1)..6 {
                $a[i][j] -= f * $a[$k][j];
            }
        }
    }};
}

/// [`det`] for 6 × 6 (the same arithmetic, unrolled).
#[inline(always)]
pub fn det6(mut a: [[f64; 6]; 6]) -> f64 {
    let mut det = 1.0;
    lu_step!(a, det, 0);
    lu_step!(a, det, 1);
    lu_step!(a, det, 2);
    lu_step!(a, det, 3);
    lu_step!(a, det, 4);
    lu_step!(a, det, 5);
    det
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix6;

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
}
