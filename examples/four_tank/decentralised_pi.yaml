# Johansson's quadruple tank in its non-minimum-phase setting (gamma1 = gamma2 = 0.2): most of
# pump 1's flow reaches tank 2 (through tank 4) and most of pump 2's reaches tank 1 (through
# tank 3). The steady-state RGA of the straight pairing h1 <- v1, h2 <- v2 is -1/15, so the loops
# are crossed: h1 <- v2, h2 <- v1 (lambda = 16/15; `gainsched analyze rga` on this file prints it).
# A static decentralised PID tuned by differential evolution against CIRL trained by particle swarm.
#
#   gainsched simulate examples/four_tank/decentralised_pi.yaml --noise off
#   gainsched run examples/four_tank/decentralised_pi.yaml --budget quick --seeds 2
#   gainsched analyze rga examples/four_tank/decentralised_pi.yaml
name: four_tank_decentralised
description: quadruple tank, h1 <- v2 and h2 <- v1, static PID (de) against CIRL (pso)

plant:
  plugin: four_tank   # x0 = (0.141, 0.112, 0.072, 0.42) m, v in [0.1, 10] V, nominal (4.7, 6.6) V

integrator: {method: dp45, rtol: 1.0e-8, atol: 1.0e-8}

loop:
  dt: 10.0            # s
  controlled: [h1, h2]
  cost:
    setpoint_error: {h1: 100.0, h2: 100.0}
    input_change: {v1: 0.001, v2: 0.001}
  noise:
    distribution: gaussian
    scale: {h1: 0.001, h2: 0.001}
    enters_state: false

scenarios:
  training:
    description: two sub-episodes of three 60-step setpoint pairs, from x0 each time
    steps: 180
    sub_episodes:
      - setpoints:
          h1: {blocks: [0.14, 0.2, 0.2], block_steps: 60}
          h2: {blocks: [0.11, 0.11, 0.18], block_steps: 60}
      - setpoints:
          h1: {blocks: [0.1, 0.16, 0.12], block_steps: 60}
          h2: {blocks: [0.08, 0.14, 0.14], block_steps: 60}
  test:
    description: one loop stepped at a time, then both
    steps: 240
    setpoints:
      h1: {blocks: [0.14, 0.18, 0.18, 0.11], block_steps: 60}
      h2: {blocks: [0.11, 0.11, 0.15, 0.09], block_steps: 60}

analysis:
  rga: {inputs: {v1: 4.7, v2: 6.6}, outputs: [h1, h2]}

controllers:
  static_pid:
    description: two PID loops, h1 <- v2 and h2 <- v1, six gains tuned by differential evolution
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
      budgets:
        quick: {settings: {maxiter: 5}, episodes: 1}

  cirl:
    description: CIRL, a 8 -> 16 -> 16 -> 6 network setting both loops' gains at every step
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
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}

  # Model predictive references (docs/mpc.md), evaluated apart from `run` (docs/results.md):
  # both pumps on all four tanks, 20 intervals of 10 s, the loop's own cost. In real time
  # (docs/mpc.md#converged-or-real-time): noise off on `test` it costs 11.90755308 against the
  # converged mode's 11.9075531 (preview: 8.512491028 against 8.512491037), for 0.05 s of CPU
  # instead of 0.78 s.
  nmpc:
    description: nonlinear MPC over the plant model, 20 intervals, the setpoints held over them
    plugin: nmpc
    settings: {horizon: 20, mode: real_time}

  nmpc_preview:
    description: the same NMPC, shown the scenario's future setpoints (docs/mpc.md)
    plugin: nmpc
    settings: {horizon: 20, preview: true, mode: real_time}

simulate:
  controller: static_pid
  scenario: test
  seed: 1

run:
  controllers: [static_pid, cirl]
  test_scenarios: [test]
  seeds: 5
  reps: 5
