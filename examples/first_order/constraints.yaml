# Constraints on the first-order lag (K = 2, tau = 0.5) and how the loop measures them
# (docs/constraints.md): a limit on the state x that a constant input of 1.5 crosses, whose
# metrics have a closed form, and a rate limit on the input u that a PID's first move breaks.
#
#   gainsched simulate examples/first_order/constraints.yaml
#   gainsched simulate examples/first_order/constraints.yaml --controller pid
name: first_order_constraints
description: constraints declared, measured and enforced (rate) on a first-order lag

plant:
  plugin: first_order
  parameters: {K: 2.0, tau: 0.5}

integrator: {method: dopri5, rtol: 1.0e-12, atol: 1.0e-12}

loop:
  dt: 0.1
  controlled: [x]
  constraints:
    x: {max: 2.5}
    u: {min: -2, max: 2, max_rate: 2.0, type: soft}

scenarios:
  step:
    description: from x = 0 to the setpoint 2.4, just inside the limit
    steps: 30
    setpoints: {x: 2.4}
  phases:
    description: the same step, with the limit on x tightened to 2.0 in the second half
    setpoints: {x: 2.4}
    sub_episodes:
      - {steps: 15}
      - {steps: 15, constraints: {x: {max: 2.0}}}

controllers:
  hold:
    description: u = 1.5 whatever happens; x(t) = 3 (1 - exp(-t / 0.5)) crosses 2.5 at 0.896
    plugin: open_loop
    settings: {inputs: {u: [1.5]}}
  pid:
    description: a PI loop whose first moves ask for more than max_rate
    plugin: pid
    settings:
      loops:
        - {measured: x, input: u, kp: 3.0, tau_i: 0.1, tau_d: 0.0,
           bounds: {kp: [0, 10], tau_i: [0.05, 5], tau_d: [0, 1]}}

simulate: {controller: hold, scenario: step, noise: false}
