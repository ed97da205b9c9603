# Gain scheduling designed from the model (docs/gain-scheduling.md) on the quadruple tank: a SIMC
# table scheduled on the h1 setpoint, written by
#
#   gainsched design examples/four_tank/decentralised_pi.yaml --controller static_pid \
#       --schedule-on h1 --grid 0.1,0.15,0.2 --at h2=0.11 --out results/design-four-tank
#
# (pasted below from results/design-four-tank/controller.yaml), next to the configured static PID.
#
#   gainsched run examples/four_tank/gain_schedule.yaml
include: decentralised_pi.yaml
name: four_tank_gain_schedule
controllers:
  designed_simc_pi:
    description: simc-pi gain table on h1, designed from the model by gainsched design (pairing and conventions of 'static_pid')
    plugin: gain_table
    settings:
      schedule_on: {setpoint: h1}
      breakpoints: [0.1, 0.15, 0.2]
      form: velocity
      parameterisation: physical
      derivative_sign: 1
      tau_i_offset: 0
      loops:
        - measured: h1
          input: v2
          bounds: {kp: [0, 300], tau_i: [5, 600], tau_d: [0, 20]}
          table:
            kp: [53.324631788558726, 45.67037728747275, 40.68986318530891]
            tau_i: [119.58944122035058, 152.32092331825902, 179.9324846629017]
            tau_d: [0, 0, 0]
        - measured: h2
          input: v1
          bounds: {kp: [0, 300], tau_i: [5, 600], tau_d: [0, 20]}
          table:
            kp: [40.329031186851175, 39.9604635348519, 39.7166696815045]
            tau_i: [86.37343231929057, 82.43426945655308, 79.12294607391551]
            tau_d: [0, 0, 0]

simulate:
  controller: designed_simc_pi
run:
  controllers: [designed_simc_pi, static_pid]
  test_scenarios: [test]
  seeds: 1
  reps: 10
