r"""brhl tune's two floors on the study itself: two workers against one, pruning against none.

Both run ``brhl tune`` as a user does (studies in a temporary directory, no confirmation run):

- ``workers``: the same study (target, trials, cycles, seed; no pruner, so that both do the same
  work) with ``--workers 1`` and ``--workers 2``; the ratio of the trial phases' wall times
  (``brhl tune`` prints it: from the first worker's start to the last one's end). Floor: >= 1.7.
- ``pruning``: the same study with a pruner (``--pruner``, default median) and without, one
  worker each; the strides
  simulated per trial (floor: at least 30 % fewer with pruning) and the best value each reached
  (floor: within 10 % of each other).

    .venv/bin/python bench/tune_scaling.py workers --ibl echo --trials 12 --cycles 10
    .venv/bin/python bench/tune_scaling.py pruning --rig hanging --trials 60 --prune-warmup 2
    .venv/bin/python bench/tune_scaling.py pruning --rig hanging --trials 60 --pruner percentile
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

BRHL = str(Path(sys.executable).parent / "brhl")
_DONE = re.compile(
    r"trials: (\d+) of (\d+) \((\d+) complete, (\d+) pruned, (\d+) failed\), (\d+) strides "
    r"simulated in all, ([0-9.]+) s with (\d+) worker"
)


def study(args: argparse.Namespace, out: Path, *extra: str) -> dict:
    """Run one study; return its trial counts, strides, trial-phase wall time and best value."""
    rig = ["--rig", "biped", "--ibl", args.ibl] if args.ibl else ["--rig", args.rig]
    argv = [BRHL, "tune", *rig, "--trials", str(args.trials), "--seed", str(args.seed),
            "--out", str(out), "--no-confirm", "--no-progress", *extra]
    if args.cycles:
        argv += ["--cycles", str(args.cycles)]
    if args.prune_warmup:
        argv += ["--prune-warmup", str(args.prune_warmup)]
    done = subprocess.run(argv, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(argv)}: {done.stderr.strip()}")
    match = _DONE.search(done.stdout)
    if match is None:
        raise SystemExit(f"no trial summary in: {done.stdout}")
    finished, _, complete, pruned, failed, strides, wall, _ = match.groups()
    best = re.findall(r"best (\S+)\s+strides", done.stdout)
    return {
        "finished": int(finished), "complete": int(complete), "pruned": int(pruned),
        "failed": int(failed), "strides": int(strides), "wall_s": float(wall),
        "best": float(best[-1]) if best and best[-1] != "-" else None,
    }


def main() -> int:
    """Run the chosen comparison and print it."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("what", choices=("workers", "pruning"))
    parser.add_argument("--rig", default="hanging", choices=("hanging", "biped"))
    parser.add_argument("--ibl", choices=("echo", "impedance", "damper"))
    parser.add_argument("--trials", type=int, default=12)
    parser.add_argument("--cycles", type=int)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--prune-warmup", type=int, help="brhl tune's --prune-warmup (strides)")
    parser.add_argument("--pruner", default="median", choices=("median", "percentile"),
                        help="the pruner compared with none (pruning)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="brhl-tune-bench-") as tmp:
        if args.what == "workers":
            one = study(args, Path(tmp) / "one", "--workers", "1", "--pruner", "none")
            two = study(args, Path(tmp) / "two", "--workers", "2", "--pruner", "none")
            print("| workers | trials | strides | trial phase s | best |")
            print("|---|---|---|---|---|")
            for n, r in ((1, one), (2, two)):
                print(f"| {n} | {r['finished']} | {r['strides']} | {r['wall_s']:.1f} | "
                      f"{r['best']} |")
            print(f"speed-up: {one['wall_s'] / two['wall_s']:.2f} (floor 1.7)")
            return 0
        plain = study(args, Path(tmp) / "plain", "--workers", "1", "--pruner", "none")
        pruned = study(args, Path(tmp) / "pruned", "--workers", "1", "--pruner", args.pruner)
    print("| pruner | trials | pruned | strides | strides per trial | trial phase s | best |")
    print("|---|---|---|---|---|---|---|")
    for name, r in (("none", plain), (args.pruner, pruned)):
        print(f"| {name} | {r['finished']} | {r['pruned']} | {r['strides']} | "
              f"{r['strides'] / r['finished']:.2f} | {r['wall_s']:.1f} | {r['best']} |")
    cut = 1.0 - pruned["strides"] / plain["strides"]
    print(f"strides cut by pruning: {100 * cut:.1f} % (floor 30 %)")
    if plain["best"] and pruned["best"]:
        gap = pruned["best"] / plain["best"] - 1.0
        print(f"best with pruning against without: {100 * gap:+.1f} % (floor within 10 %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
