//! Immutable H4 parameters (chapter §3.1-3.2, Eq. 12), validated on construction.

use crate::error::{check_finite, Error, Result};
use nalgebra::Vector3;

/// Raw H4 parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct H4Params {
    /// Rail origins `P_i` (base frame).
    pub rail_origins: [[f64; 3]; 4],
    /// Rail directions `z_i` (normalised on construction).
    pub rail_dirs: [[f64; 3]; 4],
    /// Rod (parallelogram) lengths `M_i`.
    pub rod_lengths: [f64; 4],
    /// Nacelle half-length `h` (distance B → C_k).
    pub h: f64,
    /// Nacelle lateral offset `d` (C_k → B_i).
    pub d: f64,
    /// Sign pattern E1 (each ±1), Eq. (12).
    pub e1: [f64; 4],
    /// Sign pattern E2 (each ±1), Eq. (12).
    pub e2: [f64; 4],
    /// Revolute axis v of the nacelle (Eq. 12 is written for v = +z, the only value
    /// supported).
    pub axis: [f64; 3],
    /// Rod-pair directions `u_i = B_i1 B_i2` (§3.2.2; normalised on construction);
    /// `None` = the chapter's rule [`default_u`] (`u_i ∥ v × (B_i − P_i)` at x = y = θ = 0).
    pub u: Option<[[f64; 3]; 4]>,
}

/// A validated H4 robot.
#[derive(Debug, Clone, PartialEq)]
pub struct H4Model {
    pub rail_origins: [Vector3<f64>; 4],
    pub rail_dirs: [Vector3<f64>; 4],
    pub rod_lengths: [f64; 4],
    pub h: f64,
    pub d: f64,
    pub e1: [f64; 4],
    pub e2: [f64; 4],
    pub axis: Vector3<f64>,
    /// Unit rod-pair directions `u_i` (constant in the world frame: the lateral bars
    /// only translate).
    pub u: [Vector3<f64>; 4],
}

/// The chapter's rule for the rod-pair directions (§3.2.2): `u_i = unit(v × (B_i − P_i))`
/// with `B_i` the Eq. (12) ball joints at x = y = θ = 0 (z does not matter), i.e. the
/// short side of each parallelogram horizontal and perpendicular to the plan view of its
/// rod. It reproduces the printed u = (−1,1,0), (1,1,0), (1,0,0), (0,−1,0) up to length.
/// A ball joint straight below its rail origin (plan view zero) falls back to +y.
pub fn default_u(rail_origins: &[Vector3<f64>; 4], h: f64, d: f64, e1: &[f64; 4], e2: &[f64; 4]) -> [Vector3<f64>; 4] {
    let mut out = [Vector3::y(); 4];
    for i in 0..4 {
        let b = Vector3::new(h * e1[i], d * e2[i], 0.0);
        let w = Vector3::z().cross(&(b - rail_origins[i]));
        let n = w.norm();
        if n > 1e-12 * (1.0 + rail_origins[i].norm()) {
            out[i] = w / n;
        }
    }
    out
}

/// The chapter's E-sign pattern: E11 = E12 = −1, E13 = E14 = 1.
pub const E1_CHAPTER: [f64; 4] = [-1.0, -1.0, 1.0, 1.0];
/// The chapter's E-sign pattern: E21 = E24 = −1, E22 = E23 = 1.
pub const E2_CHAPTER: [f64; 4] = [-1.0, 1.0, 1.0, -1.0];

impl H4Model {
    /// Validate and build; failures are [`Error::Model`] naming the field.
    pub fn new(p: H4Params) -> Result<Self> {
        let fin = |field: &str, v: &[f64]| {
            check_finite(field, v).map_err(|_| Error::model(field, "contains NaN or infinity"))
        };
        fin("rail_origins", p.rail_origins.as_flattened())?;
        fin("rail_dirs", p.rail_dirs.as_flattened())?;
        fin("rod_lengths", &p.rod_lengths)?;
        fin("h", &[p.h])?;
        fin("d", &[p.d])?;
        fin("e1", &p.e1)?;
        fin("e2", &p.e2)?;
        fin("axis", &p.axis)?;
        if let Some(i) = p.rod_lengths.iter().position(|&m| m <= 0.0) {
            return Err(Error::model("rod_lengths", format!("chain {}: must be > 0, got {}", i + 1, p.rod_lengths[i])));
        }
        if p.h <= 0.0 {
            return Err(Error::model("h", format!("must be > 0, got {}", p.h)));
        }
        if p.d < 0.0 {
            return Err(Error::model("d", format!("must be >= 0, got {}", p.d)));
        }
        for (name, e) in [("e1", &p.e1), ("e2", &p.e2)] {
            if let Some(i) = e.iter().position(|&s| s != 1.0 && s != -1.0) {
                return Err(Error::model(name, format!("chain {}: must be +1 or -1, got {}", i + 1, e[i])));
            }
        }
        let mut dirs = [Vector3::zeros(); 4];
        for i in 0..4 {
            let z = Vector3::new(p.rail_dirs[i][0], p.rail_dirs[i][1], p.rail_dirs[i][2]);
            let n = z.norm();
            if n < 1e-12 {
                return Err(Error::model("rail_dirs", format!("chain {}: zero direction", i + 1)));
            }
            // already-unit input is kept bit-exact (robot-file round trips)
            dirs[i] = if (n - 1.0).abs() > 4.0 * f64::EPSILON { z / n } else { z };
        }
        let v = Vector3::new(p.axis[0], p.axis[1], p.axis[2]);
        let vn = v.norm();
        if vn < 1e-12 || (v / vn - Vector3::z()).norm() > 1e-12 {
            return Err(Error::model(
                "axis",
                format!("only v = +z is supported (Eq. 12 is written for it), got {:?}", p.axis),
            ));
        }
        let origins = p.rail_origins.map(|o| Vector3::new(o[0], o[1], o[2]));
        let u = match p.u {
            None => default_u(&origins, p.h, p.d, &p.e1, &p.e2),
            Some(raw) => {
                fin("u", raw.as_flattened())?;
                let mut u = [Vector3::zeros(); 4];
                for i in 0..4 {
                    let w = Vector3::new(raw[i][0], raw[i][1], raw[i][2]);
                    let n = w.norm();
                    if n < 1e-12 {
                        return Err(Error::model("u", format!("chain {}: zero rod-pair direction", i + 1)));
                    }
                    // already-unit input is kept bit-exact (robot-file round trips)
                    u[i] = if (n - 1.0).abs() > 4.0 * f64::EPSILON { w / n } else { w };
                }
                u
            }
        };
        for i in 0..4 {
            for j in (i + 1)..4 {
                if (origins[i] - origins[j]).norm() < 1e-12 && (dirs[i] - dirs[j]).norm() < 1e-12 {
                    return Err(Error::model(
                        "rail_origins",
                        format!("chains {} and {} share the same rail", i + 1, j + 1),
                    ));
                }
            }
        }
        Ok(H4Model {
            rail_origins: origins,
            rail_dirs: dirs,
            rod_lengths: p.rod_lengths,
            h: p.h,
            d: p.d,
            e1: p.e1,
            e2: p.e2,
            axis: Vector3::z(),
            u,
        })
    }

    /// The chapter's example design (§3.2.2): h = d = 6, Qz = 42, M1 = M2 = √3·Qz,
    /// M3 = M4 = √2·Qz, rails along +z at (a_i, b_i) = (−48, −48), (−48, 48), (6, 48),
    /// (48, −6). The origin pose (0, 0, −42, 0) gives q = 0 with branch +1. Lengths are in
    /// the chapter's unit (mm) as printed.
    pub fn chapter_example() -> Self {
        let qz = 42.0f64;
        let s3 = 3f64.sqrt() * qz;
        let s2 = 2f64.sqrt() * qz;
        let z = Vector3::z();
        let origins = [
            Vector3::new(-48.0, -48.0, 0.0),
            Vector3::new(-48.0, 48.0, 0.0),
            Vector3::new(6.0, 48.0, 0.0),
            Vector3::new(48.0, -6.0, 0.0),
        ];
        H4Model {
            rail_origins: origins,
            rail_dirs: [z, z, z, z],
            rod_lengths: [s3, s3, s2, s2],
            h: 6.0,
            d: 6.0,
            e1: E1_CHAPTER,
            e2: E2_CHAPTER,
            axis: z,
            u: default_u(&origins, 6.0, 6.0, &E1_CHAPTER, &E2_CHAPTER),
        }
    }

    /// Raw parameters of this model (round trip through [`H4Model::new`]).
    pub fn params(&self) -> H4Params {
        H4Params {
            rail_origins: self.rail_origins.map(|v| [v.x, v.y, v.z]),
            rail_dirs: self.rail_dirs.map(|v| [v.x, v.y, v.z]),
            rod_lengths: self.rod_lengths,
            h: self.h,
            d: self.d,
            e1: self.e1,
            e2: self.e2,
            axis: [self.axis.x, self.axis.y, self.axis.z],
            u: Some(self.u.map(|v| [v.x, v.y, v.z])),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preset_round_trips_through_validation() {
        let m = H4Model::chapter_example();
        assert_eq!(H4Model::new(m.params()).unwrap(), m);
        let mut p = m.params();
        p.u = None;
        assert_eq!(H4Model::new(p).unwrap(), m);
    }

    #[test]
    fn default_u_reproduces_printed_u_332() {
        // §3.2.2 prints u = (−1,1,0), (1,1,0), (1,0,0), (0,−1,0) (unnormalised)
        let m = H4Model::chapter_example();
        let printed = [[-1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]];
        for i in 0..4 {
            let p = Vector3::new(printed[i][0], printed[i][1], printed[i][2]).normalize();
            assert!((m.u[i] - p).norm() < 1e-12, "{i}: {:?}", m.u[i]);
        }
    }

    #[test]
    fn validation_names_the_field() {
        let base = H4Model::chapter_example().params();
        let mut p = base.clone();
        p.rod_lengths[2] = 0.0;
        assert!(matches!(H4Model::new(p), Err(Error::Model { field, .. }) if field == "rod_lengths"));
        let mut p = base.clone();
        p.e1[0] = 0.5;
        assert!(matches!(H4Model::new(p), Err(Error::Model { field, .. }) if field == "e1"));
        let mut p = base.clone();
        p.axis = [1.0, 0.0, 0.0];
        assert!(matches!(H4Model::new(p), Err(Error::Model { field, .. }) if field == "axis"));
        let mut p = base.clone();
        p.rail_dirs[1] = [0.0; 3];
        assert!(matches!(H4Model::new(p), Err(Error::Model { field, .. }) if field == "rail_dirs"));
        let mut p = base.clone();
        p.u = Some([[0.0; 3], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]);
        assert!(matches!(H4Model::new(p), Err(Error::Model { field, .. }) if field == "u"));
        let mut p = base;
        p.h = f64::INFINITY;
        assert!(matches!(H4Model::new(p), Err(Error::Model { field, .. }) if field == "h"));
    }
}
