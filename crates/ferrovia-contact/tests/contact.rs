//! The rigid contact search against closed forms: a cone wheel on a
//! cylinder rail and a circular-arc wheel on a circular-arc rail, solved
//! here independently (line-circle and circle-circle tangency), plus the
//! symmetry of the benchmark set and the lookup against direct solves.

use std::path::Path;

use ferrovia_contact::{
    ContactError, ContactTable, Grid, Kind, Placement, Profile, SearchOptions, Wheelset,
};

const R_NOM: f64 = 0.46;

fn placement() -> Placement {
    Placement::default()
}

/// A rail head that is a circle of radius `r` (a cylinder along x), top at
/// the origin, from -40 mm to +40 mm.
fn circle_rail(r: f64) -> Profile {
    let pts = (0..=800)
        .map(|k| {
            let y = -0.04 + 0.08 * k as f64 / 800.0;
            (y, r - (r * r - y * y).sqrt())
        })
        .collect();
    Profile::from_points("circle-rail", Kind::Rail, pts, &[]).expect("rail")
}

/// A cone: radius r_nom - lam*y_p (larger towards the flange side).
fn cone_wheel(lam: f64) -> Profile {
    let pts = (0..=400)
        .map(|k| {
            let y = -0.08 + 0.15 * k as f64 / 400.0;
            (y, -lam * y)
        })
        .collect();
    Profile::from_points("cone", Kind::Wheel, pts, &[]).expect("wheel")
}

/// A convex circular arc of radius `rw` whose lowest point is the origin.
fn arc_wheel(rw: f64) -> Profile {
    let pts = (0..=600)
        .map(|k| {
            let y = -0.06 + 0.12 * k as f64 / 600.0;
            (y, (rw * rw - y * y).sqrt() - rw)
        })
        .collect();
    Profile::from_points("arc", Kind::Wheel, pts, &[]).expect("wheel")
}

/// The rail's gauge point of a circle of radius r, 14 mm below its top.
fn circle_gauge_y(r: f64) -> f64 {
    -(r * r - (r - 0.014f64).powi(2)).sqrt()
}

fn rot(phi: f64, v: (f64, f64)) -> (f64, f64) {
    let (s, c) = phi.sin_cos();
    (c * v.0 - s * v.1, s * v.0 + c * v.1)
}

/// Bisection for a root of an increasing or decreasing f on [a, b].
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    assert!(fa * f(b) < 0.0, "no bracket");
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Cone (conicity lam) on circular rails of radius rr: a tangent line to a
/// circle. Returns (z, roll, [left (Y, Z, r)], [right (Y, Z, r)]).
fn cone_closed_form(lam: f64, rr: f64, y: f64) -> (f64, f64, [f64; 3], [f64; 3]) {
    let p = placement();
    let eta0 = 0.5 * p.fb_dist - p.fb_pos;
    let yc = 0.5 * p.gauge - circle_gauge_y(rr);
    let n = (1.0 + lam * lam).sqrt();
    // For side s: line through (y, z) + R(phi)(s eta0, -r_nom), direction
    // R(phi)(1, s lam)/n; the rail centre (s yc, -rr) lies rr below it.
    let z_of = |s: f64, phi: f64| -> f64 {
        let p0 = rot(phi, (s * eta0, -R_NOM));
        let d = rot(phi, (1.0 / n, s * lam / n));
        let nn = (-d.1, d.0);
        // ((C - (y, z) - p0) . nn) = -rr  ->  z.
        let c = (s * yc - y - p0.0, -rr - p0.1);
        (c.0 * nn.0 + c.1 * nn.1 + rr) / nn.1
    };
    let phi = bisect(|phi| z_of(1.0, phi) - z_of(-1.0, phi), -0.05, 0.05);
    let z = z_of(1.0, phi);
    let point = |s: f64| -> [f64; 3] {
        let p0 = rot(phi, (s * eta0, -R_NOM));
        let d = rot(phi, (1.0 / n, s * lam / n));
        let nn = (-d.1, d.0);
        let q = (s * yc + rr * nn.0, -rr + rr * nn.1);
        let sp = (q.0 - y - p0.0) * d.0 + (q.1 - z - p0.1) * d.1;
        // Along +d the left wheel's y_p grows, the right's falls.
        let yp = s * sp / n;
        [q.0, q.1, R_NOM - lam * yp]
    };
    (z, phi, point(1.0), point(-1.0))
}

#[test]
fn cone_on_cylinder_rail_matches_the_tangent_line() {
    let (lam, rr) = (0.05, 0.05);
    let ws = Wheelset::new(
        cone_wheel(lam),
        circle_rail(rr),
        placement(),
        SearchOptions::default(),
    )
    .expect("placement");
    for y in [0.0, 1.0e-3, 3.0e-3, -4.5e-3, 8.0e-3] {
        let s = ws.solve(y, 0.0, None).expect("contact");
        let (z, phi, l, r) = cone_closed_form(lam, rr, y);
        assert!((s.z - z).abs() < 1e-10, "y {y}: z {} vs {z}", s.z);
        assert!(
            (s.roll - phi).abs() < 1e-10,
            "y {y}: roll {} vs {phi}",
            s.roll
        );
        for (w, cf) in [(&s.wheels[0], l), (&s.wheels[1], r)] {
            let p = w.primary();
            assert!(
                (p.track[1] - cf[0]).abs() < 1e-8,
                "y {y} {:?}: Y {} vs {}",
                w.side,
                p.track[1],
                cf[0]
            );
            assert!(
                (p.track[2] - cf[1]).abs() < 1e-9,
                "y {y}: Z {} vs {}",
                p.track[2],
                cf[1]
            );
            assert!(
                (p.radius - cf[2]).abs() < 1e-9,
                "y {y}: r {} vs {}",
                p.radius,
                cf[2]
            );
            // The cone's contact angle is atan(lam) in the wheelset, ± roll in the track.
            let s_sign = w.side.sign();
            assert!((p.angle_wheel - lam.atan()).abs() < 1e-9);
            assert!(
                (p.angle - (lam.atan() + s_sign * s.roll)).abs() < 1e-8,
                "{} {}",
                p.angle,
                lam.atan() + s_sign * s.roll
            );
            // A cone has no lateral curvature; the rail's is 1/rr.
            assert!(p.curv_wheel[1].abs() < 1e-6, "{}", p.curv_wheel[1]);
            assert!((p.curv_rail - 1.0 / rr).abs() < 1e-4, "{}", p.curv_rail);
            assert!(p.gap.abs() < 1e-12);
        }
        let dr = l[2] - r[2];
        assert!(
            (s.delta_r - dr).abs() < 1e-9,
            "y {y}: delta_r {} vs {dr}",
            s.delta_r
        );
    }
}

#[test]
fn arc_wheel_on_arc_rail_matches_the_circles() {
    let (rw, rr) = (0.5, 0.05);
    let ws = Wheelset::new(
        arc_wheel(rw),
        circle_rail(rr),
        placement(),
        SearchOptions::default(),
    )
    .expect("placement");
    let p = placement();
    let eta0 = 0.5 * p.fb_dist - p.fb_pos;
    let yc = 0.5 * p.gauge - circle_gauge_y(rr);
    for y in [0.0, 2.0e-3, -6.0e-3] {
        // Wheel arc centre (s eta0, -r_nom + rw) in the wheelset frame.
        let centre = |s: f64, phi: f64, z: f64| {
            let c = rot(phi, (s * eta0, -R_NOM + rw));
            (y + c.0, z + c.1)
        };
        // |W - C| = rw + rr: z for side s at roll phi (the upper root).
        let z_of = |s: f64, phi: f64| {
            let w0 = centre(s, phi, 0.0);
            let dy = w0.0 - s * yc;
            let h = ((rw + rr).powi(2) - dy * dy).sqrt();
            -rr + h - w0.1
        };
        let phi = bisect(|f| z_of(1.0, f) - z_of(-1.0, f), -0.05, 0.05);
        let z = z_of(1.0, phi);
        let s = ws.solve(y, 0.0, None).expect("contact");
        assert!((s.z - z).abs() < 1e-10, "y {y}: z {} vs {z}", s.z);
        assert!((s.roll - phi).abs() < 1e-10, "roll {} vs {phi}", s.roll);
        for (k, side) in [1.0, -1.0].into_iter().enumerate() {
            let w = centre(side, phi, z);
            let c = (side * yc, -rr);
            let d = ((w.0 - c.0), (w.1 - c.1));
            let len = d.0.hypot(d.1);
            let q = (c.0 + rr * d.0 / len, c.1 + rr * d.1 / len);
            let pt = s.wheels[k].primary();
            assert!(
                (pt.track[1] - q.0).abs() < 1e-9,
                "Y {} vs {}",
                pt.track[1],
                q.0
            );
            assert!(
                (pt.track[2] - q.1).abs() < 1e-9,
                "Z {} vs {}",
                pt.track[2],
                q.1
            );
            // Contact angle: the line of centres from the vertical, towards the centre.
            let angle = (-side * d.0).atan2(d.1);
            assert!(
                (pt.angle - angle).abs() < 1e-8,
                "angle {} vs {angle}",
                pt.angle
            );
            // Curvatures: the arcs' 1/rw, 1/rr; rolling cos(angle_wheel)/r;
            // Hertz A, B their half sums.
            assert!(
                (pt.curv_wheel[1] - 1.0 / rw).abs() < 1e-5,
                "{}",
                pt.curv_wheel[1]
            );
            assert!((pt.curv_rail - 1.0 / rr).abs() < 1e-5, "{}", pt.curv_rail);
            let kx = pt.angle_wheel.cos() / pt.radius;
            assert!((pt.curv_wheel[0] - kx).abs() < 1e-12);
            assert!((pt.rel_curv[0] - 0.5 * kx).abs() < 1e-9);
            assert!((pt.rel_curv[1] - 0.5 * (1.0 / rw + 1.0 / rr)).abs() < 1e-5);
            // On the wheel: the arc's point at the same normal.
            let wheel_angle = angle - side * phi;
            assert!(
                (pt.y_wheel - rw * wheel_angle.sin()).abs() < 1e-9,
                "yw {} vs {}",
                pt.y_wheel,
                rw * wheel_angle.sin()
            );
        }
    }
}

fn benchmark() -> Wheelset {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let wheel = Profile::load(&dir.join("MBench_S1002_v3.prw"), Kind::Wheel).expect("wheel");
    let rail = Profile::load(&dir.join("MBench_UIC60_v3.prr"), Kind::Rail).expect("rail");
    Wheelset::new(wheel, rail, placement(), SearchOptions::default()).expect("placement")
}

#[test]
fn symmetric_set_gives_odd_delta_r_and_roll() {
    let ws = benchmark();
    for y in [0.5e-3, 2.0e-3, 4.9e-3, 6.0e-3, 7.5e-3, 9.0e-3] {
        let a = ws.solve(y, 0.0, None).expect("contact");
        let b = ws.solve(-y, 0.0, None).expect("contact");
        assert!(
            (a.delta_r + b.delta_r).abs() < 1e-10,
            "y {y}: {} {}",
            a.delta_r,
            b.delta_r
        );
        assert!((a.roll + b.roll).abs() < 1e-10);
        assert!((a.z - b.z).abs() < 1e-10);
        let (l, r) = (a.wheels[0].primary(), b.wheels[1].primary());
        assert!((l.y_rail - r.y_rail).abs() < 1e-8 && (l.angle - r.angle).abs() < 1e-8);
        assert!(
            a.delta_r > 0.0,
            "coned wheels roll on a larger radius on the side they move to"
        );
    }
    let c = ws.solve(0.0, 0.0, None).expect("contact");
    assert!(c.delta_r.abs() < 1e-12 && c.roll.abs() < 1e-12);
}

#[test]
fn lookup_reproduces_the_nodes_and_the_solver_between_them() {
    let ws = benchmark();
    let grid = Grid {
        from: -10e-3,
        step: 0.1e-3,
        to: 10e-3,
    };
    let t = ContactTable::build(&ws, grid, 0.0, None).expect("table");
    for s in t.solutions.iter().step_by(7) {
        let l = t.lookup(s.y);
        assert!(
            (l.delta_r - s.delta_r).abs() < 1e-12
                || t.jumps.iter().any(|j| (j.y - s.y).abs() < 1e-9)
        );
        assert!((l.z - s.z).abs() < 1e-12 && (l.roll - s.roll).abs() < 1e-12);
        assert!((l.wheels[1].radius - s.wheels[1].primary().radius).abs() < 1e-12);
    }
    // Between nodes away from the jumps: linear interpolation error only.
    for y in [0.83e-3, 3.33e-3, -2.57e-3] {
        let s = ws.solve(y, 0.0, None).expect("contact");
        let l = t.lookup(y);
        assert!(
            (l.delta_r - s.delta_r).abs() < 2e-6,
            "y {y}: {} {}",
            l.delta_r,
            s.delta_r
        );
        assert!((l.wheels[0].angle - s.wheels[0].primary().angle).abs() < 1e-3);
    }
    // Each side of a jump takes its own limit.
    let j = &t.jumps[0];
    let eps = 2.0 * j.width + 1e-9;
    let w = if j.side == ferrovia_contact::Side::Left {
        0
    } else {
        1
    };
    let before = t.lookup(j.y - eps).wheels[w].y_rail;
    let after = t.lookup(j.y + eps).wheels[w].y_rail;
    assert!(
        (before - j.before.y_rail).abs() < 1e-6,
        "{before} {}",
        j.before.y_rail
    );
    assert!(
        (after - j.after.y_rail).abs() < 1e-6,
        "{after} {}",
        j.after.y_rail
    );
    // A jump is a real two-point contact: both points touch there.
    let s = ws.solve(j.y, 0.0, None).expect("contact");
    let pts = &s.wheels[w].points;
    assert!(
        pts.len() >= 2 && pts[1].gap < 1e-7,
        "{:?}",
        pts.iter().map(|p| p.gap).collect::<Vec<_>>()
    );
}

#[test]
fn a_wheel_that_cannot_touch_is_a_located_error() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let wheel = Profile::load(&dir.join("MBench_S1002_v3.prw"), Kind::Wheel).expect("wheel");
    let rail = Profile::load(&dir.join("MBench_UIC60_v3.prr"), Kind::Rail).expect("rail");
    let wide = Placement {
        gauge: 1.60,
        ..placement()
    };
    let ws = Wheelset::new(wheel, rail, wide, SearchOptions::default()).expect("placement");
    let e = ws
        .solve(0.0, 0.0, None)
        .expect_err("the wheels fall inside the rails");
    assert!(matches!(e, ContactError::NoContact { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("MBench_S1002_v3.prw") && msg.contains("MBench_UIC60_v3.prr"),
        "{msg}"
    );
    assert!(
        msg.contains("cannot touch") && msg.contains("hint:"),
        "{msg}"
    );
}

#[test]
fn yaw_moves_the_contact_point_along_the_track() {
    // Cone on a cylinder: the contact locus leads by x = -sin(yaw)(eta + r r'),
    // r' = dr/deta = -lam on the left wheel, to first order in the yaw.
    let (lam, rr) = (0.05, 0.05);
    let ws = Wheelset::new(
        cone_wheel(lam),
        circle_rail(rr),
        placement(),
        SearchOptions::default(),
    )
    .expect("placement");
    let yaw = 2e-3;
    let s = ws.solve(1e-3, yaw, None).expect("contact");
    let p = s.wheels[0].primary();
    let eta = p.wheelset[1];
    let x = -yaw.sin() * (eta - p.radius * lam);
    assert!((p.track[0] - x).abs() < 1e-6, "{} {x}", p.track[0]);
    let s0 = ws.solve(1e-3, 0.0, None).expect("contact");
    assert!((s.delta_r - s0.delta_r).abs() < 1e-6);
}

#[test]
fn inclining_a_circular_rail_changes_only_its_profile_coordinates() {
    // A circle turned about the profile origin is the same circle: with the
    // gauge point measured on it again, the wheelset sees the same rail.
    let (lam, rr) = (0.05, 0.05);
    let beta = (1.0f64 / 40.0).atan();
    let flat = Wheelset::new(
        cone_wheel(lam),
        circle_rail(rr),
        placement(),
        SearchOptions::default(),
    )
    .expect("placement");
    let inclined = Placement {
        inclination: beta,
        cant: 0.1,
        ..placement()
    };
    let tilted = Wheelset::new(
        cone_wheel(lam),
        circle_rail(rr),
        inclined,
        SearchOptions::default(),
    )
    .expect("placement");
    // The top moved to the gauge side by rr sin(beta) (the centre stays above it).
    assert!((tilted.y_gauge - flat.y_gauge - rr * beta.sin()).abs() < 1e-9);
    for y in [0.0, 2.0e-3, -5.0e-3] {
        let a = flat.solve(y, 0.0, None).expect("contact");
        let b = tilted.solve(y, 0.0, None).expect("contact");
        assert!((a.z - b.z).abs() < 1e-10 && (a.roll - b.roll).abs() < 1e-10);
        assert!((a.delta_r - b.delta_r).abs() < 1e-10);
        for w in 0..2 {
            let (p, q) = (a.wheels[w].primary(), b.wheels[w].primary());
            assert!((p.track[1] - q.track[1]).abs() < 1e-9 && (p.angle - q.angle).abs() < 1e-9);
            // The cant only turns the results into the level frame.
            let s = a.wheels[w].side.sign();
            assert!((q.angle_level - (q.angle + s * 0.1)).abs() < 1e-15);
        }
        assert!((b.roll_level - (b.roll + 0.1)).abs() < 1e-15);
    }
}

#[test]
fn a_prescribed_roll_lifts_one_wheel() {
    let ws = benchmark();
    let free = ws.solve(3e-3, 0.0, None).expect("contact");
    let same = ws.solve(3e-3, 0.0, Some(free.roll)).expect("contact");
    assert!((same.z - free.z).abs() < 1e-12 && (same.delta_r - free.delta_r).abs() < 1e-9);
    // More roll raises the left wheel: only the right one touches.
    let tilted = ws
        .solve(3e-3, 0.0, Some(free.roll + 1e-3))
        .expect("contact");
    let (l, r) = (
        tilted.wheels[0].primary().gap,
        tilted.wheels[1].primary().gap,
    );
    assert!(r.abs() < 1e-12 && l > 1e-4, "left gap {l}, right gap {r}");
}

#[test]
fn yaw_tables_interpolate_between_yaws() {
    let (lam, rr) = (0.05, 0.05);
    let ws = Wheelset::new(
        cone_wheel(lam),
        circle_rail(rr),
        placement(),
        SearchOptions::default(),
    )
    .expect("placement");
    let grid = Grid {
        from: -4e-3,
        step: 0.1e-3,
        to: 4e-3,
    };
    let t = ferrovia_contact::YawTables::build(&ws, grid, &[-4e-3, 0.0, 4e-3]).expect("tables");
    let at_node = t.lookup(1e-3, 4e-3);
    let direct = ws.solve(1e-3, 4e-3, None).expect("contact");
    assert!((at_node.wheels[0].offset[0] - direct.wheels[0].primary().wheelset[0]).abs() < 1e-12);
    // The lead is linear in the yaw to first order: halfway is the direct solve.
    let mid = t.lookup(1e-3, 2e-3);
    let direct = ws.solve(1e-3, 2e-3, None).expect("contact");
    let x = direct.wheels[0].primary().wheelset[0];
    assert!(x.abs() > 1e-5);
    assert!(
        (mid.wheels[0].offset[0] - x).abs() < 1e-3 * x.abs(),
        "{} {x}",
        mid.wheels[0].offset[0]
    );
}

/// The lookup's secondary point: at the nodes the solver's second point
/// (its gap, barrier and position) wherever the cells on both sides keep
/// it; a barrier never below its gap; absent (+inf) where the solver has
/// none; mirrored between the wheels; and at a jump the point that takes
/// over waits as the secondary one with a gap that closes to 0, the two
/// trading places.
#[test]
fn lookup_gives_the_secondary_point_and_its_gap() {
    let ws = benchmark();
    let grid = Grid {
        from: -8e-3,
        step: 0.1e-3,
        to: 8e-3,
    };
    let t = ContactTable::build(&ws, grid, 0.0, None).expect("table");
    let (mut present, mut absent, mut mirrored) = (0, 0, 0);
    for s in &t.solutions {
        // A node next to a jump takes the limit of its neighbour cell.
        if t.jumps.iter().any(|j| (j.y - s.y).abs() < 0.1e-3) {
            continue;
        }
        let l = t.lookup(s.y);
        match s.wheels[0].points.get(1) {
            Some(p) if l.second_gap[0].is_finite() => {
                present += 1;
                assert!((l.second_gap[0] - p.gap).abs() < 1e-12, "y {}", s.y);
                assert!((l.second_barrier[0] - p.barrier).abs() < 1e-12);
                assert!((l.second[0].y_rail - p.y_rail).abs() < 1e-12);
                assert!(p.barrier >= p.gap && p.gap >= 0.0, "{p:?}");
            }
            // Left out where a neighbour has none on the same branch.
            Some(_) => {}
            None => {
                absent += 1;
                assert_eq!(l.second_gap[0], f64::INFINITY, "y {}", s.y);
            }
        }
        // At -y the lookup reads the mirror of the cell before y: where
        // both keep the point, the same point.
        let m = t.lookup(-s.y);
        if l.second_gap[0].is_finite() && m.second_gap[1].is_finite() {
            mirrored += 1;
            assert!((m.second_gap[1] - l.second_gap[0]).abs() < 1e-9);
            assert!((m.second[1].y_rail - l.second[0].y_rail).abs() < 1e-9);
        }
    }
    assert!(
        present > 10 && absent > 10 && mirrored > 10,
        "{present} {absent} {mirrored}"
    );
    // The tread jump at 0.209 mm: before it, the point it jumps to waits
    // as the secondary one (gap -> 0); after it, the roles are swapped.
    let j = t
        .jumps
        .iter()
        .find(|j| j.side == ferrovia_contact::Side::Left && j.y > 0.0)
        .expect("a jump");
    let eps = 2.0 * j.width + 1e-9;
    let (a, b) = (t.lookup(j.y - eps), t.lookup(j.y + eps));
    assert!(a.second_gap[0] < 1e-8 && b.second_gap[0] < 1e-8);
    assert!((a.second[0].y_rail - b.wheels[0].y_rail).abs() < 1e-6);
    assert!((b.second[0].y_rail - a.wheels[0].y_rail).abs() < 1e-6);
    assert!((a.second_barrier[0] - b.second_barrier[0]).abs() < 1e-7);
}
