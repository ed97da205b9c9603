# Robustness to plant-model mismatch (docs/uncertainty.md, docs/results.md#robustness-to-model-error): the
# paper's controllers, the gain tables of gain_schedule.yaml and NMPC, all tuned or designed on
# the nominal CSTR, tested on plants drawn per rollout; CIRL and the static PID also trained with
# domain randomisation (every training episode on a plant of its own).
#
#   gainsched run examples/cstr_paper/robustness.yaml --budget quick --seeds 3 --threads 2   # a look
#   gainsched run examples/cstr_paper/robustness.yaml --threads 2   # results.md's study (10 seeds)
#
# The bound of each drawn plant is robustness_bounds.yaml's (the same plants).
#
# The drawn parameters, and why these ranges:
# - UA (jacket heat transfer x area), uniform within +-20 % of 5e4: the least known number of a
#   jacketed reactor (fouling, the jacket-side flow); uniform because nothing makes a value in
#   the range likelier than another.
# - k0_AB and k0_BC (pre-exponential factors), normal with a standard deviation of 10 % of their
#   values (relative: 0.1), independent: kinetic constants come from a fit, whose error is about
#   normal; 10 % of k0 is the rate change of a 1.3 K error in temperature at 350 K
#   (ln 1.1 x 350^2 / 8750 for A -> B), a plausible calibration error. Truncated to positive
#   values by the plant's declared ranges.
# The model-based controllers (nmpc_rti, the designed table) keep the nominal model: the
# experiment's plant.parameters.
include: gain_schedule.yaml
name: cstr_robustness

scenarios:
  test_sampled:
    description: the normal test scenario on a plant drawn per rollout (UA +-20 %, k0 10 %)
    steps: 119
    setpoints:
      Cb: {blocks: [0.075, 0.45, 0.725], block_steps: 40}
      V: 100
    parameters: &drawn
      UA: {uniform: {low: 40000, high: 60000}}
      k0_AB: {relative: 0.1}
      k0_BC: {relative: 0.1}

controllers:
  nmpc_rti:
    description: NMPC on the nominal model, the real-time iteration (docs/mpc.md)
    plugin: nmpc
    settings: {horizon: 20, mode: real_time}
  cirl_randomised:
    description: cirl trained with domain randomisation over the test's distributions
    plugin: cirl
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 150, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1],
                 initial_velocity: [-0.2, 0.2]}
      scenarios: [training]
      episodes: 3
      evaluations: 4530
      randomise: {parameters: *drawn}
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}
  static_pid_randomised:
    description: the static PID tuned by differential evolution with domain randomisation
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
        - {measured: V, input: Fin, kp: 0.84, tau_i: 1.85, tau_d: 0.08,
           bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
    training:
      optimizer: de
      settings: {popsize: 15, mutation: [0.5, 1.0], recombination: 0.7, maxiter: 150, tol: 0}
      scenarios: [training]
      episodes: 3
      randomise: {parameters: *drawn}
      budgets:
        quick: {settings: {maxiter: 5}, episodes: 1}

simulate:
  controller: static_pid
  scenario: test_sampled

run:
  controllers: [cirl, cirl_randomised, static_pid, static_pid_randomised, pure_rl,
                designed_simc_pi, trained_table, nmpc_rti]
  test_scenarios: [test, test_sampled]
  optimal_bound: false  # one Ipopt solve per drawn plant: robustness_bounds.yaml computes them
  seeds: 10
  reps: 20
