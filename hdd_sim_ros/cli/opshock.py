"""Op-shock of a flying slider on the nonlinear air bearing (flexible disk, rigid arm, one-way coupled).

    hdd-sim opshock config/sliders/femto_multidepth.yaml --amplitude-g 400 --pulse-ms 0.5
        [--disk lumped|drive|rigid] [--drive config/drives/drive_2p5in.yaml --drive-model disk]
        [--grid 33] [--dt-us 0.2] [--json] [--plots DIR]
    hdd-sim opshock SLIDER --critical --pulse-ms 0.2 0.5 1.0 [--negative] [--high-g 2000]

The slider hangs from a rigid arm; the drive's base takes a half-sine shock (positive: the
disk moves toward the slider and the slider is pulled away); the disk under the slider moves
as the lumped drive's disk does (or not at all: --disk rigid). Reports the minimum clearance
and when, and whether the interface fails (clearance <= --failure-nm, default 0); with
--critical, the smallest failing amplitude per pulse width (bisection to --tolerance-g).
Physics: hdd_sim_ros/core/coupled/op_shock.py (what the one-way coupling leaves out).
"""
import json
import sys

import numpy as np

from hdd_sim_ros.cli.arg_types import grid_nodes, non_negative_float, positive_float
from hdd_sim_ros.cli.steady import add_arguments as add_slider_arguments, load_case
from hdd_sim_ros.units import M_PER_NM, S_PER_MS, S_PER_US, g_to_m_s2


def add_arguments(parser):
    add_slider_arguments(parser, plots_help="write clearance.png (or critical_shock.png with --critical) into DIR")
    parser.add_argument("--amplitude-g", type=positive_float, default=400.0, help="shock amplitude in G (default 400)")
    parser.add_argument("--pulse-ms", type=positive_float, nargs="+", default=[0.5], help="half-sine width(s) in ms")
    parser.add_argument("--negative", action="store_true", help="negative shocks (the disk moves away)")
    parser.add_argument("--disk", choices=("lumped", "drive", "rigid"), default="lumped",
                        help="disk motion: the lumped drive's (default), a finite-element drive model's "
                             "(--drive, --drive-model; w and both slopes), or none")
    parser.add_argument("--drive", default="config/drives/drive_2p5in.yaml", help="drive YAML for --disk drive")
    parser.add_argument("--drive-model", default="disk", help="drive model for --disk drive: disk (I), "
                        "disk_support (II), actuator (III), full (IV); default disk")
    parser.add_argument("--grid", type=grid_nodes, default=33, metavar="N", help="N x N uniform grid (default 33)")
    parser.add_argument("--dt-us", type=positive_float, default=0.2, help="time step in us (default 0.2)")
    parser.add_argument("--settle", type=non_negative_float, default=0.5,
                        help="simulated time after the pulse, in pulse widths (default 0.5)")
    parser.add_argument("--failure-nm", type=non_negative_float, default=0.0, help="failure clearance in nm (default 0)")
    parser.add_argument("--critical", action="store_true", help="bisect the critical shock per pulse width")
    parser.add_argument("--high-g", type=positive_float, default=2000.0, help="bisection upper bound in G (default 2000)")
    parser.add_argument("--tolerance-g", type=positive_float, default=10.0, help="bisection tolerance in G (default 10)")


def main(args):
    from hdd_sim_ros.core.airbearing.steady.attitude import solve_attitude
    from hdd_sim_ros.core.coupled.op_shock import critical_shock, drive_disk_motion, lumped_disk_motion, op_shock
    from hdd_sim_ros.core.airbearing.dynamics.slider_dynamics import SliderDynamics
    from hdd_sim_ros.core.shock import HalfSine
    try:
        case = load_case(args)
        forces = case.forces if case.forces is not None and case.forces.any else None
        grid = (args.grid, args.grid)
        steady = solve_attitude(case.geometry, case.conditions, grid=grid, forces=forces, scheme="tvd")
        if not steady.converged:
            raise ValueError(f"steady flight did not converge: {steady.message}")
        sign = -1.0 if args.negative else 1.0
        dt = args.dt_us * S_PER_US
        failure = args.failure_nm * M_PER_NM

        def make_dynamics():
            return SliderDynamics(case.geometry, case.conditions, grid=grid, scheme="tvd", forces=forces,
                                  steady=steady)

        spec = None
        if args.disk == "drive":
            from hdd_sim_ros.participants.drive_outputs import load_drive_spec
            from hdd_sim_ros.participants.structural import SCHEMA
            defaults = SCHEMA.parse({})
            spec = load_drive_spec({"drive_path": args.drive, "drive_model": args.drive_model,
                                    "ramp_angle_rad": defaults["ramp_angle_rad"]})

        def disk_for(shock, duration):
            if args.disk == "lumped":
                return lumped_disk_motion(shock, duration)
            return drive_disk_motion(spec, shock, duration) if spec is not None else None

        out = {"steady_min_gap_nm": steady.min_gap_m / M_PER_NM, "disk": args.disk, "grid": {"nx": args.grid,
               "ny": args.grid}, "dt_us": args.dt_us, "sign": "negative" if args.negative else "positive"}
        if args.critical:
            rows = []
            for width_ms in args.pulse_ms:
                T = width_ms * S_PER_MS
                duration = T * (1.0 + args.settle)

                def make_shock(a_g, T=T):
                    return HalfSine(amplitude_m_s2=g_to_m_s2(sign * a_g), pulse_width_s=T)

                def progress(a_g, r, width_ms=width_ms):
                    print(f"[opshock] {width_ms:g} ms, {a_g:.0f} G: minimum clearance {r.min_clearance_m / M_PER_NM:.3f}"
                          f" nm{' FAILS' if r.failed else ''}", file=sys.stderr, flush=True)

                crit, runs = critical_shock(make_dynamics, make_shock, disk_for=lambda s, d=duration: disk_for(s, d),
                                            duration_s=duration, dt_s=dt, failure_gap_m=failure,
                                            high_g=args.high_g, tolerance_g=args.tolerance_g, progress=progress)
                rows.append({"pulse_ms": width_ms, "critical_g": crit,
                             "runs": [{"amplitude_g": a, "min_clearance_nm": c / M_PER_NM, "failed": f}
                                      for a, c, f in runs]})
            out["critical"] = rows
        else:
            T = args.pulse_ms[0] * S_PER_MS
            duration = T * (1.0 + args.settle)
            shock = HalfSine(amplitude_m_s2=g_to_m_s2(sign * args.amplitude_g), pulse_width_s=T)
            r = op_shock(make_dynamics(), shock, disk_for(shock, duration), duration_s=duration, dt_s=dt,
                         failure_gap_m=failure, progress=lambda n, N, t, w: print(
                             f"[opshock] step {n}/{N}  t = {t / S_PER_MS:.4f} ms  elapsed {w:.1f} s  "
                             f"ETA {w * (N - n) / n:.1f} s", file=sys.stderr, flush=True))
            out.update({"amplitude_g": args.amplitude_g, "pulse_ms": args.pulse_ms[0],
                        "min_clearance_nm": r.min_clearance_m / M_PER_NM,
                        "min_clearance_time_ms": r.min_clearance_time_s / S_PER_MS,
                        "max_clearance_nm": float(np.max(r.min_gap_m)) / M_PER_NM,
                        "failed": r.failed, "message": r.message, "steps": r.steps, "wall_time_s": r.wall_time_s})
    except (ValueError, OSError) as exc:
        print(f"hdd-sim opshock: {exc}", file=sys.stderr)
        return 2
    if args.plots:
        from hdd_sim_ros.airbearing_plots import write_critical_plot, write_opshock_plot
        out["plots"] = [str(write_critical_plot(out["critical"], args.negative, args.plots) if args.critical
                            else write_opshock_plot(r, shock, args.plots))]
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"steady minimum clearance {out['steady_min_gap_nm']:.3f} nm ({args.grid} x {args.grid}, disk {args.disk})")
    if args.critical:
        for row in out["critical"]:
            crit = "none up to the upper bound" if row["critical_g"] is None else f"{row['critical_g']:.0f} G"
            print(f"{out['sign']} {row['pulse_ms']:g} ms: critical shock {crit} ({len(row['runs'])} runs)")
    else:
        print(f"{out['sign']} {args.amplitude_g:g} G, {args.pulse_ms[0]:g} ms: minimum clearance "
              f"{out['min_clearance_nm']:.3f} nm at {out['min_clearance_time_ms']:.4f} ms, maximum "
              f"{out['max_clearance_nm']:.3f} nm; {'FAILS: ' + out['message'] if out['failed'] else 'survives'} "
              f"({out['steps']} steps, {out['wall_time_s']:.1f} s)")
    for path in out.get("plots", []):
        print(f"plot {path}")
    return 0
