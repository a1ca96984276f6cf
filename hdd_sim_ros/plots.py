"""PNG plots of a simulation run, one file per quantity group.

Rendering uses matplotlib's Agg canvas directly (no pyplot, no display, no
global backend switch), so it works headless and inside other programs.
"""
from __future__ import annotations

import logging
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from hdd_sim_ros.analysis import history_groups, is_angle, load_summary_source
from hdd_sim_ros.units import M_PER_NM, M_PER_UM, RAD_PER_URAD, S_PER_MS, m_s2_to_g

LOG = logging.getLogger(__name__)

FIGSIZE_IN = (8.0, 4.5)
DPI = 110


def _new_figure(rows: int = 1) -> tuple[Figure, list]:
    fig = Figure(figsize=(FIGSIZE_IN[0], FIGSIZE_IN[1] * (1 + 0.6 * (rows - 1))), dpi=DPI)
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(rows, 1, i + 1) for i in range(rows)]
    return fig, axes


def _lines(ax, series: dict, scale: float, title: str, ylabel: str, xlabel: bool = True) -> None:
    """Plot {label: (t_s, values_si)} with time in ms and values divided by ``scale``."""
    for label, (t, v) in sorted(series.items()):
        ax.plot(t / S_PER_MS, v / scale, label=label, linewidth=1.0)
    ax.set_title(title)
    ax.set_ylabel(ylabel)
    if xlabel:
        ax.set_xlabel("simulation time [ms]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", ncol=max(1, min(4, (len(series) + 7) // 8)))


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, format="png")
    LOG.debug("wrote %s", path)
    return path


def write_plots(source, out_dir, *, namespace: str | None = None) -> list[Path]:
    """Write one PNG per quantity group of a run and return their paths.

    Parameters
    ----------
    source : str, os.PathLike or dict
        A bag folder, a :func:`hdd_sim_ros.analysis.summarize` result (its
        ``bag`` is read) or a :func:`hdd_sim_ros.analysis.histories` dict.
    out_dir : str or os.PathLike
        Folder for the PNG files; created if missing.
    namespace : str, optional
        Passed to :func:`hdd_sim_ros.analysis.histories` for bags holding
        several drives.

    Returns
    -------
    list of pathlib.Path
        The files written, among: ``structure_displacement.png`` (um vs ms),
        ``structure_rotation.png`` (slopes and rotations, urad vs ms),
        ``ramp.png`` (ramp displacement in um and contact force in N vs ms),
        ``shock_acceleration.png`` (G vs ms), ``clearance.png`` (nm vs ms), and for a
        coupled film ``interface.png`` and ``pitch_spectrum.png``
        (:func:`hdd_sim_ros.interface_analysis.write_interface_plots`).
        Groups without data are skipped.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    groups = history_groups(load_summary_source(source, namespace))
    written: list[Path] = []

    structure = groups.get("structure", {})
    lengths = {k: v for k, v in structure.items() if not is_angle(k)}
    angles = {k: v for k, v in structure.items() if is_angle(k)}
    if lengths:
        fig, (ax,) = _new_figure()
        _lines(ax, lengths, M_PER_UM, "Structural displacement", "displacement [um]")
        written.append(_save(fig, out / "structure_displacement.png"))
    if angles:
        fig, (ax,) = _new_figure()
        _lines(ax, angles, RAD_PER_URAD, "Structural slopes and rotations", "angle [urad]")
        written.append(_save(fig, out / "structure_rotation.png"))

    ramp_parts = [(name, data) for name, data in (("ramp", groups.get("ramp")),
                                                  ("contact_force", groups.get("contact_force")))
                  if data]
    if ramp_parts:
        fig, axes = _new_figure(len(ramp_parts))
        for i, (ax, (name, data)) in enumerate(zip(axes, ramp_parts)):
            last = i == len(ramp_parts) - 1
            if name == "ramp":
                _lines(ax, data, M_PER_UM, "Ramp displacement", "displacement [um]", last)
            else:
                _lines(ax, data, 1.0, "Ramp contact force on the disk (z)", "force [N]", last)
        written.append(_save(fig, out / "ramp.png"))

    if groups.get("shock"):
        fig, (ax,) = _new_figure()
        several = len(groups["shock"]) > 1
        shock = {f"base acceleration z ({topic})" if several else "base acceleration z": (t, m_s2_to_g(a))
                 for topic, (t, a) in groups["shock"].items()}
        _lines(ax, shock, 1.0, "Shock: base acceleration", "acceleration [G]")
        written.append(_save(fig, out / "shock_acceleration.png"))

    if groups.get("clearance"):
        fig, (ax,) = _new_figure()
        _lines(ax, groups["clearance"], M_PER_NM, "Head-disk clearance", "clearance [nm]")
        written.append(_save(fig, out / "clearance.png"))

    if isinstance(source, (str, Path)) or (isinstance(source, dict) and "bag" in source and "topics" in source):
        from hdd_sim_ros.interface_analysis import write_interface_plots
        written += write_interface_plots(source if isinstance(source, (str, Path)) else source["bag"], out,
                                         namespace=namespace)

    if not written:
        LOG.warning("no plottable data in %s", source if not isinstance(source, dict) else
                    "the given histories")
    return written
