//! Small rotation helpers (nalgebra fixed-size types).

use nalgebra::{Matrix3, Vector3};

/// `R = Rz(α)·Ry(β)·Rx(γ)` (Su et al. 2001, Eq. 11), in closed form.
#[inline]
pub fn rotation_zyx(alpha: f64, beta: f64, gamma: f64) -> Matrix3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let (sg, cg) = gamma.sin_cos();
    Matrix3::new(
        ca * cb,
        ca * sb * sg - sa * cg,
        ca * sb * cg + sa * sg,
        sa * cb,
        sa * sb * sg + ca * cg,
        sa * sb * cg - ca * sg,
        -sb,
        cb * sg,
        cb * cg,
    )
}

/// Vector from a 3-slice (caller guarantees the length).
#[inline]
pub fn v3(s: &[f64]) -> Vector3<f64> {
    Vector3::new(s[0], s[1], s[2])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn zyx_matches_product_of_elementary_rotations() {
        let (a, b, g) = (0.3, -0.7, 1.1);
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), a);
        let ry = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), b);
        let rx = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), g);
        let expected = (rz * ry * rx).into_inner();
        assert_relative_eq!(rotation_zyx(a, b, g), expected, epsilon = 1e-14);
    }
}
