//! Models shared by the linear-analysis tests.

/// A fixed-fixed chain of `n` masses `m` joined by springs `k` along z:
/// its natural frequencies are known exactly,
/// f_j = sqrt(k/m) sin(j pi / (2 (n + 1))) / pi.
pub fn chain_model(m: f64, k: f64, n: usize) -> String {
    let mut text = format!(
        "version: 1\nname: chain\ncoordinates: [{}]\nbodies:\n",
        (1..=n)
            .map(|i| format!("z{i}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for i in 1..=n {
        text += &format!("  - {{ name: m{i}, mass: {m}, joint: {{ kind: map, z: z{i} }} }}\n");
    }
    text += "elements:\n";
    text += &format!(
        "  - {{ name: s0, kind: spring_damper, first: m1, second: ground, stiffness: [0, 0, {k}] }}\n"
    );
    for i in 1..n {
        text += &format!(
            "  - {{ name: s{i}, kind: spring_damper, first: m{}, second: m{i}, stiffness: [0, 0, {k}] }}\n",
            i + 1
        );
    }
    text += &format!(
        "  - {{ name: s{n}, kind: spring_damper, first: m{n}, second: ground, stiffness: [0, 0, {k}] }}\n"
    );
    text
}
