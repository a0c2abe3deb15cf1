#!/usr/bin/env python3
"""Compares two `pidloc run` folders: the largest difference between their trajectories (fused,
online, odometry; KITTI rows, translation in metres and rotation entries) and whether their fix,
search and gravity CSVs are identical. A refactoring of the loop should reproduce a run to the
run-to-run noise (two runs of the same binary on the same drive differ by up to 1e-7 m, from
threaded reductions).

Usage: bench/compare_runs.py RUN_A RUN_B [--tolerance-m 1e-6]   (exit 1 when beyond it)
"""
import argparse
import pathlib
import sys


def rows(path):
    return [[float(v) for v in line.split()] for line in path.read_text().splitlines() if line]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", type=pathlib.Path)
    parser.add_argument("b", type=pathlib.Path)
    parser.add_argument("--tolerance-m", type=float, default=1e-6)
    args = parser.parse_args()
    worst = 0.0
    for name in ("fused", "online", "odometry"):
        a, b = rows(args.a / f"{name}.txt"), rows(args.b / f"{name}.txt")
        if len(a) != len(b):
            print(f"{name}: {len(a)} poses against {len(b)}")
            return 1
        translation = max((abs(x[i] - y[i]) for x, y in zip(a, b) for i in (3, 7, 11)), default=0.0)
        rotation = max((abs(x[i] - y[i]) for x, y in zip(a, b) for i in (0, 1, 2, 4, 5, 6, 8, 9, 10)),
                       default=0.0)
        worst = max(worst, translation)
        print(f"{name:9s} {len(a)} poses, max |dt| {translation:.1e} m, max |dR| {rotation:.1e}")
    for name in ("fixes.csv", "searches.csv", "gravity.csv"):
        same = (args.a / name).read_bytes() == (args.b / name).read_bytes()
        print(f"{name:13s} {'identical' if same else 'DIFFERENT'}")
        worst = worst if same else float("inf")
    print(f"largest translation difference {worst:.1e} m (tolerance {args.tolerance_m:.0e})")
    return 0 if worst <= args.tolerance_m else 1


if __name__ == "__main__":
    sys.exit(main())
