# The optimal bound of each plant robustness.yaml draws (docs/results.md#robustness-to-model-error):
# the same test scenarios, evaluation seed and rollouts, so rollout r draws the same plant as
# there, with the controllers that need no training and `optimal_bound: true` (one Ipopt solve
# per drawn plant, 20 of them: 78 s on 2 threads). robustness.yaml leaves the bound off
# so that its study is not slowed by it; scripts/robustness-table.py puts the two together.
#
#   gainsched run examples/cstr_paper/robustness_bounds.yaml --threads 2
include: robustness.yaml
name: cstr_robustness_bounds

run:
  controllers: [nmpc_rti, designed_simc_pi]
  test_scenarios: [test, test_sampled]
  optimal_bound: true
  seeds: 1
  reps: 20
