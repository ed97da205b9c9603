"""The cost of a step from Python (docs/performance.md, "From Python"): gainsched.Env.step per
call, gainsched.VectorEnv per environment-step, the C++ loop alone, and a pure-Python model of
the same CSTR step (the reference's kind of environment), in CPU time.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_env_step.py [--episodes 20]

Every figure is a CIRL step of the paper's disturbance test scenario (PID gains as the action,
the 15 features as the observation, noise on): the action is fixed at zeros (mid-range gains), so
no network runs in any of them and only the environment is timed.
"""

import argparse
import math
import pathlib
import time

import numpy as np

import gainsched

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXPERIMENT = ROOT / "examples" / "cstr_paper" / "cirl_disturbance.yaml"
SCENARIO = "test_disturbance"
OPTIONS = dict(scenario=SCENARIO, action="pid_gains", like="cirl_dist")


def cpu(function):
    started = time.process_time()
    count = function()
    return (time.process_time() - started) / count


def env_steps(env, episodes):
    action = np.zeros(env.action_space.shape)
    steps = 0
    for episode in range(episodes):
        env.reset(seed=episode)
        terminated = False
        while not terminated:
            _, _, terminated, _, _ = env.step(action)
            steps += 1
    return steps


def vector_steps(env, episodes):
    actions = np.zeros(env.action_space.shape)
    for episode in range(episodes):
        env.reset(seed=episode)
        for _ in range(env.steps_per_episode):
            env.step(actions)
    return episodes * env.steps_per_episode * env.num_envs


# The CSTR (plants/cstr/cstr.cpp) and one control interval in plain Python: the right-hand side,
# an adaptive Dormand-Prince 5(4) at rtol = atol = 1.5e-8 (the paper preset's dp45), the
# velocity-form PID of the two loops and the quadratic cost. SciPy's LSODA, which the reference
# calls, is not installed here; this is what a Python environment costs without it.
P = dict(Tf=350.0, Fout=100.0, rho=1000.0, Cp=0.239, UA=5e4, dH_AB=5e3, E_AB=8750.0, k0_AB=7.2e10,
         dH_BC=4e3, E_BC=10750.0, k0_BC=8.2e10)


def cstr(x, tc, fin, caf):
    ca, cb, cc, t, v = x
    r_ab = P["k0_AB"] * math.exp(-P["E_AB"] / t) * ca
    r_bc = P["k0_BC"] * math.exp(-P["E_BC"] / t) * cb
    rho_cp = P["rho"] * P["Cp"]
    return [
        (fin * caf - P["Fout"] * ca) / v - r_ab,
        r_ab - r_bc - P["Fout"] * cb / v,
        r_bc - P["Fout"] * cc / v,
        fin / v * (P["Tf"] - t) + P["dH_AB"] / rho_cp * r_ab + P["dH_BC"] / rho_cp * r_bc
        + P["UA"] / (v * rho_cp) * (tc - t),
        fin - P["Fout"],
    ]


A = [[], [1 / 5], [3 / 40, 9 / 40], [44 / 45, -56 / 15, 32 / 9],
     [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
     [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
     [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]]
B5 = [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0]
B4 = [5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40]


def integrate(x, dt, u, caf, tol=1.5e-8):
    t, h = 0.0, dt / 10
    while t < dt:
        h = min(h, dt - t)
        k = []
        for stage in range(7):
            xs = [x[i] + h * sum(A[stage][j] * k[j][i] for j in range(stage)) for i in range(5)]
            k.append(cstr(xs, u[0], u[1], caf))
        x5 = [x[i] + h * sum(B5[j] * k[j][i] for j in range(7)) for i in range(5)]
        x4 = [x[i] + h * sum(B4[j] * k[j][i] for j in range(7)) for i in range(5)]
        error = max(abs(x5[i] - x4[i]) / (tol + tol * max(abs(x[i]), abs(x5[i]))) for i in range(5))
        if error <= 1.0:
            t, x = t + h, x5
        h *= min(5.0, max(0.2, 0.9 * error ** -0.2 if error > 0 else 5.0))
    return x


def python_steps(episodes, steps=119, dt=100 / 119):
    gains = [(10.0, 10.0, 5.0), (0.5, 1.0, 0.5)]  # mid-range gains, as the zero action
    for _ in range(episodes):
        x, u = [0.8, 0.0, 0.0, 327.0, 102.0], [302.0, 100.0]
        errors = [[0.0, 0.0], [0.0, 0.0]]
        cost = 0.0
        for k in range(steps):
            setpoint = (0.8, 100.0)
            previous = list(u)
            for loop, (measured, kp_ti_td) in enumerate(zip((1, 4), gains)):
                kp, ti, td = kp_ti_td
                e = setpoint[loop] - x[measured]
                e1, e2 = errors[loop]
                u[loop] += kp * (e - e1) + kp / (ti + 1e-6) * e * dt - kp * td * (e - 2 * e1 + e2) / dt
                errors[loop] = [e, e1]
            u = [min(max(u[0], 290.0), 450.0), min(max(u[1], 99.0), 105.0)]
            cost += sum((a - b) ** 2 for a, b in zip(u, previous)) + (setpoint[0] - x[1]) ** 2
            x = integrate(x, dt, u, 1.0)
    return episodes * steps


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=50)
    parser.add_argument("--batch", type=int, default=64)
    args = parser.parse_args()
    experiment = gainsched.Experiment(EXPERIMENT)
    env = gainsched.Env(experiment, **OPTIONS)
    vector = gainsched.VectorEnv(experiment, args.batch, **OPTIONS)
    zeros = np.zeros(6)
    loop = cpu(lambda: sum(experiment.simulate(lambda o: zeros, seed=s, **OPTIONS)["steps"]
                           for s in range(max(1, args.episodes // 5))))
    rows = [
        ("Env.step, per call", cpu(lambda: env_steps(env, args.episodes))),
        (f"VectorEnv.step ({args.batch} envs), per env-step",
         cpu(lambda: vector_steps(vector, max(1, args.episodes // 8)))),
        ("simulate with a Python policy, per step", loop),
        ("pure-Python CSTR step (dp45 in Python)", cpu(lambda: python_steps(max(1, args.episodes // 4)))),
    ]
    reference = rows[-1][1]
    for label, seconds in rows:
        print(f"{label:<48} {seconds * 1e6:9.2f} us   {reference / seconds:7.1f}x the pure-Python step")


if __name__ == "__main__":
    main()
