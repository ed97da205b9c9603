# The scaling run of scripts/bench-train.sh: CIRL on the paper's CSTR trained with PSO, where one
# budget changes one factor of the cost (population, noisy returns per evaluation, horizon) from
# the base point (20 particles, 1 return, 120 steps); the horizon is the controller's scenario. The cost should be linear in each:
# evaluations x returns x steps closed-loop steps, at a constant cost per step.
#
#   gainsched train bench/scaling.yaml --controller cirl --budget pop40 --threads 1 --out /tmp/s
#   gainsched train bench/scaling.yaml --controller cirl_h240 --threads 1 --out /tmp/s
name: bench_scaling
preset: paper

scenarios:
  horizon_60:
    description: Cb* = 0.6, V* = 100 for 60 steps
    steps: 60
    setpoints: {Cb: 0.6, V: 100}
  horizon_120:
    description: the same for 120 steps
    steps: 120
    setpoints: {Cb: 0.6, V: 100}
  horizon_240:
    description: the same for 240 steps
    steps: 240
    setpoints: {Cb: 0.6, V: 100}

controllers:
  cirl:
    plugin: cirl
    training:
      optimizer: pso
      # Evaluations: random_candidates + particles x iterations = 51 x particles.
      settings: {random_candidates: 20, particles: 20, iterations: 50, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1]}
      scenarios: [horizon_120]
      episodes: 1
      budgets:
        pop10: {settings: {random_candidates: 10, particles: 10}}
        pop20: {}
        pop40: {settings: {random_candidates: 40, particles: 40}}
        pop80: {settings: {random_candidates: 80, particles: 80}}
        episodes1: {}
        episodes2: {episodes: 2}
        episodes4: {episodes: 4}
        episodes8: {episodes: 8}
  # Budgets cannot change the scenarios, so the horizon points are controllers of their own,
  # trained exactly as cirl's base point.
  cirl_h60:
    plugin: cirl
    training:
      optimizer: pso
      settings: {random_candidates: 20, particles: 20, iterations: 50, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1]}
      scenarios: [horizon_60]
      episodes: 1
  cirl_h240:
    plugin: cirl
    training:
      optimizer: pso
      settings: {random_candidates: 20, particles: 20, iterations: 50, inertia: 0.6,
                 cognitive: 1.0, social: 1.0, initial_range: [-0.1, 0.1]}
      scenarios: [horizon_240]
      episodes: 1
