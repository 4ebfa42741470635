#!/usr/bin/env python3
"""Writes models/trailer-car.yaml from ../shared/specs/trailer-car.md.

The spec names every body, coordinate and element explicitly (cal_w1L,
pad_w1La.y, hanger_w1L, ...); the format's templates prefix local names as
`INSTANCE.local`, which cannot produce those names, so the file is written out
in full by this script. Run `python3 models/trailer_car.py` and commit
both files. Parameters keep the spec's identifiers; derived ones are
expressions; per-instance geometry (X_i, s_i, signs) is written as parameter
expressions, never as separate numbers.

Optional and per-scenario parts use the format's keys: `enabled: brakes` on
the brake bodies and elements (`--set brakes=0` leaves the first 42
coordinates: disabling a body drops the declared coordinates only its joint
uses), `taper: L_taper` on the irregularity functions and the unbraked
scenario's `parameters: { F_B: 0 }`. Pads (5 kg) and calipers (40 kg) are
point masses without rotational inertia, which the unit check of masses
accepts from 1 kg.

`python3 models/trailer_car.py --profiles` writes models/trailer-car-s1002.yaml
instead: the same car on the Manchester contact benchmark's S1002 wheel and
UIC60 rail profiles (1:40 inside the rail profile, gauge 1435 mm at 14 mm,
flange backs 1360 mm at -70 mm; the wheelset model's files in
crates/ferrovia-contact/data) through their rigid contact table. The flange
then comes from the profiles (the table's steep contact angle), so the
flange stops, the cone's parameters (lam, R_rh) and those derived from them
are left out. trailer-car.yaml is written byte-identical either way.
"""
import json
import os
import sys

PROFILES = "--profiles" in sys.argv[1:]
unknown_args = [a for a in sys.argv[1:] if a != "--profiles"]
if unknown_args:
    sys.exit(f"usage: {sys.argv[0]} [--profiles]; unknown: {' '.join(unknown_args)}")

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                   "trailer-car-s1002.yaml" if PROFILES else "trailer-car.yaml")
# The benchmark profiles, relative to the model file (as wheelset-s1002.yaml).
WHEEL_PRW = "../crates/ferrovia-contact/data/MBench_S1002_v3.prw"
RAIL_PRR = "../crates/ferrovia-contact/data/MBench_UIC60_v3.prr"
# Parameters of the cone and the flange stops only (dropped with --profiles).
CONE_ONLY = {"lam", "R_rh", "k_fl", "g_fl", "N0", "delta0"}

PARAMS = [
    ("# Running", None),
    ("V", "300/3.6", "m/s, the exact quotient [S]"),
    ("g", "9.81", "m/s^2"),
    ("brakes", "1", "1: calipers, pads, hangers, clamps, pad contacts; 0: the 42-coordinate car"),
    ("# Wheel, cone and rail", None),
    ("R0", "0.46", "m, nominal rolling radius"),
    ("lam", "0.10", "equivalent conicity"),
    ("b0", "0.7465", "m, lateral half distance of the contact points"),
    ("E", "2.06e11", "Pa"),
    ("nu", "0.25", ""),
    ("mu_wr", "0.30", "wheel-rail friction (SHE saturation)"),
    ("R_rh", "0.30", "m, transverse rail head radius"),
    ("k_fl", "1.5e7", "N/m, flange stop"),
    ("g_fl", "9e-3", "m, (1435 - 1353 - 2*32)/2 mm"),
    ("# Masses and inertias", None),
    ("m_c", "43862.5", "kg, carbody"),
    ("I_cx", "1.094e5", "kg m^2"),
    ("I_cy", "1.654e6", ""),
    ("I_cz", "1.561e6", ""),
    ("m_b", "2400", "kg, bogie frame"),
    ("I_bx", "1944", ""),
    ("I_by", "1314", ""),
    ("I_bz", "2400", ""),
    ("m_w", "1850", "kg, wheelset"),
    ("I_wx", "967", ""),
    ("I_wy", "123", "spin inertia"),
    ("I_wz", "967", ""),
    ("m_cal", "40", "kg, caliper with its pads"),
    ("m_pad", "5", "kg, pad with lever (lateral)"),
    ("# Geometry", None),
    ("l_b", "8.75", "m, half bogie distance"),
    ("l_w", "1.25", "m, half wheelbase"),
    ("d_p", "1.00", "m, primary springs lateral"),
    ("d_s", "1.23", "m, secondary springs lateral"),
    ("d_yd", "1.35", "m, yaw dampers lateral"),
    ("H2", "0.54", "m, carbody CoG above the secondary"),
    ("H3", "0.29", "m, secondary above the bogie CoG"),
    ("H4", "0.08", "m, bogie CoG above the axle"),
    ("# Primary suspension", None),
    ("k_px", "14.68e6", "N/m"),
    ("k_py", "6.47e6", ""),
    ("k_pz", "1.176e6", ""),
    ("c_pz1", "13e3", "N s/m, below v_pz0"),
    ("c_pz2", "6.5e3", "N s/m, above"),
    ("v_pz0", "0.01", "m/s"),
    ("# Secondary suspension", None),
    ("k_sx", "0.16e6", "N/m"),
    ("k_sy", "0.16e6", ""),
    ("k_sz", "0.19e6", ""),
    ("c_sz", "40e3", "N s/m"),
    ("c_sy1", "58.8e3", "N s/m"),
    ("c_sy2", "6.10e3", ""),
    ("v_sy0", "0.15", "m/s"),
    ("c_yd1", "2.4525e6", "N s/m, yaw damper"),
    ("c_yd2", "4.995e4", ""),
    ("v_yd0", "0.004", "m/s"),
    ("k_tr", "1.0e7", "N/m, traction rod"),
    ("k_hold", "1.0e7", "N/m, keeps V"),
    ("c_hold", "1.0e6", "N s/m"),
    ("# Disc brakes", None),
    ("F_B", "13e3", "N, clamp force after the ramp [S]"),
    ("t_ramp", "0.2", "s"),
    ("i_lev", "1", "lever ratio"),
    ("mu_k", "0.37", "[S]"),
    ("mu_s", "0.37", ""),
    ("alpha_s", "0", "s/m, Stribeck decay"),
    ("v_eps", "1e-3", "m/s, sliding-direction regularisation"),
    ("k_y", "5.0e7", "N/m, pad-disc contact"),
    ("c_y", "3.0e3", "N s/m"),
    ("k_h", "2.0e7", "N/m, caliper hanger"),
    ("c_h", "3.0e3", "N s/m"),
    ("k_ret", "1.0e4", "N/m, pad return spring"),
    ("c_ret", "300", "N s/m"),
    ("g0", "5e-3", "m, pad clearance"),
    ("b_d", "0.40", "m, disc lateral position"),
    ("e_d", "0.04", "m, half disc thickness"),
    ("r_f", "0.25", "m, friction radius"),
    ("a_1", "50e-6", "m, disc thickness variation harmonics"),
    ("a_2", "20e-6", ""),
    ("a_3", "10e-6", ""),
    ("a_6", "10e-6", ""),
    ("# Track irregularity (German low interference; scenarios replace the harmonic defaults)", None),
    ("A_v", "4.032e-7", "rad m"),
    ("A_a", "2.119e-7", ""),
    ("Om_c", "0.8246", "rad/m"),
    ("Om_r", "0.0206", ""),
    ("Om_s", "0.4380", ""),
    ("b_c", "0.75", "m, half distance for cross level"),
    ("irr_scale", "1", "scales all three irregularities"),
    ("L_taper", "20", "m, cosine run-in"),
    ("harm_zv", "0", "m"),
    ("harm_ya", "0", "m"),
    ("harm_cl", "0", "rad"),
    ("harm_wl", "25", "m"),
    ("# Derived (expressions, never separate numbers)", None),
    ("Omega0", "V/R0", "rad/s, nominal spin"),
    ("h_b", "R0 + H4", ""),
    ("h_s", "h_b + H3", ""),
    ("h_c", "h_s + H2", ""),
    ("X_b1", "l_b", "bogie positions"),
    ("X_b2", "-l_b", ""),
    ("X_1", "l_b + l_w", "wheelset positions"),
    ("X_2", "l_b - l_w", ""),
    ("X_3", "-l_b + l_w", ""),
    ("X_4", "-l_b - l_w", ""),
    ("P0", "g*(m_c + 2*m_b + 4*m_w + 8*brakes*m_cal)/8", "N, static wheel load"),
    ("N0", "P0/cos(lam)", "N"),
    ("G", "3.86e-8*R0^(-0.115)", "m/N^(2/3), worn tread"),
    ("delta0", "G*N0^(2/3)", "m"),
    ("F0_s", "m_c*g/4", "N, secondary preload"),
    ("F0_p", "(m_c/2 + m_b + 4*brakes*m_cal)*g/4", "N, primary preload"),
]

if PROFILES:
    PARAMS = [p for p in PARAMS if p[0] not in CONE_ONLY]
    PARAMS = [("# Wheel and rail profiles" if p[0] == "# Wheel, cone and rail" else p[0],) + p[1:]
              for p in PARAMS]

SIDES = [("L", "", 1), ("R", "-", -1)]  # name, sign prefix in expressions, sign
PADS = [("a", 1), ("b", -1)]


def s_of(i):
    return -1 if i % 2 == 1 else 1


def k_of(i):
    return (i + 1) // 2


def sg(sign, expr):
    """expr with a sign, as a YAML string."""
    return expr if sign > 0 else f"-{expr}"


def q(x):
    return f'"{x}"'


lines = []
w = lines.append


def vec(a):
    return "[" + ", ".join(q(x) if isinstance(x, str) else str(x) for x in a) + "]"


w("# yaml-language-server: $schema=../schemas/model.schema.json")
w("#")
if PROFILES:
    w("# GENERATED by models/trailer_car.py --profiles from ../shared/specs/trailer-car.md;")
else:
    w("# GENERATED by models/trailer_car.py from ../shared/specs/trailer-car.md;")
w("# edit the script, not this file.")
w("#")
w("# 3D high-speed trailer car with disc brakes on rigid track (seed 001):")
w("# carbody cb, bogies b1 b2, wheelsets w1..w4 (six small displacements each),")
w("# sixteen calipers cal_w{i}{d} (x y z) and thirty-two pads pad_w{i}{d}{p} (y):")
w("# 82 coordinates; --set brakes=0 drops the brake parts (42 coordinates).")
w("# Track frame x forward, y left, z up, moving at V. SI units.")
if PROFILES:
    w("#")
    w("# Wheel-rail geometry from real profiles (issue 16): the Manchester contact")
    w("# benchmark's S1002 wheel on UIC60 rails, 1:40 inside the rail profile, gauge")
    w("# 1435 mm at 14 mm, flange backs 1360 mm apart at -70 mm, r0 = R0 at the")
    w("# wheel profile's origin; one rigid contact table over +-12 mm shared by the")
    w("# eight contacts. No flange stops: the flange contact is the table's (its")
    w("# steep contact angle past y = 6.25 mm). One contact point per wheel: the")
    w("# table's touching point (docs/trailer-car-s1002.md).")
w("version: 1")
if PROFILES:
    w("name: trailer-car-s1002")
    w("description: >")
    w("  High-speed trailer car (seed 001, ../shared/specs/trailer-car.md) on the")
    w("  Manchester benchmark's S1002 wheel and UIC60 rail profiles: carbody, two")
    w("  bogies, four wheelsets on Hertz-Kalker contact from the profiles' rigid")
    w("  contact table (contact angle, rolling radius, contact point, Hertz ellipse)")
    w("  with SHE saturation, the flange from the profiles, gyroscopic wheelset")
    w("  torques, sixteen disc brakes with rigid calipers and lateral pads; German")
    w("  low-interference irregularity.")
else:
    w("name: trailer-car")
    w("description: >")
    w("  High-speed trailer car (seed 001, ../shared/specs/trailer-car.md): carbody,")
    w("  two bogies, four wheelsets on Hertz-Kalker cone contact with SHE saturation,")
    w("  flange stops, gyroscopic wheelset torques, sixteen disc brakes with rigid")
    w("  calipers and lateral pads; German low-interference irregularity.")
w("")
w("parameters:")
for p in PARAMS:
    if p[1] is None:
        w(f"  {p[0]}")
        continue
    name, val, note = p
    v = val if all(c in "0123456789.e-" for c in val) and val.count("-") <= 1 and not val.startswith("-") else q(val)
    w(f"  {name}: {v}" + (f"    # {note}" if note else ""))
w("")

# Coordinates in the spec's order: joints create the 6-dof ones (spatial) and
# the pads' (prismatic); the calipers' are declared by their map joints.
coords = []
for b in ["cb", "b1", "b2", "w1", "w2", "w3", "w4"]:
    coords += [f"{b}.{c}" for c in ["x", "y", "z", "rx", "ry", "rz"]]
for i in range(1, 5):
    for d, _, _ in SIDES:
        coords += [f"cal_w{i}{d}.x", f"cal_w{i}{d}.y", f"cal_w{i}{d}.z"]
        coords += [f"pad_w{i}{d}a.y", f"pad_w{i}{d}b.y"]
assert len(coords) == 82, len(coords)
w("# The spec's order (82): cb, b1, b2, w1..w4, then per wheelset and disc the")
w("# caliper's x, y, z and the pads' y; brakes = 0 leaves the first 42.")
w("coordinates:")
for c in coords:
    w(f"  - {c}")
w("")

w("functions:")
w("  # Model defaults: harmonics faded in over L_taper (zero for s < 0); scenarios replace them.")
w("  z_v: { kind: harmonic, amplitude: irr_scale*harm_zv, wavelength: harm_wl, taper: L_taper }")
w("  y_a: { kind: harmonic, amplitude: irr_scale*harm_ya, wavelength: harm_wl, phase: -pi/2, taper: L_taper }   # a sine")
w("  theta_c: { kind: harmonic, amplitude: irr_scale*harm_cl, wavelength: harm_wl, taper: L_taper }")
w("  mu_pad: { kind: stribeck, mu_s: mu_s, mu_k: mu_k, alpha: alpha_s }")
w("")

w("bodies:")


def body(name, mass, inertia, cg, joint, enabled=False):
    w(f"  - name: {name}")
    if enabled:
        w("    enabled: brakes")
    w(f"    mass: {mass}")
    if inertia:
        w(f"    inertia: {{ ixx: {inertia[0]}, iyy: {inertia[1]}, izz: {inertia[2]} }}")
    w(f"    cg: {vec(cg)}")
    w(f"    joint: {joint}")


body("cb", "m_c", ("I_cx", "I_cy", "I_cz"), [0, 0, "h_c"], "{ kind: spatial }")
for k in (1, 2):
    body(f"b{k}", "m_b", ("I_bx", "I_by", "I_bz"), [f"X_b{k}", 0, "h_b"], "{ kind: spatial }")
for i in range(1, 5):
    body(f"w{i}", "m_w", ("I_wx", "I_wy", "I_wz"), [f"X_{i}", 0, "R0"], "{ kind: spatial }")
for i in range(1, 5):
    s = s_of(i)
    for d, pre, ds in SIDES:
        cal = f"cal_w{i}{d}"
        xc = f"X_{i} {'+' if s > 0 else '-'} r_f"
        body(cal, "m_cal", None, [xc, sg(ds, "b_d"), "R0"],
             f"{{ kind: map, x: {cal}.x, y: {cal}.y, z: {cal}.z }}", enabled=True)
        for p, sp in PADS:
            pad = f"pad_w{i}{d}{p}"
            yp = f"{pre}b_d {'+' if sp > 0 else '-'} e_d"
            body(pad, "m_pad", None, [xc, yp, "R0"],
                 f"{{ kind: prismatic, axis: [0, 1, 0], coordinate: {pad}.y }}", enabled=True)
w("")

w("elements:")


def el(name, kind, fields, enabled=False):
    w(f"  - name: {name}")
    w(f"    kind: {kind}")
    if enabled:
        w("    enabled: brakes")
    for k, v in fields:
        w(f"    {k}: {v}")


def pt(b, at):
    return f"{{ body: {b}, at: {vec(at)} }}"


el("hold", "spring_damper", [("first", "cb"), ("second", "ground"),
   ("stiffness", "[k_hold, 0, 0]"), ("damping", "[c_hold, 0, 0]")])
for k in (1, 2):
    for sd, pre, ss in SIDES:
        a = pt("cb", [f"X_b{k}", sg(ss, "d_s"), "-H2"])
        b = pt(f"b{k}", [0, sg(ss, "d_s"), "H3"])
        el(f"sec_spring_b{k}{sd}", "spring_damper", [("first", a), ("second", b),
           ("stiffness", "[k_sx, k_sy, k_sz]"), ("preload", "[0, 0, F0_s]")])
        el(f"sec_vdamper_b{k}{sd}", "spring_damper", [("first", a), ("second", b),
           ("damping", "[0, 0, c_sz]")])
        # "y" quoted: YAML 1.1 readers (and the schema check's) take a bare y for true.
        el(f"sec_ldamper_b{k}{sd}", "bilinear_damper", [("first", a), ("second", b),
           ("axis", '"y"'), ("c1", "c_sy1"), ("c2", "c_sy2"), ("v0", "v_sy0")])
    for sd, pre, ss in SIDES:
        a = pt("cb", [f"X_b{k}", sg(ss, "d_yd"), "-H2"])
        b = pt(f"b{k}", [0, sg(ss, "d_yd"), "H3"])
        el(f"yaw_damper_b{k}{sd}", "bilinear_damper", [("first", a), ("second", b),
           ("axis", "x"), ("c1", "c_yd1"), ("c2", "c_yd2"), ("v0", "v_yd0")])
    el(f"traction_rod_b{k}", "spring_damper", [
        ("first", pt("cb", [f"X_b{k}", 0, "h_b - h_c"])), ("second", pt(f"b{k}", [0, 0, 0])),
        ("stiffness", "[k_tr, 0, 0]")])
for i in range(1, 5):
    k = k_of(i)
    for sd, pre, ss in SIDES:
        a = pt(f"b{k}", [f"X_{i} - X_b{k}", sg(ss, "d_p"), "-H4"])
        b = pt(f"w{i}", [0, sg(ss, "d_p"), 0])
        el(f"prim_spring_w{i}{sd}", "spring_damper", [("first", a), ("second", b),
           ("stiffness", "[k_px, k_py, k_pz]"), ("preload", "[0, 0, F0_p]")])
        el(f"prim_vdamper_w{i}{sd}", "bilinear_damper", [("first", a), ("second", b),
           ("axis", "z"), ("c1", "c_pz1"), ("c2", "c_pz2"), ("v0", "v_pz0")])
for i in range(1, 5):
    rail = (f"{{ speed: V, offset: X_1 - X_{i}, vertical: z_v, alignment: y_a, "
            f"cross_level: theta_c, half_gauge: b_c }}")
    for sd, pre, ss in SIDES:
        side = "left" if ss > 0 else "right"
        geometry = ("{ kind: profiles, wheel: " + WHEEL_PRW + ", rail: " + RAIL_PRR + " }"
                    if PROFILES else "{ kind: cone, conicity: lam, rail_head_radius: R_rh }")
        el(f"contact_w{i}{sd}", "wheel_rail", [
            ("wheelset", f"w{i}"), ("side", side), ("b0", "b0"), ("r0", "R0"),
            ("rail", rail),
            ("geometry", geometry),
            ("g", "G"), ("static_load", "P0"), ("young", "E"), ("poisson", "nu"),
            ("friction", "mu_wr")])
        if PROFILES:
            continue
        el(f"flange_w{i}{sd}", "flange", [
            ("wheelset", f"w{i}"), ("side", side), ("b0", "b0"), ("r0", "R0"),
            ("rail", rail), ("stiffness", "k_fl"), ("clearance", "g_fl")])
for i in range(1, 5):
    el(f"gyro_w{i}", "gyro", [("body", f"w{i}"), ("spin_inertia", "I_wy"), ("spin_rate", "Omega0")])
for i in range(1, 5):
    k, s = k_of(i), s_of(i)
    rf = "r_f" if s > 0 else "-r_f"
    for jd, (d, pre, ds) in enumerate(SIDES):
        cal = f"cal_w{i}{d}"
        el(f"hanger_w{i}{d}", "spring_damper", [
            ("first", cal),
            ("second", pt(f"b{k}", [f"X_{i} - X_b{k} {'+' if s > 0 else '-'} r_f", sg(ds, "b_d"), "-H4"])),
            ("stiffness", "[k_h, k_h, k_h]"), ("damping", "[c_h, c_h, c_h]"),
            ("preload", "[0, 0, m_cal*g]")], enabled=True)
        j = 2 * (i - 1) + jd
        for p, sp in PADS:
            pad = f"pad_w{i}{d}{p}"
            el(f"clamp_w{i}{d}{p}", "clamp", [
                ("first", pad), ("second", cal), ("axis", '"y"'),
                ("stiffness", "k_ret"), ("damping", "c_ret"),
                ("free_length", sg(sp, "g0")), ("gain", sg(-sp, "i_lev")),
                ("force", q("F_B*min(1, t/t_ramp)"))], enabled=True)
        for p, sp in PADS:
            pad = f"pad_w{i}{d}{p}"
            yp = f"{pre}b_d {'+' if sp > 0 else '-'} e_d"
            el(pad, "disc_pad", [
                ("wheelset", f"w{i}"), ("pad", pad), ("caliper", cal),
                ("point", vec([rf, yp, 0])), ("sigma", sp),
                ("stiffness", "k_y"), ("damping", "c_y"), ("spin_rate", "Omega0"),
                ("thickness", "[[1, a_1], [2, a_2], [3, a_3], [6, a_6]]"),
                ("phase", q(f"2*pi*{j}/8")), ("friction", "mu_pad"), ("v_eps", "v_eps")],
               enabled=True)

# Scenarios of the spec: 5 s from S0, German low interference in three
# channels, statistics over 1 s <= t <= 5 s.
w("")
w("scenarios:")
for name, fb, default in [("unbraked", "0", True), ("braked", "F_B", False)]:
    w(f"  {name}:")
    if default:
        w("    default: true")
    w("    description: >")
    w(f"      300 km/h on German low-interference irregularity (vertical, alignment,")
    w(f"      cross level; seeds 1, 2, 3), {'no brake force' if fb == '0' else 'clamp force ramped to F_B over t_ramp'}, 5 s from S0.")
    w("    functions:")
    for fn, comp, seed in [("z_v", "vertical", 1), ("y_a", "alignment", 2), ("theta_c", "cross_level", 3)]:
        w(f"      {fn}:")
        w("        kind: unevenness")
        w(f"        spectrum: {{ family: german, level: low, component: {comp}, half_gauge: b_c }}")
        w("        wavelengths: [1, 80]")
        w("        bands: 2048")
        w(f"        seed: {seed}")
        w("        scale: irr_scale")
        w("        taper: L_taper               # zero for s < 0, (1 - cos(pi s/L))/2 up to L")
        w("        from: -(X_1 - X_4) - 1")
        w("        to: V*5 + 10")
    if fb == "0":
        w("    parameters: { F_B: 0 }           # no clamp force")
    w("    initial:")
    if PROFILES:
        # The centred contact of the table rolls on r(0) != R0 (and a second
        # point may share the load): the wheelsets' spin settles to it from
        # S0 within milliseconds, a symmetric transient.
        w("      equilibrium: false             # S0: vertical equilibrium by construction; the spin settles")
    else:
        w("      equilibrium: false             # S0 is the equilibrium by construction (derived preloads)")
    w("      q: { \"pad_w*a.y\": g0, \"pad_w*b.y\": -g0 }")
    w("    integrator: { kind: rk4, dt: 5.0e-5 }")
    w("    t_end: 5")
    w("    output_every: 5.0e-4")
    w("    statistics:")
    w("      window: [1, 5]")
    w("      channels: [\"b1.z''\", b1.ry, \"w1.z''\", \"w1.rx''\", \"w1.ry''\", \"hanger_w*.fz\",")
    w("                 \"pad_w1La.F_f\", \"pad_w2La.F_f\", \"prim_*_w1L.*\", \"prim_*_w2L.*\",")
    w("                 \"contact_w*.Q\", \"contact_w*.Y\", \"contact_w*.Y_Q\", \"contact_w*.dQ_Q0\",")
    if PROFILES:
        w("                 \"contact_w*.N\"]")
    else:
        w("                 \"flange_w*.force\"]")
    # Assessment (EN 14363): the track-shift force of each wheelset, the sum
    # of the rail's lateral forces on its two wheels (creep and normal, plus
    # the flange stops), as a 2 m sliding mean (2/V s); and the spec's summed
    # quantities (primary spring + damper, the wheel's vertical acceleration
    # at the primary spring).
    w("      sums:")
    for i in range(1, 5):
        w(f"        - {{ name: track_shift_w{i}, sliding_mean: 2/V,")
        if PROFILES:
            w(f"            channels: [contact_w{i}L.Y, contact_w{i}R.Y] }}")
        else:
            w(f"            channels: [contact_w{i}L.Y, contact_w{i}R.Y, flange_w{i}L.force, flange_w{i}R.force] }}")
    for i in (1, 2):
        w(f"        - {{ name: prim_z_w{i}L, channels: [prim_spring_w{i}L.fz, prim_vdamper_w{i}L.force] }}")
    w("        - { name: \"w1.z''+d_p*w1.rx''\", channels: [\"w1.z''\", \"w1.rx''\"], gains: [1, d_p] }")
    w("      spectra:")
    w("        channels: [pad_w1La.F_f, hanger_w1L.fz]")
    w("        lines: [\"Omega0/(2*pi)\", \"2*Omega0/(2*pi)\", \"3*Omega0/(2*pi)\", \"6*Omega0/(2*pi)\"]")
    w("        tolerance: 0.5")
    w("      plots: [b1.ry, \"contact_w*.Q\", \"contact_w*.Y\", \"hanger_w*.fz\", \"pad_w1*.F_f\"]")

with open(OUT, "w") as f:
    f.write("\n".join(lines) + "\n")
print(f"{OUT}: {len(coords)} coordinates")


# Reference states S0 and S1 of the spec as `ferrovia assemble --state` files
# (models/states/trailer-car-S0.json, -S1.json; S1 also needs
# --set harm_zv=2e-5 --set harm_ya=1e-4 --set harm_cl=2e-5, harm_wl = 25 m is
# the default).
def state(t, q, qd):
    unknown = [c for c in list(q) + list(qd) if c not in coords]
    assert not unknown, unknown
    return {
        "t": t,
        "q": [q.get(c, 0) for c in coords],
        "qd": [qd.get(c, 0) for c in coords],
    }


G0 = 5e-3
S0_q = {}
for i in range(1, 5):
    for d, _, _ in SIDES:
        S0_q[f"pad_w{i}{d}a.y"] = G0
        S0_q[f"pad_w{i}{d}b.y"] = -G0
S1_q = {}
for i in range(1, 5):
    for d, _, _ in SIDES:
        more = 0.01 if i == 2 else 0
        S1_q[f"pad_w{i}{d}a.y"] = -2.6e-4 + more
        S1_q[f"pad_w{i}{d}b.y"] = 2.6e-4 + more
S1_q.update({
    "cal_w2L.y": 0.01, "cal_w2R.y": 0.01,
    "cb.z": -2e-3, "cb.rx": 1e-3,
    "b1.z": -1e-3, "b1.ry": -2e-3,
    "w1.y": 2e-4, "w1.rx": 3e-5, "w1.rz": -1e-3,
    "w2.y": 0.01, "w2.rx": 1.3396e-3,
    "w4.z": 1e-4,
    "cal_w1L.z": 3e-4,
})
S1_qd = {
    "cb.x": 0.01, "cb.y": 0.2,
    "b1.rz": 0.02,
    "b2.y": 0.1, "b2.z": 0.005, "b2.rz": 0.005,
    "w1.y": 0.05, "w1.ry": -0.2,
    "w2.x": 0.02, "w2.z": -0.02, "w2.rx": 0.02, "w2.rz": 0.01,
    "w3.ry": -3,
    "cal_w1L.z": 0.01,
    "pad_w4Ra.y": 6,
}
states = os.path.join(os.path.dirname(OUT), "states")
for name, st in [("S0", state(0, S0_q, {})), ("S1", state(1, S1_q, S1_qd))]:
    path = os.path.join(states, f"trailer-car-{name}.json")
    with open(path, "w") as f:
        json.dump(st, f, indent=2)
        f.write("\n")
    print(f"{path}")
