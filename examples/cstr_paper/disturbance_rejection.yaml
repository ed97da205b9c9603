# The paper's disturbance case study: CIRL and pure RL trained while the feed concentration Caf
# steps up (1.7, 1.6, 1.9 from step 71), tested with a step to Caf = 1.75.
#
#   gainsched run examples/cstr_paper/disturbance_rejection.yaml [--budget quick] [--seeds N]
name: cstr_disturbance_rejection
preset: paper

controllers:
  cirl:
    description: control-informed RL trained on the disturbance scenario
    plugin: cirl
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 150, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1],
                 initial_velocity: [-0.2, 0.2]}
      scenarios: [training_disturbance]
      episodes: 3
      evaluations: 4530
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}
  pure_rl:
    description: a network that outputs the inputs directly, trained on the same scenario
    plugin: mlp
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 150, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1],
                 initial_velocity: [-0.2, 0.2]}
      scenarios: [training_disturbance]
      episodes: 3
      evaluations: 4530
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}

  nmpc:
    description: nonlinear MPC over the plant model, 20 intervals, the setpoint held over them
    plugin: nmpc
    # The real-time iteration (docs/mpc.md#converged-or-real-time): 0.18 % below the converged cost on the noise-free test_disturbance
    # (issue 29's tolerance is 0.5 %), at a tenth of the converged mode's time per step.
    settings: {horizon: 20, mode: real_time}

  nmpc_preview:
    description: the same NMPC, shown the scenario's future setpoints (docs/mpc.md)
    plugin: nmpc
    # Real time too: 0.18 % below the converged cost, noise-free.
    settings: {horizon: 20, preview: true, mode: real_time}

run:
  controllers: [cirl, pure_rl, nmpc, nmpc_preview]
  optimal_bound: true  # each test scenario's bound and every controller's gap to it
  test_scenarios: [test_disturbance]
  seeds: 10
  reps: 10

simulate: {controller: cirl, scenario: test_disturbance, seed: 1}
