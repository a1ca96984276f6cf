"""hdd_sim_ros.core: the physics core of the head-disk interface simulator.

What it is for
--------------
Everything that computes physics lives here, independent of ROS: the shock
pulses, the structural model and its time integration, and the disk-ramp
contact.  The ROS nodes (:mod:`hdd_sim_ros.nodes`) only move these objects'
inputs and outputs over topics, so the core can be tested, benchmarked and
scripted on its own.

* Dependencies: numpy and scipy only; no rclpy, no message types.
* Units: SI throughout (s, m, kg, N, m/s^2); time that is state is an integer
  number of nanoseconds (``t_ns``, ``dt_ns``).  Conversions to G, ms, um, ...
  happen only at the edges, through :mod:`hdd_sim_ros.units`.
* Coordinates: every structural DOF is a z displacement relative to the drive's
  base; +z points from the head toward the disk surface it flies over, and a
  positive shock moves the disk toward the slider (:mod:`.newmark`).

Packages
--------
:mod:`.shock`
    Base-acceleration pulses: half-sine, haversine, tabulated/CSV profiles and live
    accelerometer samples.
:mod:`.integrate`
    Newmark-beta with equality constraints, impulsive loads, time-varying bearing blocks
    and one-step compliances, and its block factorizations; shared by the structure, the
    contacts and the slider.
:mod:`.structure`
    The multi-body drive: spinning-disk FEM, parametric parts, Guyan reduction, FDB and
    ball-bearing couplings, assembly of the models I-IV, labelled modes; the lumped drive
    and user-exported matrices (:mod:`.structure.structural_model`).
:mod:`.contact`
    The unilateral contact laws: disk-ramp contact, the dimple and limiter.
:mod:`.airbearing`
    The slider air bearing: design and import, the discretised generalized Reynolds
    equation with slip and interface forces, steady flight, dynamics and identification,
    bit-patterned media.
:mod:`.coupled`
    The only place that joins the structure and the air bearing (the drive plant with its
    gap rows and linear stand-in, the op-shock of the interface); :mod:`.structure` and
    :mod:`.airbearing` never import each other (``test/test_layout.py``).
:mod:`.config`
    The one configuration dialect of every file: YAML 1.2 numbers, the ``--set`` applier,
    typed sections (scenarios, drive files and slider designs use it alike; PyYAML is
    imported here only, in :mod:`.config.yaml12`, and in the slider writer).
:mod:`.validate`
    The shared "must be a positive number" check.

One op-shock step
-----------------
Advancing the structure from ``t_n`` to ``t_{n+1} = t_n + dt_ns`` (dissertation
Figure 4.4; pseudo-code in the :mod:`.contact.ramp` module docstring):

1. Pulse: evaluate the base acceleration ``a(t_{n+1})`` from the
   :mod:`.shock` pulse.
2. Base-excitation force: ``F = -M r a(t_{n+1})``
   (:func:`.integrate.newmark.base_excitation_force`, or a precomputed ``M r``).
3. Newmark step: ``NewmarkSolver.step(state, dt_ns, F)`` with no contact force
   (pass 1), plus the one-step compliance of the disk's ramp DOF
   (``NewmarkSolver.compliance``).
4. Ramp contact trial: ``RampContact.trial(...)`` solves the contact from the
   predicted disk displacement and compliance, and returns the exact contact
   force on the disk.
5. Second pass: if the trial has not converged (the disk touches a ramp), step
   again from the same ``state`` with that force applied at the ramp DOF (as
   ``F_impulsive`` in the default ``impulse`` scheme) and re-run the trial,
   which now converges.
6. Commit: keep the last structural state and call ``RampContact.commit(trial)``
   so the ramp states and multipliers advance to ``t_{n+1}``.

The submodules are not imported here, so ``import hdd_sim_ros.core`` stays
cheap; import the one you need, e.g. ``from hdd_sim_ros.core.integrate.newmark import
NewmarkSolver``.
"""

__all__ = ["shock", "integrate", "structure", "contact", "airbearing", "coupled", "validate"]
