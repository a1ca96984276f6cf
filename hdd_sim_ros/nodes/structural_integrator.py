"""``ros2 run hdd_sim_ros structural_integrator``: the structural_integrator lockstep participant (physics in participants/structural.py)."""
import sys

from hdd_sim_ros.participants.structural import StructuralParticipant
from hdd_sim_ros.nodes._common import run_participant


def main(args=None):
    return run_participant(StructuralParticipant, args)


if __name__ == "__main__":
    sys.exit(main())
