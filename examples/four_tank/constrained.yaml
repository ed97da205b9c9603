# The quadruple tank with a level limit on upper tank 3, h3 <= 0.44 m (docs/constraints.md#respecting-constraints).
# Why 0.44 m: every setpoint pair of the test needs at most h3 = 0.435 m at steady state (NMPC,
# noise off: 0.4347 m in its second block), so the limit can be met; but on the step of h1 to
# 0.18 m at step 60 both unconstrained controllers overshoot it, noise off on `test`: the static
# PID to 0.4517 m (step 79), the NMPC to 0.4583 m (step 67). An upper tank that overflows is the
# plant's natural limit.
#
#   gainsched simulate examples/four_tank/constrained.yaml --controller nmpc --scenario test --noise off
#   gainsched analyze optimal examples/four_tank/constrained.yaml --scenario test
#   gainsched run examples/four_tank/constrained.yaml [--budget quick] [--seeds N]
name: four_tank_constrained
include: decentralised_pi.yaml

loop:
  constraints:
    h3: {max: 0.44}  # m; hard: nmpc holds it with the exact L1 penalty on a slack (docs/mpc.md)

run:
  controllers: [static_pid, cirl, nmpc]
  optimal_bound: true
