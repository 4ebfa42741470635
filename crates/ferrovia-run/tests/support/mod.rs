//! The model shared by the statistics tests.

/// A free undamped oscillator z = A cos(2 pi f t): m = 1 kg,
/// k = (2 pi f)^2, f = 10 Hz, A = 2 mm; each test appends its scenarios.
macro_rules! oscillator {
    () => {
        r#"
version: 1
name: oscillator
parameters:
  f: 10
  A: 0.002
  k: (2*pi*f)^2
gravity: [0, 0, 0]
bodies:
  - name: m
    mass: 1
    joint: { kind: prismatic, axis: [0, 0, 1], coordinate: z }
elements:
  - name: spring
    kind: spring_damper
    first: m
    second: ground
    stiffness: [0, 0, k]
"#
    };
}
