"""The ``rig`` parameter every loop node declares: which test-bed it is part of."""

from __future__ import annotations

from ..rigs import RIGS, Rig
from ..sim.walking_reference import BIONIC_KNEE_MODELS
from .schema import ParamSpec

#: ``rig``, read-only: the hanging rig (the artificial leg on a fixed hip, today's names) or the
#: walking rig (both legs on the treadmill, joint names prefixed ``artificial_`` / ``bionic_``).
RIG_PARAM = ParamSpec(
    "rig",
    Rig.HANGING.value,
    "hanging: the artificial leg on a fixed hip; biped: both legs walking on the treadmill (joint "
    "names prefixed artificial_ / bionic_)",
    choices=RIGS,
    read_only=True,
)

#: ``bionic_knee_model``, read-only, declared by every node that builds the walking reference
#: (the plant, the gait reference, the PID controller) so that all three build the same one;
#: ``brhl run`` sets it from the prosthesis scheme (:func:`~.ibl_controller.scheme_knee_model`).
BIONIC_KNEE_MODEL_PARAM = ParamSpec(
    "bionic_knee_model",
    BIONIC_KNEE_MODELS[0],
    "biped: the bionic knee angle the walking reference plans the stances for: preswing "
    "(straight, flexing from 30 % of its own stance), winter (Winter's knee, as echo plays it), "
    "straight",
    choices=BIONIC_KNEE_MODELS,
    read_only=True,
)

#: ``plan.*``, read-only, declared by every node that builds the walking reference: the load and
#: the feet the reference plans each stance foot's sink for
#: (:func:`~brhl_ros.sim.walking_reference.design_for`). 0: the default rig's. ``brhl run`` sets
#: them from the plant's rig (:func:`~brhl_ros.params.plant.reference_plan`), and the plant refuses
#: a plan that is not its rig's.
PLAN_PARAMS = (
    ParamSpec("plan.weight_n", 0.0, "biped: the rig's weight the reference plans for: the "
              "mass the slider carries x 9.81; 0: the default rig's", "N",
              min=0.0, max=5000.0, read_only=True),
    ParamSpec("plan.bws_fraction", 0.0, "biped: the share of it the body-weight support takes "
              "off the feet (the plant's biped.bws_fraction)", min=0.0, max=0.9,
              read_only=True),
    ParamSpec("plan.heel_stiffness_n_m", 0.0, "biped: the heel pad's stiffness the reference "
              "plans the sink for (the plant's biped.heel_stiffness_n_m); 0: the default", "N/m",
              min=0.0, max=1e7, read_only=True),
    ParamSpec("plan.sole_stiffness_n_m", 0.0, "biped: a sole sphere's stiffness the reference "
              "plans the sink for (the plant's biped.sole_stiffness_n_m); 0: the default", "N/m",
              min=0.0, max=1e8, read_only=True),
)
