"""Virtual hosts on one machine: Linux network namespaces joined by a bridge (root only).

Each host is a network namespace with its own loopback and one Ethernet link (a veth pair
whose other end is a port of a bridge living in a namespace of its own), an IPv4 address on
one /24 and a multicast route, so DDS discovers its peers over the bridge by multicast as it
would on a LAN, and traffic between hosts never touches the machine's own interfaces or
firewall. Used by the multi-host test and ``bench/lockstep_overhead.py --layout hosts``.

1. ``lan = VirtualLan(["a", "b", "c"])`` creates the namespaces (``unavailable()`` first
   tells why it cannot be done here: not root, no ``ip``);
2. ``lan.command("a", argv)`` is ``argv`` run on host ``a`` (``ip netns exec``);
3. ``lan.close()`` deletes every namespace it created (veths and bridge go with them); use
   it in a ``finally`` or as a context manager, after the processes on the hosts have ended.
"""
import dataclasses
import os
import shutil
import subprocess

SUBNET = "10.231.7"
"""The hosts' /24: host i (from 0) is ``SUBNET.(i + 1)``."""

MULTICAST_ROUTE = "224.0.0.0/4"
"""Route for multicast (DDS discovery: 239.255.0.1): a namespace has no default route."""

__all__ = ["Host", "VirtualLan", "unavailable"]


@dataclasses.dataclass(frozen=True)
class Host:
    """One virtual host: its name, its network namespace and its IPv4 address."""

    name: str
    netns: str
    address: str


def _ip(*args):
    proc = subprocess.run(["ip", *args], capture_output=True, text=True, stdin=subprocess.DEVNULL)
    if proc.returncode != 0:
        raise OSError(f"ip {' '.join(args)}: {proc.stderr.strip() or f'exit code {proc.returncode}'}")
    return proc.stdout


def unavailable():
    """Why network namespaces cannot be made here ("" when they can)."""
    if shutil.which("ip") is None:
        return "the ip command (iproute2) is not installed"
    if os.geteuid() != 0:
        return "network namespaces need root (CAP_SYS_ADMIN, CAP_NET_ADMIN)"
    probe = f"hddprobe{os.getpid()}"
    try:
        _ip("netns", "add", probe)
    except OSError as exc:
        return f"cannot create a network namespace: {exc}"
    try:
        _ip("netns", "del", probe)
    except OSError:
        pass
    return ""


class VirtualLan:
    """Hosts ``names`` on one bridged /24 (see the module docstring)."""

    def __init__(self, names, prefix=None):
        self.prefix = prefix or f"hdd{os.getpid()}"
        self.hosts = {}
        self._created = []
        bridge = f"{self.prefix}-br"
        try:
            self._add_netns(bridge)
            _ip("-n", bridge, "link", "add", "br0", "type", "bridge", "mcast_snooping", "0")
            _ip("-n", bridge, "link", "set", "br0", "up")
            for i, name in enumerate(names):
                netns = f"{self.prefix}-{name}"
                self._add_netns(netns)
                address = f"{SUBNET}.{i + 1}"
                _ip("link", "add", "eth0", "netns", netns, "type", "veth", "peer", "name", f"port{i}",
                    "netns", bridge)
                _ip("-n", bridge, "link", "set", f"port{i}", "master", "br0", "up")
                _ip("-n", netns, "link", "set", "lo", "up")
                _ip("-n", netns, "addr", "add", f"{address}/24", "dev", "eth0")
                _ip("-n", netns, "link", "set", "eth0", "multicast", "on", "up")
                _ip("-n", netns, "route", "add", MULTICAST_ROUTE, "dev", "eth0")
                self.hosts[name] = Host(name, netns, address)
        except BaseException:
            self.close()
            raise

    def _add_netns(self, netns):
        _ip("netns", "add", netns)
        self._created.append(netns)

    def command(self, name, argv):
        """``argv`` run on host ``name``."""
        return ["ip", "netns", "exec", self.hosts[name].netns, *map(str, argv)]

    def close(self):
        """Delete every namespace this LAN created (idempotent)."""
        while self._created:
            netns = self._created.pop()
            try:
                _ip("netns", "del", netns)
            except OSError:
                pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
