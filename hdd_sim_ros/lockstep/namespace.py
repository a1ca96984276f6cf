"""A run's ROS namespace: valid by ROS's rules, and not in use by another run in the domain.

1. :func:`normalize` turns what a user types (``mysim``, ``/a/b``, ``a/b/``) into the absolute
   form the nodes get (``/mysim``, ``/a/b``) or raises ValueError with the rule it breaks
   (ROS names: tokens of letters, digits and ``_``, not starting with a digit, separated by
   single ``/``; rcl's ``rmw_validate_namespace``);
2. :func:`nodes_under` looks at the domain's graph (a short-lived rclpy node of its own,
   ``DISCOVERY_S`` of discovery) and lists the nodes already under that namespace, so a
   second run with the same namespace is refused before it starts instead of corrupting both.
"""
import re

__all__ = ["DISCOVERY_S", "nodes_under", "normalize"]

TOKEN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*$")
MAX_LENGTH = 255   # rmw's namespace limit (RMW_NAMESPACE_MAX_LENGTH, less room for node names)

DISCOVERY_S = 1.0
"""How long the graph is watched for nodes of another run before a run starts (it stops at the
first one found; a loaded host may discover later: the check is a guard, not a lock)."""


def normalize(text):
    """The absolute namespace of ``text`` ('' or '/' is the root, returned as '/')."""
    text = str(text).strip()
    if text in ("", "/"):
        return "/"
    body = text.strip("/") if not text.startswith("//") else None
    if body is None or "//" in body or len(body) + 1 > MAX_LENGTH:
        raise ValueError(f"--namespace {text!r}: not a valid ROS namespace (single '/' between names, "
                         f"at most {MAX_LENGTH} characters), e.g. /lab/run1")
    for token in body.split("/"):
        if not TOKEN.match(token):
            raise ValueError(f"--namespace {text!r}: {token!r} is not a valid ROS name (letters, digits and "
                             "'_', not starting with a digit), e.g. /lab/run1")
    return "/" + body


def nodes_under(namespace, domain_id, discovery_s=None, names=()):
    """Full names of the nodes of domain ``domain_id`` whose namespace is ``namespace`` or below it.

    The root namespace ``/`` holds every other tool of a lab: there only nodes called ``names``
    (the run's own) count."""
    import os
    import time

    import rclpy
    os.environ.setdefault("FASTDDS_BUILTIN_TRANSPORTS", "UDPv4")
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(domain_id))
    try:
        node = rclpy.create_node("hdd_sim_namespace_probe", context=context,
                                 start_parameter_services=False, enable_rosout=False)
        ns = namespace.rstrip("/")

        def taken(name, n_ns):
            if name == "hdd_sim_namespace_probe":
                return False
            if not ns:
                return n_ns == "/" and name in names
            return n_ns == ns or n_ns.startswith(ns + "/")
        found = []
        deadline = time.monotonic() + (DISCOVERY_S if discovery_s is None else discovery_s)
        while time.monotonic() < deadline and not found:
            found = sorted(f"{n_ns.rstrip('/')}/{name}" for name, n_ns in node.get_node_names_and_namespaces()
                           if taken(name, n_ns))
            time.sleep(0.05)
        node.destroy_node()
        return found
    finally:
        rclpy.try_shutdown(context=context)
