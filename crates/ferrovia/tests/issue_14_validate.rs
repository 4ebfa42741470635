//! Issue 14, point 5: `ferrovia::load_model` gives every check of
//! `ferrovia validate`, and `System::new` keeps its refusals, typed, for
//! models built by hand.

use std::path::{Path, PathBuf};

use ferrovia::{EomError, System, builder_refusal, load_model, model::ElementDef};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every shipped model passes the stricter `load_model` and the builder.
#[test]
fn issue_14_shipped_models_pass_every_check() {
    for name in ["two-axle-wagon.yaml", "freight-train.yaml"] {
        let path = root().join("models").join(name);
        let (model, _) = ferrovia::validate(&path, &[])
            .map_err(|r| r.render())
            .expect("valid");
        System::new(&model).expect("the builder takes it");
    }
}

/// Two rigid contacts on one support, made by hand past the compiler: the
/// builder still refuses it with its typed error, and `builder_refusal`
/// locates that error at the contact it names.
#[test]
fn issue_14_builder_safety_net_is_typed_and_locatable() {
    let path = root().join("models/two-axle-wagon.yaml");
    let loaded = ferrovia::model::load_file(&path).expect("loads");
    let (mut model, _, paths) = ferrovia::model::compile_with_paths(&loaded, &[])
        .map_err(|r| r.render())
        .expect("compiles");
    let contacts: Vec<usize> = (0..model.elements.len())
        .filter(|&i| matches!(model.elements[i].def, ElementDef::RigidContact(_)))
        .collect();
    let support = match &model.elements[contacts[0]].def {
        ElementDef::RigidContact(d) => d.support,
        _ => unreachable!("filtered"),
    };
    if let ElementDef::RigidContact(d) = &mut model.elements[contacts[1]].def {
        d.support = support;
    }
    let err = System::new(&model).expect_err("shared support");
    let EomError::SharedSupport { element, other, .. } = &err else {
        panic!("expected SharedSupport, got {err}");
    };
    assert_eq!([element.as_str(), other.as_str()], ["contact1", "contact2"]);
    let d = builder_refusal(&err, &model, &paths);
    assert_eq!(d.path, paths.elements[contacts[0]]);
    assert!(loaded.map.locate(&d.path).is_some());
    assert!(d.hint.is_some());
}

/// `load_model` (not only the CLI) refuses a body no element holds.
#[test]
fn issue_14_load_model_checks_ground_connectivity() {
    let path = root().join("tests/bad-models/system/body-not-connected.yaml");
    ferrovia::model::load_model(&path, &[]).expect("the model crate alone accepts it");
    let report = load_model(&path, &[]).expect_err("refused");
    let errors: Vec<_> = report.errors().collect();
    assert_eq!(errors.len(), 1, "{}", report.render());
    assert_eq!(errors[0].path, "bodies[1]");
    assert_eq!(errors[0].loc.map(|l| l.line), Some(14));
}
