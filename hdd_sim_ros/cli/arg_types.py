"""argparse ``type=`` checks shared by the verbs: a bad flag ends with argparse's usage
line, the flag's name and exit code 2, before any work starts."""
import argparse
import math

MIN_GRID_NODES = 9
"""Smallest N of an N x N dynamic grid (``--grid``)."""


def _checked(kind: str, cast, ok):
    """A ``type=`` function: ``cast`` the text, accept a finite value with ``ok(value)``,
    else "expected <kind>, got <text>"."""
    def parse(text):
        try:
            value = cast(text)
        except ValueError:
            value = None
        if value is None or not (math.isfinite(value) and ok(value)):
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r}")
        return value
    return parse


positive_int = _checked("a positive integer", int, lambda v: v >= 1)
positive_float = _checked("a positive number", float, lambda v: v > 0)
non_negative_float = _checked("a number >= 0", float, lambda v: v >= 0)
grid_nodes = _checked(f"at least {MIN_GRID_NODES} nodes per side", int, lambda v: v >= MIN_GRID_NODES)
ROS_DOMAIN_IDS = range(0, 233)
"""Domain ids a ROS 2 (Fast DDS) participant accepts: 0..232."""
domain_id = _checked("a ROS domain id 0..232", int, lambda v: v in ROS_DOMAIN_IDS)


def ros_namespace(text):
    """A valid ROS namespace, absolute (``mysim`` -> ``/mysim``, ``/a/b/`` -> ``/a/b``)."""
    from hdd_sim_ros.lockstep.namespace import normalize
    try:
        return normalize(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc).partition(": ")[2]) from None
