# The Van de Vusse reactor (Chen, Kremling and Allgöwer 1995): the product concentration cB held
# by the dilution rate F/V, the jacket heat QK at its nominal -1113.5 kJ/h. Time in hours.
#
#   gainsched validate examples/van_de_vusse/experiment.yaml
#   gainsched simulate examples/van_de_vusse/experiment.yaml
#   gainsched analyze steady-state examples/van_de_vusse/experiment.yaml
#
# Steady cB against F/V (docs/plants.md): 0.8634 mol/L at 3 1/h, 1.0903 at the nominal 14.19,
# a maximum of 1.09065 at 14.74, 0.8914 at 35. Every setpoint below lies on the rising branch,
# F/V < 14.74, where the steady-state gain dcB/d(F/V) is positive: it falls from about 0.03
# (mol/L)/(1/h) at F/V = 6 to 0 at the maximum, and with QK held no setpoint above 1.09065
# has a steady state.
name: van_de_vusse_setpoint_tracking
description: Van de Vusse reactor, cB <- F/V, a static PI

plant:
  plugin: van_de_vusse   # x0 = Chen et al.'s steady state at F/V = 14.19 1/h, QK = -1113.5 kJ/h

integrator: {method: dp45, rtol: 1.0e-8, atol: 1.0e-8}

loop:
  dt: 0.005             # h (18 s): the reactor's time constant is about 2 min
  controlled: [cB]
  cost:
    setpoint_error: {cB: 100.0}
    input_change: {FV: 1.0e-4}

scenarios:
  test:
    description: four setpoints on the rising branch, 0.5 h each
    steps: 400
    setpoints: {cB: {blocks: [1.0, 1.06, 0.95, 1.08], block_steps: 100}}

analysis:
  steady_state:
    sweep: {FV: [3, 35, 321]}   # steps of 0.1 1/h, QK at its nominal value
    outputs: [cB, T]

controllers:
  static_pid:
    description: one PI loop, cB <- F/V, tuned by hand
    plugin: pid
    settings:
      # The best of a grid over kp and tau_i on `test` (total cost 133.7; the cost is flat from
      # kp = 18 to 22). The response of cB to F/V is non-minimum phase (a cut in F/V first raises
      # cB), which caps the gain: kp = 30 with tau_i = 0.05 oscillates across the maximum and
      # winds up at F/V = 35 on the falling branch, cB = 0.891 against a setpoint of 1.08.
      loops:
        - {measured: cB, input: FV, kp: 20.0, tau_i: 0.09, tau_d: 0.0,
           bounds: {kp: [0, 400], tau_i: [0.005, 1], tau_d: [0, 0.05]}}

simulate:
  controller: static_pid
  scenario: test
