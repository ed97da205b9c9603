#!/usr/bin/env python3
"""The robustness tables of docs/results.md#robustness-to-model-error.

    scripts/robustness-table.py STUDY BOUNDS

STUDY: the output folder of `gainsched run examples/cstr_paper/robustness.yaml`; BOUNDS: that of
`gainsched run examples/cstr_paper/robustness_bounds.yaml` (the same plants, with the optimal
bound of each). Prints, per controller: the median test reward on the nominal plant, the
robustness statistics over every drawn plant and seed, the median over seeds of the change from
the nominal to the drawn plants (each seed's mean over the same noise sequences), the gap of
every rollout to the bound of the plant it drew, and the worst drawn plant of each seed.
Standard library only.
"""
import collections
import csv
import json
import statistics
import sys


def main(study_dir, bounds_dir):
    study = json.load(open(f"{study_dir}/summary.json"))
    bounds = json.load(open(f"{bounds_dir}/summary.json"))
    sampled = "test_sampled"
    if bounds["drawn_parameters"][sampled] != study["drawn_parameters"][sampled]:
        sys.exit("robustness-table.py: the two runs did not draw the same plants (another "
                 "evaluation seed, reps or scenario?)")
    per_draw = bounds["optimal_bound"][sampled]["reward_per_draw"]
    nominal_bound = bounds["optimal_bound"]["test"]["reward"]
    rewards = collections.defaultdict(list)  # (controller, seed) -> rollout rewards, in rep order
    with open(f"{study_dir}/plots/data/costs__{sampled}.csv") as costs:
        for row in csv.DictReader(costs):
            rewards[(row["controller"], row["seed"])].append(-float(row["cost"]))
    print(f"Optimal bound: {nominal_bound:.4g} on the nominal plant; over the "
          f"{len(per_draw)} drawn plants median {statistics.median(per_draw):.4g}, "
          f"from {min(per_draw):.4g} to {max(per_draw):.4g}")
    print()
    print("| controller | test (nominal plant) | drawn: median | 10th percentile | worst "
          "| change, median over seeds | worst drawn plant, median over seeds "
          "| gap to the plant's bound: median / worst |")
    print("|---|---|---|---|---|---|---|---|")
    for controller in study["controllers"]:
        test_reward = study["test_reward"][controller]
        nominal = test_reward["test"]["per_seed"]
        drawn = test_reward[sampled]["per_seed"]
        change = statistics.median(d - n for n, d in zip(nominal, drawn))
        seeds = [r for (c, _), r in rewards.items() if c == controller]
        if any(len(r) != len(per_draw) for r in seeds):
            sys.exit(f"robustness-table.py: {controller}: a rollout failed; its gaps are not paired")
        gaps = [bound - reward for r in seeds for bound, reward in zip(per_draw, r)]
        worst_per_seed = statistics.median(min(r) for r in seeds)
        spread = study["robustness"][controller][sampled]
        print(f"| {controller} | {statistics.median(nominal):.4g} | {spread['median']:.4g} "
              f"| {spread['p10']:.4g} | {spread['worst']:.4g} | {change:+.3f} "
              f"| {worst_per_seed:.4g} | {statistics.median(gaps):.3f} / {max(gaps):.3f} |")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
