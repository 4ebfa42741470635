# yaml-language-server: $schema=../schemas/model.schema.json
#
# One wheelset on real profiles: the Manchester contact benchmark's S1002
# wheel on UIC60 rails (1:40 inside the rail profile; gauge 1435 mm at
# 14 mm, flange backs 1360 mm apart at -70 mm, r0 460 mm), a rigid contact
# table over +-12 mm of lateral displacement. The wheelset carries half a
# car body (a vertical preload) and its own weight, and is held to the
# ground (the bogie frame, fixed) by longitudinal and lateral springs at the
# axle boxes, so its lateral and yaw motion is the classical kinematic
# oscillation damped by the creep forces. x forward, y left, z up, SI units.
version: 1
name: wheelset-s1002
description: >
  Single wheelset on S1002/UIC60 profile tables with a yaw and lateral
  suspension to ground, loaded by gravity and a carried load; released from
  a lateral push while running at V.

gravity: [0, 0, -9.81]

parameters:
  V: 20                 # m/s, running speed (the rails move under the wheelset)
  m_w: 1500             # kg, wheelset
  P: 100.0e3            # N, carried load (half a car body), on the axle
  R0: 0.46              # m, nominal rolling radius (the wheel profile's origin)
  b0: 0.75              # m, lateral arm of the nominal contact point
  b_box: 1.0            # m, lateral half distance of the axle boxes
  k_x: 1.0e6            # N/m, longitudinal stiffness per axle box (yaw)
  c_x: 2.0e3            # N s/m, per axle box
  k_y: 0.5e6            # N/m, lateral stiffness per axle box
  c_y: 2.0e3            # N s/m, per axle box
  vy0: 0.05             # m/s, initial lateral speed
  # Derived
  Q0: (m_w*9.81 + P)/2  # N, static wheel load

bodies:
  - name: w
    mass: m_w
    inertia: { ixx: 800, iyy: 120, izz: 800 }
    cg: [0, 0, R0]
    points:
      box_left: [0, b_box, 0]
      box_right: [0, "-b_box", 0]
    joint: { kind: spatial }

elements:
  - name: load
    kind: spring_damper
    first: w
    second: ground
    stiffness: [0, 0, 0]
    preload: [0, 0, "-P"]
  - name: box_left
    kind: spring_damper
    first: { body: w, at: box_left }
    second: ground
    stiffness: [k_x, k_y, 0]
    damping: [c_x, c_y, 0]
  - name: box_right
    kind: spring_damper
    first: { body: w, at: box_right }
    second: ground
    stiffness: [k_x, k_y, 0]
    damping: [c_x, c_y, 0]
  - name: contact_left
    kind: wheel_rail
    wheelset: w
    side: left
    b0: b0
    r0: R0
    rail: { speed: V }
    geometry:
      kind: profiles
      wheel: ../crates/ferrovia-contact/data/MBench_S1002_v3.prw
      rail: ../crates/ferrovia-contact/data/MBench_UIC60_v3.prr
    g: 3.86e-8*R0^(-0.115)
    static_load: Q0
    young: 2.06e11
    poisson: 0.25
    friction: 0.3
  - name: contact_right
    kind: wheel_rail
    wheelset: w
    side: right
    b0: b0
    r0: R0
    rail: { speed: V }
    geometry:
      kind: profiles
      wheel: ../crates/ferrovia-contact/data/MBench_S1002_v3.prw
      rail: ../crates/ferrovia-contact/data/MBench_UIC60_v3.prr
    g: 3.86e-8*R0^(-0.115)
    static_load: Q0
    young: 2.06e11
    poisson: 0.25
    friction: 0.3

scenarios:
  released:
    default: true
    description: >
      Centred, pushed sideways at vy0 (a lateral offset at once would put
      the rigid table's Delta r into the Hertz springs as an impact): the
      kinematic oscillation under the creep forces and the suspension.
    initial:
      equilibrium: false
      qd: { w.y: vy0 }
    integrator: { kind: rk4, dt: 2.0e-4 }
    t_end: 1.0
    output_every: 0.002
