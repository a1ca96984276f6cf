"""Air-bearing solver participant: the slider's steady flying attitude, served in lockstep.

Owns a slider design (``slider``: a YAML of config/sliders/, or ``cml_dir``: a CML Air
rail.dat + run.dat folder; ``set.<key>`` entries override design values exactly like
``hdd-sim steady --set``) and the Reynolds solver of core/airbearing/. In ``steady`` mode it
solves the flying attitude at its first step (heavy work happens once, not in the
constructor, so that validating a scenario stays cheap) and from then on reports it.

Per iteration it publishes ``lockstep/data/air_bearing_solver`` = [fh (m), pitch (rad),
roll (rad), minimum gap (m), air-bearing + interfacial load (N)]; on commit:

* ``air_bearing/attitude`` (sensor_msgs/JointState): names ``fh``, ``pitch``, ``roll``,
  ``min_gap``, positions in m and rad;
* ``air_bearing/force`` (geometry_msgs/WrenchStamped): net air-bearing and interfacial force
  along z (N, pushing the slider away from the disk; it balances the preload);
* ``air_bearing/pressure`` (sensor_msgs/Image, 32FC1): the pressure map in Pa, row i = y
  index (toward the OD), column j = x index (leading to trailing edge), published once, on
  the commit of the step that solved it. Its ``header.frame_id`` names the grid extent
  (``slider_L<m>_W<m>``).
"""
import numpy as np
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import Image, JointState

from hdd_sim_ros.lockstep.participant import Result
from hdd_sim_ros.lockstep.protocol import stamp
from hdd_sim_ros.scenario import Field, Schema, ScenarioError

MODES = ("steady",)

SCHEMA = Schema("air_bearing_solver", (
    Field("slider", "str", "", doc="slider design YAML (config/sliders/)"),
    Field("cml_dir", "str", "", doc="folder with a CML Air rail.dat and run.dat (instead of slider)"),
    Field("mode", "str", "steady", choices=MODES),
), open_prefixes=("set.",))

TOPICS = (("air_bearing/attitude", JointState), ("air_bearing/force", WrenchStamped),
          ("air_bearing/pressure", Image))


def load_case(cfg):
    """The SliderCase a checked ``air_bearing_solver`` section names."""
    from hdd_sim_ros.core.airbearing.steady.fly import load_case as load
    overrides = {k.removeprefix("set."): v for k, v in cfg.items() if k.startswith("set.")}
    try:
        return load(cfg["slider"], cfg["cml_dir"], overrides)
    except (ValueError, OSError) as exc:
        raise ScenarioError(f"air_bearing_solver: {exc}") from None


def pressure_image(result, t_ns):
    """sensor_msgs/Image (32FC1) of the pressure map in Pa."""
    p = np.ascontiguousarray(result.pressure_pa, dtype="<f4")
    msg = Image()
    msg.header.stamp = stamp(t_ns)
    msg.header.frame_id = f"slider_L{result.x_m[-1]:.6g}_W{result.y_m[-1]:.6g}"
    msg.height, msg.width = p.shape
    msg.encoding = "32FC1"
    msg.is_bigendian = 0
    msg.step = 4 * p.shape[1]
    msg.data = p.tobytes()
    return msg


class AirBearingParticipant:
    """Steady air-bearing participant (see module docstring)."""

    name = "air_bearing_solver"
    inputs = {}
    fields = ("fh_m", "pitch_rad", "roll_rad", "min_gap_m", "load_n")

    def __init__(self, params):
        self.cfg = SCHEMA.parse(params)
        self.case = load_case(self.cfg)
        self.result = None
        self._fresh = False

    @staticmethod
    def topics():
        """(topic, type) of every output, known before anything is solved."""
        return TOPICS

    def compute(self, tick, inputs):
        if self.result is None:
            from hdd_sim_ros.core.airbearing.steady.fly import fly_case
            self.result = fly_case(self.case)
            if not self.result.converged:
                raise RuntimeError(f"flying attitude not converged: {self.result.message}")
            self._fresh = True
        r = self.result
        return Result((r.fh_m, r.pitch_rad, r.roll_rad, r.min_gap_m, r.load_n))

    def commit(self):
        pass

    def outputs(self, t_ns):
        r = self.result
        if r is None:
            return []
        attitude = JointState()
        attitude.header.stamp = stamp(t_ns)
        attitude.name = ["fh", "pitch", "roll", "min_gap"]
        attitude.position = [float(r.fh_m), float(r.pitch_rad), float(r.roll_rad), float(r.min_gap_m)]
        force = WrenchStamped()
        force.header.stamp = stamp(t_ns)
        force.wrench.force.z = float(r.load_n)
        out = [("air_bearing/attitude", attitude), ("air_bearing/force", force)]
        if self._fresh:
            self._fresh = False
            out.append(("air_bearing/pressure", pressure_image(r, t_ns)))
        return out
