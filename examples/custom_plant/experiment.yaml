# Two PI loops on the heated tank of heated_tank.cpp (time in minutes, one control step a minute):
# heater power Q holds the temperature T, inlet flow F holds the level h. The tank starts at its
# steady state (T = 295.15 K, h = 1 m with Q = 27.9 kW, F = 0.2 m3/min, Ti = 293.15 K); then
#   step  50: temperature setpoint +1 K       (the heater takes up about 14 kW more)
#   step 100: level setpoint 1.0 -> 0.8 m      (less inflow, so the temperature loop sees a load change)
#   step 150: inlet 0.5 K warmer               (a disturbance the temperature loop rejects)
# See README.md for where the numbers come from.
name: heated_tank_pid
plugin_paths: [build]  # where `cmake -B build` puts gainsched-plant-heated_tank.so
plant:
  plugin: heated_tank
  parameters: {area: 1.0, outlet_coefficient: 0.2, rho_cp: 4184.0}
  initial_state: {T: 295.15, h: 1.0}
integrator: {method: cvode_bdf, rtol: 1e-8, atol: 1e-8}
loop:
  dt: 1.0  # min
  controlled: [T, h]
  cost:
    setpoint_error: {T: 1.0, h: 10.0}
    input_change: {Q: 0.01, F: 10.0}
  initial_inputs: {Q: 27.9, F: 0.2}
scenarios:
  step_test:
    steps: 200
    setpoints:
      T: {steps: [0, 50], values: [295.15, 296.15]}
      h: {steps: [0, 100], values: [1.0, 0.8]}
    disturbances:
      Ti: {steps: [0, 150], values: [293.15, 293.65]}
controllers:
  pid:
    plugin: pid
    settings:
      form: velocity
      loops:
        # kp in input units per measured unit, tau_i and tau_d in minutes.
        - {measured: T, input: Q, kp: 12.0, tau_i: 5.0, tau_d: 0.0}
        - {measured: h, input: F, kp: 0.2, tau_i: 10.0, tau_d: 0.0}
simulate: {controller: pid, scenario: step_test}
