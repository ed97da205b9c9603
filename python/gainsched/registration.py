"""Gymnasium ids for the shipped case studies: gainsched.register_envs() (docs/python.md).

Each case study has two ids: "gainsched/<Name>-v0" (action="inputs", pure RL) and, where the
experiment has a cirl controller, "gainsched/<Name>-CIRL-v0" (action="pid_gains" through its
loops: control-informed RL). Both observe what that controller's network reads. The episode is
the experiment's simulate: scenario; gymnasium.make(id, scenario="training") picks another, and
every Env argument can be given to make() the same way.
"""

import os
import pathlib

# id name: (experiment file under examples/, the cirl controller or "")
CASE_STUDIES = {
    "CSTR-SetpointTracking": ("cstr_paper/setpoint_tracking.yaml", "cirl"),
    "CSTR-DisturbanceRejection": ("cstr_paper/disturbance_rejection.yaml", "cirl"),
    "SeborgCSTR-SetpointTracking": ("cstr_seborg/setpoint_tracking.yaml", "cirl"),
    "FirstOrder-DeadTime": ("first_order/dead_time.yaml", "cirl"),
    "FourTank-Decentralised": ("four_tank/decentralised_pi.yaml", "cirl"),
    "MultistageExtraction": ("multistage_extraction/raffinate_and_extract.yaml", "cirl"),
    "VanDeVusse": ("van_de_vusse/experiment.yaml", ""),
}


def _examples(examples):
    folder = examples or os.environ.get("GAINSCHED_EXAMPLES") or "examples"
    folder = pathlib.Path(folder).absolute()
    if not (folder / "cstr_paper").is_dir():
        raise FileNotFoundError(
            f"{folder}: not gainsched's examples folder (no cstr_paper/ in it): pass "
            "examples=<the source tree's examples/> or set GAINSCHED_EXAMPLES")
    return folder


def env_ids(examples=None):
    """{id: the Env keyword arguments it stands for} for the shipped case studies, with
    experiment files under `examples` (default: $GAINSCHED_EXAMPLES, else ./examples)."""
    folder = _examples(examples)
    ids = {}
    for name, (file, cirl) in CASE_STUDIES.items():
        experiment = str(folder / file)
        ids[f"gainsched/{name}-v0"] = dict(experiment=experiment, action="inputs", like=cirl)
        if cirl:
            ids[f"gainsched/{name}-CIRL-v0"] = dict(experiment=experiment, action="pid_gains",
                                                     like=cirl)
    return ids


def register_envs(examples=None):
    """Registers env_ids(examples) with Gymnasium (entry point gainsched.env:Env, no time limit:
    the scenario ends the episode) and returns the ids. ImportError without gymnasium."""
    try:
        import gymnasium
    except ImportError as error:
        raise ImportError(f"register_envs() registers with Gymnasium, which is not importable "
                          f"({error}); without it use gainsched.Env(**gainsched.env_ids()[id])"
                          ) from error
    ids = env_ids(examples)
    for env_id, kwargs in ids.items():
        gymnasium.register(id=env_id, entry_point="gainsched.env:Env", kwargs=kwargs,
                           disable_env_checker=False)
    return list(ids)
