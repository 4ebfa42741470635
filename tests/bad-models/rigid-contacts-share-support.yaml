# Bad model: two rigid contacts on one support body (the track mass).
version: 1
name: tiny-wagon
parameters:
  m_car: 20000          # kg
  m_axle: 1200          # kg
  m_track: 250          # kg
  k_s: 1.0e6            # N/m, primary suspension
  k_t: 1.2e8            # N/m, track
coordinates: [x, z, zk, phi1, phi2]
functions:
  mu_s: { kind: law, law: curtius_kniffler }
bodies:
  - name: car
    mass: m_car
    inertia: { ixx: 3.0e4, iyy: 3.0e5, izz: 3.0e5 }
    joint: { kind: map, x: x, z: z }
  - name: axle1
    mass: m_axle
    inertia: { ixx: 100, iyy: 100, izz: 100 }
    cg: [4, 0, -0.5]
    joint: { kind: map, x: x, z: zk, ry: phi1 }
  - name: axle2
    mass: m_axle
    inertia: { ixx: 100, iyy: 100, izz: 100 }
    cg: [-4, 0, -0.5]
    joint: { kind: map, x: x, z: zk, ry: phi2 }
  - name: track
    mass: m_track
    cg: [0, 0, -0.96]
    joint: { kind: map, z: zk }
elements:
  - { name: primary1, kind: spring_damper, first: car, second: axle1, stiffness: [0, 0, k_s] }
  - { name: primary2, kind: spring_damper, first: car, second: axle2, stiffness: [0, 0, k_s] }
  - { name: contact1, kind: rigid_contact, wheel: axle1, support: track, radius: 0.46, creep_law: mu_s }
  - { name: contact2, kind: rigid_contact, wheel: axle2, support: track, radius: 0.46, creep_law: mu_s }
  - { name: ballast, kind: spring_damper, first: track, second: ground, stiffness: [0, 0, k_t] }
