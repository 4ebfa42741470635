# yaml-language-server: $schema=../../../../schemas/model.schema.json
#
# A free conical wheelset rolling at speed V on straight rigid rails: the
# trailer car's wheel_rail contact (cone of conicity lam, Hertz normal force,
# Kalker creep, Shen-Hedrick-Elkins saturation) on each side, gravity on the
# Hertz springs. The element reads all six small displacements (a spatial
# joint): y, z, rx, rz move freely, x is held by a soft longitudinal spring
# k_x, and the spin perturbation ry is free (its only load is the symmetric
# longitudinal creep, which leaves it a rigid mode, decoupled from the
# lateral motion at linear order). Q0 = m g / 2, so q = 0 is the static equilibrium. The friction
# coefficient is large so that the creep forces stay on Kalker's linear law
# (the saturation factor differs from 1 by about 1e-7). `young` scales the
# creep coefficients (f11, f22 grow as E^(1/3)); the Hertz constant G, a
# parameter of its own, keeps the normal stiffness fixed.
version: 1
name: conical-wheelset
parameters:
  V: 30.0           # m/s
  lam: 0.05         # conicity
  R0: 0.46          # m
  b0: 0.7465        # m
  m_w: 1200         # kg
  I_wx: 700         # kg m^2
  I_wz: 700         # kg m^2
  g: 9.81           # m/s^2
  G: 4.6e-8         # m/N^(2/3)
  E: 2.06e11        # Pa
  mu: 1.0e6
  Q0: m_w*g/2       # N
  k_x: 1.0e5        # N/m, the longitudinal hold
bodies:
  - name: w
    mass: m_w
    inertia: { ixx: I_wx, iyy: 123, izz: I_wz }
    cg: [0, 0, R0]
    joint: { kind: spatial }
elements:
  - { name: contact_left, kind: wheel_rail, wheelset: w, side: left, b0: b0, r0: R0, rail: { speed: V }, geometry: { kind: cone, conicity: lam, rail_head_radius: 0.3 }, g: G, static_load: Q0, young: E, poisson: 0.25, friction: mu }
  - { name: contact_right, kind: wheel_rail, wheelset: w, side: right, b0: b0, r0: R0, rail: { speed: V }, geometry: { kind: cone, conicity: lam, rail_head_radius: 0.3 }, g: G, static_load: Q0, young: E, poisson: 0.25, friction: mu }
  - { name: hold_x, kind: spring_damper, first: w, second: ground, stiffness: [k_x, 0, 0] }
