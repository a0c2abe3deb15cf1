#!/usr/bin/env python3
"""Fits the relocalization searches' look-alike model (pipeline/relocalization.h) on calibration data.

    tools/search_error_model.py RUN_DIR [RUN_DIR ...]

Each RUN_DIR is a finished `pidloc run` folder (searches.csv) of a calibration drive that was
lost for a while (a kidnapped start, a map gap): one that the reported results never use.

A search's error across the road is mostly small, but now and then the wide model ends on a
look-alike place metres away (calibration: median 0.8 m, 12 % beyond 4 m), and those come in
runs, one search after another. The fit is a mixture of two zero-mean Gaussians, by
expectation-maximization:
    p(e) = (1 - w) N(e; 0, sigma_c^2) + w N(e; 0, sigma_l^2)
on the across-road errors of the searches that found a pose. It prints the relocalization keys
of configs/run.yaml: lookalike_core_sigma_m (sigma_c), lookalike_sigma_m (sigma_l) and
lookalike_weight (w). The window tests each search against this model before the search enters.

For information it also prints the core searches' integrated correlation time
tau = 1 + 2 sum_k rho(k) over consecutive core searches of a run (the sum stops at the first lag
whose correlation is not positive; a run is split at every look-alike): about how many searches
in a row are worth one independent one.
"""
import argparse
import csv
import math
import os
import sys


def read_errors(run):
    """Across-road errors (m) of every search with a found pose, in the run's order."""
    errors = []
    with open(os.path.join(run, "searches.csv")) as f:
        for row in csv.DictReader(f):
            if row.get("found_across_error_m"):
                errors.append(float(row["found_across_error_m"]))
    return errors


def normal(e, sigma):
    return math.exp(-0.5 * (e / sigma) ** 2) / (sigma * math.sqrt(2.0 * math.pi))


def fit_mixture(errors, iterations=500):
    """sigma_c, sigma_l, w and each error's look-alike responsibility, by EM."""
    rms = math.sqrt(sum(e * e for e in errors) / len(errors))
    core, wide, w = 0.5 * rms, 3.0 * rms, 0.2
    for _ in range(iterations):
        resp = []
        for e in errors:
            a, b = (1 - w) * normal(e, core), w * normal(e, wide)
            resp.append(b / (a + b) if a + b > 0 else 1.0)
        n_wide = sum(resp)
        w = n_wide / len(errors)
        core = math.sqrt(sum((1 - r) * e * e for r, e in zip(resp, errors)) /
                         (len(errors) - n_wide))
        wide = math.sqrt(sum(r * e * e for r, e in zip(resp, errors)) / max(n_wide, 1e-9))
    return core, wide, w, resp


def correlation_time(sequences):
    """tau = 1 + 2 sum_k rho(k), pooled over sequences of errors in order."""
    energy = sum(e * e for seq in sequences for e in seq)
    tau = 1.0
    for lag in range(1, max(len(seq) for seq in sequences)):
        rho = sum(seq[i] * seq[i + lag] for seq in sequences
                  for i in range(len(seq) - lag)) / energy
        if rho <= 0.0:
            break
        tau += 2.0 * rho
    return tau


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", help="pidloc run folders with searches.csv")
    args = parser.parse_args()
    per_run = []
    for run in args.runs:
        try:
            per_run.append(read_errors(run))
        except (OSError, KeyError, ValueError) as e:
            sys.exit(f"search_error_model: {run}: {e}")
        print(f"{run}: {len(per_run[-1])} searches with a found pose")
    errors = [e for run in per_run for e in run]
    if len(errors) < 10:
        sys.exit(f"search_error_model: {len(errors)} searches; at least 10 are needed")
    core, wide, w, resp = fit_mixture(errors)

    sequences, i = [], 0
    for run in per_run:
        current = []
        for e in run:
            if resp[i] > 0.5:  # a look-alike ends the run of core searches
                if current:
                    sequences.append(current)
                current = []
            else:
                current.append(e)
            i += 1
        if current:
            sequences.append(current)

    ordered = sorted(abs(e) for e in errors)
    print(f"across-road errors: n {len(errors)}, median |e| {ordered[len(ordered) // 2]:.2f} m, "
          f"RMS {math.sqrt(sum(e * e for e in errors) / len(errors)):.2f} m, "
          f"beyond 4 m {sum(e > 4 for e in ordered) / len(ordered):.2f}")
    print(f"mixture: core sigma {core:.2f} m, look-alike sigma {wide:.2f} m, weight {w:.3f}")
    print(f"correlation time of consecutive core searches: {correlation_time(sequences):.1f}")
    print("relocalization keys:")
    print(f"  lookalike_core_sigma_m: {core:.2f}")
    print(f"  lookalike_sigma_m: {wide:.2f}")
    print(f"  lookalike_weight: {w:.2f}")


if __name__ == "__main__":
    main()
