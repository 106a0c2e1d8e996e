"""Parameters of the ``gait_reference`` node (pure: no rclpy) and the gait model they build."""

from __future__ import annotations

import math

from ..models import gait
from .rig import BIONIC_KNEE_MODEL_PARAM, PLAN_PARAMS, RIG_PARAM
from .schema import ParamSpec

PARAMS = (
    RIG_PARAM,
    BIONIC_KNEE_MODEL_PARAM,
    *PLAN_PARAMS,
    ParamSpec(
        "cadence_steps_per_min",
        gait.DEFAULT_CADENCE,
        "walking cadence (one gait cycle = two steps)",
        "steps/min",
        min=gait.CADENCE_MIN,
        max=gait.CADENCE_MAX,
    ),
    ParamSpec(
        "period_s", 0.005, "reference sample period (the control period)", "s", min=1e-4, max=0.1
    ),
    ParamSpec(
        "harmonics",
        gait.DEFAULT_HARMONICS,
        "Fourier harmonics fitted to each joint of Winter's table",
        min=1,
        max=24,
    ),
    ParamSpec(
        "limit_policy",
        "clip",
        "what to do where the reference leaves the leg's joint range",
        choices=gait.LIMIT_POLICIES,
    ),
    ParamSpec(
        "limit_margin_deg",
        math.degrees(gait.DEFAULT_LIMIT_MARGIN_RAD),
        "width of the smooth saturation band inside a violated limit (clip)",
        "deg",
        min=0.01,
        max=10.0,
    ),
)

#: The cycle to play instead of Winter's (the ``gait_reference``'s, and the ``plant``'s through
#: :mod:`brhl_ros.params.subject`).
GAIT_TABLE_PARAM = ParamSpec(
    "gait_table_path",
    "",
    "CSV of the gait cycle to play (columns pct, hip_deg, knee_deg, ankle_deg, as Winter's "
    "table; empty: Winter's table)",
    read_only=True,
)
PARAMS = PARAMS + (GAIT_TABLE_PARAM,)


def validate_params(values) -> str | None:
    """Cross-field rules: a gait cycle of the subject's only on the hanging rig."""
    from ..models.subject import DEFAULT_SUBJECT
    from .subject import walking_rig_refusal

    return walking_rig_refusal(values, DEFAULT_SUBJECT)


def build_reference(values) -> gait.GaitReference:
    """Return the gait model for a set of this node's parameter values.

    Winter's table, or the cycle ``gait_table_path`` names (a subject's).
    """
    from ..tables import load_winter_table

    path = values.get("gait_table_path", "")
    return gait.GaitReference(
        table=load_winter_table(path) if path else None,
        cadence_steps_per_min=values["cadence_steps_per_min"],
        harmonics=values["harmonics"],
        limit_policy=values["limit_policy"],
        limit_margin_rad=math.radians(values["limit_margin_deg"]),
    )
