"""Figs. 3.3 and 3.4 of the reference: the four structure models under a 400 G / 2 ms shock.

Runs ``config/scenarios/shock_models.yaml`` once per model of dissertation section 3.3.1
(I ``disk``, II ``disk_support``, III ``actuator``, IV ``full``) through the launcher's
single-process layout, each into its own bag ``OUT/<model>/bag``, and writes

* ``OUT/fig3_3_disk_displacement.png``: disk displacement at the slider centre vs time
  (the reference: I and III coincide, II and IV coincide);
* ``OUT/fig3_4_relative_displacement.png``: slider minus disk displacement at the slider.
  Without ``--coupled`` the structure has no air bearing, so the slider follows the free
  suspension (um to mm); with ``--coupled`` the femto's transient film is two-way coupled
  (``config/scenarios/opshock_femto.yaml`` without ramps, as the reference's chapter 3)
  and the relative displacement is the film's (nm, until the suspension lifts off);
* with ``--coupled`` also ``OUT/fig3_7_minimum_clearance.png`` (Fig. 3.7), and a table of
  each model's peak disk and relative displacement, minimum clearance and failure.

Usage::

    .venv/bin/python examples/fig3_3_models.py [--out bags/fig3_3] [--layout single|processes]
        [--coupled] [--set NODE.PARAM=VALUE ...]

The first run builds and caches each model (~10 s for model IV); later runs take seconds.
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

SCENARIO = ROOT / "config" / "scenarios" / "shock_models.yaml"
COUPLED = ROOT / "config" / "scenarios" / "opshock_femto.yaml"
COUPLED_SETTINGS = ("lockstep_clock.participants=[shock_generator, structural_integrator, air_bearing_solver]",
                    "structural_integrator.contact_dof=''")
"""The coupled op-shock without ramps (the reference's chapter 3 has none)."""
MODELS = (("disk", "I"), ("disk_support", "II"), ("actuator", "III"), ("full", "IV"))
"""(drive_model, the reference's model number), in the order of Figs. 3.3 and 3.4."""


def run_models(out_dir, extra=(), layout="single", models=MODELS, coupled=False):
    """Run every model; return ``{model: (t_s, disk_w_m, slider_uz_m, run)}``, ``run`` the
    launcher's result (a coupled run may end at the interface's failure).

    ``extra``: more ``--set`` assignments (e.g. a coarse drive for tests). ``OUT/<model>`` is
    replaced if it holds an earlier run of this script (its ``scenario.yaml``).
    """
    out = Path(out_dir)
    results = {}
    for model, _ in models:
        run_dir = out / model
        if (run_dir / "scenario.yaml").exists():
            shutil.rmtree(run_dir)
        base = (scn.load(COUPLED), COUPLED_SETTINGS) if coupled else (scn.load(SCENARIO), ())
        scenario = scn.apply_overrides(base[0], [*base[1], f"structural_integrator.drive_model={model}", *extra])
        checked = launcher.check(scenario)
        launcher.prepare_bag_dir(run_dir)
        namespace = f"/fig3_3_{model}_{os.getpid()}"
        run = launcher.run_single if layout == "single" else launcher.run_processes
        result = run(scenario, run_dir / "bag", namespace, checked=checked)
        scn.to_yaml(scenario, run_dir / "scenario.yaml")
        if not result.ok and not (coupled and result.steps):
            raise RuntimeError(f"model {model}: run failed: {result.reason}")
        h = histories(run_dir / "bag")
        t, w = h["structure/disk_at_slider_w"]
        results[model] = (t, w, h["structure/slider_uz"][1], result)
    return results


def shock_label(extra=(), coupled=False):
    """'400 G / 2 ms' of the scenario the models run (after ``extra``)."""
    base = scn.load(COUPLED if coupled else SCENARIO)
    shock = scn.section(scn.apply_overrides(base, list(extra)), "shock_generator")
    return f"{float(shock['amplitude_g']):g} G / {float(shock['pulse_width_ms']):g} ms"


def plot(results, out_dir, shock="400 G / 2 ms"):
    """Write the two PNGs; return their paths."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    numbers = dict(MODELS)
    styles = {"disk": "-", "disk_support": "-", "actuator": "--", "full": "--"}
    paths = []
    for name, title, value in (
            ("fig3_3_disk_displacement.png", "Disk displacement at the slider (Fig. 3.3)",
             lambda w, s: w),
            ("fig3_4_relative_displacement.png", "Slider minus disk displacement (Fig. 3.4)",
             lambda w, s: s - w)):
        fig = Figure(figsize=(7.0, 4.2), dpi=110)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
        for model, (t, w, s, _) in results.items():
            ax.plot(t * 1e3, value(w, s) * 1e6, styles.get(model, "-"), linewidth=1.2,
                    label=f"Case {numbers.get(model, '?')} ({model})")
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("displacement [um]  (+z: head toward disk)")
        ax.set_title(f"{title}\n{shock} half-sine shock")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
        fig.tight_layout()
        path = Path(out_dir) / name
        fig.savefig(path, format="png")
        paths.append(path)
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=str(ROOT / "bags" / "fig3_3"), help="output folder (default bags/fig3_3)")
    parser.add_argument("--layout", choices=("single", "processes"), default="single")
    parser.add_argument("--coupled", action="store_true", help="the femto's film two-way coupled (op-shock)")
    parser.add_argument("--set", action="append", default=[], metavar="NODE.PARAM=VALUE")
    args = parser.parse_args(argv)
    try:
        results = run_models(args.out, args.set, args.layout, coupled=args.coupled)
    except (ValueError, RuntimeError) as exc:
        print(f"fig3_3_models: {exc}", file=sys.stderr)
        return 2
    for path in plot(results, args.out, shock_label(args.set, args.coupled)):
        print(path)
    w = {m: r[1] for m, r in results.items()}
    peak = max(np.abs(v).max() for v in w.values())
    n = min(v.size for v in w.values())
    print(f"max |w_I - w_III| = {np.abs(w['disk'][:n] - w['actuator'][:n]).max() / peak:.2e} of the peak; "
          f"max |w_II - w_IV| = {np.abs(w['disk_support'][:n] - w['full'][:n]).max() / peak:.2e} of the peak")
    if args.coupled:
        print(clearance_table(results, args.out))
    return 0


def clearance_table(results, out_dir):
    """Fig. 3.7 (minimum clearance per model) and a Markdown table of the coupled runs."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from hdd_sim_ros.interface_analysis import interface_summary, read_interface
    fig = Figure(figsize=(7.0, 4.2), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    rows = ["| model | peak disk w at slider (um) | peak relative displacement (nm) | rms relative displacement "
            "over the pulse (nm) | min clearance (nm) at (ms) | dimple opened | failure |",
            "|---|---|---|---|---|---|---|"]
    numbers = dict(MODELS)
    for model, (_t, w, s, _run) in results.items():
        bag = Path(out_dir) / model / "bag"
        t_c, c = read_interface(bag).clearance["min"]
        ax.plot(t_c * 1e3, c * 1e9, linewidth=1.0, label=f"Case {numbers[model]} ({model})")
        summary = interface_summary(bag)
        failure = summary["failure"]
        t_a, a = histories(bag)["shock/acceleration"]
        during = np.interp(_t, t_a, np.abs(a)) > 0
        rms = np.sqrt(np.mean((s - w)[during] ** 2))
        rows.append(f"| {numbers[model]} {model} | {np.abs(w).max() * 1e6:.1f} | {np.abs(s - w).max() * 1e9:.2f} | "
                    f"{rms * 1e9:.2f} | "
                    f"{summary['min_clearance_nm']:.2f} at {summary['min_clearance_time_ms']:.3f} | "
                    f"{summary.get('dimple_opened')} | "
                    f"{'none' if failure is None else failure['mechanism'] + ' at ' + format(failure['time_ms'], '.3f')} |")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("minimum clearance [nm]")
    ax.set_title("Minimum clearance (Fig. 3.7)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(Path(out_dir) / "fig3_7_minimum_clearance.png", format="png")
    return "\n".join(rows)


if __name__ == "__main__":
    sys.exit(main())
