# The FPSO of issue 17 exactly as a new user wrote it: 8 x 2400 m of 120 mm R4 studless chain
# (one chain type per line, the legacy form), two 6 m buoys on each bow line. Test data of
# test/test_scenario.py: today's files keep loading, to the same Scenario as before.
name: fpso
water: {density: 1025.0, gravity: 9.81, depth: 1200.0}
current: {speed: 1.0, direction: 210.0}
vessel:
  mass: 3.0e+8
  added_mass_surge: 1.8e+7
  added_mass_sway: 2.65e+8
  inertia_yaw: 2.12e+12
  added_inertia_yaw: 1.60e+12
  length: 320.0
  draft: 20.0
  beam: 58.0
  hull: {model: all-angle, x0: -0.030, xvr: 0.02, yv: -0.350, yr: 0.080, nv: -0.126, nr: -0.052, cross_flow_drag: 0.62}
  external_load: {surge: -400.0e+3, sway: -250.0e+3, yaw: 0.0}
  initial_pose: {x: 0.0, y: 0.0, heading: 0.0}
chains:
  r4_120_studless: {weight: 2800.0, axial_stiffness: 1.23e+9, diameter: 0.120, cd_normal: 2.4, cd_tangential: 1.15, breaking_strength: 12.5e+6}
drag: {buoys: true, lines: current}
x-buoys: &two_buoys
  - {distance_from_fairlead: 500.0, diameter: 6.0, weight_per_diameter_squared: 12760.0, drag_coefficient: 0.5}
  - {distance_from_fairlead: 800.0, diameter: 6.0, weight_per_diameter_squared: 12760.0, drag_coefficient: 0.5}
lines:
  - {name: line1, fairlead: [142.0, 25.0, 0.0], orientation: 42.0, length: 2400.0, chain: r4_120_studless, buoys: *two_buoys, anchor: {pretension: 1.5e+6}}
  - {name: line2, fairlead: [138.0, 25.0, 0.0], orientation: 48.0, length: 2400.0, chain: r4_120_studless, buoys: *two_buoys, anchor: {pretension: 1.5e+6}}
  - {name: line3, fairlead: [142.0, -25.0, 0.0], orientation: 318.0, length: 2400.0, chain: r4_120_studless, buoys: *two_buoys, anchor: {pretension: 1.5e+6}}
  - {name: line4, fairlead: [138.0, -25.0, 0.0], orientation: 312.0, length: 2400.0, chain: r4_120_studless, buoys: *two_buoys, anchor: {pretension: 1.5e+6}}
  - {name: line5, fairlead: [-138.0, 25.0, 0.0], orientation: 132.0, length: 2400.0, chain: r4_120_studless, anchor: {pretension: 1.2e+6}}
  - {name: line6, fairlead: [-142.0, 25.0, 0.0], orientation: 138.0, length: 2400.0, chain: r4_120_studless, anchor: {pretension: 1.2e+6}}
  - {name: line7, fairlead: [-138.0, -25.0, 0.0], orientation: 228.0, length: 2400.0, chain: r4_120_studless, anchor: {pretension: 1.2e+6}}
  - {name: line8, fairlead: [-142.0, -25.0, 0.0], orientation: 222.0, length: 2400.0, chain: r4_120_studless, anchor: {pretension: 1.2e+6}}
