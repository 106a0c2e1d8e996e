"""The rig sized to a subject: the default subject's URDF is today's, others load and close."""

from __future__ import annotations

import re

import numpy as np
import pytest

from brhl_ros.models import fourbar as fb
from brhl_ros.models.leg import REFERENCE_LEG
from brhl_ros.models.subject import (
    DEFAULT_SUBJECT,
    Subject,
    gain_scales,
    is_default_subject,
    knee_for_subject,
    leg_for_subject,
)
from brhl_ros.params.subject import (
    subject_from_params,
    subject_params,
    validate_plant_params,
)
from brhl_ros.params import plant as plant_params
from brhl_ros.params.schema import with_defaults
from brhl_ros.resources import share_file
from brhl_ros.sim.leg_geometry import leg_geometry, subject_geometry
from brhl_ros.sim.leg_sim import LegSim
from brhl_ros.sim.urdf_gen import generate_urdf

#: The issue's three subjects: the small, the default (the source's Table 1 person), the tall.
SMALL, TALL = Subject(1.55, 50.0), Subject(1.95, 100.0)
NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def _numbers(text: str) -> np.ndarray:
    return np.array([float(x) for x in NUMBER.findall(text)])


def test_the_default_subject_gives_the_committed_urdf_to_1e_9():
    """Every number of the default subject's URDF is the committed file's to 1e-9 (same text)."""
    committed = share_file("urdf", "brhl_leg.urdf").read_text()
    mine = generate_urdf(subject_geometry(DEFAULT_SUBJECT))
    assert NUMBER.sub("#", mine) == NUMBER.sub("#", committed)  # the same elements and names
    np.testing.assert_allclose(_numbers(mine), _numbers(committed), rtol=0.0, atol=1e-9)
    assert mine == committed
    assert subject_geometry() == leg_geometry()
    assert leg_for_subject(DEFAULT_SUBJECT) == REFERENCE_LEG
    assert knee_for_subject(DEFAULT_SUBJECT) == fb.DEFAULT_KNEE


@pytest.mark.parametrize("subject", [SMALL, TALL], ids=["1.55m", "1.95m"])
def test_the_scaled_four_bar_keeps_its_angles_ratio_and_scales_its_icr(subject):
    """The knee scaled by s = L_shank / 0.48 m: same drive range and ratio, the ICR times s."""
    knee = knee_for_subject(subject)
    s = subject.length_m("shank") / REFERENCE_LEG.shank.length_m
    assert knee.thigh_length_m == subject.length_m("thigh")
    assert knee.l3_m == pytest.approx(s * fb.DEFAULT_KNEE.l3_m, rel=1e-12)
    np.testing.assert_allclose(fb.drive_angle_range(knee), fb.drive_angle_range(), atol=1e-12)
    q = np.linspace(*fb.drive_angle_range(), 25)
    np.testing.assert_allclose(
        fb.knee_angle_derivative(q, knee), fb.knee_angle_derivative(q), rtol=1e-9
    )
    ix, iz = fb.icr(q, knee)
    rx, rz = fb.icr(q)
    np.testing.assert_allclose(ix, s * rx, atol=1e-9)
    np.testing.assert_allclose(iz + knee.thigh_length_m, s * (rz + fb.DEFAULT_KNEE.thigh_length_m),
                               atol=1e-9)


@pytest.mark.parametrize(
    "subject", [SMALL, DEFAULT_SUBJECT, TALL], ids=["1.55m", "1.76m", "1.95m"]
)
def test_each_subjects_urdf_loads_closes_and_weighs_the_subjects_leg(subject, tmp_path):
    """The subject's URDF loads in the plant's engine, the four-bar closes, the masses are his."""
    import xml.etree.ElementTree as ET

    geometry = subject_geometry(subject)
    path = tmp_path / "leg.urdf"
    path.write_text(generate_urdf(geometry))
    sim = LegSim(path, geometry=geometry)
    try:
        assert sim.closure_error_m() < 1e-6  # the plant's own check (float text in the URDF)
    finally:
        sim.close()
    masses = {link.get("name"): float(link.find("inertial/mass").get("value"))
              for link in ET.parse(path).getroot().iter("link")}
    leg = leg_for_subject(subject)
    for segment in ("thigh", "shank", "foot"):
        assert masses[segment] == pytest.approx(getattr(leg, segment).mass_kg, rel=1e-9)


def test_a_subjects_urdf_is_refused_with_the_reference_geometry(tmp_path):
    """The small subject's URDF does not close with the reference four-bar: a one-line error."""
    from brhl_ros.errors import ParameterError

    path = tmp_path / "small.urdf"
    path.write_text(generate_urdf(subject_geometry(SMALL)))
    with pytest.raises(ParameterError, match="does not match the four-bar model"):
        LegSim(path).close()


def test_gain_scales_follow_the_straight_legs_inertia():
    """Kp scales by J_subject / J_reference: 1 for the default, 0.45/0.42 small, 1.42/1.33 tall."""
    assert gain_scales(DEFAULT_SUBJECT) == (1.0, 1.0)
    np.testing.assert_allclose(gain_scales(SMALL), (0.4496, 0.4195), atol=5e-4)
    np.testing.assert_allclose(gain_scales(TALL), (1.4232, 1.3278), atol=5e-4)


@pytest.mark.parametrize(
    "subject",
    [DEFAULT_SUBJECT, SMALL, Subject(1.62, 58.0, sex="female", table="de_leva",
                                     thigh_length_m=0.40, shank_mass_kg=2.9)],
    ids=["default", "tables", "measured"],
)
def test_subject_parameters_round_trip(subject):
    """A subject as the plant's subject.* parameters and back is the same subject."""
    values = with_defaults(plant_params.PARAMS, subject_params(subject))
    assert subject_from_params(values) == subject
    assert is_default_subject(subject_from_params(values)) == (subject is DEFAULT_SUBJECT)


def test_plant_defaults_are_the_default_subject_and_walking_refuses_another():
    """No subject.* given: the default subject; a walking rig with another: the reason, once.

    The walking rig takes a subject's gait (``gait_table_path``), not yet a subject.
    """
    from brhl_ros.config import node_specs

    specs, validate = node_specs("plant")
    defaults = {s.name: s.default for s in specs}
    assert subject_from_params(defaults) == DEFAULT_SUBJECT
    assert validate_plant_params(defaults) is None
    small = dict(defaults, **subject_params(SMALL))
    assert validate(small) is None
    reason = validate(dict(small, rig="biped"))
    assert "not supported on the walking rig yet" in reason and "\n" not in reason
    assert validate(dict(defaults, rig="biped", gait_table_path="c.csv")) is None  # a gait: taken
    assert "subject.height_m (2.3) must be in [1.4, 2.1] m" in validate(
        dict(defaults, **{"subject.height_m": 2.3})
    )
