"""Ramp contact monitor participant: top and bottom load/unload ramps at the disk edge.

Owns the ramp models (``none``, ``rigid``, ``deformable`` with its own mass-spring dynamics
under the same base excitation) and the contact law of core/contact/ramp.py. Each iteration it takes
the structure's predicted disk displacement and compliance at the ramp DOF, solves the
contact exactly, and publishes ``lockstep/data/ramp_contact_monitor`` = [force on the disk (N), impulsive
flag]. If that force differs from the one the structure used, it reports ``again``: the
structure re-solves with the force (the two-pass scheme of dissertation Fig. 4.4).
On commit: ``ramp/top/contact_force``, ``ramp/bottom/contact_force``
(geometry_msgs/WrenchStamped, force on the disk along z, N) and ``ramp/displacement``
(sensor_msgs/JointState, ramp_top / ramp_bottom in m).
"""
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState

from hdd_sim_ros.core.contact import ramp
from hdd_sim_ros.lockstep.participant import Result
from hdd_sim_ros.lockstep.protocol import stamp
from hdd_sim_ros.scenario import Field, Schema
from hdd_sim_ros.units import M_PER_UM

MODELS = tuple(sorted(ramp.RAMP_MODELS))

SCHEMA = Schema("ramp_contact_monitor", (
    Field("top", "str", "rigid", choices=MODELS, doc="ramp on the slider's side of the disk"),
    Field("bottom", "str", "rigid", choices=MODELS, doc="ramp on the far side of the disk"),
    Field("gap_um", "float", 100.0, minimum=0.0, exclusive_minimum=True),
    Field("scheme", "str", "impulse", choices=tuple(ramp.CONTACT_SCHEMES)),
    Field("ramp_mass_mg", "float", ramp.DeformableRamp.DEFAULT_MASS_KG * 1e6, minimum=0.0, exclusive_minimum=True),
    Field("ramp_frequency_hz", "float", ramp.DeformableRamp.DEFAULT_FREQUENCY_HZ, minimum=0.0, exclusive_minimum=True),
    Field("ramp_damping_ratio", "float", ramp.DeformableRamp.DEFAULT_DAMPING_RATIO, minimum=0.0),
    Field("refine_within_um", "float", 0.0, minimum=0.0,
          doc="ask the clock for dt / refine_factor while a gap is below this (0 = never)"),
    Field("refine_factor", "int", 10, minimum=1, doc="dissertation section 2.5 cuts dt to a tenth"),
))


class RampParticipant:
    """Contact participant (see module docstring)."""

    name = "ramp_contact_monitor"
    inputs = {"shock_generator": False, "structural_integrator": False}
    fields = ("force_on_disk_n", "impulsive")

    def __init__(self, params):
        self.cfg = cfg = SCHEMA.parse(params)

        def model(side):
            if cfg[side] != "deformable":
                return cfg[side]
            return ramp.DeformableRamp.single_dof(cfg["ramp_mass_mg"] * 1e-6, cfg["ramp_frequency_hz"],
                                                  cfg["ramp_damping_ratio"])
        self.contact = ramp.RampContact(cfg["gap_um"] * M_PER_UM, model("top"), model("bottom"), cfg["scheme"])
        self._trial = None
        self._applied = 0.0
        self._base_dt_ns = None

    def compute(self, tick, inputs):
        disp, compliance = inputs["structural_integrator"][:2]
        if tick.starts_attempt:
            self._applied = 0.0
        if self.contact.impulsive:
            compliance = 2.0 * compliance  # an impulsive load of f moves the DOF by 2 G f (core/integrate/newmark.py)
        trial = self.contact.trial(tick.dt_ns, inputs["shock_generator"][0], disp, self._applied, compliance)
        self._trial = trial
        self._applied = trial.force_on_disk_n
        return Result((trial.force_on_disk_n, float(self.contact.impulsive)), final=trial.converged,
                      dt_max_ns=self._dt_request(tick, trial))

    def _dt_request(self, tick, trial):
        """dt_max for the next steps: a fraction of the first dt while near or in contact."""
        if self._base_dt_ns is None:
            self._base_dt_ns = tick.dt_ns
        limit = self.cfg["refine_within_um"] * M_PER_UM
        if limit <= 0 or min(trial.gap_top_m, trial.gap_bottom_m) >= limit:
            return 0
        return max(1, self._base_dt_ns // self.cfg["refine_factor"])

    def commit(self):
        if self._trial is not None:
            self.contact.commit(self._trial)

    def outputs(self, t_ns):
        out = []
        trial = self._trial
        for side in ("top", "bottom"):
            msg = WrenchStamped()
            msg.header.stamp = stamp(t_ns)
            msg.header.frame_id = f"ramp_{side}"
            if trial is not None:
                msg.wrench.force.z = trial.lam_top_n if side == "top" else -trial.lam_bottom_n
            out.append((f"ramp/{side}/contact_force", msg))
        state = JointState()
        state.header.stamp = stamp(t_ns)
        state.name = ["ramp_top", "ramp_bottom"]
        state.position = [self.contact.top_disp_m, self.contact.bottom_disp_m]
        out.append(("ramp/displacement", state))
        return out
