"""The PPO student: one stable-baselines3 PPO policy per edge, trained on its edge task.

:class:`PPOStudent` implements the teacher's :class:`~lgts.curriculum.Student`
protocol. Each edge gets its own PPO model over a ``DummyVecEnv`` of ``n_envs``
:class:`~lgts.envs.edge_task.EdgeTaskEnv` copies (the paper's appendix: Adam, learning
rate 1e-3, clip 0.2, GAE lambda 0.95, entropy coefficient 0.001, gamma 0.99; the
features extractor :class:`~lgts.rl.features.GridCNN`). Every environment of every edge
shares one :class:`~lgts.envs.edge_task.InteractionCounter`, so the interactions a
``train`` call reports include the steps spent chaining to the edge's source.

Training an edge for ``x`` interactions is ``model.learn(x, reset_num_timesteps=False)``:
PPO collects whole rollouts of ``n_steps * n_envs`` steps (1024 by default), so a call
spends at least one rollout, plus the chaining steps of the resets in it.

The success rate and the average return a ``train`` call reports are those of a
moving window of the edge's last ``window`` episodes (default 100), kept across calls:
the teacher's convergence test (success rate >= eta, return changed by less than mu)
then reads an estimate of 100 episodes (standard error about 0.03 near 0.9) rather
than of the few dozen episodes one call finishes, and needs the rate to hold over
them. No extra evaluation episodes are run, so no interaction goes uncounted.

The teacher tells the student which edges it has learned through
:meth:`PPOStudent.observe` (a teacher callback): those edges' policies become the chain
policies that drive later edges' resets to their sources.
"""

from __future__ import annotations

import base64
import io
import os
import pickle
import random
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.preprocessing import is_image_space, preprocess_obs
from stable_baselines3.common.vec_env import DummyVecEnv

if TYPE_CHECKING:
    from torch.distributions import Categorical

from lgts.curriculum.student import StudentReport, window_stats
from lgts.envs.edge_task import (
    DEFAULT_CHAIN_ATTEMPTS,
    DEFAULT_HORIZON,
    EdgeTaskEnv,
    InteractionCounter,
    chain_path,
)
from lgts.errors import InputError
from lgts.graphs.subgoal import Edge, SubgoalGraph, edge_name
from lgts.io import atomic_write
from lgts.rl.features import GridCNN
from lgts.rl.integrity import digest, read_checked, reading, unpickle
from lgts.validate import check_int

#: PPO settings of the LgTS paper's appendix (learning rate, clip, GAE lambda, entropy,
#: gamma) and ours (rollout length, batch size, epochs, value and gradient terms, and
#: advantages left unnormalised: the edge rewards lie in [0, 1] already, and with
#: SB3's per-batch normalisation a rollout without any reward turns value noise into
#: full-size updates. Measured on DoorKey size 10, Unlocked(Door) -> At(Green_Goal):
#: with normalisation the policy's entropy decayed to 0.7 nats before any success in
#: one seed (toggling the door 82% of the time, no success in 250,000 interactions)
#: and collapsed from 1.0 to 0.0 success after converging in another; without it,
#: neither happened).
DEFAULT_PPO_KWARGS: dict[str, Any] = {
    "learning_rate": 1e-3,
    "n_steps": 128,
    "batch_size": 256,
    "n_epochs": 4,
    "gamma": 0.99,
    "gae_lambda": 0.95,
    "clip_range": 0.2,
    "ent_coef": 0.001,
    "vf_coef": 0.5,
    "max_grad_norm": 0.5,
    "normalize_advantage": False,
}
#: The policy network: GridCNN features, linear policy and value heads on them.
DEFAULT_POLICY_KWARGS: dict[str, Any] = {
    "features_extractor_class": GridCNN,
    "normalize_images": False,
    "net_arch": [],
}
#: Keys of ``ppo_kwargs`` the student sets itself.
RESERVED_PPO_KEYS = ("env", "seed", "device", "_init_setup_model")
#: The ``format`` tag of :meth:`PPOStudent.state_dict`.
STATE_FORMAT = "lgts.ppo-student/1"


def ppo_settings(ppo_kwargs: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The PPO keywords: the defaults updated by ``ppo_kwargs`` (``policy_kwargs`` merged).

    Raises:
        InputError: ``ppo_kwargs`` sets a key the student owns (``env``, ``seed``, ...).

    Examples:
        >>> ppo_settings({"n_epochs": 10})["n_epochs"], ppo_settings()["learning_rate"]
        (10, 0.001)
    """
    settings = dict(DEFAULT_PPO_KWARGS)
    settings["policy"] = "CnnPolicy"
    settings["policy_kwargs"] = dict(DEFAULT_POLICY_KWARGS)
    for key, value in (ppo_kwargs or {}).items():
        if key in RESERVED_PPO_KEYS:
            raise InputError(f"ppo_kwargs may not set {key!r}: the student sets it")
        if key == "policy_kwargs":
            settings["policy_kwargs"].update(value or {})
        else:
            settings[key] = value
    return settings


def build_ppo(env: Any, *, seed: int, ppo_kwargs: Mapping[str, Any] | None = None,
              device: str = "cpu") -> PPO:
    """The PPO model of every approach: :func:`ppo_settings` (GridCNN features) on ``env``.

    LgTS and AgTS (one model per edge) and LFS, AgRS, LgRS and TSCL (one model) all
    build their models here, so they share one configuration.

    Args:
        env: the (vectorised) environment.
        seed: the model's seed (SB3 seeds the environment's resets with it too).
        ppo_kwargs: overrides of :data:`DEFAULT_PPO_KWARGS`, as for :func:`ppo_settings`.
        device: the torch device.
    """
    settings = ppo_settings(ppo_kwargs)
    policy = settings.pop("policy")
    model = PPO(policy, env, seed=seed, device=device, verbose=0, **settings)
    quiet_logger(model)  # no SB3-* folders in the temporary directory
    return model


class EdgePolicy:
    """An edge's PPO policy as a chain policy: ``policy(observation, rng) -> action``.

    Actions are sampled from the policy's action distribution with ``rng`` (so a
    seeded environment replays the same chain), or its most likely action when
    ``deterministic``.

    Args:
        model: the edge's PPO model.
        deterministic: take the most likely action instead of sampling.
    """

    def __init__(self, model: PPO, *, deterministic: bool = False) -> None:
        self.model = model
        self.deterministic = bool(deterministic)
        self._discrete = isinstance(model.action_space, spaces.Discrete)
        policy = model.policy
        # the actor's own path through an ActorCriticPolicy (one observation at a time,
        # so the Distribution object and the batch checks of predict() are skipped)
        space = policy.observation_space
        self._actor = isinstance(policy, ActorCriticPolicy) and isinstance(space, spaces.Box)
        # SB3 sees images channels first (VecTransposeImage); the environments give (W, H, C)
        shape = space.shape or ()
        self._transpose = self._actor and is_image_space(space) and len(shape) == 3 \
            and shape[0] != shape[-1]

    def probabilities(self, observation: Any) -> np.ndarray:
        """The action probabilities in one observation (discrete actions only)."""
        policy = self.model.policy
        with torch.inference_mode():
            if self._actor:
                space = policy.observation_space
                obs = np.asarray(observation)
                if self._transpose and obs.shape != space.shape:
                    obs = np.ascontiguousarray(obs.transpose(2, 0, 1))
                tensor = preprocess_obs(torch.from_numpy(obs[None]), space,
                                        normalize_images=policy.normalize_images)
                features = policy.pi_features_extractor(tensor)
                logits = policy.action_net(policy.mlp_extractor.forward_actor(features))
                return torch.softmax(logits[0], dim=-1).numpy()
            tensor, _ = policy.obs_to_tensor(observation)
            categorical = cast("Categorical", policy.get_distribution(tensor).distribution)
            return categorical.probs[0].numpy()

    def __call__(self, observation: Any, rng: np.random.Generator) -> Any:
        """The action to take in ``observation``."""
        if not self._discrete:
            action, _ = self.model.predict(observation, deterministic=self.deterministic)
            return action
        probs = self.probabilities(observation)
        if self.deterministic:
            return int(np.argmax(probs))
        cumulative = np.cumsum(probs)
        index = int(np.searchsorted(cumulative, rng.random() * cumulative[-1], side="right"))
        return min(index, len(probs) - 1)


class EpisodeWindow(BaseCallback):
    """A stable-baselines3 callback recording each finished episode of an edge.

    Appends ``(success, return)`` to ``window`` (a bounded deque) for every episode
    that ends; the return is the reward of the last step (the edge's reward is paid
    only there).

    Args:
        window: the deque to fill.
        totals: a two-item list ``[episodes, successes]`` counted since the start.
        outcomes: outcome (``info["outcome"]``: success, sibling, avoid, timeout, ended,
            chain-failed) -> episodes that ended so, counted since the start.
    """

    def __init__(self, window: deque[tuple[bool, float]], totals: list[int],
                 outcomes: dict[str, int] | None = None) -> None:
        super().__init__(verbose=0)
        self.window = window
        self.totals = totals
        self.outcomes = {} if outcomes is None else outcomes

    def _on_rollout_end(self) -> None:
        if self.window:
            rate, ret, _ = window_stats(self.window)
            self.logger.record("edge/success_rate", rate)
            self.logger.record("edge/average_return", ret)

    def _on_step(self) -> bool:
        dones = self.locals["dones"]
        if dones.any():
            infos = self.locals["infos"]
            rewards = self.locals["rewards"]
            for i in np.flatnonzero(dones):
                success = bool(infos[i].get("is_success", False))
                self.window.append((success, float(rewards[i])))
                self.totals[0] += 1
                self.totals[1] += success
                outcome = str(infos[i].get("outcome", "unknown"))
                self.outcomes[outcome] = self.outcomes.get(outcome, 0) + 1
        return True


@dataclass
class EdgeLearner:
    """What the student keeps per edge.

    Attributes:
        edge: the edge.
        index: its position in the graph's edges.
        seed: the seed of its PPO model and environments.
        model: the PPO model.
        venv: its vectorised environment (``EdgeTaskEnv`` copies).
        window: the last episodes, ``(success, return)``.
        totals: ``[episodes, successes]`` since the start.
        outcomes: outcome -> episodes that ended so, since the start (see
            :class:`EpisodeWindow`).
        calls: the ``train`` calls made on it.
        saved: ``(calls, model file, envs file, model SHA-256, envs SHA-256)`` of its last
            checkpoint, if any (the digests None for a checkpoint that recorded none).
    """

    edge: Edge
    index: int
    seed: int
    model: PPO
    venv: DummyVecEnv
    window: deque[tuple[bool, float]]
    totals: list[int] = field(default_factory=lambda: [0, 0])
    outcomes: dict[str, int] = field(default_factory=dict)
    calls: int = 0
    saved: tuple[int, str, str, str | None, str | None] | None = None

    @property
    def envs(self) -> list[EdgeTaskEnv]:
        """The edge environments of the vectorised environment."""
        return list(self.venv.envs)  # type: ignore[arg-type]


class PPOStudent:
    """One PPO policy per edge, trained on the edge's :class:`EdgeTaskEnv`.

    Args:
        make_env: builds one labelled environment (called ``n_envs`` times per edge),
            e.g. ``functools.partial(lgts.envs.make, "LgTS-DoorKey-v0")``.
        graph: the sub-goal graph whose edges are learned.
        n_envs: copies of the environment per edge (``DummyVecEnv``).
        horizon: ``T``, the step limit of an edge episode.
        window: the episodes the reported success rate and return are averaged over.
        seed: seeds every edge's model and environments (each edge its own stream).
        ppo_kwargs: overrides of :data:`DEFAULT_PPO_KWARGS` (``policy_kwargs`` are merged
            into :data:`DEFAULT_POLICY_KWARGS`; ``policy`` replaces ``"CnnPolicy"``).
        max_chain_attempts: chaining attempts per reset (see ``EdgeTaskEnv``).
        checkpoint_dir: where :meth:`state_dict` saves models and environments.
        device: the torch device of the models.
        tensorboard_dir: when given, each edge's model logs through stable-baselines3's
            own TensorBoard logger to ``tensorboard_dir/NN-SRC--DST`` (one TensorBoard
            run per edge; needs the ``tensorboard`` package).

    Examples:
        >>> import functools, lgts.envs
        >>> from lgts.graphs import SubgoalGraph
        >>> g = SubgoalGraph.from_paths([["At(OutsideRoom)", "Holding(Key_2)"]])
        >>> student = PPOStudent(functools.partial(lgts.envs.make, "LgTS-DoorKey-v0", size=7),
        ...                      g, n_envs=2, ppo_kwargs={"n_steps": 32, "batch_size": 32})
        >>> report = student.train(("At(OutsideRoom)", "Holding(Key_2)"), 64)
        >>> report.interactions_used
        64
    """

    def __init__(
        self,
        make_env: Callable[[], gym.Env],
        graph: SubgoalGraph,
        *,
        n_envs: int = 8,
        horizon: int = DEFAULT_HORIZON,
        window: int = 100,
        seed: int = 0,
        ppo_kwargs: Mapping[str, Any] | None = None,
        max_chain_attempts: int = DEFAULT_CHAIN_ATTEMPTS,
        checkpoint_dir: str | os.PathLike[str] | None = None,
        device: str = "cpu",
        tensorboard_dir: str | os.PathLike[str] | None = None,
    ) -> None:
        for name, value in (("n_envs", n_envs), ("horizon", horizon), ("window", window)):
            check_int(name, value, low=1)
        check_int("seed", seed, low=0)
        self.make_env = make_env
        self.graph = graph
        self.n_envs = n_envs
        self.horizon = horizon
        self.window = window
        self.seed = int(seed)
        self.ppo_kwargs = dict(ppo_kwargs or {})
        self.settings = ppo_settings(self.ppo_kwargs)
        self.max_chain_attempts = max_chain_attempts
        self.checkpoint_dir = None if checkpoint_dir is None else Path(checkpoint_dir)
        self.device = device
        self.tensorboard_dir = None if tensorboard_dir is None else Path(tensorboard_dir)
        if self.tensorboard_dir is not None:
            check_tensorboard()
        self.counter = InteractionCounter()
        #: the chain policies: the policies of the edges the teacher has learned
        self.learned: dict[Edge, EdgePolicy] = {}
        self.learners: dict[Edge, EdgeLearner] = {}
        self._index = {edge: i for i, edge in enumerate(graph.edges)}

    # -- the Student protocol ------------------------------------------------------
    def train(self, edge: Edge, interactions: int) -> StudentReport:
        """Train ``edge``'s policy for about ``interactions`` interactions (whole rollouts).

        Returns:
            The success rate and average return of the edge's last ``window``
            episodes, and the interactions spent (chaining included).
        """
        check_int("interactions", interactions, low=1)
        learner = self._learner(edge)
        before = self.counter.count
        learner.model.learn(interactions, reset_num_timesteps=False,
                            callback=EpisodeWindow(learner.window, learner.totals,
                                                   learner.outcomes))
        learner.calls += 1
        used = self.counter.count - before
        rate, ret, se = window_stats(learner.window)
        return StudentReport(average_return=ret, success_rate=rate, interactions_used=used,
                             return_stderr=se)

    def policy(self, edge: Edge) -> EdgePolicy:
        """The chain policy of ``edge`` (its current PPO policy)."""
        learner = self.learners.get((edge[0], edge[1]))
        if learner is None:
            raise InputError(f"edge {edge_name(edge)} has not been trained")
        return self.learned.get(learner.edge) or EdgePolicy(learner.model)

    # -- the teacher's events ---------------------------------------------------------
    def observe(self, event: Any) -> None:
        """A teacher callback: an edge the teacher learned becomes a chain policy."""
        if getattr(event, "kind", None) == "learned" and event.edge is not None:
            self.mark_learned(event.edge)

    def mark_learned(self, edge: Edge) -> None:
        """Use ``edge``'s policy (frozen from now on) to chain to the edges after it."""
        learner = self.learners.get((edge[0], edge[1]))
        if learner is None:
            raise InputError(f"edge {edge_name(edge)} cannot be learned: never trained")
        self.learned[learner.edge] = EdgePolicy(learner.model)

    # -- queries -----------------------------------------------------------------------
    def model(self, edge: Edge) -> PPO:
        """The PPO model of ``edge`` (created on first use)."""
        return self._learner(edge).model

    def chain_stats(self) -> dict[Edge, tuple[int, int, int]]:
        """Edge -> (chains run, chains failed, resets that gave up) of its environments.

        A reset gives up after ``max_chain_attempts`` failed chains in a row; its
        episode counts as a failed episode of the edge.
        """
        out = {}
        for edge, learner in self.learners.items():
            envs = learner.envs
            out[edge] = (sum(e.chain_attempts for e in envs), sum(e.chain_failures for e in envs),
                         sum(e.chain_aborts for e in envs))
        return out

    def episodes(self, edge: Edge) -> tuple[int, int]:
        """(episodes, successes) of ``edge`` since the start."""
        learner = self.learners.get((edge[0], edge[1]))
        return (0, 0) if learner is None else (learner.totals[0], learner.totals[1])

    def outcomes(self, edge: Edge) -> dict[str, int]:
        """How ``edge``'s episodes since the start ended: outcome -> episodes."""
        learner = self.learners.get((edge[0], edge[1]))
        return {} if learner is None else dict(sorted(learner.outcomes.items()))

    def save_policy(self, edge: Edge, path: str | os.PathLike[str]) -> None:
        """Save ``edge``'s PPO model as a stable-baselines3 zip, atomically."""
        atomic_write(path, model_bytes(self._learner(edge).model))

    # -- checkpoints -------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Save every model changed since the last call; return the student's JSON state.

        Models go to ``checkpoint_dir`` as ``NN-vCCCCCC.zip`` (``NN`` the edge index,
        ``CCCCCC`` its train calls) with their environments, pickled without the chain
        policies, as ``NN-vCCCCCC.envs.pkl``. The state names those files (relative to
        ``checkpoint_dir``) and holds the counter, the learned edges, each edge's
        episode window and the global RNG states of torch, numpy and ``random``.

        Raises:
            InputError: no ``checkpoint_dir`` was given.
        """
        if self.checkpoint_dir is None:
            raise InputError("PPOStudent.state_dict needs a checkpoint_dir to save models in")
        edges = []
        for edge, learner in self.learners.items():
            if learner.saved is None or learner.saved[0] != learner.calls:
                stem = f"{learner.index:02d}-v{learner.calls:06d}"
                model_file, envs_file = f"{stem}.zip", f"{stem}.envs.pkl"
                data = model_bytes(learner.model)
                envs_bytes = pickle.dumps(learner.venv, protocol=pickle.HIGHEST_PROTOCOL)
                atomic_write(self.checkpoint_dir / model_file, data)
                atomic_write(self.checkpoint_dir / envs_file, envs_bytes)
                learner.saved = (learner.calls, model_file, envs_file, digest(data),
                                 digest(envs_bytes))
            edges.append({
                "src": edge[0], "dst": edge[1], "seed": learner.seed, "calls": learner.calls,
                "model": learner.saved[1], "envs": learner.saved[2],
                "model_sha256": learner.saved[3], "envs_sha256": learner.saved[4],
                "episodes": learner.totals[0], "successes": learner.totals[1],
                "outcomes": dict(learner.outcomes),
                "window": [[int(s), r] for s, r in learner.window],
            })
        return {
            "format": STATE_FORMAT,
            "interactions": self.counter.count,
            "learned": [list(edge) for edge in self.learned],
            "edges": edges,
            "rng": global_rng_state(),
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restore :meth:`state_dict` output: models, environments, windows, RNG states."""
        if state.get("format") != STATE_FORMAT:
            raise InputError(f"not a PPO student state: format {state.get('format')!r}")
        if self.checkpoint_dir is None:
            raise InputError("PPOStudent.load_state_dict needs the checkpoint_dir")
        self.counter.count = int(state["interactions"])
        self.learners = {}
        self.learned = {}
        for item in state["edges"]:
            edge = self._edge((item["src"], item["dst"]))
            envs_path = self.checkpoint_dir / str(item["envs"])
            venv = unpickle(read_checked(envs_path, item.get("envs_sha256"), "environments"),
                            envs_path, "environments")
            with reading(envs_path, "environments"):
                for env in venv.envs:
                    env.attach(self.learned, self.counter)
            model_path = self.checkpoint_dir / str(item["model"])
            raw = read_checked(model_path, item.get("model_sha256"), "model")
            with reading(model_path, "model"):
                model = PPO.load(io.BytesIO(raw), env=venv, device=self.device,
                                 force_reset=False)
            quiet_logger(model)
            self._log_to_tensorboard(model, edge)  # replaces the quiet one
            window: deque[tuple[bool, float]] = deque(
                ((bool(s), float(r)) for s, r in item["window"]), maxlen=self.window)
            self.learners[edge] = EdgeLearner(
                edge=edge, index=self._index[edge], seed=int(item["seed"]), model=model,
                venv=venv, window=window, totals=[int(item["episodes"]), int(item["successes"])],
                outcomes={str(k): int(v) for k, v in (item.get("outcomes") or {}).items()},
                calls=int(item["calls"]), saved=(int(item["calls"]), item["model"], item["envs"],
                                                 item.get("model_sha256"),
                                                 item.get("envs_sha256")),
            )
        for src, dst in state["learned"]:
            self.mark_learned((src, dst))
        set_global_rng_state(state["rng"])

    def checkpoint_files(self, state: Mapping[str, Any]) -> set[str]:
        """The file names in ``checkpoint_dir`` that ``state`` refers to."""
        return {name for item in state["edges"] for name in (item["model"], item["envs"])}

    # -- building ----------------------------------------------------------------------
    def _edge(self, edge: Any) -> Edge:
        return self.graph.check_edge(edge)

    def _learner(self, edge: Edge) -> EdgeLearner:
        edge = self._edge(edge)
        learner = self.learners.get(edge)
        if learner is not None:
            return learner
        if chain_path(self.graph, self.learned, edge[0]) is None:
            raise InputError(
                f"cannot train {edge_name(edge)}: no learned path leads to {edge[0]!r}; "
                "register PPOStudent.observe as a teacher callback (or call mark_learned)"
            )
        index = self._index[edge]
        seed = int(np.random.SeedSequence([self.seed, index]).generate_state(1)[0] % 2**31)
        venv = DummyVecEnv([self._env_factory(edge) for _ in range(self.n_envs)])
        model = build_ppo(venv, seed=seed, ppo_kwargs=self.ppo_kwargs, device=self.device)
        self._log_to_tensorboard(model, edge)  # replaces build_ppo's quiet logger
        learner = EdgeLearner(edge=edge, index=index, seed=seed, model=model, venv=venv,
                              window=deque(maxlen=self.window))
        self.learners[edge] = learner
        return learner

    def _log_to_tensorboard(self, model: PPO, edge: Edge) -> None:
        if self.tensorboard_dir is None:
            return
        from stable_baselines3.common.logger import configure

        from lgts.rl.rundir import policy_file

        name = policy_file(self._index[edge], edge).removesuffix(".zip")
        # set once: a custom logger is kept across learn() calls (one events file per
        # session instead of one per teacher step)
        model.set_logger(configure(str(self.tensorboard_dir / name), ["tensorboard"]))

    def _env_factory(self, edge: Edge) -> Callable[[], EdgeTaskEnv]:
        def make() -> EdgeTaskEnv:
            return EdgeTaskEnv(self.make_env(), self.graph, edge, self.learned,
                               horizon=self.horizon, counter=self.counter,
                               max_chain_attempts=self.max_chain_attempts)

        return make


def check_tensorboard() -> None:
    """Raise a clear error when the ``tensorboard`` package, SB3's writer, is missing.

    Raises:
        InputError: ``tensorboard`` cannot be imported.
    """
    import importlib.util

    if importlib.util.find_spec("tensorboard") is None:
        raise InputError("--tensorboard needs the tensorboard package: "
                         "pip install 'lgts[tensorboard]' (or pip install tensorboard)")


def global_rng_state() -> dict[str, Any]:
    """The states of torch's, numpy's and Python's global RNGs, JSON-able (base64 words)."""
    name, keys, pos, has_gauss, cached = np.random.get_state()
    version, internal, gauss = random.getstate()
    return {
        "torch": _b64(torch.get_rng_state().numpy().tobytes()),
        "numpy": [name, _b64(np.asarray(keys, dtype="<u4").tobytes()), int(pos),
                  int(has_gauss), float(cached)],
        "python": [version, _b64(np.asarray(internal, dtype="<u4").tobytes()), gauss],
    }


def set_global_rng_state(state: Mapping[str, Any]) -> None:
    """Restore :func:`global_rng_state` output."""
    raw = np.frombuffer(base64.b64decode(state["torch"]), dtype=np.uint8)
    torch.set_rng_state(torch.from_numpy(raw.copy()))
    name, keys, pos, has_gauss, cached = state["numpy"]
    words = np.frombuffer(base64.b64decode(keys), dtype="<u4").astype(np.uint32)
    np.random.set_state((name, words, pos, has_gauss, cached))
    version, internal, gauss = state["python"]
    words = np.frombuffer(base64.b64decode(internal), dtype="<u4")
    random.setstate((version, tuple(int(w) for w in words), gauss))


def quiet_logger(model: PPO) -> None:
    """Give ``model`` a logger that writes nowhere.

    Without one, every ``learn`` call makes stable-baselines3 configure its default
    logger, which creates an empty ``SB3-<date>`` folder in the temporary directory
    (one per teacher step). The student reads nothing from that logger.
    """
    from stable_baselines3.common.logger import Logger

    model.set_logger(Logger(folder=None, output_formats=[]))


def _b64(data: bytes) -> str:
    return base64.b64encode(data).decode("ascii")


def model_bytes(model: PPO) -> bytes:
    """The saved model (``PPO.save``) as bytes, for a checkpoint or a policy file."""
    buffer = io.BytesIO()
    model.save(buffer)
    return buffer.getvalue()
