# Bad model: a sleeper spacing that does not divide the rail length (6.25 m / 0.6 m).
version: 1
name: spacing not dividing the rail
parameters: { l_s: 0.6, N_b: 10 }
bodies:
  - name: railL
    mass: 365.256
    cg: [0, 0.75, 0]
    joint:
      kind: modal_rail
      length: 6.25
      modes_z: 3
      modes_y: 3
      modes_t: 3
      young: 2.059e11
      shear: 7.9e10
      area: 7.745e-3
      i_y: 3.217e-5
      i_z: 5.24e-6
      kappa_z: 0.5329
      kappa_y: 0.4570
      torsion: 1.9587e5
      spacing: l_s
  - name: sl1
    mass: 251
    cg: [0.3, 0, 0]
    joint: { kind: prismatic, axis: [0, 0, 1], coordinate: sl1.z }
elements:
  - name: pad1L
    kind: rail_pad
    rail: { body: railL, at: [0.3, 0, -0.082] }
    seat: sl1
    k_z: 6.5e7
  - { name: support, kind: spring_damper, first: sl1, second: ground, stiffness: [0, 0, 1.0e8] }
