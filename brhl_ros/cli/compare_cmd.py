"""``brhl compare RUN_DIR...``: the headline numbers of several runs side by side, and a figure.

Every RUN_DIR is a results directory of ``brhl run`` (its ``bag/`` is read) or a bag directory;
all must be runs of one rig. The table (one row per number, one column per run) is printed as
markdown and written as CSV; the figure overlays the runs' knees over the gait cycle
(:mod:`brhl_ros.analysis.compare`). Both files go to the runs' common parent directory unless
``--csv`` / ``--plot`` say otherwise. Or every RUN_DIR is a ``brhl faults`` directory (its
``faults.json``): then the suites are compared fault by fault (``faults_compare.csv``, no
figure).
"""

from __future__ import annotations

import argparse
from pathlib import Path

#: The files' names in the default directory.
CSV_NAME = "compare.csv"
PLOT_NAME = "compare_knee.png"
SUITE_CSV_NAME = "faults_compare.csv"


def _compare_suites(args: argparse.Namespace) -> int:
    from ..analysis.compare import default_out_dir, load_suites, suite_rows, to_csv, to_markdown

    rows = suite_rows(load_suites(args.runs))
    print(to_markdown(rows))
    csv_path = args.csv or default_out_dir(args.runs) / SUITE_CSV_NAME
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    csv_path.write_text(to_csv(rows))
    print(f"csv: {csv_path}")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from ..analysis.compare import is_suite
    from ..errors import ConfigError

    suites = [is_suite(p) for p in args.runs]
    if all(suites):
        return _compare_suites(args)
    if any(suites):
        raise ConfigError(f"{args.runs[suites.index(True)]}: a brhl faults directory among runs: "
                          "compare suites with suites, runs with runs")
    from ..analysis.compare import (
        default_out_dir,
        load_runs,
        plot_compare,
        table_rows,
        to_csv,
        to_markdown,
    )

    runs = load_runs(args.runs)
    rows = table_rows(runs)
    print(to_markdown(rows))
    out = default_out_dir(args.runs)
    csv_path = args.csv or out / CSV_NAME
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    csv_path.write_text(to_csv(rows))
    print(f"csv: {csv_path}")
    plot_path = args.plot or out / PLOT_NAME
    plot_path.parent.mkdir(parents=True, exist_ok=True)
    made = plot_compare(runs, plot_path)
    print(f"plot: {made}" if made else "plot: none (no run has a knee curve)")
    return 0


def register(sub) -> None:
    """Add ``brhl compare``."""
    p = sub.add_parser(
        "compare",
        help="the headline numbers of several runs side by side (markdown, CSV) and a figure",
        description="Compare runs of one rig: a table of their headline numbers (printed as "
        "markdown, written as CSV) and one figure of their knees over the gait cycle, all "
        "computed from the runs' bags.",
    )
    p.add_argument("runs", type=Path, nargs="+", metavar="RUN_DIR",
                   help="results directories (or bag directories) of one rig")
    p.add_argument("--csv", type=Path, metavar="FILE",
                   help=f"the table as CSV (default: {CSV_NAME} in the runs' common parent "
                   "directory)")
    p.add_argument("--plot", type=Path, metavar="FILE",
                   help=f"the knee figure (default: {PLOT_NAME} in the runs' common parent "
                   "directory)")
    p.set_defaults(func=_cmd_compare)
