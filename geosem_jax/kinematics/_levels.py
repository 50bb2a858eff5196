"""The tree level by level: a schedule of per-depth index arrays, and full-tree FK on it.

A model's steps (one per link but the base, see ``_model``) are evaluated relative to their
*anchor*, the nearest moving ancestor: ``T_base_link = T_base_anchor @ local(value)``. A
step's *depth* is the number of moving joints above it; its anchor is then a moving step one
depth up (or the base, at depth 0). All steps of one depth can be computed at once from the
poses of the depth above:

1. one gather of the anchors' poses from the previous depth's array;
2. one batched joint-transform formula for all the depth's joints (each family of joint types
   one formula, fixed links included: see `ScalarMotion`);
3. one composition, materialised as one ``(7, k, *batch)`` array.

The compiled program has a few operations per depth, so its size (and compile time) grows with
the depth of the tree, not with its number of links; the last operation writes the poses of
all links, in link order, as ONE ``(*batch, L, 8)`` array (``SE3`` storage).

`LevelSchedule` is the reusable part: velocity and dynamics passes walk the same
per-depth index arrays (`levels`, forward; reversed for the backward
passes), from ``model.level_schedule()``.
"""

from dataclasses import dataclass
from typing import Any

import jax.numpy as jnp
import numpy as np
from jax import lax

from geosem_jax._backend import computed_once
from geosem_jax._se3 import SE3
from geosem_jax._se3 import se3_compose as _compose
from geosem_jax.kinematics._joints import Components

__all__ = ["Level", "LevelSchedule", "level_link_poses"]


def _frozen(values: Any, dtype: Any) -> np.ndarray:
    array = np.array(values, dtype=dtype)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Level:
    """The steps of one depth (all arrays of length ``k``, in the order of this level's rows).

    ``steps``: the model's step indices; ``links``: their rows in ``model.links``
    (``steps + 1``; row 0 is the base); ``anchors``: each one's anchor step (``-1`` for the
    base); ``anchor_links``: the anchor's row in ``model.links`` (``0`` for the base);
    ``anchor_rows``: the anchor's row in the previous level (``-1`` at depth 0, whose anchors
    are all the base); ``moving``: whether the step's joint moves (the others are fixed-joint
    links: anchors of nothing); ``columns``: the step's column in ``q`` (``-1`` if it does not
    move), ``multiplier``/``offset``: its value is ``multiplier * q[column] + offset``;
    ``groups``: ``(formula, start, stop)``, the rows evaluated by each joint-type formula
    (contiguous; one group per level while every joint type shares one formula).
    """

    depth: int
    steps: np.ndarray
    links: np.ndarray
    anchors: np.ndarray
    anchor_links: np.ndarray
    anchor_rows: np.ndarray
    moving: np.ndarray
    columns: np.ndarray
    multiplier: np.ndarray
    offset: np.ndarray
    groups: tuple[tuple[Any, int, int], ...]

    def __len__(self) -> int:
        return len(self.steps)


class LevelSchedule:
    """The steps of a model by depth: ``levels[d]`` holds the steps below ``d`` moving joints.

    Built once per model (``model.level_schedule()``). ``levels`` run from the base down: a
    forward pass (poses, velocities) visits them in order, each level reading only the one
    above (``anchor_rows``); a backward pass (forces) in reverse, scattering into the anchors.
    ``order``: every step in level-major order (the rows of the concatenated levels, after the
    base's row 0); ``link_order``: for each row of ``model.links``, its row in
    ``[base, *order]`` (a permutation: ``concatenated[link_order]`` is in link order).
    ``formula_rows``: for each joint-type formula, its steps in level-major order (each
    level's group of that formula is a contiguous slice ``[start:stop]`` of them).
    """

    __slots__ = ("levels", "order", "link_order", "formula_rows", "n_links")

    def __init__(self, steps: tuple[Any, ...]) -> None:
        depth_of: list[int] = []
        for step in steps:
            anchor_depth = -1 if step.anchor < 0 else depth_of[step.anchor]
            depth_of.append(anchor_depth + 1)
        n_levels = 1 + max(depth_of, default=-1)
        formulas: list[Any] = []
        for step in steps:
            if step.kind.motion not in formulas:
                formulas.append(step.kind.motion)
        formula_rows: dict[Any, list[int]] = {f: [] for f in formulas}
        levels: list[Level] = []
        row_in_level: dict[int, int] = {}
        for depth in range(n_levels):
            members = [i for i, d in enumerate(depth_of) if d == depth]
            # rows grouped by formula (in table order), tree order within a group
            members.sort(key=lambda i: formulas.index(steps[i].kind.motion))
            groups = []
            for formula in formulas:
                rows = [r for r, i in enumerate(members) if steps[i].kind.motion is formula]
                if rows:
                    start = len(formula_rows[formula])
                    formula_rows[formula].extend(members[r] for r in rows)
                    groups.append((formula, start, start + len(rows)))
            anchors = [steps[i].anchor for i in members]
            levels.append(
                Level(
                    depth=depth,
                    steps=_frozen(members, np.int64),
                    links=_frozen([i + 1 for i in members], np.int64),
                    anchors=_frozen(anchors, np.int64),
                    anchor_links=_frozen([a + 1 for a in anchors], np.int64),
                    anchor_rows=_frozen([row_in_level.get(a, -1) for a in anchors], np.int64),
                    moving=_frozen([steps[i].kind.moves for i in members], bool),
                    columns=_frozen([steps[i].column for i in members], np.int64),
                    multiplier=_frozen([steps[i].multiplier for i in members], np.float64),
                    offset=_frozen([steps[i].offset for i in members], np.float64),
                    groups=tuple(groups),
                )
            )
            row_in_level.update({i: r for r, i in enumerate(members)})
        self.levels: tuple[Level, ...] = tuple(levels)
        order = [int(i) for level in levels for i in level.steps]
        self.order = _frozen(order, np.int64)
        position = {step: row + 1 for row, step in enumerate(order)}
        self.link_order = _frozen([0, *(position[i] for i in range(len(steps)))], np.int64)
        self.formula_rows: dict[Any, np.ndarray] = {
            f: _frozen(rows, np.int64) for f, rows in formula_rows.items()
        }
        self.n_links = len(steps) + 1

    @property
    def depth(self) -> int:
        """The number of levels (the most moving joints on a path from the base, fixed-joint
        links below the deepest one included)."""
        return len(self.levels)


TILE = 512
"""At most this many lanes per tile of the level kernel's layout (measured on a 2-core AVX2
CPU at N = 1e4: 16 lanes 1.5x slower than 80 or more; 80 to N alike)."""


def tile_width(n: int) -> int:
    """The lanes ``T`` of the tiled layout for a batch of ``n`` configurations: the largest
    divisor of ``n`` up to `TILE`."""
    for width in range(min(n, TILE), 0, -1):
        if n % width == 0:
            return width
    return 1


def level_link_poses(
    schedule: LevelSchedule,
    steps: tuple[Any, ...],
    q: Any,
    root: Components,
    batch: tuple[int, ...],
    dtype: Any,
) -> SE3:
    """The poses of all links w.r.t. the frame of ``root`` (``T_root_base``), one ``SE3``
    batched ``(*batch, L)``, from the joint vector ``q`` ``(*batch, dof)`` (JAX only).

    ``batch`` and ``dtype`` are those of the result (``root`` may carry batch axes of its own,
    a base pose). Layout: the ``n`` configurations in ``M`` tiles of ``T`` lanes, every
    level's poses ``(7, M, k, T)`` (vectorised over the lanes, the joints' constants
    broadcast along them); each level is written into one level-major buffer
    ``(7, M, L, T)``, which one last kernel permutes into link order and interleaves into the
    ``(n, L, 8)`` storage: every access there is to a tile of a few kB.
    """
    n = int(np.prod(batch, dtype=np.int64))
    lanes = tile_width(n)
    tiles = n // lanes
    dof = q.shape[-1]
    q = jnp.broadcast_to(q, (*batch, dof)).reshape(tiles, lanes, dof).swapaxes(1, 2)
    # Each formula's joint data for all its steps at once (one kernel, e.g. the half angles).
    data = {
        formula: formula.values(q, [steps[i] for i in rows], dtype)
        for formula, rows in schedule.formula_rows.items()
    }
    constants = {
        formula: formula.constants([steps[i] for i in rows], dtype)
        for formula, rows in schedule.formula_rows.items()
    }

    def tiled(c: Any) -> Any:  # a component of the root: a constant, or (tiles, 1, lanes)
        if isinstance(c, float):
            return c
        return jnp.broadcast_to(jnp.asarray(c, dtype), batch).reshape(tiles, 1, lanes)

    root_rows = tuple(tiled(c) for c in root)
    buffer = jnp.zeros((7, tiles, schedule.n_links, lanes), dtype)
    buffer = buffer.at[:, :, 0:1].set(
        jnp.stack([jnp.broadcast_to(c, (tiles, 1, lanes)) for c in root_rows])
    )
    previous: Any = None
    start = 1
    for level in schedule.levels:
        k = len(level)
        parts = [
            formula.local(data[formula], constants[formula], slice(first, stop))
            for formula, first, stop in level.groups
        ]
        local = parts[0] if len(parts) == 1 else _concatenated(parts, level, tiles, lanes)
        if level.depth == 0:
            anchor = root_rows
        else:
            anchor = _gathered(previous, level.anchor_rows)
        pose = _compose(anchor, local)
        shape = (tiles, k, lanes)
        stacked = computed_once(jnp.stack([jnp.broadcast_to(c, shape) for c in pose]))
        previous = tuple(stacked)
        buffer = lax.dynamic_update_slice(buffer, stacked, (0, 0, start, 0))
        start += k
    rows = buffer
    if not np.array_equal(schedule.link_order, np.arange(schedule.n_links)):
        rows = rows[:, :, schedule.link_order]
    stored = jnp.transpose(rows, (1, 3, 2, 0))  # (tiles, lanes, L, 7)
    stored = jnp.pad(stored, ((0, 0), (0, 0), (0, 0), (0, 1)))
    return SE3._from_stored(stored.reshape(*batch, schedule.n_links, 8))


def _concatenated(parts: list[Any], level: Level, tiles: int, lanes: int) -> Components:
    """The local transforms of the formula groups of one level, side by side."""
    return tuple(
        jnp.concatenate(
            [
                jnp.broadcast_to(part[c], (tiles, stop - first, lanes))
                for part, (_, first, stop) in zip(parts, level.groups, strict=True)
            ],
            axis=1,
        )
        for c in range(7)
    )


MAX_PIECES = 16
"""Up to this many slices and broadcasts gather a level's anchors, beyond it an XLA gather."""


def _gathered(previous: Components, rows: np.ndarray) -> Components:
    """The rows ``rows`` (non-decreasing: siblings share their anchor) of the previous
    level's pose components ``(M, k', T)``: consecutive runs sliced, repeated rows
    broadcast, the pieces concatenated (static slices fuse into the consumer, where a gather
    would not)."""
    tiles, lanes = previous[0].shape[0], previous[0].shape[2]
    pieces: list[tuple[int, int, int]] = []  # (first row, rows, copies)
    i = 0
    while i < len(rows):
        j = i
        while j + 1 < len(rows) and rows[j + 1] == rows[j] + 1:
            j += 1
        if j > i:
            pieces.append((int(rows[i]), j - i + 1, 1))
            i = j + 1
            continue
        while j + 1 < len(rows) and rows[j + 1] == rows[i]:
            j += 1
        pieces.append((int(rows[i]), 1, j - i + 1))
        i = j + 1

    if len(pieces) > MAX_PIECES:
        # Anchors scattered over a wide level: one gather (its compiled size does not grow
        # with the pieces; a concatenation of hundreds of slices took minutes to compile).
        return tuple(jnp.take(c, jnp.asarray(rows), axis=1) for c in previous)

    def gather(component: Any) -> Any:
        parts = [
            jnp.broadcast_to(component[:, first : first + count], (tiles, count * copies, lanes))
            for first, count, copies in pieces
        ]
        return parts[0] if len(parts) == 1 else jnp.concatenate(parts, axis=1)

    return tuple(gather(c) for c in previous)


def _is_run(indices: np.ndarray) -> bool:
    """``indices`` are consecutive (a slice, cheaper than a gather)."""
    return bool(len(indices)) and np.array_equal(
        indices, np.arange(indices[0], indices[0] + len(indices))
    )
