"""The DoorKey domain of LgTS (the paper's Figure 1a), and the base class of all domains.

:class:`FullyObservedMiniGridEnv` is what the three domains share: a Minigrid
environment whose observation is the whole grid (what Minigrid's ``FullyObsWrapper``
plus ``ImgObsWrapper`` give, but kept up to date cell by cell instead of re-encoded
every step), six actions, and the labelling protocol read by
:class:`~lgts.envs.labelling.LabellingWrapper`: a class attribute ``ATOMS`` and a
method ``propositions()``.
"""

from __future__ import annotations

import abc
from typing import Any, ClassVar, SupportsFloat

import numpy as np
from gymnasium import spaces
from minigrid.core.constants import COLOR_TO_IDX, OBJECT_TO_IDX
from minigrid.core.grid import Grid
from minigrid.core.mission import MissionSpace
from minigrid.core.world_object import Door, Goal, Key, Lava, WorldObj
from minigrid.minigrid_env import MiniGridEnv

from lgts.errors import InputError
from lgts.validate import check_int

AT_OUTSIDE = "At(OutsideRoom)"
HOLDING_KEY_1 = "Holding(Key_1)"
HOLDING_KEY_2 = "Holding(Key_2)"
UNLOCKED_DOOR = "Unlocked(Door)"
AT_DOOR = "At(Door)"
AT_GOAL = "At(Green_Goal)"
AT_LAVA = "At(Lava)"

#: Number of actions every LgTS domain accepts: left, right, forward, pickup, drop, toggle.
NUM_ACTIONS = 6

_EMPTY = (OBJECT_TO_IDX["empty"], 0, 0)
_AGENT = OBJECT_TO_IDX["agent"]
_AGENT_COLOR = COLOR_TO_IDX["red"]
#: Direction index -> (dx, dy), as Minigrid's DIR_TO_VEC but in plain ints.
_DIRS = ((1, 0), (0, 1), (-1, 0), (0, -1))


class FullyObservedMiniGridEnv(MiniGridEnv, abc.ABC):
    """A Minigrid environment with a full-grid observation and six actions.

    Subclasses override ``_gen_grid`` (as every Minigrid environment does), set
    ``ATOMS`` and implement :meth:`propositions`.

    The observation is ``grid.encode()`` with the agent written into its cell as
    ``(OBJECT_TO_IDX["agent"], COLOR_TO_IDX["red"], direction)``: a ``uint8`` array of
    shape ``(width, height, 3)`` indexed ``[x, y]``, exactly what Minigrid's
    ``FullyObsWrapper`` followed by ``ImgObsWrapper`` return. It is kept as a cached
    encoding of which only the cell in front of the agent is re-encoded after a step
    (the only cell an action can change). Code that edits ``self.grid`` or an object in
    it by other means must call :meth:`grid_changed` afterwards.

    Args:
        mission_space: the Minigrid mission space (one fixed mission string).
        size: width and height of the grid, walls included.
        max_steps: steps before the episode is truncated.
        min_size: the smallest ``size`` the layout supports.
        **kwargs: passed to ``MiniGridEnv`` (``render_mode``, ``tile_size``, ...).
            ``highlight`` defaults to False: the agent sees the whole grid.
    """

    #: Every atom this class can report in ``propositions()``.
    ATOMS: ClassVar[frozenset[str]] = frozenset()

    def __init__(
        self,
        mission_space: MissionSpace,
        size: int,
        max_steps: int | None,
        min_size: int,
        **kwargs: Any,
    ) -> None:
        if isinstance(size, bool) or not isinstance(size, (int, np.integer)):
            raise TypeError(f"size must be an int, got {size!r}")
        if size < min_size:
            raise InputError(f"size must be at least {min_size} for {type(self).__name__}, "
                             f"got {size!r}")
        size = int(size)
        if max_steps is None:
            max_steps = 10 * size * size
        if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)):
            raise TypeError(f"max_steps must be an int, got {max_steps!r}")
        check_int("max_steps", max_steps, low=1)
        kwargs.setdefault("highlight", False)
        super().__init__(
            mission_space=mission_space, grid_size=size, max_steps=int(max_steps), **kwargs
        )
        self.action_space = spaces.Discrete(NUM_ACTIONS)
        self.observation_space = spaces.Box(
            low=0, high=255, shape=(self.width, self.height, 3), dtype=np.uint8
        )
        self._encoding: np.ndarray | None = None
        self._labels: dict[tuple[Any, ...], frozenset[str]] = {}

    @property
    def atoms(self) -> frozenset[str]:
        """The atoms this instance can report (``ATOMS`` unless a keyword narrows it)."""
        return self.ATOMS

    @abc.abstractmethod
    def propositions(self) -> frozenset[str]:
        """Return the ground atoms true in the current state (the labelling ``L(s)``)."""

    def grid_changed(self) -> None:
        """Drop the cached grid encoding and labels after an edit made outside ``step``."""
        self._encoding = None
        self._labels.clear()

    # minigrid annotates MiniGridEnv.reset and step with gymnasium's ObsType and ActType,
    # type variables its class does not bind, so no concrete override matches them
    def reset(  # type: ignore[override]
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Generate a new layout (seeded by ``seed``) and return the first observation."""
        self.grid_changed()
        return super().reset(seed=seed, options=options)

    def step(  # type: ignore[override]
        self, action: int  # type: ignore[override]
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Apply one of the six actions; see the class docstring of each domain."""
        if not 0 <= action < NUM_ACTIONS:
            raise InputError(f"action must be in 0..{NUM_ACTIONS - 1}, got {action!r}")
        return super().step(action)

    def gen_obs(self) -> np.ndarray:
        """Return the full-grid observation (called by ``reset`` and ``step``)."""
        enc = self._encoding
        ax, ay = self.agent_pos
        if enc is None:
            enc = self._encoding = self.grid.encode()
        else:
            dx, dy = _DIRS[self.agent_dir]
            fx, fy = ax + dx, ay + dy
            if 0 <= fx < self.width and 0 <= fy < self.height:
                cell = self.grid.grid[fy * self.width + fx]
                enc[fx, fy] = _EMPTY if cell is None else cell.encode()
        obs = enc.copy()
        obs[ax, ay] = (_AGENT, _AGENT_COLOR, self.agent_dir)
        return obs


class AnyKeyDoor(Door):
    """A Minigrid door that any key unlocks, whatever its colour."""

    def toggle(self, env: MiniGridEnv, pos: tuple[int, int]) -> bool:
        """Unlock (and open) when the agent carries a key; otherwise open or close."""
        if self.is_locked:
            if isinstance(env.carrying, Key):
                self.is_locked = False
                self.is_open = True
                return True
            return False
        self.is_open = not self.is_open
        return True


class DoorKeyEnv(FullyObservedMiniGridEnv):
    """Two keys, a locked door, lava and a goal inside a walled room (LgTS, Figure 1a).

    ## Description

    The grid is split by a vertical wall: on the left the agent's side, on the right
    a walled room holding the green goal in its far corner. The agent starts on the
    left side (``At(OutsideRoom)``). The only way in is a locked yellow door near the
    top of the wall; either key unlocks it. Key_2 (yellow) lies right next to the door.
    Key_1 (blue) lies in a corridor at the bottom, behind a row of lava with a single
    gap at the far (left) end: reaching Key_1 from the start is no harder than reaching
    Key_2, but going from Key_1 to the door is a long walk back along the lava and
    through the gap. The agent holds one object at a time.

    Layout for size ``s`` (``x`` to the right, ``y`` down, walls on the border)::

        room width r = max(2, (s - 1) // 3)       wall column  w = s - 2 - r
        door         (w, 2)                       Key_2        (w - 1, 1)
        lava row     (2 .. w - 1, s - 4)          Key_1        (w - 1, s - 2)
        goal         (s - 2, s - 2)               agent start  x in 1 .. max(1, w - 2),
                                                               y in 2 .. s - 5

    The layout is fixed by the size; only the agent's start cell and direction are
    drawn, from the seeded ``np_random``, so the same seed gives the same episode.

    Default size 10, chosen so the paper's pattern holds: Key_1 -> Door is much
    slower to learn than Key_2 -> Door, yet learnable. From the cell where the key
    was picked up, Key_2 -> Door takes 2 to 5 actions and Key_1 -> Door 16, most of
    them along the lava. Measured from the state just after the pickup, with reward
    on unlocking: a uniform random policy unlocks the door within 200 steps in 6.7%
    of 1000 tries after Key_2 and in none after Key_1 (86% end in the lava first);
    tabular epsilon-greedy Q-learning (epsilon 0.1, 200-step episodes) learns
    Key_2 -> Door in about 3,000 steps and Key_1 -> Door in about 150,000. At size 7
    the corridor is two cells long and the gap shrinks (1,600 against 26,000 steps
    with 100-step episodes); at size 12 Key_1 -> Door takes 22 actions and every
    sub-task grows longer.

    ## Mission Space

    "pick up a key, unlock the door and get to the green goal, avoiding the lava"

    ## Observation Space

    ``Box(0, 255, (size, size, 3), uint8)``: the full grid encoding, indexed
    ``[x, y]``; each cell is ``(OBJECT_IDX, COLOR_IDX, STATE)`` as in Minigrid
    (``STATE``: door 0 open, 1 closed, 2 locked; the agent's cell holds its direction).
    What the agent carries is not drawn; it is the key missing from the grid.

    ## Action Space

    | Num | Name    | Action                                   |
    |-----|---------|------------------------------------------|
    | 0   | left    | Turn left                                |
    | 1   | right   | Turn right                               |
    | 2   | forward | Move forward                             |
    | 3   | pickup  | Pick up the key in front (hands empty)   |
    | 4   | drop    | Drop the carried key on the empty cell in front |
    | 5   | toggle  | Unlock the door in front with a key; open/close it |

    ## Rewards

    ``1 - 0.9 * (step_count / max_steps)`` for reaching the goal, ``0`` otherwise.

    ## Termination

    The episode ends when the agent reaches the goal or steps into lava; it is
    truncated after ``max_steps`` steps (default ``10 * size**2``).

    ## Labelling (``propositions()``)

    - ``At(OutsideRoom)``: the agent is left of the room's wall (lava cells included;
      the doorway is not outside).
    - ``Holding(Key_1)``, ``Holding(Key_2)``: the agent carries that key.
    - ``Unlocked(Door)``: the door has been unlocked (it stays so if closed again).
    - ``At(Door)``: the agent stands in the doorway (the door is open).
    - ``At(Green_Goal)``: the agent stands on the goal (the last step of the episode).
    - ``At(Lava)``: the agent stands on lava (the last step of the episode).

    ## Registered Configurations

    - ``LgTS-DoorKey-v0`` (keywords ``size=10``, ``max_steps=None``).

    Args:
        size: width and height of the grid, walls included; at least 7.
        max_steps: steps before truncation; default ``10 * size**2``.
        **kwargs: passed to ``MiniGridEnv`` (``render_mode``, ``tile_size``, ...).
    """

    ATOMS: ClassVar[frozenset[str]] = frozenset(
        {AT_OUTSIDE, HOLDING_KEY_1, HOLDING_KEY_2, UNLOCKED_DOOR, AT_DOOR, AT_GOAL, AT_LAVA}
    )
    MIN_SIZE: ClassVar[int] = 7
    MISSION: ClassVar[str] = (
        "pick up a key, unlock the door and get to the green goal, avoiding the lava"
    )

    def __init__(self, size: int = 10, max_steps: int | None = None, **kwargs: Any) -> None:
        mission_space = MissionSpace(mission_func=self._gen_mission)
        super().__init__(mission_space, size, max_steps, self.MIN_SIZE, **kwargs)
        self.wall_x = 0
        self.door: Door = AnyKeyDoor("yellow", is_locked=True)
        self.key_1: WorldObj = Key("blue")
        self.key_2: WorldObj = Key("yellow")
        self._holding: dict[WorldObj | None, str] = {}

    @staticmethod
    def _gen_mission() -> str:
        return DoorKeyEnv.MISSION

    def layout(self) -> dict[str, Any]:
        """Return the fixed cells of the layout for this size (see the class docstring)."""
        s = self.width
        wall_x = s - 2 - max(2, (s - 1) // 3)
        lava_y = s - 4
        return {
            "wall_x": wall_x,
            "door": (wall_x, 2),
            "key_1": (wall_x - 1, s - 2),
            "key_2": (wall_x - 1, 1),
            "lava": [(x, lava_y) for x in range(2, wall_x)],
            "goal": (s - 2, s - 2),
            "start_top": (1, 2),
            "start_size": (max(1, wall_x - 2), max(1, lava_y - 2)),
        }

    def _gen_grid(self, width: int, height: int) -> None:
        cells = self.layout()
        self.grid = Grid(width, height)
        self.grid.wall_rect(0, 0, width, height)
        self.wall_x = cells["wall_x"]
        self.grid.vert_wall(self.wall_x, 0, height)
        self.door = AnyKeyDoor("yellow", is_locked=True)
        self.put_obj(self.door, *cells["door"])
        self.key_1 = Key("blue")
        self.key_2 = Key("yellow")
        self.put_obj(self.key_1, *cells["key_1"])
        self.put_obj(self.key_2, *cells["key_2"])
        for x, y in cells["lava"]:
            self.put_obj(Lava(), x, y)
        self.put_obj(Goal(), *cells["goal"])
        self._holding = {self.key_1: HOLDING_KEY_1, self.key_2: HOLDING_KEY_2}
        self._place_extras()
        self.place_agent(top=cells["start_top"], size=cells["start_size"])
        self.mission = self.MISSION

    def _place_extras(self) -> None:
        """Hook for subclasses: put more objects on the grid before the agent is placed.

        An object the agent can carry gets its ``Holding(...)`` atom in ``self._holding``.
        """

    def propositions(self) -> frozenset[str]:
        """Return the atoms true now; see "Labelling" in the class docstring."""
        x, y = self.agent_pos
        key = (x, y, self.carrying, self.door.is_locked)
        props = self._labels.get(key)
        if props is None:
            props = self._labels[key] = self._label(x, y)
        return props

    def _label(self, x: int, y: int) -> frozenset[str]:
        true = []
        if x < self.wall_x:
            true.append(AT_OUTSIDE)
        cell = self.grid.get(x, y)
        if cell is self.door:
            true.append(AT_DOOR)
        elif isinstance(cell, Lava):
            true.append(AT_LAVA)
        elif isinstance(cell, Goal):
            true.append(AT_GOAL)
        held = self._holding.get(self.carrying)
        if held is not None:
            true.append(held)
        if not self.door.is_locked:
            true.append(UNLOCKED_DOOR)
        return frozenset(true)
