# Bad model: `enabled:` names a parameter that does not exist (`brake` for `brakes`).
version: 1
name: tiny-wagon
parameters:
  m_car: 20000          # kg
  m_axle: 1200          # kg
  m_track: 250          # kg
  k_s: 1.0e6            # N/m, primary suspension
  c_s: 2.0e4            # N s/m
  k_t: 1.2e8            # N/m, track
  l1: 4.0               # m
  brakes: 1             # 1: the track mass and its ballast spring
coordinates: [x, z, zk]
functions:
  zeta: { kind: harmonic, amplitude: 0.001, wavelength: 8 }
bodies:
  - name: car
    mass: m_car
    inertia: { ixx: 3.0e4, iyy: 3.0e5, izz: 3.0e5 }
    points:
      front: [l1, 0, 0]
    joint: { kind: map, x: x, z: z }
  - name: axle
    mass: m_axle
    inertia: { ixx: 100, iyy: 100, izz: 100 }
    cg: [l1, 0, -0.5]
    joint: { kind: map, x: x, z: zk }
  - name: track
    enabled: brake
    mass: m_track
    cg: [l1, 0, -0.96]
    joint: { kind: map, z: zk - zeta(x) }
elements:
  - name: primary
    kind: spring_damper
    first: { body: car, at: front }
    second: axle
    stiffness: [0, 0, k_s]
    damping: [0, 0, c_s]
  - name: ballast
    kind: spring_damper
    enabled: brake
    first: track
    second: ground
    stiffness: [0, 0, k_t]
