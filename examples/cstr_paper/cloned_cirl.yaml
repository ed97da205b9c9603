# CIRL warm-started by behavioural cloning from the designed gain table (cirl_cloned of
# gain_schedule.yaml), next to the paper's CIRL with its random initialisation (cirl of
# setpoint_tracking.yaml), both trained on the normal training scenario for 10 seeds and tested
# on the normal test and at the high operating point (docs/gain-scheduling.md, docs/results.md).
#
#   gainsched run examples/cstr_paper/cloned_cirl.yaml [--budget quick] [--seeds N]
include: gain_schedule.yaml
name: cstr_cloned_cirl
run:
  controllers: [cirl_cloned, cirl]
  test_scenarios: [test, test_high_op]
  seeds: 10
  reps: 10
  # The lowest cost any controller can reach on each test scenario (docs/mpc.md): it converges on
  # both, test_high_op included (`gainsched analyze optimal examples/cstr_paper/cloned_cirl.yaml
  # --scenario test_high_op`: 1.735735117, 2 s).
  optimal_bound: true
