"""The study's printed comparison: one markdown table, every metric a row."""

from __future__ import annotations

from brhl_ros.tune.metrics import limits_for, metrics_of
from brhl_ros.tune.output import comparison_rows
from brhl_ros.tune.space import default_space
from brhl_ros.tune.trial import TuneSetup


def test_the_comparison_is_a_markdown_table_of_every_metric():
    """Header, rule, one row per metric with its unit; a missing value is '-', 4 digits kept."""
    setup = TuneSetup("hanging", 10, default_space("hanging"), ("knee_rms_deg",),
                      limits_for("hanging", []))
    lines = comparison_rows(setup, [("defaults", {"knee_rms_deg": 0.329824}), ("trial 3", {})])
    cells = [[c.strip() for c in line.strip("|").split("|")] for line in lines]
    assert cells[0] == ["metric", "unit", "defaults", "trial 3"]
    assert set(lines[1]) == {"|", "-"} and len({len(line) for line in lines}) == 1
    assert [row[0] for row in cells[2:]] == list(metrics_of("hanging"))
    knee = next(row for row in cells if row[0] == "knee_rms_deg")
    assert knee == ["knee_rms_deg", "deg", "0.3298", "-"]
