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
:mod:`.op_shock`
    Op-shock of the interface on the nonlinear air bearing with the disk motion of a drive
    model (one-way), and the critical-shock bisection.
"""
