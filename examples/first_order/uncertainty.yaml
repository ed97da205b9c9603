# Plant-model mismatch on the first-order lag (docs/uncertainty.md): the nominal model
# (plant.parameters: K = 2, tau = 0.5) that nmpc plans with, a scenario whose plant is slower and
# weaker than that, and one whose plant is drawn afresh for every rollout.
#
#   gainsched simulate examples/first_order/uncertainty.yaml --scenario slow
#   gainsched evaluate examples/first_order/uncertainty.yaml --scenario drawn --reps 4
name: first_order_uncertainty
description: a scenario with its own plant, and a plant drawn per rollout, against one nominal model

plant:
  plugin: first_order
  parameters: {K: 2.0, tau: 0.5}

integrator: {method: dopri5, rtol: 1.0e-10, atol: 1.0e-10}

loop:
  dt: 0.1
  controlled: [x]
  cost: {setpoint_error: {x: 1.0}, input_change: {u: 0.01}}

scenarios:
  nominal:
    description: the plant is the nominal model
    steps: 20
    setpoints: {x: 1.0}
  slow:
    description: the true plant is 60 % slower and has 25 % less gain than the model
    steps: 20
    setpoints: {x: 1.0}
    parameters: {tau: 0.8, K: 1.5}
  drawn:
    description: every rollout draws its plant; tau +-20 % (one std), K uniform in [1.6, 2.4]
    steps: 20
    setpoints: {x: 1.0}
    parameters:
      tau: {relative: 0.2}
      K: {uniform: {low: 1.6, high: 2.4}}

controllers:
  pi:
    description: a PI loop tuned on the nominal model
    plugin: pid
    settings:
      loops:
        - {measured: x, input: u, kp: 1.0, tau_i: 0.5, tau_d: 0.0}
  nmpc:
    description: nonlinear MPC over the nominal model
    plugin: nmpc
    settings: {horizon: 10}
  nmpc_true:
    description: the same NMPC told the slow scenario's true plant
    plugin: nmpc
    settings: {horizon: 10, parameters: {tau: 0.8, K: 1.5}}

simulate: {controller: pi, scenario: nominal, noise: false}
run: {test_scenarios: [drawn], seed: 1, reps: 4}
