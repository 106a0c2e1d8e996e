"""best.yaml: a layer that brhl run's configuration lays over the defaults as the trial ran."""

from __future__ import annotations

import optuna
import pytest

from brhl_ros.cli.run_config import RunOptions, build_config
from brhl_ros.config import load_experiment
from brhl_ros.tune.metrics import limits_for
from brhl_ros.tune.output import best_yaml
from brhl_ros.tune.space import default_space
from brhl_ros.tune.trial import TuneSetup, trial_config, trial_layer


def _setup(target, layers=None):
    space = default_space(target)
    objective = "knee_rms_deg" if target == "hanging" else "follow_knee_rms_deg"
    return TuneSetup(target, 20, space, (objective,), limits_for(target, []), layers or {})


def _trial(setup):
    values = {p.key: p.low + 0.3 * (p.high - p.low) for p in setup.space.params}
    return optuna.trial.create_trial(
        params=values,
        distributions={
            p.key: optuna.distributions.FloatDistribution(p.low, p.high, log=p.log)
            for p in setup.space.params
        },
        value=1.0,
    ), values


@pytest.mark.parametrize("target", ["impedance", "echo", "damper", "hanging"])
def test_brhl_run_with_best_yaml_runs_the_trials_configuration(tmp_path, target):
    """build_config(--config best.yaml) equals the trial's configuration, node by node."""
    setup = _setup(target, {"pam_driver": {"valves": "ideal"}})
    trial, values = _trial(setup)
    path = tmp_path / "best.yaml"
    path.write_text(best_yaml(setup, trial, "s"))
    run, _ = build_config(RunOptions(
        config=path, cycles=setup.cycles, rig=setup.rig.value, ibl=setup.scheme or "passive"))
    assert run == trial_config(setup, trial_layer(setup, values))
    for key, value in values.items():
        node, _, name = key.partition(".")
        assert run[node][name] == value
    assert run["pam_driver"]["valves"] == "ideal"


def test_best_yaml_is_a_configuration_file_naming_its_trial_and_command(tmp_path):
    """The file loads as a configuration (the rig chosen by it) and says how to run it."""
    setup = _setup("echo")
    trial, values = _trial(setup)
    text = best_yaml(setup, trial, "echo-study")
    path = tmp_path / "best.yaml"
    path.write_text(text)
    loaded = load_experiment(path)
    assert loaded["plant"] == {"rig": "biped"}
    assert loaded["ibl_controller"] == {k.partition(".")[2]: v for k, v in values.items()}
    assert "# run it: brhl run --rig biped --ibl echo --cycles 20 --config best.yaml" in text


def test_a_files_faults_and_subject_reach_every_trial_and_best_yaml(tmp_path):
    """A file's faults: and subject: are in the setup (JSON round trip), each trial, best.yaml."""
    fault = "command_loss:knee@2+0.1"  # the canonical spec, as brhl run gives it the plant
    setup = TuneSetup(
        "damper", 20, default_space("damper"), ("follow_knee_rms_deg",),
        limits_for("damper", []), {}, {"faults": [fault]},
    )
    again = TuneSetup.from_json(setup.to_json())
    assert again.sections == {"faults": [fault]}
    trial, values = _trial(again)
    config = trial_config(again, trial_layer(again, values))
    assert config["plant"]["faults"] == [fault]
    path = tmp_path / "best.yaml"
    path.write_text(best_yaml(again, trial, "s"))
    run, _ = build_config(RunOptions(config=path, cycles=20, rig="biped", ibl="damper"))
    assert run == config
    subject = {"height_m": 1.60, "mass_kg": 60.0}
    hanging = TuneSetup(
        "hanging", 10, default_space("hanging"), ("knee_rms_deg",), limits_for("hanging", []),
        {}, {"subject": subject},
    )
    trial, values = _trial(hanging)
    config = trial_config(hanging, trial_layer(hanging, values))
    plain = trial_config(_setup("hanging"), trial_layer(_setup("hanging"), values))
    assert config["plant"]["subject.mass_kg"] == 60.0 and "subject.mass_kg" not in plain["plant"]
    placed = trial_config(hanging, trial_layer(hanging, values), tmp_path / "trial")
    assert (tmp_path / "trial" / "brhl_leg.urdf").samefile(placed["plant"]["urdf_path"])
