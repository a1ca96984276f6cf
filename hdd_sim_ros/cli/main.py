"""``hdd-sim``: the user command line (one dispatcher, one module per verb)."""
import argparse
import sys

from hdd_sim_ros.cli import analyze
from hdd_sim_ros.cli import critical
from hdd_sim_ros.cli import dynamics
from hdd_sim_ros.cli import modes
from hdd_sim_ros.cli import opshock
from hdd_sim_ros.cli import play
from hdd_sim_ros.cli import run
from hdd_sim_ros.cli import stability
from hdd_sim_ros.cli import steady
from hdd_sim_ros.cli import transition

VERBS = {"run": run, "analyze": analyze, "play": play, "steady": steady, "dynamics": dynamics, "opshock": opshock,
         "modes": modes, "critical": critical, "transition": transition,
         "stability": stability}


def main(argv=None):
    parser = argparse.ArgumentParser(prog="hdd-sim", description="Head-disk interface simulator (ROS 2 node graph).")
    sub = parser.add_subparsers(dest="verb", required=True)
    for name, module in VERBS.items():
        module.add_arguments(sub.add_parser(name, help=module.__doc__.splitlines()[0], description=module.__doc__,
                                            formatter_class=argparse.RawDescriptionHelpFormatter))
    args = parser.parse_args(argv)
    return VERBS[args.verb].main(args)


if __name__ == "__main__":
    sys.exit(main())
