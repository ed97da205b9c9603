# Gain scheduling designed from the model (docs/gain-scheduling.md) on the paper's CSTR, next to
# the paper's three controllers of setpoint_tracking.yaml: a SIMC gain table written by
#
#   gainsched design examples/cstr_paper/setpoint_tracking.yaml --controller static_pid \
#       --schedule-on Cb --grid 0.1:0.85:6 --at V=100 --out results/design-cstr
#
# (pasted below from results/design-cstr/controller.yaml), and the same table with its 36 entries
# tuned by differential evolution, started from the design (training.start: configured).
#
#   gainsched run examples/cstr_paper/gain_schedule.yaml --budget quick
include: setpoint_tracking.yaml
name: cstr_gain_schedule
controllers:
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
  trained_table:
    description: the designed table's 36 entries tuned by differential evolution, started from the design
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
    training:
      optimizer: de
      start: configured  # the designed table is a member of DE's first population
      settings: {popsize: 2, mutation: [0.5, 1.0], recombination: 0.7, maxiter: 40, tol: 0}
      scenarios: [training]
      episodes: 3
      budgets:
        quick: {settings: {maxiter: 3}, episodes: 1}
  cirl_cloned:
    description: CIRL whose network starts as a clone of the designed table (behavioural cloning), then trained as cirl
    plugin: cirl
    settings:
      # The paper's network and observation (the preset's), with the designed table's gain
      # bounds, so that the network can output the gains it is cloned from.
      loops:
        - {measured: Cb, input: Tc, bounds: {kp: [-5, 140], tau_i: [0, 20], tau_d: [0, 10]}}
        - {measured: V, input: Fin, bounds: {kp: [0, 1.2], tau_i: [0, 3.4], tau_d: [0, 1]}}
    training:
      optimizer: pso
      start: cloned  # the cloned network is the first of PSO's random candidates
      teacher: designed_simc_pi
      cloning: {iterations: 2000, learning_rate: 0.01}
      settings: {random_candidates: 30, particles: 30, iterations: 150, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1],
                 initial_velocity: [-0.2, 0.2]}
      scenarios: [training]
      episodes: 3
      evaluations: 4530
      budgets:
        quick: {settings: {iterations: 10}, evaluations: 330, episodes: 1}
        # The cloned start alone (one evaluation), with the full training's clone and fit error.
        clone: {settings: {random_candidates: 1, particles: 1, iterations: 1}, evaluations: 1}

simulate:
  controller: designed_simc_pi
run:
  controllers: [designed_simc_pi, trained_table]
  test_scenarios: [test, test_high_op]
