# The paper's setpoint-tracking case study with one more controller: the plant plugin's NMPC
# planning on a model whose heat-transfer coefficient UA is 10 % lower than the plant's
# (docs/mpc.md#model-mismatch).
#
#   gainsched simulate examples/cstr_paper/nmpc_mismatch.yaml --controller nmpc_mismatch \
#       --scenario test --noise off
include: setpoint_tracking.yaml
name: cstr_nmpc_mismatch

controllers:
  nmpc_mismatch:
    description: NMPC whose model has a 10 % lower heat-transfer coefficient than the plant
    plugin: nmpc
    settings: {horizon: 20, control_horizon: 5, parameters: {UA: 45000}}
