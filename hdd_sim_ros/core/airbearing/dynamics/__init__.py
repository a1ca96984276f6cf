"""hdd_sim_ros.core.airbearing.dynamics: the slider in time and its air-bearing modes.

Modules
-------
:mod:`.film`
    The transient film as a force element of a structural integrator (trial/commit), valid
    from contact (floored gap, contact law) to micrometre clearances.
:mod:`.linear_film`
    The film linearized at its steady flight, with the same interface (the plumbing check of
    the coupling, and the drive's linear stand-in served over it).
:mod:`.slider_dynamics`
    The 3-DOF rigid slider on the transient air bearing (eqs. 5.20-5.22): Newmark with a
    Newton iteration per step.
:mod:`.modal_id`
    Eigensystem Realization Algorithm: modes from a free response (reference 6.3).
:mod:`.tap_test`
    Tap a flying slider and identify its air-bearing modes.
:mod:`.modal_stiffness`
    The 3-DOF stiffness and damping from the identified poles and shapes; each mode's modal
    mass, stiffness and damping (reference 6.3, Figs. 6.14-6.17).
:mod:`.stability`
    One bit-pattern design (height, recess ratio, pitch) flown, tapped and judged stable or not.
"""
