"""What a critical-shock sweep reports: a table, and the plot of reference Figs. 3.18/3.19.

Both read the point summaries of :func:`.engine.point_summary` (dicts with ``label``,
``pulse_ms``, ``sign``, ``status``, ``critical_g``, ``bracket_g``, ``n_probes``,
``mechanism``).
"""
from __future__ import annotations

from pathlib import Path

__all__ = ["table_lines", "write_critical_plot", "PLOT_NAME"]

PLOT_NAME = "critical_shock.png"


def _critical_text(p: dict) -> str:
    if p["status"] == "ok" and p["critical_g"] == 0.0:
        return f"< {p['bracket_g'][1]:.1f}"   # failed at every amplitude probed
    if p["status"] == "ok":
        return f"{p['critical_g']:.1f}"
    if p["status"] == "above_range":
        return f"> {p['bracket_g'][0]:.0f}"
    return "error"


def table_lines(points: list) -> list[str]:
    """One header and one row per point: label, pulse width, sign, critical shock, bracket,
    probes used, failure mechanism at the bracket's failing end."""
    width = max([len("variant")] + [len(p["label"]) for p in points])
    lines = [f"{'variant':<{width}}  pulse_ms  sign      critical_G  bracket_G              probes  mechanism"]
    for p in points:
        lo, hi = p["bracket_g"]
        bracket = f"[{lo:.1f}, {'-' if hi is None else f'{hi:.1f}'}]"
        lines.append(f"{p['label']:<{width}}  {p['pulse_ms']:<8g}  {p['sign']:<8}  {_critical_text(p):>10}  "
                     f"{bracket:<21}  {p['n_probes']:>6}  {p.get('mechanism') or '-'}")
        if p["status"] == "error" and p.get("abandoned"):
            lines.append(f"{'':<{width}}  ! {p['abandoned']}")
    return lines


def write_critical_plot(points: list, out_dir, title: str = "") -> Path:
    """``critical_shock.png`` in ``out_dir``: critical shock (G) against pulse width (ms), one
    panel per sign (positive: Fig. 3.18, negative: Fig. 3.19), one line per variant; the bar
    at each point is the bracket (the survived and the failed amplitude); points above the
    range are drawn as open markers at the range's top, errors are left out."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    signs = [s for s in ("positive", "negative") if any(p["sign"] == s for p in points)]
    labels = list(dict.fromkeys(p["label"] for p in points))
    fig = Figure(figsize=(5.2 * len(signs), 4.2), dpi=110)
    FigureCanvasAgg(fig)
    markers = "osD^v<>px*"
    axes = [fig.add_subplot(1, len(signs), i + 1) for i in range(len(signs))]
    for ax, sign in zip(axes, signs):
        for k, label in enumerate(labels):
            rows = sorted((p for p in points if p["sign"] == sign and p["label"] == label), key=lambda p: p["pulse_ms"])
            ok = [p for p in rows if p["status"] == "ok"]
            if ok:
                x = [p["pulse_ms"] for p in ok]
                y = [p["critical_g"] for p in ok]
                up = [p["bracket_g"][1] - p["critical_g"] for p in ok]
                ax.errorbar(x, y, yerr=[[0.0] * len(ok), up], marker=markers[k % len(markers)], capsize=3,
                            linewidth=1.2, label=label)
            above = [p for p in rows if p["status"] == "above_range"]
            if above:
                ax.plot([p["pulse_ms"] for p in above], [p["bracket_g"][0] for p in above],
                        markers[k % len(markers)], fillstyle="none", color=f"C{k}",
                        label=f"{label} (survived the range)" if not ok else None)
        ax.set_title(f"Critical shocks, {sign} shock" + (f"\n{title}" if title else ""), fontsize="medium")
        ax.set_xlabel("pulse width [ms]")
        ax.set_ylabel("critical shock [G]")
        ax.set_ylim(bottom=0)
        ax.set_xlim(left=0)
        ax.grid(True, alpha=0.3)
        if labels:
            ax.legend(fontsize="small")
    fig.tight_layout()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / PLOT_NAME
    fig.savefig(path, format="png")
    return path
