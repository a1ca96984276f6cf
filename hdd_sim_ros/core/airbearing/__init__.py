"""hdd_sim_ros.core.airbearing: the slider air bearing (reference 2.2.6, 5.2, 7.2), by stage.

Workflow
--------
1. :mod:`.design` -- describe the slider: rails, walls, taper, crown/camber/twist, TFC
   protrusion (:mod:`.design.geometry`), from a YAML design (:mod:`.design.slider_file`) or
   a CML Air ``rail.dat``/``run.dat`` pair (:mod:`.design.cml_import`); operating
   conditions (:mod:`.design.conditions`).
2. :mod:`.reynolds` -- grid it and integrate the gap over the control-volume faces, the disk
   velocity and the slip flow factor, the discretised generalized Reynolds equation and its
   Newton solve (:mod:`.reynolds.equation`), its squeeze term in time
   (:mod:`.reynolds.transient`), the interface forces.
3. :mod:`.steady` -- the flying attitude that balances the suspension's load
   (:func:`.steady.attitude.solve_attitude`; :func:`.steady.fly.fly_case` maps a loaded
   case onto it: what the CLI and the nodes call).
4. :mod:`.dynamics` -- the slider in time on the transient film, tap tests and the
   identified air-bearing modes.
5. :mod:`.bpm` -- bit-patterned media: homogenized coefficients, averaging.

Nothing here knows the drive structure; the op-shock that joins the two is in
:mod:`hdd_sim_ros.core.coupled`.
"""
