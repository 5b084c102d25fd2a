//! Interval extensions of the cable kinematics (conventions in [`crate::conventions`]):
//! rotation R = Rz(α)·Ry(β)·Rx(γ) over a box of Euler angles, cable vectors
//! `l_i = p + R b_i − a_i`, lengths `|l_i|`, unit vectors and Jacobian rows
//! `[u_iᵀ, ((R b_i) × u_i)ᵀ]`. Natural interval extensions of the float formulas of
//! [`crate::geometry::rotation_zyx`] and [`crate::cable::kinematics`]: every pose of the
//! box maps into the computed enclosure (the overestimation shrinks linearly with the box
//! width, which the bisection exploits).

use crate::cable::CableModel;
use crate::interval::{sum, Interval as I};

/// 3-vector of intervals.
pub type V3 = [I; 3];
/// 3 × 3 interval matrix, row-major.
pub type M3 = [[I; 3]; 3];

/// The box `[lo, hi]` as six intervals.
pub fn box_of(lo: &[f64; 6], hi: &[f64; 6]) -> [I; 6] {
    std::array::from_fn(|k| I::new(lo[k], hi[k]))
}

/// Enclosure of Rz(α)·Ry(β)·Rx(γ) over the angle intervals.
pub fn rotation_zyx(a: I, b: I, g: I) -> M3 {
    let (sa, ca) = (a.sin(), a.cos());
    let (sb, cb) = (b.sin(), b.cos());
    let (sg, cg) = (g.sin(), g.cos());
    [
        [ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg],
        [sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg],
        [-sb, cb * sg, cb * cg],
    ]
}

/// `R v` for a float vector v.
pub fn mat_vec(r: &M3, v: &[f64; 3]) -> V3 {
    std::array::from_fn(|i| sum((0..3).map(|j| r[i][j] * v[j])))
}

/// Cross product.
pub fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Interval cable quantities over a pose box.
#[derive(Debug, Clone)]
pub struct BoxKin {
    /// `R b_i` enclosures.
    pub rb: Vec<V3>,
    /// Cable vectors `l_i`.
    pub l: Vec<V3>,
    /// Lengths `|l_i|`.
    pub lengths: Vec<I>,
    /// Jacobian rows `[u_iᵀ, ((R b_i) × u_i)ᵀ]`.
    pub jac: Vec<[I; 6]>,
    /// Rotation enclosure.
    pub rot: M3,
}

/// Enclose lengths and Jacobian rows of `model` over the box `x` (six intervals).
pub fn box_kinematics(model: &CableModel, x: &[I; 6]) -> BoxKin {
    let rot = rotation_zyx(x[3], x[4], x[5]);
    let m = model.n_cables();
    let mut out = BoxKin { rb: Vec::with_capacity(m), l: Vec::with_capacity(m), lengths: Vec::with_capacity(m), jac: Vec::with_capacity(m), rot };
    for i in 0..m {
        let b = model.platform[i];
        let a = model.base[i];
        let rb = mat_vec(&rot, &[b.x, b.y, b.z]);
        let l: V3 = [x[0] + rb[0] - a.x, x[1] + rb[1] - a.y, x[2] + rb[2] - a.z];
        let n = sum(l.iter().map(|c| c.sqr())).sqrt();
        // u_k = l_k / |l|; tighter per component: l_k / sqrt(l_k² + rest) is monotone in
        // l_k, but the plain quotient is already sound
        let u: V3 = std::array::from_fn(|k| {
            let q = l[k] / n;
            q.intersect(&I::new(-1.0, 1.0))
        });
        let c = cross(&rb, &u);
        out.jac.push([u[0], u[1], u[2], c[0], c[1], c[2]]);
        out.rb.push(rb);
        out.l.push(l);
        out.lengths.push(n);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cable::kinematics::{inverse_kinematics, jacobian_into, CableData};
    use crate::testutil::proptest_config;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(proptest_config(128))]

        /// Soundness: float kinematics at random points of random boxes lie inside the
        /// interval enclosures (float results carry ≤ 1e-12 relative error, far below
        /// the box widths drawn here, so membership with that tolerance is the test).
        #[test]
        fn float_points_inside_enclosures(
            c in prop::array::uniform6(-1.0f64..1.0),
            w in prop::array::uniform6(0.0f64..1.0),
            t in prop::array::uniform6(0.0f64..=1.0),
        ) {
            let model = CableModel::fast_2001();
            let centre = [20.0 * c[0], 20.0 * c[1], -150.0 + 20.0 * c[2], 0.3 * c[3], 0.3 * c[4], 0.3 * c[5]];
            let half = [2.0 * w[0], 2.0 * w[1], 2.0 * w[2], 0.05 * w[3], 0.05 * w[4], 0.05 * w[5]];
            let lo: [f64; 6] = std::array::from_fn(|k| centre[k] - half[k]);
            let hi: [f64; 6] = std::array::from_fn(|k| centre[k] + half[k]);
            let bk = box_kinematics(&model, &box_of(&lo, &hi));
            let pose: [f64; 6] = std::array::from_fn(|k| lo[k] + t[k] * (hi[k] - lo[k]));
            let mut d = CableData::new(&model);
            inverse_kinematics(&model, &mut d, &pose);
            let mut j = vec![0.0; 36];
            jacobian_into(&d, &mut j);
            let inside = |x: f64, e: &I| e.lo - 1e-12 * (1.0 + x.abs()) <= x && x <= e.hi + 1e-12 * (1.0 + x.abs());
            for i in 0..6 {
                prop_assert!(inside(d.lengths[i], &bk.lengths[i]));
                for k in 0..6 {
                    prop_assert!(inside(j[6 * i + k], &bk.jac[i][k]), "J[{i}][{k}] = {} not in {:?}", j[6 * i + k], bk.jac[i][k]);
                }
            }
        }
    }

    #[test]
    fn point_box_is_tight() {
        // a degenerate box: the enclosure is within a few hundred ulps of the float values
        let model = CableModel::fast_2001();
        let p = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0];
        let bk = box_kinematics(&model, &box_of(&p, &p));
        let mut d = CableData::new(&model);
        inverse_kinematics(&model, &mut d, &p);
        for i in 0..6 {
            assert!(bk.lengths[i].contains(d.lengths[i]));
            assert!(bk.lengths[i].width() < 1e-12 * d.lengths[i]);
        }
    }
}
