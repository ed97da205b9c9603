# Robustness on the first-order lag (docs/uncertainty.md#robustness): the plants of
# uncertainty.yaml's `drawn` scenario (tau +-20 %, K in [1.6, 2.4]) under the PI loop tuned on
# the nominal model, a faster PI, NMPC on the nominal model, and a PI tuned by random search with
# and without domain randomisation; the bound of each drawn plant.
#
#   gainsched run examples/first_order/robustness.yaml
include: uncertainty.yaml
name: first_order_robustness

controllers:
  pi_fast:
    description: a PI loop twice as aggressive as pi
    plugin: pid
    settings:
      loops:
        - {measured: x, input: u, kp: 2.0, tau_i: 0.25, tau_d: 0.0}
  pi_tuned:
    description: a PI tuned by random search on the nominal plant
    plugin: pid
    settings: &pi_box
      loops:
        - {measured: x, input: u, kp: 1.0, tau_i: 0.5, tau_d: 0.0,
           bounds: {kp: [0, 5], tau_i: [0.05, 2], tau_d: [0, 0.01]}}
    training:
      optimizer: random_search
      settings: {batch_size: 8}
      scenarios: [nominal]
      evaluations: 256
      noise: false
  pi_randomised:
    description: the same tuning, every episode on a plant drawn like the test's
    plugin: pid
    settings: *pi_box
    training:
      optimizer: random_search
      settings: {batch_size: 8}
      scenarios: [nominal]
      episodes: 4
      evaluations: 256
      noise: false
      randomise:
        parameters:
          tau: {relative: 0.2}
          K: {uniform: {low: 1.6, high: 2.4}}

run:
  controllers: [pi, pi_fast, pi_tuned, pi_randomised, nmpc]
  test_scenarios: [drawn]
  optimal_bound: true  # the bound of each drawn plant, and each rollout's gap to its plant's
  seed: 1
  reps: 8
