r"""A fault's effect: the faulty run against the same run without the fault.

Both runs are lockstep runs of one configuration, so they share their stamps and differ only by
the fault. From the fault's start ``t_0`` on:

- the largest deviation of each knee from the fault-free run, ``max |q_f(t) - q_0(t)|`` over
  ``t >= t_0`` (to the end of the shorter run: a collapse ends the faulty one);
- the follow error of each stride ``k = 1, 2, ...`` counted from the fault's start, the RMS of
  ``e(t) = q_B(t) - q_A(t - T/2)`` over ``[t_0 + (k-1) T, t_0 + k T)`` (:mod:`.follow_error`'s
  law, with the gait cycle ``T`` of the reference), in both runs;
- the strides to recover: the first ``k`` whose follow error is back within ``tolerance`` (2 deg
  by default, the faults issue's) of the fault-free run's same stride, None if none in the run;
- the strides to rejoin: the first ``k`` in which the bionic knee itself is back within
  ``tolerance`` (RMS over the stride) of the fault-free run's. The follow error compares the two
  legs of one run, so a rig whose legs are thrown off together can "recover" while walking a
  different gait; this one cannot;
- whether the rig collapsed, when and why (the faulty run's collapse);
- for a change of belt speed, how the rig took it (:func:`guide_force_change`): the rig walks at
  a fixed cadence, so the fore-aft guide carries the pelvis at the new speed, and its mean force
  before and during the change is the adaptation a person's stride length would make.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ParameterError

#: Follow error within which a stride counts as recovered (rad): 2 deg.
RECOVERY_TOLERANCE_RAD = math.radians(2.0)


@dataclass(frozen=True)
class FaultResponse:
    """One fault's effect (angles in rad; see the module docstring)."""

    start_s: float
    end_s: float
    bionic_knee_deviation_rad: float
    artificial_knee_deviation_rad: float
    strides_to_recover: int | None
    stride_follow_rad: tuple[float, ...] = field(default=())
    stride_follow_free_rad: tuple[float, ...] = field(default=())
    strides_to_rejoin: int | None = None
    collapse: str | None = None
    collapse_s: float | None = None

    def as_dict(self) -> dict:
        """Return the response for a summary (degrees where a person reads)."""
        return {
            "window_s": [round(self.start_s, 4), round(self.end_s, 4)],
            "bionic_knee_deviation_deg": round(math.degrees(self.bionic_knee_deviation_rad), 3),
            "artificial_knee_deviation_deg": round(
                math.degrees(self.artificial_knee_deviation_rad), 3),
            "strides_to_recover": self.strides_to_recover,
            "strides_to_rejoin": self.strides_to_rejoin,
            "stride_follow_deg": [round(math.degrees(x), 3) for x in self.stride_follow_rad],
            "stride_follow_free_deg": [
                round(math.degrees(x), 3) for x in self.stride_follow_free_rad],
            "collapsed": self.collapse is not None,
            "collapse": self.collapse,
            "collapse_s": None if self.collapse_s is None else round(self.collapse_s, 4),
        }


def stride_follow_rad(
    t_s: np.ndarray, bionic_rad: np.ndarray, artificial_rad: np.ndarray, start_s: float,
    cycle_s: float,
) -> list[float]:
    """Return the follow error's RMS of each whole stride from ``start_s`` (rad).

    ``e(t) = q_B(t) - q_A(t - T/2)`` (:mod:`.follow_error`'s law), left out where the run does
    not reach half a stride back.
    """
    shift = 0.5 * cycle_s
    e = bionic_rad - np.interp(t_s - shift, t_s, artificial_rad)
    e = np.where(t_s - shift >= t_s[0], e, np.nan)
    return stride_rms_rad(t_s, e, start_s, cycle_s)


def stride_rms_rad(t_s: np.ndarray, x: np.ndarray, start_s: float, cycle_s: float) -> list[float]:
    """Return the RMS of ``x`` over each whole stride ``[start + (k-1) T, start + k T)``.

    Samples that are NaN are left out; a stride without any sample is NaN.
    """
    out = []
    k = 0
    while start_s + (k + 1) * cycle_s <= t_s[-1] + 1e-9:
        w = (t_s >= start_s + k * cycle_s) & (t_s < start_s + (k + 1) * cycle_s) & ~np.isnan(x)
        out.append(float(math.sqrt(np.mean(x[w] ** 2))) if w.any() else math.nan)
        k += 1
    return out


def guide_force_change(
    t_s: ArrayLike, fore_aft_n: ArrayLike, weight_n: float, start_s: float, end_s: float,
    cycle_s: float,
) -> tuple[float, float]:
    """Return the fore-aft guide's mean force (in weights) before and during a fault.

    Before: the three strides before ``start_s``; during: from one stride after ``start_s``
    (the transient left out) to ``end_s`` or the run's end. NaN where the run holds no sample.
    """
    t = np.asarray(t_s, float)
    f = np.asarray(fore_aft_n, float) / float(weight_n)
    before = (t >= start_s - 3.0 * cycle_s) & (t < start_s)
    during = (t >= start_s + cycle_s) & (t < end_s)
    return (float(f[before].mean()) if before.any() else math.nan,
            float(f[during].mean()) if during.any() else math.nan)


def fault_response(
    t_s: ArrayLike,
    faulty: tuple[ArrayLike, ArrayLike],
    free: tuple[ArrayLike, ArrayLike],
    start_s: float,
    end_s: float,
    cycle_s: float,
    collapse: str | None = None,
    tolerance_rad: float = RECOVERY_TOLERANCE_RAD,
) -> FaultResponse:
    """Return the fault's effect (module docstring).

    Parameters
    ----------
    t_s
        The fault-free run's stamps (s); the faulty run has the same ones, perhaps fewer.
    faulty, free
        ``(bionic knee, artificial knee)`` of each run (rad), the faulty one as long as it ran.
    start_s, end_s
        The fault's window (s).
    cycle_s
        The gait cycle (s).
    collapse
        The faulty run's collapse (its message), None if it walked to the end.

    Raises
    ------
    ParameterError
        If the runs' series differ in length from their stamps, or the fault starts after the
        faulty run ended.
    """
    t = np.asarray(t_s, float)
    qb, qa = (np.asarray(x, float) for x in faulty)
    qb0, qa0 = (np.asarray(x, float) for x in free)
    n = qb.size
    if qa.size != n or qb0.size != t.size or qa0.size != t.size or n > t.size or n == 0:
        raise ParameterError(
            f"the runs' series ({n}, {qa.size} faulty; {qb0.size}, {qa0.size} free) must match "
            f"the {t.size} stamps, the faulty run no longer"
        )
    tf = t[:n]
    after = tf >= start_s
    if not after.any():
        raise ParameterError(f"the fault's start ({start_s:g} s) is after the faulty run's end "
                             f"({tf[-1]:g} s)")
    dev_b = float(np.abs(qb - qb0[:n])[after].max())
    dev_a = float(np.abs(qa - qa0[:n])[after].max())
    fe = stride_follow_rad(tf, qb, qa, start_s, cycle_s)
    fe0 = stride_follow_rad(t, qb0, qa0, start_s, cycle_s)[:len(fe)]
    back = next((k + 1 for k, (x, x0) in enumerate(zip(fe, fe0))
                 if abs(x - x0) <= tolerance_rad), None)
    rejoin = next((k + 1 for k, d in enumerate(stride_rms_rad(tf, qb - qb0[:n], start_s, cycle_s))
                   if d <= tolerance_rad), None)
    return FaultResponse(
        start_s, end_s, dev_b, dev_a, back, tuple(fe), tuple(fe0), rejoin, collapse,
        None if collapse is None else float(tf[-1]),
    )


def fault_row(
    fault,
    t_s: ArrayLike,
    faulty: tuple[ArrayLike, ArrayLike],
    free: tuple[ArrayLike, ArrayLike],
    cycle_s: float,
    collapse: str | None = None,
    guide: tuple[ArrayLike, ArrayLike, float] | None = None,
) -> dict:
    """Return one fault's row of a report or a suite: its response, a belt change's guide force.

    ``fault`` a :class:`~brhl_ros.loop.faults.Fault`; ``t_s``, ``faulty``, ``free``, ``cycle_s``
    and ``collapse`` as :func:`fault_response`'s; ``guide`` the faulty run's fore-aft guide
    force, ``(t_s, force_n, weight_n)``, read for a belt step or ramp only
    (:func:`guide_force_change`, ``guide_force_bw``).
    """
    row = fault_response(t_s, faulty, free, fault.start_s, fault.end_s, cycle_s,
                         collapse).as_dict()
    if guide is not None and fault.kind in ("belt_step", "belt_ramp"):
        t_g, force_n, weight_n = guide
        row["guide_force_bw"] = [round(x, 4) for x in guide_force_change(
            t_g, force_n, weight_n, fault.start_s, fault.end_s, cycle_s)]
    return row
