"""The relation kinds (the paper's nine, then the accelerations), each declared once: labels,
chaining parts, coordinates, operations.

Everything else about a kind is derived from its [`Kind`][] entry in [`KINDS`][]: the
``XSemantics`` / ``XCoordinatesSemantics`` classes (fields, positional order, attributes,
printed notation, which operation methods exist), the relation classes (coordinate type and
size, operation methods) and the rule tables of `geosem_jax._rules` (composable kinds,
power pairs, representation constraints, the wording of the chaining messages).

The module is data plus a registry of the classes built from it; it imports nothing else of
the package, so the semantics classes and the rules both read it without importing each
other.
"""

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "KINDS",
    "OPERATIONS",
    "Kind",
    "class_of",
    "is_semantics",
    "kinds_with",
    "phrase",
    "register",
    "representation_kinds",
]

OPERATIONS: tuple[str, ...] = (
    "compose",
    "matmul",
    "change_coordinate_frame",
    "change_point",
    "integrate",
)
"""Operations a kind may declare (``inverse`` and ``expect`` apply to every kind)."""


def phrase(roles: Iterable[str]) -> str:
    """The English words for label roles: ``("ref_point", "ref_body")`` ->
    ``"reference point and reference body"`` (serial comma for three)."""
    words = [role.replace("ref_", "reference ").replace("_", " ") for role in roles]
    if len(words) <= 2:
        return " and ".join(words)
    return ", ".join(words[:-1]) + ", and " + words[-1]


@dataclass(frozen=True)
class Kind:
    """One relation kind.

    Attributes:
        name: ``"Pose"``; the classes are ``{name}Semantics``, ``{name}CoordinatesSemantics``
            and the relation ``{name}``.
        fields: label roles in positional-argument order (the coordinate frame follows at
            the coordinate level).
        notation: ``str.format`` template of the paper's notation over ``fields``.
        point_part, ref_part: the labels that must chain in a composition (the point part of
            one is the reference part of the other); an inverse swaps them.
        shared: labels both operands of a composition must share (the point of velocities).
        coordinates: ``"SE3"``, ``"SO3"`` or ``"vector"``.
        size: length of a coordinate vector (3 or 6, 10 for a spatial inertia); the tangent
            size for SO3/SE3.
        operations: which of `OPERATIONS` apply.
        power_with: the kind this one pairs with into a power (a wrench with a twist).
        same_frame: label pairs a representation needs to name one frame (SE3: the point
            and the orientation frame).
        expressed_in: the label the coordinate frame must equal for the representation
            (SO3/SE3: the reference orientation frame); ``None`` for vectors.
        no_inverse: why the kind has no inverse (``None``: the inverse swaps the point part
            and the reference part).
    """

    name: str
    fields: tuple[str, ...]
    notation: str
    point_part: tuple[str, ...]
    ref_part: tuple[str, ...]
    coordinates: str
    size: int
    operations: tuple[str, ...] = ()
    shared: tuple[str, ...] = ()
    power_with: str | None = None
    same_frame: tuple[tuple[str, str], ...] = ()
    expressed_in: str | None = None
    no_inverse: str | None = None
    point_phrase: str = field(init=False)
    ref_phrase: str = field(init=False)

    def __post_init__(self) -> None:
        unknown = set(self.operations) - set(OPERATIONS)
        if unknown:
            raise ValueError(f"{self.name}: unknown operations {sorted(unknown)}")
        object.__setattr__(self, "point_phrase", phrase(self.point_part))
        object.__setattr__(self, "ref_phrase", phrase(self.ref_part))

    @property
    def plural(self) -> bool:
        """Whether the chaining parts are several labels ("have to be equal ... respectively")."""
        return len(self.point_part) > 1

    @property
    def representation(self) -> str:
        """``"SE3"``, ``"SO3"``, ``"vector3"`` or ``"vector6"``."""
        return self.coordinates if self.coordinates != "vector" else f"vector{self.size}"

    def has(self, operation: str) -> bool:
        """Whether ``operation`` applies to this kind."""
        return operation in self.operations


_VECTOR_OPS = ("compose", "change_coordinate_frame")


def _body_kind(name: str, fields: tuple[str, ...], notation: str, **options: Any) -> Kind:
    """A vector kind between two bodies (velocities, efforts): the bodies chain, the point
    (if any) is shared."""
    shared = ("point",) if "point" in fields else ()
    options.setdefault("size", 3)
    return Kind(
        name, fields, notation, ("body",), ("ref_body",), "vector", shared=shared, **options
    )


KINDS: dict[str, Kind] = {
    kind.name: kind
    for kind in (
        Kind(
            "Position",
            ("point", "body", "ref_point", "ref_body"),
            "Position({point}|{body},{ref_point}|{ref_body})",
            ("point", "body"),
            ("ref_point", "ref_body"),
            "vector",
            size=3,
            operations=_VECTOR_OPS,
        ),
        Kind(
            "Orientation",
            ("orientation_frame", "body", "ref_orientation_frame", "ref_body"),
            "Orientation([{orientation_frame}]|{body},[{ref_orientation_frame}]|{ref_body})",
            ("orientation_frame", "body"),
            ("ref_orientation_frame", "ref_body"),
            "SO3",
            size=3,
            operations=("compose", "matmul"),
            expressed_in="ref_orientation_frame",
        ),
        Kind(
            "Pose",
            (
                "point",
                "orientation_frame",
                "body",
                "ref_point",
                "ref_orientation_frame",
                "ref_body",
            ),
            "Pose(({point},[{orientation_frame}])|{body},"
            "({ref_point},[{ref_orientation_frame}])|{ref_body})",
            ("point", "orientation_frame", "body"),
            ("ref_point", "ref_orientation_frame", "ref_body"),
            "SE3",
            size=6,
            operations=("compose", "matmul"),
            same_frame=(("point", "orientation_frame"), ("ref_point", "ref_orientation_frame")),
            expressed_in="ref_orientation_frame",
        ),
        _body_kind(
            "LinearVelocity",
            ("point", "body", "ref_body"),
            "LinearVelocity({point}|{body},{ref_body})",
            operations=_VECTOR_OPS,
        ),
        _body_kind(
            "AngularVelocity",
            ("body", "ref_body"),
            "AngularVelocity({body},{ref_body})",
            operations=_VECTOR_OPS,
        ),
        _body_kind(
            "Twist",
            ("point", "body", "ref_body"),
            "Twist({point}|{body},{ref_body})",
            size=6,
            operations=(*_VECTOR_OPS, "change_point", "integrate"),
        ),
        _body_kind(
            "Force",
            ("point", "body", "ref_body"),
            "Force({point}|{body},{ref_body})",
            operations=("change_coordinate_frame",),
            power_with="LinearVelocity",
        ),
        _body_kind(
            "Torque",
            ("body", "ref_body"),
            "Torque({body},{ref_body})",
            operations=("change_coordinate_frame",),
            power_with="AngularVelocity",
        ),
        _body_kind(
            "Wrench",
            ("point", "body", "ref_body"),
            "Wrench({point}|{body},{ref_body})",
            size=6,
            operations=("change_coordinate_frame", "change_point"),
            power_with="Twist",
        ),
        # The accelerations. A spatial acceleration (a, α) is the time derivative of a twist
        # (v, ω) of the body w.r.t. the reference body, taken in a frame fixed to the reference
        # body, then referred to a point and expressed in a frame with the rules of a twist
        # (pinocchio's and Featherstone's spatial acceleration). It neither composes (the
        # relative accelerations of three bodies add with the cross term v ×ₘ v) nor does a
        # linear (classical) acceleration, which also has no inverse (the point of the
        # reference body that coincides with the point accelerates with Coriolis terms).
        _body_kind(
            "SpatialAcceleration",
            ("point", "body", "ref_body"),
            "SpatialAcceleration({point}|{body},{ref_body})",
            size=6,
            operations=("change_coordinate_frame", "change_point"),
        ),
        _body_kind(
            "LinearAcceleration",
            ("point", "body", "ref_body"),
            "LinearAcceleration({point}|{body},{ref_body})",
            operations=("change_coordinate_frame",),
            no_inverse=(
                "the classical acceleration of the point of the reference body that coincides "
                "with the point is not the negated acceleration (it has Coriolis and "
                "centripetal terms); invert the twist and the SpatialAcceleration and take "
                "gs.spatial.classical of those"
            ),
        ),
        _body_kind(
            "AngularAcceleration",
            ("body", "ref_body"),
            "AngularAcceleration({body},{ref_body})",
            operations=("change_coordinate_frame",),
        ),
    )
}


# The dynamics kinds. A spatial inertia belongs to one body and is taken about a point of it,
# in a coordinate frame; inertias of two bodies about the same point, in the same frame, add
# ("compose" here is that sum). A momentum ``inertia @ twist`` is wrench-like: its linear part
# does not change with the point, its angular part does (``L_f = L_e + p × p_(e->f)``).
KINDS.update(
    {
        kind.name: kind
        for kind in (
            Kind(
                "SpatialInertia",
                ("body", "point"),
                "SpatialInertia({point}|{body})",
                ("point", "body"),
                (),
                "vector",
                size=10,
                operations=("compose", "change_coordinate_frame", "change_point"),
                no_inverse=(
                    "a spatial inertia is a property of one body, not a relation between two"
                ),
            ),
            _body_kind(
                "Momentum",
                ("point", "body", "ref_body"),
                "Momentum({point}|{body},{ref_body})",
                size=6,
                operations=("change_coordinate_frame", "change_point"),
                no_inverse=(
                    "the momentum of the reference body w.r.t. the body needs the reference "
                    "body's inertia"
                ),
            ),
        )
    }
)


def kinds_with(operation: str) -> tuple[str, ...]:
    """The names of the kinds to which ``operation`` applies, in table order."""
    return tuple(name for name, kind in KINDS.items() if kind.has(operation))


def representation_kinds(representation: str) -> tuple[str, ...]:
    """The kinds whose coordinates may use ``representation`` (``"vector"``: any vector)."""
    return tuple(
        name
        for name, kind in KINDS.items()
        if representation in (kind.representation, kind.coordinates)
    )


# --------------------------------------------------------------------------- class registry

_CLASSES: dict[tuple[str, bool], Any] = {}
_TYPES: set[type] = set()


def register(cls: Any) -> None:
    """Record the semantics class of ``(cls.kind, cls.is_coordinate)`` (called once per class)."""
    key = (cls.kind, cls.is_coordinate)
    if key in _CLASSES:
        raise TypeError(f"{cls.__name__}: {key} already has the class {_CLASSES[key].__name__}")
    _CLASSES[key] = cls
    _TYPES.add(cls)


def class_of(kind: str, coordinate: bool) -> Any:
    """The semantics class of ``kind`` at the given level, or ``ValueError`` naming the kinds."""
    try:
        return _CLASSES[(kind, coordinate)]
    except KeyError:
        raise ValueError(
            f"unknown relation kind {kind!r}; expected one of {', '.join(KINDS)}"
        ) from None


def is_semantics(value: object) -> bool:
    """Whether ``value`` is a semantics object (an instance of a registered class)."""
    return type(value) in _TYPES
