# bench/air_bearing.py --compare: the shipped pico taper-flat (config/sliders/pico_taper_flat.yaml)
# with one small flush island pad (60 x 60 um) on the centre line far from the trailing edge,
# in the 10 um etch: a small feature whose edges carry steep pressure, so a graded grid must
# refine whole grid lines through it and a local mesh only the cells around it (issue 12).
#
# Two-rail taper-flat "pico" slider (30 % slider: 1.25 x 1.0 x 0.3 mm), the classic
# positive-pressure air bearing of 1990s drives. Representative values, not a copy of one
# published design: pico dimensions 1.25 x 1.0 x 0.3 mm (IDEMA form factor); two full-length
# rails 0.2 mm wide; leading-edge taper 0.2 mm long at 10 mrad (2 um deep at x = 0), the
# order of the tapers of two-rail sliders in Bhushan, "Tribology and Mechanics of Magnetic
# Storage Devices" (2nd ed., 1996, ch. 8); a 10 um deep etch between and beside the rails
# (deep enough to stay at ambient pressure); 25 nm crown. Flies high (tens of nm): a
# test case for the solver, not a modern design.
name: pico_island
description: two-rail taper-flat pico slider with a small centre island far from the trailing edge
slider:
  length_mm: 1.25
  width_mm: 1.0
  thickness_mm: 0.3
  taper_length_mm: 0.2
  taper_angle_urad: 10000.0
  base_recess_um: 10.0
  crown_nm: 25.0
  camber_nm: 0.0
  twist_nm: 0.0
  points_of_interest_mm: [[1.24, 0.15], [1.24, 0.85], [0.625, 0.5], [0.1, 0.5]]
rails:
  - name: rail_id            # y = 0 side (toward the disk ID)
    polygon_mm: [[0.0, 0.05], [1.25, 0.05], [1.25, 0.25], [0.0, 0.25]]
    depth_um: 0.0
  - name: rail_od
    polygon_mm: [[0.0, 0.75], [1.25, 0.75], [1.25, 0.95], [0.0, 0.95]]
    depth_um: 0.0
  - name: island
    polygon_mm: [[0.35, 0.47], [0.41, 0.47], [0.41, 0.53], [0.35, 0.53]]
    depth_um: 0.0
operating:
  rpm: 5400
  radius_mm: 20.0
  skew_deg: 0.0
  preload_gf: 3.5
  slip: fukui_kaneko
  air: {standard_air: true, temperature_c: 25.0}
solver:               # grid and scheme: the accurate default (config/sliders/README.md)
  initial_fh_nm: 50.0
  initial_pitch_urad: 150.0
  initial_roll_urad: 0.0
