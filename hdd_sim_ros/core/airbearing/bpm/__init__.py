"""hdd_sim_ros.core.airbearing.bpm: flight over bit-patterned media (reference chapter 5).

Modules
-------
:mod:`.homogenization`
    The homogenization cell problems (eqs. 5.16-5.17) of a lattice of islands, the effective
    H^3 and Couette gap tabulated per pattern, and the averaging method (eqs. 5.4-5.5).
"""
