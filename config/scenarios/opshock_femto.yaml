# Op-shock of the head-disk interface (reference chapters 3-4): the shipped femto slider's
# transient air bearing (squeeze-film Reynolds equation with slip and the design's interface
# forces) two-way coupled every step (reference Fig. 2.16) to the full 2.5-inch FE drive
# (model IV: spinning disk, spindle on its FDB, base plate, pivot on ball bearings, HAA with
# the slider on its flexure; config/drives/drive_2p5in.yaml), dimple and limiter contact on,
# deformable top and bottom ramps 100 um from the disk edge; a positive 400 G / 2 ms
# half-sine. Choose the drive model with
#   --set structural_integrator.drive_model=disk|disk_support|actuator|full   (I, II, III, IV)
# Coarse 33 x 33 air-bearing grid (raise air_bearing_solver.grid for accuracy).
lockstep_clock:
  ros__parameters:
    participants: [shock_generator, structural_integrator, ramp_contact_monitor, air_bearing_solver]
    dt_us: 1.0
    duration_ms: 3.0
    max_iterations: 30
    start_timeout_s: 60.0
    step_timeout_s: 120.0   # the first step builds the drive model (unless cached) and flies the slider
    real_time_factor: 0.0

shock_generator:
  ros__parameters:
    shape: half_sine
    amplitude_g: 400.0
    pulse_width_ms: 2.0
    start_ms: 0.0

structural_integrator:
  ros__parameters:
    model: drive
    drive_path: config/drives/drive_2p5in.yaml
    drive_model: full
    drive:
      dimple:
        contact: true
        preload_n: 0.014709975   # 1.5 gf: the femto design's preload
    ramp_angle_rad: 1.15
    drive_cache_dir: ""
    output_dofs: [""]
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
    glide_height_nm: 3.0
    near_contact_dt_us: 0.1
    pressure_every: 100

ramp_contact_monitor:
  ros__parameters:
    top: deformable
    bottom: deformable
    gap_um: 100.0
    scheme: impulse

bag_recorder:
  ros__parameters:
    storage: mcap
    split_max_messages: 100000
    split_max_wall_s: 5.0
