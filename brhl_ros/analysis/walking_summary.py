"""summary.json of a walking run, and its report as a readable table.

Keys (units in the names or below; docs/walking_analysis.md reads them):

``bag``, ``rig`` (:attr:`~brhl_ros.rigs.Rig.BIPED`'s value), ``tracking`` (artificial hip and
knee and the bionic hip against ``/gait/reference`` over the whole reference cycles after the
first, deg), ``gait`` (``W``, the event thresholds, per leg the cycle statistics and events;
:func:`~.walking_gait.gait_section`), ``symmetry``, ``follow``, ``grf``, ``physics``
(:mod:`.walking_physics`), ``ibl``, ``loop`` (cycle accounting, as the hanging rig's), ``notes``
(one line per number left out and why), ``message_counts``, ``configuration``, ``versions``,
``plots``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from .. import topics as T
from ..errors import BrhlError
from ..models.gait import cycle_time_s
from ..rigs import Rig
from . import summary_base as base
from .symmetry import SYMMETRY_LABELS, describe
from .walking import LEGS, WalkingRun
from .walking_gait import (
    EventParams,
    GaitAnalysis,
    analyse_gait,
    follow_section,
    gait_section,
    grf_section,
    symmetry_section,
)
from .walking_physics import ibl_section, physics_section


@dataclass
class WalkingResults:
    """A walking run's summary and the gait analysis it was computed from."""

    summary: dict[str, Any]
    gait: GaitAnalysis


def walking_tracking(
    run: WalkingRun, config: Mapping[str, Any], source: str, notes: list[str]
) -> dict[str, Any]:
    """Return the tracking errors of the biped's controlled joints (deg) over cycles 2..n.

    The gait cycle is the configuration's cadence's or, without one, the reference's own
    (:func:`~.summary_base.infer_cycle_s` on ``artificial_knee``). Without a reference the section
    is empty and a note says why.
    """
    if run.reference is None:
        notes.append(f"tracking: left out (no {T.GAIT_REFERENCE} in the bag)")
        return {}
    cadence = base.positive_setting(config, "gait_reference", "cadence_steps_per_min", source)
    data = run.as_run_data()
    try:
        cycle_s = cycle_time_s(cadence) if cadence else base.infer_cycle_s(data, T.ARTIFICIAL_KNEE)
    except BrhlError as exc:
        notes.append(f"tracking: left out ({exc})")
        return {}
    out = base.tracking_metrics(data, cycle_s, 1, T.BIPED_CONTROLLED_JOINTS)
    if out.get("cycles_evaluated", 0) < 1:
        notes.append(
            f"tracking: left out (the record holds {out.get('cycles_evaluated', 0) + 1} whole "
            f"reference cycle(s) of {cycle_s:.3f} s or fewer; the first is settling)"
        )
    return out


def analyse_walking_run(
    run: WalkingRun,
    config: Mapping[str, Any] | None = None,
    wall_time_s: float | None = None,
    config_source: str | None = None,
    params: EventParams | None = None,
    skip_cycles: int = 1,
) -> WalkingResults:
    """Return the walking run's summary (module docstring) and its gait analysis.

    Raises
    ------
    BrhlError
        If the feet carry no load or the artificial foot makes no whole stride (naming the bag).
    ConfigError
        If the configuration's cadence or period is not a number > 0.
    """
    config = dict(config or {})
    source = base.configuration_source(config_source, run.bag_dir)
    notes: list[str] = list(run.problems)
    configured = (config.get("plant") or {}).get("rig")
    if configured is not None and configured != Rig.BIPED:
        notes.append(f"rig: the configuration says plant.rig {configured!r}; the bag holds both "
                     "feet's forces, so it is analysed as a walking run")
    an = analyse_gait(run, params, skip_cycles)
    summary: dict[str, Any] = {"bag": str(run.bag_dir), "rig": Rig.BIPED.value}
    summary["tracking"] = walking_tracking(run, config, source, notes)
    summary["gait"] = gait_section(an, run)
    notes.extend(an.notes)
    grf, grf_notes = grf_section(an, run)
    symmetry, sym_notes = symmetry_section(an, grf)
    follow, follow_notes = follow_section(an, run)
    physics, physics_notes = physics_section(an, run)
    ibl, ibl_notes = ibl_section(an, run, config)
    summary.update(symmetry=symmetry, follow=follow, grf=grf, physics=physics, ibl=ibl)
    notes.extend(sym_notes + follow_notes + grf_notes + physics_notes + ibl_notes)
    summary["loop"] = base.loop_stats(
        run.as_run_data(), base.positive_setting(config, "plant", "period_s", source), wall_time_s
    )
    summary["notes"] = notes
    base.finish_summary(summary, run.message_counts, config, config_source)
    return WalkingResults(summary, an)


def compute_walking_summary(
    run: WalkingRun,
    config: Mapping[str, Any] | None = None,
    wall_time_s: float | None = None,
    config_source: str | None = None,
) -> dict[str, Any]:
    """Return the walking run's summary dictionary (written as summary.json)."""
    return analyse_walking_run(run, config, wall_time_s, config_source).summary


# ------------------------------------------------------------------ the report
def _f(x: Any, fmt: str = ".3f") -> str:
    return "-" if x is None else format(x, fmt)


def _ms(stat: Mapping[str, Any] | None, scale: float = 1.0, fmt: str = ".3f") -> str:
    if not stat or stat.get("mean") is None:
        return "-"
    sd = stat.get("std")
    sd_text = "" if sd is None else f" ± {sd * scale:{fmt}}"
    return f"{stat['mean'] * scale:{fmt}}{sd_text} ({stat.get('n', 0)})"


#: Rows of the gait table: (label, key, scale, format).
GAIT_ROWS = (
    ("stride [s]", "stride_s", 1.0, ".3f"),
    ("step [s]", "step_s", 1.0, ".3f"),
    ("stance [s]", "stance_s", 1.0, ".3f"),
    ("swing [s]", "swing_s", 1.0, ".3f"),
    ("stance [% of stride]", "stance_fraction", 100.0, ".1f"),
    ("double support [s]", "double_support_s", 1.0, ".3f"),
    ("step length [m]", "step_length_m", 1.0, ".3f"),
    ("peak swing knee [deg]", "peak_swing_knee_deg", 1.0, ".1f"),
    ("  its timing [% of cycle]", "peak_swing_knee_pct", 1.0, ".1f"),
    ("knee at heel strike [deg]", "knee_at_heel_strike_deg", 1.0, ".1f"),
)
GRF_ROWS = (
    ("first vertical peak [BW @ %]", "first_peak"),
    ("valley", "valley"),
    ("second vertical peak", "second_peak"),
    ("braking peak", "braking_peak"),
    ("propulsive peak", "propulsive_peak"),
)
#: The raw stance-by-stance rows (analysis.stance_loads): label, key, format.
RAW_LOAD_ROWS = (
    ("largest force, one stance [BW]", "largest_bw", ".3f"),
    ("stances losing contact, 5-90 %", "contact_losses", "d"),
    ("lowest force, 5-90 % [BW]", "lowest_mid_bw", ".3f"),
    ("loading rate, mean [BW/s]", "loading_rate_bw_s", ".1f"),
    ("loading rate, largest [BW/s]", "loading_rate_max_bw_s", ".1f"),
    ("fore-aft mean, 1st half [BW]", "fore_aft_first_half_bw", "+.3f"),
    ("fore-aft mean, 2nd half [BW]", "fore_aft_second_half_bw", "+.3f"),
)
IMPULSE_ROWS = (
    ("vertical impulse [BW s]", "vertical_impulse_bw_s"),
    ("braking impulse [BW s]", "braking_impulse_bw_s"),
    ("propulsive impulse [BW s]", "propulsive_impulse_bw_s"),
)


def _row(label: str, *cells: str, width: int = 32, cell: int = 22) -> str:
    return f"  {label:<{width}s}" + "".join(f"{c:<{cell}s}" for c in cells).rstrip()


def _tracking_lines(s: Mapping[str, Any]) -> list[str]:
    tr = s.get("tracking") or {}
    joints = [j for j in T.BIPED_CONTROLLED_JOINTS if j in tr]
    if not joints:
        return []
    n = tr.get("cycles_evaluated", 0)
    out = [f"  tracking error against {T.GAIT_REFERENCE} ({n} cycles after the first)",
           _row("", "RMS [deg]", "max [deg]", cell=12)]
    for j in joints:
        out.append(_row(j, _f(tr[j]["rms_deg"]), _f(tr[j]["max_deg"]), cell=12))
    return out


def _gait_lines(s: Mapping[str, Any]) -> list[str]:
    g = s.get("gait") or {}
    out = ["  gait, per leg: mean ± sd (cycles) over the cycles after the first",
           _row("", "artificial", "bionic")]
    for label, key, scale, fmt in GAIT_ROWS:
        out.append(_row(label, *(_ms(g.get(leg, {}).get(key), scale, fmt) for leg in LEGS)))
    out.append(_row("re-contacts (no stance)",
                    *(str(len(g.get(leg, {}).get("recontacts_s", []))) for leg in LEGS)))
    return out


def _symmetry_lines(s: Mapping[str, Any]) -> list[str]:
    sym = s.get("symmetry") or {}
    out = ["  symmetry (A = the artificial leg's mean, B = the bionic leg's)",
           _row("", "SI [%]", "SR", "A", "B", cell=10)]
    for key, label in SYMMETRY_LABELS.items():
        if key in sym:
            m = sym[key]
            out.append(_row(label, _f(m["si_percent"], "+.1f"), _f(m["ratio"]),
                            _f(m["artificial"]), _f(m["bionic"]), cell=10))
    if "gait_asymmetry_swing_percent" in sym:
        out.append(_row("GA of swing times [%]", _f(sym["gait_asymmetry_swing_percent"], ".1f"),
                        cell=10))
    out.extend(f"  {line}" for line in describe().splitlines())
    return out


def _follow_lines(s: Mapping[str, Any]) -> list[str]:
    fo = s.get("follow") or {}
    if not fo:
        return []
    shift = next(iter(fo.values()))["shift_s"]
    out = [f"  follow error: bionic(t) - artificial(t - {shift:.3f} s), half a stride",
           _row("", "RMS [deg]", "max [deg]", cell=12)]
    for joint in ("knee", "hip"):
        if joint in fo:
            out.append(_row(joint, _f(fo[joint]["rms_deg"]), _f(fo[joint]["max_deg"]), cell=12))
    return out


def _grf_lines(s: Mapping[str, Any]) -> list[str]:
    grf = s.get("grf") or {}
    legs = [leg for leg in LEGS if leg in grf]
    if not legs:
        return []
    w = grf.get("winter_landmarks") or {}
    out = [f"  ground reaction force over % of stance (1 BW = W = "
           f"{_f(grf.get('weight_carried_n'), '.1f')} N), mean of the stances after the first",
           _row("", *legs, "Winter", cell=16)]
    out.append(_row("RMS vs Winter, vertical [BW]",
                    *(_f(grf[leg]["rms_vertical_bw"]) for leg in legs), cell=16))
    out.append(_row("RMS vs Winter, fore-aft [BW]",
                    *(_f(grf[leg]["rms_fore_aft_bw"]) for leg in legs), cell=16))

    def at(lm: Mapping[str, Any], key: str) -> str:
        return f"{_f(lm.get(key + '_bw'), '+.3f')} @ {_f(lm.get(key + '_pct'), '.0f')}"

    for label, key in GRF_ROWS:
        out.append(_row(label, *(at(grf[leg]["landmarks"], key) for leg in legs), at(w, key),
                        cell=16))
    for label, key in IMPULSE_ROWS:
        out.append(_row(label, *(_f(grf[leg]["landmarks"][key], "+.4f") for leg in legs),
                        _f(w.get(key), "+.4f"), cell=16))
    raw = [leg for leg in legs if (grf[leg].get("loads") or {}).get("stances")]
    if raw:
        wl = grf.get("winter_loads") or {}
        out.append("  each stance's raw samples, no filter, no debounce (stances after the first "
                   "cycle: " + ", ".join(f"{leg} {grf[leg]['loads']['stances']}" for leg in raw)
                   + ")")
        for label, key, fmt in RAW_LOAD_ROWS:
            out.append(_row(label, *(_f(grf[leg]["loads"].get(key), fmt) for leg in raw),
                            _f(wl.get(key), fmt) if key != "contact_losses" else "0", cell=16))
    return out


def _physics_lines(s: Mapping[str, Any]) -> list[str]:
    ph = s.get("physics") or {}
    out = ["  physics"]
    mb = ph.get("momentum_balance")
    if mb:
        out.append(
            f"    vertical momentum balance: max |error| {_f(mb['max_abs_error_percent'], '.2f')} "
            f"% of the rig's weight {_f(mb['rig_weight_n'], '.1f')} N over "
            f"{len(mb['error_percent_per_stride'])} strides; the legs carry "
            f"{_f(mb['legs_share_percent'], '.1f')} %, the rig {_f(mb['support_mean_n'], '.1f')} N"
        )
    fa = ph.get("fore_aft")
    if fa:
        out.append(
            f"    fore-aft balance: max |stride mean of feet + guide| "
            f"{_f(fa['max_abs_residual_n'], '.2f')} N "
            f"({_f(fa['max_abs_residual_percent_of_weight'], '.2f')} % of the weight); feet "
            f"{_f(fa['feet_mean_n'], '+.2f')} N, guide {_f(fa['guide_mean_n'], '+.2f')} N"
        )
    for leg, sl in (ph.get("slip_mm") or {}).items():
        out.append(f"    {leg} heel slip while flat: mean {_f(sl['mean'], '+.2f')} mm, max |slip| "
                   f"{_f(sl['max_abs'], '.2f')} mm over {sl['n']} stances")
    if "max_penetration_mm" in ph:
        out.append(f"    max penetration {_f(ph['max_penetration_mm'], '.2f')} mm")
    if "fourbar_closure_error_max_m" in ph:
        out.append(f"    four-bar closure error max {ph['fourbar_closure_error_max_m']:.2e} m")
    kp = ph.get("knee_power")
    if kp:
        out.append(f"    bionic knee actuator power: max {_f(kp['max_w'], '+.2f')} W, min "
                   f"{_f(kp['min_w'], '+.2f')} W, work per stride "
                   f"{_f(kp['work_per_stride_j'], '+.2f')} J ({kp['strides']} strides)")
    return out if len(out) > 1 else []


def _ibl_lines(s: Mapping[str, Any]) -> list[str]:
    ibl = s.get("ibl") or {}
    out = [f"  prosthesis controller: {ibl.get('scheme') or 'unknown'} "
           f"({ibl.get('scheme_source', '')})"]
    if "clamped_commands" in ibl:
        out.append(f"    clamped commands {ibl['clamped_commands']} "
                   f"({_f(ibl.get('clamped_cycles_percent'), '.1f')} % of the cycles)")
    for spec in ibl.get("faults", []):
        out.append(f"    fault: {spec}")
    wd = ibl.get("watchdog")
    if wd:
        spans = ", ".join(f"{a:.3f}-{b:.3f} s" for a, b in wd["windows"]) or "none"
        out.append(f"    knee watchdog: {wd['trips']} trips (safe state {spans}), "
                   f"{wd['invalid_commands']} invalid commands, {wd['lost_commands']} lost")
    share = ibl.get("phase_share_percent")
    if share:
        text = ", ".join(f"{k} {_f(v, '.1f')}" for k, v in share.items())
        out.append(f"    phase share [% of time]: {text}; "
                   f"{_f(ibl.get('phase_changes_per_stride'), '.2f')} changes per stride")
    return out


def format_walking_report(summary: Mapping[str, Any]) -> list[str]:
    """Return the walking summary as lines of a readable table (``brhl report``)."""
    g = summary.get("gait") or {}
    th = g.get("thresholds") or {}
    ibl = summary.get("ibl") or {}
    lines = [
        f"rig: biped (walking); belt {_f(g.get('belt_speed_m_s'), '.3f')} m/s; prosthesis "
        f"{ibl.get('scheme') or 'unknown'}; W (weight the legs carry) "
        f"{_f(g.get('weight_carried_n'), '.1f')} N",
        f"events: heel strike when a foot's force rises to {_f(th.get('strike_fraction'), '.2f')}"
        f" W, toe-off when it falls to {_f(th.get('off_fraction'), '.2f')} W; contacts shorter "
        f"than {_f(th.get('min_contact_s'), '.3f')} s make no stance, flights shorter than "
        f"{_f(th.get('min_flight_s'), '.3f')} s are bridged",
    ]
    from .fault_section import faults_report_lines

    for block in (_tracking_lines, _gait_lines, _symmetry_lines, _follow_lines, _grf_lines,
                  _physics_lines, _ibl_lines, faults_report_lines):
        part = block(summary)
        if part:
            lines.append("")
            lines.extend(part)
    notes = summary.get("notes") or []
    if notes:
        lines.append("")
        lines.append("  notes (numbers left out, and why)")
        lines.extend(f"    - {n}" for n in notes)
    return lines
