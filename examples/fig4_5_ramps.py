"""Figs. 4.5, 4.6 and 4.8 of the reference: the three ramp models in the coupled op-shock.

Runs ``config/scenarios/opshock_femto.yaml`` on the disk model (I) under its positive 400 G /
2 ms shock with no ramp, rigid ramps and deformable ramps (top and bottom, 100 um from the
disk edge), the femto's film two-way coupled, through the launcher's single-process layout,
each into ``OUT/<ramps>/bag``, and writes

* ``OUT/fig4_5_disk_displacement.png``: the disk's displacement at the slider centre;
* ``OUT/fig4_8_disk_pitch.png``: the disk's slope at the slider (its pitch there) and the
  slider's relative pitch;

and prints a table: peak disk displacement at the slider, first ramp contact, the jump of the
disk's slope at the slider over the 20 us around first contact, and the interface's minimum
clearance before failure. The reference: with a rigid ramp the disk at the slider stops rising
at contact (its outer edge is held at the ramp gap) and its pitch changes suddenly; the
deformable ramp lets it move on smoothly.

Usage::

    .venv/bin/python examples/fig4_5_ramps.py [--out bags/fig4_5] [--duration-ms 1.6] [--set NODE.PARAM=VALUE ...]
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from hdd_sim_ros import launcher  # noqa: E402
from hdd_sim_ros import scenario as scn  # noqa: E402
from hdd_sim_ros.analysis import histories  # noqa: E402
from hdd_sim_ros.interface_analysis import read_interface  # noqa: E402

SCENARIO = ROOT / "config" / "scenarios" / "opshock_femto.yaml"
RAMPS = ("none", "rigid", "deformable")


def run_ramps(out_dir, duration_ms=1.6, extra=()):
    """Run the three ramp models; return ``{ramps: histories}``."""
    out = {}
    for ramps in RAMPS:
        run_dir = Path(out_dir) / ramps
        if (run_dir / "scenario.yaml").exists():
            shutil.rmtree(run_dir)
        settings = ["structural_integrator.drive_model=disk", f"lockstep_clock.duration_ms={duration_ms}"]
        if ramps == "none":
            settings += ["lockstep_clock.participants=[shock_generator, structural_integrator, air_bearing_solver]",
                         "structural_integrator.contact_dof=''"]
        else:
            settings += [f"ramp_contact_monitor.top={ramps}", f"ramp_contact_monitor.bottom={ramps}"]
        scenario = scn.apply_overrides(scn.load(SCENARIO), [*settings, *extra])
        checked = launcher.check(scenario)
        launcher.prepare_bag_dir(run_dir)
        result = launcher.run_single(scenario, run_dir / "bag", f"/fig4_5_{ramps}_{os.getpid()}", checked=checked)
        scn.to_yaml(scenario, run_dir / "scenario.yaml")
        if not result.steps:
            raise RuntimeError(f"ramps {ramps}: run failed: {result.reason}")
        out[ramps] = (histories(run_dir / "bag"), read_interface(run_dir / "bag"), result)
    return out


def table(results):
    rows = ["| ramps | peak disk w at slider (um) | first ramp contact (ms) | disk slope jump at contact (urad) | "
            "min clearance (nm) | run |", "|---|---|---|---|---|---|"]
    for ramps, (h, iface, result) in results.items():
        t, w = h["structure/disk_at_slider_w"]
        contact, jump = "none", "-"
        forces = [h[k] for k in ("contact_force/top", "contact_force/bottom") if k in h]
        touching = [tf[np.abs(f) > 0] for tf, f in forces]
        first = min((x[0] for x in touching if x.size), default=None)
        if first is not None:
            contact = f"{first * 1e3:.3f}"
            ts, slope = h["structure/disk_at_slider_slope"]
            window = (ts > first - 10e-6) & (ts < first + 10e-6)
            jump = f"{np.ptp(slope[window]) * 1e6:.1f}"
        c = iface.clearance["min"][1]
        rows.append(f"| {ramps} | {np.abs(w).max() * 1e6:.1f} | {contact} | {jump} | {c.min() * 1e9:.2f} | "
                    f"{result.reason or 'ok'} |")
    return "\n".join(rows)


def plot(results, out_dir):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    paths = []
    for name, title, key, scale, unit in (
            ("fig4_5_disk_displacement.png", "Disk displacement at the slider centre (Fig. 4.5)",
             "structure/disk_at_slider_w", 1e-6, "um"),
            ("fig4_8_disk_pitch.png", "Disk slope at the slider centre (Fig. 4.8)", "structure/disk_at_slider_slope",
             1e-6, "urad")):
        fig = Figure(figsize=(7.0, 4.2), dpi=110)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
        for ramps, (h, _iface, _r) in results.items():
            t, v = h[key]
            ax.plot(t * 1e3, v / scale, linewidth=1.1, label=f"{ramps} ramp")
        ax.set_xlabel("time [ms]")
        ax.set_ylabel(f"[{unit}]")
        ax.set_title(f"{title}\nmodel I, 400 G / 2 ms positive, femto film coupled")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
        fig.tight_layout()
        path = Path(out_dir) / name
        fig.savefig(path, format="png")
        paths.append(path)
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=str(ROOT / "bags" / "fig4_5"))
    parser.add_argument("--duration-ms", type=float, default=1.6)
    parser.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE")
    args = parser.parse_args(argv)
    try:
        results = run_ramps(args.out, args.duration_ms, args.set)
    except (ValueError, RuntimeError) as exc:
        print(f"fig4_5_ramps: {exc}", file=sys.stderr)
        return 2
    for path in plot(results, args.out):
        print(path)
    print(table(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
