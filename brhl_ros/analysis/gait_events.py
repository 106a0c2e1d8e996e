"""Heel strikes and toe-offs of a foot from a recorded vertical force; the weight the legs carry.

The same hysteresis detector as on line (:class:`~brhl_ros.models.contact.ContactDetector`):
heel strike where the force rises to ``strike_fraction W``, toe-off where it falls to
``off_fraction W`` (defaults 0.10 and 0.05), each time interpolated between the bracketing samples.
``W`` is the weight the legs carry (N), :func:`weight_carried_n`.

Off line, :func:`debounce_contacts` then applies a minimum contact and flight time, as a
force-plate gait analysis does, so that a brief touch does not split or make a stance:

- contacts separated by a flight shorter than ``min_flight_s`` form one group (a short unloading
  inside a stance is bridged; a bounce just before landing joins the stance it precedes);
- a group's stance runs from its first touch to the lift-off that ends its last contact lasting at
  least ``min_contact_s``; the shorter contacts after it are **re-contacts** (a toe touching again
  just after toe-off), and a group without such a contact is a touch in swing: neither makes an
  event, both are kept in :attr:`DebouncedContacts.recontacts_s`.

Contacts cut by the record's start or end are never dropped (their length is unknown).
:func:`contact_flag_events` turns a sampled 1/0 contact flag (the plant's ground truth) into the
same kind of events.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..errors import ParameterError
from ..models.contact import HEEL_STRIKE, TOE_OFF, ContactDetector, ContactParams

#: Shortest contact that counts as a stance, and shortest flight that ends one (s): 50 ms, a
#: tenth of a normal stance (0.6-0.7 s) and twice the bionic foot's 25 ms toe re-contact.
MIN_CONTACT_S = 0.05
MIN_FLIGHT_S = 0.05


@dataclass(frozen=True)
class ContactEvents:
    """Event times of one foot (s, increasing)."""

    heel_strikes_s: tuple[float, ...]
    toe_offs_s: tuple[float, ...]

    def stances_within(self, start_s: float, end_s: float) -> list[tuple[float, float]]:
        """Return each complete stance ``(heel strike, the next toe-off)`` inside the record.

        A heel strike before ``start_s``, or whose next toe-off comes after ``end_s`` (or never),
        gives none: the record holds only part of that stance.
        """
        out = []
        for hs in self.heel_strikes_s:
            offs = [s for s in self.toe_offs_s if s > hs]
            if offs and offs[0] <= end_s and hs >= start_s:
                out.append((hs, offs[0]))
        return out


def detect_contacts(
    t_s: ArrayLike, force_n: ArrayLike, params: ContactParams | None = None
) -> ContactEvents:
    """Return the heel strikes and toe-offs in a record of one foot's vertical force (N).

    The foot starts in contact when the first sample is at or above the heel-strike level; that
    first state is not an event.

    Raises
    ------
    ParameterError
        If the arrays differ in length, hold a non-finite value or time decreases.
    """
    t = np.asarray(t_s, float)
    f = np.asarray(force_n, float)
    if t.shape != f.shape or t.ndim != 1:
        raise ParameterError(f"t_s ({t.shape}) and force_n ({f.shape}) must be 1-D of one length")
    p = params if params is not None else ContactParams()
    strikes: list[float] = []
    offs: list[float] = []
    if t.size == 0:
        return ContactEvents((), ())
    detector = ContactDetector(p, in_contact=bool(f[0] >= p.strike_n))
    for ti, fi in zip(t.tolist(), f.tolist()):
        event = detector.update(ti, fi)
        if event == HEEL_STRIKE:
            strikes.append(detector.event_t_s)
        elif event == TOE_OFF:
            offs.append(detector.event_t_s)
    return ContactEvents(tuple(strikes), tuple(offs))


def weight_carried_n(
    t_s: ArrayLike, total_vertical_force_n: ArrayLike, heel_strikes_s: Sequence[float]
) -> float:
    """Return the mean of both feet's summed vertical force over whole strides (N).

    ``W = (1 / (t_b - t_a)) integral_{t_a}^{t_b} (F_left + F_right) dt`` between the first and last
    of one foot's heel strikes (trapezoidal rule on the samples inside): on a treadmill with the
    pelvis guided, the part of the robot's weight its legs carry.

    Raises
    ------
    ParameterError
        If fewer than two heel strikes are given or no sample lies between them.
    """
    if len(heel_strikes_s) < 2:
        raise ParameterError(
            f"weight_carried_n needs 2 heel strikes of one foot (got {len(heel_strikes_s)})"
        )
    t = np.asarray(t_s, float)
    f = np.asarray(total_vertical_force_n, float)
    a, b = float(heel_strikes_s[0]), float(heel_strikes_s[-1])
    inside = (t >= a) & (t <= b)
    if inside.sum() < 2:
        raise ParameterError(f"no samples between the heel strikes at {a} and {b} s")
    return float(np.trapezoid(f[inside], t[inside]) / (t[inside][-1] - t[inside][0]))


@dataclass(frozen=True)
class DebouncedContacts:
    """Events after the minimum contact and flight times (module docstring).

    Attributes
    ----------
    events
        Heel strikes and toe-offs of the stances kept.
    recontacts_s
        ``(start, end)`` of each contact that made no stance (s): re-contacts and swing touches.
    bridged_s
        ``(start, end)`` of each flight shorter than ``min_flight_s`` that was bridged (s).
    """

    events: ContactEvents
    recontacts_s: tuple[tuple[float, float], ...]
    bridged_s: tuple[tuple[float, float], ...]


def contact_intervals(
    events: ContactEvents, start_s: float, end_s: float
) -> list[tuple[float, float, bool, bool]]:
    """Return the contacts ``(start, end, start_seen, end_seen)`` of a record's events.

    A contact holding at the record's start (its first event is a toe-off) starts at ``start_s``
    with ``start_seen`` False; one holding at the end ends at ``end_s`` with ``end_seen`` False.

    Raises
    ------
    ParameterError
        If heel strikes and toe-offs do not alternate.
    """
    marks = sorted(
        [(t, 1) for t in events.heel_strikes_s] + [(t, -1) for t in events.toe_offs_s]
    )
    out: list[tuple[float, float, bool, bool]] = []
    opened: float | None = None
    opened_seen = True
    for i, (t, kind) in enumerate(marks):
        if kind == 1:
            if opened is not None:
                raise ParameterError(
                    f"two heel strikes without a toe-off between ({opened}, {t} s)"
                )
            opened, opened_seen = t, True
        else:
            if opened is None:
                if i > 0:
                    raise ParameterError(f"two toe-offs without a heel strike between (at {t} s)")
                opened, opened_seen = start_s, False
            out.append((opened, t, opened_seen, True))
            opened = None
    if opened is not None:
        out.append((opened, end_s, opened_seen, False))
    return out


def debounce_contacts(
    events: ContactEvents,
    start_s: float,
    end_s: float,
    min_contact_s: float = MIN_CONTACT_S,
    min_flight_s: float = MIN_FLIGHT_S,
) -> DebouncedContacts:
    """Return the stances of a record's events with minimum contact and flight times.

    Parameters
    ----------
    events
        Raw events (:func:`detect_contacts`).
    start_s, end_s
        The record's first and last sample time (s).
    min_contact_s
        A contact shorter than this makes no stance (s, >= 0; 0 keeps every contact).
    min_flight_s
        A flight shorter than this is bridged (s, >= 0; 0 bridges none).

    Raises
    ------
    ParameterError
        If a minimum is negative or not finite, or the events do not alternate.
    """
    for name, value in (("min_contact_s", min_contact_s), ("min_flight_s", min_flight_s)):
        if not (np.isfinite(value) and value >= 0.0):
            raise ParameterError(f"{name} ({value}) must be finite and >= 0 s")
    contacts = contact_intervals(events, start_s, end_s)
    groups: list[list[tuple[float, float, bool, bool]]] = []
    bridged: list[tuple[float, float]] = []
    for c in contacts:
        if groups and c[0] - groups[-1][-1][1] < min_flight_s:
            bridged.append((groups[-1][-1][1], c[0]))
            groups[-1].append(c)
        else:
            groups.append([c])
    strikes: list[float] = []
    offs: list[float] = []
    recontacts: list[tuple[float, float]] = []
    for group in groups:
        long = [
            i for i, (a, b, seen_a, seen_b) in enumerate(group)
            if b - a >= min_contact_s or not (seen_a and seen_b)
        ]
        if not long:
            recontacts.extend((a, b) for a, b, _, _ in group)
            continue
        last = long[-1]
        if group[0][2]:
            strikes.append(group[0][0])
        if group[last][3]:
            offs.append(group[last][1])
        recontacts.extend((a, b) for a, b, _, _ in group[last + 1:])
    return DebouncedContacts(ContactEvents(tuple(strikes), tuple(offs)), tuple(recontacts),
                             tuple(bridged))


def contact_flag_events(t_s: ArrayLike, flag: ArrayLike) -> ContactEvents:
    """Return the events of a sampled contact flag (1 in contact, 0 not; > 0.5 counts as 1).

    Each change is placed midway between the two samples that bracket it (half a sample of
    uncertainty either way); the first sample sets the initial state and is not an event.

    Raises
    ------
    ParameterError
        If the arrays differ in length or are not 1-D.
    """
    t = np.asarray(t_s, float)
    on = np.asarray(flag, float) > 0.5
    if t.shape != on.shape or t.ndim != 1:
        raise ParameterError(f"t_s ({t.shape}) and flag ({on.shape}) must be 1-D of one length")
    change = np.flatnonzero(on[1:] != on[:-1])
    mid = 0.5 * (t[change] + t[change + 1])
    rises = on[change + 1]
    return ContactEvents(tuple(mid[rises].tolist()), tuple(mid[~rises].tolist()))
