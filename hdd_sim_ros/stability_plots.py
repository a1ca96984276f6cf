"""The stability map's figure (reference Figs. 6.11, 6.13-6.17): ``stability_map.png``.

Every panel has the recess ratio on x and a line per pattern height. Row 1: the steady
minimum clearance (Fig. 6.11), the first pitch mode's frequency (Fig. 6.13, Table 6.1) and
modal stiffness (Fig. 6.14); then a row per mode (in order of frequency): frequency (Fig.
6.15 for the third), modal stiffness (Figs. 6.16, 6.17) and damping ratio. Designs flagged
unstable are ringed in red; designs whose solve failed are left out.
"""
from __future__ import annotations

from pathlib import Path

PLOT_NAME = "stability_map.png"


def _first_pitch(record):
    pitch = [m for m in record.get("modes", []) if m["label"] == "pitch"]
    return pitch[0] if pitch else None


def write_stability_map(records, out_dir) -> Path:
    """Write ``out_dir/stability_map.png`` of the design ``records`` (JSON-ready, as
    :func:`hdd_sim_ros.sweep.stability_map.run_design` returns them); returns its path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in records if r.get("outcome") == "ok"]
    heights = sorted({r["height_nm"] for r in ok})
    n_modes = max((len(r["modes"]) for r in ok), default=0)
    quantities = [("min_clearance", "steady min clearance [nm]", lambda r: r["min_clearance_nm"]),
                  ("f1", "first pitch frequency [kHz]",
                   lambda r: _first_pitch(r)["frequency_khz"] if _first_pitch(r) else None),
                  ("k1", "first pitch modal stiffness [N/m]",
                   lambda r: (_first_pitch(r) or {}).get("modal_stiffness_n_m"))]
    for k in range(n_modes):
        def mode(r, key, k=k):
            return r["modes"][k].get(key) if k < len(r["modes"]) else None
        quantities += [(f"f{k}", f"mode {k + 1} frequency [kHz]", lambda r, m=mode: m(r, "frequency_khz")),
                       (f"k{k}", f"mode {k + 1} modal stiffness [N/m]", lambda r, m=mode: m(r, "modal_stiffness_n_m")),
                       (f"z{k}", f"mode {k + 1} damping ratio", lambda r, m=mode: m(r, "damping_ratio"))]
    rows = (len(quantities) + 2) // 3
    fig, axes = plt.subplots(rows, 3, figsize=(13, 3.2 * rows), squeeze=False)
    for ax, (_key, label, value) in zip(axes.flat, quantities):
        for h in heights:
            pts = sorted((r["recess_ratio"], value(r), r["unstable"]) for r in ok
                         if r["height_nm"] == h and value(r) is not None)
            if not pts:
                continue
            x, y, bad = zip(*pts)
            ax.plot(x, y, "o-", label=f"h_p {h:g} nm")
            bx = [a for a, b in zip(x, bad) if b]
            by = [a for a, b in zip(y, bad) if b]
            if bx:
                ax.plot(bx, by, "o", ms=11, mfc="none", mec="red")
        values = [value(r) for r in ok if value(r) is not None]
        if "stiffness" in label and values and min(values) <= 0:
            ax.axhline(0.0, color="red", lw=0.8)   # below: negative stiffness
        ax.set_xlabel("recess area ratio")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(quantities):]:
        ax.axis("off")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("stability map (red rings: unstable designs)")
    fig.tight_layout()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / PLOT_NAME
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
