"""Declared parameters (issue 14 item 1): every node declares its schema's fields with type,
description, range and read-only flag (generated from hdd_sim_ros.schemas, not written twice),
and a set request through the parameter services is checked by the scenario file's check and
refused with its reason."""
import threading

import pytest
import rclpy
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, ListParameters, SetParameters
from rclpy.executors import SingleThreadedExecutor

from conftest import cli_env
from hdd_sim_ros.nodes.parameters import TYPES, SchemaNode
from hdd_sim_ros.schemas import node_schemas
from hdd_sim_ros.scenario import ScenarioError

SCHEMAS = node_schemas()


@pytest.fixture
def ros():
    """An rclpy context in a domain of its own, with an executor spinning in a thread."""
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(cli_env()["ROS_DOMAIN_ID"]))
    executor = SingleThreadedExecutor(context=context)
    thread = threading.Thread(target=executor.spin, daemon=True)
    yield context, executor, thread
    executor.shutdown(timeout_sec=1.0)
    rclpy.try_shutdown(context=context)


def _call(node, srv_type, name, request):
    client = node.create_client(srv_type, name)
    assert client.wait_for_service(timeout_sec=10.0), name
    future = client.call_async(request)
    done = threading.Event()
    future.add_done_callback(lambda _: done.set())
    assert done.wait(10.0), f"{name}: no answer"
    return future.result()


def _value(v):
    if isinstance(v, float):
        return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v)
    return ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=v)


def test_parameter_services_list_describe_and_refuse_with_the_file_check_reason(ros):
    context, executor, thread = ros
    schema = SCHEMAS["lockstep_clock"]
    node = SchemaNode("lockstep_clock", schema, context=context)
    probe = rclpy.create_node("param_probe", context=context)
    executor.add_node(node)
    executor.add_node(probe)
    thread.start()
    names = _call(probe, ListParameters, "/lockstep_clock/list_parameters", ListParameters.Request()).result.names
    assert set(schema.names()) <= set(names)
    described = _call(probe, DescribeParameters, "/lockstep_clock/describe_parameters",
                      DescribeParameters.Request(names=schema.names())).descriptors
    for f, d in zip(schema.fields, described):
        assert d.name == f.name and d.type == TYPES[f.kind] and d.description, d
        assert d.read_only is (not f.live)
    rtf = described[schema.names().index("real_time_factor")]
    assert rtf.floating_point_range[0].from_value == 0.0   # the range of the schema's minimum
    with pytest.raises(ScenarioError) as file_check:   # what the scenario file's check says of -1
        schema.parse({"participants": ["shock_generator"], "duration_ms": 1.0, "real_time_factor": -1.0})
    answer = _call(probe, SetParameters, "/lockstep_clock/set_parameters", SetParameters.Request(parameters=[
        ParameterMsg(name="real_time_factor", value=_value(-1.0))])).results[0]
    assert not answer.successful and answer.reason == str(file_check.value)
    answer = _call(probe, SetParameters, "/lockstep_clock/set_parameters", SetParameters.Request(parameters=[
        ParameterMsg(name="real_time_factor", value=_value(2.0))])).results[0]
    assert answer.successful and node.get_parameter("real_time_factor").value == 2.0
    answer = _call(probe, SetParameters, "/lockstep_clock/set_parameters", SetParameters.Request(parameters=[
        ParameterMsg(name="result_path", value=_value("/tmp/x"))])).results[0]
    assert not answer.successful and "read-only" in answer.reason   # read once at start: a change means nothing


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_every_node_declares_its_schema(ros, name):
    node = SchemaNode(name, SCHEMAS[name], context=ros[0])
    for f in SCHEMAS[name].fields:
        d = node.describe_parameter(f.name)
        assert d.type == TYPES[f.kind] and d.description
        if f.minimum is not None:
            assert d.floating_point_range or d.integer_range
    node.destroy_node()


def test_every_node_module_has_a_schema():
    from pathlib import Path
    nodes = {p.stem for p in (Path(__file__).parents[1] / "hdd_sim_ros" / "nodes").glob("*.py")
             if not p.stem.startswith("_") and p.stem not in ("parameters", "interfaces")}
    assert nodes == set(SCHEMAS), nodes ^ set(SCHEMAS)


def test_the_topics_and_services_table_matches_the_code():
    from pathlib import Path

    from hdd_sim_ros.nodes.interfaces import render
    text = (Path(__file__).parents[1] / "hdd_sim_ros" / "nodes" / "README.md").read_text()
    table = text.split("<!-- interfaces:begin -->\n")[1].split("\n<!-- interfaces:end -->")[0]
    assert table == render(), "regenerate it: python -m hdd_sim_ros.nodes.interfaces"


def test_open_prefix_keys_of_the_parameter_file_are_declared(ros, tmp_path):
    from hdd_sim_ros import scenario as scn
    path = tmp_path / "params.yaml"
    scn.to_params_file({"structural_integrator": {"model": "drive", "drive.dimple.contact": True}}, path)
    node = SchemaNode("structural_integrator", SCHEMAS["structural_integrator"],
                      argv=["x", "--ros-args", "--params-file", str(path)], context=ros[0])
    assert node.has_parameter("drive.dimple.contact")
    assert node.describe_parameter("drive.dimple.contact").dynamic_typing
    node.destroy_node()
