# A five-stage counter-current extraction column: the raffinate X5 (liquid leaving stage 5) is
# held by the liquid flow L and the extract Y1 (gas leaving stage 1) by the gas flow G. Raising L
# shortens the liquid's stay and raises X5; raising G dilutes the gas and lowers Y1 (steady-state
# RGA of this pairing at the nominal flows: 1.077, from `gainsched analyze rga`). A static
# two-loop PID tuned by differential evolution against CIRL trained by particle swarm.
#
#   gainsched simulate examples/multistage_extraction/raffinate_and_extract.yaml --noise off
#   gainsched run examples/multistage_extraction/raffinate_and_extract.yaml --budget quick --seeds 2
#   gainsched analyze rga examples/multistage_extraction/raffinate_and_extract.yaml
name: extraction_raffinate_and_extract
description: multistage extraction, X5 <- L and Y1 <- G, static PID (de) against CIRL (pso)

plant:
  plugin: multistage_extraction   # nominal (L, G) = (120, 150) m3/h: X5 = 0.2566, Y1 = 0.3247

integrator: {method: dp45, rtol: 1.0e-8, atol: 1.0e-8}

loop:
  dt: 0.05            # h (3 min)
  controlled: [X5, Y1]
  cost:
    setpoint_error: {X5: 100.0, Y1: 100.0}
    input_change: {L: 1.0e-5, G: 1.0e-5}
  noise:
    distribution: gaussian
    scale: {X5: 0.002, Y1: 0.002}
    enters_state: false

scenarios:
  training:
    description: two sub-episodes of three 40-step setpoint pairs, from x0 each time
    steps: 120
    sub_episodes:
      - setpoints:
          X5: {blocks: [0.25, 0.3, 0.3], block_steps: 40}
          Y1: {blocks: [0.32, 0.32, 0.4], block_steps: 40}
      - setpoints:
          X5: {blocks: [0.2, 0.2, 0.28], block_steps: 40}
          Y1: {blocks: [0.28, 0.35, 0.3], block_steps: 40}
  test:
    description: one loop stepped at a time, then both, then a feed upset
    steps: 200
    setpoints:
      X5: {blocks: [0.25, 0.3, 0.3, 0.22, 0.22], block_steps: 40}
      Y1: {blocks: [0.32, 0.32, 0.38, 0.3, 0.3], block_steps: 40}
    disturbances: {X0: {steps: [0, 170], values: [0.6, 0.65]}}

analysis:
  rga: {inputs: {L: 120, G: 150}, outputs: [X5, Y1]}

controllers:
  static_pid:
    description: two PID loops, X5 <- L and Y1 <- G, six gains tuned by differential evolution
    plugin: pid
    settings:
      loops:
        - {measured: X5, input: L, kp: 300, tau_i: 0.2, tau_d: 0,
           bounds: {kp: [0, 3000], tau_i: [0.02, 2], tau_d: [0, 0.02]}}
        - {measured: Y1, input: G, kp: -300, tau_i: 0.2, tau_d: 0,
           bounds: {kp: [-3000, 0], tau_i: [0.02, 2], tau_d: [0, 0.02]}}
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
        measurements: {X5: [0, 0.5], Y1: [0, 0.6]}
        setpoints: {X5: [0, 0.5], Y1: [0, 0.6]}
      network: {hidden: [16, 16], activation: relu, output_activation: tanh}
      loops:
        - {measured: X5, input: L, bounds: {kp: [0, 3000], tau_i: [0.02, 2], tau_d: [0, 0.02]}}
        - {measured: Y1, input: G, bounds: {kp: [-3000, 0], tau_i: [0.02, 2], tau_d: [0, 0.02]}}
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
