"""The semantic rules of every operation, written once for both semantics levels.

Each rule accepts coordinate-free semantics (``XSemantics``) or coordinate semantics
(``XCoordinatesSemantics``), never a mix. At the coordinate level a rule first runs the
coordinate-free rule on ``.semantics`` (verdict level ``"Semantic"``) and then its own
coordinate-frame rule (verdict level ``"CoordSemantic"``), as the paper's C++ library does.
Each verdict goes through `geosem_jax._errors.report`; in ``"warn"`` / ``"off"`` check
mode a rule still returns a result, so computation goes on.

The composition ``order`` returned by [`compose_semantics`][] is ``"xy"`` when the
coordinates combine in matrix order ``x @ y`` (the point part of ``x`` is the reference part
of ``y``; the result is ``y``'s point part w.r.t. ``x``'s reference part) and ``"yx"`` when
they combine as ``y @ x``.
"""

from collections.abc import Callable, Sequence
from typing import Any

from geosem_jax._errors import report
from geosem_jax._kinds import (
    KINDS,
    Kind,
    class_of,
    is_semantics,
    kinds_with,
    phrase,
    representation_kinds,
)

__all__ = [
    "COMPOSABLE_KINDS",
    "POWER_PAIRS",
    "REPRESENTATIONS",
    "change_coordinate_frame_semantics",
    "change_point_semantics",
    "classical_semantics",
    "compose_semantics",
    "expect_semantics",
    "integrate_semantics",
    "inverse_semantics",
    "matmul_semantics",
    "momentum_semantics",
    "pose_from_position_orientation_semantics",
    "power_semantics",
    "representation_semantics_check",
]

Semantics = Any
"""A semantics object of `geosem_jax._semantics` (this module sits below it and reads
only its labels, ``kind``, ``is_coordinate``, ``semantics`` and ``coordinate_frame``)."""

SEMANTIC = "Semantic"
COORD_SEMANTIC = "CoordSemantic"

COMPOSABLE_KINDS: tuple[str, ...] = kinds_with("compose")
_MATRIX_KINDS: tuple[str, ...] = kinds_with("matmul")
_VECTOR_KINDS: tuple[str, ...] = representation_kinds("vector")
POWER_PAIRS: dict[tuple[str, str], bool] = {
    (kind.name, kind.power_with): "point" in kind.fields
    for kind in sorted(KINDS.values(), key=lambda k: -k.size)
    if kind.power_with is not None
}
"""(effort, motion) kind pairs that make a power -> whether they share a point (screws
first, then forces, then torques)."""
REPRESENTATIONS: dict[str, tuple[str, ...]] = {
    name: representation_kinds(name) for name in ("SO3", "SE3", "vector", "vector3", "vector6")
}


def _point_of(x: Semantics, kind: Kind) -> tuple[str, ...]:
    return tuple(getattr(x, role) for role in kind.point_part)


def _ref_of(x: Semantics, kind: Kind) -> tuple[str, ...]:
    return tuple(getattr(x, role) for role in kind.ref_part)


# --------------------------------------------------------------------------- argument checks


def _require_semantics(x: object, operation: str) -> Semantics:
    """Return ``x`` if it is a semantics object, else raise ``TypeError``."""
    if not is_semantics(x):
        raise TypeError(
            f"{operation} expects semantics objects (e.g. PoseSemantics), got {type(x).__name__}"
        )
    return x


def _require_kind(x: Semantics, operation: str, kinds: Sequence[str]) -> None:
    """Raise ``TypeError`` unless the relation kind of ``x`` is one of ``kinds``."""
    if x.kind not in kinds:
        raise TypeError(
            f"{operation} is not defined for {type(x).__name__} (defined for: {', '.join(kinds)})"
        )


def _require_coordinate(x: Semantics, operation: str) -> None:
    """Raise ``TypeError`` unless ``x`` is a coordinate semantics object."""
    if not x.is_coordinate:
        raise TypeError(
            f"{operation} needs coordinate semantics: {type(x).__name__} has no coordinate "
            f"frame (use {x.kind}CoordinatesSemantics)"
        )


def _require_same_level(x: Semantics, y: Semantics, operation: str) -> None:
    """Raise ``TypeError`` unless ``x`` and ``y`` are both coordinate-free or both not."""
    if x.is_coordinate != y.is_coordinate:
        raise TypeError(
            f"{operation} of {type(x).__name__} and {type(y).__name__}: both arguments must "
            "be at the same level (both coordinate-free semantics or both coordinate "
            "semantics)"
        )


def _require_pair(x: object, y: object, operation: str, kinds: Sequence[str]) -> None:
    """Check that ``x`` and ``y`` are semantics of the same kind and level, in ``kinds``."""
    a = _require_semantics(x, operation)
    b = _require_semantics(y, operation)
    if a.kind != b.kind:
        raise TypeError(
            f"{operation} of {type(a).__name__} and {type(b).__name__}: both arguments must "
            "be semantics of the same relation type"
        )
    _require_same_level(a, b, operation)
    _require_kind(a, operation, kinds)


def _require_class(x: object, kind: str, operation: str, role: str, coordinate: bool) -> None:
    """Raise ``TypeError`` unless ``x`` is a semantics object of ``kind`` at that level."""
    cls = class_of(kind, coordinate)
    if type(x) is not cls:
        raise TypeError(
            f"{operation} expects {role} to be a {cls.__name__}, got {type(x).__name__}"
        )


# --------------------------------------------------------------------------- helpers


def _chained(point_src: Semantics, ref_src: Semantics, kind: Kind) -> Semantics:
    """``point_src``'s point part (and shared labels) w.r.t. ``ref_src``'s reference part."""
    values = point_src.as_dict()
    values.update({name: getattr(ref_src, name) for name in kind.ref_part})
    return type(point_src)._new(tuple(values[name] for name in point_src.fields))


def _swapped(x: Semantics, kind: Kind) -> Semantics:
    """Return ``x`` with its point part and reference part swapped."""
    values = x.as_dict()
    for point_name, ref_name in zip(kind.point_part, kind.ref_part, strict=True):
        values[point_name], values[ref_name] = values[ref_name], values[point_name]
    return type(x)._new(tuple(values[name] for name in x.fields))


def _subject(template: str, *args: object) -> Callable[[], str]:
    """Return a callable formatting ``template`` with ``args`` (built only when needed)."""
    return lambda: template.format(*args)


def _frame_vs_ref_frame(x: Semantics) -> str:
    """Reason: the coordinate frame of ``x`` is not its reference orientation frame."""
    return f"Coordinate frame of {x} != reference orientation frame of {x}"


def _frames_differ(x: Semantics, y: Semantics) -> str:
    """Reason: ``x`` and ``y`` are expressed in different coordinate frames."""
    return f"Coordinate frame of {x} != coordinate frame of {y}"


def _verb(kind: Kind) -> str:
    """Return ``"have"`` or ``"has"`` for the kind's (plural or singular) label phrases."""
    return "have" if kind.plural else "has"


def _tail(kind: Kind) -> str:
    return " respectively" if kind.plural else ""


def _no_chain_reason(x: Semantics, y: Semantics, kind: Kind) -> str:
    """The paper's reason when neither composition order chains."""
    verb = _verb(kind)
    return (
        f"Either the {kind.ref_phrase} of {x} {verb} to be equal to the {kind.point_phrase} "
        f"of {y}{_tail(kind)}\nOR\nthe {kind.point_phrase} of {x} {verb} to be equal to the "
        f"{kind.ref_phrase} of {y}{_tail(kind)}."
    )


def _ambiguous_reason(x: Semantics, y: Semantics, kind: Kind) -> str:
    """Reason when both composition orders chain."""
    verb = "are" if kind.plural else "is"
    return (
        f"The composition order of {x} and {y} is ambiguous: both orders chain, since the "
        f"{kind.point_phrase} of each {verb} equal to the {kind.ref_phrase} of the other"
    )


def _matmul_reason(x: Semantics, y: Semantics, kind: Kind) -> str:
    """Reason when the strict matrix product ``x @ y`` does not chain."""
    return (
        f"For {x} @ {y}, the {kind.point_phrase} of {x} {_verb(kind)} to be equal to the "
        f"{kind.ref_phrase} of {y}{_tail(kind)}."
    )


def _first_difference(
    x: Semantics, x_roles: tuple[str, ...], y: Semantics, y_roles: tuple[str, ...]
) -> str:
    """``"reference point 'h' of the first ≠ point 'i' of the second"`` for the first label
    of ``x_roles`` that differs from its counterpart in ``y_roles``."""
    for x_role, y_role in zip(x_roles, y_roles, strict=True):
        a, b = getattr(x, x_role), getattr(y, y_role)
        if a != b:
            return (
                f"{phrase((x_role,))} {a!r} of the first ≠ {phrase((y_role,))} {b!r} of the second"
            )
    return ""


def _shared_reasons(x: Semantics, y: Semantics, kind: Kind) -> list[str]:
    """Reasons for shared labels (the point of velocities and twists) that differ."""
    return [
        f"The {name} of {x} and {y} have to be equal."
        for name in kind.shared
        if getattr(x, name) != getattr(y, name)
    ]


def _with_frame(sem: Semantics, coordinate_frame: str) -> Semantics:
    """Return the coordinate semantics of ``sem`` in (already validated) ``coordinate_frame``."""
    return sem.coordinate_class._wrap(sem, coordinate_frame)


def _expressed_reasons(x: Semantics, kind: Kind) -> list[str]:
    """SO3/SE3 coordinates: the coordinate frame has to be the reference orientation frame."""
    if kind.expressed_in is None or x.coordinate_frame == getattr(x, kind.expressed_in):
        return []
    return [_frame_vs_ref_frame(x)]


def _result_frame(x: Semantics, result: Semantics, kind: Kind) -> str:
    """The coordinate frame of a result: SO3/SE3 ones are expressed in their reference frame."""
    return x.coordinate_frame if kind.expressed_in is None else getattr(result, kind.expressed_in)


def _compose_frame(x: Semantics, y: Semantics, result: Semantics, kind: Kind) -> Semantics:
    """The coordinate-frame rule of compositions; return the coordinate result."""
    if kind.expressed_in is not None:
        reasons = _expressed_reasons(x, kind) + _expressed_reasons(y, kind)
    else:
        reasons = [_frames_differ(x, y)] if x.coordinate_frame != y.coordinate_frame else []
    report(_subject("Composition of {} and {}", x, y), reasons, COORD_SEMANTIC)
    return _with_frame(result, _result_frame(x, result, kind))


def _free(x: Semantics) -> Semantics:
    """The coordinate-free part of ``x`` (``x`` itself when it has no coordinate frame)."""
    return x.semantics if x.is_coordinate else x


# --------------------------------------------------------------------------- composition


def _compose_free(x: Semantics, y: Semantics) -> tuple[Semantics, str]:
    """The coordinate-free composition rule; return the result and the order."""
    kind = KINDS[x.kind]
    xy = _point_of(x, kind) == _ref_of(y, kind)
    yx = _point_of(y, kind) == _ref_of(x, kind)
    reasons: list[str] = []
    hint = None
    if xy and yx:
        reasons.append(_ambiguous_reason(x, y, kind))
    elif not (xy or yx):
        reasons.append(_no_chain_reason(x, y, kind))
        hint = _subject(
            "{}; {}",
            _first_difference(x, kind.ref_part, y, kind.point_part),
            _first_difference(x, kind.point_part, y, kind.ref_part),
        )
    reasons.extend(_shared_reasons(x, y, kind))
    if yx and not xy:
        result, order = _chained(x, y, kind), "yx"
    else:
        result, order = _chained(y, x, kind), "xy"
    report(_subject("Composition of {} and {}", x, y), reasons, SEMANTIC, hint)
    return result, order


def compose_semantics(x: Semantics, y: Semantics) -> tuple[Semantics, str]:
    """Return the semantics of the composition of ``x`` and ``y`` and the order ``"xy"``/``"yx"``.

    Defined for the kinds with the ``compose`` operation (Position, Orientation, Pose,
    LinearVelocity, AngularVelocity, Twist); the argument order is free, the multiplication
    order is picked from the semantics. If no order chains (``"warn"``/``"off"`` mode), the
    result is built as if ``x @ y`` chained.
    """
    _require_pair(x, y, "Composition", COMPOSABLE_KINDS)
    if x.kind == "SpatialInertia":
        return _inertia_sum(x, y), "xy"
    if not x.is_coordinate:
        return _compose_free(x, y)
    result, order = _compose_free(x.semantics, y.semantics)
    return _compose_frame(x, y, result, KINDS[x.kind]), order


def matmul_semantics(x: Semantics, y: Semantics) -> Semantics:
    """Return the semantics of the strict matrix-order composition ``x @ y`` (Pose, Orientation).

    The point part of ``x`` has to be the reference part of ``y``; the result is ``y``'s point
    part w.r.t. ``x``'s reference part.
    """
    _require_pair(x, y, "Composition", _MATRIX_KINDS)
    kind = KINDS[x.kind]
    free_x, free_y = _free(x), _free(y)
    chains = _point_of(free_x, kind) == _ref_of(free_y, kind)
    reasons = [] if chains else [_matmul_reason(free_x, free_y, kind)]
    hint = None if chains else _first_difference(free_x, kind.point_part, free_y, kind.ref_part)
    report(_subject("Composition of {} and {}", free_x, free_y), reasons, SEMANTIC, hint)
    result = _chained(free_y, free_x, kind)
    return _compose_frame(x, y, result, kind) if x.is_coordinate else result


# --------------------------------------------------------------------------- inverse


def inverse_semantics(x: Semantics) -> Semantics:
    """Return the semantics of the inverse of ``x``.

    The point part and the reference part swap (Position: the points and bodies; velocities,
    twists: the bodies, the point is kept; forces, torques, wrenches: action-reaction). At the
    coordinate level SO3/SE3 results are expressed in their new reference orientation frame,
    which needs the coordinate frame of ``x`` to be its reference orientation frame; vectors
    keep their coordinate frame.
    """
    _require_semantics(x, "inverse")
    kind = KINDS[x.kind]
    if kind.no_inverse is not None:
        raise TypeError(f"inverse is not defined for {type(x).__name__}: {kind.no_inverse}")
    result = _swapped(_free(x), kind)
    report(_subject("{}.inverse()", _free(x)), (), SEMANTIC)
    if not x.is_coordinate:
        return result
    report(_subject("{}.inverse()", x), _expressed_reasons(x, kind), COORD_SEMANTIC)
    return _with_frame(result, _result_frame(x, result, kind))


# --------------------------------------------------------------------------- frames and points


def change_coordinate_frame_semantics(x: Semantics, orientation: Semantics) -> Semantics:
    """Return ``x`` expressed in the reference orientation frame of ``orientation``.

    ``x`` is a coordinate vector (Position, velocities, Twist, Force, Torque, Wrench);
    ``orientation`` the OrientationCoordinatesSemantics of the current coordinate frame of
    ``x`` w.r.t. the new one, with coordinates expressed in its reference orientation frame.
    """
    operation = "change_coordinate_frame"
    _require_semantics(x, operation)
    _require_coordinate(x, operation)
    _require_kind(x, operation, kinds_with(operation))
    _require_class(orientation, "Orientation", operation, "the orientation", True)
    reasons = []
    if orientation.orientation_frame != x.coordinate_frame:
        reasons.append(
            f"The orientation frame [{orientation.orientation_frame}] of {orientation} has to "
            f"be equal to the coordinate frame [{x.coordinate_frame}] of {x}"
        )
    reasons.extend(_expressed_reasons(orientation, KINDS["Orientation"]))
    hint = None
    if reasons:
        hint = _change_coordinate_frame_hint(x, orientation)
    report(
        _subject("{}.change_coordinate_frame({})", x, orientation), reasons, COORD_SEMANTIC, hint
    )
    return x._with_frame(orientation.ref_orientation_frame)


def _change_coordinate_frame_hint(x: Semantics, orientation: Semantics) -> Callable[[], str] | None:
    """What to pass to ``change_coordinate_frame`` instead when ``orientation`` is the wrong
    way round (issue 27.3); ``None`` otherwise (the paper's message stands alone)."""
    current = x.coordinate_frame
    needed = (
        f"change_coordinate_frame takes the Orientation of the current coordinate frame "
        f"[{current}] w.r.t. the new one"
    )
    if orientation.ref_orientation_frame == current and orientation.orientation_frame != current:
        return _subject(
            "{} is the orientation of [{}] w.r.t. [{}], the wrong way round; {}: pass its "
            "inverse, x.change_coordinate_frame(gs.inverse(orientation))",
            orientation,
            orientation.orientation_frame,
            current,
            needed,
        )
    return None


def _change_point_free(x: Semantics, p: Semantics) -> Semantics:
    """The coordinate-free change-point rule."""
    reasons = []
    if p.ref_point != x.point:
        reasons.append(
            f"The reference point {p.ref_point} of {p} has to be equal to the point {x.point} "
            f"of {x}"
        )
    if p.body != x.body:
        reasons.append(f"The body {p.body} of {p} has to be equal to the body {x.body} of {x}")
    if p.ref_body != x.body:
        reasons.append(
            f"The reference body {p.ref_body} of {p} has to be equal to the body {x.body} of {x}"
        )
    hint = _change_point_hint(x, p) if reasons else None
    report(_subject("{}.change_point({})", x, p), reasons, SEMANTIC, hint)
    return type(x)._new((p.point, x.body, x.ref_body))


def _change_point_hint(x: Semantics, p: Semantics) -> Callable[[], str] | None:
    """What to pass to ``change_point`` instead when ``p`` is the wrong way round (issue
    27.3); ``None`` otherwise (the paper's message stands alone)."""
    needed = (
        f"change_point takes the Position of the new point w.r.t. the point {x.point} of {x}, "
        f"both points of the body {x.body} (Position(new|{x.body},{x.point}|{x.body}))"
    )
    if p.point == x.point and p.ref_point != x.point:
        return _subject(
            "{} is the position of {} w.r.t. {}, the wrong way round; {}: pass its inverse, "
            "x.change_point(gs.inverse(position))",
            p,
            p.point,
            p.ref_point,
            needed,
        )
    return None


def change_point_semantics(x: Semantics, position: Semantics) -> Semantics:
    """Return the Twist/Wrench/SpatialAcceleration ``x`` at the point of ``position``.

    ``position`` is the Position of the new point w.r.t. the point of ``x``, both points
    fixed to the body of ``x``; at the coordinate level it has to be expressed in the
    coordinate frame of ``x``.
    """
    operation = "change_point"
    _require_semantics(x, operation)
    _require_kind(x, operation, kinds_with(operation))
    _require_class(position, "Position", operation, "the position", x.is_coordinate)
    if x.kind == "SpatialInertia":
        result = _inertia_change_point_free(_free(x), _free(position))
    else:
        result = _change_point_free(_free(x), _free(position))
    if not x.is_coordinate:
        return result
    ok = position.coordinate_frame == x.coordinate_frame
    reasons = [] if ok else [_frames_differ(x, position)]
    report(_subject("{}.change_point({})", x, position), reasons, COORD_SEMANTIC)
    return _with_frame(result, x.coordinate_frame)


# --------------------------------------------------------------------------- inertias


def _inertia_change_point_free(x: Semantics, p: Semantics) -> Semantics:
    """The coordinate-free change-point rule of a spatial inertia (a point of its body)."""
    reasons = []
    if p.ref_point != x.point:
        reasons.append(
            f"The reference point {p.ref_point} of {p} has to be equal to the point {x.point} "
            f"of {x}"
        )
    for role in ("body", "ref_body"):
        if getattr(p, role) != x.body:
            reasons.append(
                f"The {phrase((role,))} {getattr(p, role)} of {p} has to be equal to the body "
                f"{x.body} of {x}"
            )
    report(_subject("{}.change_point({})", x, p), reasons, SEMANTIC)
    return type(x)._new((x.body, p.point))


def _inertia_sum(x: Semantics, y: Semantics) -> Semantics:
    """Two bodies' inertias about one point (in one frame) add: the body of the result is
    named by both, ``"A+B"``."""
    a, b = _free(x), _free(y)
    reasons = []
    if a.point != b.point:
        reasons.append(f"The point of {a} and {b} have to be equal.")
    if a.body == b.body:
        reasons.append(
            f"The bodies of {a} and {b} have to differ (the inertia of body {a.body} would be "
            "counted twice)."
        )
    report(_subject("Sum of {} and {}", a, b), reasons, SEMANTIC)
    result = type(a)._new((f"{a.body}+{b.body}", a.point))
    if not x.is_coordinate:
        return result
    reasons = [] if x.coordinate_frame == y.coordinate_frame else [_frames_differ(x, y)]
    report(_subject("Sum of {} and {}", x, y), reasons, COORD_SEMANTIC)
    return _with_frame(result, x.coordinate_frame)


def momentum_semantics(inertia: Semantics, twist: Semantics) -> Semantics:
    """Return ``Momentum(e|C,D[,r])`` of ``SpatialInertia(e|C[,r]) @ Twist(e|C,D[,r])``.

    The twist has to be of the inertia's body, at the inertia's point and, at the coordinate
    level, in the inertia's coordinate frame.
    """
    operation = "inertia @ twist"
    _require_semantics(inertia, operation)
    _require_semantics(twist, operation)
    _require_kind(inertia, operation + " (inertia argument)", ("SpatialInertia",))
    if twist.kind != "Twist":
        raise TypeError(
            f"{operation}: a SpatialInertia multiplies a Twist (giving a Momentum), got "
            f"{type(twist).__name__}"
        )
    _require_same_level(inertia, twist, operation)
    a, b = _free(inertia), _free(twist)
    reasons = [
        f"The {role} of {a} and {b} have to be equal."
        for role in ("point", "body")
        if getattr(a, role) != getattr(b, role)
    ]
    report(_subject("Product of {} and {}", a, b), reasons, SEMANTIC)
    result = class_of("Momentum", False)._new((b.point, b.body, b.ref_body))
    if not inertia.is_coordinate:
        return result
    ok = inertia.coordinate_frame == twist.coordinate_frame
    reasons = [] if ok else [_frames_differ(inertia, twist)]
    report(_subject("Product of {} and {}", inertia, twist), reasons, COORD_SEMANTIC)
    return _with_frame(result, inertia.coordinate_frame)


# --------------------------------------------------------------------------- integrate, power


def integrate_semantics(twist: Semantics) -> Semantics:
    """Return the semantics ``Pose((e,[e])|C,(e,[e])|D,[e])`` of integrating ``Twist(e|C,D,[e])``.

    The twist has to be expressed in a coordinate frame whose origin is its point.
    """
    operation = "integrate"
    _require_semantics(twist, operation)
    _require_kind(twist, operation, kinds_with(operation))
    _require_coordinate(twist, operation)
    point, body, ref_body = twist.point, twist.body, twist.ref_body
    ok = twist.coordinate_frame == point
    reasons = [] if ok else [f"Coordinate frame of {twist} != point of {twist}"]
    report(_subject("{}.integrate()", twist), reasons, COORD_SEMANTIC)
    return class_of("Pose", True)._new((point, point, body, point, point, ref_body, point))


def _power_free(wrench: Semantics, twist: Semantics, has_point: bool) -> None:
    """The coordinate-free power rule."""
    reasons = []
    if has_point and wrench.point != twist.point:
        reasons.append(f"The point of {wrench} and {twist} have to be equal.")
    if wrench.body != twist.body:
        reasons.append(f"The body of {wrench} and {twist} have to be equal.")
    report(_subject("Power of {} and {}", wrench, twist), reasons, SEMANTIC)


def power_semantics(wrench: Semantics, twist: Semantics) -> None:
    """Check that ``wrench`` and ``twist`` may be paired into a power.

    Pairs ([`POWER_PAIRS`][]): (Wrench, Twist), (Force, LinearVelocity), (Torque,
    AngularVelocity). Same point, same body and, at the coordinate level, same coordinate
    frame.
    """
    operation = "Power"
    _require_semantics(wrench, operation)
    _require_semantics(twist, operation)
    has_point = POWER_PAIRS.get((wrench.kind, twist.kind))
    if has_point is None:
        pairs = ", ".join(f"({a}, {b})" for a, b in POWER_PAIRS)
        raise TypeError(
            f"Power of {type(wrench).__name__} and {type(twist).__name__} is not defined "
            f"(defined for: {pairs})"
        )
    _require_same_level(wrench, twist, operation)
    _power_free(_free(wrench), _free(twist), has_point)
    if not wrench.is_coordinate:
        return
    ok = wrench.coordinate_frame == twist.coordinate_frame
    reasons = [] if ok else [_frames_differ(wrench, twist)]
    report(_subject("Power of {} and {}", wrench, twist), reasons, COORD_SEMANTIC)


# --------------------------------------------------------------------------- accelerations


def _classical_free(acceleration: Semantics, twist: Semantics) -> Semantics:
    """The coordinate-free rule of the classical acceleration."""
    reasons = [
        f"The {phrase((role,))} of {acceleration} and {twist} have to be equal."
        for role in ("point", "body", "ref_body")
        if getattr(acceleration, role) != getattr(twist, role)
    ]
    report(_subject("Classical acceleration of {} and {}", acceleration, twist), reasons, SEMANTIC)
    return class_of("LinearAcceleration", False)._new(
        (acceleration.point, acceleration.body, acceleration.ref_body)
    )


def classical_semantics(acceleration: Semantics, twist: Semantics) -> Semantics:
    """Return ``LinearAcceleration(e|C,D[,r])``, the classical acceleration of point ``e`` of
    ``C`` w.r.t. ``D``, from ``SpatialAcceleration(e|C,D[,r])`` and ``Twist(e|C,D[,r])``.

    The spatial acceleration and the twist need the same point, body and reference body and,
    at the coordinate level, the same coordinate frame (``a + ω × v`` adds their coordinates).
    """
    operation = "Classical acceleration"
    _require_semantics(acceleration, operation)
    _require_semantics(twist, operation)
    _require_kind(acceleration, operation + " (acceleration argument)", ("SpatialAcceleration",))
    _require_kind(twist, operation + " (twist argument)", ("Twist",))
    _require_same_level(acceleration, twist, operation)
    result = _classical_free(_free(acceleration), _free(twist))
    if not acceleration.is_coordinate:
        return result
    ok = acceleration.coordinate_frame == twist.coordinate_frame
    reasons = [] if ok else [_frames_differ(acceleration, twist)]
    report(
        _subject("Classical acceleration of {} and {}", acceleration, twist),
        reasons,
        COORD_SEMANTIC,
    )
    return _with_frame(result, acceleration.coordinate_frame)


# --------------------------------------------------------------------------- pose from parts


def _pose_from_free(p: Semantics, o: Semantics) -> Semantics:
    """The coordinate-free rule for building a Pose from a Position and an Orientation."""
    reasons = []
    if p.body != o.body:
        reasons.append(f"The body of {p} and {o} have to be equal.")
    if p.ref_body != o.ref_body:
        reasons.append(f"The reference body of {p} and {o} have to be equal.")
    report(_subject("Construction of a Pose from {} and {}", p, o), reasons, SEMANTIC)
    return class_of("Pose", False)._new(
        (p.point, o.orientation_frame, p.body, p.ref_point, o.ref_orientation_frame, p.ref_body)
    )


def pose_from_position_orientation_semantics(
    position: Semantics, orientation: Semantics
) -> Semantics:
    """Return ``Pose((e,[a])|C,(f,[b])|D[,s])`` from ``Position(e|C,f|D[,r])`` and
    ``Orientation([a]|C,[b]|D[,s])``.

    The bodies and reference bodies have to match; at the coordinate level both have to be
    expressed in the same coordinate frame (the result keeps the orientation's frame).
    """
    operation = "Pose construction"
    _require_semantics(position, operation)
    _require_semantics(orientation, operation)
    _require_kind(position, operation + " (position argument)", ("Position",))
    _require_kind(orientation, operation + " (orientation argument)", ("Orientation",))
    _require_same_level(position, orientation, operation)
    result = _pose_from_free(_free(position), _free(orientation))
    if not position.is_coordinate:
        return result
    ok = position.coordinate_frame == orientation.coordinate_frame
    reasons = [] if ok else [_frames_differ(position, orientation)]
    report(
        _subject("Construction of a Pose from {} and {}", position, orientation),
        reasons,
        COORD_SEMANTIC,
    )
    return _with_frame(result, orientation.coordinate_frame)


# --------------------------------------------------------------------------- representations


def _role_value(x: Semantics, role: str) -> str:
    """A label as the paper prints it in a reason: frames in brackets (``[b]``)."""
    value = getattr(x, role)
    return f"[{value}]" if role.endswith("frame") else value


def representation_semantics_check(coord_sem: Semantics, representation: str) -> None:
    """Check the constraints a coordinate representation imposes on ``coord_sem``.

    ``representation`` is ``"SO3"`` (rotation matrix; Orientation only), ``"SE3"``
    (homogeneous matrix; Pose only), ``"vector3"`` (Position, LinearVelocity,
    AngularVelocity, Force, Torque), ``"vector6"`` (Twist, Wrench) or ``"vector"`` (any of
    these). The constraints are the kind's ``same_frame`` pairs (SE3: the point and the
    orientation frame name one frame) and its ``expressed_in`` label (SO3/SE3: the
    coordinate frame is the reference orientation frame); vectors impose none.
    """
    operation = "representation check"
    _require_semantics(coord_sem, operation)
    _require_coordinate(coord_sem, operation)
    if representation not in REPRESENTATIONS:
        raise ValueError(
            f"unknown coordinate representation {representation!r}; expected one of "
            + ", ".join(map(repr, REPRESENTATIONS))
        )
    _require_kind(
        coord_sem, f"the {representation} representation", REPRESENTATIONS[representation]
    )
    kind = KINDS[coord_sem.kind]
    x = coord_sem
    reasons = [
        f"The {phrase((a,))} {_role_value(x, a)} and the {phrase((b,))} {_role_value(x, b)} "
        f"of {x} have to belong to the same frame"
        for a, b in kind.same_frame
        if getattr(x, a) != getattr(x, b)
    ]
    if kind.expressed_in is not None and x.coordinate_frame != getattr(x, kind.expressed_in):
        role = kind.expressed_in
        reasons.append(
            f"The coordinate frame [{x.coordinate_frame}] of {x} has to be equal to its "
            f"{phrase((role,))} {_role_value(x, role)}"
        )
    report(_subject("{} with {} coordinates", x, representation), reasons, COORD_SEMANTIC)


# --------------------------------------------------------------------------- interface checks


def expect_semantics(actual: Semantics, expected: Semantics) -> None:
    """Check that ``actual`` has the ``expected`` semantics, naming each differing label.

    A coordinate-free ``expected`` checks only the coordinate-free part of a coordinate
    ``actual``; a coordinate ``expected`` needs a coordinate ``actual``.
    """
    operation = "expect"
    _require_semantics(actual, operation)
    _require_semantics(expected, operation)
    reasons = []
    if actual.kind != expected.kind or (expected.is_coordinate and not actual.is_coordinate):
        reasons.append(
            f"{actual} is a {type(actual).__name__}, expected a {type(expected).__name__}"
        )
    else:
        compared = actual if expected.is_coordinate else _free(actual)
        for name, got, want in zip(expected.fields, compared.labels, expected.labels, strict=True):
            if got != want:
                reasons.append(f"The {name} of {actual} is {got!r}, expected {want!r}")
    level = COORD_SEMANTIC if expected.is_coordinate else SEMANTIC
    report(_subject("Interface check of {} against expected {}", actual, expected), reasons, level)
