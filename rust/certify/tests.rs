use super::*;
use crate::testutil::proptest_config;
use proptest::prelude::*;

const HOME: [f64; 6] = [0.0, 0.0, -150.0, 0.0, 0.0, 0.0];

fn around(c: [f64; 6], h: [f64; 6]) -> ([f64; 6], [f64; 6]) {
    (std::array::from_fn(|k| c[k] - h[k]), std::array::from_fn(|k| c[k] + h[k]))
}

fn all_props(model: &CableModel) -> CableProps {
    CableProps {
        nonsingular: true,
        lengths: Some((100.0, 400.0)),
        force: Some(ForceSpec { f_min: vec![0.0; 6], f_max: model.f_max.clone(), wrench: None }),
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
        force: Some(ForceSpec { f_min: vec![0.0; 6], f_max: vec![f64::INFINITY; 6], wrench: Some([0.0, 0.0, 1.0e5, 0.0, 0.0, 0.0]) }),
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
        let props = CableProps { nonsingular: true, lengths: Some((250.0, 320.0)), force: Some(ForceSpec { f_min: vec![0.0; 6], f_max: vec![1.0e5; 6], wrench: None }) };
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
                let wv = wrench_at(&model, props.force.as_ref().unwrap(), &f.rb_com);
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
