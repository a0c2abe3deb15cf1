#!/usr/bin/env python3
"""Compares start-search layouts offline, from the start_search.csv files that
`pidloc eval --search-radius ... --ring-starts K --plot DIR` writes for one split.

Every start tried is placed by its offset from the split's own start (its radius, and its
bearing index on a ring of K), so the files of several runs over the same split (each with the
split's start and some circles) combine into one pool. Each layout (a subset of the circles, every
K/n-th start of each, an agreement distance) is then scored as `pidloc eval` would choose: the
estimate that the most others end within the agreement distance of, ties to the split's start,
then the earlier. Prints one line per layout, best mean first, with the split's start alone and the
oracle (the best estimate of the pool, which needs the truth) for scale.

Usage: tools/start_search_layouts.py K CSV [CSV ...]
  pidloc eval --model models/pidloc_cpu_pid.pt --search-radius 10 --search-radius 15 \
    --ring-starts 12 --data DIR --split calib --threads 1 --json a.json --plot a
  pidloc eval ... --search-radius 20 --search-radius 25 --ring-starts 12 ... --plot b
  tools/start_search_layouts.py 12 a/start_search.csv b/start_search.csv
"""
import csv
import itertools
import math
import statistics
import sys

OWN = (0, 0)  # the split's own start: radius 0, index 0
AGREEMENTS = (0.15, 0.25, 0.35, 0.5, 0.75, 1.0)


def read_pool(paths, ring):
    """frame -> {(radius_m, bearing_index): (estimate_dx, estimate_dy, error_m, order)}, order
    being where pidloc eval tried it (file, then start): ties go to the earlier, as there."""
    own_start, tried = {}, {}
    for file_index, path in enumerate(paths):
        with open(path) as f:
            for row in csv.DictReader(f):
                frame = int(row["frame"])
                start = (float(row["start_dx_m"]), float(row["start_dy_m"]))
                estimate = (float(row["estimate_dx_m"]), float(row["estimate_dy_m"]),
                            float(row["estimate_error_m"]), (file_index, int(row["start"])))
                if int(row["start"]) == 0:
                    own_start.setdefault(frame, (start, estimate))  # the same in every file
                else:
                    tried.setdefault(frame, []).append((start, estimate))
    step = 2.0 * math.pi / ring
    pool = {}
    for frame, (origin, estimate) in own_start.items():
        entries = {OWN: estimate}
        by_radius = {}
        for start, est in tried.get(frame, []):
            dx, dy = start[0] - origin[0], start[1] - origin[1]
            by_radius.setdefault(round(math.hypot(dx, dy)), []).append((math.atan2(dy, dx), est))
        for radius, ring_entries in by_radius.items():
            # A ring's bearings are heading + j * step; the heading modulo step is their circular
            # mean at K times the angle. The index is counted from there (rotation is immaterial).
            c = sum(math.cos(ring * a) for a, _ in ring_entries)
            s = sum(math.sin(ring * a) for a, _ in ring_entries)
            base = math.atan2(s, c) / ring
            for a, est in ring_entries:
                entries[(radius, round(((a - base) % (2.0 * math.pi)) / step) % ring)] = est
        pool[frame] = entries
    return pool


def most_agreed(entries, keys, agree_m):
    best, votes = None, 0
    for a in sorted((k for k in keys if k in entries), key=lambda k: entries[k][3]):
        v = sum(1 for b in keys if b in entries and math.dist(entries[a][:2], entries[b][:2]) <= agree_m)
        if v > votes:
            best, votes = a, v
    return best


def summary(errors):
    n = len(errors)
    return (f"mean {statistics.mean(errors):6.2f} median {statistics.median(errors):5.2f} "
            f">=10m {sum(e >= 10 for e in errors) / n:.3f} <=1m {sum(e <= 1 for e in errors) / n:.3f}")


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    ring = int(sys.argv[1])
    pool = read_pool(sys.argv[2:], ring)
    radii = sorted({k[0] for entries in pool.values() for k in entries if k != OWN})
    print(f"{len(pool)} frames; circles {radii} m, {ring} starts each")
    print("the split's start alone:", summary([e[OWN][2] for e in pool.values()]))
    print("oracle of the pool:     ", summary([min(v[2] for v in e.values()) for e in pool.values()]))
    rows = []
    densities = sorted({ring // d for d in (1, 2, 3, 4) if ring % d == 0}, reverse=True)
    for n in range(1, len(radii) + 1):
        for circles in itertools.combinations(radii, n):
            for per_circle in densities:
                keys = [OWN] + [(r, j) for r in circles for j in range(0, ring, ring // per_circle)]
                for agree in AGREEMENTS:
                    errors = [e[most_agreed(e, keys, agree)][2] for e in pool.values()]
                    rows.append((statistics.mean(errors),
                                 f"circles {circles} x{per_circle} ({len(keys)} starts) "
                                 f"agree {agree}: {summary(errors)}"))
    for _, line in sorted(rows):
        print(line)


if __name__ == "__main__":
    main()
