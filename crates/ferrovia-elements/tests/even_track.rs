//! An unevenness realisation scaled by 0 is the even track: zero with its
//! derivatives everywhere (even outside the sampled range), without
//! sampling; its parameters are still checked.

use ferrovia_elements::Functions;
use ferrovia_expr::UserFunctions;
use ferrovia_model::{Function, FunctionKind, Model, SpectrumChoice, TrackComponent, Unevenness};

fn model(scale: f64, lambda_min: f64) -> Model {
    Model {
        name: "t".into(),
        source_name: "t".into(),
        parameters: Default::default(),
        gravity: [0.0, 0.0, -9.81],
        coordinates: vec![],
        functions: vec![Function {
            name: "zeta".into(),
            kind: FunctionKind::Unevenness(Unevenness {
                spectrum: SpectrumChoice::German {
                    high: true,
                    component: TrackComponent::Vertical,
                },
                lambda_min,
                lambda_max: 80.0,
                bands: 2048,
                seed: 1,
                scale,
                from: 0.0,
                to: 2000.0,
                half_gauge: 0.75,
            }),
        }],
        bodies: vec![],
        elements: vec![],
        rails: vec![],
        rail_points: vec![],
    }
}

#[test]
fn a_zero_scale_is_the_even_track() {
    let even = Functions::from_model(&model(0.0, 1.0)).expect("functions");
    let rough = Functions::from_model(&model(1.0, 1.0)).expect("functions");
    let mut max_rough = 0.0f64;
    for s in [0.0, 13.7, 512.25, 1999.0, 5000.0] {
        let mut d = [1.0; 3];
        even.call_orders(0, s, &mut d);
        assert_eq!(d, [0.0; 3], "at s = {s}");
        if s <= 2000.0 {
            max_rough = max_rough.max(rough.call(0, 0, &[s]).abs());
        }
    }
    assert!(
        max_rough > 1e-5,
        "the scaled realisation is not flat: {max_rough}"
    );
}

#[test]
fn a_zero_scale_still_checks_the_spectrum() {
    let err = Functions::from_model(&model(0.0, -1.0)).expect_err("a negative wavelength");
    assert!(err.to_string().contains("zeta"), "{err}");
}
