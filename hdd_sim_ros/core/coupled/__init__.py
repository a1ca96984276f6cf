"""hdd_sim_ros.core.coupled: the only place that joins the structure and the air bearing.

:mod:`hdd_sim_ros.core.structure` and :mod:`hdd_sim_ros.core.airbearing` never import each
other (``test/test_layout.py`` walks the imports); what needs both lives here.

Modules
-------
:mod:`.drive_plant`
    A drive model I-IV as the integrator uses it: matrices, the output rows, the ramp DOF,
    the disk's gap rows under the slider and the linear air-bearing stand-in added to K and C;
    cached on disk.
:mod:`.slider_stand_in`
    The linear air-bearing stand-in of a drive YAML: its 3x3 stiffness and damping on the
    slider-disk gap coordinates, and the numbers of a slider design flown to stand in for it.
:mod:`.interface`
    The structure side of the two-way film coupling of an op-shock step (reference Fig.
    2.16): a Newton iteration on the gap coordinates with the film's derivative and the
    structure's one-step compliance; the film side is
    :class:`hdd_sim_ros.core.airbearing.dynamics.film.TransientFilm`.
"""
