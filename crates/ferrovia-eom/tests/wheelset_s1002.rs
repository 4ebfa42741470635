//! `models/wheelset-s1002.yaml`: a wheelset on the S1002/UIC60 contact
//! table through the whole chain (YAML, compile, build, evaluate), checked
//! against the statics it must reproduce, and a wheelset that leaves the
//! table stopped with an error that names the element; the table lookup
//! on the hot path allocates nothing.

use std::path::Path;

use ferrovia_alloc_count::{Counting, allocations};
use ferrovia_eom::{EomError, System};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn system() -> System {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/wheelset-s1002.yaml");
    let loaded = ferrovia_model::load_file(&path)
        .map_err(|r| r.render())
        .expect("model loads");
    let (model, _) = ferrovia_model::compile(&loaded, &[])
        .map_err(|r| r.render())
        .expect("model compiles");
    System::new(&model).expect("system")
}

fn index(sys: &System, name: &str) -> usize {
    sys.coordinates()
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no coordinate {name}"))
}

#[test]
fn centred_at_rest_the_wheels_carry_the_axle_load_symmetrically() {
    let sys = system();
    let (q, qd) = (vec![0.0; sys.n()], vec![0.0; sys.n()]);
    let mut ws = sys.workspace();
    sys.accelerations(&mut ws, 0.0, &q, &qd)
        .expect("accelerations");
    // Q0 = (m_w g + P)/2 of the model; delta0 is built from it.
    let q0 = (1500.0 * 9.81 + 100.0e3) / 2.0;
    let f = |e: &str, k: &str| sys.force(&ws, e, k).expect(k);
    for side in ["left", "right"] {
        let e = format!("contact_{side}");
        assert!(
            (f(&e, "Q") - q0).abs() < 1e-6 * q0,
            "{side}: Q {}",
            f(&e, "Q")
        );
        // N along the tread's normal: N cos(gamma0) = Q with the S1002
        // tread angle of a few hundredths of a radian.
        let cos = q0 / f(&e, "N");
        assert!(cos < 1.0 && cos > 0.995, "{side}: cos gamma0 = {cos}");
    }
    // Mirror images: equal loads, opposite lateral forces.
    assert!((f("contact_left", "N") - f("contact_right", "N")).abs() < 1e-6 * q0);
    assert!((f("contact_left", "Y") + f("contact_right", "Y")).abs() < 1e-6 * q0);
    // Vertically in equilibrium: the wheels' Q carry weight and load.
    let z = index(&sys, "w.z");
    assert!(ws.f[z].abs() < 1e-6 * q0, "F_z = {}", ws.f[z]);
    // A table is numeric: the model is interpreted, not traced.
    assert!(sys.trace().is_err());
}

#[test]
fn a_wheelset_outside_the_table_is_an_error_that_names_the_element() {
    let sys = system();
    let mut q = vec![0.0; sys.n()];
    q[index(&sys, "w.y")] = 0.0125; // the table covers +-12 mm
    let qd = vec![0.0; sys.n()];
    let mut ws = sys.workspace();
    let e = sys
        .accelerations(&mut ws, 0.0, &q, &qd)
        .expect_err("outside the table");
    let msg = e.to_string();
    assert!(matches!(e, EomError::Element { .. }), "{msg}");
    assert!(
        msg.contains("contact_left") && msg.contains("12.500 mm"),
        "{msg}"
    );
    assert!(msg.contains("y_max"), "{msg}");
}

#[test]
fn the_table_lookup_allocates_nothing_per_evaluation() {
    let sys = system();
    let mut q = vec![0.0; sys.n()];
    let mut qd = vec![0.0; sys.n()];
    let y = index(&sys, "w.y");
    let mut ws = sys.workspace();
    sys.accelerations(&mut ws, 0.0, &q, &qd).expect("warm-up");
    let n = allocations(|| {
        for k in 0..50 {
            q[y] = 1e-4 * k as f64 - 2.5e-3; // across the table's cells
            qd[y] = 0.01;
            sys.accelerations(&mut ws, 1e-3 * k as f64, &q, &qd)
                .expect("accelerations");
        }
    });
    assert_eq!(n, 0, "allocations in 50 evaluations");
}
