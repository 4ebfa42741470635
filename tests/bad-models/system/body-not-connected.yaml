# Bad model: a body that no force element holds (it falls under gravity alone).
version: 1
name: tiny-wagon
parameters:
  m_car: 20000          # kg
  m_axle: 1200          # kg
  k_s: 1.0e6            # N/m
coordinates: [z, zk]
bodies:
  - name: car
    mass: m_car
    inertia: { ixx: 3.0e4, iyy: 3.0e5, izz: 3.0e5 }
    joint: { kind: map, z: z }
  - name: axle
    mass: m_axle
    inertia: { ixx: 100, iyy: 100, izz: 100 }
    joint: { kind: map, z: zk }
elements:
  - name: primary
    kind: spring_damper
    first: car
    second: ground
    stiffness: [0, 0, k_s]
