"""Post-run analysis of a recorded simulation bag: time histories and a summary.

Topics are found by suffix, so any namespace prefix works
(``/hdd_123/structure/displacement``); pass ``namespace=`` when a bag holds
several simulated drives. Conventions (all SI; stamps are simulation time):

=============================  ====================================  ==========================
suffix                         type                                  quantity
=============================  ====================================  ==========================
``/clock``                     rosgraph_msgs/msg/Clock               t = 0 once, then per step
``/shock/acceleration``        geometry_msgs/msg/AccelStamped        ``accel.linear.z``, m/s^2
``/structure/displacement``    sensor_msgs/msg/JointState            ``position`` m per DOF
``/ramp/displacement``         sensor_msgs/msg/JointState            ``position`` m per DOF
``/ramp/top/contact_force``    geometry_msgs/msg/WrenchStamped       ``wrench.force.z``, N
``/ramp/bottom/contact_force`` geometry_msgs/msg/WrenchStamped       ``wrench.force.z``, N
``/clearance`` (optional)      sensor_msgs/msg/JointState            ``position``, m
``/lockstep/tick``             std_msgs/msg/Int64MultiArray          [step, iteration, t_ns, ..]
``/lockstep/report``           diagnostic_msgs/msg/DiagnosticStatus  handshake replies
=============================  ====================================  ==========================
"""
from __future__ import annotations

import logging
from collections import defaultdict
from pathlib import Path

import numpy as np

from hdd_sim_ros.bag.reader import open_bag
from hdd_sim_ros.units import NS_PER_S, m_s2_to_g, ns_to_s

LOG = logging.getLogger(__name__)

ROLES = {
    "clock": ("/clock", "rosgraph_msgs/msg/Clock"),
    "shock": ("/shock/acceleration", "geometry_msgs/msg/AccelStamped"),
    "structure": ("/structure/displacement", "sensor_msgs/msg/JointState"),
    "ramp": ("/ramp/displacement", "sensor_msgs/msg/JointState"),
    "force_top": ("/ramp/top/contact_force", "geometry_msgs/msg/WrenchStamped"),
    "force_bottom": ("/ramp/bottom/contact_force", "geometry_msgs/msg/WrenchStamped"),
    "clearance": ("/clearance", "sensor_msgs/msg/JointState"),
    "tick": ("/lockstep/tick", "std_msgs/msg/Int64MultiArray"),
    "report": ("/lockstep/report", "diagnostic_msgs/msg/DiagnosticStatus"),
}
"""Analysis role -> (topic suffix, message type)."""

ZERO_REL_TOL = 1e-9
"""A shock sample counts as zero when |a| <= ZERO_REL_TOL * max|a| (rounding of sin(pi))."""

class AnalysisError(ValueError):
    """A bag cannot be analysed as asked (e.g. ambiguous topics)."""


def _stamp_ns(stamp) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _select_topics(topics: dict[str, str], namespace: str | None, bag) -> dict[str, str]:
    """Role -> topic name for the roles present in the bag."""
    prefix = None if namespace is None else "/" + namespace.strip("/")
    chosen: dict[str, str] = {}
    for role, (suffix, msgtype) in ROLES.items():
        found = [
            name for name in topics
            if (name == suffix or name.endswith(suffix))
            and (prefix is None or name.startswith(prefix + "/")
                 or (role == "clock" and name == "/clock"))
        ]
        if role == "clearance":   # the coupled film's clearance point is read by interface_analysis
            found = [name for name in found if not name.endswith("/air_bearing/clearance")]
        typed = [name for name in found if topics[name] == msgtype]
        for name in sorted(set(found) - set(typed)):
            LOG.warning("bag %s: topic %s has type %s, expected %s for %s; ignored",
                        bag, name, topics[name], msgtype, suffix)
        if role == "clock" and len(typed) > 1:
            namespaced = [n for n in typed if n != "/clock"]
            typed = namespaced if prefix is not None and len(namespaced) == 1 else (
                ["/clock"] if "/clock" in typed else typed)
        if len(typed) > 1:
            raise AnalysisError(
                f"bag {bag!s} has several {suffix} topics {sorted(typed)}: pass namespace= "
                "(e.g. namespace='/hdd_1') to analyse one drive"
            )
        if typed:
            chosen[role] = typed[0]
    return chosen


class _Scan:
    """Everything one pass over the bag collects."""

    def __init__(self) -> None:
        self.clock_ns: list[int] = []
        self.series: dict[str, tuple[list[int], list[float]]] = defaultdict(lambda: ([], []))
        self.groups: dict[str, str] = {}  # history key -> role
        self.ticks: list[tuple[int, int]] = []
        self.reports = 0
        self.report_levels: dict[int, int] = defaultdict(int)

    def add(self, key: str, role: str, t_ns: int, value: float) -> None:
        times, values = self.series[key]
        times.append(t_ns)
        values.append(float(value))
        self.groups[key] = role


def _joint_state(scan: _Scan, role: str, prefix: str, msg) -> None:
    t_ns = _stamp_ns(msg.header.stamp)
    for name, value in zip(msg.name, msg.position):
        scan.add(f"{prefix}/{name}", role, t_ns, value)
    if role == "structure":
        for name, value in zip(msg.name, msg.velocity):
            scan.add(f"structure_velocity/{name}", "structure_velocity", t_ns, value)


def _scan(bag_path, namespace: str | None):
    bag = open_bag(bag_path)
    roles = _select_topics(bag.topics, namespace, bag.path)
    by_topic = {topic: role for role, topic in roles.items()}
    scan = _Scan()
    for topic, _msgtype, _t, msg in bag.messages(sorted(by_topic)):
        role = by_topic[topic]
        if role == "clock":
            scan.clock_ns.append(_stamp_ns(msg.clock))
        elif role == "shock":
            scan.add("shock/acceleration", role, _stamp_ns(msg.header.stamp), msg.accel.linear.z)
        elif role in ("structure", "ramp", "clearance"):
            _joint_state(scan, role, role, msg)
        elif role in ("force_top", "force_bottom"):
            side = role.split("_", 1)[1]
            scan.add(f"contact_force/{side}", role, _stamp_ns(msg.header.stamp),
                     msg.wrench.force.z)
        elif role == "tick":
            data = [int(x) for x in msg.data]
            if len(data) >= 2:
                scan.ticks.append((data[0], data[1]))
            else:
                LOG.warning("bag %s: %s message with %d values, expected "
                            "[step, iteration, t_ns, dt_ns, command]; skipped",
                            bag.path, topic, len(data))
        elif role == "report":
            scan.reports += 1
            level = msg.level
            scan.report_levels[int.from_bytes(level, "little") if isinstance(level, bytes)
                               else int(level)] += 1
    return bag, roles, scan


def _histories_of(scan: _Scan) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    out = {}
    for key, (times, values) in scan.series.items():
        t = np.asarray(times, dtype=np.int64)
        order = np.argsort(t, kind="stable")
        out[key] = (t[order] / NS_PER_S, np.asarray(values, dtype=float)[order])
    return out


def histories(bag_path, *, namespace: str | None = None) -> dict:
    """Time histories of the simulated quantities in a bag.

    Parameters
    ----------
    bag_path : str or os.PathLike
        Bag folder.
    namespace : str, optional
        Only topics under this namespace (e.g. ``"/hdd_1"``); needed when the
        bag holds several drives.

    Returns
    -------
    dict
        Key -> ``(t_s, values)``: simulation time in s (from the message
        header stamps, sorted) and values in SI units. Keys:
        ``structure/<dof>`` (m), ``structure_velocity/<dof>`` (m/s),
        ``ramp/<dof>`` (m), ``contact_force/top`` and ``contact_force/bottom``
        (N, on the disk along z), ``shock/acceleration`` (m/s^2 along +z),
        ``clearance/<name>`` (m).

    Raises
    ------
    hdd_sim_ros.bag.reader.BagReadError
        The bag is missing or unreadable.
    AnalysisError
        Topics are ambiguous without ``namespace``.
    """
    _, _, scan = _scan(bag_path, namespace)
    return _histories_of(scan)


def _peak(t: np.ndarray, v: np.ndarray) -> tuple[float, float]:
    """(signed value with the largest magnitude, its first time)."""
    idx = int(np.argmax(np.abs(v)))
    return float(v[idx]), float(t[idx])


def _pulse_duration(t: np.ndarray, v: np.ndarray) -> float:
    """Support of the nonzero part of a sampled signal, in s.

    From the last zero sample before the first nonzero one to the first zero
    sample after the last nonzero one (or the first/last nonzero sample at the
    ends of the record): for a pulse sampled with zeros at its ends (a half-sine
    of duration T from t0) this is exactly T.
    """
    scale = float(np.max(np.abs(v))) if v.size else 0.0
    if scale == 0.0:
        return 0.0
    nonzero = np.flatnonzero(np.abs(v) > ZERO_REL_TOL * scale)
    first, last = int(nonzero[0]), int(nonzero[-1])
    start = t[first - 1] if first > 0 else t[first]
    end = t[last + 1] if last + 1 < t.size else t[last]
    return float(end - start)


def summarize(bag_path, *, namespace: str | None = None) -> dict:
    """Summary of a simulation run from its bag (JSON-serialisable).

    Parameters
    ----------
    bag_path : str or os.PathLike
        Bag folder.
    namespace : str, optional
        Only topics under this namespace; needed when several drives share a bag.

    Returns
    -------
    dict
        - ``bag``: the bag path (str).
        - ``steps``: /clock messages after the first (the t = 0 one); None without /clock.
        - ``sim_time_s``: last /clock time, s; None without /clock.
        - ``topics``: {name: {"type": msgtype, "count": messages}}.
        - ``peaks``: {dof: peak |displacement|, m} over the structure and ramp
          displacement topics (a ramp DOF named like a structure DOF is keyed
          ``ramp/<dof>``); angles and slopes (:func:`is_angle`) go to ``peaks_rad``.
        - ``peak_times_s``: {dof: simulation time of that peak, s} (first occurrence).
        - ``shock``: {"peak_g": signed acceleration with the largest magnitude, G;
          "peak_time_s": s; "duration_s": support of the nonzero part, s (see
          :func:`_pulse_duration`)}, or None without a shock topic.
        - ``ramp`` (when contact-force topics exist): {side: {"peak_force_n":
          signed force with the largest magnitude, N; "contact_steps": messages
          with nonzero force; "first_contact_s": s or None}}.
        - ``iterations`` (when lockstep ticks exist): {"max", "mean"} of
          iterations per step (max iteration index + 1 over the ticks of a step),
          "steps": steps seen, "reports": lockstep report messages.
        - ``min_clearance_m``, ``min_clearance_time_s`` (when a clearance topic exists).
        - ``interface`` (a two-way coupled film): minimum clearance, where and when, net film
          force range, dimple separation, failure and its mechanism
          (:func:`hdd_sim_ros.interface_analysis.interface_summary`).

    Raises
    ------
    hdd_sim_ros.bag.reader.BagReadError
        The bag is missing or unreadable.
    AnalysisError
        Topics are ambiguous without ``namespace``.
    """
    bag, roles, scan = _scan(bag_path, namespace)
    hist = _histories_of(scan)
    counts = bag.counts
    summary: dict = {
        "bag": str(bag.path),
        "steps": max(0, len(scan.clock_ns) - 1) if "clock" in roles else None,
        "sim_time_s": ns_to_s(scan.clock_ns[-1]) if scan.clock_ns else None,
        "topics": {name: {"type": msgtype, "count": int(counts.get(name, 0))}
                   for name, msgtype in sorted(bag.topics.items())},
    }
    if "clock" not in roles:
        LOG.warning("bag %s has no /clock topic: steps and sim_time_s are None", bag.path)

    peaks: dict[str, float] = {}
    peaks_rad: dict[str, float] = {}
    peak_times: dict[str, float] = {}
    displacement_keys = [k for k in hist if k.startswith("structure/")] + \
        [k for k in hist if k.startswith("ramp/")]
    for key in displacement_keys:
        t, v = hist[key]
        dof = key.split("/", 1)[1]
        if not v.size:
            continue
        name = dof if dof not in peaks else key
        if name != dof:
            LOG.warning("bag %s: DOF %r appears on two displacement topics; the ramp one "
                        "is reported as %r", bag.path, dof, key)
        value, when = _peak(t, v)
        (peaks_rad if is_angle(dof) else peaks)[name] = abs(value)
        peak_times[name] = when
    summary["peaks"] = peaks
    summary["peaks_rad"] = peaks_rad
    summary["peak_times_s"] = peak_times

    if "shock/acceleration" in hist and hist["shock/acceleration"][1].size:
        t, a = hist["shock/acceleration"]
        value, when = _peak(t, a)
        summary["shock"] = {"peak_g": float(m_s2_to_g(value)), "peak_time_s": when,
                            "duration_s": _pulse_duration(t, a)}
    else:
        summary["shock"] = None

    ramp = {}
    for side in ("top", "bottom"):
        if f"force_{side}" not in roles:
            continue
        t, f = hist.get(f"contact_force/{side}", (np.empty(0), np.empty(0)))
        contact = np.abs(f) > 0.0
        ramp[side] = {
            "peak_force_n": _peak(t, f)[0] if f.size else 0.0,
            "contact_steps": int(np.count_nonzero(contact)),
            "first_contact_s": float(t[np.argmax(contact)]) if contact.any() else None,
        }
    if ramp:
        summary["ramp"] = ramp

    if scan.ticks:
        per_step: dict[int, int] = {}
        for step, iteration in scan.ticks:
            per_step[step] = max(per_step.get(step, 0), iteration + 1)
        needed = np.asarray(list(per_step.values()), dtype=float)
        summary["iterations"] = {"max": int(needed.max()), "mean": float(needed.mean()),
                                 "steps": len(per_step), "reports": scan.reports}

    clearances = [(t, v) for key, (t, v) in hist.items()
                  if key.startswith("clearance/") and v.size]
    if clearances:
        best = min(((float(v.min()), float(t[int(np.argmin(v))])) for t, v in clearances))
        summary["min_clearance_m"], summary["min_clearance_time_s"] = best
    from hdd_sim_ros.interface_analysis import interface_summary
    interface = interface_summary(bag_path, namespace=namespace)
    if interface is not None:
        summary["interface"] = interface
    return summary


ANGLE_SUFFIXES = ("_slope", "_rx", "_ry", "_rz", ".rx", ".ry", ".rz", ".wr", ".wt", ".wrt")
"""Name endings of output DOFs that are angles or slopes (rad), not displacements (m)."""


def is_angle(name: str) -> bool:
    """True for a DOF whose history is an angle or slope in rad (see :data:`ANGLE_SUFFIXES`)."""
    return name.endswith(ANGLE_SUFFIXES)


def history_groups(hist: dict) -> dict[str, dict[str, tuple[np.ndarray, np.ndarray]]]:
    """Split :func:`histories` output by group: {group: {name: (t_s, values)}}."""
    groups: dict[str, dict] = defaultdict(dict)
    for key, series in hist.items():
        group, _, name = key.partition("/")
        groups[group][name] = series
    return dict(groups)


def load_summary_source(source, namespace: str | None = None) -> dict:
    """Histories from a bag path, a :func:`summarize` dict, or histories themselves."""
    if isinstance(source, (str, Path)):
        return histories(source, namespace=namespace)
    if isinstance(source, dict) and "bag" in source and "topics" in source:
        return histories(source["bag"], namespace=namespace)
    if isinstance(source, dict) and all(
            isinstance(v, tuple) and len(v) == 2 for v in source.values()):
        return source
    raise AnalysisError(
        f"cannot plot from {type(source).__name__}: pass a bag path, a summarize() result "
        "or a histories() dict"
    )
