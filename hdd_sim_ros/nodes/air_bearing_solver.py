"""``ros2 run hdd_sim_ros air_bearing_solver``: the air_bearing_solver lockstep participant (physics in core/airbearing/, adapter in participants/air_bearing.py)."""
import sys

from hdd_sim_ros.participants.air_bearing import AirBearingParticipant
from hdd_sim_ros.nodes._common import run_participant


def main(args=None):
    return run_participant(AirBearingParticipant, args)


if __name__ == "__main__":
    sys.exit(main())
