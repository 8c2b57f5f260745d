"""Checks of a training run's settings, made before anything is built or written.

:class:`~lgts.rl.rundir.RunConfig` calls :func:`check_run_settings` when it is built,
and :class:`~lgts.rl.run.TrainingRun` calls :func:`check_env`, so a bad ``--env``,
``--env-kwargs``, ``--ppo`` or count is refused before a run
directory exists, and a hand-edited ``run.json`` is refused on ``--resume`` with the
same words. Imports neither torch nor stable-baselines3 (nor Minigrid).

Examples:
    >>> check_ppo_kwargs({"n_epochs": 10, "learning_rate": 3e-4})
    >>> check_ppo_kwargs({"n_epoch": 10})
    Traceback (most recent call last):
    ...
    lgts.errors.UnknownNameError: --ppo: unknown PPO setting 'n_epoch'; did you mean 'n_epochs'?
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from lgts.errors import InputError, UnknownNameError
from lgts.validate import MAX_SEED, check_float, check_int

#: The largest grid size of an environment (observations grow with its square).
MAX_SIZE = 64
#: The most torch threads and environment copies per edge.
MAX_THREADS = 256
MAX_N_ENVS = 256
#: The largest step counts (an episode's horizon, a teacher step, a window).
MAX_STEPS = 10**7

_Check = Callable[[str, Any], Any]


def _int(low: int, high: int) -> _Check:
    return lambda name, value: check_int(name, value, low=low, high=high)


def _float(low: float, high: float, *, low_open: bool = False) -> _Check:
    return lambda name, value: check_float(name, value, low=low, high=high, low_open=low_open)


def _optional(check: _Check) -> _Check:
    return lambda name, value: None if value is None else check(name, value)


def _bool(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise InputError(f"{name} must be true or false, got {value!r}")
    return value


def _net_arch(name: str, value: Any) -> Any:
    layers = value
    if isinstance(value, dict):
        for key, item in value.items():
            if key not in ("pi", "vf"):
                raise UnknownNameError("net_arch key", key, ("pi", "vf"), where=name)
            _net_arch(f"{name}.{key}", item)
        return value
    if not isinstance(layers, list):
        raise InputError(f"{name} must be a list of layer widths, got {value!r}")
    for width in layers:
        check_int(f"{name} layer width", width, low=1, high=4096)
    return value


_FEATURES = {"features_dim": _int(1, 4096), "hidden": _int(1, 4096), "kernel_size": _int(1, 8)}


def _check_table(where: str, table: Any, checks: Mapping[str, _Check], kind: str,
                 shape: str, sep: str = ".") -> None:
    """Check every ``key: value`` of ``table`` with its check in ``checks``.

    Args:
        where: the flag or setting, for the messages.
        table: the mapping given.
        checks: each key's check.
        kind: what a key is ("PPO setting"), for the unknown-key message.
        shape: what ``table`` must be ("a table of keywords"), for the message.
        sep: what joins ``where`` and a key in a value's message.

    Raises:
        UnknownNameError: a key not in ``checks`` (with the nearest one).
        InputError: ``table`` is not a mapping, or a value fails its check.
    """
    if not isinstance(table, Mapping):
        raise InputError(f"{where} must be {shape}, got {table!r}")
    for key, value in table.items():
        check = checks.get(key)
        if check is None:
            raise UnknownNameError(kind, key, checks, where=where)
        check(f"{where}{sep}{key}", value)


def _features_kwargs(name: str, value: Any) -> Any:
    _check_table(name, value, _FEATURES, "features setting", "a table")
    return value


_POLICY = {"net_arch": _net_arch, "ortho_init": _bool, "features_extractor_kwargs":
           _features_kwargs}


def _policy_kwargs(name: str, value: Any) -> Any:
    _check_table(name, value, _POLICY, "policy setting", "a table (JSON object)")
    return value


#: The PPO settings ``--ppo`` may give, each with its check (type and range).
PPO_CHECKS: dict[str, _Check] = {
    "learning_rate": _float(0, 1, low_open=True),
    "n_steps": _int(2, MAX_STEPS),
    "batch_size": _int(2, MAX_STEPS),
    "n_epochs": _int(1, 1000),
    "gamma": _float(0, 1),
    "gae_lambda": _float(0, 1),
    "clip_range": _float(0, 10, low_open=True),
    "clip_range_vf": _optional(_float(0, 10, low_open=True)),
    "normalize_advantage": _bool,
    "ent_coef": _float(0, 1000),
    "vf_coef": _float(0, 1000),
    "max_grad_norm": _float(0, 1e6, low_open=True),
    "use_sde": _bool,
    "sde_sample_freq": _int(-1, MAX_STEPS),
    "target_kl": _optional(_float(0, 1000, low_open=True)),
    "stats_window_size": _int(1, MAX_STEPS),
    "policy_kwargs": _policy_kwargs,
}

#: The environment keywords ``--env-kwargs`` may give, each with its check.
ENV_CHECKS: dict[str, _Check] = {
    "size": _int(1, MAX_SIZE),
    "max_steps": _optional(_int(1, MAX_STEPS)),
    "num_distractors": _int(0, 100),  # LgTS-DoorKeyDistractors-v0 only
}


#: The run settings :func:`check_run_settings` bounds, each with its check.
RUN_CHECKS: dict[str, _Check] = {
    "threads": _optional(_int(1, MAX_THREADS)),
    "n_envs": _int(1, MAX_N_ENVS),
    "horizon": _int(1, MAX_STEPS),
    "window": _int(1, MAX_STEPS),
    "interactions_per_step": _int(1, MAX_STEPS),
    "checkpoint_every": _int(1, MAX_STEPS),
    "eval_episodes": _int(0, MAX_STEPS),
    "seed": _int(0, MAX_SEED),
    "eval_deterministic": _bool,
}


def check_ppo_kwargs(ppo_kwargs: Mapping[str, Any], where: str = "--ppo") -> None:
    """Refuse an unknown PPO setting or a value of the wrong type or range.

    Raises:
        UnknownNameError: a key that is not a PPO setting (with the nearest one).
        InputError: a value of the wrong type or out of range (quoted).
    """
    _check_table(where, ppo_kwargs, PPO_CHECKS, "PPO setting", "a table of PPO settings", " ")


def check_env(env_id: Any, env_kwargs: Mapping[str, Any], where: str = "--env-kwargs",
              env_where: str = "--env") -> None:
    """Refuse an environment that is not an LgTS domain, or keywords it does not take.

    Training needs the labelled environments of :data:`lgts.envs.ENV_IDS` (a Gymnasium
    id such as ``CartPole-v1`` has no propositions to learn edges from); they take
    ``size`` (up to :data:`MAX_SIZE`), ``max_steps`` and (the distractors domain)
    ``num_distractors``. A size below the domain's
    minimum is refused when the environment is made. ``where`` and ``env_where`` name
    where the keywords and the id came from in the errors.

    Raises:
        UnknownNameError: an unknown environment or keyword (with the nearest one).
        InputError: a keyword's value of the wrong type or out of range.
    """
    import lgts.envs

    if not isinstance(env_id, str) or env_id not in lgts.envs.ENV_IDS:
        raise UnknownNameError("LgTS environment", str(env_id), lgts.envs.ENV_IDS,
                               where=env_where)
    check_env_kwargs(env_kwargs, where, f"keyword of {env_id}")


def check_env_kwargs(env_kwargs: Mapping[str, Any], where: str = "--env-kwargs",
                     kind: str = "environment keyword") -> None:
    """Refuse environment keywords the LgTS environments do not take (see :func:`check_env`).

    Raises:
        UnknownNameError: an unknown keyword (with the nearest one).
        InputError: a value of the wrong type or out of range.
    """
    _check_table(where, env_kwargs, ENV_CHECKS, kind, "a table of keywords", " ")


def check_run_settings(config: Any) -> None:
    """Check what :class:`~lgts.rl.rundir.RunConfig` does not: names, types and bounds.

    The environment id itself is checked by :func:`check_env` when a run is built
    (settings may name a placeholder environment before one is chosen).

    Raises:
        InputError: a setting is unknown, of the wrong type or out of range.
    """
    check_env_kwargs(config.env_kwargs)
    check_ppo_kwargs(config.ppo_kwargs)
    if not isinstance(config.env, str) or not config.env:
        raise InputError(f"env must be an environment id, got {config.env!r}")
    if not isinstance(config.graph, str) or not config.graph:
        raise InputError(f"graph must be a file name, got {config.graph!r}")
    for name, check in RUN_CHECKS.items():
        check(name, getattr(config, name))


def make_checked_env(make: Callable[[], Any], env_id: str, env_kwargs: Mapping[str, Any]) -> Any:
    """``make()``, with the environment's own refusal turned into an error naming the flag.

    Raises:
        InputError: the environment refused its keywords (a size below its minimum).
    """
    try:
        return make()
    except (TypeError, ValueError) as err:
        shown = " ".join(f"{k}={v!r}" for k, v in env_kwargs.items()) or "(none)"
        message = str(err).split("\n")[0]
        raise InputError(f"--env {env_id} --env-kwargs {shown}: {message}") from None


__all__ = ["ENV_CHECKS", "MAX_N_ENVS", "MAX_SIZE", "MAX_THREADS", "PPO_CHECKS", "RUN_CHECKS",
           "check_env",
           "check_env_kwargs", "check_ppo_kwargs", "check_run_settings", "make_checked_env"]
