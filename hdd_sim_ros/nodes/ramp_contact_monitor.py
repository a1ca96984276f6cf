"""``ros2 run hdd_sim_ros ramp_contact_monitor``: the ramp_contact_monitor lockstep participant (physics in participants/ramp_monitor.py)."""
import sys

from hdd_sim_ros.participants.ramp_monitor import RampParticipant
from hdd_sim_ros.nodes._common import run_participant


def main(args=None):
    return run_participant(RampParticipant, args)


if __name__ == "__main__":
    sys.exit(main())
