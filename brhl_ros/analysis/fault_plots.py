"""The figure of a fault suite: each faulty run's bionic knee over the fault-free run's."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..units import rad_to_deg
from .plots import pyplot, save_figure


def plot_fault_overlays(
    path: Path,
    free: Mapping[str, Any],
    runs: Sequence[Mapping[str, Any]],
    labels: Sequence[str],
    windows: Sequence[tuple[float, float]],
) -> Path:
    """Draw one panel per fault: the bionic knee, faulty over fault-free, around the fault.

    The bionic knee (deg) from half a cycle before the fault to two cycles after its start, the
    window shaded.

    ``free`` and each of ``runs``: ``t_s``, ``bionic_knee`` (rad), ``cycle_s``; ``labels`` and
    ``windows`` (s) one per run.
    """
    plt = pyplot()
    n = max(1, len(runs))
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.6 * rows), squeeze=False)
    cycle = float(free["cycle_s"])
    t0 = np.asarray(free["t_s"])
    for ax, run, label, (a, b) in zip(axes.flat, runs, labels, windows):
        lo, hi = a - 0.5 * cycle, a + 2.0 * cycle
        w0 = (t0 >= lo) & (t0 <= hi)
        ax.plot(t0[w0], rad_to_deg(np.asarray(free["bionic_knee"])[w0]), color="0.6", lw=1.2,
                label="fault-free")
        t = np.asarray(run["t_s"])
        w = (t >= lo) & (t <= hi)
        ax.plot(t[w], rad_to_deg(np.asarray(run["bionic_knee"])[w]), color="C3", lw=1.0,
                label="faulty")
        ax.axvspan(a, b, color="C1", alpha=0.2, lw=0)
        ax.set_title(label, fontsize=8)
        ax.set_xlabel("time [s]", fontsize=8)
        ax.set_ylabel("bionic knee [deg]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(runs):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return save_figure(fig, path)
