#!/usr/bin/env python3
"""Compares rules for choosing among a start search's verified candidates, offline, from the
candidates.csv files that `pidloc eval --refine-with TRACKER --search-radius ... --candidates N
--plot DIR` writes (one per part of a split).

Each frame's candidates are the search's most agreed places, each more than --distinct-m from
those before it, in order of votes; the second stage (the tracker) ran from each and left its
estimate and covariance. A rule sees only those (never the truth) and names one candidate; its
figures are the tracker's errors from the candidates it names. Printed per rule and per number of
candidates kept (the first n of each frame): mean and median error, the fraction of frames 10 m or
more off, and within 1 m; the votes alone (the first candidate, the search without verification)
and the oracle of the candidates (which needs the truth) for scale.

Usage: tools/verify_candidates.py CSV [CSV ...]
  pidloc eval --model models/pidloc_cpu_pid.pt --refine-with models/pidloc_cpu_track_yaw.pt \
    --search-radius 15 --search-radius 25 --ring-starts 12 --agree-m 0.35 --candidates 4 \
    --data DIR --split calib --threads 1 --json c.json --plot c
  tools/verify_candidates.py c/candidates.csv
"""
import csv
import math
import statistics
import sys

from start_search_layouts import summary  # tools/, the script's own folder, is on sys.path


def read_frames(paths):
    """(file, frame) -> candidates in order: dicts of votes, estimate, refined, cov, error."""
    frames = {}
    for file_index, path in enumerate(paths):
        with open(path) as f:
            for row in csv.DictReader(f):
                cov = [float(row[k]) for k in ("cov_xx", "cov_xy", "cov_yy", "cov_xyaw",
                                                "cov_yyaw", "cov_yawyaw")]
                frames.setdefault((file_index, int(row["frame"])), []).append({
                    "votes": int(row["agreeing"]),
                    "estimate": (float(row["estimate_dx_m"]), float(row["estimate_dy_m"])),
                    "refined": (float(row["refined_dx_m"]), float(row["refined_dy_m"])),
                    "cov": cov,
                    "error": float(row["refined_error_m"]),
                })
    return frames


def position_logdet(c):
    xx, xy, yy = c["cov"][0], c["cov"][1], c["cov"][2]
    return math.log(max(xx * yy - xy * xy, 1e-12))


def moved(c):
    return math.dist(c["estimate"], c["refined"])


def moved_mahalanobis(c):
    xx, xy, yy = c["cov"][0], c["cov"][1], c["cov"][2]
    dx, dy = c["refined"][0] - c["estimate"][0], c["refined"][1] - c["estimate"][1]
    det = max(xx * yy - xy * xy, 1e-12)
    return (yy * dx * dx - 2 * xy * dx * dy + xx * dy * dy) / det


# A rule maps a frame's candidates to a score each; the lowest wins, ties to the earlier.
RULES = {"votes alone": lambda c: -c["votes"],
         "smallest covariance (position log det)": position_logdet,
         "smallest yaw variance": lambda c: c["cov"][5],
         "least moved by the tracker": moved,
         "least moved, Mahalanobis": moved_mahalanobis}
for weight in (0.25, 0.5, 1.0, 2.0, 4.0):
    RULES[f"votes - {weight} x log det"] = (
        lambda w: lambda c: -c["votes"] + w * position_logdet(c))(weight)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    frames = read_frames(sys.argv[1:])
    most = max(len(c) for c in frames.values())
    print(f"{len(frames)} frames, up to {most} candidates each")
    for n in range(2, most + 1):
        kept = [c[:n] for c in frames.values()]
        print(f"\n{n} candidates; oracle: {summary([min(x['error'] for x in c) for c in kept])}")
        rows = []
        for name, score in RULES.items():
            errors = [min(c, key=score)["error"] for c in kept]  # min keeps the earliest on ties
            rows.append((statistics.mean(errors), f"  {name:42s} {summary(errors)}"))
        for _, line in sorted(rows):
            print(line)


if __name__ == "__main__":
    main()
