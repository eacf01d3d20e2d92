"""A grid world of rooms seen by a sonar: the plant of the Hopfield room maps (Jorgensen 1987;
section 8.3.1), the first that is not an arm.

K rooms are occupancy grids (default 32 x 32 cells of 10 cm) that are correlated the way real
rooms are: the same outer walls and one door at the same place in every room (a gap in the
bottom wall), a free zone inside the door, 1-2 interior walls from the top, left or right wall,
3-6 furniture blocks, and every free pocket the door cannot reach filled in. They are drawn from
the plant's own random stream (the run's seed), or read from text files ('#' occupied, '.'
free, one line per row, the door the free cells of the bottom row).

The plant is commanded with paths (cells, 8-connected, no corner cutting) that it executes
open loop on the true room, and counts its cost in sonar scans.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from nrc_cli.errors import SpecError
from nrc_cli.files import FileProblem, read_text
from nrc_cli.plants.base import Command, Perturbation, Traits, WearAndTear
from nrc_cli.registry import Config
from nrc_cli.sensors.sonar import Sonar, SonarConfig, fuse

#: A cell's row or column.
GridIndex = Annotated[int, Field(ge=0, le=256)]
#: The 8 moves of a path, (d_row, d_col).
MOVES = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]


def reachable_from(free: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """The free cells 8-connected to ``start`` without cutting a corner (what a point robot on
    the grid can reach), (H, W) bool."""
    h, w = free.shape
    seen = np.zeros_like(free, dtype=bool)
    if not free[start]:
        return seen
    stack = [start]
    seen[start] = True
    while stack:
        r, c = stack.pop()
        for dr, dc in MOVES:
            rr, cc = r + dr, c + dc
            if 0 <= rr < h and 0 <= cc < w and free[rr, cc] and not seen[rr, cc]:
                if dr and dc and not (free[r + dr, c] and free[r, c + dc]):
                    continue  # a diagonal step between two occupied cells: no corner cutting
                seen[rr, cc] = True
                stack.append((rr, cc))
    return seen


@dataclass
class Layout:
    """Where things are in every room: the door's columns on the bottom wall, the cell just
    inside it (where the robot enters) and the zone inside the door kept free."""

    height: int
    width: int
    door: tuple[int, int]

    @property
    def entry(self) -> tuple[int, int]:
        return (self.height - 2, (self.door[0] + self.door[1]) // 2)

    @property
    def entry_pose(self) -> tuple[float, float, float]:
        """The robot's pose just inside the door, facing into the room (up the rows)."""
        r, _c = self.entry
        return (r - 0.5, (self.door[0] + self.door[1] + 1) / 2, -math.pi / 2)


def door_of(width: int) -> tuple[int, int]:
    """The door's columns: a gap of an eighth of the width (4 of 32) in the middle."""
    half = max(1, width // 16)
    return (width // 2 - half, width // 2 + half - 1)


def generate_room(layout: Layout, rng: np.random.Generator, tries: int = 200) -> np.ndarray:
    """One room, occupied True: outer walls with the door, 1-2 interior walls of 1/4 to 1/2 of
    the side from the top, left or right wall, 3-6 furniture blocks of 1/16 to 3/16 of the side,
    the zone inside the door kept free, unreachable pockets filled; rejected and drawn again if
    less than 55% of the cells are free and reachable."""
    h, w = layout.height, layout.width
    s = min(h, w)
    for _ in range(tries):
        occ = np.zeros((h, w), dtype=bool)
        occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
        occ[-1, layout.door[0] : layout.door[1] + 1] = False
        for _ in range(rng.integers(1, 3)):
            length = int(rng.integers(s // 4, s // 2 + 1))
            side = rng.integers(3)
            if side == 0:  # from the top wall, downwards
                c = int(rng.integers(3, w - 3))
                occ[1 : 1 + length, c] = True
            else:  # from the left or the right wall, across
                r = int(rng.integers(3, h - s // 3))
                if side == 1:
                    occ[r, 1 : 1 + length] = True
                else:
                    occ[r, w - 1 - length : w - 1] = True
        for _ in range(rng.integers(3, 7)):
            bh, bw = (int(v) for v in rng.integers(max(2, s // 16), max(3, 3 * s // 16) + 1, size=2))
            r, c = int(rng.integers(1, h - 1 - bh)), int(rng.integers(1, w - 1 - bw))
            occ[r : r + bh, c : c + bw] = True
        zone_r = (h - 1 - s // 4, h - 1)
        zone_c = (layout.door[0] - (s * 5) // 32, layout.door[1] + (s * 5) // 32 + 1)
        occ[zone_r[0] : zone_r[1], max(1, zone_c[0]) : min(w - 1, zone_c[1])] = False
        occ[-1, layout.door[0] : layout.door[1] + 1] = False
        reach = reachable_from(~occ, layout.entry)
        occ |= ~reach  # pockets the door does not reach are filled in
        occ[-1, layout.door[0] : layout.door[1] + 1] = False
        if reach.mean() >= 0.55:
            return occ
    raise SpecError(["plant: no room of this size leaves 55% of its cells free and reachable; make the rooms larger"])


#: A room's largest side in cells (its Hopfield network has (side^2)^2 weights), and so the
#: largest room file read: 256 rows of 256 cells, with line ends.
MAX_SIDE = 256
MAX_ROOM_BYTES = MAX_SIDE * (MAX_SIDE + 2)


def read_room(path: Path) -> np.ndarray:
    """A room from a text file: '#' occupied, '.' free, one line per row (blank lines at the
    end ignored). A ragged row or another character is a one-line error naming the line."""
    try:
        lines = read_text(path, MAX_ROOM_BYTES, "room file ('#' and '.')").splitlines()
    except FileProblem as exc:
        raise SpecError([f"plant.files: {exc}"]) from None
    while lines and not lines[-1].strip():
        lines.pop()
    if len(lines) < 4:
        raise SpecError([f"plant.files: {path}: a room needs at least 4 rows, got {len(lines)}"])
    if len(lines) > MAX_SIDE or len(lines[0]) > MAX_SIDE:
        raise SpecError(
            [
                f"plant.files: {path}: {len(lines)} rows of {len(lines[0])} cells; "
                f"a room has at most {MAX_SIDE} rows of {MAX_SIDE}"
            ]
        )
    for i, line in enumerate(lines, 1):
        if len(line) != len(lines[0]):
            raise SpecError(
                [f"plant.files: {path}:{i}: a ragged row ({len(line)} cells, the first has {len(lines[0])})"]
            )
        if bad := set(line) - {"#", "."}:
            raise SpecError([f"plant.files: {path}:{i}: unknown cell {sorted(bad)[0]!r}; use '#' occupied, '.' free"])
    return np.array([[ch == "#" for ch in line] for line in lines], dtype=bool)


def stored_map_poses(occupied: np.ndarray, n: int, rng: np.random.Generator) -> list[tuple[float, float, float]]:
    """``n`` poses spread over the room by farthest-point sampling over free cells with at least
    2.5 cells of clearance, each heading towards the room's centre plus N(0, 0.5 rad)."""
    from scipy import ndimage

    clearance = ndimage.distance_transform_edt(~occupied)
    cand = np.argwhere(clearance >= 2.5)
    if not len(cand):
        cand = np.argwhere(~occupied)
    chosen = [cand[rng.integers(len(cand))]]
    dist = np.linalg.norm(cand - chosen[0], axis=1)
    while len(chosen) < min(n, len(cand)):
        chosen.append(cand[int(np.argmax(dist))])
        dist = np.minimum(dist, np.linalg.norm(cand - chosen[-1], axis=1))
    centre = (np.array(occupied.shape) - 1) / 2
    poses = []
    for r, c in chosen:
        heading = math.atan2(centre[0] - r, centre[1] - c) + rng.normal() * 0.5
        poses.append((r + 0.5, c + 0.5, heading))
    return poses


@dataclass
class Rooms(WearAndTear):
    """The K true rooms (K, H, W) bool, their layout, the sonar, and the scans made so far (the
    plant's cost)."""

    cost_unit: ClassVar[str] = "sonar scans"
    kind: ClassVar[str] = "rooms"
    traits: ClassVar[Traits] = Traits()

    rooms: np.ndarray
    layout: Layout
    sonar: Sonar
    scans: int = 0
    pending: list[Perturbation] = field(default_factory=list)
    happened: list[tuple[int, Perturbation]] = field(default_factory=list)

    @property
    def cost(self) -> int:
        return self.scans

    @property
    def command(self) -> Command:
        """A path of cells (row, column), 8-connected, executed open loop."""
        return Command("path", "cells", 2)

    @property
    def cells(self) -> int:
        return self.layout.height * self.layout.width

    def __post_init__(self) -> None:
        self._wear = list(self.pending)  # as built, for reset

    def reset(self, rng: np.random.Generator | None = None) -> Rooms:
        """The rooms as built: no scan made, their wear to come again."""
        return Rooms(self.rooms, self.layout, self.sonar, pending=list(self._wear))

    def scan_counts(self, room: int, pose: tuple[float, float, float], rng: np.random.Generator) -> np.ndarray:
        """Hits and frees of one scan of room ``room`` from ``pose`` (2, N). Counted."""
        self.apply_due()
        self.scans += 1
        return self.sonar.scan(self.rooms[room], *pose, rng)

    def scan(self, room: int, pose: tuple[float, float, float], rng: np.random.Generator) -> np.ndarray:
        """One fused scan: +1 / -1 / 0 per cell (N,). Counted."""
        return fuse(self.scan_counts(room, pose, rng))

    def stored_map(self, room: int, rng: np.random.Generator, positions: int = 8) -> np.ndarray:
        """The map of a room as Jorgensen built it: scans from ``positions`` poses spread over it,
        fused, unknown stored as occupied; +1 / -1 per cell (N,). Each scan is counted."""
        poses = stored_map_poses(self.rooms[room], positions, rng)
        counts = sum(self.scan_counts(room, p, rng) for p in poses)
        out = fuse(counts)
        out[out == 0] = 1
        return out

    def truth(self, room: int) -> np.ndarray:
        """The true room as +1 / -1 per cell (N,). Not counted: how nrc scores, not what a method sees."""
        return np.where(self.rooms[room].ravel(), 1, -1).astype(np.int8)

    def goals(self, room: int, n: int, rng: np.random.Generator, min_cells: int = 8) -> np.ndarray:
        """``n`` goal cells drawn uniformly from the free cells reachable from the entry at least
        ``min_cells`` away (chessboard distance), (n, 2)."""
        reach = reachable_from(~self.rooms[room], self.layout.entry)
        cells = np.argwhere(reach)
        far = cells[np.max(np.abs(cells - np.array(self.layout.entry)), axis=1) >= min_cells]
        pool = far if len(far) else cells
        return pool[rng.integers(len(pool), size=n)]

    def act(self, room: int, path: Sequence[tuple[int, int]] | None, goal: tuple[int, int]) -> str:
        """Follow ``path`` open loop in the true room: 'reached', 'collided' (a step into an
        occupied cell or cutting a corner), 'no path' (the planner gave none) or 'short' (it
        stops before the goal)."""
        if path is None or len(path) == 0:
            return "no path"
        occ = self.rooms[room]
        for (r0, c0), (r1, c1) in itertools.pairwise(path):
            dr, dc = r1 - r0, c1 - c0
            if max(abs(dr), abs(dc)) != 1 or occ[r1, c1] or (dr and dc and (occ[r0 + dr, c0] or occ[r0, c0 + dc])):
                return "collided"
        if occ[tuple(path[0])]:
            return "collided"
        return "reached" if tuple(path[-1]) == tuple(goal) else "short"


# -- the spec section ------------------------------------------------------------------------------
class RoomsConfig(Config):
    """K rooms as occupancy grids, seen by a sonar (Jorgensen 1987)."""

    name: ClassVar[str] = "rooms"
    summary: ClassVar[str] = "K correlated rooms as occupancy grids (32 x 32 cells of 10 cm), a 180-degree sonar"
    reference: ClassVar[str] = "ch. 8.3.1; Jorgensen 1987"
    example_wear: ClassVar[dict | None] = None

    kind: Literal["rooms"]
    count: int = Field(5, ge=1, le=1000, description="K, the number of rooms drawn (when no files are given).")
    height: int = Field(32, ge=12, le=MAX_SIDE, description="Rows of cells of a drawn room.")
    width: int = Field(32, ge=12, le=MAX_SIDE, description="Columns of cells of a drawn room.")
    cell_m: float = Field(0.1, gt=0, le=100, description="Side of a cell, m.")
    files: list[str] | None = Field(
        None, max_length=1000, description="Rooms read from text files ('#' occupied, '.' free) instead of drawn."
    )
    layout_seed: int | None = Field(
        None, ge=0, lt=2**63, description="The rooms' own seed; default drawn from the run's seed (the plant's stream)."
    )
    sensor: SonarConfig = Field(SonarConfig(kind="sonar"), description="The sonar.")

    @model_validator(mode="after")
    def _files(self) -> RoomsConfig:
        if self.files is not None and not self.files:
            raise ValueError("files: give at least one room file, or leave it out to draw count rooms")
        return self

    @property
    def cells(self) -> int:
        """Cells of a room: of the files' rooms when given, else of a drawn one."""
        given = self.read()
        return int(given[0][0].size) if given else self.height * self.width

    def problems(self) -> list[str]:
        try:
            self.read()
        except SpecError as exc:
            return exc.problems
        return []

    def read(self) -> tuple[np.ndarray, Layout] | None:
        """The rooms of ``files`` and their layout (None when they are drawn)."""
        if self.files is None:
            return None
        rooms = [read_room(Path(f)) for f in self.files]
        shapes = {r.shape for r in rooms}
        if len(shapes) != 1:
            raise SpecError(
                [f"plant.files: the rooms have different sizes {sorted(shapes)}; every room needs the same"]
            )
        h, w = rooms[0].shape
        free_bottom = np.flatnonzero(~rooms[0][-1])
        if not free_bottom.size:
            raise SpecError([f"plant.files: {self.files[0]}: no door (no free cell on the bottom row)"])
        door = (int(free_bottom[0]), int(free_bottom[-1]))
        layout = Layout(h, w, door)
        for f, r in zip(self.files, rooms, strict=True):
            if not np.array_equal(np.flatnonzero(~r[-1]), free_bottom):
                raise SpecError([f"plant.files: {f}: its door is not where the first room's is (columns {door})"])
            if r[layout.entry]:
                raise SpecError([f"plant.files: {f}: the cell inside the door {layout.entry} is occupied: no way in"])
        return np.stack(rooms), layout

    def build(self, perturb: Sequence = (), rng: np.random.Generator | None = None) -> Rooms:
        sonar = self.sensor.build(self.cell_m)
        given = self.read()
        if given is not None:
            rooms, layout = given
            return Rooms(rooms, layout, sonar, pending=list(perturb))
        layout = Layout(self.height, self.width, door_of(self.width))
        seed = self.layout_seed if self.layout_seed is not None else (rng or np.random.default_rng(0)).integers(2**63)
        gen = np.random.default_rng(seed)
        rooms = np.stack([generate_room(layout, gen) for _ in range(self.count)])
        return Rooms(rooms, layout, sonar, pending=list(perturb))
