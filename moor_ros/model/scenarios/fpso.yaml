# fpso: an FPSO of one's own, on chain-polyester-chain lines (the README's "Your own mooring").
#
# The FPSO of issue 17 (a new user's file: 8 x 2400 m of 120 mm R4 studless chain in four
# bundles, two 6 m buoys on each bow line, 1200 m of water, 1 m/s current from 30 deg off the
# bow), rewritten as a deep-water mooring: each line 700 m of bottom chain (part of it on the
# seabed, so the drag anchors are not lifted), 1500 m of polyester and 200 m of top chain
# (2400 m in all, as before), 5 m buoys instead of 6 m (on the light polyester, 6 m buoys rise
# to 80 m below the surface), and a clump weight on the stern line5. Every key is described in docs/scenario.md; `moor scenario show fpso` prints this file
# with each key's unit and description. SI units (N, not kN); inertial frame z up, z = 0 at the
# surface; body frame FLU; directions are "toward".
name: fpso
description: >-
  FPSO in 1200 m of water, eight chain-polyester-chain lines in four bundles, two 5 m buoys on
  each bow line, a 200 kN clump weight on line5, 1 m/s current from 30 deg off the bow.

water:
  density: 1025.0          # [kg/m^3] sea water (the issue's file)
  gravity: 9.81            # [m/s^2] (the issue's file)
  depth: 1200.0            # [m] (the issue's file)

current:
  speed: 1.0               # [m/s] (the issue's file)
  direction: 210.0         # [deg] toward: from 30 deg off the bow, 30 + 180 (the issue's file)

vessel:
  # A VLCC-size FPSO hull, all values from the issue's file.
  mass: 3.0e+8             # [kg] m, displacement about 3e5 t (the issue's file)
  added_mass_surge: 1.8e+7 # [kg] m_x, 6 % of m (the issue's file)
  added_mass_sway: 2.65e+8 # [kg] m_y (the issue's file)
  inertia_yaw: 2.12e+12    # [kg m^2] I_z (the issue's file)
  added_inertia_yaw: 1.60e+12  # [kg m^2] J_z (the issue's file)
  length: 320.0            # [m] LWL (the issue's file)
  draft: 20.0              # [m] T (the issue's file)
  beam: 58.0               # [m] B (the issue's file)
  hull:
    model: all-angle       # the hull model (docs/model.md §4)
    # The paper tanker's consensus coefficients (docs/model.md §8), as in the issue's file.
    x0: -0.030             # X'_0 (docs/model.md §8)
    xvr: 0.02              # X'_vr (docs/model.md §8)
    yv: -0.350             # Y'_v (docs/model.md §8)
    yr: 0.080              # Y'_r (docs/model.md §8)
    nv: -0.126             # N'_v (docs/model.md §8)
    nr: -0.052             # N'_r (docs/model.md §8)
    cross_flow_drag: 0.62  # C_D of the cross-flow drag (docs/model.md §8)
  external_load:           # steady wind and mean drift, body frame (the issue's file)
    surge: -400.0e+3       # [N] (the issue's file)
    sway: -250.0e+3        # [N] (the issue's file)
    yaw: 0.0               # [N m] (the issue's file)
  initial_pose:            # where the anchors are placed from
    x: 0.0                 # [m] (the issue's file)
    y: 0.0                 # [m] (the issue's file)
    heading: 0.0           # [deg] (the issue's file)

line_types:
  r4_studless_120:         # 120 mm R4 studless chain (the issue's file)
    kind: chain
    weight: 2800.0         # [N/m] submerged, the issue's file (in air 0.0199 d^2 = 287 kg/m)
    axial_stiffness: 1.23e+9  # [N] EA of studless chain, 0.854e8 d^2 kN (d in m), the issue's file
    nominal_diameter: 0.120   # [m] d, the bar diameter
    breaking_strength: 12.5e+6  # [N] MBL, as the issue's file (R4 formula gives 13.6e6: kept lower)
    cd_normal: 2.4         # [-] on d: studless chain, OrcaFlex line-type wizard (as the issue's file)
    cd_tangential: 1.15    # [-] on d: studless chain, OrcaFlex line-type wizard (as the issue's file)
    ca_normal: 1.0         # [-] studless chain, MoorPy's default line properties
    ca_tangential: 0.5     # [-] studless chain, MoorPy's default line properties
  polyester_200:           # 200 mm polyester rope, MBL 12 MN
    kind: fibre
    weight: 50.0           # [N/m] submerged, about 5 kg/m in water: typical of a 12 MN rope
    axial_stiffness: 1.8e+8   # [N] EA, 15 x MBL: a quasi-static polyester stiffness (typical 10-20)
    nominal_diameter: 0.200   # [m] outer diameter of the rope
    breaking_strength: 12.0e+6  # [N] MBL, matched to the chain's
    cd_normal: 1.2         # [-] fibre rope, OrcaFlex line-type wizard
    cd_tangential: 0.008   # [-] fibre rope, OrcaFlex line-type wizard
    ca_normal: 1.0         # [-] MoorPy's default line properties (polyester)
    ca_tangential: 0.0     # [-] MoorPy's default line properties (polyester)

drag:
  buoys: true              # buoy drag in surge, sway and heave (the issue's file)
  lines: current           # Morison drag of the current on the lines (the issue's file)

x-chain_polyester_chain: &chain_polyester_chain   # x-: a YAML anchor only, not a scenario key
  - {type: r4_studless_120, length: 700.0}    # [m] bottom chain, at the anchor
  - {type: polyester_200, length: 1500.0}     # [m] polyester
  - {type: r4_studless_120, length: 200.0}    # [m] top chain, at the fairlead
x-two_buoys: &two_buoys    # x-: a YAML anchor only, not a scenario key
  # buoy2 (nearest the fairlead, its distance is the suspended length) and buoy1, both on the
  # polyester; W_B = 12.76e3 D_B^2, the paper's 53 mm steel shell (docs/model.md §8)
  - {distance_from_fairlead: 500.0, diameter: 5.0, weight_per_diameter_squared: 12760.0, drag_coefficient: 0.5}  # the issue's, D 5 m
  - {distance_from_fairlead: 800.0, diameter: 5.0, weight_per_diameter_squared: 12760.0, drag_coefficient: 0.5}  # the issue's, D 5 m

lines:
  # Fairleads, orientations and pretensions of the issue's file: bow bundles at 42/48 and
  # 312/318 deg, stern bundles at 132/138 and 222/228 deg.
  - name: line1
    fairlead: [142.0, 25.0, 0.0]   # [m] body frame (the issue's file)
    orientation: 42.0              # [deg] (the issue's file)
    sections: *chain_polyester_chain
    buoys: *two_buoys
    anchor: {pretension: 1.5e+6}   # [N] horizontal (the issue's file)
  - name: line2
    fairlead: [138.0, 25.0, 0.0]   # [m] body frame (the issue's file)
    orientation: 48.0              # [deg] (the issue's file)
    sections: *chain_polyester_chain
    buoys: *two_buoys
    anchor: {pretension: 1.5e+6}   # [N] horizontal (the issue's file)
  - name: line3
    fairlead: [142.0, -25.0, 0.0]  # [m] body frame (the issue's file)
    orientation: 318.0             # [deg] (the issue's file)
    sections: *chain_polyester_chain
    buoys: *two_buoys
    anchor: {pretension: 1.5e+6}   # [N] horizontal (the issue's file)
  - name: line4
    fairlead: [138.0, -25.0, 0.0]  # [m] body frame (the issue's file)
    orientation: 312.0             # [deg] (the issue's file)
    sections: *chain_polyester_chain
    buoys: *two_buoys
    anchor: {pretension: 1.5e+6}   # [N] horizontal (the issue's file)
  - name: line5
    fairlead: [-138.0, 25.0, 0.0]  # [m] body frame (the issue's file)
    orientation: 132.0             # [deg] (the issue's file)
    sections: *chain_polyester_chain
    clumps:
      # line5.clump1 on the polyester, 100 m above the bottom chain: about 23 t of steel
      - {distance_from_anchor: 800.0, weight: 2.0e+5}   # [m], [N] submerged
    anchor: {pretension: 1.2e+6}   # [N] horizontal (the issue's file)
  - name: line6
    fairlead: [-142.0, 25.0, 0.0]  # [m] body frame (the issue's file)
    orientation: 138.0             # [deg] (the issue's file)
    sections: *chain_polyester_chain
    anchor: {pretension: 1.2e+6}   # [N] horizontal (the issue's file)
  - name: line7
    fairlead: [-138.0, -25.0, 0.0] # [m] body frame (the issue's file)
    orientation: 228.0             # [deg] (the issue's file)
    sections: *chain_polyester_chain
    anchor: {pretension: 1.2e+6}   # [N] horizontal (the issue's file)
  - name: line8
    fairlead: [-142.0, -25.0, 0.0] # [m] body frame (the issue's file)
    orientation: 222.0             # [deg] (the issue's file)
    sections: *chain_polyester_chain
    anchor: {pretension: 1.2e+6}   # [N] horizontal (the issue's file)
