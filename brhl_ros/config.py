"""Experiment configuration files: ROS 2 parameter files checked before anything starts.

A configuration is a ROS 2 parameter file (``<node>: ros__parameters: {...}``) holding the
parameters of the loop's nodes. :func:`load_experiment` reads one, refuses a malformed file, an
unknown node or key, a value of the wrong type or out of range (naming the file, the key and what
is allowed) and returns the flat ``{node: {dotted.name: value}}`` that :func:`write_params_file`
writes back for ``--ros-args --params-file``.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType
from typing import Any, Mapping

import yaml

from .errors import ConfigError
from .params import gait_reference, ibl_controller, pam_driver, pid_controller, plant, recorder

#: The nodes an experiment configures, with the module that defines each one's parameters.
NODE_MODULES: dict[str, ModuleType] = {
    "plant": plant,
    "gait_reference": gait_reference,
    "pid_controller": pid_controller,
    "pam_driver": pam_driver,
    "recorder": recorder,
    "ibl_controller": ibl_controller,
}

#: The configuration's section that is not a node's: the subject (:mod:`brhl_ros.models.subject`).
SUBJECT_SECTION = "subject"
#: The configuration file's list of fault specs (brhl_ros.loop.faults), not a node's.
FAULTS_SECTION = "faults"

#: Parameters every rclpy node has without declaring them.
ROS_BUILTIN_PARAMS = {"use_sim_time": False}


def node_specs(node: str):
    """Return a node's ``(specs, validator)``: its ``PARAMS``, its ``validate_params`` or None.

    The ``plant``'s also hold the subject's and the gait cycle's (:mod:`brhl_ros.params.subject`).
    """
    module = NODE_MODULES[node]
    if node == "plant":
        from .params.subject import PLANT_PARAMS, validate_plant_params

        return tuple(module.PARAMS) + PLANT_PARAMS, validate_plant_params
    return tuple(module.PARAMS), getattr(module, "validate_params", None)


def flatten_params(prefix: str, value: Any, out: dict[str, Any]) -> None:
    """Flatten nested parameter mappings into ``out`` as dotted names (``knee.kp``, ``a.b.c``)."""
    if isinstance(value, Mapping):
        for key, sub in value.items():
            if not isinstance(key, str):
                raise ConfigError(
                    f"key {key!r} under {prefix or 'ros__parameters'} must be a string"
                )
            flatten_params(f"{prefix}.{key}" if prefix else key, sub, out)
    else:
        out[prefix] = value


def parse_params_text(text: str, source: str) -> dict[str, dict[str, Any]]:
    """Parse a ROS 2 parameter file's text into ``{node: {dotted.name: value}}``, unchecked.

    Only the file's structure is checked (YAML, a mapping of nodes each holding exactly
    ``ros__parameters``), not its node names, keys or values: :func:`parse_experiment` does that.

    Raises
    ------
    ConfigError
        Naming ``source`` and what is malformed.
    """
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{source}: malformed YAML{where}: {problem}") from None
    if doc is None:
        doc = {}
    if not isinstance(doc, Mapping):
        raise ConfigError(
            f"{source}: must be a mapping of node names to 'ros__parameters', "
            f"not {type(doc).__name__}"
        )
    out: dict[str, dict[str, Any]] = {}
    for node, body in doc.items():
        if node in (SUBJECT_SECTION, FAULTS_SECTION):
            continue  # not a node's: read by load_subject_section, load_faults_section
        if not isinstance(body, Mapping) or set(body) != {"ros__parameters"}:
            raise ConfigError(f"{source}: {node}: must hold exactly one key 'ros__parameters'")
        params = body["ros__parameters"] or {}
        if not isinstance(params, Mapping):
            raise ConfigError(f"{source}: {node}.ros__parameters must be a mapping")
        flat: dict[str, Any] = {}
        flatten_params("", params, flat)
        out[node] = flat
    return out


def parse_experiment(text: str, source: str) -> dict[str, dict[str, Any]]:
    """Parse configuration text into ``{node: {dotted.name: value}}`` and validate it.

    Raises
    ------
    ConfigError
        Naming ``source``, the node, the key, the value and what is allowed.
    """
    out = parse_params_text(text, source)
    for node in out:
        if node not in NODE_MODULES:
            raise ConfigError(
                f"{source}: unknown node {node!r} (known: {', '.join(NODE_MODULES)})"
            )
    for node, flat in out.items():
        check_node_params(node, flat, source)
    return out


def check_node_params(node: str, flat: Mapping[str, Any], source: str) -> None:
    """Refuse unknown keys and bad values of one node's parameters (ConfigError naming them)."""
    specs, validator = node_specs(node)
    by_name = {s.name: s for s in specs}
    for key, value in flat.items():
        if key in ROS_BUILTIN_PARAMS:
            if not isinstance(value, type(ROS_BUILTIN_PARAMS[key])):
                raise ConfigError(f"{source}: {node}.{key} ({value!r}) must be true or false")
            continue
        spec = by_name.get(key)
        if spec is None:
            raise ConfigError(
                f"{source}: {node}: unknown key {key!r} (known: {', '.join(sorted(by_name))})"
            )
        reason = spec.check(value)
        if reason:
            raise ConfigError(f"{source}: {node}.{reason} (allowed: {spec.allowed()})")
    if validator is not None:
        merged = {s.name: s.default for s in specs}
        merged.update({k: v for k, v in flat.items() if k in by_name})
        reason = validator(merged)
        if reason:
            raise ConfigError(f"{source}: {node}: {reason}")


def read_text_file(path: str | Path, kind: str) -> str:
    """Return a text file's contents.

    Raises
    ------
    ConfigError
        Naming the file: ``no such <kind> file``, or why it cannot be read.
    """
    path = Path(path)
    try:
        return path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such {kind} file") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot be read ({exc.__class__.__name__})") from None


def load_experiment(path: str | Path) -> dict[str, dict[str, Any]]:
    """Read and validate a configuration file (see :func:`parse_experiment`)."""
    return parse_experiment(read_text_file(path, "configuration"), str(path))


def load_layers(*paths: str | Path) -> dict[str, dict[str, Any]]:
    """Each file validated, then laid over the ones before it, node by node and key by key."""
    merged: dict[str, dict[str, Any]] = {}
    for path in paths:
        for node, values in load_experiment(path).items():
            merged.setdefault(node, {}).update(values)
    return merged


def load_subject_section(*paths: str | Path):
    """Return the subject of the last of ``paths`` that has a ``subject:`` section, or None.

    Raises
    ------
    ConfigError
        One line naming the file and the subject's key
        (:func:`brhl_ros.models.subject.parse_subject`).
    """
    from .models.subject import parse_subject

    found = None
    for path in paths:
        doc = yaml.safe_load(Path(path).read_text())  # load_layers has read and checked it
        if isinstance(doc, Mapping) and SUBJECT_SECTION in doc:
            found = parse_subject(doc[SUBJECT_SECTION], str(path))
    return found


def load_faults_section(*paths: str | Path) -> list[str]:
    """Return the fault specs of every ``faults:`` list of ``paths``, in order.

    Raises
    ------
    ConfigError
        A ``faults:`` that is not a list of strings (naming the file).
    """
    specs: list[str] = []
    for path in paths:
        doc = yaml.safe_load(Path(path).read_text())
        if isinstance(doc, Mapping) and FAULTS_SECTION in doc:
            got = doc[FAULTS_SECTION] or []
            if not isinstance(got, list) or not all(isinstance(x, str) for x in got):
                raise ConfigError(f"{path}: {FAULTS_SECTION} must be a list of fault specs "
                                  "(strings, e.g. command_loss:knee@2.0+0.1)")
            specs += got
    return specs


def _nest(flat: Mapping[str, Any]) -> dict[str, Any]:
    nested: dict[str, Any] = {}
    for key, value in flat.items():
        here = nested
        parts = key.split(".")
        for part in parts[:-1]:
            here = here.setdefault(part, {})
        here[parts[-1]] = list(value) if isinstance(value, tuple) else value
    return nested


class _NoAliases(yaml.SafeDumper):
    """A dumper that writes a value shared by two nodes twice: rcl's parser takes no aliases."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def to_yaml(
    config: Mapping[str, Mapping[str, Any]], sections: Mapping[str, Any] | None = None
) -> str:
    """Return the configuration as a ROS 2 parameter file's text (no YAML anchors or aliases).

    ``sections`` (``subject:``, ``faults:``, :func:`file_sections`) follow the nodes.
    """
    doc: dict[str, Any] = {node: {"ros__parameters": _nest(flat)} for node, flat in config.items()}
    doc.update(sections or {})
    return yaml.dump(doc, Dumper=_NoAliases, sort_keys=False, default_flow_style=False)


def write_params_file(
    config: Mapping[str, Mapping[str, Any]],
    path: str | Path,
    sections: Mapping[str, Any] | None = None,
) -> Path:
    """Write ``config`` (and ``sections``) as a ROS 2 parameter file at ``path``; its path."""
    path = Path(path)
    path.write_text(to_yaml(config, sections))
    return path


def file_sections(path: str | Path) -> dict[str, Any]:
    """Return a configuration file's ``subject:`` and ``faults:`` sections, each checked.

    What a run reads besides the nodes' parameters (:func:`load_subject_section`,
    :func:`load_faults_section`), as the file writes them, for a layer that carries them on.

    Raises
    ------
    ConfigError
        A bad section (one line naming the file and key).
    """
    out: dict[str, Any] = {}
    if load_subject_section(path) is not None:
        out[SUBJECT_SECTION] = yaml.safe_load(Path(path).read_text())[SUBJECT_SECTION]
    faults = load_faults_section(path)
    if faults:
        out[FAULTS_SECTION] = faults
    return out
