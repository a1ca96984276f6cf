"""hdd_sim_ros.core.integrate: time integration shared by the structure, the contacts and the slider.

Modules
-------
:mod:`.newmark`
    Newmark-beta (dissertation eqs. 2.49-2.58) with equality constraints, impulsive loads,
    time-varying bearing blocks and one-step compliances: ``NewmarkSolver.step(state, dt_ns, F)``.
:mod:`.block_factor`
    The linear solves of a Newmark step: the constant part factored once, the time-varying
    bearing blocks by a Woodbury update or the block (Schur) factorization of eq. 2.58.
"""
