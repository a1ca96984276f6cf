"""Op-shock of a slider in a drive: the coupled node graph, set up from a few flags.

    hdd-sim opshock config/sliders/femto_multidepth.yaml --amplitude-g 400 --pulse-ms 2
        [--negative] [--drive-model disk|disk_support|actuator|full|lumped]
        [--drive config/drives/drive_2p5in.yaml] [--ramps none|rigid|deformable] [--grid 33]
        [--dt-us 1] [--settle 0.5] [--layout single|processes] [--bag DIR] [--json] [--plots [DIR]]
        [--set NODE.PARAM=VALUE ...]
    hdd-sim opshock --cml config/cml_cases/tfc3 ...

A front end to ``hdd-sim run`` (one op-shock implementation: the graph): it fills
config/scenarios/opshock_femto.yaml with the slider design, the drive model, the half-sine
(positive: the disk moves toward the slider) and the film grid, then runs it exactly as
``hdd-sim run`` does (default layout single) and prints its result, the interface's minimum
clearance, where and when, and the failure and its mechanism (head-slap or crush) if the
clearance reaches 0. ``--set`` passes any other scenario value (e.g.
``--set air_bearing_solver.glide_height_nm=2``). Physics: core/coupled/interface.py and
core/airbearing/dynamics/film.py (the two-way coupling of reference Fig. 2.16).
"""
import argparse
import sys
import tempfile
from pathlib import Path

from hdd_sim_ros import scenario as scn
from hdd_sim_ros.cli import run
from hdd_sim_ros.cli.arg_types import grid_nodes, non_negative_float, positive_float

TEMPLATE = Path(__file__).resolve().parents[2] / "config" / "scenarios" / "opshock_femto.yaml"
DRIVE_MODELS = ("disk", "disk_support", "actuator", "full", "lumped")
RAMPS = ("none", "rigid", "deformable")


def add_arguments(parser):
    parser.add_argument("slider", nargs="?", help="slider design YAML (see config/sliders/README.md)")
    parser.add_argument("--cml", metavar="DIR", help="a CML Air design: a folder with rail.dat and run.dat")
    parser.add_argument("--amplitude-g", type=positive_float, default=400.0, help="shock amplitude in G (default 400)")
    parser.add_argument("--pulse-ms", type=positive_float, default=2.0, help="half-sine width in ms (default 2)")
    parser.add_argument("--negative", action="store_true", help="a negative shock (the disk moves away)")
    parser.add_argument("--drive-model", choices=DRIVE_MODELS, default="full",
                        help="I disk, II disk_support, III actuator, IV full (reference 3.3.1; default), or the "
                             "lumped drive")
    parser.add_argument("--drive", default=None, help="drive YAML (default config/drives/drive_2p5in.yaml)")
    parser.add_argument("--ramps", choices=RAMPS, default="deformable", help="top and bottom ramp model (default "
                        "deformable)")
    parser.add_argument("--grid", type=grid_nodes, default=33, metavar="N", help="N x N film grid (default 33)")
    parser.add_argument("--dt-us", type=positive_float, default=1.0, help="time step in us (default 1)")
    parser.add_argument("--settle", type=non_negative_float, default=0.5,
                        help="simulated time after the pulse, in pulse widths (default 0.5)")
    run.add_run_options(parser, layout="single",
                        set_help="any other scenario value, e.g. air_bearing_solver.glide_height_nm=2")


def scenario_settings(args) -> list:
    """The ``--set`` list that turns the template into this op-shock (then the user's own)."""
    if bool(args.slider) == bool(args.cml):
        raise ValueError("give exactly one slider design: a YAML file, or --cml DIR with rail.dat and run.dat")
    design = ([f"air_bearing_solver.slider={Path(args.slider).resolve()}", "air_bearing_solver.cml_dir=''"]
              if args.slider else [f"air_bearing_solver.cml_dir={Path(args.cml).resolve()}",
                                   "air_bearing_solver.slider=''"])
    amplitude = -args.amplitude_g if args.negative else args.amplitude_g
    out = design + [f"shock_generator.amplitude_g={amplitude}", f"shock_generator.pulse_width_ms={args.pulse_ms}",
                    f"lockstep_clock.duration_ms={args.pulse_ms * (1.0 + args.settle)}",
                    f"lockstep_clock.dt_us={args.dt_us}", f"air_bearing_solver.grid={args.grid}"]
    participants = ["shock_generator", "structural_integrator", "air_bearing_solver"]
    if args.ramps != "none":
        participants.insert(2, "ramp_contact_monitor")
        out += [f"ramp_contact_monitor.top={args.ramps}", f"ramp_contact_monitor.bottom={args.ramps}"]
    else:
        out.append("structural_integrator.contact_dof=''")
    out.append(f"lockstep_clock.participants=[{', '.join(participants)}]")
    if args.drive_model == "lumped":
        out += ["structural_integrator.model=lumped", "structural_integrator.output_dofs=[]"]
        if args.ramps != "none":
            out.append("structural_integrator.contact_dof=disk_at_ramp")
    else:
        out.append(f"structural_integrator.drive_model={args.drive_model}")
    if args.drive:
        out.append(f"structural_integrator.drive_path={Path(args.drive).resolve()}")
    return out + list(args.set)


def build_scenario(args) -> dict:
    """The op-shock scenario of the flags (raises ScenarioError/ValueError naming a bad one)."""
    scenario = scn.apply_overrides(scn.load(TEMPLATE), scenario_settings(args))
    if args.drive_model == "lumped":   # the lumped drive has no drive YAML sections
        scenario["structural_integrator"] = {k: v for k, v in scenario["structural_integrator"].items()
                                             if not k.startswith("drive")}
    return scenario


def main(args):
    try:
        scenario = build_scenario(args)
    except ValueError as exc:
        print(f"hdd-sim opshock: {exc}", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="hdd_opshock_") as tmp:
        path = Path(tmp) / "opshock.yaml"
        scn.to_yaml(scenario, path)
        run_args = argparse.Namespace(scenario=str(path), layout=args.layout, bag=args.bag, set=[],
                                      namespace=args.namespace, json=args.json, plots=args.plots)
        return run.main(run_args)
