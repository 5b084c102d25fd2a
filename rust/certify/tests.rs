use super::*;
use crate::testutil::proptest_config;
use proptest::prelude::*;

const HOME: [f64; 6] = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0];

/// The 8-cable IPAnema 2 of the CASPR model files (frame 8 × 6 × 4 m, 10 kg platform,
/// tensions in [0, 200] N).
fn ipanema() -> CableModel {
    CableModel::new(crate::cable::CableParams {
        base: vec![[-4.0, 3.0, 5.0], [4.0, 3.0, 5.0], [4.0, -3.0, 5.0], [-4.0, -3.0, 5.0], [-4.0, 3.0, 1.0], [4.0, 3.0, 1.0], [4.0, -3.0, 1.0], [-4.0, -3.0, 1.0]],
        platform: vec![[-0.65, 0.125, 0.25], [0.65, 0.125, 0.25], [0.65, -0.125, 0.25], [-0.65, -0.125, 0.25], [-0.75, 0.1, 0.75], [0.75, 0.1, 0.75], [0.75, -0.1, 0.75], [-0.75, -0.1, 0.75]],
        mass: 10.0,
        com: [0.0, 0.0, 0.5],
        cable_mass: vec![0.0; 8],
        ea: None,
        f_min: vec![0.0; 8],
        f_max: vec![200.0; 8],
        g: 9.80665,
    })
    .expect("valid model")
}

fn force_only(model: &CableModel, wrenches: Vec<[f64; 6]>) -> CableProps {
    CableProps { nonsingular: false, lengths: None, force: Some(ForceSpec { f_min: model.f_min.clone(), f_max: model.f_max.clone(), wrenches }) }
}

/// Float bounded least squares (BVLS) at a pose: (feasible, verdict).
fn float_feasible(model: &CableModel, p: &[f64; 6], w: Option<&[f64; 6]>) -> crate::forces::Feasibility {
    let mut d = CableData::new(model);
    let f = float_at(model, &mut d, p);
    let wv = wrench_at(model, w, &f.rb_com);
    let jac: Vec<f64> = f.jac.iter().flatten().copied().collect();
    crate::forces::force_feasibility(&jac, model.n_cables(), &wv, &model.f_min, &model.f_max, Default::default(), &mut Default::default())
}

#[test]
fn redundant_small_box_proved_and_holds_inside() {
    let model = ipanema();
    let c = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0];
    let (lo, hi) = around(c, [0.01, 0.01, 0.01, 0.005, 0.005, 0.005]);
    let o = eval_cable_box(&model, &force_only(&model, vec![]), &lo, &hi, [false, false, true]);
    assert_eq!(o.codes[FORCE], PROVED, "{o:?}");
    for k in 0..64u32 {
        let p: [f64; 6] = std::array::from_fn(|d| if k >> d & 1 == 1 { hi[d] } else { lo[d] });
        assert!(float_feasible(&model, &p, None).feasible);
    }
}

#[test]
fn redundant_upward_wrench_violated_with_witness() {
    // 2 kN upwards: the upper cables cannot push, the lower ones (≤ 200 N each) cannot pull enough
    let model = ipanema();
    let c = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0];
    let (lo, hi) = around(c, [0.05, 0.05, 0.05, 0.02, 0.02, 0.02]);
    let up = [0.0, 0.0, 2000.0, 0.0, 0.0, 0.0];
    let o = eval_cable_box(&model, &force_only(&model, vec![up]), &lo, &hi, [false, false, true]);
    assert_eq!(o.codes[FORCE], VIOLATED);
    let w = o.witness[FORCE];
    assert!((0..6).all(|k| lo[k] <= w[k] && w[k] <= hi[k]));
    let r = float_feasible(&model, &w, Some(&up));
    assert!(!r.feasible && r.residual > 1e3 * r.residual_tol);
    // a wrench list: feasible with the weight alone, violated once the upward one is added
    let weight = [0.0, 0.0, -98.0665, 0.0, 0.0, 0.0];
    let (lo, hi) = around(c, [0.01, 0.01, 0.01, 0.005, 0.005, 0.005]);
    assert_eq!(eval_cable_box(&model, &force_only(&model, vec![weight]), &lo, &hi, [false, false, true]).codes[FORCE], PROVED);
    assert_eq!(eval_cable_box(&model, &force_only(&model, vec![weight, up]), &lo, &hi, [false, false, true]).codes[FORCE], VIOLATED);
}

proptest! {
    #![proptest_config(proptest_config(32))]

    /// Soundness for m > 6: proved boxes are feasible (BVLS) at random interior points,
    /// witnesses infeasible and inside the box.
    #[test]
    fn redundant_proved_boxes_hold_at_random_points(
        c in prop::array::uniform6(-1.0f64..1.0),
        w in prop::array::uniform6(0.05f64..1.0),
        t in prop::collection::vec(prop::array::uniform6(0.0f64..=1.0), 6),
    ) {
        let model = ipanema();
        let centre = [2.5 * c[0], 2.0 * c[1], 2.5 + 1.5 * c[2], 0.3 * c[3], 0.3 * c[4], 0.3 * c[5]];
        let half = [0.02 * w[0], 0.02 * w[1], 0.02 * w[2], 0.01 * w[3], 0.01 * w[4], 0.01 * w[5]];
        let (lo, hi) = around(centre, half);
        let o = eval_cable_box(&model, &force_only(&model, vec![]), &lo, &hi, [false, false, true]);
        if o.codes[FORCE] == PROVED {
            for tt in &t {
                let p: [f64; 6] = std::array::from_fn(|k| lo[k] + tt[k] * (hi[k] - lo[k]));
                prop_assert!(float_feasible(&model, &p, None).feasible);
            }
        }
        if o.codes[FORCE] == VIOLATED {
            let p = o.witness[FORCE];
            prop_assert!((0..6).all(|k| lo[k] <= p[k] && p[k] <= hi[k]));
            prop_assert!(!float_feasible(&model, &p, None).feasible);
        }
    }
}

fn around(c: [f64; 6], h: [f64; 6]) -> ([f64; 6], [f64; 6]) {
    (std::array::from_fn(|k| c[k] - h[k]), std::array::from_fn(|k| c[k] + h[k]))
}

fn all_props(model: &CableModel) -> CableProps {
    CableProps {
        nonsingular: true,
        lengths: Some((100.0, 400.0)),
        force: Some(ForceSpec { f_min: vec![0.0; 6], f_max: model.f_max.clone(), wrenches: vec![] }),
    }
}

fn float_det(model: &CableModel, p: &[f64; 6]) -> f64 {
    let mut d = CableData::new(model);
    det6(&float_at(model, &mut d, p).jac)
}

#[test]
fn home_box_proved() {
    let model = CableModel::fast_2001();
    let (lo, hi) = around(HOME, [0.5, 0.5, 0.5, 0.01, 0.01, 0.01]);
    let o = eval_cable_box(&model, &all_props(&model), &lo, &hi, [true; 3]);
    assert_eq!(o.codes, [PROVED, PROVED, PROVED], "{o:?}");
}

#[test]
fn straddling_singularity_violated_with_witness() {
    // det J changes sign between α = 1.57 and 1.58 at the home position (found by a
    // sign scan of det J₂ in floats; rotation about the vertical by ≈ 90°)
    let model = CableModel::fast_2001();
    let lo = [-0.01, -0.01, -150.01, 1.55, -0.001, -0.001];
    let hi = [0.01, 0.01, -149.99, 1.60, 0.001, 0.001];
    let o = eval_cable_box(&model, &all_props(&model), &lo, &hi, [true, false, false]);
    assert_eq!(o.codes[NONSINGULAR], VIOLATED);
    let w = o.witness[NONSINGULAR];
    assert!((0..6).all(|k| lo[k] <= w[k] && w[k] <= hi[k]));
    // the witness sits on the sign change: det at the witness is tiny against det at the
    // box centre, and a tiny step along α flips its sign
    let d0 = float_det(&model, &HOME);
    let dw = float_det(&model, &w);
    assert!(dw.abs() < 1e-9 * d0.abs(), "{dw} vs {d0}");
}

#[test]
fn upward_wrench_violated() {
    let model = CableModel::fast_2001();
    let (lo, hi) = around(HOME, [0.5, 0.5, 0.5, 0.01, 0.01, 0.01]);
    let props = CableProps {
        nonsingular: false,
        lengths: None,
        force: Some(ForceSpec { f_min: vec![0.0; 6], f_max: vec![f64::INFINITY; 6], wrenches: vec![[0.0, 0.0, 1.0e5, 0.0, 0.0, 0.0]] }),
    };
    let o = eval_cable_box(&model, &props, &lo, &hi, [false, false, true]);
    assert_eq!(o.codes[FORCE], VIOLATED);
    // independent check of the witness: the float solution has a negative tension
    let mut d = CableData::new(&model);
    let f = float_at(&model, &mut d, &o.witness[FORCE]);
    let t = tensions_at(&f, &[0.0, 0.0, 1.0e5, 0.0, 0.0, 0.0]).unwrap();
    assert!(t.iter().any(|&v| v < 0.0));
}

#[test]
fn lengths_bounds_violated_and_proved() {
    let model = CableModel::fast_2001();
    let (lo, hi) = around(HOME, [1.0, 1.0, 1.0, 0.01, 0.01, 0.01]);
    // home cable length ≈ sqrt(247² + 150²) ≈ 289 m
    let p = |a: f64, b: f64| CableProps { nonsingular: false, lengths: Some((a, b)), force: None };
    assert_eq!(eval_cable_box(&model, &p(280.0, 300.0), &lo, &hi, [false, true, false]).codes[LENGTHS], PROVED);
    let o = eval_cable_box(&model, &p(290.0, 300.0), &lo, &hi, [false, true, false]);
    assert_eq!(o.codes[LENGTHS], VIOLATED);
}

#[test]
fn skipped_and_bad_boxes() {
    let model = CableModel::fast_2001();
    let (lo, hi) = around(HOME, [0.5; 6]);
    let o = eval_cable_box(&model, &all_props(&model), &lo, &hi, [false; 3]);
    assert_eq!(o.codes, [SKIPPED; 3]);
    let mut bad = hi;
    bad[0] = f64::NAN;
    let o = eval_cable_box(&model, &all_props(&model), &lo, &bad, [true; 3]);
    assert_eq!(o.codes, [UNDECIDED; 3]);
}

#[test]
fn parallel_equals_serial() {
    let model = CableModel::fast_2001();
    let mut lo = Vec::new();
    let mut hi = Vec::new();
    for k in 0..40 {
        let c = [0.0, 0.0, -150.0, 0.04 * k as f64, 0.0, 0.0];
        let (l, h) = around(c, [0.2, 0.2, 0.2, 0.02, 0.02, 0.02]);
        lo.extend_from_slice(&l);
        hi.extend_from_slice(&h);
    }
    let todo = vec![1u8; 3 * 40];
    let a = eval_cable_boxes(&model, &all_props(&model), &lo, &hi, &todo, true);
    let b = eval_cable_boxes(&model, &all_props(&model), &lo, &hi, &todo, false);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.codes, y.codes);
        assert_eq!(format!("{:?}", x.witness), format!("{:?}", y.witness));
    }
}

proptest! {
    #![proptest_config(proptest_config(48))]

    /// Soundness: no float sample of a proved box violates the property (random boxes
    /// around random poses of the FAST workspace, random interior points).
    #[test]
    fn proved_boxes_hold_at_random_points(
        c in prop::array::uniform6(-1.0f64..1.0),
        w in prop::array::uniform6(0.01f64..1.0),
        t in prop::collection::vec(prop::array::uniform6(0.0f64..=1.0), 8),
    ) {
        let model = CableModel::fast_2001();
        let centre = [30.0 * c[0], 30.0 * c[1], -150.0 + 30.0 * c[2], 1.6 * c[3], 0.8 * c[4], 0.8 * c[5]];
        let half = [1.0 * w[0], 1.0 * w[1], 1.0 * w[2], 0.02 * w[3], 0.02 * w[4], 0.02 * w[5]];
        let (lo, hi) = around(centre, half);
        let props = CableProps { nonsingular: true, lengths: Some((250.0, 320.0)), force: Some(ForceSpec { f_min: vec![0.0; 6], f_max: vec![1.0e5; 6], wrenches: vec![] }) };
        let o = eval_cable_box(&model, &props, &lo, &hi, [true; 3]);
        let mut d0 = f64::NAN;
        for tt in &t {
            let p: [f64; 6] = std::array::from_fn(|k| lo[k] + tt[k] * (hi[k] - lo[k]));
            let mut data = CableData::new(&model);
            let f = float_at(&model, &mut data, &p);
            let d = det6(&f.jac);
            if o.codes[NONSINGULAR] == PROVED {
                prop_assert!(d != 0.0);
                if d0.is_nan() { d0 = d; }
                prop_assert_eq!(d.signum(), d0.signum());
            }
            if o.codes[LENGTHS] == PROVED {
                prop_assert!(f.lengths.iter().all(|&l| (250.0..=320.0).contains(&l)));
            }
            if o.codes[FORCE] == PROVED {
                let wv = wrench_at(&model, None, &f.rb_com);
                let ten = tensions_at(&f, &wv).unwrap();
                prop_assert!(ten.iter().all(|&v| (-1e-6..=1.0e5 + 1e-6).contains(&v)), "{ten:?}");
            }
        }
        // every violated witness lies in the box and violates in floats
        if o.codes[LENGTHS] == VIOLATED {
            let p = o.witness[LENGTHS];
            prop_assert!((0..6).all(|k| lo[k] <= p[k] && p[k] <= hi[k]));
            let mut data = CableData::new(&model);
            let f = float_at(&model, &mut data, &p);
            prop_assert!(f.lengths.iter().any(|&l| !(250.0..=320.0).contains(&l)));
        }
    }
}
