"""summarize / histories / write_plots on a synthetic simulation bag."""
import json
import math

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore

from hdd_sim_ros.analysis import AnalysisError, histories, load_summary_source, summarize
from hdd_sim_ros.bag import SplitBagWriter
from hdd_sim_ros.units import STANDARD_GRAVITY_M_S2

TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types
NS = "/hdd_7"
DT_NS = 100_000          # 0.1 ms steps
STEPS = 200              # 20 ms
SHOCK_T0_NS, SHOCK_LEN_NS = 1_000_000, 2_000_000   # half-sine 1 ms .. 3 ms
SHOCK_PEAK_G = -150.0
FORCE_T0_NS, FORCE_LEN_NS = 5_000_000, 1_000_000   # top contact 5 ms .. 6 ms
FORCE_PEAK_N = 0.25
STRUCT_DOFS = {"head_z": (2.0e-6, 250.0), "arm_z": (-0.5e-6, 600.0)}   # amplitude m, f Hz
RAMP_DOFS = {"ramp_top": 1.0e-6, "ramp_bottom": -0.3e-6}


def stamp(t_ns):
    return T["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9)


def header(t_ns):
    return T["std_msgs/msg/Header"](stamp=stamp(t_ns), frame_id="")


def joint_state(t_ns, names, position, velocity=()):
    return T["sensor_msgs/msg/JointState"](
        header=header(t_ns), name=list(names), position=np.asarray(position, dtype=float),
        velocity=np.asarray(velocity, dtype=float), effort=np.zeros(0))


def vec(z):
    return T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=float(z))


def shock_m_s2(t_ns):
    if SHOCK_T0_NS <= t_ns <= SHOCK_T0_NS + SHOCK_LEN_NS:
        phase = math.pi * (t_ns - SHOCK_T0_NS) / SHOCK_LEN_NS
        return SHOCK_PEAK_G * STANDARD_GRAVITY_M_S2 * math.sin(phase)
    return 0.0


def force_n(t_ns):
    if FORCE_T0_NS < t_ns < FORCE_T0_NS + FORCE_LEN_NS:
        return FORCE_PEAK_N * math.sin(math.pi * (t_ns - FORCE_T0_NS) / FORCE_LEN_NS)
    return 0.0


def structure(t_ns):
    t = t_ns / 1e9
    pos = [a * math.sin(2 * math.pi * f * t) for a, f in STRUCT_DOFS.values()]
    vel = [a * 2 * math.pi * f * math.cos(2 * math.pi * f * t) for a, f in STRUCT_DOFS.values()]
    return pos, vel


def ramp(t_ns):
    envelope = math.exp(-(((t_ns - 5.5e6) / 1e6) ** 2))
    return [a * envelope for a in RAMP_DOFS.values()]


def clearance(t_ns):
    return 12e-9 - 4e-9 * math.exp(-(((t_ns - 2.2e6) / 0.5e6) ** 2))


def iterations_needed(step):
    return 3 if step % 50 == 0 else (2 if step % 7 == 0 else 1)


def write_run(path, ns=NS):
    types = {
        "/clock": "rosgraph_msgs/msg/Clock",
        f"{ns}/shock/acceleration": "geometry_msgs/msg/AccelStamped",
        f"{ns}/structure/displacement": "sensor_msgs/msg/JointState",
        f"{ns}/ramp/displacement": "sensor_msgs/msg/JointState",
        f"{ns}/ramp/top/contact_force": "geometry_msgs/msg/WrenchStamped",
        f"{ns}/ramp/bottom/contact_force": "geometry_msgs/msg/WrenchStamped",
        f"{ns}/clearance": "sensor_msgs/msg/JointState",
        f"{ns}/lockstep/tick": "std_msgs/msg/Int64MultiArray",
        f"{ns}/lockstep/report": "diagnostic_msgs/msg/DiagnosticStatus",
    }
    with SplitBagWriter(path, split_max_messages=1000, split_max_wall_s=None) as bag:
        for name, msgtype in types.items():
            bag.add_topic(name, msgtype)

        def put(topic, t_ns, msg):
            bag.write(topic, t_ns, TS.serialize_cdr(msg, types[topic]))

        put("/clock", 0, T["rosgraph_msgs/msg/Clock"](clock=stamp(0)))
        for step in range(1, STEPS + 1):
            t0, t1 = (step - 1) * DT_NS, step * DT_NS
            for it in range(iterations_needed(step)):
                put(f"{ns}/lockstep/tick", t0, T["std_msgs/msg/Int64MultiArray"](
                    layout=T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0),
                    data=np.array([step, it, t1, DT_NS, 0], dtype=np.int64)))
                put(f"{ns}/lockstep/report", t0, T["diagnostic_msgs/msg/DiagnosticStatus"](
                    level=0, name="structure", message="converged", hardware_id="", values=[]))
            put(f"{ns}/shock/acceleration", t1, T["geometry_msgs/msg/AccelStamped"](
                header=header(t1), accel=T["geometry_msgs/msg/Accel"](
                    linear=vec(shock_m_s2(t1)), angular=vec(0.0))))
            pos, vel = structure(t1)
            put(f"{ns}/structure/displacement", t1, joint_state(t1, STRUCT_DOFS, pos, vel))
            put(f"{ns}/ramp/displacement", t1, joint_state(t1, RAMP_DOFS, ramp(t1)))
            for side, value in (("top", force_n(t1)), ("bottom", 0.0)):
                put(f"{ns}/ramp/{side}/contact_force", t1, T["geometry_msgs/msg/WrenchStamped"](
                    header=header(t1), wrench=T["geometry_msgs/msg/Wrench"](
                        force=vec(value), torque=vec(0.0))))
            put(f"{ns}/clearance", t1, joint_state(t1, ["min_clearance"], [clearance(t1)]))
            put("/clock", t1, T["rosgraph_msgs/msg/Clock"](clock=stamp(t1)))


STEP_TIMES_NS = [k * DT_NS for k in range(1, STEPS + 1)]


@pytest.fixture(scope="module")
def run_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("analysis") / "run"
    write_run(path)
    return path


@pytest.fixture(scope="module")
def summary(run_bag):
    return summarize(run_bag)


def test_steps_count_clock_messages_after_the_first_and_sim_time_is_the_last(summary):
    assert summary["steps"] == STEPS
    assert summary["sim_time_s"] == pytest.approx(STEPS * DT_NS / 1e9, abs=1e-15)


def test_peaks_are_the_exact_extremes_of_the_synthetic_histories(summary):
    expected, expected_t = {}, {}
    for i, dof in enumerate(STRUCT_DOFS):
        values = [abs(structure(t)[0][i]) for t in STEP_TIMES_NS]
        expected[dof] = max(values)
        expected_t[dof] = STEP_TIMES_NS[values.index(max(values))] / 1e9
    for i, dof in enumerate(RAMP_DOFS):
        values = [abs(ramp(t)[i]) for t in STEP_TIMES_NS]
        expected[dof] = max(values)
        expected_t[dof] = STEP_TIMES_NS[values.index(max(values))] / 1e9
    assert summary["peaks"] == expected
    assert summary["peak_times_s"] == expected_t


def test_shock_peak_is_signed_in_g_and_duration_is_the_half_sine_length(summary):
    shock = summary["shock"]
    assert shock["peak_g"] == pytest.approx(SHOCK_PEAK_G, rel=1e-12)
    assert shock["peak_time_s"] == pytest.approx((SHOCK_T0_NS + SHOCK_LEN_NS / 2) / 1e9)
    assert shock["duration_s"] == pytest.approx(SHOCK_LEN_NS / 1e9, rel=1e-12)


def test_ramp_contact_reports_peak_force_steps_and_first_contact(summary):
    top = summary["ramp"]["top"]
    in_contact = [t for t in STEP_TIMES_NS if force_n(t) != 0.0]
    assert top["peak_force_n"] == max(force_n(t) for t in STEP_TIMES_NS)
    assert top["contact_steps"] == len(in_contact) == 9
    assert top["first_contact_s"] == in_contact[0] / 1e9
    assert summary["ramp"]["bottom"] == {"peak_force_n": 0.0, "contact_steps": 0,
                                         "first_contact_s": None}


def test_iterations_are_max_and_mean_of_iterations_per_step(summary):
    needed = [iterations_needed(s) for s in range(1, STEPS + 1)]
    assert summary["iterations"]["max"] == 3
    assert summary["iterations"]["mean"] == pytest.approx(sum(needed) / STEPS)
    assert summary["iterations"]["steps"] == STEPS


def test_min_clearance_is_the_minimum_of_the_clearance_topic(summary):
    assert summary["min_clearance_m"] == min(clearance(t) for t in STEP_TIMES_NS)


def test_topics_list_types_and_counts(summary):
    topics = summary["topics"]
    assert topics["/clock"] == {"type": "rosgraph_msgs/msg/Clock", "count": STEPS + 1}
    assert topics[f"{NS}/structure/displacement"]["count"] == STEPS
    assert len(topics) == 9


def test_summary_is_json_serialisable(summary, run_bag):
    again = json.loads(json.dumps(summary))
    assert again == summary
    assert again["bag"] == str(run_bag)


def test_histories_reproduce_the_written_series(run_bag):
    hist = histories(run_bag)
    t, head = hist["structure/head_z"]
    assert np.array_equal(t, np.asarray(STEP_TIMES_NS) / 1e9)
    assert np.array_equal(head, [structure(x)[0][0] for x in STEP_TIMES_NS])
    assert np.array_equal(hist["structure_velocity/arm_z"][1],
                          [structure(x)[1][1] for x in STEP_TIMES_NS])
    assert np.array_equal(hist["contact_force/top"][1], [force_n(x) for x in STEP_TIMES_NS])
    assert np.array_equal(hist["shock/acceleration"][1], [shock_m_s2(x) for x in STEP_TIMES_NS])
    assert set(hist) >= {"ramp/ramp_top", "ramp/ramp_bottom", "clearance/min_clearance",
                         "contact_force/bottom"}


@pytest.mark.slow
def test_write_plots_writes_one_nonempty_png_per_group(run_bag, summary, tmp_path):
    from hdd_sim_ros.plots import write_plots   # matplotlib: imported by the plotting tests only
    paths = write_plots(run_bag, tmp_path / "plots")
    assert [p.name for p in paths] == ["structure_displacement.png", "ramp.png",
                                       "shock_acceleration.png", "clearance.png"]
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


@pytest.mark.slow
def test_plots_accept_a_summary_or_histories_as_source(run_bag, summary, tmp_path):
    from hdd_sim_ros.plots import write_plots
    hist = histories(run_bag)
    assert set(load_summary_source(summary)) == set(hist)
    assert load_summary_source(hist) is hist
    only_shock = {"shock/acceleration": hist["shock/acceleration"]}
    assert [p.name for p in write_plots(only_shock, tmp_path)] == ["shock_acceleration.png"]
    with pytest.raises(AnalysisError, match="bag path"):
        write_plots(42, tmp_path)


def test_two_drives_in_one_bag_need_a_namespace(tmp_path):
    path = tmp_path / "two"
    with SplitBagWriter(path) as bag:
        for ns in ("/hdd_1", "/hdd_2"):
            bag.add_topic(f"{ns}/structure/displacement", "sensor_msgs/msg/JointState")
        bag.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        bag.write("/hdd_2/structure/displacement", 0, TS.serialize_cdr(
            joint_state(0, ["x"], [3e-6]), "sensor_msgs/msg/JointState"))
    with pytest.raises(AnalysisError, match="namespace"):
        summarize(path)
    assert summarize(path, namespace="hdd_2")["peaks"] == {"x": 3e-6}
    assert summarize(path, namespace="/hdd_1")["peaks"] == {}
    assert summarize(path, namespace="/hdd_1")["steps"] == 0
