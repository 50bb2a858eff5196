"""``distance`` of two placed shapes and ``CollisionWorld``, the obstacles of a scene."""

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import jax
import jax.numpy as jnp

from geosem_jax._errors import report
from geosem_jax._frame_graph import FrameGraph
from geosem_jax._relations import Pose
from geosem_jax.collision._kernels import kernel_for, matrix_to_soa
from geosem_jax.collision._shapes import Shape, check_shape, kernel_kind, kernel_parameters

__all__ = ["CollisionWorld", "distance", "reference_of", "rotation_translation"]


def reference_of(pose: Pose) -> tuple[str, str, str, str]:
    """``(ref_point, ref_orientation_frame, ref_body, coordinate_frame)`` of a Pose."""
    s = pose.semantics
    return (s.ref_point, s.ref_orientation_frame, s.ref_body, s.coordinate_frame)


def check_pose(pose: Any, name: str) -> Pose:
    """``pose`` itself, or a ``TypeError`` naming the argument."""
    if not isinstance(pose, Pose):
        raise TypeError(f"{name} must be a gs.Pose placing the shape, got {type(pose).__name__}")
    return pose


def check_same_reference(subject: str, poses: Sequence[tuple[str, Pose]]) -> None:
    """Report (``SemanticError`` in mode ``"raise"``) unless all poses share one reference
    frame and coordinate frame: distances are computed from coordinates in one frame."""
    first_name, first = poses[0]
    reasons = []
    for name, pose in poses[1:]:
        if reference_of(pose) != reference_of(first):
            reasons.append(
                f"The reference point, reference orientation frame, reference body and "
                f"coordinate frame of {pose.semantics} ({name}) have to be equal to those of "
                f"{first.semantics} ({first_name})"
            )
    report(lambda: subject, reasons, "CoordSemantic")


def rotation_translation(pose: Pose) -> tuple[Any, Any]:
    """The rotation rows and translation components of a Pose's coordinates (see
    ``_kernels``: tuples of arrays of shape ``batch``)."""
    return matrix_to_soa(pose.coordinates.as_matrix())


def pair_distance(a: Shape, ra: Any, ta: Any, b: Shape, rb: Any, tb: Any, dtype: Any = None) -> Any:
    """The signed distance of two shapes from their rotations and translations (``_kernels``
    layout)."""
    kernel, swap = kernel_for(kernel_kind(a), kernel_kind(b))
    dtype = jnp.result_type(*ta) if dtype is None else dtype
    pa = tuple(jnp.asarray(v, dtype) for v in kernel_parameters(a))
    pb = tuple(jnp.asarray(v, dtype) for v in kernel_parameters(b))
    if swap:
        return kernel(rb, tb, pb, ra, ta, pa)
    return kernel(ra, ta, pa, rb, tb, pb)


def distance(a: Shape, pose_a: Pose, b: Shape, pose_b: Pose) -> jax.Array:
    """The signed distance between shape ``a`` placed by ``pose_a`` and ``b`` by ``pose_b``.

    Positive: the distance between the shapes; negative: minus the penetration depth (the
    shortest translation that separates them); shape ``(*batch,)``, the broadcast of the two
    poses' batch axes; float32 or float64 as the poses. Differentiable, with finite gradients
    at contact and at zero distance. Both poses must have the same reference frame and
    coordinate frame (``Pose((a,[a])|A,(w,[w])|W,[w])`` and ``Pose((b,[b])|B,(w,[w])|W,[w])``),
    else ``SemanticError``: a distance between coordinates in two frames would be wrong by
    the offset between them. Two half spaces: ``ValueError`` (no finite distance).

        collision.distance(Sphere(0.1), pose_a, Box((0.2, 0.2, 0.2)), pose_b)
    """
    a = check_shape(a, "a")
    b = check_shape(b, "b")
    pose_a = check_pose(pose_a, "pose_a")
    pose_b = check_pose(pose_b, "pose_b")
    kernel_for(kernel_kind(a), kernel_kind(b))  # two half spaces: ValueError before tracing
    check_same_reference(
        f"Distance of {type(a).__name__} at {pose_a.semantics} and {type(b).__name__} at "
        f"{pose_b.semantics}",
        [("pose_a", pose_a), ("pose_b", pose_b)],
    )
    ra, ta = rotation_translation(pose_a)
    rb, tb = rotation_translation(pose_b)
    dtype = jnp.result_type(*ta, *tb)
    return pair_distance(a, ra, ta, b, rb, tb, dtype)


class CollisionWorld:
    """Obstacles: ``CollisionWorld([(shape, pose), ...])``, every pose w.r.t. one frame.

    ``items`` holds the ``(shape, pose)`` pairs in order (``("world", k)`` in a model's pairs
    is ``items[k]``). The poses must share their reference and coordinate frame
    (``SemanticError`` otherwise); they may be batched (moving obstacles, broadcast against
    the robot's batch). A pytree: the poses' coordinates are its leaves, the shapes and
    semantics static, so a world passes through ``jit`` and ``vmap``.
    """

    __slots__ = ("_items",)
    _items: tuple[tuple[Shape, Pose], ...]

    def __init__(self, items: Iterable[tuple[Shape, Pose]]) -> None:
        checked = []
        for k, item in enumerate(items):
            if not isinstance(item, tuple | list) or len(item) != 2:
                raise TypeError(
                    f"CollisionWorld items[{k}] must be a (shape, pose) pair, got {item!r}"
                )
            shape = check_shape(item[0], f"CollisionWorld items[{k}][0]")
            pose = check_pose(item[1], f"CollisionWorld items[{k}][1]")
            checked.append((shape, pose))
        if not checked:
            raise ValueError("CollisionWorld needs at least one (shape, pose) obstacle")
        check_same_reference(
            "CollisionWorld of " + ", ".join(str(p.semantics) for _, p in checked),
            [(f"items[{k}]", p) for k, (_, p) in enumerate(checked)],
        )
        object.__setattr__(self, "_items", tuple(checked))

    @classmethod
    def from_graph(
        cls,
        graph: FrameGraph,
        frame: Any,
        shapes: Mapping[Any, Shape] | Sequence[tuple[Any, Shape]],
    ) -> "CollisionWorld":
        """The obstacles ``shapes`` (``{obstacle frame: shape}`` or ``[(frame, shape), ...]``)
        placed by their poses w.r.t. ``frame`` looked up in ``graph`` (``graph.pose(of,
        frame)``; frames as [`FrameGraph.pose`][] takes them)."""
        if not isinstance(graph, FrameGraph):
            raise TypeError(f"graph must be a gs.FrameGraph, got {type(graph).__name__}")
        pairs = list(shapes.items()) if isinstance(shapes, Mapping) else list(shapes)
        return cls((shape, graph.pose(of, frame)) for of, shape in pairs)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("CollisionWorld is immutable")

    @property
    def items(self) -> tuple[tuple[Shape, Pose], ...]:
        """The ``(shape, pose)`` obstacles in order."""
        return self._items

    @property
    def shapes(self) -> tuple[Shape, ...]:
        """The obstacles' shapes in order."""
        return tuple(shape for shape, _ in self._items)

    @property
    def reference(self) -> tuple[str, str, str, str]:
        """``(ref_point, ref_orientation_frame, ref_body, coordinate_frame)`` of the poses."""
        return reference_of(self._items[0][1])

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        inner = ", ".join(f"({shape}, {pose.semantics})" for shape, pose in self._items)
        return f"CollisionWorld([{inner}])"


jax.tree_util.register_pytree_node(
    CollisionWorld,
    lambda w: (tuple(p for _, p in w._items), tuple(s for s, _ in w._items)),
    lambda shapes, poses: _rebuild_world(shapes, poses),
)


def _rebuild_world(shapes: tuple[Shape, ...], poses: tuple[Any, ...]) -> CollisionWorld:
    world = object.__new__(CollisionWorld)
    object.__setattr__(world, "_items", tuple(zip(shapes, poses, strict=True)))
    return world
