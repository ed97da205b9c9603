# The paper's CSTR case study (Bloor et al., "Control-Informed Reinforcement Learning for Chemical
# Processes") as the authors' code behaves. Every quirk of that code that is not a sensible
# general default lives here, named, and nowhere else:
#   - the noisy measurement replaces the state the plant continues from (loop.noise.enters_state);
#   - policies see the setpoint one step late, and its two older copies three and four steps
#     late (loop.setpoint_lag: [1, 3, 4]);
#   - every controller applies [302, 99] for the first two steps, during which the measurement
#     history is not shifted: its older slots repeat the latest measurement (loop.warmup);
#   - test rollouts last 119 steps of a 120-step schedule (scenarios.test*.steps);
#   - the PID layer subtracts its derivative term, adds 1e-6 to tau_i, and its tunable parameters
#     are gains normalised to [-1, 1] within per-loop bounds (controller_defaults.pid).
# An experiment file says `preset: paper` and overrides any of this.
description: CSTR A -> B -> C, Cb paired with Tc and V with Fin, as in the authors' reference code
plant:
  plugin: cstr
# dp45 (hand-written Dormand-Prince) at the reference's own tolerance is the fastest setting
# that keeps every golden test green: 3.7e-7 from the reference's open-loop states, about the
# reference's own error (see docs/performance.md, which also has every other method's figures).
integrator:
  method: dp45
  rtol: 1.5e-8
  atol: 1.5e-8
loop:
  dt: 0.8403361344537815  # 100/119: the reference spaces 120 points over [0, 100]
  controlled: [Cb, V]
  cost:
    setpoint_error: {Cb: 1.0, V: 0.1}
    input_change: {Tc: 0.0005, Fin: 0.005}
  noise:
    distribution: uniform
    scale: {Ca: 0.001, Cb: 0.001, Cc: 0.001, T: 0.1, V: 0.01}
    enters_state: true
  warmup:
    steps: 2
    inputs: {Tc: 302, Fin: 99}
    repeat_history: true
  setpoint_lag: [1, 3, 4]
  # The noise enters the state and pushes Cb and Cc (which start at 0) below zero.
  check_state_ranges: false
scenarios:
  training:
    description: the normal training scenario, nine setpoints over three sub-episodes
    steps: 120
    setpoints: {V: 100}
    sub_episodes:
      - setpoints: {Cb: {blocks: [0.7, 0.75, 0.86], block_steps: 40}}
      - setpoints: {Cb: {blocks: [0.1, 0.2, 0.3], block_steps: 40}}
      - setpoints: {Cb: {blocks: [0.4, 0.5, 0.6], block_steps: 40}}
  training_extended:
    description: the extended ("high operating point") training scenario
    steps: 120
    setpoints: {V: 100}
    sub_episodes:
      - setpoints: {Cb: {blocks: [0.5, 0.9, 0.9], block_steps: 40}}
      - setpoints: {Cb: {blocks: [0.1, 0.2, 0.3], block_steps: 40}}
      - setpoints: {Cb: {blocks: [0.4, 0.5, 0.6], block_steps: 40}}
  test:
    description: the normal test scenario (119-step rollout, as the reference)
    steps: 119
    setpoints:
      Cb: {blocks: [0.075, 0.45, 0.725], block_steps: 40}
      V: 100
  test_high_op:
    description: the high operating point test scenario
    steps: 119
    setpoints:
      Cb: {blocks: [0.45, 0.88, 0.88], block_steps: 40}
      V: 100
  training_disturbance:
    description: Cb* = 0.4 while Caf steps up at step 71, three magnitudes
    steps: 120
    setpoints: {Cb: 0.4, V: 100}
    sub_episodes:
      - disturbances: {Caf: {steps: [0, 71], values: [1.0, 1.7]}}
      - disturbances: {Caf: {steps: [0, 71], values: [1.0, 1.6]}}
      - disturbances: {Caf: {steps: [0, 71], values: [1.0, 1.9]}}
  test_disturbance:
    description: Cb* = 0.4 while Caf steps from 1 to 1.75 at step 71
    steps: 119
    setpoints: {Cb: 0.4, V: 100}
    disturbances: {Caf: {steps: [0, 71], values: [1.0, 1.75]}}
controller_defaults:
  pid:
    derivative_sign: -1
    tau_i_offset: 1.0e-6
    parameterisation: normalised
  # CIRL as the reference: its 15-value observation, a 15 -> 16 -> 16 -> 6 network whose tanh
  # outputs become the six gains within the bounds of its action space, and its PID layer.
  cirl:
    observation:
      history: 3
      measurements: {Cb: [0, 1], T: [350, 390], V: [90, 102]}
      setpoints: {Cb: [0, 1], V: [99, 101]}
    network: {hidden: [16, 16], activation: relu, output_activation: tanh}
    form: velocity
    derivative_sign: -1
    tau_i_offset: 1.0e-6
    loops:
      - {measured: Cb, input: Tc, bounds: {kp: [-5, 25], tau_i: [0, 20], tau_d: [0.01, 10]}}
      - {measured: V, input: Fin, bounds: {kp: [0, 1], tau_i: [0, 2], tau_d: [0.01, 1]}}
  # Pure RL as the reference: the same observation, a 15 -> 128 -> 128 -> 2 network whose tanh
  # outputs become Tc in [290, 400] and Fin in [99, 105].
  mlp:
    observation:
      history: 3
      measurements: {Cb: [0, 1], T: [350, 390], V: [90, 102]}
      setpoints: {Cb: [0, 1], V: [99, 101]}
    network: {hidden: [128, 128], activation: relu, output_activation: tanh}
    inputs: {Tc: [290, 400], Fin: [99, 105]}
# `gainsched analyze steady-state|rga`: the operating space (steady Cb, Ca, T against Tc at
# Fin = Fout = 100, so V stays at its initial 100) and the RGA of the paper's appendix, ordered
# like it: outputs (Cb, V), inputs (Fin, Tc). V integrates (dV/dt = Fin - Fout) and has no
# steady-state gain, so the gains are the responses 10 time units after a step of each input.
# CVODE's BDF settles to residuals near 1e-14 where dopri5 hovers around 1e-9 at high Tc.
analysis:
  steady_state:
    sweep: {Tc: [290, 450, 161]}
    inputs: {Fin: 100}
    initial_state: {V: 100}
    outputs: [Cb, Ca, T]
    integrator: {method: cvode_bdf}
  rga:
    inputs: {Fin: 100, Tc: 302}
    outputs: [Cb, V]
    initial_state: {V: 100}
    horizon: 10
    integrator: {method: cvode_bdf}
