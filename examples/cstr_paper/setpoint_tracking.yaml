# The paper's setpoint-tracking case study: CIRL against a static PID tuned by differential
# evolution and a "pure RL" network, all trained on the normal training scenario.
#
#   gainsched train examples/cstr_paper/setpoint_tracking.yaml --controller cirl
#   gainsched train examples/cstr_paper/setpoint_tracking.yaml --controller cirl --budget quick
#   gainsched evaluate examples/cstr_paper/setpoint_tracking.yaml --controller cirl \
#       --policy results/cstr_setpoint_tracking/train-cirl-seed0/policy.json --scenario test
#
# Without --budget every controller trains with the reference's protocol; `quick` is a look in
# seconds rather than minutes.
name: cstr_setpoint_tracking
preset: paper  # the paper's CSTR, scenarios, networks and PID layer (core/presets/paper.yaml)

controllers:
  cirl:
    description: control-informed RL, the network outputs the PID gains at every step
    plugin: cirl
    training:
      optimizer: pso
      # The reference: 30 random policies in [-0.1, 0.1] seed 30 particles, which start with
      # velocities uniform in [-0.2, 0.2] (its torch_pso), 150 iterations with inertia 0.6 and
      # unit acceleration constants.
      settings: {random_candidates: 30, particles: 30, iterations: 150, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1],
                 initial_velocity: [-0.2, 0.2]}
      scenarios: [training]
      episodes: 3  # a fitness is the mean of 3 noisy training returns (3 x 360 steps)
      evaluations: 4530
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}

  static_pid:
    description: the static PID, its six normalised gains tuned by differential evolution
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
        - {measured: V, input: Fin, kp: 0.84, tau_i: 1.85, tau_d: 0.08,
           bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
    training:
      optimizer: de
      # SciPy's differential_evolution defaults, 150 generations, as the reference.
      settings: {popsize: 15, mutation: [0.5, 1.0], recombination: 0.7, maxiter: 150, tol: 0}
      scenarios: [training]
      episodes: 3
      budgets:
        quick: {settings: {maxiter: 5}, episodes: 1}

  pure_rl:
    description: a network that outputs the inputs directly
    plugin: mlp
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 150, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1],
                 initial_velocity: [-0.2, 0.2]}
      scenarios: [training]
      episodes: 3
      evaluations: 4530
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}

  nmpc:
    description: nonlinear MPC over the plant model, 20 intervals, the setpoint held over them
    plugin: nmpc
    # The real-time iteration (docs/mpc.md#converged-or-real-time): 1.3e-7 above the converged cost on the noise-free test
    # (issue 29's tolerance is 0.5 %), at a tenth of the converged mode's time per step.
    settings: {horizon: 20, mode: real_time}

  nmpc_preview:
    description: the same NMPC, shown the scenario's future setpoints (docs/mpc.md)
    plugin: nmpc
    # Real time too: 3.5e-8 above the converged cost, noise-free.
    settings: {horizon: 20, preview: true, mode: real_time}

simulate:
  controller: static_pid
  scenario: test
  seed: 1

# gainsched run examples/cstr_paper/setpoint_tracking.yaml [--budget quick] [--seeds N]
run:
  controllers: [cirl, static_pid, pure_rl, nmpc, nmpc_preview]
  optimal_bound: true  # each test scenario's bound and every controller's gap to it
  test_scenarios: [test]
  seeds: 10
  reps: 10
