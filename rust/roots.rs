//! All complex roots of a real polynomial (degree ≤ [`MAX_DEGREE`]).
//!
//! Coefficients are in `numpy.roots` order (highest power first). Leading zeros are
//! stripped (the degree drops, as in numpy); trailing zeros give exact zero roots.
//!
//! Algorithm (chosen on evidence, see `docs/benchmarks.md` and `tests/test_roots.py`):
//! 1. coefficients normalised by their largest modulus (exact scaling does not move roots);
//! 2. Bini's initial approximations from the upper convex hull of `(i, log|a_i|)` (circles
//!    whose radii follow the Newton polygon, so wide-range roots start at the right
//!    magnitude);
//! 3. Aberth–Ehrlich simultaneous iteration (Gauss–Seidel updates), `p/p'` evaluated on the
//!    reversed polynomial for `|z| > 1` (no overflow for roots up to ~1e150); a root stops
//!    when `|p(z)|` is below the running rounding-error bound of Horner's rule (backward
//!    stable, like an eigenvalue method), at most [`MAX_ITER`] sweeps;
//! 4. conjugate pairing; roots without a conjugate partner are real: imaginary part set to
//!    0 and polished by Newton with compensated Horner evaluation (double-double accurate
//!    residuals, so real roots are usually better than numpy's);
//! 5. close pairs: a conjugate pair with a small imaginary part is tested at the critical
//!    point `x*` of `p` (Newton on `p'`): `p(x*)·p''(x*) < 0` ⇒ two real roots
//!    `x* ± √(−2p/p'')` (polished); `> 0` ⇒ a genuine complex pair; `|p(x*)|` below the
//!    compensated error bound ⇒ indistinguishable in double precision from a close real
//!    pair: both roots get [`FLAG_CLOSE_PAIR`]. A close real pair is therefore never
//!    silently returned as a complex pair.
//!
//! Output order: ascending real part, then imaginary part.

use crate::batch::{self, rows_of, Done, Exec, Flat, Threads};
use crate::error::{Error, Result};
use crate::status::Status;
use nalgebra::Complex;

type C = Complex<f64>;

#[inline]
fn md(z: C) -> f64 {
    z.norm_sqr().sqrt()
}

/// Largest supported degree.
pub const MAX_DEGREE: usize = 32;
/// Cap on Aberth sweeps.
pub const MAX_ITER: usize = 400;
/// Root computed normally.
pub const FLAG_OK: u8 = 0;
/// One root of a conjugate pair that double precision cannot tell from a pair of close
/// real roots (or a double real root).
pub const FLAG_CLOSE_PAIR: u8 = 1;
/// The Aberth iteration did not reach its stopping criterion for this root.
pub const FLAG_NOT_CONVERGED: u8 = 2;

const EPS: f64 = f64::EPSILON;

/// Roots of one polynomial.
#[derive(Debug, Clone, PartialEq)]
pub struct Roots {
    /// Roots (length = effective degree).
    pub z: Vec<C>,
    /// Per-root flags ([`FLAG_OK`], [`FLAG_CLOSE_PAIR`], [`FLAG_NOT_CONVERGED`]).
    pub flags: Vec<u8>,
}

// ---------------------------------------------------------------------------------------
// evaluation helpers (coefficients highest power first)
// ---------------------------------------------------------------------------------------

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let z = s - a;
    (s, (a - (s - z)) + (b - z))
}

#[inline]
fn split(a: f64) -> (f64, f64) {
    let c = 134217729.0 * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, al * bl - (((p - ah * bh) - al * bh) - ah * bl))
}

/// Compensated Horner (Graillat–Langlois–Louvet): `p(x)` as if in twice the precision.
/// Returns `(value, error bound)`.
fn comp_horner(c: &[f64], x: f64) -> (f64, f64) {
    let n = c.len().saturating_sub(1) as f64;
    let mut s = c[0];
    let mut err = 0.0;
    let mut abs = c[0].abs();
    let ax = x.abs();
    for &ci in &c[1..] {
        let (p, pe) = two_prod(s, x);
        let (s2, se) = two_sum(p, ci);
        s = s2;
        err = err * x + (pe + se);
        abs = abs * ax + ci.abs();
    }
    let v = s + err;
    let g = 2.0 * n * EPS / (1.0 - 2.0 * n * EPS);
    (v, EPS * v.abs() + 4.0 * g * g * abs)
}

/// `(p, p', p'')` at a real `x` by plain Horner.
fn horner3(c: &[f64], x: f64) -> (f64, f64, f64) {
    let (mut p, mut d1, mut d2) = (c[0], 0.0, 0.0);
    for &ci in &c[1..] {
        d2 = d2 * x + d1;
        d1 = d1 * x + p;
        p = p * x + ci;
    }
    (p, d1, 2.0 * d2)
}

/// `(p(z), p'(z), Σ|a_i||z|^i)` at a complex `z` by Horner.
#[inline]
fn horner_c(c: &[f64], z: C) -> (C, C, f64) {
    let mut p = C::new(c[0], 0.0);
    let mut d = C::new(0.0, 0.0);
    let az = md(z);
    let mut abs = c[0].abs();
    for &ci in &c[1..] {
        d = d * z + p;
        p = p * z + ci;
        abs = abs * az + ci.abs();
    }
    (p, d, abs)
}

/// Newton correction `p(z)/p'(z)` and whether `|p(z)|` is within rounding noise.
/// For `|z| > 1` the reversed polynomial is evaluated at `1/z` (no overflow).
#[inline]
fn newton_ratio(c: &[f64], rev: &[f64], z: C) -> (C, bool) {
    let n = (c.len() - 1) as f64;
    let tol = 4.0 * n * EPS;
    if z.norm_sqr() <= 1.0 {
        let (p, d, abs) = horner_c(c, z);
        let small = md(p) <= tol * abs;
        (p / d, small)
    } else {
        let y = z.inv();
        let (r, dr, abs) = horner_c(rev, y);
        let small = md(r) <= tol * abs;
        // p/p' = z r / (n r − y r')
        (z * r / (r * n - y * dr), small)
    }
}

/// Bini's starting points from the upper convex hull of `(i, log|a_i|)`, `a_i` the
/// coefficient of `z^i`.
fn initial_points(c: &[f64], out: &mut [C]) {
    let n = c.len() - 1;
    // low-first log moduli
    let lg: Vec<f64> = (0..=n).map(|i| {
        let a = c[n - i].abs();
        if a > 0.0 { a.ln() } else { f64::NEG_INFINITY }
    }).collect();
    let mut hull: Vec<usize> = Vec::with_capacity(n + 1);
    for i in 0..=n {
        if !lg[i].is_finite() {
            continue;
        }
        while hull.len() >= 2 {
            let a = hull[hull.len() - 2];
            let b = hull[hull.len() - 1];
            // remove b if it lies on or below the segment a -> i
            let cross = (b as f64 - a as f64) * (lg[i] - lg[a]) - (i as f64 - a as f64) * (lg[b] - lg[a]);
            if cross >= 0.0 {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(i);
    }
    let sigma = 0.7;
    let mut idx = 0;
    for w in hull.windows(2) {
        let (k, l) = (w[0], w[1]);
        let m = l - k;
        let r = ((lg[k] - lg[l]) / m as f64).exp();
        for j in 0..m {
            let ang = 2.0 * std::f64::consts::PI * (j as f64 / m as f64 + k as f64 / n as f64) + sigma;
            if idx < out.len() {
                out[idx] = C::from_polar(r, ang);
                idx += 1;
            }
        }
    }
    while idx < out.len() {
        out[idx] = C::from_polar(1.0, idx as f64);
        idx += 1;
    }
}

/// Polish a real root by Newton with compensated residuals (on the reversed polynomial
/// for |x| > 1). Returns the polished root.
fn polish_real(c: &[f64], rev: &[f64], x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let (poly, inv) = if x.abs() > 1.0 { (rev, true) } else { (c, false) };
    let mut t = if inv { 1.0 / x } else { x };
    let mut best = comp_horner(poly, t).0.abs();
    for _ in 0..6 {
        let (v, _) = comp_horner(poly, t);
        let (_, d, _) = horner3(poly, t);
        if d == 0.0 || !d.is_finite() {
            break;
        }
        let dt = v / d;
        let tn = t - dt;
        let vn = comp_horner(poly, tn).0.abs();
        if !(vn <= best) {
            break;
        }
        best = vn;
        t = tn;
        if dt.abs() <= EPS * t.abs() {
            break;
        }
    }
    if inv { 1.0 / t } else { t }
}

/// Decide a cluster of two roots near the real axis with centre `x0` and half-size
/// `half` at the critical point `x*` of `p` (Newton on `p'`): `p(x*)·p''(x*) < 0` ⇒ two
/// real roots `x* ± √(−2p/p'')`; `> 0` ⇒ the complex pair `x* ± i√(2p/p'')`; `|p(x*)|`
/// below the compensated error bound ⇒ undecidable in double precision: the best guess
/// with [`FLAG_CLOSE_PAIR`].
fn resolve_cluster(c: &[f64], x0: f64, half: f64) -> (C, C, u8) {
    let mut xs = x0;
    for _ in 0..8 {
        let (_, d1, d2) = horner3(c, xs);
        if d2 == 0.0 || !d2.is_finite() {
            break;
        }
        let step = d1 / d2;
        if !step.is_finite() || (xs - step - x0).abs() > 4.0 * half {
            break;
        }
        xs -= step;
        if step.abs() <= EPS * xs.abs() {
            break;
        }
    }
    let (p, bound) = comp_horner(c, xs);
    let (_, _, d2) = horner3(c, xs);
    if !(d2.abs() > 0.0) || !p.is_finite() {
        return (C::new(x0, half), C::new(x0, -half), FLAG_CLOSE_PAIR);
    }
    let flag = if p.abs() <= bound { FLAG_CLOSE_PAIR } else { FLAG_OK };
    let r = -2.0 * p / d2;
    if r >= 0.0 {
        let s = r.sqrt();
        (C::new(xs - s, 0.0), C::new(xs + s, 0.0), flag)
    } else {
        let s = (-r).sqrt();
        (C::new(xs, s), C::new(xs, -s), flag)
    }
}

/// All roots of one real polynomial (highest power first). Errors: non-finite
/// coefficients, degree > [`MAX_DEGREE`].
pub fn roots(coeffs: &[f64]) -> Result<Roots> {
    crate::error::check_finite("coeffs", coeffs)?;
    let first = match coeffs.iter().position(|&v| v != 0.0) {
        Some(f) => f,
        None => return Ok(Roots { z: vec![], flags: vec![] }),
    };
    let mut c = &coeffs[first..];
    let mut zeros = 0;
    while c.len() > 1 && c[c.len() - 1] == 0.0 {
        c = &c[..c.len() - 1];
        zeros += 1;
    }
    let n = c.len() - 1;
    if n + zeros > MAX_DEGREE {
        return Err(Error::Invalid(format!("roots: degree {} exceeds the maximum {}", n + zeros, MAX_DEGREE)));
    }
    let mut z: Vec<C> = Vec::with_capacity(n + zeros);
    let mut flags: Vec<u8> = Vec::with_capacity(n + zeros);
    if n >= 1 {
        let scale = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let cn: Vec<f64> = c.iter().map(|v| v / scale).collect();
        let rev: Vec<f64> = cn.iter().rev().copied().collect();
        if n == 1 {
            z.push(C::new(-cn[1] / cn[0], 0.0));
            flags.push(FLAG_OK);
        } else {
            let (zz, ff) = aberth(&cn, &rev);
            z.extend(zz);
            flags.extend(ff);
        }
    }
    for _ in 0..zeros {
        z.push(C::new(0.0, 0.0));
        flags.push(FLAG_OK);
    }
    // sort: ascending real part, then imaginary part
    let mut idx: Vec<usize> = (0..z.len()).collect();
    idx.sort_by(|&a, &b| {
        z[a].re.partial_cmp(&z[b].re).unwrap_or(std::cmp::Ordering::Equal).then(
            z[a].im.partial_cmp(&z[b].im).unwrap_or(std::cmp::Ordering::Equal),
        )
    });
    Ok(Roots { z: idx.iter().map(|&i| z[i]).collect(), flags: idx.iter().map(|&i| flags[i]).collect() })
}

fn aberth(c: &[f64], rev: &[f64]) -> (Vec<C>, Vec<u8>) {
    let n = c.len() - 1;
    let mut z = vec![C::new(0.0, 0.0); n];
    initial_points(c, &mut z);
    let mut done = vec![false; n];
    let mut last = vec![f64::INFINITY; n];
    let mut left = n;
    for _sweep in 0..MAX_ITER {
        if left == 0 {
            break;
        }
        for i in 0..n {
            if done[i] {
                continue;
            }
            let (ratio, small) = newton_ratio(c, rev, z[i]);
            if small || !ratio.re.is_finite() || !ratio.im.is_finite() {
                done[i] = true;
                left -= 1;
                continue;
            }
            let mut s = C::new(0.0, 0.0);
            for j in 0..n {
                if j != i {
                    s += (z[i] - z[j]).inv();
                }
            }
            let w = ratio / (C::new(1.0, 0.0) - ratio * s);
            if w.re.is_finite() && w.im.is_finite() {
                z[i] -= w;
                let wn = md(w);
                // converged, or stagnating at the rounding-noise level
                if wn <= 4.0 * EPS * md(z[i]) || (wn >= last[i] && wn <= 1e-7 * md(z[i])) {
                    done[i] = true;
                    left -= 1;
                }
                last[i] = wn;
            }
        }
    }
    let mut flags: Vec<u8> = done.iter().map(|&d| if d { FLAG_OK } else { FLAG_NOT_CONVERGED }).collect();
    // close clusters of two roots near the real axis: decide real pair / complex pair /
    // undecidable at the critical point (compensated evaluation)
    let mut handled = vec![false; n];
    for i in 0..n {
        if handled[i] {
            continue;
        }
        let mut best: Option<(usize, f64)> = None;
        for j in 0..n {
            if j != i {
                let dd = md(z[j] - z[i]);
                if best.is_none_or(|(_, b)| dd < b) {
                    best = Some((j, dd));
                }
            }
        }
        let Some((j, dij)) = best else { continue };
        if handled[j] {
            continue;
        }
        let scale = 1.0 + 0.5 * (z[i].re + z[j].re).abs();
        let near_axis = z[i].im.abs() <= 1e-3 * scale && z[j].im.abs() <= 1e-3 * scale;
        if !near_axis || dij > 1e-3 * scale {
            continue;
        }
        let mut iso = f64::INFINITY;
        for k in 0..n {
            if k != i && k != j {
                iso = iso.min(md(z[k] - z[i])).min(md(z[k] - z[j]));
            }
        }
        if dij >= 0.25 * iso {
            continue;
        }
        let inv = (0.5 * (z[i].re + z[j].re)).abs() > 1.0;
        let (poly, zi, zj) = if inv { (rev, z[i].inv(), z[j].inv()) } else { (c, z[i], z[j]) };
        let x0 = 0.5 * (zi.re + zj.re);
        let half = 0.5 * md(zi - zj) + 0.5 * (zi.im.abs() + zj.im.abs());
        let (a, b, flag) = resolve_cluster(poly, x0, half.max(1e-300));
        let back = |w: C| if inv { w.inv() } else { w };
        let (mut a, mut b) = (back(a), back(b));
        if a.im == 0.0 && b.im == 0.0 {
            a = C::new(polish_real(c, rev, a.re), 0.0);
            b = C::new(polish_real(c, rev, b.re), 0.0);
        } else {
            // complex pair: a couple of Newton steps, then exact conjugates
            for _ in 0..3 {
                let (r, _) = newton_ratio(c, rev, a);
                if r.re.is_finite() && r.im.is_finite() {
                    a -= r;
                }
            }
            a = C::new(a.re, a.im.abs());
            b = a.conj();
        }
        z[i] = a;
        z[j] = b;
        flags[i] = flags[i].max(flag);
        flags[j] = flags[j].max(flag);
        handled[i] = true;
        handled[j] = true;
    }
    // conjugate pairing of the rest
    let mut partner: Vec<Option<usize>> = vec![None; n];
    for i in 0..n {
        if handled[i] || partner[i].is_some() || !(z[i].im > 0.0) {
            continue;
        }
        let mut best: Option<(usize, f64)> = None;
        for j in 0..n {
            if j == i || handled[j] || partner[j].is_some() || !(z[j].im < 0.0) {
                continue;
            }
            let dist = md(z[j] - z[i].conj());
            if best.is_none_or(|(_, b)| dist < b) {
                best = Some((j, dist));
            }
        }
        if let Some((j, dist)) = best {
            if dist < z[i].im {
                partner[i] = Some(j);
                partner[j] = Some(i);
            }
        }
    }
    for i in 0..n {
        if handled[i] {
            continue;
        }
        match partner[i] {
            None => {
                z[i] = C::new(polish_real(c, rev, z[i].re), 0.0);
            }
            Some(j) if z[i].im > 0.0 => {
                let m = C::new(0.5 * (z[i].re + z[j].re), 0.5 * (z[i].im - z[j].im));
                z[i] = m;
                z[j] = m.conj();
            }
            Some(_) => {}
        }
    }
    (z, flags)
}

crate::row_outputs! {
    /// Outputs of [`roots_into`], `w = n_coef − 1` slots per row, NaN-padded (flags 0)
    /// when leading zeros lower the degree.
    pub struct RootsOut / RootsBatch (w: usize) {
        /// (N, w) real parts.
        re: f64 = [w],
        /// (N, w) imaginary parts.
        im: f64 = [w],
        /// (N, w) root flags ([`FLAG_OK`], [`FLAG_CLOSE_PAIR`], [`FLAG_NOT_CONVERGED`]).
        flags: u8 = [w],
        /// (N,) effective degree (0 for rows with status INVALID_INPUT).
        degree: u32 = [],
    }
}

fn check_coef(n_coef: usize) -> Result<()> {
    if n_coef < 1 || n_coef > MAX_DEGREE + 1 {
        return Err(Error::Invalid(format!("roots: {} coefficients per row; expected 1..={}", n_coef, MAX_DEGREE + 1)));
    }
    Ok(())
}

/// Batched roots of `N` polynomials of `n_coef` coefficients each (row-major) into
/// caller buffers; status [`Status::InvalidInput`] for non-finite rows.
pub fn roots_into(exec: &Exec<'_>, coeffs: &[f64], n_coef: usize, out: RootsOut<'_>, status: &mut [u8]) -> Result<Done> {
    check_coef(n_coef)?;
    let input = Flat::new("coeffs", coeffs, n_coef)?;
    batch::run(exec, &input, out, status, || (), |_, row, mut o| {
        o.re.fill(f64::NAN);
        o.im.fill(f64::NAN);
        o.flags.fill(FLAG_OK);
        match roots(row) {
            Ok(rt) => {
                for (k, (zz, f)) in rt.z.iter().zip(&rt.flags).enumerate().take(o.re.len()) {
                    o.re[k] = zz.re;
                    o.im[k] = zz.im;
                    o.flags[k] = *f;
                }
                o.degree[0] = rt.z.len() as u32;
                Status::Ok
            }
            Err(_) => {
                o.degree[0] = 0;
                Status::InvalidInput
            }
        }
    })
}

/// See [`RootsOut`].
pub fn roots_batch(coeffs: &[f64], n_coef: usize, threads: Threads) -> Result<RootsBatch> {
    check_coef(n_coef)?;
    let n = rows_of("coeffs", coeffs, n_coef)?;
    let mut b = RootsBatch::alloc(n, n_coef - 1)?;
    let (v, st) = b.view();
    roots_into(&threads.into(), coeffs, n_coef, v, st)?;
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly_from_roots(rs: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &r in rs {
            let mut n = vec![0.0; c.len() + 1];
            for (i, &v) in c.iter().enumerate() {
                n[i] += v;
                n[i + 1] -= r * v;
            }
            c = n;
        }
        c
    }

    #[test]
    fn simple_real_and_complex() {
        let r = roots(&[1.0, -6.0, 11.0, -6.0]).unwrap();
        let got: Vec<f64> = r.z.iter().map(|z| z.re).collect();
        for (g, e) in got.iter().zip([1.0, 2.0, 3.0]) {
            assert!((g - e).abs() < 1e-14);
        }
        assert!(r.z.iter().all(|z| z.im == 0.0));
        let r = roots(&[1.0, 0.0, 1.0]).unwrap();
        assert!((r.z[0] - C::new(0.0, -1.0)).norm() < 1e-15 && (r.z[1] - C::new(0.0, 1.0)).norm() < 1e-15);
    }

    #[test]
    fn leading_and_trailing_zeros_like_numpy() {
        let r = roots(&[0.0, 0.0, 2.0, -4.0, 0.0, 0.0]).unwrap();
        assert_eq!(r.z.len(), 3);
        assert_eq!(r.z.iter().filter(|z| z.norm() == 0.0).count(), 2);
        assert!(r.z.iter().any(|z| (z.re - 2.0).abs() < 1e-15));
        assert!(roots(&[0.0, 0.0]).unwrap().z.is_empty());
        assert!(roots(&[f64::NAN, 1.0]).is_err());
        assert!(roots(&vec![1.0; 40]).is_err());
    }

    #[test]
    fn wilkinson_like_and_wide_range() {
        let rs: Vec<f64> = (1..=12).map(|k| k as f64).collect();
        let r = roots(&poly_from_roots(&rs)).unwrap();
        for (z, e) in r.z.iter().zip(&rs) {
            assert!((z.re - e).abs() < 1e-6 * e, "{z} vs {e}");
        }
        let rs = [1e-6, 1e-3, 1.0, 1e3, 1e6];
        let r = roots(&poly_from_roots(&rs)).unwrap();
        for (z, e) in r.z.iter().zip(&rs) {
            assert!(((z.re - e) / e).abs() < 1e-12, "{z} vs {e}");
        }
    }

    #[test]
    fn close_real_pair_is_real_or_flagged() {
        for gap in [1e-4, 1e-6, 1e-8] {
            let c = poly_from_roots(&[-0.7, 0.3, 0.3 + gap, 1.9, 2.5]);
            let r = roots(&c).unwrap();
            for (z, f) in r.z.iter().zip(&r.flags) {
                assert!(z.im == 0.0 || *f == FLAG_CLOSE_PAIR, "gap {gap}: {z} flag {f}");
            }
        }
    }

    #[test]
    fn batch_serial_equals_parallel() {
        let mut s = 7u64;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64) - 0.5
        };
        let c: Vec<f64> = (0..17 * 600).map(|_| rnd()).collect();
        let a = roots_batch(&c, 17, Threads::Exactly(1)).unwrap();
        let b = roots_batch(&c, 17, Threads::Exactly(2)).unwrap();
        let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.re), bits(&b.re));
        assert_eq!(bits(&a.im), bits(&b.im));
        assert_eq!(a.status, b.status);
        assert!(a.degree.iter().all(|&d| d == 16));
    }
}
