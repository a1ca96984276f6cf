# TFC variant of femto_multidepth.yaml: the same ABS with an 8 nm Gaussian thermal
# protrusion (sigma 20 um along x, 30 um along y) centred 5 um ahead of the trailing edge
# at the head; TFC bumps of 5-15 nm over tens of um are the published order of magnitude.
#
# Femto slider (0.85 x 0.7 x 0.23 mm) with a three-level sub-ambient ABS, the layout of
# modern drives (e.g. the femto designs of reference ch. 5, Fig. 5.3, and the CML tfc3
# case in shared/reference/cml_cases): a shallow step (0.15 um) at the leading edge feeds a
# leading ABS pad (0) that seals a deep (1.5 um) sub-ambient cavity; the step continues as
# side rails; a small ABS pad on a step island at the trailing-edge centre carries the
# read/write head (x = 0.84 mm, y = 0.35 mm). Depths, pad sizes, crown and camber are
# representative values (step 0.1-0.2 um, cavity 1-3 um, crown 5-20 nm in the femto-slider
# literature), not a copy of a product. Operating point: 7200 rpm at 20 mm, 1.5 gf.
name: femto_multidepth_tfc
description: femto_multidepth with a thermal flying-height control protrusion at the head
slider:
  length_mm: 0.85
  width_mm: 0.7
  thickness_mm: 0.23
  base_recess_um: 1.5          # the cavity: everything outside the rails
  crown_nm: 10.0
  camber_nm: 2.0
  twist_nm: 0.0
  points_of_interest_mm: [[0.84, 0.35], [0.84, 0.31], [0.84, 0.39], [0.22, 0.35]]
rails:                          # later rails win where they overlap
  - name: leading_step_and_side_rails
    polygon_mm: [[0.0, 0.02], [0.62, 0.02], [0.62, 0.08], [0.28, 0.08], [0.24, 0.14],
                 [0.24, 0.56], [0.28, 0.62], [0.62, 0.62], [0.62, 0.68], [0.0, 0.68]]
    depth_um: 0.15
  - name: leading_pad
    polygon_mm: [[0.06, 0.05], [0.20, 0.05], [0.22, 0.10], [0.22, 0.60], [0.20, 0.65],
                 [0.06, 0.65]]
    depth_um: 0.0
  - name: trailing_step
    polygon_mm: [[0.56, 0.30], [0.66, 0.18], [0.84, 0.18], [0.84, 0.52], [0.66, 0.52],
                 [0.56, 0.40]]
    depth_um: 0.15
  - name: trailing_pad
    polygon_mm: [[0.70, 0.27], [0.76, 0.24], [0.84, 0.24], [0.84, 0.46], [0.76, 0.46],
                 [0.70, 0.43]]
    depth_um: 0.0
tfc:                            # heater on: Gaussian bump at the read/write element
  shape: gaussian
  peak_nm: 8.0
  center_mm: [0.835, 0.35]
  radius_um: [20.0, 30.0]       # standard deviations along x and y
operating:
  rpm: 7200
  radius_mm: 20.0
  skew_deg: 0.0
  preload_gf: 1.5
  slip: fukui_kaneko
  air: {standard_air: true, temperature_c: 25.0}
solver:                 # preset graded's settings; without nx..grid the accurate default (config/sliders/README.md)
  nx: 193
  ny: 193
  scheme: tvd
  grid: adaptive
  initial_fh_nm: 10.0
  initial_pitch_urad: 100.0
  initial_roll_urad: 0.0
