# The quadruple tank with a level limit on upper tank 3, h3 <= 0.44 m (docs/constraints.md#respecting-constraints).
# Why 0.44 m: every setpoint pair of the test needs at most h3 = 0.435 m at steady state (NMPC,
# noise off: 0.4347 m in its second block), so the limit can be met; but on the step of h1 to
# 0.18 m at step 60 both unconstrained controllers overshoot it, noise off on `test`: the static
# PID to 0.4517 m (step 79), the NMPC to 0.4583 m (step 67). An upper tank that overflows is the
# plant's natural limit.
#
#   gainsched simulate examples/four_tank/constrained.yaml --controller nmpc --scenario test --noise off
#   gainsched analyze optimal examples/four_tank/constrained.yaml --scenario test
#   gainsched run examples/four_tank/constrained.yaml [--budget quick] [--seeds N]
name: four_tank_constrained
include: gain_schedule.yaml  # decentralised_pi.yaml and its designed SIMC table, designed_simc_pi

loop:
  constraints:
    h3: {max: 0.44}  # m; hard: nmpc holds it with the exact L1 penalty on a slack (docs/mpc.md)

# Constraint-aware training (docs/constraints.md#training): the same static PID and CIRL, their
# training cost raised by 10 per m s of h3 above 0.44 m. Unpenalised, the static PID crosses the
# limit on the training scenario for 100 steps, 36.1 m s (noise off), against a cost of 40.4.
controllers:
  # Converged here, unlike decentralised_pi.yaml's real-time row: the real-time mode's rounded
  # penalty lets h3 exceed 0.44 m by 5e-11 m (docs/mpc.md#constraints), the converged mode
  # stays within it, and this study is about holding it.
  nmpc: {settings: {mode: converged}}

  static_pid_penalised:
    description: static_pid, tuned with the constraint penalty
    plugin: pid
    settings:
      loops:
        - {measured: h1, input: v2, kp: 40, tau_i: 150, tau_d: 0,
           bounds: {kp: [0, 300], tau_i: [5, 600], tau_d: [0, 20]}}
        - {measured: h2, input: v1, kp: 40, tau_i: 150, tau_d: 0,
           bounds: {kp: [0, 300], tau_i: [5, 600], tau_d: [0, 20]}}
    training:
      optimizer: de
      settings: {popsize: 10, mutation: [0.5, 1.0], recombination: 0.7, maxiter: 50, tol: 0}
      scenarios: [training]
      episodes: 2
      constraint_penalty: {weight: 10.0, form: linear}
      budgets:
        quick: {settings: {maxiter: 5}, episodes: 1}
  cirl_penalised:
    description: cirl, trained with the constraint penalty
    plugin: cirl
    settings:
      observation:
        history: 2
        measurements: {h1: [0, 0.3], h2: [0, 0.3]}
        setpoints: {h1: [0, 0.3], h2: [0, 0.3]}
      network: {hidden: [16, 16], activation: relu, output_activation: tanh}
      loops:
        - {measured: h1, input: v2, bounds: {kp: [0, 300], tau_i: [5, 600], tau_d: [0, 20]}}
        - {measured: h2, input: v1, bounds: {kp: [0, 300], tau_i: [5, 600], tau_d: [0, 20]}}
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 100, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1]}
      scenarios: [training]
      episodes: 2
      evaluations: 3030
      constraint_penalty: {weight: 10.0, form: linear}
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}

  pure_rl:
    description: pure RL, a 8 -> 16 -> 16 -> 2 network setting v1 and v2 directly
    plugin: mlp
    settings:
      observation:
        history: 2
        measurements: {h1: [0, 0.3], h2: [0, 0.3]}
        setpoints: {h1: [0, 0.3], h2: [0, 0.3]}
      network: {hidden: [16, 16], activation: relu, output_activation: tanh}
      inputs: {v1: [0.1, 10], v2: [0.1, 10]}
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 100, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1]}
      scenarios: [training]
      episodes: 2
      evaluations: 3030
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}
  pure_rl_penalised:
    description: pure_rl, trained with the constraint penalty
    plugin: mlp
    settings:
      observation:
        history: 2
        measurements: {h1: [0, 0.3], h2: [0, 0.3]}
        setpoints: {h1: [0, 0.3], h2: [0, 0.3]}
      network: {hidden: [16, 16], activation: relu, output_activation: tanh}
      inputs: {v1: [0.1, 10], v2: [0.1, 10]}
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 100, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1]}
      scenarios: [training]
      episodes: 2
      evaluations: 3030
      constraint_penalty: {weight: 10.0, form: linear}
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}

# gain_schedule.yaml's own run and simulate sections (one seed, its table) are not this study's:
# decentralised_pi.yaml's seeds and reps, and its simulate controller, are restated here.
simulate:
  controller: static_pid
run:
  controllers: [static_pid, static_pid_penalised, cirl, cirl_penalised, pure_rl, pure_rl_penalised,
                designed_simc_pi, nmpc]
  test_scenarios: [test]
  seeds: 5
  reps: 5
  optimal_bound: true
