"""A frame graph: a semantic tf tree whose lookups are resolved while JAX traces.

A [`FrameGraph`][] holds Poses (and [`PoseTrajectory`][] time series) as edges between
frames, the ``(point, orientation_frame, body)`` ends of each Pose. Its structure (frames,
edges, semantics) is static pytree metadata and its coordinates are the leaves, so a lookup
finds its path in Python while JAX traces and composes the edges: their semantics with the
rules of ``gs.inverse`` and of ``gs.compose`` in matrix order (``@`` on semantics), so the
result's semantics are inferred and checked by the library's rules; their coordinates with
``SE3.inverse`` and ``@``, so the compiled program is the hand-written chain of products.

The graph is a forest (undirected: an edge may be stored in either direction), so every
lookup between connected frames has exactly one answer.
"""

import difflib
from collections.abc import Iterable, Iterator, Sequence
from typing import Any, cast

import jax
import jax.numpy as jnp
import numpy as np

from geosem_jax._coordinate_adapters import coordinate_ops
from geosem_jax._errors import SemanticError
from geosem_jax._interpolation import PoseTrajectory
from geosem_jax._operations import compose, inverse
from geosem_jax._quaternion import quat_conjugate, quat_multiply
from geosem_jax._relations import (
    AngularVelocity,
    Force,
    LinearVelocity,
    Pose,
    Position,
    Relation,
    Torque,
    Twist,
    Wrench,
)
from geosem_jax._se3 import SE3
from geosem_jax._semantics import (
    PoseCoordinatesSemantics,
    PositionCoordinatesSemantics,
    TwistCoordinatesSemantics,
)

__all__ = ["Frame", "FrameGraph", "FrameLookupError"]

Frame = tuple[str, str, str]
"""A frame of the graph: ``(point, orientation_frame, body)``."""

Edge = Pose | PoseTrajectory

_VECTOR_RELATIONS = (Position, LinearVelocity, AngularVelocity, Twist, Force, Torque, Wrench)
_LISTED = 12  # frames listed per connected component in an error message


def _product(a: SE3, b: SE3) -> SE3:
    return a @ b


def _inverse(a: SE3) -> SE3:
    return a.inverse()


_JITTED = {kernel: jax.jit(kernel) for kernel in (_product, _inverse)}


def _kernel(kernel: Any, *args: SE3) -> SE3:
    """``kernel(*args)``, jitted for JAX coordinates so that a lookup traces each SE3 kernel
    once per shape and dtype instead of once per edge (see `benchmarks/frame_graph.py`);
    inside an outer ``jit`` XLA inlines the calls, so the optimised HLO is the hand-written
    product's (``tests/test_frame_graph.py``). CasADi coordinates take the plain kernel."""
    if not all(isinstance(arg, SE3) for arg in args):
        # Foreign coordinates (NumPy matrices, jaxlie): their registered adapter computes
        # (issue 28.17: an inverted NumPy/jaxlie edge raised AttributeError on `.ops`).
        ops = coordinate_ops(args[0], "SE3", "Pose")
        return ops.inverse(args[0]) if kernel is _inverse else ops.compose(*args)
    if all(arg.ops.is_jax for arg in args):
        return cast(SE3, _JITTED[kernel](*args))
    return cast(SE3, kernel(*args))


FOLDED_PATH = 48
"""Paths longer than this multiply their edges of one shape and dtype in one ``lax.scan``
(compile time independent of the length: 1000 edges compiled in 12.6 s unrolled); shorter
ones unroll the products, which XLA fuses into the hand-written product's HLO."""


def _foldable(c: Any, like: Any) -> bool:
    """Whether ``c`` joins a fold of coordinates like ``like``: JAX SE3 of one shape and
    dtype (then every partial product has that shape, and the batch shapes broadcast)."""
    return (
        isinstance(c, SE3)
        and isinstance(like, SE3)
        and c.ops.is_jax
        and like.ops.is_jax
        and jnp.shape(c.parameters()) == jnp.shape(like.parameters())
        and c.dtype == like.dtype
    )


def _fold_product(folded: list[tuple[SE3, bool]]) -> SE3:
    """``c_k @ … @ c_2 @ c_1`` of ``folded`` ``[(c_1, inverted_1), …]`` (each inverted where
    marked), by one ``lax.scan`` over the stacked parameters."""
    parameters = jnp.stack([c.parameters() for c, _ in folded])
    inverted = np.array([flag for _, flag in folded])
    stacked = SE3.from_parameters(parameters)
    if inverted.any():
        flip = jnp.asarray(inverted).reshape((-1,) + (1,) * (parameters.ndim - 1))
        parameters = jnp.where(flip, stacked.inverse().parameters(), parameters)

    def multiply(total: Any, p: Any) -> tuple[Any, None]:
        return (SE3.from_parameters(p) @ SE3.from_parameters(total)).parameters(), None

    total, _ = jax.lax.scan(multiply, parameters[0], parameters[1:])
    return SE3.from_parameters(total)


def _lift(edge: Pose, batch_axes: tuple[int, ...]) -> Pose:
    """``edge`` with its batch axes reshaped to ``batch_axes`` (the same elements, ones
    inserted in front), unchecked."""
    old = edge.batch_axes

    def reshape(leaf: Any) -> Any:
        return leaf.reshape(batch_axes + tuple(np.shape(leaf))[len(old) :])

    return Pose._make(edge.semantics, jax.tree_util.tree_map(reshape, edge.coordinates))


def _check_batches(
    semantics: Any, coordinates: Any, step: Any, c: Any, start: Frame, end: Frame
) -> None:
    """``ValueError`` naming the lookup, the two partial poses and their batch shapes unless
    they broadcast (issue 28.18: a raw ``mul got incompatible shapes`` before)."""
    a = Pose._make(step, c).batch_axes
    b = Pose._make(semantics, coordinates).batch_axes
    try:
        np.broadcast_shapes(a, b)
    except ValueError:
        raise ValueError(
            f"the lookup of {format_frame(end)} w.r.t. {format_frame(start)} composes {step} "
            f"(batch shape {a}) with {semantics} (batch shape {b}), and the batch shapes do "
            "not broadcast"
        ) from None


class FrameLookupError(SemanticError):
    """A lookup names a frame the graph does not hold, or two frames it does not connect."""


def format_frame(frame: Frame) -> str:
    """``(a,[a])|A`` as the paper prints the frame of a Pose."""
    point, orientation_frame, body = frame
    return f"({point},[{orientation_frame}])|{body}"


def _child(semantics: Any) -> Frame:
    return (semantics.point, semantics.orientation_frame, semantics.body)


def _parent(semantics: Any) -> Frame:
    return (semantics.ref_point, semantics.ref_orientation_frame, semantics.ref_body)


def _listing(frames: Sequence[Frame]) -> str:
    shown = ", ".join(format_frame(f) for f in frames[:_LISTED])
    more = len(frames) - _LISTED
    return shown + (f" and {more} more" if more > 0 else "")


class _Structure:
    """The static part of a graph: the semantics and kind of every edge, in insertion order.

    Frozen and hashable (hash computed once): it is the graph's pytree aux data, compared on
    every jit cache lookup. Adjacency, components and paths are derived from it and cached.
    """

    __slots__ = ("_key", "_hash", "_frames", "_adjacency", "_component", "_paths", "_by_name")

    def __init__(self, key: tuple[tuple[PoseCoordinatesSemantics, bool], ...]) -> None:
        self._key = key
        self._hash = hash(key)
        frames: dict[Frame, None] = {}
        adjacency: dict[Frame, list[tuple[Frame, int]]] = {}
        for index, (semantics, _) in enumerate(key):
            child, parent = _child(semantics), _parent(semantics)
            for frame in (parent, child):
                frames.setdefault(frame, None)
                adjacency.setdefault(frame, [])
            adjacency[child].append((parent, index))
            adjacency[parent].append((child, index))
        self._frames = tuple(frames)
        self._adjacency = adjacency
        component: dict[Frame, int] = {}
        for root in self._frames:
            if root in component:
                continue
            label = len(set(component.values()))
            stack = [root]
            component[root] = label
            while stack:
                for neighbour, _ in adjacency[stack.pop()]:
                    if neighbour not in component:
                        component[neighbour] = label
                        stack.append(neighbour)
        self._component = component
        by_name: dict[str, list[Frame]] = {}
        for frame in self._frames:
            by_name.setdefault(frame[0], []).append(frame)
        self._by_name = by_name
        self._paths: dict[tuple[Frame, Frame], tuple[tuple[Frame, int], ...]] = {}

    def __eq__(self, other: object) -> bool:
        return self is other or (
            isinstance(other, _Structure) and self._hash == other._hash and self._key == other._key
        )

    def __hash__(self) -> int:
        return self._hash

    @property
    def key(self) -> tuple[tuple[PoseCoordinatesSemantics, bool], ...]:
        return self._key

    @property
    def frames(self) -> tuple[Frame, ...]:
        return self._frames

    def neighbours(self, frame: Frame) -> list[tuple[Frame, int]]:
        return self._adjacency[frame]

    def connected(self, a: Frame, b: Frame) -> bool:
        return (
            a in self._component
            and b in self._component
            and (self._component[a] == self._component[b])
        )

    def component_of(self, frame: Frame) -> list[Frame]:
        label = self._component[frame]
        return [f for f in self._frames if self._component[f] == label]

    def resolve(self, name: Any, role: str) -> Frame:
        """The frame named by a point name (unique in the graph) or a full triple."""
        if isinstance(name, str):
            matches = self._by_name.get(name, [])
            if len(matches) == 1:
                return matches[0]
            if matches:
                raise FrameLookupError(
                    f"Lookup of frame {name!r} ({role}) in the frame graph",
                    [
                        f"{name!r} names {len(matches)} frames: {_listing(matches)}; pass the "
                        "(point, orientation_frame, body) triple of the one meant"
                    ],
                )
            close = difflib.get_close_matches(name, list(self._by_name), n=3, cutoff=0.5)
            hint = [format_frame(f) for c in close for f in self._by_name[c]]
            raise FrameLookupError(
                f"Lookup of frame {name!r} ({role}) in the frame graph",
                [_unknown(repr(name), hint, self._frames)],
                hint=f"did you mean {' or '.join(hint)}?" if hint else None,
            )
        if (
            isinstance(name, tuple)
            and len(name) == 3
            and all(isinstance(part, str) for part in name)
        ):
            frame = cast(Frame, name)
            if frame in self._adjacency:
                return frame
            text = format_frame(frame)
            known = {format_frame(f): f for f in self._frames}
            close = difflib.get_close_matches(text, list(known), n=3, cutoff=0.5)
            raise FrameLookupError(
                f"Lookup of frame {text} ({role}) in the frame graph",
                [_unknown(text, close, self._frames)],
                hint=_near_misses([frame], list(self._frames), unknown=True),
            )
        raise TypeError(
            f"a frame is named by its point name (str) or its (point, orientation_frame, body) "
            f"triple of str, got {name!r} ({role})"
        )

    def path(self, start: Frame, end: Frame) -> tuple[tuple[Frame, int], ...]:
        """The frames after ``start`` on the unique path to ``end``, each with the edge index
        that reaches it. Raises [`FrameLookupError`][] if they are not connected."""
        cached = self._paths.get((start, end))
        if cached is not None:
            return cached
        if not self.connected(start, end):
            of_side, wrt_side = self.component_of(end), self.component_of(start)
            raise FrameLookupError(
                f"Lookup of the pose of {format_frame(end)} w.r.t. {format_frame(start)} in "
                "the frame graph",
                [
                    f"{format_frame(end)} and {format_frame(start)} are not connected: "
                    f"{format_frame(end)} is connected to [{_listing(of_side)}] "
                    f"and {format_frame(start)} to [{_listing(wrt_side)}]"
                ],
                hint=_near_misses(of_side, wrt_side),
            )
        came_from: dict[Frame, tuple[Frame, int] | None] = {start: None}
        queue = [start]
        for frame in queue:
            if frame == end:
                break
            for neighbour, index in self._adjacency[frame]:
                if neighbour not in came_from:
                    came_from[neighbour] = (frame, index)
                    queue.append(neighbour)
        steps: list[tuple[Frame, int]] = []
        frame = end
        while frame != start:
            previous = came_from[frame]
            assert previous is not None
            steps.append((frame, previous[1]))
            frame = previous[0]
        path = tuple(reversed(steps))
        self._paths[(start, end)] = path
        return path


def _unknown(text: str, close: Sequence[str], frames: Sequence[Frame]) -> str:
    if close:
        return f"{text} names no frame of the graph; the closest known: {', '.join(close)}"
    return f"{text} names no frame of the graph; the known frames: [{_listing(list(frames))}]"


_ROLES = ("point", "orientation frame", "body")
_NEAR_PAIRS = 40_000  # frame pairs compared by spelling (beyond: exact one-label misses only)


def _differing(a: Frame, b: Frame) -> list[int]:
    return [i for i in range(3) if a[i] != b[i]]


def _alike(x: str, y: str) -> bool:
    """Two labels a user would take for one: equal but for case, or close in spelling."""
    return x.casefold() == y.casefold() or difflib.SequenceMatcher(None, x, y).ratio() >= 0.75


def _near_misses(
    side: Sequence[Frame], other: Sequence[Frame], unknown: bool = False
) -> str | None:
    """The hint naming frames of ``side`` and ``other`` that differ in one label, or whose
    differing labels look alike, e.g. ``(camera,[camera])|camera`` and
    ``(camera,[camera])|Camera`` share the point and frame but not the body (issue 27.3).
    ``unknown``: ``side`` is a frame the graph does not hold (a "did you mean")."""
    found: list[tuple[int, Frame, Frame]] = []
    if len(side) * len(other) <= _NEAR_PAIRS:
        for a in side:
            for b in other:
                differ = _differing(a, b)
                if differ and (len(differ) == 1 or all(_alike(a[i], b[i]) for i in differ)):
                    found.append((len(differ), a, b))
    else:  # large components: only frames equal in two labels, found by an index
        index: dict[tuple[int, str, str], list[Frame]] = {}
        for b in other:
            for skip in range(3):
                kept = [b[i] for i in range(3) if i != skip]
                index.setdefault((skip, kept[0], kept[1]), []).append(b)
        for a in side:
            for skip in range(3):
                kept = [a[i] for i in range(3) if i != skip]
                found.extend((1, a, b) for b in index.get((skip, kept[0], kept[1]), []) if b != a)
    if not found:
        return None
    found.sort(key=lambda item: item[0])
    lines = []
    for _, a, b in found[:3]:
        differ = _differing(a, b)
        same = [_ROLES[i] for i in range(3) if i not in differ]
        pairs = list(dict.fromkeys(f"{a[i]!r} vs {b[i]!r}" for i in differ))
        roles = " and ".join(_ROLES[i] for i in differ)
        relation = (
            f"share the {' and '.join(same)} but not the {roles}"
            if same
            else (f"differ only in the spelling of the {roles}")
        )
        line = f"{format_frame(a)} and {format_frame(b)} {relation} ({', '.join(pairs)})"
        lines.append(line + (f": did you mean {format_frame(b)}?" if unknown else ""))
    advice = (
        ""
        if unknown
        else ": one of their edges probably misspells a label; fix it so that they are one frame"
    )
    return "; ".join(lines) + advice


class FrameGraph:
    """A forest of frames joined by Poses: ``FrameGraph(relations=())``.

    ``relations`` are [`Pose`][] and [`PoseTrajectory`][] edges, added in order
    ([`add`][]). The graph is immutable; [`add`][] and [`add_robot`][] return new graphs.
    As a pytree its leaves are the edges' coordinates (and sample times) and its static aux
    data the edges' semantics, so ``jax.jit`` traces a lookup once per graph structure.

    Lookups (``T_wrt_of = graph.pose(of, wrt).coordinates``, ``p_wrt = T_wrt_of @ p_of``)::

        graph = gs.FrameGraph([camera_on_wrist, wrist_on_base, object_in_camera])
        graph.pose("object", "base")     # gs.compose of the three edges, checked
    """

    __slots__ = ("_structure", "_edges", "_motion")
    _structure: _Structure
    _edges: tuple[Edge, ...]
    _motion: "_Motion"

    def __init__(self, relations: Iterable[Edge] = ()) -> None:
        graph = _EMPTY
        for relation in relations:
            graph = graph.add(relation)
        object.__setattr__(self, "_structure", graph._structure)
        object.__setattr__(self, "_edges", graph._edges)
        object.__setattr__(self, "_motion", graph._motion)

    @classmethod
    def _make(
        cls, structure: _Structure, edges: tuple[Any, ...], motion: "_Motion | None" = None
    ) -> "FrameGraph":
        obj = object.__new__(cls)
        object.__setattr__(obj, "_structure", structure)
        object.__setattr__(obj, "_edges", tuple(edges))
        object.__setattr__(obj, "_motion", _NO_MOTION if motion is None else motion)
        return obj

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("FrameGraph is immutable")

    def __reduce__(self) -> tuple[Any, ...]:
        # __setattr__ is disabled: rebuild from the edges (pickle, copy, deepcopy; issue 28.12).
        return (FrameGraph, (self._edges,))

    # -- building -----------------------------------------------------------------------------
    def add(self, relation: Edge) -> "FrameGraph":
        """A new graph with the edge ``relation``: a Pose or a [`PoseTrajectory`][].

        The edge joins the Pose's frame ``(point, orientation_frame, body)`` to its reference
        frame. An edge between two frames the graph already connects (a loop) raises
        [`SemanticError`][] naming the existing path: every lookup has one answer.
        """
        if not isinstance(relation, (Pose, PoseTrajectory)):
            raise TypeError(
                "a FrameGraph edge is a gs.Pose or a gs.PoseTrajectory, got "
                f"{type(relation).__name__}"
            )
        semantics = cast(PoseCoordinatesSemantics, relation.semantics)
        child, parent = _child(semantics), _parent(semantics)
        subject = f"Adding {semantics} to the frame graph"
        if child == parent:
            raise SemanticError(
                subject, [f"The frame and the reference frame are both {format_frame(child)}"]
            )
        if self._structure.connected(child, parent):
            path = [parent, *(frame for frame, _ in self._structure.path(parent, child))]
            via = [
                str(self._structure.key[index][0])
                for _, index in self._structure.path(parent, child)
            ]
            raise SemanticError(
                subject,
                [
                    f"{format_frame(child)} and {format_frame(parent)} are already connected "
                    f"by the path {' -> '.join(format_frame(f) for f in path)} (edges "
                    f"{', '.join(via)}); a frame graph is a forest, so that every lookup has "
                    "exactly one answer"
                ],
            )
        structure = _Structure(
            (*self._structure.key, (semantics, isinstance(relation, PoseTrajectory)))
        )
        return FrameGraph._make(structure, (*self._edges, relation), self._motion)

    def add_robot(
        self,
        tree: Any,
        q: Any,
        qdot: Any = None,
        base_pose: Pose | None = None,
        prefix: str = "",
    ) -> "FrameGraph":
        """A new graph with an edge per link of ``tree`` at joint values ``q`` (batched).

        ``tree`` is a ``gs.KinematicTree`` or ``gs.KinematicChain``: each link's edge is its
        ``tree.forward_kinematics(q)`` pose ``Pose((link,[link])|link,(base,[base])|base,
        [base])`` (one fused kernel; a lookup between two links composes two edges, a lookup
        of a link w.r.t. the base is forward kinematics exactly). ``prefix`` is prepended to
        every frame and body label (two robots of one URDF in one scene). ``base_pose``, a
        Pose of the robot's base w.r.t. a scene frame (``Pose((base,[base])|base,
        (w,[w])|W,[w])``), is added as the edge from the base to the scene (a static edge).

        ``qdot`` (joint velocities, batched as ``q``) gives each link's edge its twist,
        ``tree.velocities(q, qdot)``, for [`velocity`][]; without it the robot's edges have
        no velocity, and a velocity lookup through one raises [`FrameLookupError`][].
        """
        if not isinstance(prefix, str):
            raise TypeError(f"prefix must be a str, got {type(prefix).__name__}")
        poses = tree.forward_kinematics(q)
        twists = None if qdot is None else tree.velocities(q, qdot)
        graph = self
        base: Frame | None = None
        for link, pose in poses.items():
            if prefix:
                labels = [prefix + label for label in pose.semantics.labels]
                pose = Pose(PoseCoordinatesSemantics(*labels), pose.coordinates)
            semantics = cast(PoseCoordinatesSemantics, pose.semantics)
            base = _parent(semantics)
            if _child(semantics) != base:  # the base link's own pose is the identity
                graph = graph.add(pose)
                index = len(graph._edges) - 1
                twist = None if twists is None else twists[link]
                if twist is not None and prefix:
                    labels = [prefix + label for label in twist.semantics.labels]
                    twist = Twist(TwistCoordinatesSemantics(*labels), twist.coordinates)
                graph = FrameGraph._make(
                    graph._structure, graph._edges, graph._motion.with_edge(index, twist)
                )
        if base_pose is not None:
            if not isinstance(base_pose, Pose):
                raise TypeError(f"base_pose must be a gs.Pose, got {type(base_pose).__name__}")
            if base is not None and _child(cast(PoseCoordinatesSemantics, base_pose.semantics)) != (
                base
            ):
                raise SemanticError(
                    f"Adding the base pose {base_pose.semantics} of the robot to the frame graph",
                    [
                        f"The point, orientation frame and body of {base_pose.semantics} have "
                        f"to be the robot's base frame {format_frame(base)}"
                    ],
                )
            graph = graph.add(base_pose)
        return graph

    # -- description --------------------------------------------------------------------------
    @property
    def frames(self) -> tuple[Frame, ...]:
        """Every frame ``(point, orientation_frame, body)``, in the order they were added."""
        return self._structure.frames

    @property
    def edges(self) -> tuple[Edge, ...]:
        """The stored edges (Poses and PoseTrajectories), in the order they were added."""
        return self._edges

    def __len__(self) -> int:
        return len(self._edges)

    def __contains__(self, frame: object) -> bool:
        try:
            self._structure.resolve(frame, "frame")
        except (FrameLookupError, TypeError):
            return False
        return True

    # -- lookups ------------------------------------------------------------------------------
    def pose(self, of: Any, wrt: Any, time: Any = None) -> Any:
        """The Pose of frame ``of`` w.r.t. frame ``wrt``, composed along the unique path.

        ``of`` and ``wrt`` are point names (when unique in the graph) or ``(point,
        orientation_frame, body)`` triples. The result is ``Pose((of)|O,(wrt)|W,[wrt])``
        with coordinates ``T_wrt_of``, the product of the edges from ``wrt`` to ``of`` (each
        used as stored or inverted), multiplied from the ``of`` end as the paper's outline
        does (``T_w_a @ (T_a_b @ T_b_of)``), every step checked by the rules of
        ``gs.inverse`` and of ``gs.compose`` in matrix order (``@`` on the semantics).
        ``pose(x, x)`` is the identity with ``x``'s semantics.

        Without ``time`` the path must hold only static edges. With ``time`` (a scalar or an
        array of shape ``(*time,)``) every [`PoseTrajectory`][] on the path is interpolated
        at it ([`PoseTrajectory.at`][]) and the result is ``(pose, valid)``: ``valid``
        (shape ``(*time,)``) is false where ``time`` lies outside an edge's span. Unknown or
        disconnected frames raise [`FrameLookupError`][] while tracing.
        """
        start = self._structure.resolve(wrt, "wrt")
        end = self._structure.resolve(of, "of")
        path = self._structure.path(start, end) if start != end else ()
        valid: Any = None
        timed = time is not None and any(
            isinstance(self._edges[index], PoseTrajectory) for _, index in path
        )
        time_axes: tuple[int, ...] = ()
        if time is not None:
            time_axes = tuple(np.shape(time))
            valid = jnp.ones(time_axes, bool)
        # The result's batch axes are (*time, *batch) with batch the broadcast of the edges'
        # own batch axes: each edge is lifted to that rank (issue 28.3: a static batched edge
        # was paired with the time axis of a trajectory's lookup).
        rank = max((len(self._edges[index].batch_axes) for _, index in path), default=0)
        semantics: Any = None
        coordinates: Any = None
        folded: list[tuple[SE3, bool]] | None = None  # a long path's edges of one shape
        # From the `of` end towards `wrt`, as the paper's outline: T_w_a @ (T_a_b @ T_b_of).
        for nxt, index in reversed(path):
            edge = self._edges[index]
            edge_axes = edge.batch_axes
            if isinstance(edge, PoseTrajectory):
                if time is None:
                    raise ValueError(
                        f"the lookup of {format_frame(end)} w.r.t. {format_frame(start)} "
                        f"passes the time series {edge.semantics}: pass time="
                    )
                edge, inside = edge.at(time)
                valid = valid & inside
                if len(edge_axes) < rank:
                    edge = _lift(edge, (*time_axes, *(1,) * (rank - len(edge_axes)), *edge_axes))
            elif timed:
                edge = _lift(
                    edge, ((1,) * len(time_axes) + (1,) * (rank - len(edge_axes))) + edge_axes
                )
            # The edge as Pose(nxt w.r.t. the frame before it): stored that way, or inverted
            # (gs.inverse's rule on the semantics, SE3.inverse on the coordinates).
            step: Any = edge.semantics
            c = edge.coordinates
            inverted = _child(step) != nxt
            if inverted:
                step = inverse(step)
            starts_fold = semantics is None and len(path) > FOLDED_PATH and _foldable(c, c)
            if starts_fold or (folded is not None and _foldable(c, folded[0][0])):
                # gs.compose's rule in matrix order (step @ result), checked on the semantics;
                # the coordinates are multiplied after the loop, in one scan
                semantics = step if semantics is None else step @ semantics
                folded = [] if folded is None else folded
                folded.append((c, inverted))
                continue
            if inverted:
                c = _kernel(_inverse, c)
            if semantics is None:
                semantics, coordinates = step, c
            else:
                if folded is not None:  # an edge of another shape: multiply what is folded
                    coordinates, folded = _fold_product(folded), None
                _check_batches(semantics, coordinates, step, c, start, end)
                # gs.compose's rule in matrix order (step @ result), checked on the semantics.
                semantics, coordinates = step @ semantics, _kernel(_product, c, coordinates)
        if folded is not None:
            coordinates = _fold_product(folded)
        if semantics is None:
            identity = self._identity(start, time)
            return identity if time is None else (identity, valid)
        result = Pose(semantics, coordinates)
        if time is None:
            return result
        if not any(isinstance(self._edges[index], PoseTrajectory) for _, index in path):
            # Static edges hold for all time: the pose repeated over the time axes.
            batch = (*jnp.shape(time), *result.batch_axes)
            result = Pose(result.semantics, result.coordinates.broadcast_to(batch))
        return result, valid

    def _identity(self, frame: Frame, time: Any) -> Pose:
        point, orientation_frame, body = frame
        semantics = PoseCoordinatesSemantics(
            point, orientation_frame, body, point, orientation_frame, body, orientation_frame
        )
        dtype = self._dtype()
        batch = () if time is None else tuple(jnp.shape(time))
        return Pose(semantics, SE3.identity(batch, dtype))

    def _dtype(self) -> Any:
        for edge in self._edges:
            pose = edge.pose if isinstance(edge, PoseTrajectory) else edge
            return pose.coordinates.dtype
        return None

    def express(self, relation: Relation, frame: Any, time: Any = None) -> Any:
        """``relation`` (a vector relation) re-expressed in the orientation of ``frame``.

        ``relation.change_coordinate_frame(graph.pose(c, frame).orientation())`` where ``c``
        is the graph frame whose orientation frame is ``relation``'s coordinate frame — so the
        rule of ``change_coordinate_frame`` checks it. Position, LinearVelocity,
        AngularVelocity, Twist, Force, Torque and Wrench only (a Pose is looked up with
        [`pose`][]). With ``time``, returns ``(relation, valid)`` as [`pose`][] does.
        """
        if not isinstance(relation, _VECTOR_RELATIONS):
            raise TypeError(
                "express re-expresses a vector relation (Position, LinearVelocity, "
                "AngularVelocity, Twist, Force, Torque, Wrench), got "
                f"{type(relation).__name__}; look poses up with graph.pose(of, wrt)"
            )
        current_name = relation.semantics.coordinate_frame
        current = [f for f in self.frames if f[1] == current_name]
        if len(current) != 1:
            reason = (
                f"no frame of the graph has the orientation frame [{current_name}]"
                if not current
                else f"[{current_name}] is the orientation frame of {_listing(current)}"
            )
            raise FrameLookupError(
                f"Lookup of the coordinate frame [{current_name}] of {relation.semantics} in "
                "the frame graph",
                [reason],
            )
        looked_up = self.pose(current[0], frame, time)
        pose, valid = (looked_up, None) if time is None else looked_up
        expressed = relation.change_coordinate_frame(pose.orientation())
        return expressed if time is None else (expressed, valid)

    # -- velocities ---------------------------------------------------------------------------
    def velocity(
        self, of: Any, wrt: Any, point: Any = None, frame: Any = None, time: Any = None
    ) -> Any:
        """The Twist of frame ``of``'s body w.r.t. frame ``wrt``'s body (tf2's
        ``lookupVelocity``), resolved while tracing.

        The linear velocity is that of the origin of ``point`` (default: ``of``'s origin),
        taken as a point of ``of``'s body; the coordinates are in ``frame``'s orientation
        (default: ``wrt``'s): ``Twist(point|Of,Wrt,[frame])``. It is the ``gs.compose`` of the
        twist of every edge on the path, each moved to the point (``change_point``) and frame
        (``change_coordinate_frame``) by the Twist rules, so the semantics are checked. Static
        edges move with zero twist; time-series edges with the derivative of their
        interpolation at ``time``; robot edges with the ``qdot`` given to [`add_robot`][]
        (an edge without one raises [`FrameLookupError`][] naming it). With ``time``,
        returns ``(twist, valid)`` as [`pose`][] does.
        """
        start = self._structure.resolve(wrt, "wrt")
        end = self._structure.resolve(of, "of")
        at = end if point is None else self._structure.resolve(point, "point")
        target = start if frame is None else self._structure.resolve(frame, "frame")
        path = self._structure.path(start, end) if start != end else ()
        valids: list[Any] = []

        def lookup(a: Frame, b: Frame) -> Pose:
            if time is None:
                return cast(Pose, self.pose(a, b))
            pose, valid = self.pose(a, b, time)
            valids.append(valid)
            return cast(Pose, pose)

        total: Any = None
        for nxt, index in path:
            edge = self._edges[index]
            semantics = cast(PoseCoordinatesSemantics, edge.semantics)
            child, parent = _child(semantics), _parent(semantics)
            twist = self._edge_twist(index, time)
            if child != nxt:
                twist = twist.inverse()
            s = twist.semantics
            offset = lookup(at, parent).coordinates.translation() - (
                lookup(child, parent).coordinates.translation()
            )
            position = Position(
                PositionCoordinatesSemantics(at[0], s.body, s.point, s.body, s.coordinate_frame),
                offset,
            )
            twist = twist.change_point(position)
            twist = twist.change_coordinate_frame(lookup(parent, target).orientation())
            total = twist if total is None else compose(total, twist)
        if total is None:
            still = TwistCoordinatesSemantics(at[0], end[2], start[2], target[1])
            batch = () if time is None else tuple(jnp.shape(time))
            total = Twist(still, jnp.zeros((*batch, 6), self._dtype() or float))
        if time is None:
            return total
        valid: Any = jnp.ones(jnp.shape(time), bool)
        for v in valids:
            valid = valid & v
        return total, valid

    def _edge_twist(self, index: int, time: Any) -> Twist:
        """The twist of edge ``index``'s child w.r.t. its parent, at the child's origin, in
        the parent's frame."""
        edge = self._edges[index]
        s = cast(PoseCoordinatesSemantics, edge.semantics)
        semantics = TwistCoordinatesSemantics(s.point, s.body, s.ref_body, s.ref_orientation_frame)
        if index in self._motion.twists:
            return self._motion.twists[index]
        if index in self._motion.missing:
            raise FrameLookupError(
                f"Velocity lookup through the robot edge {s} of the frame graph",
                [
                    f"The edge {s} has no velocity: the robot was added without qdot "
                    "(graph.add_robot(tree, q, qdot=...))"
                ],
            )
        if isinstance(edge, PoseTrajectory):
            if time is None:
                raise ValueError(
                    f"the velocity lookup passes the time series {edge.semantics}: pass time="
                )
            t = jnp.asarray(time, edge.times.dtype)
            pose, rate = jax.jvp(lambda t: edge.at(t)[0].coordinates, (t,), (jnp.ones_like(t),))
            q, dq = pose.wxyz_components, rate.wxyz_components
            w = quat_multiply(dq, quat_conjugate(q))[1:]
            xi = (*rate.xyz_components, 2.0 * w[0], 2.0 * w[1], 2.0 * w[2])
            return Twist(semantics, jnp.stack(jnp.broadcast_arrays(*xi), axis=-1))
        batch = edge.coordinates.batch_axes
        return Twist(semantics, jnp.zeros((*batch, 6), edge.coordinates.dtype))

    # -- printing -----------------------------------------------------------------------------
    def __str__(self) -> str:
        structure = self._structure
        lines = [f"FrameGraph: {len(self.frames)} frames, {len(self._edges)} edges"]
        stored_child = {_child(s) for s, _ in structure.key}
        seen: set[Frame] = set()
        for root in self.frames:
            if root in seen:
                continue
            members = structure.component_of(root)
            top = next((f for f in members if f not in stored_child), root)
            seen.update(members)
            lines.append(format_frame(top))
            lines.extend(self._subtree(top, None, ""))
        return "\n".join(lines)

    def _subtree(self, frame: Frame, parent: Frame | None, indent: str) -> Iterator[str]:
        below = [(f, i) for f, i in self._structure.neighbours(frame) if f != parent]
        for k, (child, index) in enumerate(below):
            last = k == len(below) - 1
            yield f"{indent}{'└── ' if last else '├── '}{format_frame(child)}  " + self._describe(
                index, child
            )
            yield from self._subtree(child, frame, indent + ("    " if last else "│   "))

    def _describe(self, index: int, child: Frame) -> str:
        edge = self._edges[index]
        semantics = edge.semantics
        text = str(semantics) if _child(semantics) == child else f"inverse of {semantics}"
        if isinstance(edge, PoseTrajectory):
            times = edge.times
            span = ""
            if isinstance(times, (np.ndarray, jax.Array)) and not isinstance(
                times, jax.core.Tracer
            ):
                span = f", t in [{float(times[0]):g}, {float(times[-1]):g}]"
            text += f"  [trajectory: {len(edge)} samples{span}]"
        batch = edge.batch_axes
        if batch:
            text += f"  [batch {batch}]"
        return text

    def __repr__(self) -> str:
        return f"FrameGraph(frames={len(self.frames)}, edges={len(self._edges)})"


class _Motion:
    """The twists of the robot edges of a graph: ``twists[i]`` the Twist of edge ``i``'s
    child w.r.t. its parent (at the child's origin, in the parent's frame), ``missing`` the
    robot edges added without ``qdot``. Other edges are static poses (zero twist) or time
    series (the derivative of their interpolation)."""

    __slots__ = ("twists", "missing")

    def __init__(self, twists: dict[int, Twist], missing: frozenset[int]) -> None:
        self.twists = twists
        self.missing = missing

    def with_edge(self, index: int, twist: Twist | None) -> "_Motion":
        if twist is None:
            return _Motion(self.twists, self.missing | {index})
        return _Motion({**self.twists, index: twist}, self.missing)

    def key(self) -> tuple[tuple[int, ...], frozenset[int]]:
        return tuple(sorted(self.twists)), self.missing


_NO_MOTION = _Motion({}, frozenset())
_EMPTY = FrameGraph._make(_Structure(()), ())


def _flatten_graph(graph: FrameGraph) -> tuple[Any, Any]:
    indices, missing = graph._motion.key()
    children = (graph._edges, tuple(graph._motion.twists[i] for i in indices))
    return children, (graph._structure, indices, missing)


def _unflatten_graph(aux: Any, children: Any) -> FrameGraph:
    structure, indices, missing = aux
    edges, twists = children
    motion = _Motion(dict(zip(indices, twists, strict=True)), missing)
    return FrameGraph._make(structure, tuple(edges), motion)


jax.tree_util.register_pytree_node(FrameGraph, _flatten_graph, _unflatten_graph)
