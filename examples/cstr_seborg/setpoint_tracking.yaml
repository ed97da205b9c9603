# Seborg's exothermic CSTR: Ca tracked by the jacket temperature Tc over the cold branch of steady
# states, where the process gain dCa/dTc grows from -0.0066 to -0.031 (mol/L)/K as Tc nears the
# ignition point (303.2 K). A static PID tuned by differential evolution against CIRL trained by
# particle swarm.
#
#   gainsched simulate examples/cstr_seborg/setpoint_tracking.yaml --noise off
#   gainsched run examples/cstr_seborg/setpoint_tracking.yaml --budget quick --seeds 2
#   gainsched analyze steady-state examples/cstr_seborg/setpoint_tracking.yaml
#
# Steady Ca against Tc: 0.9268 at 295 K, 0.8773 at 300 K, 0.8348 at 302 K (docs/plants.md).
name: cstr_seborg_setpoint_tracking
description: Seborg CSTR, Ca <- Tc, static PID (de) against CIRL (pso)

plant:
  plugin: cstr_seborg   # x0 = (0.8 mol/L, 330 K), Tc in [295, 302] K, nominal 300 K

integrator: {method: dp45, rtol: 1.0e-8, atol: 1.0e-8}

loop:
  dt: 0.25              # min
  controlled: [Ca]
  cost:
    setpoint_error: {Ca: 100.0}
    input_change: {Tc: 0.001}
  noise:
    distribution: gaussian
    scale: {Ca: 0.001, T: 0.05}
    enters_state: false

scenarios:
  training:
    description: three sub-episodes of three 40-step setpoints, from x0 each time
    steps: 120
    sub_episodes:
      - setpoints: {Ca: {blocks: [0.86, 0.9, 0.88], block_steps: 40}}
      - setpoints: {Ca: {blocks: [0.92, 0.87, 0.845], block_steps: 40}}
      - setpoints: {Ca: {blocks: [0.85, 0.89, 0.91], block_steps: 40}}
  test:
    description: four setpoints across the operating range
    steps: 160
    setpoints: {Ca: {blocks: [0.87, 0.91, 0.845, 0.895], block_steps: 40}}
  feed_upset:
    description: Ca held at 0.88 while the feed temperature drops by 5 K at step 60
    steps: 120
    setpoints: {Ca: 0.88}
    disturbances: {Ti: {steps: [0, 60], values: [350, 345]}}

analysis:
  steady_state:
    sweep: {Tc: [295, 302, 29]}
    outputs: [Ca, T]

controllers:
  static_pid:
    description: one PID loop, its three gains tuned by differential evolution
    plugin: pid
    settings:
      # Raising Tc lowers Ca: the gain is negative.
      loops:
        - {measured: Ca, input: Tc, kp: -60, tau_i: 1.0, tau_d: 0.0,
           bounds: {kp: [-400, 0], tau_i: [0.1, 10], tau_d: [0, 1]}}
    training:
      optimizer: de
      settings: {popsize: 15, mutation: [0.5, 1.0], recombination: 0.7, maxiter: 60, tol: 0}
      scenarios: [training]
      episodes: 2
      budgets:
        quick: {settings: {maxiter: 8}, episodes: 1}

  cirl:
    description: CIRL, a 6 -> 16 -> 16 -> 3 network setting the PID gains at every step
    plugin: cirl
    settings:
      observation:
        history: 2
        measurements: {Ca: [0.8, 0.95], T: [315, 335]}
        setpoints: {Ca: [0.8, 0.95]}
      network: {hidden: [16, 16], activation: relu, output_activation: tanh}
      loops:
        - {measured: Ca, input: Tc, bounds: {kp: [-400, 0], tau_i: [0.1, 10], tau_d: [0, 1]}}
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
  test_scenarios: [test, feed_upset]
  seeds: 5
  reps: 5
