# The Van de Vusse reactor, cB held by the dilution rate FV alone (QK at its nominal -1113.5 kJ/h,
# as the static PI of experiment.yaml): the static PI, the gain table `gainsched design` makes
# from the model, NMPC with and without the steady-state target and terminal cost, and the
# optimal bound (docs/mpc.md#the-van-de-vusse-study).
#
# The table was written by
#
#   gainsched design examples/van_de_vusse/experiment.yaml --controller static_pid \
#       --schedule-on cB --grid 0.95,1.0,1.05,1.08 --out results/design-van-de-vusse
#
# (pasted below from results/design-van-de-vusse/controller.yaml). The bound of the same
# single-input problem:
#
#   gainsched analyze optimal examples/van_de_vusse/nmpc_comparison.yaml --scenario test --hold QK=-1113.5
#
# (from the constant guess and from each branch's steady states: docs/mpc.md#the-optimal-bound).
#
# Every setpoint is reachable on both branches of the steady-state map (the maximum of cB is at
# FV = 14.7434 1/h): NMPC without a terminal cost, N = 20, crosses to the falling branch; with
# `terminal_cost: lqr` its target is the steady state whose horizon cost is the lowest
# (target_branch: best, the falling branch here), or with `target_branch: nearest` that of the
# branch it starts on (the rising one). The real-time mode (nmpc_rti) has no terminal cost yet.
include: experiment.yaml
name: van_de_vusse_nmpc_comparison
scenarios:
  fold:
    description: from the operating point at FV = 14.19 to cB = 1.0, then 1.08, 0.15 h each
    steps: 60
    setpoints: {cB: {blocks: [1.0, 1.08], block_steps: 30}}
controllers:
  designed_simc_pi:
    description: simc-pi gain table on cB, designed from the model by gainsched design (pairing and conventions of 'static_pid')
    plugin: gain_table
    settings:
      schedule_on: {setpoint: cB}
      breakpoints: [0.95, 1, 1.05, 1.08]
      form: velocity
      parameterisation: physical
      derivative_sign: 1
      tau_i_offset: 0
      loops:
        - measured: cB
          input: FV
          bounds: {kp: [0, 400], tau_i: [0.005, 1], tau_d: [0, 0.05]}
          table:
            kp: [8.221329852335865, 10.088207682798952, 13.53998859154234, 20.35750777550678]
            tau_i: [0.0368618276897401, 0.03727069524092752, 0.03511581108234248, 0.030337315754243546]
            tau_d: [0, 0, 0, 0]
  nmpc:
    description: NMPC, N = 20, the loop's cost alone (terminal_cost none)
    plugin: nmpc
    settings: {horizon: 20, held_inputs: {QK: -1113.5}}
  nmpc_rti:
    description: the same in mode real_time (one Gauss-Newton step per interval; no terminal cost yet)
    plugin: nmpc
    settings: {horizon: 20, mode: real_time, held_inputs: {QK: -1113.5}}
  nmpc_target:
    description: NMPC, N = 20, with the steady-state target (the best branch) and the LQR terminal cost
    plugin: nmpc
    settings: {horizon: 20, terminal_cost: lqr, held_inputs: {QK: -1113.5}}
  nmpc_target_nearest:
    description: the same, the target on the branch the plant is on (target_branch nearest)
    plugin: nmpc
    settings: {horizon: 20, terminal_cost: lqr, target_branch: nearest, held_inputs: {QK: -1113.5}}
  nmpc_target_preview:
    description: NMPC with the target, shown the scenario's future setpoints
    plugin: nmpc
    settings: {horizon: 20, preview: true, terminal_cost: lqr, held_inputs: {QK: -1113.5}}
simulate:
  controller: nmpc_target
  scenario: fold
