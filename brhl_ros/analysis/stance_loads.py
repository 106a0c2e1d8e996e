r"""A leg's loads stance by stance, from the raw force-plate samples: what a mean curve can hide.

Each stance runs from a heel strike to the next toe-off of the gait-event detector
(:mod:`~.gait_events`); inside it every figure is taken from the raw samples of the foot's force
(``/<leg>/foot_wrench``, one period mean per control cycle), with no filter and no debounce, in
body weights (``W``, the weight the legs carry, N). What a user's script reads from the bag is
that period mean: the plant's force plate averages the contact force over the period's physics
steps (5 of 1 ms), which is all the bag holds. Within a period the force strays from it at heel
strike (by up to 0.78 W in a per-step recording of the passive run, whose steepest rise between
physics steps was 926 W/s against 110 W/s between periods), so the largest force and the peak
rate here are those of the bag's samples, not of the engine's steps:

- **largest force**: the largest vertical sample of the stance;
- **contact loss**: a vertical sample below ``LOSS_BW`` = 0.02 W between 5 % and 90 % of the
  stance (a foot that bounces off the belt and lands again inside one stance, which a debounced
  event detector does not report as a new step);
- **loading rate** (W/s): the mean slope of the vertical force from 20 % to 80 % of the stance's
  first peak (the largest vertical sample of its first half), the "average loading rate" of
  walking and running studies; Winter's normal gait gives 8.8 W/s (his stance, 0 to 62 % of the
  1.14 s cycle, in :func:`stance_loads`), and Keller et al. (Clin. Biomech. 11(5), 1996) report
  about 8 W/s at 1.5 m/s. The rise is read from the last sample before the heel strike (the foot
  off the belt, below the detector's contact threshold), so a landing whose first sample in
  contact is already past 20 % of the peak (the hardest ones) is measured, not dropped. Also the
  steepest rise between two samples (the raw peak rate);
- **braking and propulsive impulses** (W s): the integrals over the stance of the negative and the
  positive part of the fore-aft force (+ anterior, propulsive);
- **mean fore-aft force** over the first and the second half of the stance (W): braking then
  propulsion in a person's walk (Winter: -0.10 and +0.09 W; braking and propulsive impulses
  -0.039 and +0.035 W s).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .gait_events import ContactEvents
from .grf import StanceCurves, impulses_bw_s, in_body_weights

#: A vertical force below this (in W) between 5 and 90 % of a stance is a loss of contact. Below
#: the gait-event detector's toe-off level (``ContactParams.off_fraction``, 0.05 W, with its
#: debounce): a foot that bounces off the belt inside a stance dips this low without the
#: detector ending the stance, which is what this measure is for.
LOSS_BW = 0.02
#: The part of the stance where a loss of contact is looked for (fractions of its duration).
LOSS_WINDOW = (0.05, 0.90)
#: The first peak's fractions between which the loading rate is taken.
LOADING_RATE_SPAN = (0.2, 0.8)


@dataclass(frozen=True)
class StanceLoad:
    """The raw loads of one stance (module docstring); forces in W, times in s."""

    start_s: float
    end_s: float
    largest_bw: float
    lowest_mid_bw: float
    lost_contact: bool
    loading_rate_bw_s: float
    peak_rate_bw_s: float
    braking_impulse_bw_s: float
    propulsive_impulse_bw_s: float
    fore_aft_first_half_bw: float
    fore_aft_second_half_bw: float


def _loading_rate(t: np.ndarray, fz: np.ndarray, half_s: float) -> float:
    """Return the mean slope between 20 and 80 % of the first peak (NaN if it cannot be found).

    ``t``, ``fz``: the rise's samples (the stance's, after the last one before it); the first peak
    is the largest sample up to ``half_s``, the middle of the stance.
    """
    half = t <= half_s
    if half.sum() < 3:
        return float("nan")
    i_peak = int(np.argmax(np.where(half, fz, -np.inf)))
    peak = fz[i_peak]
    lo, hi = LOADING_RATE_SPAN[0] * peak, LOADING_RATE_SPAN[1] * peak
    rise_t, rise_f = t[: i_peak + 1], fz[: i_peak + 1]
    above_lo = np.nonzero(rise_f >= lo)[0]
    above_hi = np.nonzero(rise_f >= hi)[0]
    if len(above_lo) == 0 or len(above_hi) == 0 or above_lo[0] == 0:
        return float("nan")

    def crossing(level: float, k: int) -> float:  # the first rise through ``level`` at k
        f0, f1 = rise_f[k - 1], rise_f[k]
        return float(rise_t[k - 1] + (level - f0) / (f1 - f0) * (rise_t[k] - rise_t[k - 1]))

    t_lo = crossing(lo, int(above_lo[0]))
    k_hi = int(above_hi[0])
    t_hi = crossing(hi, k_hi) if k_hi > 0 else float(rise_t[0])
    return float((hi - lo) / (t_hi - t_lo)) if t_hi > t_lo else float("nan")


def stance_loads(
    t_s, vertical_n, fore_aft_n, events: ContactEvents, body_weight_n: float
) -> list[StanceLoad]:
    """Return the raw loads of every complete stance (a heel strike followed by a toe-off).

    Raises
    ------
    ParameterError
        If ``body_weight_n`` is not > 0 or the arrays differ in length.
    """
    t, fz, fx = in_body_weights(t_s, vertical_n, fore_aft_n, body_weight_n)
    out = []
    for hs, to in events.stances_within(t[0], t[-1]):
        inside = (t >= hs) & (t <= to)
        if inside.sum() < 3:
            continue
        ts, z, x = t[inside], fz[inside], fx[inside]
        k0 = int(np.argmax(inside))  # the rise from the last sample off the belt, if any
        rise = (ts, z) if k0 == 0 else (np.r_[t[k0 - 1], ts], np.r_[fz[k0 - 1], z])
        u = (ts - hs) / (to - hs)
        mid = (u >= LOSS_WINDOW[0]) & (u <= LOSS_WINDOW[1])
        lowest = float(z[mid].min()) if mid.any() else float("nan")
        rates = np.diff(z) / np.diff(ts)
        first = u <= 0.5
        impulses = impulses_bw_s(ts, x)
        out.append(
            StanceLoad(
                start_s=float(hs),
                end_s=float(to),
                largest_bw=float(z.max()),
                lowest_mid_bw=lowest,
                lost_contact=bool(mid.any() and lowest < LOSS_BW),
                loading_rate_bw_s=_loading_rate(*rise, 0.5 * (hs + to)),
                peak_rate_bw_s=float(rates.max()) if len(rates) else float("nan"),
                braking_impulse_bw_s=impulses[0],
                propulsive_impulse_bw_s=impulses[1],
                fore_aft_first_half_bw=float(x[first].mean()),
                fore_aft_second_half_bw=float(x[~first].mean()) if (~first).any() else 0.0,
            )
        )
    return out


def winter_stance_loads(winter: StanceCurves) -> list[StanceLoad]:
    """Return the loads of Winter's mean stance (the ``Winter`` column of the report)."""
    duration = float(winter.durations_s.mean())
    t = winter.pct / 100.0 * duration
    events = ContactEvents((0.0,), (duration,))
    return stance_loads(t, winter.mean_vertical_bw, winter.mean_fore_aft_bw, events, 1.0)


def loads_summary(stances: list[StanceLoad]) -> dict[str, Any]:
    """Return a leg's load figures over its stances (summary.json's ``grf.<leg>.loads``).

    ``largest_bw`` is the largest force of any one stance; the loading rate and impulses are means
    over the stances (``loading_rate_max_bw_s`` the largest stance's, ``loading_rate_stances``
    how many stances gave one: a stance with no rise to read, at the record's start, gives none);
    ``contact_losses`` counts
    the stances with a loss of contact and ``lost_contact_at_s`` their heel strikes,
    ``largest_at_s`` is the heel strike of the stance with the largest force, ``lowest_mid_bw`` the
    smallest force inside the loss window of any stance.
    """
    if not stances:
        return {"stances": 0}

    def mean(name: str) -> float:
        values = np.array([getattr(s, name) for s in stances], float)
        values = values[np.isfinite(values)]
        return float(values.mean()) if len(values) else float("nan")

    rates = np.array([s.loading_rate_bw_s for s in stances], float)
    largest = max(stances, key=lambda s: s.largest_bw)
    return {
        "stances": len(stances),
        "largest_bw": largest.largest_bw,
        "largest_at_s": largest.start_s,
        "contact_losses": sum(s.lost_contact for s in stances),
        "lost_contact_at_s": [s.start_s for s in stances if s.lost_contact],
        "lowest_mid_bw": min(s.lowest_mid_bw for s in stances),
        "loading_rate_bw_s": mean("loading_rate_bw_s"),
        "loading_rate_max_bw_s": float(np.nanmax(rates)) if np.isfinite(rates).any()
        else float("nan"),
        "loading_rate_stances": int(np.isfinite(rates).sum()),
        "peak_rate_bw_s": max(s.peak_rate_bw_s for s in stances),
        "braking_impulse_bw_s": mean("braking_impulse_bw_s"),
        "propulsive_impulse_bw_s": mean("propulsive_impulse_bw_s"),
        "fore_aft_first_half_bw": mean("fore_aft_first_half_bw"),
        "fore_aft_second_half_bw": mean("fore_aft_second_half_bw"),
    }
