# Bad model: a wheel-rail contact on a rail head so flat that the Hertz ellipse is out of range.
version: 1
name: flat rail head
parameters: { V: 83.3, R0: 0.46, b0: 0.7465, k_fl: 1.5e7, g_fl: 9e-3 }
bodies:
  - name: w
    mass: 1200
    inertia: { ixx: 700, iyy: 123, izz: 700 }
    cg: [0, 0, R0]
    joint: { kind: spatial }
elements:
  - name: contact_wL
    kind: wheel_rail
    wheelset: w
    side: left
    b0: b0
    r0: R0
    rail: { speed: V }
    geometry: { kind: cone, conicity: 0.1, rail_head_radius: 1.0e9 }
    g: 4.6e-8
    static_load: 7.0e4
    young: 2.06e11
    poisson: 0.25
    friction: 0.3
