# The reference's CIRL policy trained on the disturbance scenario, on its disturbance test.
#   gainsched simulate examples/cstr_paper/cirl_disturbance.yaml --noise off
# prints a total cost of 1.37774 (the reference's 1.3777378406).
name: cstr_cirl_disturbance
preset: paper  # the paper's CSTR, scenarios, CIRL network and PID layer (core/presets/paper.yaml)

controllers:
  cirl_dist:
    description: the authors' CIRL policy from the disturbance training (cirl_dist0.json)
    plugin: cirl
    settings:
      policy: policies/cirl_dist0.json
  cirl_highop:
    description: the authors' CIRL policy from the extended ("high op") training
    plugin: cirl
    settings:
      policy: policies/cirl_highop0.json

simulate:
  controller: cirl_dist
  scenario: test_disturbance
  seed: 1
