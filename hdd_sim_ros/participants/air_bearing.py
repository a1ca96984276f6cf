"""Air-bearing solver participant: the slider's film, served in lockstep.

Owns a slider design (``slider``: a YAML of config/sliders/, or ``cml_dir``: a CML Air
rail.dat + run.dat folder; ``set.<key>`` entries override design values exactly like
``hdd-sim steady --set``) and the Reynolds solver of core/airbearing/. Heavy work happens at
the first step, not in the constructor, so that validating a scenario stays cheap.

Modes
-----
``steady``
    Solves the flying attitude once and reports it every step: lockstep data
    [fh (m), pitch (rad), roll (rad), minimum gap (m), load (N)].
``transient``
    The film two-way coupled to the structure (the structural integrator with
    ``air_bearing: coupled``), reference Fig. 2.16: every iteration it takes the change of
    the gap coordinates from the structure (its fields ``gap_fh_m``, ``gap_pitch_rad``,
    ``gap_roll_rad``: slider minus the disk under it, from the steady flight) and answers
    with the squeeze-film Reynolds equation with slip and the design's interface forces
    (core/airbearing/dynamics/film.py) at that attitude: the change of the generalized
    forces from the steady flight (N, N m, N m, conjugate to fh, pitch, roll), their 3x3
    derivative, the minimum clearance and where it is, and the film's positive and
    negative force. Every iteration of a step starts from the committed state; the last
    one is committed. Once the structure reports its step converged on the film's last
    answer (its ``coupling_residual`` <= 1), that answer is repeated instead of solving the
    film again at a gap within the tolerance of it: a converged step costs one film solve
    per Newton update, not one more.
``linear``
    The same exchange with the film replaced by its linearization at the steady flight
    (loads = steady stiffness x gap change): the drive's linear stand-in, over the
    coupling (the plumbing check of the two-way coupling).

Failure (reference 3.3.2): the interface fails when a converged step's minimum clearance
reaches ``failure_clearance_nm`` (0); the failure (time, place, mechanism: ``head-slap`` when the
net film force went below zero before it, else ``crush``) goes out on ``air_bearing/failure``
(diagnostic_msgs/DiagnosticStatus) and, with ``stop_on_failure`` (default), the run ends after
that step (a normal end: the answer to "does it survive", not an error). Without it the film
flies on through the contact (floored gap and contact pressure,
core/airbearing/dynamics/film.py). A film step that cannot be solved asks the clock to retry
the step with a smaller dt (status ``cut``).

Step size (reference section 2.5): while the minimum clearance is below ``glide_height_nm``
the participant asks the clock for steps of at most ``near_contact_dt_us`` (0: a tenth of
the first step's), and for any step again once it rises above.

Lockstep data (transient and linear): :data:`FILM_FIELDS`. Outputs, stamped with simulation
time, on commit:

* ``air_bearing/attitude`` (sensor_msgs/JointState): ``fh``, ``pitch``, ``roll`` (the gap
  coordinates, relative to the disk) and ``min_gap``, m and rad; velocities their rates
  (transient and linear) or zero;
* ``air_bearing/force`` (geometry_msgs/WrenchStamped): net air-bearing and interfacial force
  along z (N, pushing the slider away from the disk) and the pitch and roll moments about
  the load point (torque y and x, N m);
* ``air_bearing/clearance`` (geometry_msgs/PointStamped): the minimum clearance (z, m) and
  where on the slider it is (x from the leading edge, y from the inner edge, m);
* ``air_bearing/force_parts`` (sensor_msgs/JointState, ``effort``): ``positive``,
  ``negative`` (the film's above- and sub-ambient parts) and ``net`` (N);
* ``air_bearing/pressure`` (sensor_msgs/Image, 32FC1): the pressure map in Pa, row i = y
  index (toward the OD), column j = x index (leading to trailing edge), on the first step
  and then every ``pressure_every`` steps (0: only the first). Its ``header.frame_id``
  names the grid extent (``slider_L<m>_W<m>``).
* ``air_bearing/mesh`` (sensor_msgs/Image, mono8): a steady flight on the local mesh (the
  accurate default): the refinement level of the cell under each pixel of the pressure map
  (same grid and frame_id), once with it.
"""
import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, WrenchStamped
from sensor_msgs.msg import Image, JointState

from hdd_sim_ros.core.airbearing.reynolds.transient import FilmStepFailed
from hdd_sim_ros.core.coupled.interface import FilmSample
from hdd_sim_ros.lockstep.participant import Result
from hdd_sim_ros.lockstep.protocol import stamp
from hdd_sim_ros.scenario import Field, Schema, ScenarioError
from hdd_sim_ros.units import M_PER_NM, ns_to_s

MODES = ("steady", "transient", "linear")

SCHEMA = Schema("air_bearing_solver", (
    Field("slider", "str", "", doc="slider design YAML (config/sliders/)"),
    Field("cml_dir", "str", "", doc="folder with a CML Air rail.dat and run.dat (instead of slider)"),
    Field("mode", "str", "steady", choices=MODES),
    Field("grid", "int", 0, minimum=0,
          doc="transient/linear: nodes per side of the uniform dynamic grid (also of its steady start); "
              "0 = the design's own solver.nx x ny, 129 x 129 if it names none"),
    Field("scheme", "str", "tvd", choices=("tvd", "power_law"), doc="transient/linear: Reynolds face flux"),
    Field("glide_height_nm", "float", 0.0, minimum=0.0,
          doc="below this minimum clearance the steps are cut (reference section 2.5); 0 = never"),
    Field("near_contact_dt_us", "float", 0.0, minimum=0.0,
          doc="the largest step while below the glide height; 0 = a tenth of the first step"),
    Field("pressure_every", "int", 0, minimum=0, doc="publish the pressure map every N steps (0: first only)"),
    Field("exact_jacobian", "bool", False,
          doc="transient: refactor the pressure Jacobian for every trial's derivative (exact Newton)"),
    Field("failure_clearance_nm", "float", 0.0,
          doc="the interface fails when the minimum clearance of a converged step reaches this (reference 3.3.2)"),
    Field("stop_on_failure", "bool", True,
          doc="end the run at the failing step (false: fly on through the contact, recording it)"),
), open_prefixes=("set.",))

TOPICS = (("air_bearing/attitude", JointState), ("air_bearing/force", WrenchStamped),
          ("air_bearing/pressure", Image), ("air_bearing/clearance", PointStamped),
          ("air_bearing/force_parts", JointState), ("air_bearing/failure", DiagnosticStatus),
          ("air_bearing/mesh", Image))
ONCE_TOPICS = ("air_bearing/pressure", "air_bearing/failure", "air_bearing/mesh")
"""Outputs not published at every step (step_topics)."""

STEADY_FIELDS = ("fh_m", "pitch_rad", "roll_rad", "min_gap_m", "load_n")
FILM_FIELDS = ("gap_fh_m", "gap_pitch_rad", "gap_roll_rad", "dq_force_n", "dq_pitch_nm", "dq_roll_nm",
               *(f"dq_dtheta_{i}{j}" for i in range(3) for j in range(3)),
               "min_gap_m", "min_gap_x_m", "min_gap_y_m", "positive_force_n", "negative_force_n", "load_n",
               "pitch_moment_nm", "roll_moment_nm")
"""Lockstep data of the coupled modes: the gap change it was computed at (3), the change of
the generalized forces from the steady flight (3), their derivative dQ/dtheta row by row (9),
the minimum clearance and its (x, y), the film's positive and negative force, the net load
and the moments about the load point."""


def film_sample(values) -> FilmSample:
    """The :class:`FilmSample` (gap change, load change, derivative) of a coupled mode's data."""
    v = np.asarray(values, float)
    return FilmSample(v[0:3], v[3:6], v[6:15].reshape(3, 3))


def load_case(cfg):
    """The SliderCase a checked ``air_bearing_solver`` section names."""
    from hdd_sim_ros.core.airbearing.steady.fly import load_case as load
    overrides = {k.removeprefix("set."): v for k, v in cfg.items() if k.startswith("set.")}
    try:
        return load(cfg["slider"], cfg["cml_dir"], overrides)
    except (ValueError, OSError) as exc:
        raise ScenarioError(f"air_bearing_solver: {exc}") from None


def map_image(values, x_m, y_m, t_ns, encoding="32FC1"):
    """sensor_msgs/Image of a (ny, nx) map on the slider (row i = y index): ``32FC1`` floats
    (the pressure in Pa) or ``mono8`` (the local mesh's levels)."""
    p = np.ascontiguousarray(values, dtype="<f4" if encoding == "32FC1" else np.uint8)
    msg = Image()
    msg.header.stamp = stamp(t_ns)
    msg.header.frame_id = f"slider_L{x_m[-1]:.6g}_W{y_m[-1]:.6g}"
    msg.height, msg.width = p.shape
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = p.itemsize * p.shape[1]
    msg.data = p.tobytes()
    return msg


def failure_message(failure, t_ns):
    """diagnostic_msgs/DiagnosticStatus of an interface failure (the values in SI)."""
    msg = DiagnosticStatus()
    msg.level = DiagnosticStatus.ERROR
    msg.name = "air_bearing_solver/interface"
    msg.message = (f"interface failure: {failure['mechanism']} at t = {failure['time_s'] * 1e3:.6g} ms, minimum "
                   f"clearance {failure['clearance_m'] / M_PER_NM:.4g} nm at (x, y) = ({failure['x_m'] * 1e3:.4g}, "
                   f"{failure['y_m'] * 1e3:.4g}) mm")
    msg.values = [KeyValue(key="t_ns", value=str(t_ns))] + [KeyValue(key=k, value=str(v)) for k, v in failure.items()]
    return msg


class AirBearingParticipant:
    """Air-bearing participant (see module docstring)."""

    name = "air_bearing_solver"

    def __init__(self, params):
        self.cfg = SCHEMA.parse(params)
        self.case = load_case(self.cfg)
        self.mode = self.cfg["mode"]
        self.coupled = self.mode != "steady"
        self.inputs = {"structural_integrator": False} if self.coupled else {}
        self.fields = FILM_FIELDS if self.coupled else STEADY_FIELDS
        if self.coupled and self.cfg["grid"] == 1:
            raise ScenarioError("air_bearing_solver.grid: need at least 2 nodes per side (or 0)")
        self.result = None          # the steady flight
        self.film = None            # TransientFilm (transient) or the linear model
        self._fresh = False
        self._steps = 0
        self._near_dt_ns = None
        self._trial = self._committed = None
        self._trial_tick = None
        self.failure = None           # the interface failure (dict), once the clearance reached the failure gap
        self._failure_fresh = False
        self._negative_since_s = None  # first committed time with a net film force below zero

    @staticmethod
    def topics():
        """(topic, type) of every output, known before anything is solved."""
        return TOPICS

    @property
    def step_topics(self):
        """Outputs published for every step from the initial state (the steady flight) on;
        the pressure map (every ``pressure_every`` steps), the failure and the local mesh
        (once) are not (:data:`ONCE_TOPICS`)."""
        every_step = [topic for topic, _ in TOPICS if topic not in ONCE_TOPICS]
        return every_step if self.coupled else every_step[:2]

    # --- set-up -----------------------------------------------------------------------
    def prepare(self):
        """Fly the steady attitude before the first step: it is the initial state (step 0)."""
        if self.result is None:
            self._fly()

    def _fly(self):
        from hdd_sim_ros.core.airbearing.steady.fly import fly_case
        options = {}
        if self.coupled:
            n = self.cfg["grid"]
            s = dict(self.case.solver or {})
            grid = (n, n) if n else (int(s.get("nx", 129)), int(s.get("ny", 129)))
            options = {"tensor": True, "grid": grid, "scheme": self.cfg["scheme"], "grid_options": {}}
        self.result = fly_case(self.case, **options)
        if not self.result.converged:
            raise RuntimeError(f"flying attitude not converged: {self.result.message}")
        self._fresh = True
        if self.mode == "transient":
            from hdd_sim_ros.core.airbearing.dynamics.film import TransientFilm
            forces = self.case.forces if self.case.forces is not None and self.case.forces.any else None
            self.film = TransientFilm(self.case.geometry, self.case.conditions, self.result,
                                      scheme=self.cfg["scheme"], forces=forces,
                                      exact_jacobian=self.cfg["exact_jacobian"])
        elif self.mode == "linear":
            from hdd_sim_ros.core.airbearing.dynamics.linear_film import LinearFilm
            self.film = LinearFilm(self.case.geometry, self.case.conditions, self.result, scheme=self.cfg["scheme"])

    # --- lockstep -----------------------------------------------------------------------
    def compute(self, tick, inputs):
        self._step_time_s = ns_to_s(tick.t_ns)
        if self.result is None:
            self._fly()
        r = self.result
        if not self.coupled:
            return Result((r.fh_m, r.pitch_rad, r.roll_rad, r.min_gap_m, r.load_n))
        if self._near_dt_ns is None:
            dt_us = self.cfg["near_contact_dt_us"]
            self._near_dt_ns = int(round(dt_us * 1e3)) if dt_us > 0 else max(1, tick.dt_ns // 10)
        data = inputs["structural_integrator"]
        gap, rates, residual = np.asarray(data[2:5], float), np.asarray(data[5:8], float), float(data[8])
        converged = 0.0 <= residual <= 1.0
        if converged and self._trial is not None and self._trial_tick == (tick.step, tick.dt_ns):
            # the structure has converged on the film's last answer (its new gap differs from the
            # one that answer was computed at by less than its tolerance): that trial is the
            # step's film, and answering with it again keeps the two consistent
            film, gap, _ = self._trial
            self._trial = (film, gap, rates)
        else:
            try:
                film = self.film.trial(ns_to_s(tick.dt_ns), self.film.theta_s + gap)
            except FilmStepFailed:   # nothing committed: the clock retries the step with a smaller dt
                self._trial = None
                return Result((0.0,) * len(self.fields), cut=True)
            self._trial, self._trial_tick = (film, gap, rates), (tick.step, tick.dt_ns)
        dQ = film.Q - self.film.Q_static
        values = (*gap, *dQ, *film.jacobian.ravel(), film.min_gap_m, *film.min_gap_xy_m,
                  film.positive_force_n, film.negative_force_n, *film.loads)
        glide = self.cfg["glide_height_nm"] * M_PER_NM
        dt_max = self._near_dt_ns if glide > 0 and film.min_gap_m < glide else 0
        stop = converged and self._fails(tick, film) and self.cfg["stop_on_failure"]
        return Result(values, dt_max_ns=dt_max, stop=stop)

    def _fails(self, tick, film):
        """Whether the converged step's film is at or below the failure clearance; the first
        time, the failure is recorded (time, place, mechanism: head-slap when the net film
        force was below zero before it, else crush; reference 3.3.2)."""
        if film.min_gap_m > self.cfg["failure_clearance_nm"] * M_PER_NM:
            return False
        if self.failure is None:
            mechanism = "head-slap" if self._negative_since_s is not None or film.loads[0] < 0 else "crush"
            self.failure = {"time_s": ns_to_s(tick.t_ns), "x_m": float(film.min_gap_xy_m[0]),
                            "y_m": float(film.min_gap_xy_m[1]), "clearance_m": float(film.min_gap_m),
                            "mechanism": mechanism, "negative_force_since_s": self._negative_since_s}
            self._failure_fresh = True
        return True

    def commit(self):
        self._steps += 1
        if self.coupled and self._trial is not None:
            self.film.commit()
            self._committed, self._trial = self._trial, None
            if self._negative_since_s is None and self._committed[0].loads[0] < 0:
                self._negative_since_s = self._step_time_s
            every = self.cfg["pressure_every"]
            if every and self._steps % every == 0:
                self._fresh = True

    def outputs(self, t_ns):
        r = self.result
        if r is None:
            return []
        if self._committed is None:   # the steady flight
            theta, rates = np.array([r.fh_m, r.pitch_rad, r.roll_rad]), np.zeros(3)
            min_gap, xy, load = r.min_gap_m, r.min_gap_xy_m, np.array([r.load_n, r.pitch_moment_nm, r.roll_moment_nm])
            parts = (r.positive_force_n, r.negative_force_n)
        else:
            film, _gap, rates = self._committed
            theta, min_gap, xy, load = film.theta, film.min_gap_m, film.min_gap_xy_m, film.loads
            parts = (film.positive_force_n, film.negative_force_n)
        attitude = JointState()
        attitude.header.stamp = stamp(t_ns)
        attitude.name = ["fh", "pitch", "roll", "min_gap"]
        attitude.position = [float(theta[0]), float(theta[1]), float(theta[2]), float(min_gap)]
        if self.coupled:
            attitude.velocity = [float(v) for v in rates] + [0.0]
        force = WrenchStamped()
        force.header.stamp = stamp(t_ns)
        force.wrench.force.z = float(load[0])
        if self.coupled:
            force.wrench.torque.y, force.wrench.torque.x = float(load[1]), float(load[2])
        out = [("air_bearing/attitude", attitude), ("air_bearing/force", force)]
        if self.coupled:
            clearance = PointStamped()
            clearance.header.stamp = stamp(t_ns)
            clearance.point.x, clearance.point.y, clearance.point.z = float(xy[0]), float(xy[1]), float(min_gap)
            split = JointState()
            split.header.stamp = stamp(t_ns)
            split.name = ["positive", "negative", "net"]
            split.effort = [float(parts[0]), float(parts[1]), float(load[0])]
            out += [("air_bearing/clearance", clearance), ("air_bearing/force_parts", split)]
        if self._failure_fresh:
            self._failure_fresh = False
            out.append(("air_bearing/failure", failure_message(self.failure, t_ns)))
        if self._fresh:
            self._fresh = False
            pressure = r.pressure_pa if self._committed is None else self.film.pressure_pa()
            out.append(("air_bearing/pressure", map_image(pressure, r.x_m, r.y_m, t_ns)))
            local = getattr(r, "local_mesh", None)
            if local is not None and self._committed is None:
                out.append(("air_bearing/mesh", map_image(local.node_levels(), r.x_m, r.y_m, t_ns, "mono8")))
        return out
