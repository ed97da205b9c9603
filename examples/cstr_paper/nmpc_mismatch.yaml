# The paper's setpoint-tracking case study with one more controller: the plant plugin's NMPC
# planning on a model whose heat-transfer coefficient UA is 10 % lower than the plant's
# (docs/mpc.md#model-mismatch).
#
#   gainsched simulate examples/cstr_paper/nmpc_mismatch.yaml --controller nmpc_mismatch \
#       --scenario test --noise off
#
# In real time (docs/mpc.md#converged-or-real-time), which needs a free move per interval: noise
# off it costs 1.353932392 against the converged mode's 1.353982783 with the same settings and
# 1.354720381 with the control horizon of 5 it had before, for 0.09 s of CPU instead of 0.56 s.
include: setpoint_tracking.yaml
name: cstr_nmpc_mismatch

controllers:
  nmpc_mismatch:
    description: NMPC whose model has a 10 % lower heat-transfer coefficient than the plant
    plugin: nmpc
    settings: {horizon: 20, mode: real_time, parameters: {UA: 45000}}
