"""Fig. 5.7 of the reference: flying-height loss over bit-patterned media against pattern
height, one line per recess area ratio, with the slopes and eq. 5.23 (Knigge: loss = h_p x
recess ratio) for comparison.

Flies ``config/sliders/femto_multidepth.yaml`` (its own solver settings, or ``--grid N``)
over cylindrical islands of pitch 25 nm whose diameters give the recess ratios asked for,
at the pattern heights asked for, and writes ``OUT/fig5_7_fh_loss.png``; prints each loss.

Usage::

    .venv/bin/python examples/fig5_7_bpm_fh_loss.py [--out bags/fig5_7] [--grid 129]
        [--heights-nm 0.5 1 2 3] [--recess 0.25 0.5 0.75]

Each pattern costs a table of cell solves (about 2 s) and a flight (a few s at 193 x 193).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

PITCH_NM = 25.0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="bags/fig5_7")
    parser.add_argument("--grid", type=int, default=0, help="N x N uniform grid (default: the design's solver)")
    parser.add_argument("--heights-nm", type=float, nargs="+", default=[0.5, 1.0, 2.0, 3.0])
    parser.add_argument("--recess", type=float, nargs="+", default=[0.25, 0.5, 0.75])
    args = parser.parse_args()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from hdd_sim_ros.core.airbearing.steady.fly import fly_case, load_case

    design = ROOT / "config/sliders/femto_multidepth.yaml"
    if any(not (1 - math.pi / 4 <= r < 1) for r in args.recess):
        sys.exit(f"--recess: each ratio must lie in [{1 - math.pi / 4:.3f}, 1) for islands on a square lattice")

    def fly(pattern=None):
        over = {} if pattern is None else {"operating.disk_pattern": pattern}
        if args.grid:
            over.update({"solver.nx": args.grid, "solver.ny": args.grid, "solver.grid": "uniform"})
        r = fly_case(load_case(design, overrides=over))
        if not r.converged:
            sys.exit(f"flight did not converge: {r.message}")
        return r

    smooth = fly()
    print(f"smooth disk: FH {smooth.fh_m * 1e9:.3f} nm", flush=True)
    fig = Figure(figsize=(7.0, 4.8), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    for recess in args.recess:
        diameter = PITCH_NM * math.sqrt(4 * (1 - recess) / math.pi)
        losses = []
        for h in args.heights_nm:
            r = fly({"height_nm": h, "island_diameter_nm": diameter, "pitch_nm": PITCH_NM})
            losses.append((smooth.fh_m - r.fh_m) * 1e9)
            print(f"recess {recess:.2f} (d {diameter:.2f} nm), h_p {h:g} nm: FH {r.fh_m * 1e9:.3f} nm, "
                  f"loss {losses[-1]:.3f} nm", flush=True)
        slope = float(np.polyfit(args.heights_nm, losses, 1)[0])
        line, = ax.plot(args.heights_nm, losses, "o-", label=f"recess {recess:.2f}: slope {slope:.3f}")
        ax.plot(args.heights_nm, [recess * h for h in args.heights_nm], ":", color=line.get_color())
    ax.set_xlabel("pattern height [nm]")
    ax.set_ylabel("flying-height loss [nm]")
    ax.set_title("FH loss over bit-patterned media (dotted: eq. 5.23, h_p x recess ratio)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "fig5_7_fh_loss.png")
    print(f"plot {out / 'fig5_7_fh_loss.png'}")


if __name__ == "__main__":
    sys.exit(main())
