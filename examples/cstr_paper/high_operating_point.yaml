# The paper's high-operating-point case study: CIRL trained on the normal scenario and on the
# extended one (setpoints up to Cb = 0.9), against the static PID, tested at Cb* = 0.88.
#
#   gainsched run examples/cstr_paper/high_operating_point.yaml [--budget quick] [--seeds N]
name: cstr_high_operating_point
preset: paper

controllers:
  cirl_normal:
    description: CIRL trained on the normal training scenario
    plugin: cirl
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
  cirl_extended:
    description: CIRL trained on the extended scenario, which reaches the high operating point
    plugin: cirl
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 150, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1],
                 initial_velocity: [-0.2, 0.2]}
      scenarios: [training_extended]
      episodes: 3
      evaluations: 4530
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}
  static_pid:
    description: the static PID tuned by differential evolution on the normal training scenario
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
      budgets:
        quick: {settings: {maxiter: 5}, episodes: 1}

  # Converged (Ipopt), not `mode: real_time`: noise off on test_high_op the real-time mode costs
  # 2.056384127 against 2.043435955, +0.63 %, outside the 0.5 % it must meet; more iterations do
  # not close the gap (extra_iterations 10: 2.056399211; step_threshold 0.001: 2.056380036;
  # initial_iterations 50: 2.056384127), nor with preview (1.748769158 against 1.735796951,
  # +0.75 %): at this unreachable setpoint its Gauss-Newton curvature misses the residual term
  # that the converged mode needs the exact Hessian for (docs/results.md#nmpc-and-the-optimal-bound).
  nmpc:
    description: nonlinear MPC over the plant model, 20 intervals, the setpoint held over them
    plugin: nmpc
    settings: {horizon: 20}

  nmpc_preview:
    description: the same NMPC, shown the scenario's future setpoints (docs/mpc.md)
    plugin: nmpc
    settings: {horizon: 20, preview: true}

run:
  controllers: [cirl_normal, cirl_extended, static_pid, nmpc, nmpc_preview]
  optimal_bound: true  # each test scenario's bound and every controller's gap to it
  test_scenarios: [test_high_op]
  seeds: 10
  reps: 10

simulate: {controller: static_pid, scenario: test_high_op, seed: 1}
