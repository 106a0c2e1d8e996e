"""``brhl faults --ibl S``: a suite of faults on one prosthesis scheme, and its robustness table.

Every fault of the suite (:data:`brhl_ros.loop.faults.SUITE`: each kind on each target at its
default severity, at a stance and at a swing moment of one bionic heel strike) is run in the
one-process loop (which reproduces the node graph's runs) with the configuration ``brhl run``
would use, and so is the same run without a fault. Each fault's effect against the fault-free run
(:mod:`brhl_ros.analysis.fault_response`) is a row of the table: the largest deviation of both
knees, the strides until the follow error is back within 2 deg of the fault-free run's and until
the bionic knee itself is, the knee watchdog's trips and whether the rig collapsed (when and
why). The table is printed and
written with the figure (the bionic knee of each faulty run over the fault-free one) to OUT.
``--fault SPEC`` (repeatable) runs those faults instead of the suite.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from .. import topics as T
from ..errors import ConfigError
from ..params.ibl_controller import SCHEMES as IBL_SCHEMES

#: The outputs' names in OUT.
JSON_NAME, CSV_NAME, PLOT_NAME = "faults.json", "faults.csv", "faults.png"
SCHEMES = IBL_SCHEMES


def _run(job: tuple[dict, int, str]) -> dict[str, Any]:
    """Run one configuration in the one-process loop; return what the table needs."""
    from ..loop.biped_replica import run_biped_loop

    config, cycles, scheme = job
    tr = run_biped_loop(config, cycles, scheme)
    return {
        "t_s": tr.stamp_ns * 1e-9,
        "bionic_knee": tr.joint(T.BIONIC_KNEE),
        "artificial_knee": tr.joint(T.ARTIFICIAL_KNEE),
        "collapse": tr.collapse,
        "watchdog_trips": tr.watchdog_trips,
        "invalid_commands": tr.invalid_commands,
        "lost_commands": tr.lost_commands,
        "cycle_s": tr.cycle_s,
        "fore_aft_n": tr.fore_aft_n,
        "weight_n": tr.weight_n,
        "valve_alarms": [[v, a * 1e-9, None if b is None else b * 1e-9]
                         for v, a, b in tr.valve_alarms],
    }


def _config(args: argparse.Namespace, specs: list[str]) -> dict:
    from ..rigs import Rig
    from .run_config import RunOptions, build_config

    options = RunOptions(config=args.config, cycles=args.cycles, rig=Rig.BIPED.value, ibl=args.ibl,
                         faults=specs)
    config, _ = build_config(options)
    return config


def _table(rows: list[dict]) -> list[list[str]]:
    head = ["fault", "at", "window (s)", "bionic knee dev (deg)", "artificial knee dev (deg)",
            "follow back (stride)", "knee back (stride)", "watchdog trips", "outcome"]
    out = [head]
    for r in rows:
        resp = r["response"]
        a, b = resp["window_s"]
        outcome = ("walked" if not resp["collapsed"]
                   else f"collapsed at {resp['collapse_s']:.3f} s: {resp['collapse']}")
        for valve, start, _ in r.get("valve_alarms", []):
            outcome += f"; {valve} valve alarm at {start:.3f} s"
        if "guide_force_bw" in resp:
            before, during = resp["guide_force_bw"]
            outcome += f"; guide force {before:+.3f} -> {during:+.3f} W"
        back, rejoin = resp["strides_to_recover"], resp["strides_to_rejoin"]
        out.append([r["spec"].split("@")[0], r["moment"], f"{a:.3f}-{b:.3f}",
                    f"{resp['bionic_knee_deviation_deg']:.2f}",
                    f"{resp['artificial_knee_deviation_deg']:.2f}",
                    "not in the run" if back is None else str(back),
                    "not in the run" if rejoin is None else str(rejoin),
                    str(r["watchdog_trips"]), outcome])
    return out


def _cmd_faults(args: argparse.Namespace) -> int:
    from ..analysis.fault_response import fault_row
    from ..loop.faults import check_faults, suite_specs

    if args.workers < 1:
        raise ConfigError(f"--workers ({args.workers}) must be >= 1")
    pairs = ([("given", s) for s in args.fault] if args.fault
             else suite_specs(args.heel_strike, args.kind or ()))
    out_dir = args.out or Path("runs") / _dt.datetime.now().strftime("faults-%Y%m%d-%H%M%S")
    if out_dir.exists() and any(out_dir.iterdir()):
        raise ConfigError(f"--out ({out_dir}) must be a new or empty directory")
    free_config = _config(args, [])
    configs = [_config(args, [spec]) for _, spec in pairs]  # every spec checked before a run
    faults = [check_faults(c["plant"]["faults"], math.inf)[0] for c in configs]
    jobs = [(free_config, args.cycles, args.ibl)] + [(c, args.cycles, args.ibl) for c in configs]
    print(f"brhl faults: {args.ibl}, {len(pairs)} faults + the fault-free run, {args.cycles} "
          f"cycles each, {args.workers} worker(s)", flush=True)
    context = multiprocessing.get_context("fork")
    with ProcessPoolExecutor(max_workers=args.workers, mp_context=context) as pool:
        free, *runs = pool.map(_run, jobs)
    if free["collapse"] is not None:
        raise ConfigError(f"the fault-free run collapsed ({free['collapse']}): no reference "
                          "for the faults")
    rows = []
    for (moment, spec), fault, run, config in zip(pairs, faults, runs, configs):
        response = fault_row(
            fault, free["t_s"], (run["bionic_knee"], run["artificial_knee"]),
            (free["bionic_knee"], free["artificial_knee"]), free["cycle_s"], run["collapse"],
            (run["t_s"], run["fore_aft_n"], run["weight_n"]),
        )
        rows.append({"spec": config["plant"]["faults"][0], "given": spec, "moment": moment,
                     "response": response,
                     **{k: run[k] for k in ("watchdog_trips", "invalid_commands",
                                            "lost_commands", "valve_alarms")}})
    table = _table(rows)
    from ..analysis.compare import to_csv, to_markdown

    print(to_markdown(table))
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / JSON_NAME).write_text(json.dumps(
        {"scheme": args.ibl, "cycles": args.cycles, "heel_strike": args.heel_strike,
         "faults": rows}, indent=1))
    (out_dir / CSV_NAME).write_text(to_csv(table))
    from ..analysis.fault_plots import plot_fault_overlays

    plot_fault_overlays(out_dir / PLOT_NAME, free, runs,
                        [f"{r['spec'].split('@')[0]} ({r['moment']})" for r in rows],
                        [(f.start_s, f.end_s) for f in faults])
    print(f"table: {out_dir / CSV_NAME}\nsummary: {out_dir / JSON_NAME}\n"
          f"figure: {out_dir / PLOT_NAME}")
    return 0


def register(sub) -> None:
    """Add ``brhl faults``."""
    p = sub.add_parser(
        "faults",
        help="a suite of faults on one prosthesis scheme: the robustness table and a figure",
        description="Run every fault of the suite (each kind on each target at its default "
        "severity, at a stance and a swing moment of one bionic heel strike), and the same run "
        "without a fault, in the one-process loop; print each fault's effect: knee deviations, "
        "strides to recover, watchdog trips, collapse.",
    )
    p.add_argument("--ibl", choices=SCHEMES, required=True, help="the prosthesis scheme")
    p.add_argument("--config", type=Path, help="parameter file laid over the default experiment")
    p.add_argument("--cycles", type=int, default=8, help="gait cycles of each run (default 8)")
    p.add_argument("--heel-strike", type=int, default=3,
                   help="the bionic heel strike the suite's faults start from (default 3)")
    p.add_argument("--kind", action="append", metavar="KIND",
                   help="only the suite's faults of this kind (repeatable)")
    p.add_argument("--fault", action="append", metavar="SPEC",
                   help="run these faults instead of the suite (repeatable; brhl run's form)")
    p.add_argument("--workers", type=int, default=max(1, (multiprocessing.cpu_count() or 1)),
                   help="processes running the suite (default: one per core)")
    p.add_argument("--out", type=Path, help="output directory (default runs/faults-<time>)")
    p.set_defaults(func=_cmd_faults)
