# The paper's high-operating-point case study with a reactor temperature limit, T <= 385 K
# (docs/constraints.md#respecting-constraints). Why 385 K: without it, noise off on test_high_op,
# the NMPC holds Cb* = 0.88 at T = 387.2 to 387.5 K (the steady state of that setpoint) and the
# static PID runs the reactor to 427 K; on the normal test the hottest is the PID's 368.2 K
# overshoot. So 385 K binds on the high operating point for every controller, the NMPC included
# (no controller can reach Cb* = 0.88 within it), and not on the normal test: who tracks best
# *within* the limit is then a real question there, and a free one here.
#
#   gainsched simulate examples/cstr_paper/constrained.yaml --controller nmpc --scenario test_high_op --noise off
#   gainsched analyze optimal examples/cstr_paper/constrained.yaml --scenario test_high_op
#   gainsched run examples/cstr_paper/constrained.yaml [--budget quick] [--seeds N]
name: cstr_constrained
include: high_operating_point.yaml

loop:
  constraints:
    T: {max: 385}  # K; hard: nmpc holds it with the exact L1 penalty on a slack (docs/mpc.md)

run:
  controllers: [cirl_normal, cirl_extended, static_pid, nmpc, nmpc_preview]
  test_scenarios: [test_high_op, test]
