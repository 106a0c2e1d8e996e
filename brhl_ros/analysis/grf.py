"""Ground reaction force of each leg over its stance in body weights, against Winter's curves.

Normalisation: force / ``W`` (``W`` the weight the legs carry, N; :func:`~.gait_events.
weight_carried_n`), so 1 BW is that weight. Winter's table is per kilogram; it becomes BW by
dividing by g = 9.81 m/s^2. Fore-aft force + anterior (propulsive), vertical + up.

Percent of stance: each stance (heel strike to toe-off, :func:`~.gait_events.detect_contacts`) is
resampled on ``STANCE_PCT`` (0, 2, ..., 100 % of its duration) by linear interpolation. Winter's
curve is given over % of the gait cycle; its stance is found with the same detector and thresholds
on its vertical force (defaults: heel strike at 0.30 %, toe-off at 61.54 % of the cycle), and
``% stance = 100 (% cycle - HS) / (TO - HS)``, so both sides are cut alike.

Landmarks of a stance curve (% of stance, BW, BW s): first vertical peak = maximum over the first
half of stance, second = maximum over the second half, valley = minimum between them; braking
peak = minimum of the fore-aft force, propulsive peak = its maximum; impulses = trapezoidal
integrals over the stance's duration of the vertical force, of the negative part (braking) and of
the positive part (propulsive) of the fore-aft force.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..models.contact import ContactParams
from ..units import G0_M_S2
from .gait_events import ContactEvents, detect_contacts
from .winter_reference import WinterReference, load_winter_reference

#: Percent-of-stance grid.
STANCE_PCT = np.linspace(0.0, 100.0, 51)
#: Gravity used to turn Winter's N/kg into body weights (the package's one g).
G_M_S2 = G0_M_S2


@dataclass(frozen=True, eq=False)
class StanceCurves:
    """Stances of one leg resampled on ``pct`` (rows = stances), their durations and means."""

    pct: np.ndarray
    vertical_bw: np.ndarray
    fore_aft_bw: np.ndarray
    durations_s: np.ndarray

    @property
    def mean_vertical_bw(self) -> np.ndarray:
        """Return the mean vertical curve over the stances."""
        return self.vertical_bw.mean(axis=0)

    @property
    def mean_fore_aft_bw(self) -> np.ndarray:
        """Return the mean fore-aft curve over the stances."""
        return self.fore_aft_bw.mean(axis=0)


def in_body_weights(
    t_s, vertical_n, fore_aft_n, body_weight_n: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return ``(t, Fz / W, Fx / W)`` as arrays, the record checked.

    Raises
    ------
    ParameterError
        If ``body_weight_n`` is not > 0 or the arrays differ in length.
    """
    if not body_weight_n > 0.0:
        raise ParameterError(f"body_weight_n ({body_weight_n}) must be > 0 N")
    t = np.asarray(t_s, float)
    fz = np.asarray(vertical_n, float) / body_weight_n
    fx = np.asarray(fore_aft_n, float) / body_weight_n
    if not len(t) == len(fz) == len(fx):
        raise ParameterError(
            f"ground forces: {len(t)} stamps, {len(fz)} vertical and {len(fx)} fore-aft samples"
        )
    return t, fz, fx


def impulses_bw_s(t_s, fore_aft_bw) -> tuple[float, float]:
    """Return the braking and propulsive impulses (BW s) of a fore-aft force over ``t_s``.

    The trapezoidal integrals of its negative and its positive part: ``int min(Fx, 0) dt`` and
    ``int max(Fx, 0) dt``.
    """
    x = np.asarray(fore_aft_bw, float)
    return (float(np.trapezoid(np.minimum(x, 0.0), t_s)),
            float(np.trapezoid(np.maximum(x, 0.0), t_s)))


def stance_curves(
    t_s, vertical_n, fore_aft_n, events: ContactEvents, body_weight_n: float
) -> StanceCurves:
    """Return every complete stance (a heel strike followed by a toe-off) in BW on % stance.

    Raises
    ------
    ParameterError
        If ``body_weight_n`` is not > 0, the arrays differ in length or no complete stance lies
        in the record.
    """
    t, fz, fx = in_body_weights(t_s, vertical_n, fore_aft_n, body_weight_n)
    rows_z, rows_x, durations = [], [], []
    for hs, to in events.stances_within(t[0], t[-1]):
        at = hs + STANCE_PCT / 100.0 * (to - hs)
        rows_z.append(np.interp(at, t, fz))
        rows_x.append(np.interp(at, t, fx))
        durations.append(to - hs)
    if not rows_z:
        raise ParameterError("no complete stance (heel strike then toe-off) in the record")
    return StanceCurves(STANCE_PCT.copy(), np.array(rows_z), np.array(rows_x), np.array(durations))


def winter_stance_curves(
    contact: ContactParams | None = None, reference: WinterReference | None = None
) -> StanceCurves:
    """Return Winter's stance in BW on % stance, cut with the contact thresholds (module doc)."""
    ref = reference if reference is not None else load_winter_reference()
    p = contact if contact is not None else ContactParams()
    period = ref.cycle_s
    t = np.concatenate([ref.phase[:-1], 1.0 + ref.phase]) * period
    fz = np.concatenate([ref.vertical_n_per_kg[:-1], ref.vertical_n_per_kg]) / G_M_S2
    fx = np.concatenate([ref.fore_aft_n_per_kg[:-1], ref.fore_aft_n_per_kg]) / G_M_S2
    unit = ContactParams(1.0, p.strike_fraction, p.off_fraction)
    events = detect_contacts(t, fz, unit)
    first = ContactEvents(events.heel_strikes_s[:1], events.toe_offs_s)
    return stance_curves(t, fz, fx, first, 1.0)


@dataclass(frozen=True)
class GrfLandmarks:
    """Landmarks of one stance curve (module docstring); times in % of stance."""

    first_peak_bw: float
    first_peak_pct: float
    valley_bw: float
    valley_pct: float
    second_peak_bw: float
    second_peak_pct: float
    braking_peak_bw: float
    braking_peak_pct: float
    propulsive_peak_bw: float
    propulsive_peak_pct: float
    vertical_impulse_bw_s: float
    braking_impulse_bw_s: float
    propulsive_impulse_bw_s: float


def grf_landmarks(pct, vertical_bw, fore_aft_bw, stance_s: float) -> GrfLandmarks:
    """Return the landmarks of a stance curve given on ``pct`` (% of a stance lasting stance_s)."""
    p = np.asarray(pct, float)
    z = np.asarray(vertical_bw, float)
    x = np.asarray(fore_aft_bw, float)
    half = p <= 0.5 * (p[0] + p[-1])
    i1 = int(np.argmax(np.where(half, z, -np.inf)))
    i2 = int(np.argmax(np.where(~half, z, -np.inf)))
    iv = i1 + int(np.argmin(z[i1 : i2 + 1]))
    ib, ip = int(np.argmin(x)), int(np.argmax(x))
    time = (p - p[0]) / (p[-1] - p[0]) * stance_s
    return GrfLandmarks(
        float(z[i1]), float(p[i1]), float(z[iv]), float(p[iv]), float(z[i2]), float(p[i2]),
        float(x[ib]), float(p[ib]), float(x[ip]), float(p[ip]),
        float(np.trapezoid(z, time)),
        *impulses_bw_s(time, x),
    )


@dataclass(frozen=True)
class GrfComparison:
    """A leg's mean stance against Winter's: RMS differences (BW) and both sets of landmarks."""

    rms_vertical_bw: float
    rms_fore_aft_bw: float
    leg: GrfLandmarks
    winter: GrfLandmarks


def compare_with_winter(curves: StanceCurves, winter: StanceCurves | None = None) -> GrfComparison:
    """Return the RMS differences of the mean curves from Winter's, and the landmarks of both."""
    w = winter if winter is not None else winter_stance_curves()
    z, x = curves.mean_vertical_bw, curves.mean_fore_aft_bw
    return GrfComparison(
        float(np.sqrt(np.mean((z - w.mean_vertical_bw) ** 2))),
        float(np.sqrt(np.mean((x - w.mean_fore_aft_bw) ** 2))),
        grf_landmarks(curves.pct, z, x, float(curves.durations_s.mean())),
        grf_landmarks(w.pct, w.mean_vertical_bw, w.mean_fore_aft_bw, float(w.durations_s.mean())),
    )
