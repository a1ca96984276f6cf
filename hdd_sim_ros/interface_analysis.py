"""The head-disk interface of a coupled op-shock run, read from its bag: histories, failure, plots.

What a drive engineer reads off a run (reference sections 3.3.1-3.3.2, Figs. 3.3-3.7, 3.12,
3.15): the disk's displacement at the slider, the slider's displacement relative to it, the
absolute and relative pitch, the minimum clearance (and where on the slider it is), the film's
net force and its positive and sub-ambient parts, and the dimple force and separation.

Failure (reference 3.3.2): the interface fails when the minimum clearance reaches the failure
gap (0 by default). The mechanism is

* ``head-slap`` when the net air-bearing force fell below zero before that contact (the film
  pulled the slider back onto the disk; Fig. 3.12);
* ``crush`` when the net force stayed positive up to contact (the shock's inertia load
  overcame a stiff film; Fig. 3.15).

Topics (suffixes; any namespace): ``air_bearing/attitude`` (JointState: fh, pitch, roll
relative to the disk, min_gap), ``air_bearing/clearance`` (PointStamped: x, y on the slider,
z the minimum clearance), ``air_bearing/force`` (WrenchStamped: force.z, torque.y pitch,
torque.x roll), ``air_bearing/force_parts`` (JointState effort: positive, negative, net),
``structure/displacement`` and ``structure/dimple`` (JointState). All SI; times in s.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hdd_sim_ros.bag.reader import open_bag
from hdd_sim_ros.units import M_PER_MM, M_PER_NM, NS_PER_S, RAD_PER_URAD, S_PER_MS

__all__ = ["InterfaceHistories", "Failure", "read_interface", "interface_summary", "find_failure",
           "interface_lines", "relative_pitch_spectrum", "write_interface_plots"]

SUFFIXES = {
    "attitude": "/air_bearing/attitude",
    "clearance": "/air_bearing/clearance",
    "force": "/air_bearing/force",
    "parts": "/air_bearing/force_parts",
    "structure": "/structure/displacement",
    "dimple": "/structure/dimple",
}


@dataclass
class InterfaceHistories:
    """Time histories of the interface (each a dict name -> (t_s, values) in SI)."""

    attitude: dict
    clearance: dict
    force: dict
    parts: dict
    structure: dict
    dimple: dict

    @property
    def coupled(self) -> bool:
        """True when the bag holds a two-way coupled film (its clearance topic)."""
        return "min" in self.clearance


@dataclass(frozen=True)
class Failure:
    """First contact: time (s), where on the slider (m), the clearance reached (m), and the
    mechanism (``head-slap`` or ``crush``, module docstring); ``negative_force_time_s`` the
    first time the net film force was below zero before contact (None: it never was)."""

    time_s: float
    x_m: float
    y_m: float
    clearance_m: float
    mechanism: str
    negative_force_time_s: float | None


def _series(store: dict, key: str, t_ns: int, value: float) -> None:
    times, values = store.setdefault(key, ([], []))
    times.append(t_ns)
    values.append(float(value))


def _arrays(store: dict) -> dict:
    out = {}
    for key, (times, values) in store.items():
        t = np.asarray(times, dtype=np.int64)
        order = np.argsort(t, kind="stable")
        out[key] = (t[order] / NS_PER_S, np.asarray(values, float)[order])
    return out


def _stamp_ns(stamp) -> int:
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def read_interface(bag_path, namespace: str | None = None) -> InterfaceHistories:
    """The interface histories of a bag (empty dicts for topics it does not hold)."""
    bag = open_bag(bag_path)
    prefix = None if namespace is None else "/" + namespace.strip("/")
    chosen = {}
    for role, suffix in SUFFIXES.items():
        names = [n for n in bag.topics if n.endswith(suffix) and (prefix is None or n.startswith(prefix + "/"))]
        if names:
            chosen[sorted(names)[0]] = role
    stores = {role: {} for role in SUFFIXES}
    for topic, _type, _t, msg in bag.messages(sorted(chosen)):
        role = chosen[topic]
        store = stores[role]
        t_ns = _stamp_ns(msg.header.stamp)
        if role == "clearance":
            for key, value in (("min", msg.point.z), ("x", msg.point.x), ("y", msg.point.y)):
                _series(store, key, t_ns, value)
        elif role == "force":
            w = msg.wrench
            for key, value in (("net", w.force.z), ("pitch_moment", w.torque.y), ("roll_moment", w.torque.x)):
                _series(store, key, t_ns, value)
        elif role in ("parts", "dimple"):
            for name, value in zip(msg.name, msg.effort):
                _series(store, name, t_ns, value)
            if role == "dimple":
                for name, value in zip(msg.name, msg.position):
                    _series(store, f"{name}_position", t_ns, value)
        else:
            for name, value in zip(msg.name, msg.position):
                _series(store, name, t_ns, value)
            for name, value in zip(msg.name, msg.velocity):
                _series(store, f"{name}_rate", t_ns, value)
    return InterfaceHistories(*(_arrays(stores[role]) for role in SUFFIXES))


def find_failure(h: InterfaceHistories, failure_gap_m: float = 0.0) -> Failure | None:
    """The first time the minimum clearance reaches ``failure_gap_m``, classified (module
    docstring); None if it never does (or the bag has no clearance)."""
    if "min" not in h.clearance:
        return None
    t, c = h.clearance["min"]
    hit = np.flatnonzero(c <= failure_gap_m)
    if not hit.size:
        return None
    k = int(hit[0])
    negative = None
    if "net" in h.force:
        tf, f = h.force["net"]
        below = np.flatnonzero((f < 0.0) & (tf <= t[k]))
        negative = float(tf[below[0]]) if below.size else None
    mechanism = "head-slap" if negative is not None else "crush"
    return Failure(float(t[k]), float(h.clearance["x"][1][k]), float(h.clearance["y"][1][k]), float(c[k]),
                   mechanism, negative)


def relative_pitch_spectrum(h: InterfaceHistories, modes=(), peaks: int = 3):
    """FFT amplitude of the relative pitch (Figs. 3.8-3.11): (f_hz, amplitude_rad, peaks), the
    peaks a list of {frequency_hz, amplitude_urad, nearest_mode_hz, nearest_mode} (the nearest
    of ``modes``: (frequency_hz, label) pairs, e.g. of ``hdd-sim modes``)."""
    if "pitch" not in h.attitude:
        return np.empty(0), np.empty(0), []
    t, p = h.attitude["pitch"]
    if t.size < 8:
        return np.empty(0), np.empty(0), []
    dt = float(np.median(np.diff(t)))
    grid = np.arange(t[0], t[-1], dt)     # uniform samples (the step may have been cut near contact)
    x = np.interp(grid, t, p)
    x = x - x.mean()
    amp = 2.0 * np.abs(np.fft.rfft(x * np.hanning(x.size))) / (0.5 * x.size)
    f = np.fft.rfftfreq(x.size, dt)
    interior = np.flatnonzero((amp[1:-1] > amp[:-2]) & (amp[1:-1] >= amp[2:])) + 1
    top = interior[np.argsort(amp[interior])[::-1][:peaks]]
    modes = list(modes)
    freqs = np.array([m[0] for m in modes], float)
    out = []
    for i in sorted(top, key=lambda i: f[i]):
        k = int(np.argmin(np.abs(freqs - f[i]))) if modes else None
        out.append({"frequency_hz": float(f[i]), "amplitude_urad": float(amp[i] / RAD_PER_URAD),
                    "nearest_mode_hz": None if k is None else float(freqs[k]),
                    "nearest_mode": None if k is None else str(modes[k][1])})
    return f, amp, out


def drive_modes_of_run(bag_path, count: int = 30) -> list:
    """(frequency_hz, label) of the structural modes of the drive a run used (its
    ``scenario.yaml`` beside the bag folder, ``structural_integrator.model: drive``), as
    ``hdd-sim modes`` lists them; empty for other structures or without the scenario."""
    import json

    from hdd_sim_ros.core.config import load_yaml
    scenario = Path(bag_path).parent / "scenario.yaml"
    if not scenario.exists():
        return []
    section = (load_yaml(scenario.read_text()) or {}).get("structural_integrator", {}).get("ros__parameters", {})
    if section.get("model") != "drive":
        return []
    from hdd_sim_ros.cli.modes import run_modes
    from hdd_sim_ros.participants.drive_outputs import DEFAULT_DRIVE, resolve_drive_path
    sets = [f"{k.removeprefix('drive.')}={json.dumps(v)}" for k, v in section.items() if k.startswith("drive.")]
    path = resolve_drive_path(section.get("drive_path") or DEFAULT_DRIVE)
    result = run_modes(path, section.get("drive_model", "full"), sets, count)
    return [(m["freq_hz"], f"{m['component']} {m['label']}") for m in result["modes"]]


def interface_summary(bag_path, failure_gap_nm: float = 0.0, namespace: str | None = None) -> dict | None:
    """JSON-ready summary of the interface of a bag, None without a coupled film: the minimum
    clearance (nm) with its time (ms) and place (mm), the steady clearance, the extreme net
    film force, the dimple's largest separation and the failure (or None)."""
    h = read_interface(bag_path, namespace)
    if not h.coupled:
        return None
    t, c = h.clearance["min"]
    k = int(np.argmin(c))
    out = {"steady_clearance_nm": float(c[0] / M_PER_NM), "min_clearance_nm": float(c[k] / M_PER_NM),
           "min_clearance_time_ms": float(t[k] / S_PER_MS),
           "min_clearance_xy_mm": [float(h.clearance["x"][1][k] / M_PER_MM), float(h.clearance["y"][1][k] / M_PER_MM)]}
    if "net" in h.force:
        f = h.force["net"][1]
        out["net_force_n"] = {"min": float(f.min()), "max": float(f.max())}
    if "dimple_position" in h.dimple:
        s = h.dimple["dimple_position"][1]
        out["dimple_max_separation_um"] = float(s.max() * 1e6)
        out["dimple_opened"] = bool(s.max() > 0.0)
    failure = find_failure(h, failure_gap_nm * M_PER_NM)
    out["failure"] = None if failure is None else {
        "time_ms": failure.time_s / S_PER_MS, "x_mm": failure.x_m / M_PER_MM, "y_mm": failure.y_m / M_PER_MM,
        "mechanism": failure.mechanism,
        "negative_force_time_ms": None if failure.negative_force_time_s is None
        else failure.negative_force_time_s / S_PER_MS}
    return out


def _figure(rows: int):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(8.0, 2.6 * rows + 0.8), dpi=110)
    FigureCanvasAgg(fig)
    return fig, [fig.add_subplot(rows, 1, i + 1) for i in range(rows)]


def _plot(ax, series, scale, title, ylabel, last):
    for label, (t, v) in series.items():
        ax.plot(t / S_PER_MS, v / scale, label=label, linewidth=1.0)
    ax.set_title(title)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if len(series) > 1:
        ax.legend(fontsize="small")
    if last:
        ax.set_xlabel("simulation time [ms]")


def write_interface_plots(bag_path, out_dir, failure_gap_nm: float = 0.0, modes=(),
                          namespace: str | None = None) -> list[Path]:
    """``interface.png`` (disk displacement at the slider, relative displacement, relative and
    absolute pitch, minimum clearance, film force and its parts: Figs. 3.3-3.7, 3.12) and
    ``pitch_spectrum.png`` (FFT of the relative pitch, peaks labelled with the nearest of
    ``modes``, (frequency_hz, label) pairs: Figs. 3.8-3.11); nothing without a coupled film."""
    h = read_interface(bag_path, namespace)
    if not h.coupled:
        return []
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    s = h.structure
    panels = []
    disk = s.get("disk_at_slider_w") or s.get("disk_at_slider")
    slider = s.get("slider_uz") or s.get("slider")
    if disk is not None:
        panels.append(({"disk at the slider": disk}, 1e-6, "Disk displacement at the slider (Fig. 3.3)", "[um]"))
    if disk is not None and slider is not None:
        panels.append(({"slider - disk": (slider[0], slider[1] - disk[1])}, 1e-6,
                       "Relative displacement (Fig. 3.4)", "[um]"))
    pitch = {"relative": h.attitude["pitch"]} if "pitch" in h.attitude else {}
    if "slider_ry" in s:
        pitch["absolute (slider ry)"] = s["slider_ry"]
    if pitch:
        panels.append((pitch, RAD_PER_URAD, "Pitch (Figs. 3.5-3.6)", "[urad]"))
    panels.append(({"minimum clearance": h.clearance["min"]}, M_PER_NM, "Minimum clearance (Fig. 3.7)", "[nm]"))
    force = {"net": h.force["net"]} if "net" in h.force else {}
    force.update({k: v for k, v in h.parts.items() if k in ("positive", "negative")})
    if force:
        panels.append((force, 1e-3, "Air-bearing force (Fig. 3.12(3))", "[mN]"))
    if "dimple" in h.dimple:
        panels.append(({"dimple": h.dimple["dimple"], "limiter": h.dimple.get("limiter", h.dimple["dimple"])},
                       1e-3, "Dimple and limiter force", "[mN]"))
    fig, axes = _figure(len(panels))
    for i, (ax, (series, scale, title, ylabel)) in enumerate(zip(axes, panels)):
        _plot(ax, series, scale, title, ylabel, i == len(panels) - 1)
    failure = find_failure(h, failure_gap_nm * M_PER_NM)
    if failure is not None:
        for ax in axes:
            ax.axvline(failure.time_s / S_PER_MS, color="red", linewidth=0.8, linestyle="--")
        axes[0].set_title(axes[0].get_title() + f"  [failure: {failure.mechanism} at {failure.time_s / S_PER_MS:.4f} ms]")
    fig.tight_layout()
    written = [out / "interface.png"]
    fig.savefig(written[0], format="png")
    f, amp, peaks = relative_pitch_spectrum(h, modes)
    if f.size:
        fig, (ax,) = _figure(1)
        band = f <= min(20e3, f[-1])
        ax.plot(f[band] / 1e3, amp[band] / RAD_PER_URAD, linewidth=1.0)
        for p in peaks:
            label = f"{p['frequency_hz']:.0f} Hz" + (f"\n({p['nearest_mode']}, {p['nearest_mode_hz']:.0f} Hz)"
                                                    if p["nearest_mode_hz"] is not None else "")
            ax.annotate(label, (p["frequency_hz"] / 1e3, p["amplitude_urad"]), fontsize="small")
        ax.set_title("FFT of the relative pitch (Figs. 3.8-3.11)")
        ax.set_xlabel("frequency [kHz]")
        ax.set_ylabel("amplitude [urad]")
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        written.append(out / "pitch_spectrum.png")
        fig.savefig(written[-1], format="png")
    return written


def interface_lines(summary: dict) -> str:
    """The human-readable lines of an :func:`interface_summary`."""
    x, y = summary["min_clearance_xy_mm"]
    lines = [f"  minimum clearance {summary['min_clearance_nm']:.3f} nm at {summary['min_clearance_time_ms']:.4f} ms, "
             f"(x, y) = ({x:.3f}, {y:.3f}) mm (steady {summary['steady_clearance_nm']:.3f} nm)"]
    if "net_force_n" in summary:
        f = summary["net_force_n"]
        lines.append(f"  net air-bearing force {f['min'] * 1e3:.3f} .. {f['max'] * 1e3:.3f} mN")
    if "dimple_max_separation_um" in summary:
        lines.append(f"  dimple {'opened' if summary['dimple_opened'] else 'stayed closed'} "
                     f"(largest separation {summary['dimple_max_separation_um']:.3f} um)")
    failure = summary.get("failure")
    lines.append("  no failure" if failure is None else
                 f"  FAILURE: {failure['mechanism']} at {failure['time_ms']:.4f} ms, (x, y) = "
                 f"({failure['x_mm']:.3f}, {failure['y_mm']:.3f}) mm")
    return "\n".join(lines)
