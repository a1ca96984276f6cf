"""Summarise a recorded bag (steps, peaks, ramp contact, shock) and write PNG plots."""
import json
import sys
from pathlib import Path


def add_arguments(parser):
    parser.add_argument("bag", help="bag folder (the one holding metadata.yaml)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--plots", metavar="DIR", help="write PNG plots into DIR")
    parser.add_argument("--modes", action="store_true",
                        help="label the relative-pitch spectrum's peaks with the drive's nearest structural modes "
                             "(hdd-sim modes of the run's drive model; needs scenario.yaml beside the bag)")


def main(args):
    from hdd_sim_ros.analysis import summarize
    try:
        summary = summarize(Path(args.bag))
    except ValueError as exc:
        print(f"hdd-sim analyze: {exc}", file=sys.stderr)
        return 2
    if args.modes and "interface" in summary:
        from hdd_sim_ros.interface_analysis import drive_modes_of_run, read_interface, relative_pitch_spectrum
        modes = drive_modes_of_run(Path(args.bag))
        summary["interface"]["pitch_spectrum_peaks"] = relative_pitch_spectrum(read_interface(Path(args.bag)), modes)[2]
    if args.plots:
        from hdd_sim_ros.plots import write_plots
        summary["plots"] = [str(p) for p in write_plots(Path(args.bag), Path(args.plots))]
        if args.modes and "interface" in summary:
            from hdd_sim_ros.interface_analysis import write_interface_plots
            summary["plots"] = sorted(set(summary["plots"]) | {str(p) for p in write_interface_plots(
                Path(args.bag), Path(args.plots), modes=modes)})
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"bag {summary['bag']}: {summary['steps']} steps, {summary['sim_time_s']} s simulated")
        for dof, peak in summary["peaks"].items():
            print(f"  peak |{dof}| = {peak:.6g} m")
        for path in summary.get("plots", []):
            print(f"  plot {path}")
    return 0
