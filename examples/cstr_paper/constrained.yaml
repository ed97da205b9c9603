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

# Constraint-aware training (docs/constraints.md#training): the same CIRL, static PID and pure RL, their
# training cost raised by 1 per K min of T above 385 K. Unpenalised, the static PID crosses the
# limit on the training scenario for 24 steps, 53.1 K min (noise off), against a cost of 6.21:
# a weight of 1 makes crossing cost more than tracking gains.
controllers:
  cirl_normal_penalised:
    description: cirl_normal, trained with the constraint penalty
    plugin: cirl
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 150, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1],
                 initial_velocity: [-0.2, 0.2]}
      scenarios: [training]
      episodes: 3
      evaluations: 4530
      constraint_penalty: {weight: 1.0, form: linear}
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}
  static_pid_penalised:
    description: static_pid, tuned with the constraint penalty
    plugin: pid
    settings:
      loops:
        - {measured: Cb, input: Tc, kp: 3.09, tau_i: 0.034, tau_d: 0.83,
           bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
        - {measured: V, input: Fin, kp: 0.84, tau_i: 1.85, tau_d: 0.08,
           bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
    training:
      optimizer: de
      settings: {popsize: 15, mutation: [0.5, 1.0], recombination: 0.7, maxiter: 150, tol: 0}
      scenarios: [training]
      episodes: 3
      constraint_penalty: {weight: 1.0, form: linear}
      budgets:
        quick: {settings: {maxiter: 5}, episodes: 1}
  pure_rl:
    description: pure RL, a network that outputs Tc and Fin directly (the paper preset's network)
    plugin: mlp
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 150, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1],
                 initial_velocity: [-0.2, 0.2]}
      scenarios: [training]
      episodes: 3
      evaluations: 4530
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}
  pure_rl_penalised:
    description: pure_rl, trained with the constraint penalty
    plugin: mlp
    training:
      optimizer: pso
      settings: {random_candidates: 30, particles: 30, iterations: 150, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1],
                 initial_velocity: [-0.2, 0.2]}
      scenarios: [training]
      episodes: 3
      evaluations: 4530
      constraint_penalty: {weight: 1.0, form: linear}
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}
  # The SIMC gain table of gain_schedule.yaml, designed from the model (docs/gain-scheduling.md):
  # it is not trained, so it has no penalised twin; its breakpoints end at Cb = 0.85.
  designed_simc_pi:
    description: simc-pi gain table on Cb, designed from the model by gainsched design (pairing and conventions of 'static_pid')
    plugin: gain_table
    settings:
      schedule_on: {setpoint: Cb}
      breakpoints: [0.1, 0.25, 0.4, 0.55, 0.7, 0.85]
      form: velocity
      parameterisation: normalised
      derivative_sign: -1
      tau_i_offset: 1e-06
      loops:
        - measured: Cb
          input: Tc
          bounds: {kp: [-5, 137.94523581478055], tau_i: [0, 20], tau_d: [0, 10]}
          table:
            kp: [137.94523581478055, 60.00331187273611, 41.70018938986827, 36.27400074762833, 39.52970673188847, 82.13896912046583]
            tau_i: [1.025794892502297, 0.8891886299165915, 0.7445586115930712, 0.5995727948146051, 0.4520544463837706, 0.13726403594196504]
            tau_d: [0, 0, 0, 0, 0, 0]
        - measured: V
          input: Fin
          bounds: {kp: [0, 1.1900000000001583], tau_i: [0, 3.361343537815183], tau_d: [0, 1]}
          table:
            kp: [1.1899999999998918, 1.189999999999896, 1.1899999999999045, 1.1899999999999116, 1.1899999999999453, 1.1900000000001583]
            tau_i: [3.3613435378151544, 3.3613435378151544, 3.3613435378151544, 3.361343537815183, 3.361343537815183, 3.3613435378151544]
            tau_d: [0, 0, 0, 0, 0, 0]

run:
  controllers: [cirl_normal, cirl_normal_penalised, cirl_extended, static_pid,
                static_pid_penalised, pure_rl, pure_rl_penalised, designed_simc_pi, nmpc,
                nmpc_preview]
  test_scenarios: [test_high_op, test]
