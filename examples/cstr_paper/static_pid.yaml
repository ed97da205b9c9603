# The static PID of the reference on its normal test scenario.
#   gainsched simulate examples/cstr_paper/static_pid.yaml --noise off
# prints a total cost of 1.86399 (the reference's 1.8639925169).
name: cstr_static_pid
preset: paper  # the paper's CSTR, scenarios and reference quirks (core/presets/paper.yaml)

controllers:
  static_pid:
    description: the reference's static PID gains (found by differential evolution)
    plugin: pid
    settings:
      form: velocity
      loops:
        - measured: Cb
          input: Tc
          kp: 3.09
          tau_i: 0.034
          tau_d: 0.83
          bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}
        - measured: V
          input: Fin
          kp: 0.84
          tau_i: 1.85
          tau_d: 0.08
          bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}

simulate:
  controller: static_pid
  scenario: test
  seed: 1
