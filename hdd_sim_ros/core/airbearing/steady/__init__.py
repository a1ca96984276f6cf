"""hdd_sim_ros.core.airbearing.steady: the steady flying attitude.

Modules
-------
:mod:`.attitude`
    :func:`~.attitude.solve_attitude`: the (fh, pitch, roll) at which the film balances the
    suspension's load and moments, from coarse to fine grids.
:mod:`.coupled_newton`
    The coupled pressure + attitude Newton of a grid level (a bordered system on the
    Reynolds LU) and the attitude sensitivities.
:mod:`.local_flight`
    :func:`~.local_flight.solve_attitude_local`: the same Newton on the local adaptive mesh
    (``solver.grid: local``, the accurate default), refined level by level from a uniform
    base mesh.
:mod:`.fly`
    A loaded case mapped onto :func:`~.attitude.solve_attitude` or the local mesh's flight
    by its solver settings (what the CLI and nodes call).
"""
