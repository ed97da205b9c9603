# The robustness benchmark (docs/performance.md#robustness): a 100-draw evaluation of the static
# PID and the reference's CIRL policy (no training: evaluation alone) on the normal test with the
# plants of examples/cstr_paper/robustness.yaml. scripts/bench-robustness.sh runs all three and
# checks they agree.
#
#   build/bin/gainsched run bench/robustness.yaml --threads 1 --out results/bench-robustness-1
#   build/bin/gainsched run bench/robustness.yaml --threads 2 --out results/bench-robustness-2
#   OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n 2 \
#       build/bin/gainsched run bench/robustness.yaml --threads 1 --out results/bench-robustness-mpi
name: bench_robustness
preset: paper

scenarios:
  test_sampled:
    description: the normal test on a plant drawn per rollout (as examples/cstr_paper/robustness.yaml)
    steps: 119
    setpoints:
      Cb: {blocks: [0.075, 0.45, 0.725], block_steps: 40}
      V: 100
    parameters:
      UA: {uniform: {low: 40000, high: 60000}}
      k0_AB: {relative: 0.1}
      k0_BC: {relative: 0.1}

controllers:
  static_pid:
    description: the static PID of setpoint_tracking.yaml, its configured gains (no training)
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
        - {measured: V, input: Fin, kp: 0.84, tau_i: 1.85, tau_d: 0.08,
           bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
  cirl:
    description: the reference's CIRL policy (cirl_dist0.json, as the micro-benchmarks)
    plugin: cirl
    settings:
      policy: ../examples/cstr_paper/policies/cirl_dist0.json

simulate: {controller: static_pid, scenario: test_sampled}

run:
  controllers: [static_pid, cirl]
  test_scenarios: [test_sampled]
  seeds: 1
  reps: 100
