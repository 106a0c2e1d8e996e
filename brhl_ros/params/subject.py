"""The subject's and the subject's gait's parameters (pure: no rclpy), shared by the nodes.

A configuration's ``subject:`` section (:mod:`brhl_ros.models.subject`) reaches the ``plant`` as
the ``subject.*`` parameters below, which build the leg it simulates (the URDF it loads must be
that subject's: ``brhl run`` writes it). Every ``subject.*`` default is the default subject's
(:data:`~brhl_ros.models.subject.DEFAULT_SUBJECT`, the source's Table 1 person): a measured value
of 0 means "from the anthropometric table", an empty ``subject.sex`` "no column".

``gait_table_path`` (the ``gait_reference``'s, declared in its module, and the ``plant``'s
through :data:`PLANT_PARAMS`) names the cycle a run plays instead of
Winter's, as Winter's table has it (columns ``pct``, ``hip_deg``, ``knee_deg``, ``ankle_deg``;
:func:`brhl_ros.gaitfile.cycle.write_cycle_table` writes a subject's).
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any, Mapping

from ..errors import ParameterError
from ..models import subject as S
from ..rigs import Rig
from .gait_reference import GAIT_TABLE_PARAM
from .schema import ParamSpec

_D = S.DEFAULT_SUBJECT
#: The prefix of the subject's parameters.
PREFIX = "subject."
#: Units of the measured values, by the key's ending.
_UNITS = {"_m": "m", "_kg": "kg"}
_MEASURED = tuple(f.name for f in fields(S.Subject)[4:])


def _measured_spec(key: str) -> ParamSpec:
    unit = next(u for end, u in _UNITS.items() if key.endswith(end))
    what = key.rsplit("_", 1)[0].replace("_", " ")
    return ParamSpec(
        PREFIX + key,
        float(getattr(_D, key)),
        f"the subject's measured {what} (0: from the anthropometric table)",
        unit,
        min=0.0,
        read_only=True,
    )


#: The subject's parameters (the ``plant``'s; models.subject has the tables and the limits).
SUBJECT_PARAMS = (
    ParamSpec(
        PREFIX + "height_m", _D.height_m, "the subject's body height", "m",
        min=S.HEIGHT_RANGE_M[0], max=S.HEIGHT_RANGE_M[1], read_only=True,
    ),
    ParamSpec(
        PREFIX + "mass_kg", _D.mass_kg, "the subject's body mass", "kg",
        min=S.MASS_RANGE_KG[0], max=S.MASS_RANGE_KG[1], read_only=True,
    ),
    ParamSpec(
        PREFIX + "sex", "", "the anthropometric table's column (empty: none; de_leva needs one)",
        choices=("",) + S.SEXES, read_only=True,
    ),
    ParamSpec(
        PREFIX + "table", _D.table, "the anthropometric table: winter (Dempster) or de_leva",
        choices=S.TABLES, read_only=True,
    ),
) + tuple(_measured_spec(key) for key in _MEASURED)


def subject_params(subject: S.Subject) -> dict[str, Any]:
    """Return ``subject`` as the ``subject.*`` parameter values (0 and "" for the table's)."""
    out: dict[str, Any] = {}
    for f in fields(S.Subject):
        value = getattr(subject, f.name)
        if value is None:
            value = "" if f.name == "sex" else 0.0
        out[PREFIX + f.name] = value
    return out


def subject_from_params(values: Mapping[str, Any]) -> S.Subject:
    """Return the subject of a node's parameter values; the default subject if it has none.

    Raises
    ------
    ParameterError
        The subject's rule that the values break (:func:`brhl_ros.models.subject.check_subject`).
    """
    if PREFIX + "height_m" not in values:
        return _D
    kwargs: dict[str, Any] = {}
    for f in fields(S.Subject):
        value = values[PREFIX + f.name]
        if (f.name in _MEASURED and value == 0.0) or (f.name == "sex" and value == ""):
            value = None
        kwargs[f.name] = value
    return S.Subject(**kwargs)


def validate_subject_params(values: Mapping[str, Any]) -> str | None:
    """Cross-field rules of the subject's parameters (why they are not allowed, or None)."""
    try:
        subject_from_params(values)
    except ParameterError as exc:
        return str(exc)
    return None


#: What the ``plant`` declares besides ``brhl_ros.params.plant.PARAMS``: the subject and the cycle.
PLANT_PARAMS = SUBJECT_PARAMS + (GAIT_TABLE_PARAM,)


def validate_plant_params(values: Mapping[str, Any]) -> str | None:
    """Return why the ``plant``'s values break its rules (``params.plant``) or the subject's."""
    from .plant import validate_params

    return (
        validate_params(values)
        or validate_subject_params(values)
        or walking_rig_refusal(values, subject_from_params(values))
    )


#: Why the walking rig takes no subject yet (its legs, trunk and bionic leg are the reference
#: person's; it takes a subject's gait, ``gait_table_path``).
WALKING_RIG_NOT_YET = (
    "is not supported on the walking rig yet (rig biped: its legs, trunk and bionic leg are the "
    "reference person's; a subject's gait, --gait, is); use the hanging rig"
)


def walking_rig_refusal(values: Mapping[str, Any], subject: S.Subject) -> str | None:
    """Return why a walking rig's values ask for what it cannot do yet, or None.

    A subject other than the default on ``rig`` biped.
    """
    if values.get("rig") != Rig.BIPED:
        return None
    if not S.is_default_subject(subject):
        return f"a subject other than the default (subject.height_m {subject.height_m}) " + (
            WALKING_RIG_NOT_YET
        )
    return None
