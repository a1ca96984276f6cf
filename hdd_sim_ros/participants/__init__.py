"""Lockstep participants: the physics of each node behind the lockstep protocol, with no messaging of their own.

Each participant wraps a core model (hdd_sim_ros.core) and declares its lockstep inputs and
outputs; :class:`hdd_sim_ros.lockstep.participant.ParticipantRuntime` runs it over a bus.

1. ``shock_generator`` (shock_source.py): a(t) of the drive's base.
2. ``structural_integrator`` (structural.py): Newmark-beta on M, C, K with F = -M r a; with
   ``air_bearing: coupled`` the structure side of the two-way film coupling (an interface
   Newton on the slider-disk gap, core/coupled/interface.py); drive models through
   drive_outputs.py.
3. ``ramp_contact_monitor`` (ramp_monitor.py): disk-ramp contact, top and bottom.
4. ``air_bearing_solver`` (air_bearing.py): the slider's film: the steady flight, or in
   ``mode: transient`` the squeeze-film Reynolds equation answering the structure's gap every
   iteration (force, moments, their derivative, clearance), and the interface failure.

:func:`check_graph` holds the rules between them (the coupled film needs both ends).
"""
from hdd_sim_ros.participants.air_bearing import AirBearingParticipant
from hdd_sim_ros.participants.ramp_monitor import RampParticipant
from hdd_sim_ros.participants.shock_source import ShockParticipant
from hdd_sim_ros.participants.structural import StructuralParticipant

PARTICIPANTS = {cls.name: cls for cls in (ShockParticipant, StructuralParticipant, RampParticipant,
                                         AirBearingParticipant)}
"""Participant name -> participant class (one registry for launcher and nodes)."""


def check_graph(participants):
    """Rules between participants of one scenario (``{name: participant}``); ScenarioError names
    the field. The coupled film needs both ends: a structure that sends its gap
    (``structural_integrator.air_bearing: coupled`` or ``one_way``) and an air-bearing solver that
    answers (``mode: transient`` or ``linear``)."""
    from hdd_sim_ros.scenario import ScenarioError
    structure = participants.get("structural_integrator")
    film = participants.get("air_bearing_solver")
    sends = structure is not None and structure.cfg["air_bearing"] != "none"
    answers = film is not None and film.coupled
    if sends and not answers:
        raise ScenarioError(f"structural_integrator.air_bearing: {structure.cfg['air_bearing']} needs the "
                            "air_bearing_solver in lockstep_clock.participants with mode transient or linear"
                            + ("" if film is None else f" (its mode is {film.mode})"))
    if answers and not sends:
        raise ScenarioError(f"air_bearing_solver.mode: {film.mode} needs structural_integrator in "
                            "lockstep_clock.participants with air_bearing: coupled (or one_way)")


def output_types(participant):
    """(topic, message type) of a participant's outputs: its ``topics()`` if it declares them
    (outputs that exist only once something is solved), else those of ``outputs(0)``."""
    if hasattr(participant, "topics"):
        return list(participant.topics())
    return [(topic, type(msg)) for topic, msg in participant.outputs(0)]


__all__ = ["AirBearingParticipant", "PARTICIPANTS", "check_graph", "RampParticipant", "ShockParticipant", "StructuralParticipant",
           "output_types"]
