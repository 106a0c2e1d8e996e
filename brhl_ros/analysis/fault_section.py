"""The ``faults`` section of a walking run's summary: each fault against the fault-free run.

The run's configuration without its faults is run again in the one-process loop
(:func:`brhl_ros.loop.biped_replica.run_biped_loop`, which reproduces the node graph's runs), and
each fault's effect on the recorded run is measured against it
(:func:`brhl_ros.analysis.fault_response.fault_response`). The largest deviation of the bionic
knee before the first fault, ``pre_fault_deviation_deg``, shows the rerun reproduces the run
(it is 0 to the solver's tolerance when it does).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from .. import topics as T
from ..errors import BrhlError
from ..models.gait import cycle_time_s
from .fault_response import fault_row
from .walking import WalkingRun, diagnostic_windows


def fault_free_config(config: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    """Return the run's configuration with no fault (every node's ``faults`` emptied)."""
    return {node: {**values, **({"faults": []} if "faults" in values else {})}
            for node, values in config.items()}


def faults_section(
    run: WalkingRun, config: Mapping[str, Any] | None
) -> tuple[dict | None, list[str]]:
    """Return the summary's ``faults`` section (None without faults) and its notes."""
    from ..loop.biped_replica import run_biped_loop
    from ..loop.faults import check_faults

    config = dict(config or {})
    plant = config.get("plant") or {}
    specs = list(plant.get("faults") or [])
    if not specs:
        return None, []
    scheme = (config.get("ibl_controller") or {}).get("scheme")
    if scheme is None:
        return None, ["faults: no fault-free rerun (the knee's controller is not the package's, "
                      "so the one-process loop cannot run it)"]
    try:
        cadence = float(plant["cadence_steps_per_min"])
        duration_s = float(plant["duration_s"])
        faults = check_faults(specs, math.inf)
    except (KeyError, TypeError, ValueError, BrhlError) as exc:
        return None, [f"faults: no fault-free rerun (the configuration: {exc})"]
    cycle_s = cycle_time_s(cadence)
    free = run_biped_loop(fault_free_config(config), duration_s / cycle_s, scheme)
    if free.collapse is not None:
        return None, [f"faults: the fault-free rerun collapsed ({free.collapse})"]
    js = run.joint_states
    t = np.asarray(js.stamp_s)
    tf = free.stamp_ns * 1e-9
    qb0 = np.interp(t, tf, free.joint(T.BIONIC_KNEE))
    qa0 = np.interp(t, tf, free.joint(T.ARTIFICIAL_KNEE))
    qb, qa = js.position[T.BIONIC_KNEE], js.position[T.ARTIFICIAL_KNEE]
    first = min(f.start_s for f in faults)
    before = t < first
    pre = float(np.abs(qb - qb0)[before].max()) if before.any() else 0.0
    ended_early = t[-1] < duration_s - 1.5 * float(plant.get("period_s", 0.005))
    collapse = f"the run ended at {t[-1]:.3f} s of {duration_s:g} s" if ended_early else None
    rows = []
    for f in faults:
        if f.start_s > t[-1]:
            continue
        rig = run.rig_state
        guide = None
        if rig is not None and "fore_aft_force_n" in rig.values:
            guide = (rig.stamp_s, rig.values["fore_aft_force_n"],
                     float(np.median(rig.values["weight_n"])))
        row = fault_row(f, t, (qb, qa), (qb0, qa0), cycle_s, collapse, guide)
        rows.append({"spec": f.canonical, **row})
    section = {"fault_free": "one-process loop rerun of the configuration without its faults",
               "pre_fault_deviation_deg": round(math.degrees(pre), 6), "faults": rows}
    period_s = float(plant.get("period_s", 0.005))
    alarms = {name: diagnostic_windows(series, period_s)
              for name, series in run.diagnostics.items() if name.startswith("pam_driver:")}
    section["valve_alarms"] = {k: v for k, v in alarms.items() if v}
    return section, []


def faults_report_lines(summary: Mapping[str, Any]) -> list[str]:
    """Return the ``faults`` section as ``brhl report`` prints it."""
    sec = summary.get("faults")
    if not sec:
        return []
    out = [f"  faults (against the fault-free rerun; before the first fault the knee differs by "
           f"{sec['pre_fault_deviation_deg']:.2g} deg):"]
    for r in sec["faults"]:
        a, b = r["window_s"]
        back, rejoin = r["strides_to_recover"], r.get("strides_to_rejoin")
        out.append(
            f"    {r['spec']}: {a:.3f}-{b:.3f} s; knee deviation bionic "
            f"{r['bionic_knee_deviation_deg']:.2f}, artificial "
            f"{r['artificial_knee_deviation_deg']:.2f} deg; back within 2 deg: follow error "
            + (f"in stride {back}" if back is not None else "in no stride of the run")
            + ", bionic knee " + (f"in stride {rejoin}" if rejoin is not None else "in none")
            + (f"; collapsed: {r['collapse']}" if r["collapsed"] else "")
            + ("; the guide's mean fore-aft force {:+.3f} -> {:+.3f} W".format(
                *r["guide_force_bw"]) if "guide_force_bw" in r else "")
        )
    for name, windows in (sec.get("valve_alarms") or {}).items():
        spans = ", ".join(f"{a:.3f}-{b:.3f} s" for a, b in windows)
        out.append(f"    {name}: {spans}")
    return out
