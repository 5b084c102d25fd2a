//! Immutable cable-robot parameters, validated on construction.

use crate::error::{check_finite, Error, Result};
use nalgebra::Vector3;

/// Standard gravity, m/s².
pub const G0: f64 = 9.80665;

/// Raw parameters (what a robot file or the Python constructor provides).
#[derive(Debug, Clone, PartialEq)]
pub struct CableParams {
    /// Base (winch / tower exit) anchors `a_i`, world frame, m.
    pub base: Vec<[f64; 3]>,
    /// Platform anchors `b_i`, platform frame, m.
    pub platform: Vec<[f64; 3]>,
    /// Platform mass, kg.
    pub mass: f64,
    /// Platform centre of mass in the platform frame, m.
    pub com: [f64; 3],
    /// Cable mass per unit length, kg/m (one per cable; 0 = massless).
    pub cable_mass: Vec<f64>,
    /// Axial stiffness EA per cable, N (`None` = inextensible).
    pub ea: Option<Vec<f64>>,
    /// Tension lower bound per cable, N.
    pub f_min: Vec<f64>,
    /// Tension upper bound per cable, N (may be +inf).
    pub f_max: Vec<f64>,
    /// Gravity, m/s².
    pub g: f64,
}

/// A validated cable robot: m ≥ 6 cables.
#[derive(Debug, Clone, PartialEq)]
pub struct CableModel {
    pub base: Vec<Vector3<f64>>,
    pub platform: Vec<Vector3<f64>>,
    pub mass: f64,
    pub com: Vector3<f64>,
    pub cable_mass: Vec<f64>,
    pub ea: Option<Vec<f64>>,
    pub f_min: Vec<f64>,
    pub f_max: Vec<f64>,
    pub g: f64,
}

fn flat(v: &[[f64; 3]]) -> Vec<f64> {
    v.iter().flat_map(|a| a.iter().copied()).collect()
}

fn check_distinct(field: &str, pts: &[[f64; 3]], scale: f64) -> Result<()> {
    let tol = 1e-12 * scale.max(1.0);
    for i in 0..pts.len() {
        for j in (i + 1)..pts.len() {
            let d = ((pts[i][0] - pts[j][0]).powi(2)
                + (pts[i][1] - pts[j][1]).powi(2)
                + (pts[i][2] - pts[j][2]).powi(2))
            .sqrt();
            if d <= tol {
                return Err(Error::model(
                    field,
                    format!("anchors {} and {} coincide (distance {d:e})", i, j),
                ));
            }
        }
    }
    Ok(())
}

impl CableModel {
    /// Validate and build. Every failure is an [`Error::Model`] naming the field.
    pub fn new(p: CableParams) -> Result<Self> {
        let m = p.base.len();
        if m < 6 {
            return Err(Error::model("base", format!("need at least 6 cables, got {m}")));
        }
        if p.platform.len() != m {
            return Err(Error::model(
                "platform",
                format!("expected {m} platform anchors (one per base anchor), got {}", p.platform.len()),
            ));
        }
        let finite = |field: &str, v: &[f64]| {
            check_finite(field, v).map_err(|_| Error::model(field, "contains NaN or infinity"))
        };
        finite("base", &flat(&p.base))?;
        finite("platform", &flat(&p.platform))?;
        finite("com", &p.com)?;
        finite("mass", &[p.mass])?;
        finite("g", &[p.g])?;
        if p.mass < 0.0 {
            return Err(Error::model("mass", format!("must be >= 0, got {}", p.mass)));
        }
        if p.g < 0.0 {
            return Err(Error::model("g", format!("must be >= 0, got {}", p.g)));
        }
        let per_cable = |field: &str, v: &[f64]| -> Result<()> {
            if v.len() != m {
                return Err(Error::model(field, format!("expected {m} values (one per cable), got {}", v.len())));
            }
            Ok(())
        };
        per_cable("cable_mass", &p.cable_mass)?;
        finite("cable_mass", &p.cable_mass)?;
        if let Some(i) = p.cable_mass.iter().position(|&w| w < 0.0) {
            return Err(Error::model("cable_mass", format!("cable {i}: must be >= 0, got {}", p.cable_mass[i])));
        }
        if let Some(ea) = &p.ea {
            per_cable("ea", ea)?;
            finite("ea", ea)?;
            if let Some(i) = ea.iter().position(|&k| k <= 0.0) {
                return Err(Error::model("ea", format!("cable {i}: must be > 0, got {}", ea[i])));
            }
        }
        per_cable("f_min", &p.f_min)?;
        per_cable("f_max", &p.f_max)?;
        finite("f_min", &p.f_min)?;
        for i in 0..m {
            if p.f_max[i].is_nan() {
                return Err(Error::model("f_max", format!("cable {i}: NaN")));
            }
            if p.f_min[i] < 0.0 {
                return Err(Error::model("f_min", format!("cable {i}: must be >= 0, got {}", p.f_min[i])));
            }
            if p.f_max[i] < p.f_min[i] {
                return Err(Error::model(
                    "f_max",
                    format!("cable {i}: f_max {} < f_min {}", p.f_max[i], p.f_min[i]),
                ));
            }
        }
        let scale = p.base.iter().flat_map(|a| a.iter()).fold(0.0f64, |s, v| s.max(v.abs()));
        check_distinct("base", &p.base, scale)?;
        // Platform anchors may coincide (several cables tied to one point, common in real
        // robots such as CASPR's FAST and WireX's IPAnema); a cable that duplicates another
        // one entirely (same base and platform anchor) is rejected by the base check above.
        Ok(CableModel {
            base: p.base.iter().map(|a| Vector3::new(a[0], a[1], a[2])).collect(),
            platform: p.platform.iter().map(|a| Vector3::new(a[0], a[1], a[2])).collect(),
            mass: p.mass,
            com: Vector3::new(p.com[0], p.com[1], p.com[2]),
            cable_mass: p.cable_mass,
            ea: p.ea,
            f_min: p.f_min,
            f_max: p.f_max,
            g: p.g,
        })
    }

    /// Number of cables.
    pub fn n_cables(&self) -> usize {
        self.base.len()
    }

    /// The FAST feed cabin of Su et al. (2001), in SI (see `CONVENTIONS.md`).
    ///
    /// The paper's Fig. 3 (anchor layout) is missing from the available text; this is the
    /// classical semi-regular 6-6 layout: towers of radius 250 m with tops at z = 0, base
    /// anchors at 0°/120°/240° ± 10°; cabin radius 3 m, anchors in the cabin plane at
    /// 60°/180°/300° ± 10°; base c−10° is cabled to cabin c−50°, base c+10° to cabin c+50°.
    /// Cable order: base angles −10°, +10°, 110°, 130°, 230°, 250°. Cabin 20 t at p; cable
    /// mass 0.0628 kg/cm = 6.28 kg/m; inextensible; tensions unbounded above.
    pub fn fast_2001() -> Self {
        let mut base = Vec::with_capacity(6);
        let mut platform = Vec::with_capacity(6);
        for c in [0.0f64, 120.0, 240.0] {
            for s in [-1.0f64, 1.0] {
                let ab = (c + 10.0 * s).to_radians();
                let pb = (c + 50.0 * s).to_radians();
                base.push([250.0 * ab.cos(), 250.0 * ab.sin(), 0.0]);
                platform.push([3.0 * pb.cos(), 3.0 * pb.sin(), 0.0]);
            }
        }
        let params = CableParams {
            base,
            platform,
            mass: 20_000.0,
            com: [0.0; 3],
            cable_mass: vec![6.28; 6],
            ea: None,
            f_min: vec![0.0; 6],
            f_max: vec![f64::INFINITY; 6],
            g: G0,
        };
        // The preset is valid by construction; fall back to an unchecked build only if
        // validation (impossibly) fails, so this function never panics.
        match CableModel::new(params.clone()) {
            Ok(m) => m,
            Err(_) => CableModel {
                base: params.base.iter().map(|a| Vector3::new(a[0], a[1], a[2])).collect(),
                platform: params.platform.iter().map(|a| Vector3::new(a[0], a[1], a[2])).collect(),
                mass: params.mass,
                com: Vector3::zeros(),
                cable_mass: params.cable_mass,
                ea: None,
                f_min: params.f_min,
                f_max: params.f_max,
                g: G0,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> CableParams {
        let m = CableModel::fast_2001();
        CableParams {
            base: m.base.iter().map(|v| [v.x, v.y, v.z]).collect(),
            platform: m.platform.iter().map(|v| [v.x, v.y, v.z]).collect(),
            mass: 1.0,
            com: [0.0; 3],
            cable_mass: vec![0.0; 6],
            ea: None,
            f_min: vec![0.0; 6],
            f_max: vec![f64::INFINITY; 6],
            g: G0,
        }
    }

    #[test]
    fn validation_names_the_field() {
        assert!(CableModel::new(params()).is_ok());
        let mut p = params();
        p.base.pop();
        p.platform.pop();
        assert!(matches!(CableModel::new(p), Err(Error::Model { field, .. }) if field == "base"));
        let mut p = params();
        p.mass = -1.0;
        assert!(matches!(CableModel::new(p), Err(Error::Model { field, .. }) if field == "mass"));
        let mut p = params();
        p.platform[2] = p.platform[1];
        assert!(CableModel::new(p).is_ok(), "shared platform anchors are allowed");
        let mut p = params();
        p.base[2] = p.base[1];
        assert!(matches!(CableModel::new(p), Err(Error::Model { field, .. }) if field == "base"));
        let mut p = params();
        p.base[0][1] = f64::NAN;
        assert!(matches!(CableModel::new(p), Err(Error::Model { field, .. }) if field == "base"));
        let mut p = params();
        p.f_max[3] = -1.0;
        assert!(matches!(CableModel::new(p), Err(Error::Model { field, .. }) if field == "f_max"));
    }

    #[test]
    fn fast_preset_layout() {
        let m = CableModel::fast_2001();
        assert_eq!(m.n_cables(), 6);
        for (a, b) in m.base.iter().zip(&m.platform) {
            assert!((a.norm() - 250.0).abs() < 1e-9);
            assert!((b.norm() - 3.0).abs() < 1e-12);
            // each base anchor is cabled to the cabin anchor 40 degrees further out
            let da = b.y.atan2(b.x) - a.y.atan2(a.x);
            let da = (da + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI;
            assert!((da.abs() - 40f64.to_radians()).abs() < 1e-9);
        }
    }
}
