"""`brhl compare`: runs side by side as markdown and CSV, the knee figure, runs that do not fit."""

import csv
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "analysis"))
from run_bags import write_run_bag  # noqa: E402
from walking_bags import WalkSpec, write_walking_bag  # noqa: E402
from figure_testing import saved_figures, solid_lines  # noqa: E402

from brhl_ros.cli.main import main  # noqa: E402


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two walking runs under one parent: a bionic knee of Winter's and one of 0.8 x Winter's."""
    parent = tmp_path_factory.mktemp("runs")
    for name, gain in (("full", 1.0), ("stiff", 0.8)):
        spec = WalkSpec(cycles=4.5, bionic_knee_gain=gain, markers=False, tracking_offset_rad=0.0)
        write_walking_bag(parent / name / "bag", spec)
    return parent


def _rows(path):
    with open(path, newline="") as fh:
        return {r[0]: r for r in csv.reader(fh)}


def test_two_walking_runs_side_by_side(runs, capsys):
    """The table has a column per run; the bionic knee peaks 64.9 and 51.9 deg (0.8 x)."""
    with saved_figures() as figures:
        assert main(["compare", str(runs / "full"), str(runs / "stiff")]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].split("|")[3:5] == [" full  ", " stiff "]
    rows = _rows(runs / "compare.csv")
    assert rows["number"] == ["number", "unit", "full", "stiff"]
    peak = rows["peak swing knee, bionic"]
    assert peak[1] == "deg" and float(peak[2]) == pytest.approx(64.86, abs=0.1)
    assert float(peak[3]) == pytest.approx(0.8 * 64.86, abs=0.1)
    assert float(rows["SI peak swing knee"][3]) == pytest.approx(100 * 0.2 / 0.9, abs=0.5)
    assert f"csv: {runs / 'compare.csv'}" in out and f"plot: {runs / 'compare_knee.png'}" in out
    (ax,) = figures["compare_knee.png"].axes  # each run's bionic knee, drawn thick and solid
    full, stiff = (np.asarray(line.get_ydata()) for line in solid_lines(ax))
    assert np.allclose(stiff, 0.8 * full, rtol=1e-9, atol=1e-9)  # the runs' one difference


def test_csv_and_plot_go_where_they_are_told(runs, tmp_path, capsys):
    """--csv and --plot write exactly those files; a walking table has no hanging-rig rows."""
    args = ["compare", str(runs / "full"), "--csv", str(tmp_path / "t.csv"), "--plot",
            str(tmp_path / "k.png")]
    assert main(args) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["k.png", "t.csv"]
    assert "hip tracking, RMS" not in (tmp_path / "t.csv").read_text()
    capsys.readouterr()


def test_hanging_runs_compare_on_their_tracking_numbers(tmp_path, capsys):
    """Two hanging runs: hip and knee tracking RMS 0.573 and 1.146 deg in each column."""
    for name in ("a", "b"):
        write_run_bag(tmp_path / name / "bag")
    assert main(["compare", str(tmp_path / "a"), str(tmp_path / "b"),
                 "--csv", str(tmp_path / "h.csv"), "--plot", str(tmp_path / "h.png")]) == 0
    rows = _rows(tmp_path / "h.csv")
    hip = [float(x) for x in rows["hip tracking, RMS"][2:]]
    knee = [float(x) for x in rows["knee tracking, RMS"][2:]]
    assert hip == pytest.approx([0.573] * 2, abs=1e-3)
    assert knee == pytest.approx([1.146] * 2, abs=1e-3)
    assert (tmp_path / "h.png").is_file()
    capsys.readouterr()


def test_a_hanging_run_among_walking_runs_is_one_line_naming_it(runs, tmp_path, capsys):
    """A hanging-rig run given with two walking runs: exit 2, one line naming the hanging one."""
    hanging = tmp_path / "hang"
    write_run_bag(hanging / "bag")
    assert main(["compare", str(runs / "full"), str(hanging), str(runs / "stiff")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err == (f"brhl compare: error: {hanging}: a hanging-rig run among biped-rig runs; "
                   "compare runs of one rig")


def test_a_directory_that_is_not_a_run_is_one_line_naming_it(runs, tmp_path, capsys):
    """An empty directory among runs: exit 2, one line naming it as not a run."""
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["compare", str(runs / "full"), str(empty)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"brhl compare: error: {empty}: not a run (no bag/ directory and no bag "
                   "in it)")


def _suite(path, scheme, dev, rejoin, collapsed=False):
    """Write a brhl faults directory holding one command-loss row at the swing moment."""
    import json

    path.mkdir(parents=True)
    row = {"spec": "command_loss:knee@3.428571429+0.1,at=bionic_hs3+75%", "moment": "swing",
           "response": {"bionic_knee_deviation_deg": dev, "strides_to_rejoin": rejoin,
                        "collapsed": collapsed}}
    (path / "faults.json").write_text(json.dumps({"scheme": scheme, "faults": [row]}))
    return path


def test_suites_compare_fault_by_fault(tmp_path, capsys):
    """Comparing two suites gives one row per fault and a column per suite."""
    # Two brhl faults directories: one row per fault and moment, each suite's knee deviation
    # and the stride its knee is back in (or -), a collapse said; the CSV beside them.
    a = _suite(tmp_path / "echo", "echo", 29.08, 2)
    b = _suite(tmp_path / "damper", "damper", 2.79, None, collapsed=True)
    assert main(["compare", str(a), str(b)]) == 0
    with open(tmp_path / "faults_compare.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[1] == ["command_loss:knee", "swing", "29.08 / 2", "2.79 / - collapsed"]
    assert "command_loss:knee" in capsys.readouterr().out


def test_a_suite_among_runs_is_refused(tmp_path, runs, capsys):
    """A brhl faults directory mixed with runs: one line naming it, exit 2."""
    s = _suite(tmp_path / "echo", "echo", 1.0, 1)
    assert main(["compare", str(runs / "full"), str(s)]) == 2
    err = capsys.readouterr().err
    assert str(s) in err and "compare suites with suites" in err and err.count("\n") == 1
