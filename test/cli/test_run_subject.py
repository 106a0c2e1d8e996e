"""``brhl run --subject / --gait``, ``brhl urdf --subject``, ``brhl knee-capacity --subject``.

Everything before a node starts, and the hanging loop run in one process (the replica of the
nodes' cores) on the subject's leg and on the subject's cycle.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from brhl_ros.analysis.summary_base import tracking_metrics
from brhl_ros.cli.main import main
from brhl_ros.cli.run_cmd import write_personal
from brhl_ros.cli.run_config import RunOptions, build_run
from brhl_ros.errors import ConfigError, GaitFileError, ParameterError
from brhl_ros.loop.replica import run_loop
from brhl_ros.models.gait import JOINTS, cycle_time_s
from brhl_ros.models.subject import Subject, gain_scales

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "gaitfile"))
import synthetic_trials as S  # noqa: E402


def _subject_file(path: Path, **keys) -> Path:
    path.write_text("subject:\n" + "".join(f"  {k}: {v}\n" for k, v in keys.items()))
    return path


@pytest.fixture
def tall(tmp_path):
    """Return the tall subject's file: 1.95 m, 100 kg."""
    return _subject_file(tmp_path / "tall.yaml", height_m=1.95, mass_kg=100.0)


@pytest.fixture(scope="module")
def walk_100(tmp_path_factory):
    """Winter's synthetic walk at 100 steps/min (5 strides, 0.5 deg noise), as a CSV with time."""
    d = tmp_path_factory.mktemp("walk_100")
    return S.write_csv(S.winter_trial(cycle_s=1.2), d / "walk.csv")


def _planned(options: RunOptions, out: Path):
    plan = build_run(options)
    if not plan.personal.default:
        write_personal(plan.personal, plan.config, out, options)
    return plan


def _tracking(plan, cycles: int) -> dict:
    trace = run_loop(plan.config, cycles)
    cadence = plan.config["gait_reference"]["cadence_steps_per_min"]
    return tracking_metrics(trace.run_data(), cycle_time_s(cadence)), trace


def test_a_subject_file_sizes_the_plant_and_scales_the_gains(tall, tmp_path):
    """--subject sets the plant's subject.*, Kp times the J ratio; the run writes its URDF."""
    default = build_run(RunOptions()).config
    plan = _planned(RunOptions(subject=tall), tmp_path / "subject")
    plant, pid = plan.config["plant"], plan.config["pid_controller"]
    assert plant["subject.height_m"] == 1.95 and plant["subject.mass_kg"] == 100.0
    assert plant["subject.thigh_length_m"] == 0.0  # from the table
    hip, knee = gain_scales(Subject(1.95, 100.0))
    assert pid["hip.kp"] == pytest.approx(default["pid_controller"]["hip.kp"] * hip, rel=1e-6)
    assert pid["knee.kp"] == pytest.approx(default["pid_controller"]["knee.kp"] * knee, rel=1e-6)
    assert Path(plant["urdf_path"]) == (tmp_path / "subject" / "brhl_leg.urdf").resolve()
    assert "subject.height_m" not in default["plant"]  # the default run is today's


def test_a_subject_section_of_the_configuration_and_set_over_it(tmp_path):
    """A configuration's subject: section is the run's subject; --set still has the last word."""
    config = _subject_file(tmp_path / "exp.yaml", height_m=1.55, mass_kg=50.0)
    plan = build_run(RunOptions(config=config, extra={"pid_controller": {"knee.kp": 321.0}}))
    assert plan.personal.subject == Subject(1.55, 50.0)
    assert plan.config["plant"]["subject.mass_kg"] == 50.0
    assert plan.config["pid_controller"]["knee.kp"] == 321.0


@pytest.mark.parametrize(
    "keys, message",
    [
        ({"height_m": 2.3, "mass_kg": 80.0}, "subject.height_m (2.3) must be in [1.4, 2.1] m"),
        ({"height_m": 1.7, "mass_kg": 30.0}, "subject.mass_kg (30.0) must be in [40.0, 150.0] kg"),
        ({"height_m": 1.7, "mass_kg": 70.0, "shank_length_m": 0.6},
         "subject.shank_length_m (0.6 m) is +43.5 % off the 0.418 m predicted for 1.7 m "
         "(allowed +/-20 %)"),
        ({"height_m": 1.7, "weight": 70.0}, "subject.weight is not a subject key"),
    ],
    ids=["height", "mass", "measured", "unknown"],
)
def test_a_bad_subject_is_one_line_before_anything_starts(keys, message, tmp_path, capsys):
    """A bad subject: `brhl run --subject` exits 2 with one line naming the file and key."""
    bad = _subject_file(tmp_path / "bad.yaml", **keys)
    assert main(["run", "--subject", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{bad}: {message}" in err, err
    assert not (tmp_path / "out").exists()


def test_the_walking_rig_refuses_a_subject_and_takes_a_gait_file(tall, walk_100):
    """--rig biped with another subject: one line, not there yet; with --gait: the gait's run."""
    with pytest.raises(ConfigError, match="not supported on the walking rig yet") as exc:
        build_run(RunOptions(rig="biped", subject=tall))
    assert "\n" not in str(exc.value)
    plan = build_run(RunOptions(rig="biped", gait=walk_100))
    assert plan.personal.cycle is not None
    cadence = round(plan.personal.cycle.cadence_steps_per_min, 6)
    for node in ("plant", "gait_reference", "pid_controller"):
        assert plan.config[node]["cadence_steps_per_min"] == cadence, node


def test_a_subject_with_a_urdf_of_ones_own_is_refused(tall):
    """plant.urdf_path and a subject: refused (the run writes the subject's URDF)."""
    config = tall.parent / "own_urdf.yaml"
    config.write_text("plant:\n  ros__parameters:\n    urdf_path: /tmp/x.urdf\n")
    with pytest.raises(ConfigError, match=r"plant.urdf_path \('/tmp/x.urdf'\) must be empty"):
        build_run(RunOptions(subject=tall, config=config))


def test_the_plant_refuses_a_subject_without_the_subjects_urdf(tall):
    """The plant given another subject and no URDF says which file it needs."""
    from brhl_ros.config import node_specs
    from brhl_ros.loop.plant import hanging_plant
    from brhl_ros.params.schema import with_defaults

    plan = build_run(RunOptions(subject=tall))
    values = with_defaults(node_specs("plant")[0], plan.config["plant"])
    with pytest.raises(ParameterError, match=r"urdf_path \(''\) must name the subject's URDF"):
        hanging_plant(values)


def test_the_tall_subject_tracks_within_the_floors(tall, tmp_path):
    """1.95 m / 100 kg on the hanging rig: hip within 0.5 and knee within 1.0 deg RMS."""
    m, trace = _tracking(_planned(RunOptions(subject=tall), tmp_path / "s"), 4)
    assert m["hip"]["rms_deg"] <= 0.5 and m["knee"]["rms_deg"] <= 1.0, m
    assert not trace.saturated[trace.command_stamp_ns > 1.2e9].any()


def test_the_small_subjects_loop_stays_out_of_saturation(tmp_path):
    """1.55 m / 50 kg: the scaled gains keep the muscles inside their pressures (knee < 2.5 deg).

    With the reference leg's gains the light leg's knee loop saturates 60 % of the time (7.3 deg
    RMS); the rest of the gap to 1.0 deg is the feedforward, still the reference leg's
    (docs/personalisation.md).
    """
    small = _subject_file(tmp_path / "small.yaml", height_m=1.55, mass_kg=50.0)
    m, trace = _tracking(_planned(RunOptions(subject=small), tmp_path / "s"), 4)
    assert m["hip"]["rms_deg"] <= 0.5 and m["knee"]["rms_deg"] <= 2.5, m
    assert not trace.saturated[trace.command_stamp_ns > 1.2e9].any()


def test_a_gait_file_is_played_at_the_subjects_cadence(walk_100, tmp_path):
    """--gait: the subject's cadence (100 within 1 %), its cycle as the reference, tracked."""
    from brhl_ros.gaitfile.load import GaitSource, gait_reference_from_file

    plan = _planned(RunOptions(gait=walk_100), tmp_path / "s")
    cadence = plan.config["gait_reference"]["cadence_steps_per_min"]
    assert cadence == pytest.approx(100.0, rel=0.01)
    assert plan.config["plant"]["cadence_steps_per_min"] == cadence
    table = Path(plan.config["gait_reference"]["gait_table_path"])
    assert plan.config["plant"]["gait_table_path"] == str(table)
    assert table.read_text().startswith("# the right leg's mean cycle of ")
    m, trace = _tracking(plan, 3)
    assert m["hip"]["rms_deg"] <= 0.5 and m["knee"]["rms_deg"] <= 1.0, m
    expected, _ = gait_reference_from_file(GaitSource(walk_100))
    t = trace.reference_stamp_ns[::37] / 1e9
    want = np.array([expected.sample(x)[0] for x in t])
    np.testing.assert_allclose(trace.reference_position[::37], want, atol=1e-6)
    assert len(JOINTS) == want.shape[1]


def test_the_walking_rig_walks_a_gait_file_as_its_healthy_side(walk_100, tmp_path):
    """--rig biped --gait: the artificial knee's reference is the file's knee; the rig walks."""
    from brhl_ros.gaitfile.load import GaitSource, gait_reference_from_file
    from brhl_ros.loop.biped_replica import run_biped_loop
    from brhl_ros.sim.walking_reference import START_PHASE

    plan = _planned(RunOptions(rig="biped", gait=walk_100), tmp_path / "s")
    table = plan.config["plant"]["gait_table_path"]
    assert table and all(plan.config[n]["gait_table_path"] == table
                         for n in ("gait_reference", "pid_controller"))
    trace = run_biped_loop(plan.config, 3, None)
    assert trace.collapse is None
    expected, _ = gait_reference_from_file(GaitSource(walk_100))
    assert trace.cycle_s == pytest.approx(expected.cycle_s, rel=1e-6)
    t = trace.stamp_ns[::29] / 1e9 + START_PHASE * trace.cycle_s  # the rig starts at that phase
    want = np.array([expected.sample(x)[0][1] for x in t])
    np.testing.assert_allclose(trace.reference[::29, 1], want, atol=1e-6)


def test_a_bad_gait_file_is_one_line_before_anything_starts(tmp_path, capsys):
    """--gait with a file that has no stride: exit 2, one line naming the file."""
    bad = tmp_path / "short.csv"
    bad.write_text("time,hip,knee,ankle\n0.0,10,5,0\n0.01,10,5,0\n")
    assert main(["run", "--gait", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(bad) in err, err
    with pytest.raises(GaitFileError):
        build_run(RunOptions(gait=bad))


def test_urdf_subject_writes_the_subjects_leg_and_checks_it(tall, tmp_path, capsys):
    """The tall leg from `brhl urdf --subject`; --check passes on it and fails on the default."""
    from brhl_ros.resources import share_file

    out = tmp_path / "tall.urdf"
    assert main(["urdf", "--subject", str(tall), "--out", str(out)]) == 0
    assert main(["urdf", "--subject", str(tall), "--check", str(out)]) == 0
    committed = share_file("urdf", "brhl_leg.urdf")
    assert main(["urdf", "--subject", str(tall), "--check", str(committed)]) == 1
    assert f"--subject {tall}" in capsys.readouterr().err
    assert out.read_text() != committed.read_text()
    assert main(["urdf", "--rig", "biped", "--subject", str(tall)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not supported on the walking rig yet" in err


def test_knee_capacity_of_a_heavy_subject_names_the_shortfall_and_the_fix(tmp_path, capsys):
    """150 kg: the PAM knee falls short in loading response; a radius or a pressure closes it."""
    heavy = _subject_file(tmp_path / "heavy.yaml", height_m=2.05, mass_kg=150.0)
    assert main(["knee-capacity", "--step-deg", "45", "--subject", str(heavy)]) == 0
    out = capsys.readouterr().out
    assert "smallest capacity/demand over the swing: 2.41 at 92 %" in out
    assert "smallest capacity/demand over the whole cycle: 0.88 at 14 %" in out
    assert "short by 10.9 N m (12 % of the demand there)" in out
    assert "closed by a sprocket of r = 83.5 mm or a supply of p_max = 675 kPa (above the " \
           "muscle's rated 600 kPa)" in out
    assert main(["knee-capacity", "--step-deg", "45"]) == 0
    out = capsys.readouterr().out
    assert "smallest capacity/demand over the whole cycle: 1.76 at 14 %" in out
    assert "short by" not in out
