"""``ros2 run hdd_sim_ros shock_generator``: the shock_generator lockstep participant (physics in participants/shock_source.py)."""
import sys

from hdd_sim_ros.participants.shock_source import ShockParticipant
from hdd_sim_ros.nodes._common import run_participant


def main(args=None):
    return run_participant(ShockParticipant, args)


if __name__ == "__main__":
    sys.exit(main())
