"""Fly a slider case: map a :class:`~.slider_file.SliderCase`'s solver options onto
:func:`~.attitude.solve_attitude` (one place for the CLI, the node and scripts).

A case that names no solver settings gets the ``accurate`` preset
(:data:`~.slider_file.SOLVER_PRESETS`: the local adaptive mesh, 513-equivalent on two
levels, tvd flux: within 0.3 % of the grid-converged FH where that is known, README); a
case the local mesh does not model (a bit-patterned disk) flies the preset
``graded`` instead (the tensor grid graded toward the edges, 193 x 193). ``solver.preset:
graded``, ``fast`` or ``coarse`` give the quicker settings by name, and any key the case
gives wins over its preset. A caller that needs the tensor grid (the transient film of
the coupled node) asks :func:`fly_case` for it (``tensor=True``). The physics options
(shear moment, slip, ...) travel on ``case.conditions``.
"""
from __future__ import annotations

from hdd_sim_ros.core.airbearing.design.slider_file import LOCAL_MESH_KEYS, solver_settings
from hdd_sim_ros.core.airbearing.steady.attitude import solve_attitude

ADAPTIVE_CRITERION = "pressure+geometry"
"""``solver.grid: adaptive`` grades toward the edges with steep pressure (phi down to 0.05)
and toward those with a steep relative gap (phi down to 0.2): the pressure criterion
alone leaves tfc3's sub-ambient rail-3 wall ramp, whose pressure its trailing pad
inherits, on the coarse base spacing, and FH then rises with the grid without converging
(issue 12; the reference found the same on its C_slider, 7.3)."""


INITIAL_DEFAULTS = {"initial_fh_m": 15e-9, "initial_pitch_rad": 100e-6, "initial_roll_rad": 0.0}
"""The starting attitude of :func:`~.attitude.solve_attitude`, key by key (a case may give any)."""


def fly_case(case, tensor: bool = False, **options):
    """Steady flying attitude of ``case`` (an :class:`~.attitude.AttitudeResult`).

    ``case.solver`` (over its preset, :func:`solver_settings`) may hold ``nx``, ``ny`` (grid nodes), ``initial_fh_m``,
    ``initial_pitch_rad``, ``initial_roll_rad`` (starting attitude),
    ``equilibrium_tolerance`` (relative force/moment balance), ``reynolds_tolerance`` (final
    pressure update of each Reynolds solve), ``scheme`` (face flux:
    ``power_law``, ``tvd``, ``fromm``, ``exponential``) and ``grid`` (``uniform``, or ``adaptive``: nested
    grids graded toward the pad edges found by the pressure criterion of a coarse flight;
    use n - 1 = 64 k nodes, e.g. 193; or ``local``: the local adaptive mesh of
    :mod:`.local_flight` with ``criterion``, ``ratio``, ``levels``, nx x ny then the uniform
    grid its finest level corresponds to); ``options`` are passed to
    :func:`~.attitude.solve_attitude` and win over the case's values. ``tensor``: the
    caller needs the flight on a tensor grid (the transient film's; a benchmark's tensor
    family), :func:`solver_settings`.
    """
    s = solver_settings(case, tensor)
    kwargs = {"grid": (int(s["nx"]), int(s["ny"])),
              "forces": case.forces if case.forces is not None and case.forces.any else None}
    if any(k in s for k in INITIAL_DEFAULTS):   # any one given starts there, the others at their default
        kwargs["initial"] = tuple(float(s.get(k, v)) for k, v in INITIAL_DEFAULTS.items())
    if "equilibrium_tolerance" in s:
        kwargs["tol"] = float(s["equilibrium_tolerance"])
    if "reynolds_tolerance" in s:
        kwargs["reynolds_tol"] = float(s["reynolds_tolerance"])
    if "scheme" in s:
        kwargs["scheme"] = s["scheme"]
    if s.get("grid") == "adaptive":  # nested grids graded by both criteria (grid.py, issue 12)
        kwargs["grid_options"] = {"adapt": ADAPTIVE_CRITERION}
    kwargs.update(options)
    if s.get("grid") == "local":     # the local adaptive mesh (local_flight.py, issue 12)
        from hdd_sim_ros.core.airbearing.steady.local_flight import LocalMeshOptions, solve_attitude_local
        local = LocalMeshOptions(**{k: s[k] for k in LOCAL_MESH_KEYS if k in s})
        kwargs.pop("grid_options", None)
        kwargs.pop("sequencing", None)
        return solve_attitude_local(case.geometry, case.conditions, local, **kwargs)
    return solve_attitude(case.geometry, case.conditions, **kwargs)


def load_case(slider=None, cml_dir=None, overrides=None):
    """The SliderCase of a design YAML (``slider``) or a CML Air folder (``cml_dir``), with
    dotted-key ``overrides`` (``{"operating.rpm": 7200}``) applied to either; ValueError
    with a message naming the problem otherwise."""
    from pathlib import Path

    from hdd_sim_ros.core.airbearing.design.cml_import import load_cml
    from hdd_sim_ros.core.airbearing.design.slider_file import apply_overrides, case_from_dict, case_to_dict, load_slider
    if bool(slider) == bool(cml_dir):
        raise ValueError("give exactly one slider design: a YAML file, or a CML folder with rail.dat and run.dat")
    if slider:
        return load_slider(Path(slider), overrides or None)
    case = load_cml(Path(cml_dir))
    if not overrides:
        return case
    return case_from_dict(apply_overrides(case_to_dict(case), overrides), case.source)
