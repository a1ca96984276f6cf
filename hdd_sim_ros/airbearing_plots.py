"""PNG plots of the air bearing: steady pressure and gap maps (and a local mesh's cells); a tap
test's response and spectrum.

Headless (matplotlib's Agg canvas, no pyplot). Axes in mm, pressure in units of the
ambient pressure, gap in nm, slider seen from the disk with the leading edge on the left;
time in us, frequency in kHz.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from hdd_sim_ros.units import HZ_PER_KHZ, M_PER_MM, M_PER_NM, RAD_PER_URAD, S_PER_US

DPI = 110


MIN_OUTLINE_PX = 4.0
"""A local mesh's cells are outlined on its mesh plot only on levels whose cells are at
least this many pixels wide (finer ones would paint the plot grey)."""


def _figure(x_mm, y_mm):
    aspect = (y_mm[-1] - y_mm[0]) / max(x_mm[-1] - x_mm[0], 1e-12)
    fig = Figure(figsize=(7.5, max(3.0, 6.0 * aspect) + 0.8), dpi=DPI)
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot(1, 1, 1)


def _finish(fig, ax, path: Path, title: str) -> Path:
    ax.set_xlabel("x from the leading edge [mm]")
    ax.set_ylabel("y toward the OD [mm]")
    ax.set_title(title)
    ax.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(path)
    return path


def _map(path: Path, x_m, y_m, values, title: str, label: str, cmap: str, mark_xy_m=None) -> Path:
    x_mm = np.asarray(x_m) / M_PER_MM
    y_mm = np.asarray(y_m) / M_PER_MM
    fig, ax = _figure(x_mm, y_mm)
    mesh = ax.pcolormesh(x_mm, y_mm, values, shading="auto", cmap=cmap)
    fig.colorbar(mesh, ax=ax, label=label)
    if mark_xy_m is not None:
        ax.plot(mark_xy_m[0] / M_PER_MM, mark_xy_m[1] / M_PER_MM, "k+", markersize=12, mew=2,
                label="minimum gap")
        ax.legend(loc="upper left", fontsize="small")
    return _finish(fig, ax, path, title)


def _mesh_map(path: Path, mesh, x_m, y_m, nodes: int) -> Path:
    """The local mesh's cells coloured by refinement level, outlined where they are wide
    enough to see (:data:`MIN_OUTLINE_PX`)."""
    import matplotlib
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import BoundaryNorm
    x_mm, y_mm = np.asarray(x_m) / M_PER_MM, np.asarray(y_m) / M_PER_MM
    fig, ax = _figure(x_mm, y_mm)
    x0, x1, y0, y1 = (np.asarray(v) / M_PER_MM for v in mesh.bounds_m())
    boxes = np.stack([np.c_[x0, y0], np.c_[x1, y0], np.c_[x1, y1], np.c_[x0, y1]], axis=1)
    levels = mesh.level
    top = int(levels.max())
    cmap = matplotlib.colormaps["viridis"].resampled(top + 1)
    cells = PolyCollection(boxes, array=levels, cmap=cmap, norm=BoundaryNorm(np.arange(top + 2) - 0.5, top + 1),
                           linewidths=0)
    ax.add_collection(cells)
    fig.tight_layout()   # the axes' final size, in pixels per mm of slider
    px_per_mm = ax.get_window_extent().width / max(x_mm[-1] - x_mm[0], 1e-12)
    wide = (x1 - x0) * px_per_mm >= MIN_OUTLINE_PX
    if wide.any():
        ax.add_collection(PolyCollection(boxes[wide], facecolors="none", edgecolors="k", linewidths=0.2,
                                         alpha=0.5))
    bar = fig.colorbar(cells, ax=ax, label="refinement level", ticks=np.arange(top + 1))
    bar.ax.set_yticklabels([f"{k}: {n} cells" for k, n in enumerate(mesh.counts())])
    ax.set_xlim(x_mm[0], x_mm[-1])
    ax.set_ylim(y_mm[0], y_mm[-1])
    return _finish(fig, ax, path, f"local mesh: {mesh.n} cells, {nodes} unknowns")


def write_steady_plots(result, ambient_pa: float, out_dir) -> list[Path]:
    """Write ``pressure.png`` and ``gap.png`` for an attitude result into ``out_dir``.

    ``result`` needs ``x_m`` (nx,), ``y_m`` (ny,), ``pressure_pa`` and ``gap_m`` (ny, nx),
    ``fh_m``, ``pitch_rad``, ``roll_rad``, ``min_gap_m`` and ``min_gap_xy_m``; a local-mesh
    result (``local_mesh`` not None) also gets ``mesh.png`` (:func:`_mesh_map`).
    """
    local = getattr(result, "local_mesh", None)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    attitude = (f"FH {result.fh_m / M_PER_NM:.2f} nm, pitch {result.pitch_rad * 1e6:.1f} urad, "
                f"roll {result.roll_rad * 1e6:.2f} urad")
    paths = [
        _map(out / "pressure.png", result.x_m, result.y_m, np.asarray(result.pressure_pa) / ambient_pa,
             f"pressure  ({attitude})", "p / p_ambient", "viridis"),
        _map(out / "gap.png", result.x_m, result.y_m, np.log10(np.maximum(np.asarray(result.gap_m), 1e-10) / M_PER_NM),
             f"gap, log scale  (minimum {result.min_gap_m / M_PER_NM:.2f} nm)", "log10(gap / nm)", "magma_r",
             mark_xy_m=result.min_gap_xy_m),
    ]
    if local is not None:
        paths.append(_mesh_map(out / "mesh.png", local.mesh, result.x_m, result.y_m, local.nodes))
    return paths


def write_tap_plots(result, out_dir) -> list[Path]:
    """Write ``tap_response.png`` (fh, pitch, roll and minimum gap against time, the tap
    shaded) and ``tap_spectrum.png`` (amplitude spectra of the free response, the
    identified modes marked) for a :class:`~hdd_sim_ros.core.airbearing.dynamics.tap_test.TapResult`."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_us = result.t_s / S_PER_US
    d = result.attitude - result.steady
    rows = [(d[:, 0] / M_PER_NM, "fh change [nm]"), (d[:, 1] / RAD_PER_URAD, "pitch change [urad]"),
            (d[:, 2] / RAD_PER_URAD, "roll change [urad]"), (result.min_gap_m / M_PER_NM, "minimum gap [nm]")]
    fig = Figure(figsize=(8.0, 9.0), dpi=DPI)
    FigureCanvasAgg(fig)
    for k, (values, label) in enumerate(rows):
        ax = fig.add_subplot(len(rows), 1, k + 1)
        ax.plot(t_us, values, lw=0.9)
        ax.axvspan(0.0, result.tap_end_s / S_PER_US, color="0.85", label="tap")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if k == 0:
            ax.set_title("tap test: response of the flying slider")
            ax.legend(loc="upper right", fontsize="small")
    ax.set_xlabel("time [us]")
    fig.tight_layout()
    paths = [out / "tap_response.png"]
    fig.savefig(paths[0])

    free = result.t_s > result.tap_end_s
    dt = float(result.t_s[1] - result.t_s[0])
    f_khz = np.fft.rfftfreq(int(free.sum()), dt) / HZ_PER_KHZ
    fig = Figure(figsize=(8.0, 4.5), dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    for k, label in enumerate(("fh", "pitch", "roll")):
        x = d[free, k] - d[free, k].mean()
        spectrum = np.abs(np.fft.rfft(x * np.hanning(x.size)))
        ax.semilogy(f_khz[1:], spectrum[1:] / max(spectrum[1:].max(), 1e-300), lw=0.9, label=label)
    for m in result.modes:
        ax.axvline(m.mode.frequency_hz / HZ_PER_KHZ, color="k", ls=":", lw=0.8)
        ax.text(m.mode.frequency_hz / HZ_PER_KHZ, 1.3, f"{m.label}\n{m.mode.frequency_hz / HZ_PER_KHZ:.0f} kHz",
                ha="center", va="bottom", fontsize="x-small")
    top = max([m.mode.frequency_hz for m in result.modes], default=f_khz[-1] * HZ_PER_KHZ)
    ax.set_xlim(0.0, min(f_khz[-1], 2.0 * top / HZ_PER_KHZ))
    ax.set_ylim(1e-4, 5.0)
    ax.set_xlabel("frequency [kHz]")
    ax.set_ylabel("amplitude (normalised)")
    ax.set_title("free response spectrum, identified air-bearing modes", pad=28)
    ax.legend(loc="lower left", fontsize="small")
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    paths.append(out / "tap_spectrum.png")
    fig.savefig(paths[1])
    return paths
