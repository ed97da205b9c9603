# The setpoint-tracking case study's NMPC measuring only what it controls (docs/results.md
# "NMPC and the optimal bound"): the NMPC of setpoint_tracking.yaml reads every state; this one
# plans from the estimate of an ekf fed by the sensors listed below.
#
#   gainsched simulate examples/cstr_paper/setpoint_tracking_measured.yaml \
#       --controller nmpc_measured --scenario test --noise off
#   gainsched evaluate examples/cstr_paper/setpoint_tracking_measured.yaml \
#       --controller nmpc_measured --scenario test --reps 10
name: cstr_setpoint_tracking_measured
preset: paper

loop:
  # MEASUREMENTS_COMMENT
  measurements: MEASUREMENTS

controllers:
  nmpc_measured:
    description: the NMPC planning from an ekf's estimate, only the controlled variables measured
    plugin: nmpc
    settings: {horizon: 20, mode: real_time}
    estimator: {plugin: ekf}

simulate: {controller: nmpc_measured, scenario: test, seed: 1}
