"""DoorKey with kitchen items the agent can pick up but does not need.

The items give the LLM prompt more entities than the task needs; an LLM that puts them
on its sub-goal paths proposes sub-goals the agent can reach but that do not help.
"""

from __future__ import annotations

from collections import deque
from typing import Any, ClassVar

import numpy as np
from minigrid.core.world_object import Ball, Box, WorldObj
from minigrid.minigrid_env import MiniGridEnv

from lgts.envs.doorkey import DoorKeyEnv
from lgts.errors import InputError
from lgts.validate import check_int

#: The kitchen items, in the order ``num_distractors`` takes them.
ITEMS = ("Apple", "Plate", "Fruit")


class Plate(Box):
    """A grey Minigrid box that stays a box when toggled (it holds nothing)."""

    def __init__(self, color: str = "grey") -> None:
        super().__init__(color)

    def toggle(self, env: MiniGridEnv, pos: tuple[int, int]) -> bool:
        """Do nothing: a plate cannot be opened."""
        return False


def _make_item(name: str) -> WorldObj:
    if name == "Apple":
        return Ball("red")
    if name == "Plate":
        return Plate("grey")
    return Ball("green")


class DoorKeyDistractorsEnv(DoorKeyEnv):
    """DoorKey (Figure 1a) with up to three kitchen items as distractors.

    ## Description

    The layout of :class:`~lgts.envs.doorkey.DoorKeyEnv` (two keys, a locked door that
    either key opens, a row of lava, the goal inside the room) plus ``num_distractors``
    kitchen items on the agent's side of the wall: an Apple (red ball), a Plate (grey
    box) and a Fruit (green ball), taken in that order. Each can be picked up, carried
    and dropped like a key, and none of them helps: holding one, the agent cannot pick
    up a key (it holds one object at a time) until it drops it.

    The items are placed at random (from the seeded ``np_random``) on free cells left
    of the wall, never on the lava gap, never where the agent must stand to pick up a
    key or open the door, and never so that the gap, the keys or the door are cut off
    from the agent; the rest of the layout is DoorKey's, so the same seed gives the
    same episode.

    ## Mission Space

    "pick up a key, unlock the door and get to the green goal, avoiding the lava"

    ## Observation Space

    ``Box(0, 255, (size, size, 3), uint8)``, the full grid encoding as in DoorKey.

    ## Action Space

    | Num | Name    | Action                                                  |
    |-----|---------|---------------------------------------------------------|
    | 0   | left    | Turn left                                               |
    | 1   | right   | Turn right                                              |
    | 2   | forward | Move forward                                            |
    | 3   | pickup  | Pick up the key or item in front (hands empty)          |
    | 4   | drop    | Drop the carried object on the empty cell in front      |
    | 5   | toggle  | Unlock the door in front with a key; open/close it      |

    ## Rewards

    ``1 - 0.9 * (step_count / max_steps)`` for reaching the goal, ``0`` otherwise.

    ## Termination

    The episode ends when the agent reaches the goal or steps into lava; it is
    truncated after ``max_steps`` steps (default ``10 * size**2``).

    ## Labelling (``propositions()``)

    DoorKey's atoms, plus ``Holding(Apple)``, ``Holding(Plate)`` and ``Holding(Fruit)``
    (true while the agent carries that item; only the items present are in
    :attr:`atoms`).

    ## Registered Configurations

    - ``LgTS-DoorKeyDistractors-v0`` (keywords ``size=10``, ``num_distractors=3``,
      ``max_steps=None``).

    Args:
        size: width and height of the grid, walls included; at least 8.
        num_distractors: how many of Apple, Plate, Fruit to place (1 to 3).
        max_steps: steps before truncation; default ``10 * size**2``.
        **kwargs: passed to ``MiniGridEnv`` (``render_mode``, ``tile_size``, ...).
    """

    ATOMS: ClassVar[frozenset[str]] = DoorKeyEnv.ATOMS | {f"Holding({n})" for n in ITEMS}
    MIN_SIZE: ClassVar[int] = 8

    def __init__(
        self,
        size: int = 10,
        num_distractors: int = 3,
        max_steps: int | None = None,
        **kwargs: Any,
    ) -> None:
        if isinstance(num_distractors, bool) or not isinstance(num_distractors, (int, np.integer)):
            raise TypeError(f"num_distractors must be an int, got {num_distractors!r}")
        self.num_distractors = check_int("num_distractors", num_distractors, low=1,
                                         high=len(ITEMS))
        self.items: dict[str, WorldObj] = {}
        super().__init__(size=size, max_steps=max_steps, **kwargs)
        self._atoms = DoorKeyEnv.ATOMS | {f"Holding({n})" for n in ITEMS[: self.num_distractors]}

    @property
    def atoms(self) -> frozenset[str]:
        """The atoms of DoorKey plus ``Holding(item)`` for the items present."""
        return self._atoms

    def _place_extras(self) -> None:
        cells = self.layout()
        protected = self._protected_cells(cells)
        candidates = [
            (x, y)
            for y in range(1, self.height - 1)
            for x in range(1, self.wall_x)
            if self.grid.get(x, y) is None and (x, y) not in protected
        ]
        start_cells = [
            (x, y)
            for x in range(cells["start_top"][0], cells["start_top"][0] + cells["start_size"][0])
            for y in range(cells["start_top"][1], cells["start_top"][1] + cells["start_size"][1])
        ]
        names = ITEMS[: self.num_distractors]
        for _ in range(1000):
            order = self.np_random.permutation(len(candidates))[: len(names)]
            chosen = [candidates[i] for i in order]
            if self._all_reachable(set(chosen), protected, start_cells):
                break
        else:  # pragma: no cover - only for sizes too small, which MIN_SIZE excludes
            raise InputError(
                f"cannot place {len(names)} distractors on a grid of size {self.width}"
            )
        self.items = {}
        for name, pos in zip(names, chosen):
            obj = _make_item(name)
            self.put_obj(obj, *pos)
            self.items[name] = obj
            self._holding[obj] = f"Holding({name})"

    def _protected_cells(self, cells: dict[str, Any]) -> set[tuple[int, int]]:
        """Cells an item must not take: the lava gap and where the agent must stand."""
        door_x, door_y = cells["door"]
        k1x, k1y = cells["key_1"]
        k2x, k2y = cells["key_2"]
        lava_y = cells["lava"][0][1] if cells["lava"] else self.height - 4
        return {
            (door_x - 1, door_y),
            (1, lava_y),
            (1, lava_y - 1),
            (1, lava_y + 1),
            (k1x - 1, k1y),
            (k1x, k1y - 1),
            (k2x, k2y + 1),
            (k2x - 1, k2y),
        }

    def _all_reachable(
        self,
        chosen: set[tuple[int, int]],
        targets: set[tuple[int, int]],
        start_cells: list[tuple[int, int]],
    ) -> bool:
        """Whether every target and free start cell is reachable with ``chosen`` blocked."""

        def free(x: int, y: int) -> bool:
            if (x, y) in chosen or not 0 < x < self.wall_x or not 0 < y < self.height - 1:
                return False
            cell = self.grid.get(x, y)
            return cell is None

        door_x, door_y = self.layout()["door"]
        start = (door_x - 1, door_y)
        seen = {start}
        queue = deque([start])
        while queue:
            x, y = queue.popleft()
            for nx, ny in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                if (nx, ny) not in seen and free(nx, ny):
                    seen.add((nx, ny))
                    queue.append((nx, ny))
        needed = targets | {c for c in start_cells if c not in chosen}
        return needed <= seen
