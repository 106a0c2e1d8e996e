"""`brhl tune`'s command line: every bad input is one line before anything runs."""

from __future__ import annotations

import pytest

from brhl_ros.cli.main import main


@pytest.mark.parametrize("argv,message", [
    (["--rig", "hanging", "--ibl", "echo"], "--ibl echo: the hanging rig has no prosthesis"),
    (["--rig", "biped"], "--ibl (None): brhl tune tunes one of impedance, echo, damper"),
    (["--rig", "biped", "--ibl", "echo", "--objective", "knee_rms_deg"],
     "--objective 'knee_rms_deg': unknown metric for echo"),
    (["--limit", "hip_rms_deg<1"], "--limit 'hip_rms_deg<1' must look like"),
    (["--cycles", "2"], "--cycles (2) must be >= 3"),
    (["--trials", "0"], "--trials (0) must be >= 1"),
    (["--workers", "-1"], "--workers (-1) must be >= 0"),
    (["--timeout", "0"], "--timeout (0.0) must be > 0 s"),
    (["--set", "pid_controller.knee.kp:=-1.0"], "--set: pid_controller.knee.kp (-1.0) must be >="),
    (["--sampler", "cmaes", "--objective", "knee_rms_deg", "--objective", "hip_rms_deg"],
     "--sampler cmaes: takes one objective"),
    (["--prune-warmup", "1"], "--prune-warmup (1) must be >= 2"),
    (["--resume"], "no study.yaml (not a brhl tune study directory)"),
    (["--join", "s"], "--join: needs --storage URL"),
])
def test_a_bad_option_is_one_line_and_nothing_is_created(tmp_path, capsys, argv, message):
    """Exit 2, one line naming the option and what is allowed; no study directory is made."""
    out = tmp_path / "study"
    code = main(["tune", "--out", str(out), "--no-confirm", *argv])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith("brhl tune: error: ") and "\n" not in err, err
    assert message in err, err
    assert not out.exists() or argv[0] == "--resume"


def test_a_bad_space_file_stops_the_study_before_it_starts(tmp_path, capsys):
    """A space file naming an unknown parameter: exit 2, the file and the key named."""
    space = tmp_path / "space.yaml"
    space.write_text("parameters: {pid_controller.knee.kq: {low: 1, high: 2}}\n")
    code = main(["tune", "--space", str(space), "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and f"{space}: pid_controller.knee.kq: unknown parameter" in err
    assert not (tmp_path / "s").exists()


def test_a_study_directory_in_use_is_refused(tmp_path, capsys):
    """--out naming a directory with files in it: exit 2, --resume suggested."""
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "x").write_text("")
    assert main(["tune", "--out", str(tmp_path / "s")]) == 2
    assert "directory exists and is not empty (--resume continues)" in capsys.readouterr().err


def test_list_metrics_names_each_with_its_unit(capsys):
    """--list-metrics prints every metric of the target with its unit."""
    assert main(["tune", "--rig", "biped", "--ibl", "damper", "--list-metrics"]) == 0
    out = capsys.readouterr().out
    assert "follow_knee_rms_deg [deg]" in out and "clamped_commands [-]" in out


@pytest.mark.parametrize("argv, message", [
    (["--resume", "--workers", "-1"], "--workers (-1) must be >= 0"),
    (["--join", "s", "--storage", "x.log", "--timeout", "-5"], "--timeout (-5.0) must be > 0 s"),
    (["--resume", "--trials", "0"], "--trials (0) must be >= 1"),
])
def test_a_resumed_or_joined_study_checks_its_counts_first(tmp_path, capsys, argv, message):
    """--resume and --join refuse a bad count in one line before touching any storage."""
    assert main(["tune", "--out", str(tmp_path / "s"), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and not (tmp_path / "s").exists()


def test_a_corrupt_study_file_is_one_line(tmp_path, capsys):
    """--resume over a study.yaml that is not YAML: exit 2, one line naming the file."""
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "study.yaml").write_text("study: [unclosed\n")
    assert main(["tune", "--out", str(tmp_path / "s"), "--resume"]) == 2
    err = capsys.readouterr().err
    assert "study.yaml: malformed YAML" in err and err.count("\n") == 1, err


def test_resume_asks_for_a_password_study_yaml_does_not_keep(tmp_path, capsys):
    """--resume of a study in a URL with a password: the URL named, --storage asked for."""
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "study.yaml").write_text(
        "study: x\nstorage: postgresql://brhl:***@db.lab/brhl\n")
    assert main(["tune", "--out", str(tmp_path / "s"), "--resume"]) == 2
    err = capsys.readouterr().err
    assert "postgresql://brhl:***@db.lab/brhl" in err and "--storage URL" in err, err
    assert err.count("\n") == 1


def test_a_set_value_that_is_not_yaml_is_one_line(tmp_path, capsys):
    """--set with a malformed YAML value: exit 2, one line quoting the item."""
    code = main(["tune", "--out", str(tmp_path / "s"), "--set", "pid_controller.knee.kp:=[1,"])
    err = capsys.readouterr().err
    assert code == 2 and "'pid_controller.knee.kp:=[1,': the value is not YAML" in err, err
    assert err.count("\n") == 1 and not (tmp_path / "s").exists()


def test_resume_opens_the_storage_study_yaml_names(tmp_path):
    """--resume without --storage: study.yaml's URL (no password to lose), else the journal."""
    import argparse

    from brhl_ros.cli.tune_cmd import _resume_storage

    args = argparse.Namespace(storage=None)
    url = f"sqlite:///{tmp_path / 'study.db'}"
    assert _resume_storage(args, tmp_path, {"study": "x", "storage": url}) == url
    journal = _resume_storage(args, tmp_path, {"study": "x", "storage": "journal.log"})
    assert journal == str((tmp_path / "journal.log").resolve())
    args.storage = "sqlite:///other.db"
    assert _resume_storage(args, tmp_path, {"study": "x", "storage": url}) == "sqlite:///other.db"
