"""Shared pytest configuration: the checkout is importable without installation."""
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import dataclasses
import itertools
import os
import subprocess

import pytest

SCENARIO = ROOT / "config" / "scenarios" / "default_shock.yaml"
_DOMAINS = itertools.count(os.getpid() % 50 * 4 + 20)


def cli_env():
    """Environment for a run in its own ROS domain (parallel tests never hear each other)."""
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(next(_DOMAINS) % 230)
    # UDP only: processes these tests SIGKILL would otherwise leave Fast DDS shared-memory
    # port locks in /dev/shm that slow down and disturb discovery in later tests
    env["FASTDDS_BUILTIN_TRANSPORTS"] = "UDPv4"
    env["PYTHONPATH"] = str(ROOT)
    return env


@pytest.fixture(scope="session")
def hdd_sim_script(tmp_path_factory):
    """The ``hdd-sim`` script exactly as ``bootstrap.py`` writes it, for this interpreter."""
    import bootstrap
    script = tmp_path_factory.mktemp("bin") / "hdd-sim"
    script.write_text(bootstrap.launcher_text(sys.executable))
    script.chmod(0o755)
    return script


@pytest.fixture
def run_cli(hdd_sim_script):
    """Run ``hdd-sim ARGS`` in a subprocess, through the launcher users run; returns the
    CompletedProcess."""
    def run(args, timeout=120):
        return subprocess.run([str(hdd_sim_script), *map(str, args)], cwd=ROOT,
                              env=cli_env(), capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)
    return run


@dataclasses.dataclass(frozen=True)
class CliResult:
    """What ``hdd-sim`` left: exit code and the text it printed."""

    returncode: int
    stdout: str
    stderr: str


@pytest.fixture
def cli_here(capsys):
    """Run ``hdd-sim ARGS`` in this process (bad-input checks: no interpreter start per case).

    An exception escaping the command fails the test, as a traceback would in a real run."""
    from hdd_sim_ros.cli.main import main

    def run(args):
        capsys.readouterr()
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:   # argparse refuses an argument with exit status 2
            code = exc.code if isinstance(exc.code, int) else 1
        out = capsys.readouterr()
        return CliResult(code, out.out, out.err)
    return run


@pytest.fixture(scope="module")
def client():
    """A dask client of 2 in-process workers (thread each) for the sweep engines' tests."""
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


class StandInParticipant:
    """An in-process lockstep participant for clock tests: reports each tick's attempt final
    at once, or cut where ``cut(tick)`` says so (a stretch that needs small steps); counts the
    attempts it saw."""

    def __init__(self, bus, name, cut=None, dt_max_ns=0):
        from hdd_sim_ros.lockstep import protocol as proto
        self.proto, self.bus, self.name, self.cut, self.dt_max_ns = proto, bus, name, cut, dt_max_ns
        self.attempts = 0
        bus.subscribe(proto.TICK_TOPIC, proto.Int64MultiArray, self._on_tick)

    def _on_tick(self, msg):
        proto = self.proto
        tick = proto.decode_tick(msg)
        if tick.command == proto.CMD_STOP:
            self.bus.publish(proto.REPORT_TOPIC, proto.encode_report(
                proto.Report(self.name, tick.step, 0, tick.t_ns, proto.STOPPED)))
            return
        self.attempts += 1
        status = proto.CUT if self.cut is not None and self.cut(tick) else proto.FINAL
        self.bus.publish(proto.DATA_PREFIX + self.name, proto.encode_data(
            tick, (), (), status=status, dt_max_ns=self.dt_max_ns))

