# The setpoint-tracking case study's NMPC measuring only what it controls, Cb and V, and the
# by-product Cc (docs/results.md "NMPC and the optimal bound"): the NMPC of setpoint_tracking.yaml
# reads every state; this one plans from the estimate of an ekf fed by the sensors below.
#
#   gainsched simulate examples/cstr_paper/setpoint_tracking_measured.yaml \
#       --controller nmpc_measured --scenario test --noise off
#   gainsched evaluate examples/cstr_paper/setpoint_tracking_measured.yaml \
#       --controller nmpc_measured --scenario test --reps 10
name: cstr_setpoint_tracking_measured
preset: paper

loop:
  # The controlled variables Cb (the analyser the setpoint is on) and V (the level), and Cc. From
  # Cb and V alone the ekf refuses: Cc enters neither the other states' equations nor Cb or V, so
  # it is unobservable from them (observability matrix of rank 4 of 5, direction [1 Cc]); Ca and
  # T are observable through the reaction terms of Cb's equation. Measuring Cc is the one sensor
  # that makes the estimate observable. Nothing the NMPC plans depends on Cc, so with Cb and V
  # only and `observability: warn` it scores the same (-1.30685 +- 0.0021 over the 10 noisy
  # test rollouts, docs/results.md). The paper's noise enters the state and the sensors add none.
  measurements: {Cb: {}, Cc: {}, V: {}}

controllers:
  nmpc_measured:
    description: the NMPC planning from an ekf's estimate of Ca and T, which are not measured
    plugin: nmpc
    settings: {horizon: 20, mode: real_time}  # as setpoint_tracking.yaml's nmpc
    estimator: {plugin: ekf, settings: {observability: refuse}}  # the default, said: Cc is measured

simulate: {controller: nmpc_measured, scenario: test, seed: 1}
