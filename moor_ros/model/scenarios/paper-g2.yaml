# paper-g2: the paper's system, geometry G2
#
# The spread-moored tanker of Garza-Rios & Bernitsas, "Effect of size and position of supporting
# buoys on the dynamics of spread mooring systems" (Univ. of Michigan, OMAE ~1999), geometry
# G2 (wide bow aperture). Every number below is from docs/model.md §8 unless its comment
# says otherwise. SI units; inertial frame z up, z = 0 at the surface; body frame FLU.
name: paper-g2
description: >-
  Paper tanker, four chain lines with one 7 m subsurface buoy each at 700 m from the
  fairlead, geometry G2 (wide bow aperture), 2-knot head current.

water:
  density: 1025.0          # [kg/m^3] rho (docs/model.md §8)
  gravity: 9.81            # [m/s^2] g (docs/model.md §8)
  depth: 750.0             # [m] default of the paper's depths 700 / 750 / 800 (docs/model.md §8)

current:
  speed: 1.0289            # [m/s] 2 kn (docs/model.md §8)
  direction: 180.0         # [deg] the water flows toward: head current (docs/model.md §1, §8)

vessel:
  # Tanker: LOA 272.8 m, B 43.1 m, C_B 0.83, displacement 1.5374e5 t (docs/model.md §8, the paper).
  mass: 1.5374e8           # [kg] m
  added_mass_surge: 9.110e6   # [kg] m_x
  added_mass_sway: 1.360e8    # [kg] m_y
  inertia_yaw: 7.180e11       # [kg m^2] I_z
  added_inertia_yaw: 5.430e11 # [kg m^2] J_z
  length: 259.4            # [m] LWL
  draft: 16.15             # [m] T
  beam: 43.1               # [m] B (drawing only)
  hull:
    model: all-angle       # the hull model (docs/model.md §4); its coefficients below
    # Not the paper's (its fifth-order coefficients are unavailable): consensus of Clarke 1983,
    # Kijima 1990, Yoshimura 2012, KVLCC2 MMG and Esso 190k, as docs/model.md §8 lists them.
    x0: -0.030             # X'_0
    xvr: 0.02              # X'_vr
    yv: -0.350             # Y'_v
    yr: 0.080              # Y'_r
    nv: -0.126             # N'_v, Munk moment included (MMG convention)
    nr: -0.052             # N'_r
    cross_flow_drag: 0.62  # C_D of the cross-flow drag along the hull
  external_load:           # steady wind / mean wave drift, body frame: none (docs/model.md §4)
    surge: 0.0             # [N]
    sway: 0.0              # [N]
    yaw: 0.0               # [N m]
  initial_pose:            # anchors are placed from here (docs/model.md §8: origin, heading 0)
    x: 0.0                 # [m]
    y: 0.0                 # [m]
    heading: 0.0           # [deg]

chains:
  paper_chain:
    # 84 mm grade-3 stud-link chain, MBS 5159 kN, derived from the paper's own equilibrium
    # data (docs/model.md §8).
    weight: 1563.0         # [N/m] effective weight in water w (the paper's)
    axial_stiffness: .inf  # [N] inextensible as in the paper; 7.1e8 if elasticity is wanted
    diameter: 0.084        # [m] nominal (drag) diameter
    cd_normal: 2.6         # [-] normal drag coefficient on the nominal diameter
    cd_tangential: 1.4     # [-] tangential drag coefficient on the nominal diameter
    breaking_strength: 5.159e6  # [N] MBS: the paper's mean breaking strength (docs/model.md §11)

drag:
  buoys: true              # sphere drag, C_D below (docs/model.md §3)
  lines: motion            # off | current | motion: the paper's lines carried little static
                           # current drag, so only the motion damping is kept (docs/model.md §3)

lines:
  - name: line1
    fairlead: [125.0, -4.1023, 0.0]   # [m] body frame, at the waterline (docs/model.md §8)
    orientation: 315.0         # [deg] beta from the vessel X axis, geometry G2 (docs/model.md §8)
    length: 1500.0              # [m] l_wT (docs/model.md §8)
    chain: paper_chain
    buoys:
      - distance_from_fairlead: 700.0    # [m] l_w2, the design value (docs/model.md §8)
        diameter: 7.0                    # [m] D_B, the design value (docs/model.md §8)
        weight_per_diameter_squared: 12760.0  # [N/m^2] W_B = 12.76e3 D_B^2, 53 mm steel shell
        drag_coefficient: 0.5            # [-] sphere C_D (docs/model.md §8)
    anchor:
      # Placed by the pretension rule of docs/model.md §8: at each depth, vessel at the origin, no
      # current, no drag, the anchor goes where this line with D_B = 7 m and l_w2 = 700 m
      # carries this horizontal tension; it then stays fixed.
      pretension: 260562.8       # [N] horizontal (docs/model.md §8)
  - name: line2
    fairlead: [125.0, 4.1023, 0.0]   # [m] body frame, at the waterline (docs/model.md §8)
    orientation: 45.0         # [deg] beta from the vessel X axis, geometry G2 (docs/model.md §8)
    length: 1500.0              # [m] l_wT (docs/model.md §8)
    chain: paper_chain
    buoys:
      - distance_from_fairlead: 700.0    # [m] l_w2, the design value (docs/model.md §8)
        diameter: 7.0                    # [m] D_B, the design value (docs/model.md §8)
        weight_per_diameter_squared: 12760.0  # [N/m^2] W_B = 12.76e3 D_B^2, 53 mm steel shell
        drag_coefficient: 0.5            # [-] sphere C_D (docs/model.md §8)
    anchor:
      # Placed by the pretension rule of docs/model.md §8: at each depth, vessel at the origin, no
      # current, no drag, the anchor goes where this line with D_B = 7 m and l_w2 = 700 m
      # carries this horizontal tension; it then stays fixed.
      pretension: 260562.8       # [N] horizontal (docs/model.md §8)
  - name: line3
    fairlead: [-129.69, 0.0, 0.0]   # [m] body frame, at the waterline (docs/model.md §8)
    orientation: 170.0         # [deg] beta from the vessel X axis, geometry G2 (docs/model.md §8)
    length: 1500.0              # [m] l_wT (docs/model.md §8)
    chain: paper_chain
    buoys:
      - distance_from_fairlead: 700.0    # [m] l_w2, the design value (docs/model.md §8)
        diameter: 7.0                    # [m] D_B, the design value (docs/model.md §8)
        weight_per_diameter_squared: 12760.0  # [N/m^2] W_B = 12.76e3 D_B^2, 53 mm steel shell
        drag_coefficient: 0.5            # [-] sphere C_D (docs/model.md §8)
    anchor:
      # Placed by the pretension rule of docs/model.md §8: at each depth, vessel at the origin, no
      # current, no drag, the anchor goes where this line with D_B = 7 m and l_w2 = 700 m
      # carries this horizontal tension; it then stays fixed.
      pretension: 104225.1       # [N] horizontal (docs/model.md §8)
  - name: line4
    fairlead: [-129.69, 0.0, 0.0]   # [m] body frame, at the waterline (docs/model.md §8)
    orientation: 190.0         # [deg] beta from the vessel X axis, geometry G2 (docs/model.md §8)
    length: 1500.0              # [m] l_wT (docs/model.md §8)
    chain: paper_chain
    buoys:
      - distance_from_fairlead: 700.0    # [m] l_w2, the design value (docs/model.md §8)
        diameter: 7.0                    # [m] D_B, the design value (docs/model.md §8)
        weight_per_diameter_squared: 12760.0  # [N/m^2] W_B = 12.76e3 D_B^2, 53 mm steel shell
        drag_coefficient: 0.5            # [-] sphere C_D (docs/model.md §8)
    anchor:
      # Placed by the pretension rule of docs/model.md §8: at each depth, vessel at the origin, no
      # current, no drag, the anchor goes where this line with D_B = 7 m and l_w2 = 700 m
      # carries this horizontal tension; it then stays fixed.
      pretension: 104225.1       # [N] horizontal (docs/model.md §8)
