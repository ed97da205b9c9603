# A first-order lag behind a dead time (FOPDT: K = 1, tau = 0.5, dead time 3 steps = 0.3), the
# textbook PID benchmark: a static PID tuned by differential evolution against CIRL trained by
# particle swarm, on setpoint steps of both signs.
#
#   gainsched simulate examples/first_order/dead_time.yaml --noise off
#   gainsched run examples/first_order/dead_time.yaml --budget quick --seeds 2
#   gainsched run examples/first_order/dead_time.yaml            # the full budget
#
# The dead time is the loop's (loop.input_delay), not the plant's: the plant sees u_{k-3}.
name: first_order_dead_time
description: FOPDT setpoint tracking, static PID (de) against CIRL (pso)

plant:
  plugin: first_order
  parameters: {K: 1.0, tau: 0.5}

integrator: {method: dp45, rtol: 1.0e-8, atol: 1.0e-8}

loop:
  dt: 0.1
  controlled: [x]
  input_delay: {u: 3}
  cost:
    setpoint_error: {x: 1.0}
    input_change: {u: 0.01}
  noise:
    distribution: gaussian
    scale: {x: 0.01}
    enters_state: false

scenarios:
  training:
    description: three sub-episodes of four 25-step setpoints each
    steps: 100
    sub_episodes:
      - setpoints: {x: {blocks: [1.0, 2.5, 0.5, -1.0], block_steps: 25}}
      - setpoints: {x: {blocks: [-2.0, -0.5, 1.5, 3.0], block_steps: 25}}
      - setpoints: {x: {blocks: [0.5, -1.5, 2.0, 0.0], block_steps: 25}}
  test:
    description: setpoints the training did not see, and a load disturbance on the input
    steps: 150
    setpoints: {x: {blocks: [1.5, -1.0, 2.0, 0.8, -2.5, 1.0], block_steps: 25}}
    disturbances: {d: {steps: [0, 60, 90], values: [0.0, 0.5, 0.0]}}

controllers:
  static_pid:
    description: one PID loop, its three gains tuned by differential evolution
    plugin: pid
    settings:
      # SIMC for K = 1, tau = 0.5, theta = 0.35 (3 steps + half a hold): kp = 0.71, tau_i = 0.5.
      loops:
        - {measured: x, input: u, kp: 0.71, tau_i: 0.5, tau_d: 0.0,
           bounds: {kp: [0, 3], tau_i: [0.05, 3], tau_d: [0, 0.5]}}
    training:
      optimizer: de
      settings: {popsize: 15, mutation: [0.5, 1.0], recombination: 0.7, maxiter: 60, tol: 0}
      scenarios: [training]
      episodes: 2
      budgets:
        quick: {settings: {maxiter: 8}, episodes: 1}

  cirl:
    description: CIRL, a 4 -> 16 -> 16 -> 3 network setting the PID gains at every step
    plugin: cirl
    settings:
      observation:
        history: 2
        measurements: {x: [-3, 3]}
        setpoints: {x: [-3, 3]}
      network: {hidden: [16, 16], activation: relu, output_activation: tanh}
      loops:
        - {measured: x, input: u, bounds: {kp: [0, 3], tau_i: [0.05, 3], tau_d: [0, 0.5]}}
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 100, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1]}
      scenarios: [training]
      episodes: 2
      evaluations: 3030
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}

simulate:
  controller: static_pid
  scenario: test
  seed: 1

run:
  controllers: [static_pid, cirl]
  test_scenarios: [test]
  seeds: 5
  reps: 5
