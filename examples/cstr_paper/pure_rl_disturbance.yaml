# The reference's pure RL policy (the network sets Tc and Fin directly) on the disturbance test.
#   gainsched simulate examples/cstr_paper/pure_rl_disturbance.yaml --noise off
# prints a total cost of 1.76249 (the reference's 1.7624895681).
name: cstr_pure_rl_disturbance
preset: paper  # the paper's CSTR, scenarios and pure RL network (core/presets/paper.yaml)

controllers:
  rl_dist:
    description: the authors' pure RL policy from the disturbance training (rl_dist.json)
    plugin: mlp
    settings:
      policy: policies/rl_dist.json

simulate:
  controller: rl_dist
  scenario: test_disturbance
  seed: 1
