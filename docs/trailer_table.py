#!/usr/bin/env python3
"""Regenerates the scenario table of docs/trailer-car.md from two summary.json.

    cargo run --release -p ferrovia-cli -- simulate models/trailer-car.yaml \
        --scenario unbraked --out out/trailer-unbraked
    cargo run --release -p ferrovia-cli -- simulate models/trailer-car.yaml \
        --scenario braked --out out/trailer-braked
    python3 docs/trailer_table.py out/trailer-unbraked/summary.json \
        out/trailer-braked/summary.json [docs/trailer-car.md]

The seed and reference columns are the spec's (shared/specs/trailer-car.md,
"Scenarios"); ferrovia's column is read from the summaries. The table is
replaced between the markers `<!-- table -->` and `<!-- /table -->` of the
document (printed when no document is given).
"""
import json
import sys

# Spec: m_cal = 40 kg, g = 9.81 m/s^2; H_z = m_cal*g - hanger.fz.
M_CAL_G = 40 * 9.81
# Summed channels of the scenarios' statistics (`sums:`).
ZW = "w1.z''+d_p*w1.rx''"


def load(path):
    with open(path) as f:
        st = json.load(f)["statistics"]
    chans = {c["channel"]: c for c in st["channels"]}
    spectra = {s["channel"]: s for s in st["spectra"]}
    return chans, spectra


def stat(s, channel, key, scale=1.0, offset=0.0):
    c = s[0].get(channel)
    if c is None:
        return None
    return offset + scale * c[key]


def fmt(x, digits):
    return "—" if x is None else f"{x:.{digits}f}"


def pair(u, b, digits):
    return f"{fmt(u, digits)} -> {fmt(b, digits)}"


def lines(s, channel):
    sp = s[1].get(channel)
    if sp is None:
        return "—"
    return ", ".join(f"{l['amplitude']:.1f}" for l in sp["lines"])


def table(u, b):
    rows = []

    def row(q, seed, ref, ours):
        rows.append(f"| {q} | {seed} | {ref} | {ours} |")

    g = lambda s, c, k, sc=1.0, off=0.0: stat(s, c, k, sc, off)
    row("b1.z'' max [m/s^2]", "3.39 -> 3.6", "2.98 -> 3.00",
        pair(g(u, "b1.z''", "max_abs"), g(b, "b1.z''", "max_abs"), 2))
    row("b1.ry max; rms [mrad]", "0.58 -> 11.33; 0.23 -> 10.8",
        "1.61 -> 6.45; 0.59 -> 4.95",
        pair(g(u, "b1.ry", "max_abs", 1e3), g(b, "b1.ry", "max_abs", 1e3), 2)
        + "; " + pair(g(u, "b1.ry", "rms", 1e3), g(b, "b1.ry", "rms", 1e3), 2))
    row("b1.ry mean [mrad] (sign: < 0 nose-up)", "nose-up 1-20", "—",
        pair(g(u, "b1.ry", "mean", 1e3), g(b, "b1.ry", "mean", 1e3), 2))
    row("w1.z'' + d_p*w1.rx'' max; rms [m/s^2]", "36.0 -> 37.6; 9.72 -> 10.0",
        "44.9 -> 45.9; 14.50 -> 14.48",
        pair(g(u, ZW, "max_abs"), g(b, ZW, "max_abs"), 1) + "; "
        + pair(g(u, ZW, "rms"), g(b, ZW, "rms"), 2))
    row("w1.ry'' rms [rad/s^2]", "much larger braked", "3.65 -> 4.94",
        pair(g(u, "w1.ry''", "rms"), g(b, "w1.ry''", "rms"), 2))
    hz = lambda s, c: g(s, c, "mean", -1e-3, M_CAL_G * 1e-3)
    row("H_z mean, w1L; w2L [kN]", "about 0 -> large, w1 > w2",
        "0.00 -> +9.58; 0.00 -> -9.58",
        pair(hz(u, "hanger_w1L.fz"), hz(b, "hanger_w1L.fz"), 2) + "; "
        + pair(hz(u, "hanger_w2L.fz"), hz(b, "hanger_w2L.fz"), 2))
    row("F_f rms, pad_w1La; pad_w2La [kN] (braked)", "6.1; 6.0", "4.79; 4.79",
        fmt(g(b, "pad_w1La.F_f", "rms", 1e-3), 2) + "; "
        + fmt(g(b, "pad_w2La.F_f", "rms", 1e-3), 2))
    row("primary z rms (spring + damper) w1L; w2L [kN]",
        "54.2 -> 42.5; 66.3", "60.07 -> 53.29; 60.05 -> 67.80",
        pair(g(u, "prim_z_w1L", "rms", 1e-3), g(b, "prim_z_w1L", "rms", 1e-3), 2) + "; "
        + pair(g(u, "prim_z_w2L", "rms", 1e-3), g(b, "prim_z_w2L", "rms", 1e-3), 2))
    for w in ["w1L", "w2L"]:
        c = f"contact_{w}.Q"
        seed = {"w1L": "104.4 -> 108.7; 64.9 -> 69.9",
                "w2L": "104.4 -> 102.2; 65.1 -> 61.3"}[w]
        ref = {"w1L": "104.7 -> 108.3; 70.0 -> 72.8",
               "w2L": "104.1 -> 103.7; 70.0 -> 68.2"}[w]
        row(f"{c} max; rms [kN]", seed, ref,
            pair(g(u, c, "max_abs", 1e-3), g(b, c, "max_abs", 1e-3), 1) + "; "
            + pair(g(u, c, "rms", 1e-3), g(b, c, "rms", 1e-3), 1))
    row("braked lines at f_w*(1, 2, 3, 6): F_f (pad_w1La) [N]",
        "29, 57, 86, 173 Hz", "2.7, 4.5, 5.5, 22.7", lines(b, "pad_w1La.F_f"))
    row("braked lines at f_w*(1, 2, 3, 6): H_z (w1L) [N]",
        "29, 57, 86, 173 Hz", "9.5, 13.8, 25.3, 34.7",
        lines(b, "hanger_w1L.fz"))
    head = ("| quantity | seed, unbraked -> braked | reference, unbraked -> braked"
            " | ferrovia, unbraked -> braked |\n|---|---|---|---|\n")
    return head + "\n".join(rows) + "\n"


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    text = table(load(sys.argv[1]), load(sys.argv[2]))
    if len(sys.argv) < 4:
        print(text, end="")
        return
    doc = open(sys.argv[3]).read()
    start, end = "<!-- table -->\n", "<!-- /table -->"
    i, j = doc.index(start) + len(start), doc.index(end)
    open(sys.argv[3], "w").write(doc[:i] + text + doc[j:])


if __name__ == "__main__":
    main()
