"""Structural integrator participant: Newmark-beta on the drive's structural model.

Loads a model (``lumped``: the built-in few-DOF disk-and-suspension drive of
core/structure/lumped_model.py; ``npz`` or ``matrix_market``: matrices a user exported from an FE
tool; ``drive``: one of the FE drive models I-IV of dissertation section 3.3.1 built from a
drive YAML, see participants/drive_outputs.py), applies the base excitation ``F = -M r a(t)``
from the shock generator and the ramp contact force at ``contact_dof``, and advances with
core/integrate/newmark.py.

Per iteration it publishes ``lockstep/data/structural_integrator`` = [disk displacement at the contact
DOF (m), one-step compliance there (m/N)], which is all the ramp monitor needs to solve the
contact exactly in its own process; on commit ``structure/displacement``
(sensor_msgs/JointState: the output DOFs' displacement in m and velocity in m/s; for
``model: drive`` the quantities of drive_plant.OUTPUT_NAMES, in m or rad and m/s or rad/s).

With ``dimple: {contact: true}`` in the drive YAML (``model: drive``) every step solves the
dimple and limiter contact exactly (core/contact/hga_contact.py: free trial, 2x2 LCP,
re-step) on top of the base load and the ramp force, and on commit it also publishes
``structure/dimple`` (sensor_msgs/JointState, names ``dimple`` and ``limiter``: ``effort`` the
dimple force and the limiter force in N, ``position`` the tongue-dimple separation and the
limiter's remaining clearance g0 - s in m). Runs without it are unchanged.

``model: drive`` is validated in the constructor but built at the first step (a full model
takes seconds to reduce; the launcher constructs every participant once just to check the
scenario), so the clock's ``step_timeout_s`` must cover that build unless it is cached.
"""
import dataclasses
from pathlib import Path

import numpy as np
from sensor_msgs.msg import JointState

from hdd_sim_ros.core.config import Section, fields_of_dataclass, read_yaml
from hdd_sim_ros.core.coupled import drive_plant
from hdd_sim_ros.core.coupled.interface import GapCoupling, InterfaceStep, film_drift
from hdd_sim_ros.participants import drive_outputs
from hdd_sim_ros.core.structure import lumped_model
from hdd_sim_ros.core.integrate import newmark
from hdd_sim_ros.core.structure import structural_model
from hdd_sim_ros.core.structure.drive import MODELS as DRIVE_MODELS
from hdd_sim_ros.lockstep.participant import Result
from hdd_sim_ros.lockstep.protocol import stamp
from hdd_sim_ros.scenario import Field, Schema, ScenarioError
from hdd_sim_ros.participants.air_bearing import film_sample
from hdd_sim_ros.units import M_PER_NM, RAD_PER_URAD, ns_to_s

MODEL_SOURCES = ("lumped", "npz", "matrix_market", "drive")
AIR_BEARING_COUPLINGS = ("none", "coupled", "one_way")
GAP_FIELDS = ("gap_fh_m", "gap_pitch_rad", "gap_roll_rad", "gap_fh_rate_m_s", "gap_pitch_rate_rad_s",
              "gap_roll_rate_rad_s", "coupling_residual")
"""The coupled structure's extra lockstep fields: the change of the gap coordinates from the
steady flight (slider minus disk under it), their rates, and the interface residual in
units of the tolerance (the film answers the first three)."""

SCHEMA = Schema("structural_integrator", (
    Field("model", "str", "lumped", choices=MODEL_SOURCES),
    Field("model_path", "str", "", doc="the .npz file, or the YAML beside the .mtx files"),
    Field("drive_path", "str", drive_outputs.DEFAULT_DRIVE, doc="drive YAML (model: drive)"),
    Field("drive_model", "str", "full", choices=tuple(DRIVE_MODELS),
          doc="I disk, II disk_support, III actuator, IV full (dissertation section 3.3.1)"),
    Field("ramp_angle_rad", "float", 1.15,
          doc="angle of the ramp on the disk's outer edge (from +x, toward the pivot); the default is "
              "where the default drive's slider arc about the pivot (0.032, 0) m crosses the edge"),
    Field("drive_cache_dir", "str", "",
          doc="cache of assembled drive models; '' = $XDG_CACHE_HOME/hdd_sim_ros/drives, 'none' = off"),
    Field("beta", "float", 0.25),
    Field("gamma", "float", 0.5),
    Field("output_dofs", "list_str", [], doc="DOF names to publish; empty = all"),
    Field("contact_dof", "str", "", doc="disk DOF at the ramp (drive: disk_at_ramp); empty = no ramp coupling"),
    Field("air_bearing", "str", "none", choices=AIR_BEARING_COUPLINGS,
          doc="none: the structure's own air bearing (the lumped model's film spring, a drive's linear "
              "stand-in); coupled: the air_bearing_solver's film, two-way, every step (reference Fig. 2.16); "
              "one_way: the structure keeps its own air bearing and only tells the film its gap (the film's "
              "force does not act back)"),
    Field("coupling_tolerance_nm", "float", 0.002, minimum=0.0, exclusive_minimum=True,
          doc="a coupled step is converged when the structure's answer to the film's load moves fh by less"),
    Field("coupling_tolerance_urad", "float", 0.002, minimum=0.0, exclusive_minimum=True,
          doc="... and pitch and roll by less than this"),
), open_prefixes=("lumped.", "drive."))


def lumped_params(cfg):
    """The LumpedDriveParams of a checked section's ``lumped.<field>`` overrides."""
    overrides = {k.removeprefix("lumped."): v for k, v in cfg.items() if k.startswith("lumped.")}
    section = Section("structural_integrator.lumped", fields_of_dataclass(lumped_model.LumpedDriveParams))
    return lumped_model.LumpedDriveParams(**{k: float(v) for k, v in section.parse(overrides).items()})


def load_model(cfg):
    """The StructuralModel a checked ``structural_integrator`` section asks for (not ``drive``)."""
    if cfg["model"] == "lumped":
        return lumped_model.build_lumped_model(lumped_params(cfg))
    path = Path(cfg["model_path"])
    if not cfg["model_path"]:
        raise ScenarioError(f"structural_integrator.model_path: required when model is {cfg['model']!r}")
    if cfg["model"] == "npz":
        return structural_model.load_npz(path)
    try:
        spec = read_yaml(path, "Matrix Market spec")
    except ValueError as exc:
        raise ScenarioError(f"structural_integrator.model_path: {exc}", "structural_integrator.model_path") from None
    return structural_model.load_matrix_market(spec, path.parent)


class StructuralParticipant:
    """Newmark integrator participant (see module docstring)."""

    name = "structural_integrator"
    fields = ("contact_disp_m", "contact_compliance_m_per_n")

    def __init__(self, params):
        self.cfg = cfg = SCHEMA.parse(params)
        self.newmark_params = newmark.NewmarkParams(cfg["beta"], cfg["gamma"])
        self.solver = None
        self.state = self._trial = None
        self.hga = self._hga_trial = self._hga_state = None
        self.dimple_params = None
        self.coupled = cfg["air_bearing"] == "coupled"
        self.one_way = cfg["air_bearing"] == "one_way"
        self.coupling = None
        stray = sorted(k for k in cfg if k.startswith("drive."))
        if cfg["model"] != "drive" and stray:
            raise ScenarioError(f"structural_integrator.{stray[0]}: drive overrides need model: drive "
                                f"(model is {cfg['model']!r})")
        if cfg["model"] == "drive":
            self._init_drive(cfg)
        else:
            self._init_matrices(cfg)
        self.inputs = {"shock_generator": False}
        if self.wants_contact:
            self.inputs["ramp_contact_monitor"] = True
        self._iface = self._film = self._film_trial = self._film_before = None
        self._film_dt_ns = self._step_dt_ns = None
        self._compliances = {}   # (dt, contact state) -> the interface compliance G (core/coupled/interface.py)
        if self.one_way:
            self.fields = StructuralParticipant.fields + GAP_FIELDS
        if self.coupled:
            self.inputs["air_bearing_solver"] = True
            self.fields = StructuralParticipant.fields + GAP_FIELDS
            self.tolerance = np.array([cfg["coupling_tolerance_nm"] * M_PER_NM,
                                       cfg["coupling_tolerance_urad"] * RAD_PER_URAD,
                                       cfg["coupling_tolerance_urad"] * RAD_PER_URAD])

    # --- set-up -----------------------------------------------------------------------
    def _init_matrices(self, cfg):
        self.model = load_model(cfg)
        names = cfg["output_dofs"] or list(self.model.dof_names)
        self.out_names = [str(n) for n in names]
        self.out_index = np.array([self._index("output_dofs", n) for n in self.out_names], dtype=int)
        self.contact = self._index("contact_dof", cfg["contact_dof"]) if cfg["contact_dof"] else None
        self.wants_contact = self.contact is not None
        self._start(self.model.M, self.model.C, self.model.K, self.model.r, ())
        self._observe = lambda x: x[self.out_index]
        if cfg["air_bearing"] != "none":
            self._couple_lumped(cfg)

    def _couple_lumped(self, cfg):
        """The film between ``slider`` and ``disk_at_slider`` replaces the lumped film spring:
        fh changes by u_disk - u_slider (+z from the head toward the disk), no rotations."""
        if cfg["model"] != "lumped":
            raise ScenarioError("structural_integrator.air_bearing: coupled needs model lumped or drive "
                                f"(exported matrices have no slider-disk gap rows), got model {cfg['model']!r}")
        if self.coupled:   # one way keeps the lumped film spring
            if "lumped.air_bearing_stiffness_n_m" in cfg:
                raise ScenarioError("structural_integrator.lumped.air_bearing_stiffness_n_m: the coupled film "
                                    "replaces the lumped film spring; remove the setting")
            self.model = lumped_model.build_lumped_model(dataclasses.replace(lumped_params(cfg),
                                                                             air_bearing_stiffness_n_m=0.0))
            self._start(self.model.M, self.model.C, self.model.K, self.model.r, ())
        rows = np.zeros((1, len(self.model.dof_names)))
        rows[0, self.model.index("disk_at_slider")], rows[0, self.model.index("slider")] = 1.0, -1.0
        self.coupling = GapCoupling(rows, (0,), np.zeros(3), np.zeros(3))

    def _init_drive(self, cfg):
        self.spec = drive_outputs.load_drive_spec(cfg)
        names = cfg["output_dofs"] or list(drive_plant.OUTPUT_NAMES)
        bad = [n for n in names if n not in drive_plant.OUTPUT_NAMES]
        if bad:
            raise ScenarioError(f"structural_integrator.output_dofs: {bad[0]!r} is not a drive output; valid: "
                                f"{', '.join(drive_plant.OUTPUT_NAMES)} (empty = all)")
        if cfg["contact_dof"] not in ("", *drive_plant.CONTACT_POINTS):
            raise ScenarioError(f"structural_integrator.contact_dof: {cfg['contact_dof']!r} is not a drive contact "
                                f"point; valid: {', '.join(drive_plant.CONTACT_POINTS)} (empty = no ramp coupling)")
        self.out_names = [str(n) for n in names]
        self._pick = np.array([drive_plant.OUTPUT_NAMES.index(n) for n in names], dtype=int)
        self.wants_contact = bool(cfg["contact_dof"])
        self.contact = None
        self.plant = None
        try:   # checked now; built with the stand-in's flown preload at build()
            stand_in = self.spec.config.air_bearing
            if stand_in is None or stand_in.stiffness is not None:
                self.dimple_params = self.spec.config.dimple_params()
        except ValueError as exc:
            raise ScenarioError(f"structural_integrator.drive: {self.spec.path}: dimple: {exc}") from None
        cache = cfg["drive_cache_dir"]
        self.cache_dir = None if cache == "none" else Path(cache) if cache else drive_plant.default_cache_dir()

    def build(self):
        """Build (or load) the drive model now; the first ``compute`` calls it if needed."""
        if self.solver is not None:
            return
        self.spec = drive_plant.resolve_spec(self.spec)   # flies an air_bearing.slider design
        self.dimple_params = self.spec.config.dimple_params()
        if self.coupled:   # the coupled film takes the place of the linear stand-in
            self.spec = drive_plant.without_stand_in(self.spec)
        plant = self.plant = drive_plant.build_plant(self.spec, self.cache_dir)
        if self.coupled or self.one_way:
            self.coupling = GapCoupling(plant.slider_gap_rows, (0, 1, 2), np.zeros(3), np.zeros(3))
        self.contact = plant.ramp_dof if self.wants_contact else None
        rows = plant.rows[self._pick]
        self._observe = lambda x: rows @ x
        self._start(plant.M, plant.C, plant.K, plant.r, plant.varying)
        if self.dimple_params is not None:
            from hdd_sim_ros.core.contact.hga_contact import DimpleContact
            self.hga = DimpleContact(self.dimple_params, *plant.dimple_dofs, plant.M.shape[0])
            if self.dimple_params.impulsive:   # at rest the stored acceleration holds the preload pair
                n = plant.M.shape[0]
                self.state = self._trial = self.solver.initial_state(np.zeros(n), np.zeros(n), self.hga.background)

    def _start(self, M, C, K, r, varying):
        self.solver = newmark.NewmarkSolver(M, C, K, self.newmark_params, varying=varying)
        self.Mr = M @ r
        n = M.shape[0]
        self.state = self.solver.initial_state(np.zeros(n), np.zeros(n), np.zeros(n))
        self._trial = self.state

    def _index(self, field_name, dof):
        try:
            return self.model.index(dof)
        except ValueError as exc:
            raise ScenarioError(f"structural_integrator.{field_name}: {exc}") from None

    # --- lockstep -----------------------------------------------------------------------
    def compute(self, tick, inputs):
        if self.solver is None:
            self.build()
        F = -self.Mr * inputs["shock_generator"][0]
        ramp = inputs.get("ramp_contact_monitor")
        f_imp = None
        if self.contact is not None:
            force, impulsive = (ramp[0], bool(ramp[1])) if ramp else (0.0, False)
            if impulsive:
                f_imp = np.zeros_like(F)
                f_imp[self.contact] = force
            else:
                F = F.copy()
                F[self.contact] += force
        final, extra = True, ()
        if self.coupled:
            final, extra = self._coupled_step(tick, inputs.get("air_bearing_solver"), F, f_imp)
        else:
            self._trial = self._step(tick.dt_ns, F, f_imp)
            if self.one_way:
                extra = (*self.coupling.theta(self._trial.u), *self.coupling.rate(self._trial.v), 0.0)
        if self.contact is None:
            return Result((0.0, 0.0, *extra), final=final)
        compliance = self.solver.compliance(tick.dt_ns, [self.contact], t_s=ns_to_s(tick.t_ns))[0, 0]
        return Result((self._trial.u[self.contact], compliance, *extra), final=final)

    def _compliance_key(self, dt_ns):
        """What the structure's gap compliance G depends on: the step, and which of the dimple
        and limiter contacts are active (the committed state's; a change within the step makes
        the Newton a quasi-Newton for that step, still converging)."""
        h = self._hga_state
        return (dt_ns, None if h is None else (h.dimple_force_n > 0, h.limiter_force_n > 0))

    def _coupled_step(self, tick, film, F, f_imp):
        """One iteration of the interface Newton (core/coupled/interface.py): iteration 0
        predicts from the film of the last step, every later one corrects with the film's
        answer (``film``: its data of the previous iteration). -> (final, extra fields)."""
        def respond(Q):
            state = self._step(tick.dt_ns, F + self.coupling.load(Q), f_imp)
            return self.coupling.theta(state.u), (state, self._hga_trial)

        if tick.starts_attempt or self._iface is None:
            key = self._compliance_key(tick.dt_ns)
            self._iface = InterfaceStep(self.coupling, respond, self._film, self.tolerance,
                                        compliance=self._compliances.get(key))
            drift = None
            if self._film is not None and self._film_before is not None:
                drift = film_drift(self._film, self._film_before, tick.dt_ns / self._film_dt_ns)
            theta, final = self._iface.predict(drift), False
            self._compliances[key] = self._iface.G
            self._step_dt_ns = tick.dt_ns
        else:
            if film is None:
                raise RuntimeError("the coupled structure needs the air_bearing_solver's data every iteration")
            self._film_trial = film_sample(film)
            self._iface.respond = respond   # this iteration's other loads (the ramp's force)
            theta, final = self._iface.correct(self._film_trial)
        self._trial, self._hga_trial = self._iface.result
        rate = self.coupling.rate(self._trial.v)
        residual = self._iface.residual if np.isfinite(self._iface.residual) else -1.0
        return final, (*theta, *rate, residual)

    def _step(self, dt_ns, F, f_imp=None):
        """One Newmark step; with the dimple contact, the exact contact step on top of it
        (the ramp's compliance is reported without the dimple's reaction: the two contacts
        are far apart and their one-step coupling is negligible)."""
        if self.hga is None:
            return self.solver.step(self.state, dt_ns, F, F_impulsive=f_imp)
        self._hga_trial = self.hga.step(self.solver, self.state, dt_ns, F, F_impulsive=f_imp)
        return self._hga_trial.state

    def commit(self):
        self.state = self._trial
        self._hga_state = self._hga_trial
        if self.coupled:
            self._film_before, self._film = self._film, self._film_trial
            self._film_dt_ns = self._step_dt_ns
            self._iface = None

    def outputs(self, t_ns):
        msg = JointState()
        msg.header.stamp = stamp(t_ns)
        msg.name = self.out_names
        if self.state is None:   # drive model not built yet: the structure starts at rest
            msg.position = msg.velocity = [0.0] * len(self.out_names)
        else:
            msg.position = np.asarray(self._observe(self.state.u), dtype=float).tolist()
            msg.velocity = np.asarray(self._observe(self.state.v), dtype=float).tolist()
        out = [("structure/displacement", msg)]
        if self.dimple_params is not None:
            out.append(("structure/dimple", self._dimple_msg(t_ns)))
        return out

    def _dimple_msg(self, t_ns):
        msg = JointState()
        msg.header.stamp = stamp(t_ns)
        msg.name = ["dimple", "limiter"]
        h = self._hga_state
        N, L, s = (h.dimple_force_n, h.limiter_force_n, h.separation_m) if h else \
            (self.dimple_params.preload_n, 0.0, -self.dimple_params.preload_compression_m)
        msg.effort = [float(N), float(L)]
        msg.position = [float(s), float(self.dimple_params.limiter_gap_m - s)]
        msg.velocity = []
        return msg
