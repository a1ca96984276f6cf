"""``--namespace``: any valid ROS namespace (nested, with or without the leading slash) is
accepted, an invalid one refused with a one-line message, and one already in use in the
domain refused before the run starts (issue 10 item 5)."""
import pytest

from conftest import SCENARIO
from hdd_sim_ros.lockstep.namespace import normalize, nodes_under


@pytest.mark.parametrize("text, expected", [("mysim", "/mysim"), ("/mysim", "/mysim"), ("/a/b", "/a/b"),
                                            ("a/b/", "/a/b"), ("/lab_1/run_2", "/lab_1/run_2"), ("/", "/")])
def test_valid_namespaces_are_made_absolute(text, expected):
    assert normalize(text) == expected


@pytest.mark.parametrize("text", ["1run", "/a//b", "/a/b-c", "my sim", "/a/~b", "//a", "/a/" + "x" * 300])
def test_invalid_namespace_is_refused_in_one_line(cli_here, tmp_path, text):
    with pytest.raises(ValueError, match="--namespace"):
        normalize(text)
    proc = cli_here(["run", SCENARIO, "--layout", "single", "--bag", tmp_path / "run", "--namespace", text])
    assert proc.returncode == 2
    assert "--namespace" in proc.stderr and "Traceback" not in proc.stderr
    assert len([line for line in proc.stderr.splitlines() if "error" in line]) == 1


@pytest.mark.slow
def test_namespace_in_use_in_the_domain_is_refused_at_start(cli_here, tmp_path, monkeypatch):
    import rclpy
    from conftest import cli_env
    from hdd_sim_ros.lockstep import namespace
    monkeypatch.setattr(namespace, "DISCOVERY_S", 10.0)   # a loaded test machine discovers slowly
    domain = cli_env()["ROS_DOMAIN_ID"]
    monkeypatch.setenv("ROS_DOMAIN_ID", domain)
    monkeypatch.setenv("FASTDDS_BUILTIN_TRANSPORTS", "UDPv4")
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(domain))
    other = rclpy.create_node("shock_generator", namespace="/lab/run1", context=context)
    try:
        assert nodes_under("/lab", domain, discovery_s=10.0) == ["/lab/run1/shock_generator"]
        assert nodes_under("/", domain, discovery_s=0.5, names=("lockstep_clock",)) == []   # root: only the run's names
        proc = cli_here(["run", SCENARIO, "--bag", tmp_path / "run", "--namespace", "lab/run1"])
        assert proc.returncode == 2, proc.stderr
        assert "--namespace /lab/run1: in use" in proc.stderr and "/lab/run1/shock_generator" in proc.stderr
        assert not (tmp_path / "run" / "bag").exists()
    finally:
        other.destroy_node()
        rclpy.try_shutdown(context=context)
