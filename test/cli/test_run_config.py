"""`brhl run`'s configuration: the command line's choices over the default experiment, checked."""

import math

import pytest

from brhl_ros.cli.graph import HANGING
from brhl_ros.cli.run_config import RunOptions, build_config, parse_set
from brhl_ros.errors import ConfigError
from brhl_ros.models.gait import cycle_time_s


def test_duration_covers_the_cycles_in_whole_control_periods():
    """3 cycles at 105 steps/min: the plant runs the whole 5 ms periods covering 3 gait cycles."""
    config, _ = build_config(RunOptions(cycles=3))
    duration = config["plant"]["duration_s"]
    periods = duration / 0.005
    assert math.isclose(periods, round(periods)) and duration >= 3 * cycle_time_s(105.0)
    assert duration - 3 * cycle_time_s(105.0) < 0.005


def test_the_plant_waits_for_the_supervisor_and_the_deadline_follows_the_stall_timeout():
    """The plant starts on /brhl/start, stays after its run, and gives up at the stall timeout.

    Its first cycle may wait as long as the graph may take to match (discovery).
    """
    config, _ = build_config(RunOptions(stall_timeout_s=0.6, match_timeout_s=12.0))
    plant = config["plant"]
    assert plant["start_timeout_s"] == 12.0
    assert (plant["autostart"], plant["exit_when_done"], plant["command_timeout_s"]) == (
        False,
        False,
        0.6,
    )


def test_every_node_of_the_graph_is_configured():
    """The configuration holds a section for every node brhl run starts."""
    config, source = build_config(RunOptions())
    assert set(config) == set(HANGING.nodes) and source.endswith("brhl.yaml")


def test_cadence_outside_the_gait_range_is_refused():
    """--cadence 140 is refused naming the option, the value and the range."""
    with pytest.raises(ConfigError, match=r"--cadence \(140.0\) must be in \[95, 125\]"):
        build_config(RunOptions(cadence=140.0))


def test_command_line_values_are_checked_like_a_file():
    """--set pid_controller.knee.kp:=-1 is refused by the parameter's own range."""
    with pytest.raises(ConfigError, match="knee.kp"):
        build_config(RunOptions(extra=parse_set(["pid_controller.knee.kp:=-1.0"])))


@pytest.mark.parametrize(
    "item, word",
    [("knee.kp=5", "must look like node.parameter:=value"), ("nobody.x:=1", "unknown node")],
)
def test_malformed_set_items_are_refused(item, word):
    """A --set item without node.parameter:=value, or naming an unknown node, is refused."""
    with pytest.raises(ConfigError, match=word):
        parse_set([item])


def test_a_set_value_that_is_not_yaml_is_refused():
    """A --set value YAML cannot read is one ConfigError quoting the item."""
    with pytest.raises(ConfigError, match=r"'pid_controller.knee.kp:=\[1,': the value is not"):
        parse_set(["pid_controller.knee.kp:=[1,"])


@pytest.mark.parametrize("ibl, mode, fault, words", [
    ("damper", None, "node_freeze:ibl_controller@1+0.2", "a node freeze needs --mode realtime"),
    ("passive", "realtime", "node_freeze:ibl_controller@1+0.2",
     "this run has no ibl_controller node"),
    ("passive", None, "command_loss:knee@1+0.1", "the passive knee takes no command"),
    ("passive", None, "sensor_bias:knee_angle@1+0.1", "sensor faults act on what the package's"),
])
def test_a_fault_the_run_cannot_apply_is_refused_before_it_starts(ibl, mode, fault, words):
    """A freeze in lockstep or of a node not started; a command or sensor fault, no controller."""
    options = RunOptions(rig="biped", ibl=ibl, mode=mode, cycles=4, faults=[fault])
    with pytest.raises(ConfigError, match=words) as exc:
        build_config(options)
    assert fault in str(exc.value) and "\n" not in str(exc.value)


def test_a_node_freeze_goes_to_the_plant_in_a_realtime_run():
    """In realtime a freeze of the controller is checked and given the plant, canonical."""
    config, _ = build_config(RunOptions(rig="biped", ibl="damper", mode="realtime", cycles=4,
                                        faults=["node_freeze:ibl_controller@1.0+0.2"]))
    assert config["plant"]["faults"] == ["node_freeze:ibl_controller@1+0.2"]


def test_every_node_that_builds_the_reference_plans_for_the_rig_that_runs():
    """--set plant.biped.sole_stiffness_n_m and bws_fraction reach plan.* of the three nodes."""
    from brhl_ros.params.ibl_controller import REFERENCE_NODES

    config, _ = build_config(RunOptions(rig="biped", cycles=2, extra=parse_set([
        "plant.biped.sole_stiffness_n_m:=30000.0", "plant.biped.bws_fraction:=0.2"])))
    for node in REFERENCE_NODES:
        assert config[node]["plan.sole_stiffness_n_m"] == 30000.0, node
        assert config[node]["plan.bws_fraction"] == 0.2, node
        assert config[node]["plan.weight_n"] == config["plant"]["plan.weight_n"] > 700.0


def test_the_plant_refuses_a_plan_that_is_not_its_rigs():
    """A plant on 30 kN/m soles with the reference planned for the default: refused, named."""
    from brhl_ros.errors import ParameterError
    from brhl_ros.params import plant as plant_params
    from brhl_ros.params.plant import check_reference_plan
    from brhl_ros.params.schema import with_defaults

    values = with_defaults(plant_params.PARAMS, {"rig": "biped",
                                                 "biped.sole_stiffness_n_m": 30000.0})
    with pytest.raises(ParameterError, match=r"plan.sole_stiffness_n_m \(0.0, i.e. 150000\) must "
                                             r"be the rig's 30000"):
        check_reference_plan(values)
    check_reference_plan({**values, **plant_params.reference_plan(values)})
