"""A tuning search space: the node parameters a study varies, their bounds, what it fixes.

A space is built from the parameters' own specs (:class:`~brhl_ros.params.schema.ParamSpec` in
``brhl_ros/params/``): every bound must lie inside the range the parameter declares, a bound the
space does not give is the declared one, and a fixed value is checked as a configuration value
is. :func:`default_space` gives each target's own (impedance: stiffness, damping and equilibrium of
the four phases; echo: the gains and the delay; damper: the levels and the phase thresholds; the
hanging rig: the PID gains and the feedforward advance); :func:`load_space` reads a space file,
a YAML mapping of ``parameters`` (each full name to any of ``low``, ``high``, ``log``) and
``fixed`` (each full name to its value); docs/tuning.md shows one.

Pure (no Optuna): a study asks the space for its parameters and their bounds, and turns the values
it chose into a configuration layer with :meth:`Space.layer`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from ..config import NODE_MODULES, ROS_BUILTIN_PARAMS, node_specs, read_text_file
from ..errors import ConfigError
from ..params.schema import ParamSpec
from ..rigs import Rig

#: The hanging rig's target (its PID gains and feedforward), named after the rig.
HANGING_TARGET = Rig.HANGING.value
#: The targets ``brhl tune`` has a default space for: the walking rig's schemes, the hanging rig.
TARGETS = ("impedance", "echo", "damper", HANGING_TARGET)

#: Parameters ``brhl run`` sets itself from its options (a space may neither vary nor fix them).
RUN_SET = {
    "plant": {
        "rig", "duration_s", "autostart", "exit_when_done", "cadence_steps_per_min",
        "command_timeout_s", "start_timeout_s", "biped.knee_actuator",
    },
    "gait_reference": {"rig", "cadence_steps_per_min"},
    "pid_controller": {"rig"},
    "pam_driver": {"rig"},
    "ibl_controller": {"scheme"},
    "recorder": set(),
}

_KEYS = {"low", "high", "log"}


@dataclass(frozen=True)
class SpaceParam:
    """One varied parameter: ``node.name``, its bounds (SI, as the parameter), log or linear.

    ``integer`` parameters take whole values; ``default`` is the parameter's own default.
    """

    node: str
    name: str
    low: float
    high: float
    log: bool = False
    integer: bool = False
    default: float | None = None

    @property
    def key(self) -> str:
        """Return the parameter's full name, ``node.name`` (the study's parameter name)."""
        return f"{self.node}.{self.name}"


@dataclass(frozen=True)
class Space:
    """The varied parameters and the fixed values laid under them (``{node: {name: value}}``)."""

    params: tuple[SpaceParam, ...]
    fixed: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    def layer(self, values: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
        """Return the configuration layer of chosen ``values`` (by full name) over the fixed ones.

        Raises
        ------
        ConfigError
            If ``values`` lacks one of the space's parameters or names one it does not hold.
        """
        keys = {p.key: p for p in self.params}
        unknown = sorted(set(values) - set(keys))
        if unknown:
            raise ConfigError(f"values for parameters not in the space: {', '.join(unknown)}")
        out = {node: dict(v) for node, v in self.fixed.items()}
        for key, p in keys.items():
            if key not in values:
                raise ConfigError(f"no value for the space's parameter {key}")
            value = values[key]
            out.setdefault(p.node, {})[p.name] = int(value) if p.integer else float(value)
        return out

    def defaults(self) -> dict[str, float] | None:
        """Return each parameter's default by full name (None if one lies outside its bounds)."""
        out = {}
        for p in self.params:
            if p.default is None or not p.low <= p.default <= p.high:
                return None
            out[p.key] = p.default
        return out

    def to_dict(self) -> dict[str, Any]:
        """Return the space as a space file's mapping (:func:`parse_space` reads it back)."""
        return {
            "parameters": {
                p.key: {"low": p.low, "high": p.high, "log": p.log} for p in self.params
            },
            "fixed": {
                f"{node}.{name}": value
                for node, values in self.fixed.items()
                for name, value in values.items()
            },
        }


def nodes_of(target: str) -> tuple[str, ...]:
    """Return the nodes whose parameters a target's run has (the walking schemes add the IBL)."""
    base = ("plant", "gait_reference", "pid_controller", "pam_driver")
    return base if target == HANGING_TARGET else base + ("ibl_controller",)


def _spec(key: str, target: str, source: str) -> tuple[str, ParamSpec]:
    node, dot, name = key.partition(".")
    if not dot or not name:
        raise ConfigError(
            f"{source}: {key!r} must be node.parameter (e.g. pid_controller.knee.kp)"
        )
    nodes = nodes_of(target)
    if node not in NODE_MODULES:
        raise ConfigError(f"{source}: {key}: unknown node {node!r} (known: {', '.join(nodes)})")
    if node not in nodes:
        raise ConfigError(
            f"{source}: {key}: the {target} target runs no {node} (its nodes: {', '.join(nodes)})"
        )
    specs, _ = node_specs(node)
    by_name = {s.name: s for s in specs}
    spec = by_name.get(name)
    if spec is None or name in ROS_BUILTIN_PARAMS:
        raise ConfigError(
            f"{source}: {key}: unknown parameter {name!r} of {node} "
            f"(known: {', '.join(sorted(by_name))})"
        )
    if name in RUN_SET[node]:
        raise ConfigError(
            f"{source}: {key}: set by brhl run itself from its options; not tunable"
        )
    return node, spec


def _number(source: str, key: str, what: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{source}: {key}.{what} ({value!r}) must be a finite number")
    return float(value)


def space_param(
    key: str,
    target: str,
    low: Any = None,
    high: Any = None,
    log: Any = False,
    source: str = "space",
) -> SpaceParam:
    """Return one varied parameter, its bounds checked against the parameter's declared range.

    A bound not given (None) is the declared one.

    Raises
    ------
    ConfigError
        Naming ``source``, the parameter, the value and what is allowed: an unknown node or
        parameter, one ``brhl run`` sets itself, a parameter that is no number, a bound outside
        the declared range or missing where the parameter declares none, ``low >= high``, a log
        scale over a range that reaches 0.
    """
    node, spec = _spec(key, target, source)
    kind = type(spec.default)
    if kind not in (int, float) or spec.choices:
        raise ConfigError(
            f"{source}: {key} ({kind.__name__} parameter) cannot be varied, only numbers can; "
            "give it under 'fixed'"
        )
    if not isinstance(log, bool):
        raise ConfigError(f"{source}: {key}.log ({log!r}) must be true or false")
    bounds = []
    for what, value, declared in (("low", low, spec.min), ("high", high, spec.max)):
        if value is None:
            if declared is None:
                raise ConfigError(
                    f"{source}: {key}.{what}: needed (the parameter declares no "
                    f"{'lower' if what == 'low' else 'upper'} bound: {spec.allowed()})"
                )
            value = declared
        bounds.append(_number(source, key, what, value))
    lo, hi = bounds
    for what, value in (("low", lo), ("high", hi)):
        below = spec.min is not None and value < spec.min
        if below or (spec.max is not None and value > spec.max):
            raise ConfigError(
                f"{source}: {key}.{what} ({value!r}) is outside the parameter's range "
                f"({spec.allowed()})"
            )
    if not lo < hi:
        raise ConfigError(f"{source}: {key}: low ({lo!r}) must be < high ({hi!r})")
    if log and lo <= 0.0:
        raise ConfigError(f"{source}: {key}: a log scale needs low > 0 (low is {lo!r})")
    integer = kind is int
    if integer and (lo != int(lo) or hi != int(hi)):
        raise ConfigError(f"{source}: {key} is an integer parameter: low and high must be whole")
    return SpaceParam(node, spec.name, lo, hi, log, integer, float(spec.default))


def _fixed(items: Mapping[str, Any], target: str, source: str) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for key, value in items.items():
        node, spec = _spec(str(key), target, source)
        if isinstance(value, int) and not isinstance(value, bool) and type(spec.default) is float:
            value = float(value)
        reason = spec.check(value)
        if reason:
            raise ConfigError(f"{source}: fixed {node}.{reason} (allowed: {spec.allowed()})")
        out.setdefault(node, {})[spec.name] = value
    return out


def parse_space(doc: Any, target: str, source: str) -> Space:
    """Return the space a space file's mapping describes (module docstring), checked.

    Raises
    ------
    ConfigError
        Naming ``source``, the entry, the value and what is allowed (see :func:`space_param`):
        also a document that is no mapping, an unknown top-level or entry key, no parameter to
        vary, a parameter both varied and fixed.
    """
    if target not in TARGETS:
        raise ConfigError(f"{source}: unknown target {target!r} (known: {', '.join(TARGETS)})")
    if not isinstance(doc, Mapping):
        raise ConfigError(
            f"{source}: must be a mapping with 'parameters' (and optionally 'fixed'), "
            f"not {type(doc).__name__}"
        )
    extra = sorted(set(doc) - {"parameters", "fixed"})
    if extra:
        raise ConfigError(
            f"{source}: unknown key {extra[0]!r} (allowed: parameters, fixed)"
        )
    entries = doc.get("parameters") or {}
    fixed_items = doc.get("fixed") or {}
    for what, value in (("parameters", entries), ("fixed", fixed_items)):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{source}: {what} must be a mapping of node.parameter names")
    if not entries:
        raise ConfigError(f"{source}: parameters: names no parameter to vary")
    params = []
    for key, body in entries.items():
        body = {} if body is None else body
        if not isinstance(body, Mapping):
            raise ConfigError(
                f"{source}: {key} must map to {{low, high, log}} (any of them), not {body!r}"
            )
        unknown = sorted(set(body) - _KEYS)
        if unknown:
            raise ConfigError(
                f"{source}: {key}: unknown key {unknown[0]!r} (allowed: low, high, log)"
            )
        params.append(
            space_param(
                str(key), target, body.get("low"), body.get("high"), body.get("log", False), source
            )
        )
    fixed = _fixed(fixed_items, target, source)
    both = sorted({p.key for p in params} & {f"{n}.{k}" for n, v in fixed.items() for k in v})
    if both:
        raise ConfigError(f"{source}: {both[0]} is both varied and fixed")
    return Space(tuple(params), fixed)


def load_space(path: str | Path, target: str) -> Space:
    """Read and check a space file (:func:`parse_space`).

    Raises
    ------
    ConfigError
        If the file is missing, unreadable, no YAML, or holds a bad space (naming the file).
    """
    path = Path(path)
    text = read_text_file(path, "space")
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(f"{path}: malformed YAML{where}") from None
    return parse_space(doc, target, str(path))


_IBL = "ibl_controller"
_PHASES = ("early_stance", "late_stance", "swing_flexion", "swing_extension")

#: Each target's default space: ``{full name: (low, high, log)}``, None for a declared bound.
#: Impedance: each phase's stiffness and damping over about 1.5 decades around the walking rig's
#: gains, the equilibria over the knee's angles in that phase. Echo: both PD gain pairs, the
#: delay fraction and the feedforward lead. Damper: the four levels over the damper's range and
#: the detector's load and swing thresholds. Hanging: the PIDs' gains and the knee's advance.
DEFAULT_SPACES: dict[str, dict[str, tuple[float | None, float | None, bool]]] = {
    "impedance": {
        **{f"{_IBL}.impedance.{ph}.stiffness_nm_per_rad": b for ph, b in zip(_PHASES, (
            (30.0, 1000.0, True), (20.0, 600.0, True), (4.0, 200.0, True), (10.0, 300.0, True)))},
        **{f"{_IBL}.impedance.{ph}.damping_nm_s_per_rad": b for ph, b in zip(_PHASES, (
            (1.0, 40.0, True), (0.5, 20.0, True), (0.1, 8.0, True), (0.5, 20.0, True)))},
        **{f"{_IBL}.impedance.{ph}.equilibrium_rad": b for ph, b in zip(_PHASES, (
            (0.0, 0.5, False), (0.0, 0.8, False), (0.6, 1.4, False), (0.0, 0.4, False)))},
    },
    "echo": {
        f"{_IBL}.echo.kp_nm_per_rad": (150.0, 3000.0, True),
        f"{_IBL}.echo.kd_nm_s_per_rad": (2.0, 80.0, True),
        f"{_IBL}.echo.stance_kp_nm_per_rad": (150.0, 3000.0, True),
        f"{_IBL}.echo.stance_kd_nm_s_per_rad": (2.0, 80.0, True),
        f"{_IBL}.echo.delay_fraction": (0.45, 0.55, False),
        f"{_IBL}.echo.feedforward_lead_s": (0.0, 0.04, False),
    },
    "damper": {
        **{f"{_IBL}.damper.{ph}_nm_s_per_rad": (1.0, 40.0, True) for ph in _PHASES},
        f"{_IBL}.phase.swing_load_fraction": (0.05, 0.2, False),
        f"{_IBL}.phase.late_stance_load_fraction": (0.25, 0.6, False),
        f"{_IBL}.phase.heel_strike_load_fraction": (0.25, 0.8, False),
        f"{_IBL}.phase.swing_extension_knee_rad": (0.4, 1.1, False),
    },
    HANGING_TARGET: {
        "pid_controller.knee.kp": (100.0, 3000.0, True),
        "pid_controller.knee.ti_s": (0.1, 5.0, True),
        "pid_controller.knee.td_s": (0.005, 0.3, True),
        "pid_controller.knee.n_filter": (2.0, 50.0, True),
        "pid_controller.knee.ff_advance_s": (None, 0.05, False),
        "pid_controller.hip.kp": (2000.0, 30000.0, True),
        "pid_controller.hip.ti_s": (0.05, 2.0, True),
        "pid_controller.hip.td_s": (0.002, 0.1, True),
        "pid_controller.hip.ff_advance_s": (None, 0.03, False),
    },
}


def default_space(target: str) -> Space:
    """Return a target's default space (:data:`DEFAULT_SPACES`), checked like a file's.

    Raises
    ------
    ConfigError
        For an unknown target.
    """
    if target not in DEFAULT_SPACES:
        raise ConfigError(f"unknown target {target!r} (known: {', '.join(DEFAULT_SPACES)})")
    doc = {
        "parameters": {
            key: {"low": lo, "high": hi, "log": log}
            for key, (lo, hi, log) in DEFAULT_SPACES[target].items()
        }
    }
    return parse_space(doc, target, f"the {target} default space")


def target_of(rig: Rig, scheme: str | None) -> str:
    """Return the target of a rig and scheme (the hanging rig's, or the walking scheme's).

    Raises
    ------
    ConfigError
        For a scheme on the hanging rig, or a walking scheme with no default space.
    """
    if rig is Rig.HANGING:
        if scheme not in (None, "passive"):
            raise ConfigError(
                f"--ibl {scheme}: the hanging rig has no prosthesis (use --rig biped)"
            )
        return HANGING_TARGET
    walking = [t for t in TARGETS if t != HANGING_TARGET]
    if scheme not in walking:
        raise ConfigError(
            f"--ibl ({scheme!r}): brhl tune tunes one of {', '.join(walking)} on the walking rig"
        )
    return str(scheme)
