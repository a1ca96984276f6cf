# Coupled op-shock on the lumped drive: the shipped femto slider's transient air bearing
# (squeeze-film Reynolds equation with slip, core/airbearing/dynamics/film.py) two-way coupled
# every step to the built-in lumped 2.5-inch drive (its film spring replaced by the film),
# rigid ramps 100 um from the disk edge; a 400 G / 0.5 ms positive half-sine. The quick
# coupled case (coarse 33 x 33 air-bearing grid); config/scenarios/opshock_femto.yaml is the
# full drive model. Outputs: air_bearing/attitude, clearance, force, force_parts (the film),
# structure/displacement, ramp/..., shock/acceleration.
lockstep_clock:
  ros__parameters:
    participants: [shock_generator, structural_integrator, ramp_contact_monitor, air_bearing_solver]
    dt_us: 1.0
    duration_ms: 1.0
    max_iterations: 30
    start_timeout_s: 60.0
    step_timeout_s: 60.0   # the first step flies the slider
    real_time_factor: 0.0

shock_generator:
  ros__parameters:
    shape: half_sine
    amplitude_g: 400.0
    pulse_width_ms: 0.5
    start_ms: 0.0

structural_integrator:
  ros__parameters:
    model: lumped
    output_dofs: [disk_at_slider, disk_at_ramp, arm_tip, slider]
    contact_dof: disk_at_ramp
    air_bearing: coupled
    coupling_tolerance_nm: 0.002
    coupling_tolerance_urad: 0.002

air_bearing_solver:
  ros__parameters:
    slider: config/sliders/femto_multidepth.yaml
    mode: transient
    grid: 33
    scheme: tvd
    glide_height_nm: 0.0
    pressure_every: 0

ramp_contact_monitor:
  ros__parameters:
    top: rigid
    bottom: rigid
    gap_um: 100.0
    scheme: impulse

bag_recorder:
  ros__parameters:
    storage: mcap
    split_max_messages: 100000
    split_max_wall_s: 5.0
