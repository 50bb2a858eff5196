"""The collision primitives: [`Sphere`][], [`Capsule`][], [`Box`][], [`HalfSpace`][].

Each is a frozen, hashable description of a shape in its own frame (static metadata: it is
never a traced value). A shape is placed by a semantic Pose of its frame w.r.t. a link or the
world. Internally every shape is one of three kernel kinds:

- ``"swept"``: the points within ``radius`` of a segment of half length ``h`` along ``z``
  (a [`Sphere`][] is a swept segment with ``h = 0``), parameters ``(radius, h, 0)``;
- ``"box"``: ``|x| <= hx, |y| <= hy, |z| <= hz``, parameters ``(hx, hy, hz)``;
- ``"halfspace"``: ``z <= 0``, no parameters.
"""

import dataclasses
import math
import numbers
from typing import Any

__all__ = ["Box", "Capsule", "HalfSpace", "Shape", "Sphere", "kernel_kind", "kernel_parameters"]


def _positive(owner: str, name: str, value: Any, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{owner}: {name} must be a finite real number, got {value!r}")
    number = float(value)
    if not math.isfinite(number) or number < 0 or (number == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{owner}: {name} must be a finite number {bound}, got {value!r}")
    return number


@dataclasses.dataclass(frozen=True)
class Sphere:
    """A ball of ``radius`` (metres) centred at the origin of its frame."""

    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive("Sphere", "radius", self.radius))


@dataclasses.dataclass(frozen=True)
class Capsule:
    """The points within ``radius`` of the segment from ``(0, 0, -length/2)`` to
    ``(0, 0, length/2)``: ``length`` is the segment's (the capsule is ``length + 2 radius``
    long; coal's ``Capsule(radius, length)`` is the same shape)."""

    radius: float
    length: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive("Capsule", "radius", self.radius))
        object.__setattr__(
            self, "length", _positive("Capsule", "length", self.length, allow_zero=True)
        )


@dataclasses.dataclass(frozen=True)
class Box:
    """The box ``|x| <= hx, |y| <= hy, |z| <= hz`` with ``half_extents = (hx, hy, hz)``
    (half the side lengths; URDF's ``<box size>`` and coal's ``Box`` take full sides)."""

    half_extents: tuple[float, float, float]

    def __post_init__(self) -> None:
        value = self.half_extents
        try:
            items = tuple(value)
        except TypeError:
            items = ()
        if len(items) != 3:
            raise ValueError(f"Box: half_extents must be 3 numbers (hx, hy, hz), got {value!r}")
        checked = tuple(_positive("Box", f"half_extents[{i}]", v) for i, v in enumerate(items))
        object.__setattr__(self, "half_extents", checked)


@dataclasses.dataclass(frozen=True)
class HalfSpace:
    """The half space ``z <= 0`` of its frame (a table top, a floor: place its frame on the
    surface with ``z`` pointing out of the solid)."""


Shape = Sphere | Capsule | Box | HalfSpace
SHAPES = (Sphere, Capsule, Box, HalfSpace)


def check_shape(shape: Any, name: str) -> Shape:
    """``shape`` itself, or a ``TypeError`` naming the argument ``name``."""
    if not isinstance(shape, SHAPES):
        raise TypeError(
            f"{name} must be a collision shape (Sphere, Capsule, Box or HalfSpace), got "
            f"{type(shape).__name__}"
        )
    return shape


def kernel_kind(shape: Shape) -> str:
    """``"swept"``, ``"box"`` or ``"halfspace"`` (see the module)."""
    if isinstance(shape, Sphere | Capsule):
        return "swept"
    if isinstance(shape, Box):
        return "box"
    return "halfspace"


def kernel_parameters(shape: Shape) -> tuple[float, float, float]:
    """The three kernel parameters of ``shape`` (see the module)."""
    if isinstance(shape, Sphere):
        return (shape.radius, 0.0, 0.0)
    if isinstance(shape, Capsule):
        return (shape.radius, 0.5 * shape.length, 0.0)
    if isinstance(shape, Box):
        return shape.half_extents
    return (0.0, 0.0, 0.0)
