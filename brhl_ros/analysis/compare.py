"""Runs side by side: their headline numbers as one table, and one figure of their knees.

Every number is computed from each run's bag (and its config.yaml, when there is one) as
``brhl report`` computes it; nothing is read from an old summary.json. Runs of one rig only:

- walking runs (:data:`WALKING_ROWS`): gait timing and step length per leg, peak swing knee
  flexion, symmetry indices, follow errors, GRF against Winter, the artificial knee's tracking,
  the momentum balance and the clamped commands; the figure overlays each run's bionic knee
  (taken half a stride later) on its artificial knee over the artificial leg's gait cycle, with
  Winter's;
- hanging runs (:data:`HANGING_ROWS`): tracking error RMS and max of hip and knee, cycles, the
  four-bar closure; the figure shows each run's mean knee tracking error over the gait cycle.

The table has one row per number and one column per run (markdown for the terminal, CSV for a
file, both with a unit column).
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence, cast

import numpy as np

from .. import topics as T
from ..errors import BagError
from ..rigs import Rig
from ..units import rad_to_deg
from .results import Analysis, RunSource, analyse, open_run
from .walking import WalkingRun
from .walking_gait import CYCLE_PCT, GaitAnalysis, cycle_curves


def _get(*keys: str) -> Callable[[Mapping[str, Any]], Any]:
    def read(summary: Mapping[str, Any]) -> Any:
        node: Any = summary
        for k in keys:
            if not isinstance(node, Mapping) or k not in node:
                return None
            node = node[k]
        return node

    return read


def _scaled(read: Callable[[Mapping[str, Any]], Any], scale: float):
    def out(summary: Mapping[str, Any]) -> Any:
        v = read(summary)
        return None if v is None else v * scale

    return out


#: A row of the table: (label, unit, format, reader of the summary).
Row = tuple[str, str, str, Callable[[Mapping[str, Any]], Any]]

WALKING_ROWS: tuple[Row, ...] = (
    ("prosthesis scheme", "", "s", _get("ibl", "scheme")),
    ("belt speed", "m/s", ".3f", _get("gait", "belt_speed_m_s")),
    ("weight the legs carry W", "N", ".1f", _get("gait", "weight_carried_n")),
    ("cycles, artificial", "", "d", _get("gait", "artificial", "cycles_evaluated")),
    ("cycles, bionic", "", "d", _get("gait", "bionic", "cycles_evaluated")),
    ("stride, artificial", "s", ".3f", _get("gait", "artificial", "stride_s", "mean")),
    ("stance, artificial", "% stride", ".1f",
     _scaled(_get("gait", "artificial", "stance_fraction", "mean"), 100.0)),
    ("stance, bionic", "% stride", ".1f",
     _scaled(_get("gait", "bionic", "stance_fraction", "mean"), 100.0)),
    ("swing, artificial", "s", ".3f", _get("gait", "artificial", "swing_s", "mean")),
    ("swing, bionic", "s", ".3f", _get("gait", "bionic", "swing_s", "mean")),
    ("double support, artificial cycle", "s", ".3f",
     _get("gait", "artificial", "double_support_s", "mean")),
    ("step length, artificial", "m", ".3f", _get("gait", "artificial", "step_length_m", "mean")),
    ("step length, bionic", "m", ".3f", _get("gait", "bionic", "step_length_m", "mean")),
    ("peak swing knee, artificial", "deg", ".1f",
     _get("gait", "artificial", "peak_swing_knee_deg", "mean")),
    ("peak swing knee, bionic", "deg", ".1f",
     _get("gait", "bionic", "peak_swing_knee_deg", "mean")),
    ("  its timing, artificial", "% cycle", ".1f",
     _get("gait", "artificial", "peak_swing_knee_pct", "mean")),
    ("  its timing, bionic", "% cycle", ".1f",
     _get("gait", "bionic", "peak_swing_knee_pct", "mean")),
    ("knee at heel strike, bionic, max", "deg", ".1f",
     _get("gait", "bionic", "knee_at_heel_strike_deg", "max")),
    ("SI step time", "%", "+.1f", _get("symmetry", "step_s", "si_percent")),
    ("SI stance time", "%", "+.1f", _get("symmetry", "stance_s", "si_percent")),
    ("SI swing time", "%", "+.1f", _get("symmetry", "swing_s", "si_percent")),
    ("SI step length", "%", "+.1f", _get("symmetry", "step_length_m", "si_percent")),
    ("SI peak swing knee", "%", "+.1f", _get("symmetry", "peak_swing_knee", "si_percent")),
    ("GA swing time", "%", ".1f", _get("symmetry", "gait_asymmetry_swing_percent")),
    ("follow error knee, RMS", "deg", ".2f", _get("follow", "knee", "rms_deg")),
    ("follow error hip, RMS", "deg", ".2f", _get("follow", "hip", "rms_deg")),
    ("GRF vertical vs Winter, RMS, artificial", "BW", ".3f",
     _get("grf", "artificial", "rms_vertical_bw")),
    ("GRF vertical vs Winter, RMS, bionic", "BW", ".3f", _get("grf", "bionic", "rms_vertical_bw")),
    ("first vertical GRF peak, artificial", "BW", ".3f",
     _get("grf", "artificial", "landmarks", "first_peak_bw")),
    ("first vertical GRF peak, bionic", "BW", ".3f",
     _get("grf", "bionic", "landmarks", "first_peak_bw")),
    ("artificial knee tracking, RMS", "deg", ".3f",
     _get("tracking", T.ARTIFICIAL_KNEE, "rms_deg")),
    ("momentum balance, largest error", "%", ".2f",
     _get("physics", "momentum_balance", "max_abs_error_percent")),
    ("clamped knee commands", "% cycles", ".1f", _get("ibl", "clamped_cycles_percent")),
    ("notes (numbers left out)", "", "d", lambda s: len(s.get("notes") or [])),
)

HANGING_ROWS: tuple[Row, ...] = (
    ("cycles evaluated", "", "d", _get("tracking", "cycles_evaluated")),
    ("gait cycle", "s", ".4f", _get("tracking", "cycle_s")),
    ("hip tracking, RMS", "deg", ".3f", _get("tracking", "hip", "rms_deg")),
    ("hip tracking, max", "deg", ".3f", _get("tracking", "hip", "max_deg")),
    ("knee tracking, RMS", "deg", ".3f", _get("tracking", "knee", "rms_deg")),
    ("knee tracking, max", "deg", ".3f", _get("tracking", "knee", "max_deg")),
    ("four-bar closure, max", "m", ".2e", _get("fourbar_closure_error_max_m")),
    ("saturated cycles", "", "d", _get("saturated_cycles")),
)


@dataclass
class RunNumbers:
    """One run's summary and its knee curves over the gait cycle (deg on ``pct``)."""

    label: str
    path: Path
    rig: Rig
    summary: dict[str, Any]
    pct: np.ndarray = field(default_factory=lambda: np.zeros(0))
    curves: dict[str, np.ndarray] = field(default_factory=dict)


def run_bag(path: Path) -> Path:
    """Return a run directory's bag, or the path itself when it is a bag.

    Raises
    ------
    BagError
        If the path is not a run: no directory, or neither ``bag/`` nor a bag in it.
    """
    path = Path(path)
    if not path.is_dir():
        raise BagError(f"{path}: not a run (no such directory)")
    if (path / "bag").is_dir():
        return path / "bag"
    if (path / "metadata.yaml").is_file() or any(path.glob("*.mcap")):
        return path
    raise BagError(f"{path}: not a run (no bag/ directory and no bag in it)")


def run_sources(paths: Sequence[Path]) -> list[RunSource]:
    """Return each run as found (:func:`~.results.open_run`), all of one rig.

    Raises
    ------
    BagError
        For a path that is not a run, or one line naming the runs of the other rig.
    """
    out = [open_run(Path(p), bag=run_bag(Path(p))) for p in paths]
    counts = Counter(s.rig for s in out)
    if len(counts) > 1:
        first = out[0].rig
        major = max(counts, key=lambda r: (counts[r], r == first))
        odd = [str(s.path) for s in out if s.rig != major]
        other = next(s.rig for s in out if s.rig != major)
        raise BagError(
            f"{', '.join(odd)}: a {other}-rig run among {major}-rig runs; compare runs of one "
            "rig"
        )
    return out


def _labels(paths: Sequence[Path]) -> list[str]:
    names = [p.resolve().name or str(p) for p in paths]
    if len(set(names)) == len(names):
        return names
    return [str(p) for p in paths]


def _walking_curves(a: Analysis) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Return each leg's mean knee over the artificial gait cycle (bionic: half a stride on)."""
    out = {}
    strikes = cast(GaitAnalysis, a.gait).strikes("artificial")
    js = cast(WalkingRun, a.run).joint_states
    if len(strikes) >= 2:
        shift = 0.5 * (strikes[-1] - strikes[0]) / (len(strikes) - 1)
        for leg, dt in (("artificial", 0.0), ("bionic", shift)):
            q = js.position.get(f"{leg}_knee")
            if q is None:
                continue
            rows = cycle_curves(js.stamp_s, q, strikes, dt)
            if rows.shape[0]:
                out[leg] = rad_to_deg(rows.mean(axis=0))
    return CYCLE_PCT.copy(), out


def _hanging_curves(a: Analysis) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Return the mean knee tracking error over the gait cycles after the first."""
    pct = np.linspace(0.0, 100.0, 101)
    tr = a.summary.get("tracking", {})
    js, ref = a.run.joint_states, a.run.reference
    cycle = tr.get("cycle_s")
    if js is not None and ref is not None and cycle and T.KNEE in js.position:
        rows = []
        for k in range(1, 1 + int(tr.get("cycles_evaluated", 0))):
            at = (k + pct / 100.0) * cycle
            e = np.interp(at, ref.stamp_s, ref.position[T.KNEE]) - np.interp(
                at, js.stamp_s, js.position[T.KNEE])
            rows.append(e)
        if rows:
            return pct, {"knee_error": rad_to_deg(np.mean(rows, axis=0))}
    return pct, {}


#: Each rig's table rows.
RIG_ROWS = {Rig.BIPED: WALKING_ROWS, Rig.HANGING: HANGING_ROWS}
#: Each rig's figure curves: ``(% of the gait cycle, {name: curve})`` of a run.
_CURVES = {Rig.BIPED: _walking_curves, Rig.HANGING: _hanging_curves}


def load_runs(paths: Sequence[Path]) -> list[RunNumbers]:
    """Return every run's numbers (module docstring), all runs being of one rig.

    Raises
    ------
    BagError
        For a path that is not a run, runs of two rigs, or a bag that cannot be read.
    """
    sources = run_sources(paths)
    labels = _labels([s.path for s in sources])
    out = []
    for label, source in zip(labels, sources):
        a = analyse(source)
        pct, curves = _CURVES[source.rig](a)
        out.append(RunNumbers(label, source.path, source.rig, a.summary, pct, curves))
    return out


def _fmt(value: Any, fmt: str) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    if fmt == "s":
        return str(value)
    if fmt == "d":
        return str(int(value))
    return format(float(value), fmt)


def table_rows(runs: Sequence[RunNumbers]) -> list[list[str]]:
    """Return the table: a header ``[number, unit, run...]`` and one row per number."""
    rows_def = RIG_ROWS[runs[0].rig] if runs else HANGING_ROWS
    out = [["number", "unit", *(r.label for r in runs)]]
    for label, unit, fmt, read in rows_def:
        out.append([label, unit, *(_fmt(read(r.summary), fmt) for r in runs)])
    return out


def to_markdown(rows: Sequence[Sequence[str]]) -> str:
    """Return rows as a markdown table, columns padded to their widest cell."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]

    def line(r: Sequence[str]) -> str:
        return "| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |"

    sep = "|" + "|".join("-" * (w + 2) for w in widths) + "|"
    return "\n".join([line(rows[0]), sep, *(line(r) for r in rows[1:])])


def to_csv(rows: Sequence[Sequence[str]]) -> str:
    """Return rows as CSV text."""
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    return buf.getvalue()


def default_out_dir(paths: Sequence[Path]) -> Path:
    """Return where compare's files go by default: the runs' common parent directory.

    The current directory when that parent is the filesystem's root.
    """
    parents = [str(Path(p).resolve().parent) for p in paths]
    common = Path(os.path.commonpath(parents))
    return Path.cwd() if common == Path(common.anchor) else common


def plot_compare(runs: Sequence[RunNumbers], path: Path) -> Path | None:
    """Plot every run's knee over the gait cycle in one figure (module docstring)."""
    from .plots import pyplot, save_figure
    from .winter_reference import load_winter_reference

    if not any(r.curves for r in runs):
        return None
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10, 5.5))
    walking = runs[0].rig is Rig.BIPED
    names = []
    for i, r in enumerate(runs):
        color = f"C{i % 10}"
        if walking:
            if "artificial" in r.curves:
                ax.plot(r.pct, r.curves["artificial"], color=color, ls="--", lw=1.0)
            if "bionic" in r.curves:
                ax.plot(r.pct, r.curves["bionic"], color=color, lw=2.0)
        elif "knee_error" in r.curves:
            ax.plot(r.pct, r.curves["knee_error"], color=color, lw=1.6)
        names.append((r.label, color))
    if walking:
        w = load_winter_reference()
        ax.plot(100.0 * w.phase, rad_to_deg(w.knee_rad), "k:", lw=1.4)
        ax.set_ylabel("knee angle [deg] (+ flexion)")
        ax.set_title("bionic knee (thick, taken half a stride later) on the artificial knee "
                     "(thin dashed); Winter dotted", fontsize=10)
        ax.set_xlabel("% of the gait cycle (artificial heel strike to heel strike)")
    else:
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_ylabel("knee tracking error, reference - actual [deg]")
        ax.set_title("mean knee tracking error over the gait cycles after the first", fontsize=10)
        ax.set_xlabel("% of the gait cycle")
    for i, (name, color) in enumerate(names):
        ax.text(0.01, 0.98 - 0.06 * i, name, color=color, transform=ax.transAxes, va="top",
                fontsize=9, bbox={"facecolor": "white", "alpha": 0.7, "lw": 0, "pad": 1})
    ax.set_xlim(0.0, 100.0)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


#: The file ``brhl faults`` writes in its output directory, which ``brhl compare`` reads.
SUITE_FILE = "faults.json"


def is_suite(path: Path) -> bool:
    """Return whether ``path`` is a ``brhl faults`` output directory."""
    return (Path(path) / SUITE_FILE).is_file()


def load_suites(paths: Sequence[Path]) -> list[tuple[str, dict[str, Any]]]:
    """Return ``(label, faults.json)`` of each ``brhl faults`` directory.

    Raises
    ------
    ConfigError
        A directory without a readable faults.json (naming it).
    """
    import json

    from ..errors import ConfigError

    out = []
    for label, p in zip(_labels(paths), paths):
        f = Path(p) / SUITE_FILE
        try:
            doc = json.loads(f.read_text())
            doc["faults"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise ConfigError(f"{f}: not a brhl faults summary ({exc})") from None
        out.append((label, doc))
    return out


def suite_rows(suites: Sequence[tuple[str, Mapping[str, Any]]]) -> list[list[str]]:
    """Return the suites side by side: one row per fault and moment, one column per suite.

    A cell: the bionic knee's largest deviation from its fault-free run (deg), the stride in
    which the knee is back within 2 deg ("-" if in none), and "collapsed" when it did.
    """
    keys: list[tuple[str, str]] = []
    cells: list[dict[tuple[str, str], str]] = []
    for _, doc in suites:
        got = {}
        for r in doc["faults"]:
            key = (r["spec"].split("@")[0], r["moment"])
            if key not in keys:
                keys.append(key)
            resp = r["response"]
            rejoin = resp.get("strides_to_rejoin")
            got[key] = (f"{resp['bionic_knee_deviation_deg']:.2f} / "
                        f"{'-' if rejoin is None else rejoin}"
                        + (" collapsed" if resp["collapsed"] else ""))
        cells.append(got)
    out = [["fault", "at", *(f"{label} ({doc.get('scheme', '?')}): knee dev deg / back in stride"
                             for label, doc in suites)]]
    for key in keys:
        out.append([key[0], key[1], *(c.get(key, "not run") for c in cells)])
    return out
