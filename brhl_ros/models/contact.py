"""Foot contact from a vertical force with hysteresis: heel strike and toe-off, on line.

A foot is in contact from the sample where its vertical force reaches ``strike_fraction * W`` until
the sample where it falls to ``off_fraction * W`` (``W`` = the weight the legs carry, N;
``off_fraction < strike_fraction``, so noise between the two levels cannot make it chatter). Each
event's time is interpolated linearly between the two samples that bracket the crossing. The
defaults 0.10 / 0.05 W sit 0.30 % of the cycle after Winter's heel strike and at 61.54 % (toe-off;
Winter's vertical force is 0.06 N/kg at 64 % and 0 at 66 %), measured on
``winter_normal_gait.csv`` (docs/gait_analysis.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError
from ..units import G0_M_S2
from . import law_checks as chk

#: The reference person's weight (models/leg.py: 75 kg) at 9.81 m/s^2, the default ``W``.
REFERENCE_WEIGHT_N = 75.0 * G0_M_S2

NO_EVENT = 0
HEEL_STRIKE = 1
TOE_OFF = -1


@dataclass(frozen=True)
class ContactParams:
    """Contact thresholds as fractions of the weight the legs carry.

    Attributes
    ----------
    body_weight_n : float
        ``W`` (N, > 0). Default 735.75 (75 kg x 9.81 m/s^2).
    strike_fraction : float
        Heel strike when the force rises to ``strike_fraction W``. Default 0.10.
    off_fraction : float
        Toe-off when the force falls to ``off_fraction W`` (0 < off < strike). Default 0.05.
    """

    body_weight_n: float = REFERENCE_WEIGHT_N
    strike_fraction: float = 0.10
    off_fraction: float = 0.05

    def __post_init__(self) -> None:
        """Validate the fields (ParameterError quoting the bad value)."""
        chk.positive("body_weight_n", self.body_weight_n, "N")
        chk.in_range("strike_fraction", self.strike_fraction, 0.0, 1.5, lo_open=True)
        chk.in_range(
            "off_fraction",
            self.off_fraction,
            0.0,
            self.strike_fraction,
            "(below strike_fraction)",
            lo_open=True,
            hi_open=True,
        )

    @property
    def strike_n(self) -> float:
        """Heel-strike force level (N)."""
        return self.strike_fraction * self.body_weight_n

    @property
    def off_n(self) -> float:
        """Toe-off force level (N)."""
        return self.off_fraction * self.body_weight_n


def _crossing_time(t0: float, f0: float, t1: float, f1: float, level: float) -> float:
    if f1 == f0 or not math.isfinite(t0):
        return t1
    s = (level - f0) / (f1 - f0)
    return t0 + min(max(s, 0.0), 1.0) * (t1 - t0)


class ContactDetector:
    """On-line heel-strike / toe-off detector for one foot (module docstring).

    Parameters
    ----------
    params
        Thresholds.
    in_contact
        Contact state before the first sample.
    """

    def __init__(self, params: ContactParams | None = None, in_contact: bool = False) -> None:
        self.params = params if params is not None else ContactParams()
        self.in_contact = bool(in_contact)
        self.event_t_s = math.nan
        self._t = -math.inf
        self._f = math.nan

    def set_params(self, params: ContactParams) -> None:
        """Apply new thresholds from the next sample on (the contact state is kept)."""
        self.params = params

    def update(self, t_s: float, force_n: float) -> int:
        """Take one sample; return :data:`HEEL_STRIKE`, :data:`TOE_OFF` or :data:`NO_EVENT`.

        On an event, :attr:`event_t_s` is its interpolated time (s).

        Raises
        ------
        ParameterError
            If an input is not finite or time goes backwards.
        """
        t = chk.finite("t_s", t_s, "s")
        f = chk.finite("force_n", force_n, "N")
        if t < self._t:
            raise ParameterError(f"t_s ({t_s}) must not be before the last sample ({self._t})")
        event = NO_EVENT
        p = self.params
        if not self.in_contact and f >= p.strike_n:
            self.in_contact = True
            self.event_t_s = _crossing_time(self._t, self._f, t, f, p.strike_n)
            event = HEEL_STRIKE
        elif self.in_contact and f <= p.off_n:
            self.in_contact = False
            self.event_t_s = _crossing_time(self._t, self._f, t, f, p.off_n)
            event = TOE_OFF
        self._t, self._f = t, f
        return event
