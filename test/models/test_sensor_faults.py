"""Sensor faults: what the prosthesis's controller reads under noise, bias, stuck and dropout."""

import math

import numpy as np
import pytest

from brhl_ros.errors import ParameterError
from brhl_ros.models.sensor_faults import SensorFault, SensorFaults

P = 5_000_000
TRUE = (0.3, 1.5, 0.1, 600.0)


def test_outside_its_window_a_fault_changes_nothing():
    """Before and after its window every reading is the true one, to the bit."""
    s = SensorFaults([SensorFault("bias", "knee_angle", 10 * P, 20 * P, 0.1)])
    assert s.apply(9 * P, TRUE) == TRUE and s.apply(20 * P, TRUE) == TRUE


def test_a_bias_adds_its_offset_to_its_sense_only():
    """A bias of 0.1 rad on the knee angle reads 0.4 rad; the other three senses are true."""
    s = SensorFaults([SensorFault("bias", "knee_angle", 0, 10 * P, 0.1)])
    assert s.apply(P, TRUE) == pytest.approx((0.4, 1.5, 0.1, 600.0), abs=1e-15)


def test_noise_has_its_sigma_and_depends_on_the_stamp_alone():
    """Noise has its sigma, a zero mean, and depends on the stamp and the seed alone."""
    # Noise of sigma 20 N: 4000 stamps give a standard deviation within 5 % (the sample's
    # standard error is 1.1 %), a mean within 4 standard errors of 0, and a stamp read twice,
    # or by a second instance, reads the same.
    fault = SensorFault("noise", "pylon_load", 0, 4000 * P, 20.0, seed=7)
    s = SensorFaults([fault])
    e = np.array([s.apply(k * P, TRUE)[3] - 600.0 for k in range(4000)])
    assert abs(e.std() / 20.0 - 1.0) < 0.05
    assert abs(e.mean()) < 4 * 20.0 / math.sqrt(4000)
    assert SensorFaults([fault]).apply(123 * P, TRUE) == s.apply(123 * P, TRUE)


def test_a_stuck_reading_holds_the_value_of_its_first_stamp():
    """A stuck reading holds its window's first true value until a new run."""
    # A stuck rate reads the window's first true value however the true one moves; a new run
    # (time going back) forgets it.
    s = SensorFaults([SensorFault("stuck", "knee_rate", 2 * P, 10 * P)])
    assert s.apply(2 * P, (0.0, 1.0, 0.0, 0.0))[1] == 1.0
    assert s.apply(3 * P, (0.0, -4.0, 0.0, 0.0))[1] == 1.0
    assert s.apply(2 * P, (0.0, 2.5, 0.0, 0.0))[1] == 2.5


def test_a_dropout_reads_nan():
    """A dropout of the thigh reads NaN in its window."""
    s = SensorFaults([SensorFault("dropout", "thigh_angle", 0, P + 1)])
    assert math.isnan(s.apply(P, TRUE)[2]) and s.apply(2 * P, TRUE)[2] == 0.1


def test_a_bad_sensor_fault_is_refused_naming_it():
    """An unknown sense, an empty window and a non-finite severity are refused."""
    for kw, word in (({"sense": "ankle"}, "sense ('ankle')"),
                     ({"end_ns": 0}, "window [0, 0)"),
                     ({"severity": math.inf}, "severity (inf)")):
        args = {"kind": "noise", "sense": "knee_angle", "start_ns": 0, "end_ns": P, **kw}
        with pytest.raises(ParameterError, match=word.replace("(", r"\(").replace(")", r"\)")
                           .replace("[", r"\[")):
            SensorFault(**args)
