"""The Minigrid domains of LgTS, registered with Gymnasium when this package is imported.

- ``LgTS-DoorKey-v0``: :class:`~lgts.envs.doorkey.DoorKeyEnv` (two keys, a locked
  door, lava, a goal; the paper's Figure 1a), domain ``doorkey``.
- ``LgTS-DoorKeyDistractors-v0``:
  :class:`~lgts.envs.distractors.DoorKeyDistractorsEnv` (DoorKey plus kitchen items),
  domain ``doorkey_distractors``.
- ``LgTS-SearchRescue-v0``: :class:`~lgts.envs.search_rescue.SearchRescueEnv` (a key,
  a door, an extinguisher, a fire, two survivors), domain ``search_rescue``.

``gymnasium.make(id, **kwargs)`` returns the environment already wrapped in
:class:`~lgts.envs.labelling.LabellingWrapper` (registered as an additional wrapper),
so ``info["propositions"]`` is there on every reset and step. Import ``lgts.envs``
first, or name the module in the id: ``gymnasium.make("lgts.envs:LgTS-DoorKey-v0")``.
:func:`make` does the same and names the nearest id when one is misspelt.

The environment classes load lazily: importing this package imports Gymnasium only,
not Minigrid or pygame.

Examples:
    >>> import gymnasium as gym
    >>> import lgts.envs
    >>> env = gym.make("LgTS-DoorKey-v0", size=7)
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape, env.action_space
    ((7, 7, 3), Discrete(6))
    >>> sorted(info["propositions"])
    ['At(OutsideRoom)']
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from typing import Any

import gymnasium
from gymnasium.envs.registration import WrapperSpec

from lgts._lazy import lazy_attributes

#: The registered domains: id -> (entry point, domain name in ``specs/``).
DOMAINS: dict[str, tuple[str, str]] = {
    "LgTS-DoorKey-v0": ("lgts.envs.doorkey:DoorKeyEnv", "doorkey"),
    "LgTS-DoorKeyDistractors-v0": (
        "lgts.envs.distractors:DoorKeyDistractorsEnv",
        "doorkey_distractors",
    ),
    "LgTS-SearchRescue-v0": ("lgts.envs.search_rescue:SearchRescueEnv", "search_rescue"),
}

#: The ids of the registered domains, in the order above.
ENV_IDS: tuple[str, ...] = tuple(DOMAINS)

_LABELLING = WrapperSpec(
    name="LabellingWrapper", entry_point="lgts.envs.labelling:LabellingWrapper", kwargs={}
)


def _register() -> None:
    for env_id, (entry_point, _) in DOMAINS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(
                id=env_id, entry_point=entry_point, additional_wrappers=(_LABELLING,)
            )


_register()


def make(env_id: str, **kwargs: Any) -> gymnasium.Env:
    """Make a registered environment, labelled when it is an LgTS domain.

    Args:
        env_id: a Gymnasium id, usually one of :data:`ENV_IDS`.
        **kwargs: passed to ``gymnasium.make`` (``size``, ``max_steps``,
            ``render_mode``, ...).

    Returns:
        The environment; for an LgTS domain, wrapped in ``LabellingWrapper``.

    Raises:
        lgts.errors.UnknownNameError: ``env_id`` is not registered.
    """
    if env_id not in gymnasium.registry:
        from lgts.errors import UnknownNameError

        raise UnknownNameError("environment", env_id, ENV_IDS)
    return gymnasium.make(env_id, **kwargs)


def domain_of(env_id: str) -> str:
    """Return the ``specs/`` domain name of an LgTS id (``"LgTS-DoorKey-v0"`` -> ``"doorkey"``).

    Raises:
        lgts.errors.UnknownNameError: ``env_id`` is not an LgTS domain.
    """
    try:
        return DOMAINS[env_id][1]
    except KeyError:
        from lgts.errors import UnknownNameError

        raise UnknownNameError("environment", env_id, ENV_IDS) from None


def non_default_kwargs(env_id: str, kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """``kwargs`` without the keywords that equal the LgTS domain's own defaults.

    Two runs made with ``size=10`` and with no keywords ran the same environment; this
    is what tells them apart or not (``lgts report`` groups runs by it). An id that is
    not an LgTS domain keeps every keyword.

    Examples:
        >>> non_default_kwargs("LgTS-DoorKey-v0", {"size": 10, "max_steps": 50})
        {'max_steps': 50}
    """
    if env_id not in DOMAINS:
        return dict(kwargs)
    defaults = _default_kwargs(env_id)
    return {key: value for key, value in kwargs.items()
            if key not in defaults or defaults[key] != value}


@functools.cache
def _default_kwargs(env_id: str) -> dict[str, Any]:
    """The keywords an LgTS domain's constructor has defaults for, with those defaults."""
    import importlib
    import inspect

    module, _, name = DOMAINS[env_id][0].partition(":")
    parameters = inspect.signature(getattr(importlib.import_module(module), name)).parameters
    return {key: p.default for key, p in parameters.items()
            if p.default is not inspect.Parameter.empty}


_LAZY = {
    "DoorKeyEnv": "lgts.envs.doorkey",
    "FullyObservedMiniGridEnv": "lgts.envs.doorkey",
    "DoorKeyDistractorsEnv": "lgts.envs.distractors",
    "SearchRescueEnv": "lgts.envs.search_rescue",
    "LabellingWrapper": "lgts.envs.labelling",
    "EdgeTaskEnv": "lgts.envs.edge_task",
    "InteractionCounter": "lgts.envs.edge_task",
    "TaskEnv": "lgts.envs.task_env",
    "label_trace": "lgts.envs.labelling",
}

__all__, __getattr__, __dir__ = lazy_attributes(
    __name__, _LAZY, ["DOMAINS", "ENV_IDS", "domain_of", "make", "non_default_kwargs"]
)
