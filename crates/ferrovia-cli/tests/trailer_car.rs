//! The trailer car's reference states S0 and S1 (shared/specs/trailer-car.md)
//! through `ferrovia assemble --state models/states/trailer-car-S*.json
//! --format json`, as a user runs them.
//!
//! Each state is checked against independent numbers before its snapshot is
//! taken: the values the spec prints (to its printed digits), and every
//! contact, flange, gyro and pad output of the mpmath reference written from
//! the spec alone (`crates/ferrovia-elements/reference/trailer_car.py`, its
//! output `trailer_car.txt`; 1e-9 relative), plus w2.rz'' summed by hand in
//! `reference/s1_reference.py`. The snapshots (M as its diagonal, F, q'' and
//! every element output, 10 significant digits, round-off written as 0)
//! then guard everything else.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

const MODEL: &str = "models/trailer-car.yaml";
/// S1's harmonic track (harm_wl = 25 m is the model default).
const S1_TRACK: [&str; 6] = [
    "--set",
    "harm_zv=2e-5",
    "--set",
    "harm_ya=1e-4",
    "--set",
    "harm_cl=2e-5",
];
const DIGITS: usize = 10;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `ferrovia assemble MODEL ARGS --format json`, parsed.
fn assemble(args: &[&str]) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_ferrovia"))
        .args(["assemble", MODEL, "--format", "json"])
        .args(args)
        .current_dir(root())
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "assemble failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

struct State {
    coordinates: Vec<String>,
    m: Vec<Vec<f64>>,
    f: Vec<f64>,
    qdd: Vec<f64>,
    /// element -> quantity -> value, in the model's order.
    forces: Vec<(String, Vec<(String, f64)>)>,
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn state(args: &[&str]) -> State {
    let j = assemble(args);
    let forces = j["forces"]
        .as_object()
        .expect("forces")
        .iter()
        .map(|(e, q)| {
            let q = q
                .as_object()
                .expect("quantities")
                .iter()
                .map(|(k, v)| (k.clone(), v.as_f64().expect("a number")))
                .collect();
            (e.clone(), q)
        })
        .collect();
    State {
        coordinates: j["coordinates"]
            .as_array()
            .expect("coordinates")
            .iter()
            .map(|c| c.as_str().expect("a name").to_string())
            .collect(),
        m: j["M"]
            .as_array()
            .expect("rows")
            .iter()
            .map(floats)
            .collect(),
        f: floats(&j["F"]),
        qdd: floats(&j["qdd"]),
        forces,
    }
}

impl State {
    fn out(&self, element: &str, quantity: &str) -> f64 {
        let (_, q) = self
            .forces
            .iter()
            .find(|(e, _)| e == element)
            .unwrap_or_else(|| panic!("no element `{element}`"));
        q.iter()
            .find(|(k, _)| k == quantity)
            .map(|(_, v)| *v)
            .unwrap_or_else(|| panic!("no output `{element}.{quantity}`"))
    }

    fn qdd_of(&self, coordinate: &str) -> f64 {
        let i = self
            .coordinates
            .iter()
            .position(|c| c == coordinate)
            .expect("a coordinate");
        self.qdd[i]
    }
}

/// `value` agrees with the spec's printed `digits`: within half a unit of
/// its last printed digit.
fn printed(what: &str, value: f64, digits: &str) {
    let spec: f64 = digits.parse().expect("a number");
    let decimals = digits
        .split('.')
        .nth(1)
        .map_or(0, |d| d.split(['e', 'E']).next().map_or(0, str::len));
    let exponent = digits
        .split(['e', 'E'])
        .nth(1)
        .map_or(0, |e| e.parse::<i32>().expect("an exponent"));
    let half_unit = 0.5 * 10f64.powi(exponent - decimals as i32);
    assert!(
        (value - spec).abs() <= half_unit * (1.0 + 1e-9),
        "{what} = {value}, the spec prints {digits}"
    );
}

/// The spec's masses in the order of the coordinates: m, m, m, I_x, I_y,
/// I_z for cb, b1, b2, w1..w4; m_cal for caliper x, y, z; m_pad for a pad's y.
fn spec_mass_diagonal(coordinates: &[String]) -> Vec<f64> {
    coordinates
        .iter()
        .map(|c| {
            let (body, dof) = c.split_once('.').expect("BODY.dof");
            let (m, ix, iy, iz) = match body {
                "cb" => (43862.5, 1.094e5, 1.654e6, 1.561e6),
                "b1" | "b2" => (2400.0, 1944.0, 1314.0, 2400.0),
                "w1" | "w2" | "w3" | "w4" => (1850.0, 967.0, 123.0, 967.0),
                b if b.starts_with("cal_") => (40.0, f64::NAN, f64::NAN, f64::NAN),
                b if b.starts_with("pad_") => (5.0, f64::NAN, f64::NAN, f64::NAN),
                b => panic!("unexpected body {b}"),
            };
            match dof {
                "x" | "y" | "z" => m,
                "rx" => ix,
                "ry" => iy,
                "rz" => iz,
                d => panic!("unexpected coordinate {d}"),
            }
        })
        .collect()
}

fn check_mass_matrix(s: &State) {
    let diagonal = spec_mass_diagonal(&s.coordinates);
    for (i, row) in s.m.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            let expected = if i == j { diagonal[i] } else { 0.0 };
            assert_eq!(v, expected, "M[{}, {}]", s.coordinates[i], s.coordinates[j]);
        }
    }
}

/// The reference's outputs of one state (`S0` or `S1`) from trailer_car.txt:
/// element -> quantity -> value.
fn reference(state: &str) -> BTreeMap<String, BTreeMap<String, f64>> {
    let text =
        std::fs::read_to_string(root().join("crates/ferrovia-elements/reference/trailer_car.txt"))
            .expect("the reference output is committed");
    let mut out: BTreeMap<String, BTreeMap<String, f64>> = BTreeMap::new();
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match (state, words.as_slice()) {
            ("S1", ["S1", element, rest @ ..]) if element.starts_with("contact_") => {
                let q = out.entry(element.to_string()).or_default();
                for kv in rest {
                    let (k, v) = kv.split_once('=').expect("key=value");
                    q.insert(k.to_string(), v.parse().expect("a number"));
                }
            }
            ("S1", [element, v]) if element.starts_with("flange_") => {
                out.entry(element.to_string())
                    .or_default()
                    .insert("force".into(), v.parse().expect("a number"));
            }
            ("S1", [element, rest @ ..])
                if element.starts_with("gyro_") || element.starts_with("pad_") =>
            {
                let q = out.entry(element.to_string()).or_default();
                for kv in rest {
                    let (k, v) = kv.split_once('=').expect("key=value");
                    q.insert(k.to_string(), v.parse().expect("a number"));
                }
            }
            _ => {}
        }
    }
    out
}

/// Every reference quantity that is an output of ours agrees to 1e-9
/// relative (plus an absolute floor: 1e-6 N for forces, 1e-15 for
/// lengths and creepages); returns how many were compared.
fn check_reference(s: &State, state: &str) -> usize {
    let mut n = 0;
    for (element, quantities) in reference(state) {
        for (k, r) in quantities {
            let Some((_, ours)) = s
                .forces
                .iter()
                .find(|(e, _)| *e == element)
                .and_then(|(_, q)| q.iter().find(|(qk, _)| *qk == k))
            else {
                continue; // reference intermediates (x, u, rd) are not outputs
            };
            let floor = if k == "r" || k == "delta" || k.starts_with("xi_") {
                1e-15
            } else {
                1e-6
            };
            assert!(
                (ours - r).abs() <= 1e-9 * r.abs() + floor,
                "{element}.{k} = {ours}, reference {r}"
            );
            n += 1;
        }
    }
    n
}

fn num(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{v:.prec$e}", prec = DIGITS - 1)
    }
}

fn chop(v: f64, floor: f64) -> f64 {
    if v.abs() < floor { 0.0 } else { v }
}

/// M (its diagonal, after the check that it is diagonal), F, q'' and every
/// output as YAML: F below 1e-12 of the car's weight, q'' below 1e-12 g and
/// outputs below 1e-9 are round-off and written as 0.
fn snapshot_yaml(s: &State, label: &str) -> String {
    // The car's weight on the rails, 8 P0 = g (m_c + 2 m_b + 4 m_w + 8 m_cal), N.
    let weight = 8.0 * 69139.040625;
    let named = |values: &[f64], floor: f64| {
        let items: Vec<String> = s
            .coordinates
            .iter()
            .zip(values)
            .map(|(c, &v)| format!("  {c}: {}", num(chop(v, floor))))
            .collect();
        items.join("\n")
    };
    let diagonal: Vec<f64> = (0..s.m.len()).map(|i| s.m[i][i]).collect();
    let mut y = format!("state: {label}\ndigits: {DIGITS} significant\n");
    y.push_str(&format!("M_diagonal:\n{}\n", named(&diagonal, 0.0)));
    y.push_str(&format!("F:\n{}\n", named(&s.f, 1e-12 * weight)));
    y.push_str(&format!("qdd:\n{}\n", named(&s.qdd, 1e-12 * 9.81)));
    y.push_str("forces:\n");
    for (element, quantities) in &s.forces {
        let items: Vec<String> = quantities
            .iter()
            .map(|(k, v)| format!("{k}: {}", num(chop(*v, 1e-9))))
            .collect();
        y.push_str(&format!("  {element}: {{{}}}\n", items.join(", ")));
    }
    y
}

fn snapshot(name: &str, s: &State, label: &str, checked: &str) {
    let description = format!(
        "trailer car, reference state {label} of shared/specs/trailer-car.md via `ferrovia assemble --state`: \
         M (diagonal), F, q'' and every element output, {DIGITS} significant digits; {checked}"
    );
    insta::with_settings!({ description => description, omit_expression => true }, {
        insta::assert_snapshot!(name, snapshot_yaml(s, label));
    });
}

#[test]
fn s0_static_equilibrium_on_even_track() {
    let s = state(&["--state", "models/states/trailer-car-S0.json"]);
    assert_eq!(s.coordinates.len(), 82);
    check_mass_matrix(&s);
    // q'' = 0 and F = 0: S0 is the equilibrium by construction (derived preloads).
    for (c, a) in s.coordinates.iter().zip(&s.qdd) {
        assert!(a.abs() <= 1e-10 * 9.81, "{c}'' = {a}");
    }
    for (c, f) in s.coordinates.iter().zip(&s.f) {
        assert!(f.abs() <= 1e-10 * 8.0 * 69139.04, "F[{c}] = {f}");
    }
    // N = N0, Q = P0, T_y = +-5263.48 N (outward), M_z = +-16.015 N m,
    // Y = -+1673.57 N: the spec's digits and the mpmath reference's.
    let (n0, p0, ty, mz, yy) = (
        69486.18210626389,
        69139.040625,
        5263.476803216222,
        16.01521060331512,
        -1673.5661661957968,
    );
    for i in 1..=4 {
        for (side, sign) in [("L", 1.0), ("R", -1.0)] {
            let e = format!("contact_w{i}{side}");
            let close = |what: &str, v: f64, r: f64| {
                assert!(
                    (v - r).abs() <= 1e-9 * r.abs(),
                    "{e}.{what} = {v}, reference {r}"
                );
            };
            close("N", s.out(&e, "N"), n0);
            close("Q", s.out(&e, "Q"), p0);
            close("T_y", s.out(&e, "T_y"), sign * ty);
            close("M_z", s.out(&e, "M_z"), sign * mz);
            close("Y", s.out(&e, "Y"), sign * yy);
            printed(&format!("{e}.Q"), s.out(&e, "Q"), "69139.04");
            printed(&format!("{e}.N"), s.out(&e, "N"), "69486.18");
            printed(&format!("{e}.T_y"), sign * s.out(&e, "T_y"), "5263.48");
            printed(&format!("{e}.M_z"), sign * s.out(&e, "M_z"), "16.015");
            printed(&format!("{e}.Y"), -sign * s.out(&e, "Y"), "1673.57");
        }
    }
    snapshot(
        "S0",
        &s,
        "S0",
        "checked: q'' = 0 to 1e-10 g, N = N0, Q = P0, T_y, M_z, Y against the spec and the mpmath reference (1e-9)",
    );
}

#[test]
fn s0_without_brakes() {
    let s = state(&["--set", "brakes=0"]);
    assert_eq!(s.coordinates.len(), 42);
    check_mass_matrix(&s);
    for (c, a) in s.coordinates.iter().zip(&s.qdd) {
        assert!(a.abs() <= 1e-10 * 9.81, "{c}'' = {a}");
    }
    for i in 1..=4 {
        for side in ["L", "R"] {
            let q = s.out(&format!("contact_w{i}{side}"), "Q");
            assert!((q - 68746.640625).abs() <= 1e-9 * q, "Q = {q}");
            printed("Q", q, "68746.64");
        }
    }
}

#[test]
fn s1_every_branch() {
    let mut args = vec!["--state", "models/states/trailer-car-S1.json"];
    args.extend(S1_TRACK);
    let s = state(&args);
    check_mass_matrix(&s);
    // The values the spec lists, to its printed digits.
    printed("contact_w1L.N", s.out("contact_w1L", "N"), "32270.19");
    printed("flange_w2L", s.out("flange_w2L", "force"), "-13508.22");
    printed("contact_w2L.T_x", s.out("contact_w2L", "T_x"), "13800.67");
    printed("pad_w1La.f", s.out("pad_w1La", "f"), "36420.47");
    assert_eq!(s.out("pad_w4Ra", "f"), 0.0, "a pad never pulls");
    printed("pad_w4Ra.r", s.out("pad_w4Ra", "r"), "2.3711e-4");
    printed(
        "yaw_damper_b2R",
        s.out("yaw_damper_b2R", "force"),
        "-7970.63",
    );
    printed(
        "yaw_damper_b1L",
        s.out("yaw_damper_b1L", "force"),
        "-11458.35",
    );
    printed("gyro_w2.M_x", s.out("gyro_w2", "M_x"), "222.83");
    printed("gyro_w2.M_z", s.out("gyro_w2", "M_z"), "-445.65");
    printed("w2.rz''", s.qdd_of("w2.rz"), "-26.8721");
    // The hand sum of reference/s1_reference.py: -26.87214081 rad/s^2, and
    // its yaw damper forces (the bilinear law on both slopes).
    assert!((s.qdd_of("w2.rz") + 26.87214081).abs() < 1e-8);
    for (e, r) in [
        ("yaw_damper_b1L", -11458.35),
        ("yaw_damper_b1R", 10459.35),
        ("yaw_damper_b2L", -10446.8625),
        ("yaw_damper_b2R", -7970.625),
    ] {
        assert!((s.out(e, "force") - r).abs() <= 1e-9 * r.abs(), "{e}");
    }
    // The assessment outputs from the reference's Q and Y: Y_Q = Y/Q (0 on
    // lift-off), dQ_Q0 = (Q0 - Q)/Q0 with Q0 = P0 = g (m_c + 2 m_b + 4 m_w +
    // 8 m_cal)/8 (the model's static_load; unloading positive, 1 at lift-off).
    let p0 = 9.81 * (43_862.5 + 2.0 * 2400.0 + 4.0 * 1850.0 + 8.0 * 40.0) / 8.0;
    assert!((p0 - 69139.040625f64).abs() < 1e-9);
    let refs = reference("S1");
    let mut assessed = 0;
    for (element, q) in refs.iter().filter(|(e, _)| e.starts_with("contact_")) {
        let (big_q, big_y) = (q["Q"], q["Y"]);
        let y_q = if big_q > 0.0 { big_y / big_q } else { 0.0 };
        let dq = (p0 - big_q) / p0;
        let (got_yq, got_dq) = (s.out(element, "Y_Q"), s.out(element, "dQ_Q0"));
        assert!(
            (got_yq - y_q).abs() <= 1e-9 * y_q.abs() + 1e-15,
            "{element}.Y_Q = {got_yq}, {y_q}"
        );
        assert!(
            (got_dq - dq).abs() <= 1e-9 * dq.abs() + 1e-15,
            "{element}.dQ_Q0 = {got_dq}, {dq}"
        );
        assessed += 1;
    }
    assert_eq!(assessed, 8);
    // The lifted w4 wheels read Y_Q = 0, dQ_Q0 = 1.
    assert_eq!(s.out("contact_w4L", "dQ_Q0"), 1.0);
    assert_eq!(s.out("contact_w4L", "Y_Q"), 0.0);
    // Every contact, flange, gyro and pad output against the reference.
    let compared = check_reference(&s, "S1");
    assert!(compared >= 8 * 10 + 8 + 8 + 16 * 6, "compared {compared}");
    snapshot(
        "S1",
        &s,
        "S1",
        "checked: the spec's listed values to their digits, every contact, flange, gyro and pad output against the mpmath reference (1e-9), w2.rz'' against the hand sum",
    );
}
