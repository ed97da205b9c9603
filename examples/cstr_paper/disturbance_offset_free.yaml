# The disturbance case study's offset-free NMPC (docs/mpc.md#offset-free-nmpc, docs/results.md
# "NMPC and the optimal bound"): the NMPC plans from the estimate of an ekf that estimates the feed
# concentration Caf, which the plain `nmpc` of disturbance_rejection.yaml holds at its nominal
# value while the test scenario steps it to 1.75.
#
#   gainsched simulate examples/cstr_paper/disturbance_offset_free.yaml --controller nmpc_ekf \
#       --scenario test_disturbance --noise off
#   gainsched evaluate examples/cstr_paper/disturbance_offset_free.yaml --controller nmpc_ekf \
#       --scenario test_disturbance --reps 10
#
# Not an include of disturbance_rejection.yaml: its nmpc and nmpc_preview read every state, and
# a controller without an estimator that reads an unmeasured state is refused at load.
name: cstr_disturbance_offset_free
preset: paper

loop:
  # What an operator of this reactor measures: Cb, the product analyser the setpoint is on; T, a
  # thermocouple; V, the level. Ca, Cc and the feed concentration Caf are not measured. A plain
  # `nmpc` (it reads every state) is refused with these sensors; the ones below are given an
  # estimator. The paper's noise enters the state and the sensors add none.
  measurements: {Cb: {}, T: {}, V: {}}

controllers:
  nmpc_ekf:
    description: the NMPC planning from an ekf's estimate of the state and of Caf, real time
    plugin: nmpc
    # The real-time mode's default thresholds lag the moving optimum while the estimate of Caf
    # settles (1.42669 noise-free against the converged 1.37931, docs/results.md); these iterate
    # again within a step while a move exceeds 1e-4 of its input's range (up to 20 more times),
    # and match the converged mode to six digits (1.379312751 noise-free).
    settings: {horizon: 20, mode: real_time, step_threshold: 0.0001, extra_iterations: 20}
    # Caf is augmented (a random walk) because it is what biases the plain NMPC: its step is
    # seen only through Cb and T. Cc is unobservable from Cb, T, V (nothing measured depends on
    # it) and nothing the NMPC plans depends on it either, so the check warns rather than refuses.
    estimator: {plugin: ekf, settings: {augment: [Caf], observability: warn}}
  nmpc_ekf_converged:
    description: the same NMPC and estimator, each step's problem solved to convergence
    plugin: nmpc
    settings: {horizon: 20}
    estimator: {plugin: ekf, settings: {augment: [Caf], observability: warn}}

simulate: {controller: nmpc_ekf, scenario: test_disturbance, seed: 1}
