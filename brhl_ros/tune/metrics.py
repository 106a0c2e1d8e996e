"""What a tuning study minimises and limits: numbers read from a run's summary (``brhl report``'s).

Every metric is read from the summary the run's analysis computes
(:func:`~brhl_ros.analysis.walking_summary.analyse_walking_run` for the walking rig,
:func:`~brhl_ros.analysis.hanging_summary.compute_hanging_summary` for the hanging rig), whether
the run is a one-process trial or a recorded ``brhl run``, so a trial's figures and its
confirmation's are the same numbers by the same definitions. Two are the run's own, not the
summary's: ``collapsed`` (1 if the rig collapsed) and ``clamped_commands`` (the prosthetic
knee's commands the actuator clamped). Objectives are minimised; a limit ``NAME<=VALUE`` (or
``>=``) is an Optuna constraint, ``metric - VALUE <= 0`` feasible, never a penalty on the
objective.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from ..errors import ConfigError
from .space import HANGING_TARGET


def _get(summary: Mapping[str, Any], *path: str) -> float | None:
    here: Any = summary
    for key in path:
        if not isinstance(here, Mapping) or key not in here:
            return None
        here = here[key]
    if isinstance(here, bool) or not isinstance(here, (int, float)):
        return None
    value = float(here)
    return value if math.isfinite(value) else None


def _abs(value: float | None) -> float | None:
    return None if value is None else abs(value)


@dataclass(frozen=True)
class Metric:
    """A number of a run's summary: its name, unit, meaning and how it is read."""

    name: str
    unit: str
    description: str
    read: Callable[[Mapping[str, Any]], float | None]


def _m(name: str, unit: str, description: str, *path: str, absolute: bool = False) -> Metric:
    if absolute:
        return Metric(name, unit, description, lambda s: _abs(_get(s, *path)))
    return Metric(name, unit, description, lambda s: _get(s, *path))


#: The walking rig's metrics (the summary's keys: docs/walking_analysis.md).
WALKING_METRICS = {
    m.name: m
    for m in (
        _m("follow_knee_rms_deg", "deg", "bionic knee against the artificial knee half a stride "
           "earlier, RMS", "follow", "knee", "rms_deg"),
        _m("follow_hip_rms_deg", "deg", "bionic hip against the artificial hip half a stride "
           "earlier, RMS", "follow", "hip", "rms_deg"),
        _m("si_step_percent", "%", "symmetry index of step time", "symmetry", "step_s",
           "si_percent"),
        _m("si_step_abs_percent", "%", "|symmetry index of step time|", "symmetry", "step_s",
           "si_percent", absolute=True),
        _m("si_stance_abs_percent", "%", "|symmetry index of stance time|", "symmetry",
           "stance_s", "si_percent", absolute=True),
        _m("si_peak_knee_abs_percent", "%", "|symmetry index of peak swing knee flexion|",
           "symmetry", "peak_swing_knee", "si_percent", absolute=True),
        _m("peak_swing_knee_bionic_deg", "deg", "bionic peak swing knee flexion, mean", "gait",
           "bionic", "peak_swing_knee_deg", "mean"),
        _m("knee_at_heel_strike_max_deg", "deg", "bionic knee at its heel strikes, largest",
           "gait", "bionic", "knee_at_heel_strike_deg", "max"),
        _m("bionic_cycles", "", "bionic gait cycles evaluated", "gait", "bionic",
           "cycles_evaluated"),
        _m("grf_vertical_rms_bionic_bw", "BW", "bionic foot's vertical force against Winter's, "
           "RMS", "grf", "bionic", "rms_vertical_bw"),
        _m("grf_fore_aft_rms_bionic_bw", "BW", "bionic foot's fore-aft force against Winter's, "
           "RMS", "grf", "bionic", "rms_fore_aft_bw"),
        _m("grf_vertical_rms_artificial_bw", "BW", "artificial foot's vertical force against "
           "Winter's, RMS", "grf", "artificial", "rms_vertical_bw"),
        _m("first_peak_bionic_bw", "BW", "bionic foot's first vertical force peak (mean curve)",
           "grf", "bionic", "landmarks", "first_peak_bw"),
        _m("second_peak_bionic_bw", "BW", "bionic foot's second vertical force peak (mean "
           "curve)", "grf", "bionic", "landmarks", "second_peak_bw"),
        # each stance's raw loads (analysis.stance_loads: no filter, no debounce)
        *(
            metric
            for leg in ("artificial", "bionic")
            for metric in (
                _m(f"largest_force_{leg}_bw", "BW", f"{leg} foot's largest force of any one "
                   "stance", "grf", leg, "loads", "largest_bw"),
                _m(f"contact_losses_{leg}", "", f"{leg} stances whose force falls below 0.02 BW "
                   "between 5 and 90 % of them", "grf", leg, "loads", "contact_losses"),
                _m(f"fore_aft_first_half_{leg}_bw", "BW", f"{leg} foot's mean fore-aft force "
                   "over the first half of its stances (< 0: braking)", "grf", leg, "loads",
                   "fore_aft_first_half_bw"),
                _m(f"loading_rate_{leg}_bw_s", "BW/s", f"{leg} foot's loading rate, mean over "
                   "its stances", "grf", leg, "loads", "loading_rate_bw_s"),
            )
        ),
        _m("artificial_knee_tracking_rms_deg", "deg", "artificial knee against its reference, "
           "RMS", "tracking", "artificial_knee", "rms_deg"),
        _m("artificial_hip_tracking_rms_deg", "deg", "artificial hip against its reference, "
           "RMS", "tracking", "artificial_hip", "rms_deg"),
        _m("collapsed", "", "1 if the rig collapsed, else 0", "collapsed"),
        _m("clamped_commands", "", "prosthetic knee commands clamped by the actuator",
           "clamped_commands"),
    )
}

#: The hanging rig's metrics (the summary's keys: README, summary.json).
HANGING_METRICS = {
    m.name: m
    for m in (
        _m("knee_rms_deg", "deg", "knee tracking error, RMS", "tracking", "knee", "rms_deg"),
        _m("knee_max_deg", "deg", "knee tracking error, largest", "tracking", "knee", "max_deg"),
        _m("hip_rms_deg", "deg", "hip tracking error, RMS", "tracking", "hip", "rms_deg"),
        _m("hip_max_deg", "deg", "hip tracking error, largest", "tracking", "hip", "max_deg"),
        _m("chatter_flexor", "", "flexor valve set point's motion per step over the pressure's",
           "setpoint_chatter", "flexor", "ratio"),
        _m("chatter_extensor", "", "extensor valve set point's motion per step over the "
           "pressure's", "setpoint_chatter", "extensor", "ratio"),
        _m("saturated_cycles", "", "cycles whose pressure demand saturated", "saturated_cycles"),
    )
}


def metrics_of(target: str) -> dict[str, Metric]:
    """Return the metrics of a target's runs (the hanging rig's, or the walking rig's)."""
    return HANGING_METRICS if target == HANGING_TARGET else WALKING_METRICS


@dataclass(frozen=True)
class Limit:
    """A constraint on a metric: ``metric <= value`` (``upper``) or ``metric >= value``."""

    metric: str
    value: float
    upper: bool = True

    def violation(self, metrics: Mapping[str, float | None]) -> float:
        """Return Optuna's constraint value: <= 0 when the limit holds, its excess when not.

        A metric the run did not give (None) violates the limit by 1e6 (unknown is not kept).
        """
        got = metrics.get(self.metric)
        if got is None:
            return 1e6
        return got - self.value if self.upper else self.value - got

    def __str__(self) -> str:
        """Return the limit as the command line writes it."""
        return f"{self.metric}{'<=' if self.upper else '>='}{self.value:g}"


_LIMIT = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(<=|>=)\s*([-+0-9.eE]+)\s*$")


def parse_limit(text: str, target: str) -> Limit:
    """Return the limit ``NAME<=VALUE`` or ``NAME>=VALUE`` of a target's metric.

    Raises
    ------
    ConfigError
        For text of another shape, an unknown metric (naming the known ones), a value that is no
        finite number.
    """
    match = _LIMIT.match(text)
    if not match:
        raise ConfigError(f"--limit {text!r} must look like METRIC<=VALUE or METRIC>=VALUE")
    name, op, raw = match.groups()
    check_metric(name, target, "--limit")
    try:
        value = float(raw)
    except ValueError:
        raise ConfigError(f"--limit {text!r}: {raw!r} is not a number") from None
    if not math.isfinite(value):
        raise ConfigError(f"--limit {text!r}: {raw!r} must be finite")
    return Limit(name, value, op == "<=")


def check_metric(name: str, target: str, option: str = "--objective") -> str:
    """Return ``name`` if it is a metric of the target's runs.

    Raises
    ------
    ConfigError
        Naming the option, the name and the known metrics.
    """
    known = metrics_of(target)
    if name not in known:
        raise ConfigError(
            f"{option} {name!r}: unknown metric for {target} (known: {', '.join(known)})"
        )
    return name


#: Each target's default objective.
DEFAULT_OBJECTIVE = {
    "impedance": "follow_knee_rms_deg",
    "echo": "follow_knee_rms_deg",
    "damper": "follow_knee_rms_deg",
    HANGING_TARGET: "knee_rms_deg",
}

_WALKING_LIMITS = ("collapsed<=0", "clamped_commands<=0", "knee_at_heel_strike_max_deg<=5")

#: Each target's default limits: the walking schemes' floors (no collapse, no clamped command,
#: the knee within 5 deg of extension at heel strike, |SI step time| within the 20 % a
#: transfemoral prosthesis user's stance asymmetry reaches, which the rig carrying a person's
#: weight shows too (docs/walking_rig.md, loads; 3 % and 10 % before it did); echo's 5 % peak
#: knee); the hanging rig's: the hip within the tracking floor of 1 deg RMS and 2 deg at most
#: (docs/control.md).
DEFAULT_LIMITS = {
    "impedance": _WALKING_LIMITS + ("si_step_abs_percent<=20",),
    "echo": _WALKING_LIMITS + ("si_step_abs_percent<=20", "si_peak_knee_abs_percent<=5"),
    "damper": _WALKING_LIMITS + ("si_step_abs_percent<=20",),
    HANGING_TARGET: ("hip_rms_deg<=1", "hip_max_deg<=2"),
}


def limits_for(target: str, given: list[str], defaults: bool = True) -> tuple[Limit, ...]:
    """Return the target's default limits (unless ``defaults`` is False) and the ``given`` ones.

    A given limit on a metric replaces a default limit on the same metric in the same direction.

    Raises
    ------
    ConfigError
        As :func:`parse_limit`.
    """
    extra = [parse_limit(t, target) for t in given]
    out = [parse_limit(t, target) for t in DEFAULT_LIMITS[target]] if defaults else []
    for lim in extra:
        out = [o for o in out if (o.metric, o.upper) != (lim.metric, lim.upper)]
        out.append(lim)
    return tuple(out)


def read_metrics(target: str, summary: Mapping[str, Any]) -> dict[str, float | None]:
    """Return every metric of the target read from a summary (None where it has no number)."""
    return {name: m.read(summary) for name, m in metrics_of(target).items()}
