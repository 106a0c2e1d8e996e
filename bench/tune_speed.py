r"""Where a walking tuning trial's time goes: the bare physics, the walking reference, the rest.

One ``brhl tune`` trial (:func:`brhl_ros.tune.trial.run_trial`: the one-process loop over the
nodes' cores, the analysis of ``brhl report`` after every stride for the pruner) of ``--cycles``
gait cycles (default 20) of ``--scheme`` (default echo) at the defaults, timed in one run by
wrapping, for this process only:

- the bare physics: :meth:`BipedSim.step <brhl_ros.sim.biped_sim.BipedSim.step>`, every 1 ms
  ``stepSimulation`` with the actuators (the PAMs, the hips, the knee actuator, the ankle servo,
  the guides, the soles) applied at each step;
- the walking reference: building it (``WalkingReference.__init__``, once for the loop's
  schedule and once for the plant) and sampling it (``sample``, ``artificial``, ``bionic_hip``,
  ``bionic_knee``, ``phase``: the schedule's samples and the ankle servo's target each period);
- the analysis of the strides so far, for the pruner (:func:`brhl_ros.tune.trial.trial_metrics`);
- everything else (the PIDs, the muscles' pressures, the prosthesis controller, the recording of
  the trace, the configuration).

Each is printed in seconds and as a ratio to the bare physics measured in the same run, so the
ratios hold on a loaded machine too. The issue's floor: the whole trial <= 2 x the bare physics.
``--trials N`` runs N trials one after another in the process, as a worker does: a worker builds
the walking reference for its first trial only (``walking_reference``'s per-process cache), so
the table of each trial after the first is what the rest of a study costs.

    .venv/bin/python bench/tune_speed.py
    .venv/bin/python bench/tune_speed.py --scheme impedance --cycles 20 --trials 3
"""

from __future__ import annotations

import argparse
import functools
import sys
import time


class Clock:
    """Wall time per category; a call inside a timed call of any category counts once."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self.depth = 0

    def wrap(self, category: str, fn):
        """Return ``fn`` timed under ``category`` (outermost calls only)."""

        @functools.wraps(fn)
        def timed(*args, **kwargs):
            if self.depth:
                return fn(*args, **kwargs)
            self.depth += 1
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds[category] = self.seconds.get(category, 0.0) + (
                    time.perf_counter() - t0
                )
                self.calls[category] = self.calls.get(category, 0) + 1
                self.depth -= 1

        return timed


def main() -> int:
    """Run one trial with its parts timed; print the table."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--scheme", default="echo", choices=("echo", "impedance", "damper"))
    parser.add_argument("--cycles", type=int, default=20)
    parser.add_argument("--trials", type=int, default=1, help="trials in a row, as a worker")
    args = parser.parse_args()

    from brhl_ros.sim import biped_sim, walking_reference
    from brhl_ros.tune import trial as trial_mod
    from brhl_ros.tune.metrics import DEFAULT_OBJECTIVE, limits_for
    from brhl_ros.tune.space import default_space

    clock = Clock()
    biped_sim.BipedSim.step = clock.wrap("physics", biped_sim.BipedSim.step)
    ref = walking_reference.WalkingReference
    ref.__init__ = clock.wrap("reference build", ref.__init__)
    for name in ("sample", "artificial", "bionic_hip", "bionic_knee", "phase"):
        setattr(ref, name, clock.wrap("reference sampling", getattr(ref, name)))
    trial_mod.trial_metrics = clock.wrap("analysis per stride", trial_mod.trial_metrics)

    space = default_space(args.scheme)
    setup = trial_mod.TuneSetup(
        args.scheme, args.cycles, space, (DEFAULT_OBJECTIVE[args.scheme],),
        limits_for(args.scheme, []),
    )
    defaults = space.defaults()
    assert defaults is not None
    for k in range(args.trials):
        clock.seconds.clear()
        clock.calls.clear()
        t0 = time.perf_counter()
        result = trial_mod.run_trial(setup, defaults, lambda stride, value, metrics: None)
        total = time.perf_counter() - t0
        physics = clock.seconds["physics"]
        parts = dict(clock.seconds)
        parts["rest"] = total - sum(clock.seconds.values())
        objective = DEFAULT_OBJECTIVE[args.scheme]
        print(f"trial {k + 1} of the process: {args.scheme}, {result.strides} strides, "
              f"{clock.calls['physics']} control periods "
              f"({objective} {result.metrics[objective]:.3f})")
        print("| part | s | / bare physics | calls |")
        print("|---|---|---|---|")
        for name in ("physics", "reference build", "reference sampling", "analysis per stride",
                     "rest"):
            s = parts.get(name, 0.0)
            print(f"| {name} | {s:.2f} | {s / physics:.2f} | {clock.calls.get(name, '-')} |")
        print(f"| whole trial | {total:.2f} | {total / physics:.2f} | |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
