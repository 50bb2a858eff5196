"""Tests of the pure-Python semantic layer: labels, semantics classes, rules, check modes."""

import ast
import copy
import logging
import pickle
import re
import threading
import warnings
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import pytest

from geosem_jax import _rules as rules
from geosem_jax._errors import (
    SemanticError,
    SemanticWarning,
    checks,
    format_message,
    get_checks,
    print_checks,
    report,
    set_checks,
)
from geosem_jax._kinds import KINDS, Kind, class_of, register
from geosem_jax._labels import is_valid_label, validate_label
from geosem_jax._semantics import (
    SEMANTICS_CLASSES,
    AngularVelocityCoordinatesSemantics,
    AngularVelocitySemantics,
    CoordinatesSemantics,
    ForceCoordinatesSemantics,
    ForceSemantics,
    LinearVelocityCoordinatesSemantics,
    LinearVelocitySemantics,
    OrientationCoordinatesSemantics,
    OrientationSemantics,
    PoseCoordinatesSemantics,
    PoseSemantics,
    PositionCoordinatesSemantics,
    PositionSemantics,
    Semantics,
    TorqueCoordinatesSemantics,
    TorqueSemantics,
    TwistCoordinatesSemantics,
    TwistSemantics,
    WrenchCoordinatesSemantics,
    WrenchSemantics,
    semantics_class,
)

compose = rules.compose_semantics


def messages(caplog: pytest.LogCaptureFixture) -> list[tuple[str, str]]:
    """Return the (level, message) pairs logged on the geosem_jax logger."""
    return [
        (getattr(r, "geosem_level", "?"), r.getMessage())
        for r in caplog.records
        if r.name == "geosem_jax"
    ]


@pytest.fixture
def debug_log(caplog: pytest.LogCaptureFixture) -> pytest.LogCaptureFixture:
    """Capture DEBUG records of the geosem_jax logger."""
    caplog.set_level(logging.DEBUG, logger="geosem_jax")
    return caplog


def nok(exc: pytest.ExceptionInfo[SemanticError]) -> str:
    """Return the message of a captured SemanticError."""
    return str(exc.value)


# --------------------------------------------------------------------------- construction, str

STR_CASES = [
    (PositionSemantics("e", "C", "f", "D"), "Position(e|C,f|D)"),
    (PositionCoordinatesSemantics("e", "C", "f", "D", "r"), "Position(e|C,f|D,[r])"),
    (OrientationSemantics("a", "C", "b", "D"), "Orientation([a]|C,[b]|D)"),
    (OrientationCoordinatesSemantics("a", "C", "b", "D", "r"), "Orientation([a]|C,[b]|D,[r])"),
    (PoseSemantics("a", "a", "C", "b", "b", "D"), "Pose((a,[a])|C,(b,[b])|D)"),
    (PoseCoordinatesSemantics("a", "a", "C", "b", "b", "D", "r"), "Pose((a,[a])|C,(b,[b])|D,[r])"),
    (PoseSemantics("p", "o", "C", "q", "s", "D"), "Pose((p,[o])|C,(q,[s])|D)"),
    (LinearVelocitySemantics("e", "C", "D"), "LinearVelocity(e|C,D)"),
    (LinearVelocityCoordinatesSemantics("e", "C", "D", "r"), "LinearVelocity(e|C,D,[r])"),
    (AngularVelocitySemantics("C", "D"), "AngularVelocity(C,D)"),
    (AngularVelocityCoordinatesSemantics("C", "D", "r1"), "AngularVelocity(C,D,[r1])"),
    (TwistSemantics("e", "C", "D"), "Twist(e|C,D)"),
    (TwistCoordinatesSemantics("e", "C", "D", "r"), "Twist(e|C,D,[r])"),
    (ForceSemantics("e", "C", "D"), "Force(e|C,D)"),
    (ForceCoordinatesSemantics("e", "C", "D", "r"), "Force(e|C,D,[r])"),
    (TorqueSemantics("C", "D"), "Torque(C,D)"),
    (TorqueCoordinatesSemantics("C", "D", "r"), "Torque(C,D,[r])"),
    (WrenchSemantics("e", "C", "D"), "Wrench(e|C,D)"),
    (WrenchCoordinatesSemantics("e", "C", "D", "r"), "Wrench(e|C,D,[r])"),
]


@pytest.mark.parametrize(("sem", "text"), STR_CASES, ids=[t for _, t in STR_CASES])
def test_str_forms(sem: Semantics, text: str) -> None:
    assert str(sem) == text
    assert f"{sem}" == text
    assert repr(sem).startswith(type(sem).__name__ + "(")


PAPER_KINDS = (
    "Position",
    "Orientation",
    "Pose",
    "LinearVelocity",
    "AngularVelocity",
    "Twist",
    "Force",
    "Torque",
    "Wrench",
)


def test_every_kind_has_both_classes_registered() -> None:
    assert SEMANTICS_CLASSES == tuple(
        semantics_class(kind, coordinate) for kind in KINDS for coordinate in (False, True)
    )
    assert set(PAPER_KINDS) <= set(KINDS)
    paper_classes = {semantics_class(k, c) for k in PAPER_KINDS for c in (False, True)}
    assert {type(s) for s, _ in STR_CASES} == paper_classes  # every str form of DESIGN §4.2
    for cls in SEMANTICS_CLASSES:
        assert semantics_class(cls.kind, cls.is_coordinate) is cls
        assert cls.is_coordinate == cls.__name__.endswith("CoordinatesSemantics")
        assert cls.__name__.startswith(cls.kind)
    with pytest.raises(ValueError, match="unknown relation kind 'Spin'"):
        semantics_class("Spin")


def test_positional_argument_order_and_attributes() -> None:
    pose = PoseCoordinatesSemantics("p", "o", "C", "q", "s", "D", "r")
    assert (pose.point, pose.orientation_frame, pose.body) == ("p", "o", "C")
    assert (pose.ref_point, pose.ref_orientation_frame, pose.ref_body) == ("q", "s", "D")
    assert pose.coordinate_frame == "r"
    assert pose.semantics == PoseSemantics("p", "o", "C", "q", "s", "D")
    assert pose.labels == ("p", "o", "C", "q", "s", "D", "r")
    assert pose.as_dict()["ref_orientation_frame"] == "s"
    assert pose.kind == "Pose" and pose.is_coordinate
    orientation = OrientationSemantics("a", "C", "b", "D")
    assert orientation.as_dict() == {
        "orientation_frame": "a",
        "body": "C",
        "ref_orientation_frame": "b",
        "ref_body": "D",
    }
    twist = TwistCoordinatesSemantics("e", "C", "D", "r")
    assert (twist.point, twist.body, twist.ref_body, twist.coordinate_frame) == ("e", "C", "D", "r")
    assert isinstance(twist.semantics, TwistSemantics)
    assert isinstance(twist, CoordinatesSemantics)
    assert AngularVelocitySemantics("C", "D").kind == "AngularVelocity"
    assert not AngularVelocitySemantics("C", "D").is_coordinate


def test_helpers_replace_from_labels_with_coordinate_frame() -> None:
    pos = PositionSemantics("e", "C", "f", "D")
    assert pos.replace(ref_body="W") == PositionSemantics("e", "C", "f", "W")
    assert PositionSemantics.from_labels(pos.as_dict()) == pos
    assert pos.with_coordinate_frame("r") == PositionCoordinatesSemantics("e", "C", "f", "D", "r")
    coord = pos.with_coordinate_frame("r")
    assert coord.with_coordinate_frame("s") == PositionCoordinatesSemantics("e", "C", "f", "D", "s")
    with pytest.raises(TypeError, match="has no label frame"):
        pos.replace(frame="x")
    with pytest.raises(TypeError, match="missing ref_body"):
        PositionSemantics.from_labels({"point": "e", "body": "C", "ref_point": "f"})
    with pytest.raises(ValueError, match="invalid ref_body label 'a b '"):
        pos.replace(ref_body="a b ")
    with pytest.raises(ValueError, match="invalid coordinate_frame label"):
        pos.with_coordinate_frame("")


def test_eq_hash_frozen() -> None:
    a = PoseSemantics("a", "a", "C", "b", "b", "D")
    b = PoseSemantics("a", "a", "C", "b", "b", "D")
    c = PoseSemantics("a", "a", "C", "b", "b", "E")
    assert a == b and hash(a) == hash(b) and a is not b
    assert a != c
    assert len({a, b, c}) == 2
    # value comparison includes the class and the level
    assert LinearVelocitySemantics("e", "C", "D") != TwistSemantics("e", "C", "D")
    assert ForceSemantics("e", "C", "D") != WrenchSemantics("e", "C", "D")
    assert a != PoseCoordinatesSemantics("a", "a", "C", "b", "b", "D", "b")
    assert a != "Pose((a,[a])|C,(b,[b])|D)"
    assert PoseCoordinatesSemantics("a", "a", "C", "b", "b", "D", "b") != (
        PoseCoordinatesSemantics("a", "a", "C", "b", "b", "D", "r")
    )
    # hash computed once and cached
    assert a._hash == hash(a)
    with pytest.raises(AttributeError, match="frozen"):
        a.point = "z"
    with pytest.raises(AttributeError, match="frozen"):
        del a.point
    with pytest.raises(AttributeError):
        a.new_attribute = 1
    assert not hasattr(a, "__dict__")


def test_pickle_and_copy() -> None:
    for sem, _ in STR_CASES:
        assert pickle.loads(pickle.dumps(sem)) == sem
        assert copy.copy(sem) is sem
        assert copy.deepcopy(sem) is sem
    coord = PoseCoordinatesSemantics("a", "a", "C", "b", "b", "D", "b")
    assert pickle.loads(pickle.dumps(coord)).semantics == coord.semantics


# --------------------------------------------------------------------------- labels

BAD_LABELS = ["", " B", "B ", "\tB", "a|b", "a,b", "a(", "a)", "[a]", "{a}", "a}"]


@pytest.mark.parametrize("bad", BAD_LABELS)
def test_bad_labels_raise_value_error_naming_role_and_value(bad: str) -> None:
    with pytest.raises(ValueError) as exc:
        PositionSemantics("e", "C", "f", bad)
    assert str(exc.value) == (
        f"invalid ref_body label {bad!r}: labels must be non-empty strings without surrounding "
        "white space or any of |,()[]{}"
    )
    assert not is_valid_label(bad)


def test_label_examples_and_non_str() -> None:
    with pytest.raises(ValueError) as exc:
        PoseSemantics("a", "a", "A", "b", "b", " B")
    assert str(exc.value) == (
        "invalid ref_body label ' B': labels must be non-empty strings without surrounding "
        "white space or any of |,()[]{}"
    )
    with pytest.raises(ValueError, match="invalid coordinate_frame label 3 of type int"):
        TwistCoordinatesSemantics("e", "C", "D", 3)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="invalid orientation_frame label None"):
        OrientationSemantics(None, "C", "b", "D")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="invalid point label b'e'"):
        LinearVelocitySemantics(b"e", "C", "D")  # type: ignore[arg-type]
    assert validate_label("base_link", "body") == "base_link"
    assert validate_label("a b", "body") == "a b"  # inner white space is allowed
    assert is_valid_label("o1") and not is_valid_label(1)

    class Name(str):
        pass

    label = validate_label(Name("x"), "point")
    assert type(label) is str and label == "x"
    assert PositionSemantics(Name("e"), "C", "f", "D") == PositionSemantics("e", "C", "f", "D")


def test_wrong_arity_is_type_error() -> None:
    with pytest.raises(TypeError):
        PoseSemantics("a", "a", "C", "b", "b")  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        AngularVelocityCoordinatesSemantics("C", "D")  # type: ignore[call-arg]


# --------------------------------------------------------------------------- paper listings

POSE_O1_B = PoseSemantics("o1", "o1", "O1", "b", "b", "B")
POSE_O2_E = PoseSemantics("o2", "o2", "O2", "e", "e", "E")
POSE_O2_O1 = PoseSemantics("o2", "o2", "O2", "o1", "o1", "O1")
C_POSE_O1_B = PoseCoordinatesSemantics("o1", "o1", "O1", "b", "b", "B", "b")
C_POSE_O2_E = PoseCoordinatesSemantics("o2", "o2", "O2", "e", "e", "E", "e")
C_POSE_O2_O1 = PoseCoordinatesSemantics("o2", "o2", "O2", "o1", "o1", "O1", "o1")


def test_box1_listing2_logic_errors() -> None:
    pos = PositionSemantics("e", "C", "f", "D")
    assert f"Inverse of {pos} is {pos.inverse()}" == (
        "Inverse of Position(e|C,f|D) is Position(f|D,e|C)"
    )
    lin = LinearVelocitySemantics("e", "C", "D")
    assert f"Inverse of {lin} is {lin.inverse()}" == (
        "Inverse of LinearVelocity(e|C,D) is LinearVelocity(e|D,C)"
    )
    pose1 = PoseSemantics("g", "g", "C", "h", "h", "D")
    pose2 = PoseSemantics("i", "i", "E", "h", "h", "D")
    with pytest.raises(SemanticError) as exc:
        compose(pose1, pose2)
    assert nok(exc) == (
        "Composition of Pose((g,[g])|C,(h,[h])|D) and Pose((i,[i])|E,(h,[h])|D) is NOK since:\n"
        "* Either the reference point, reference orientation frame, and reference body of "
        "Pose((g,[g])|C,(h,[h])|D) have to be equal to the point, orientation frame, and body "
        "of Pose((i,[i])|E,(h,[h])|D) respectively\n"
        "OR\n"
        "the point, orientation frame, and body of Pose((g,[g])|C,(h,[h])|D) have to be equal "
        "to the reference point, reference orientation frame, and reference body of "
        "Pose((i,[i])|E,(h,[h])|D) respectively.\n"
        "  (hint: reference point 'h' of the first ≠ point 'i' of the second; "
        "point 'g' of the first ≠ reference point 'h' of the second)"
    )
    assert exc.value.level == "Semantic"
    assert exc.value.operation == (
        "Composition of Pose((g,[g])|C,(h,[h])|D) and Pose((i,[i])|E,(h,[h])|D)"
    )
    assert len(exc.value.reasons) == 1
    assert isinstance(exc.value, TypeError)


def test_listing4_semantics_checking(debug_log: pytest.LogCaptureFixture) -> None:
    assert str(POSE_O1_B) == "Pose((o1,[o1])|O1,(b,[b])|B)"
    assert str(POSE_O2_E) == "Pose((o2,[o2])|O2,(e,[e])|E)"
    assert str(POSE_O2_O1) == "Pose((o2,[o2])|O2,(o1,[o1])|O1)"
    pose_e_o2 = POSE_O2_E.inverse()
    assert str(pose_e_o2) == "Pose((e,[e])|E,(o2,[o2])|O2)"
    pose_e_o1, order1 = compose(POSE_O2_O1, pose_e_o2)
    assert str(pose_e_o1) == "Pose((e,[e])|E,(o1,[o1])|O1)" and order1 == "xy"
    pose_e_b, order2 = compose(pose_e_o1, POSE_O1_B)
    assert str(pose_e_b) == "Pose((e,[e])|E,(b,[b])|B)" and order2 == "yx"
    assert messages(debug_log) == [
        ("Semantic", "Pose((o2,[o2])|O2,(e,[e])|E).inverse() is OK."),
        (
            "Semantic",
            "Composition of Pose((o2,[o2])|O2,(o1,[o1])|O1) and Pose((e,[e])|E,(o2,[o2])|O2) "
            "is OK.",
        ),
        (
            "Semantic",
            "Composition of Pose((e,[e])|E,(o1,[o1])|O1) and Pose((o1,[o1])|O1,(b,[b])|B) is OK.",
        ),
    ]


def test_listing6_coordinate_semantics_checking(debug_log: pytest.LogCaptureFixture) -> None:
    assert str(C_POSE_O1_B) == "Pose((o1,[o1])|O1,(b,[b])|B,[b])"
    pose_e_o2 = C_POSE_O2_E.inverse()
    assert str(pose_e_o2) == "Pose((e,[e])|E,(o2,[o2])|O2,[o2])"
    pose_e_o1, order1 = compose(C_POSE_O2_O1, pose_e_o2)
    assert str(pose_e_o1) == "Pose((e,[e])|E,(o1,[o1])|O1,[o1])" and order1 == "xy"
    pose_e_b, order2 = compose(pose_e_o1, C_POSE_O1_B)
    assert str(pose_e_b) == "Pose((e,[e])|E,(b,[b])|B,[b])" and order2 == "yx"
    assert isinstance(pose_e_b, PoseCoordinatesSemantics)
    assert messages(debug_log) == [
        ("Semantic", "Pose((o2,[o2])|O2,(e,[e])|E).inverse() is OK."),
        ("CoordSemantic", "Pose((o2,[o2])|O2,(e,[e])|E,[e]).inverse() is OK."),
        (
            "Semantic",
            "Composition of Pose((o2,[o2])|O2,(o1,[o1])|O1) and Pose((e,[e])|E,(o2,[o2])|O2) "
            "is OK.",
        ),
        (
            "CoordSemantic",
            "Composition of Pose((o2,[o2])|O2,(o1,[o1])|O1,[o1]) and "
            "Pose((e,[e])|E,(o2,[o2])|O2,[o2]) is OK.",
        ),
        (
            "Semantic",
            "Composition of Pose((e,[e])|E,(o1,[o1])|O1) and Pose((o1,[o1])|O1,(b,[b])|B) is OK.",
        ),
        (
            "CoordSemantic",
            "Composition of Pose((e,[e])|E,(o1,[o1])|O1,[o1]) and "
            "Pose((o1,[o1])|O1,(b,[b])|B,[b]) is OK.",
        ),
    ]


def test_box2_twists_with_different_points() -> None:
    with pytest.raises(SemanticError) as exc:
        compose(TwistSemantics("e", "C", "D"), TwistSemantics("f", "D", "E"))
    assert nok(exc) == (
        "Composition of Twist(e|C,D) and Twist(f|D,E) is NOK since:\n"
        "* The point of Twist(e|C,D) and Twist(f|D,E) have to be equal."
    )


def test_box3_angular_velocities_in_different_frames(debug_log: pytest.LogCaptureFixture) -> None:
    ang1 = AngularVelocityCoordinatesSemantics("C", "D", "r1")
    ang2 = AngularVelocityCoordinatesSemantics("D", "E", "r2")
    with pytest.raises(SemanticError) as exc:
        compose(ang1, ang2)
    assert nok(exc) == (
        "Composition of AngularVelocity(C,D,[r1]) and AngularVelocity(D,E,[r2]) is NOK since:\n"
        "* Coordinate frame of AngularVelocity(C,D,[r1]) != coordinate frame of "
        "AngularVelocity(D,E,[r2])"
    )
    assert exc.value.level == "CoordSemantic"
    assert messages(debug_log) == [
        ("Semantic", "Composition of AngularVelocity(C,D) and AngularVelocity(D,E) is OK.")
    ]


def test_box4_orientation_order_from_semantics(debug_log: pytest.LogCaptureFixture) -> None:
    orient1 = OrientationCoordinatesSemantics("a", "C", "b", "D", "b")
    orient2 = OrientationCoordinatesSemantics("b", "D", "c", "E", "c")
    result, order = compose(orient1, orient2)
    assert str(result) == "Orientation([a]|C,[c]|E,[c])"
    assert order == "yx"  # coordinates: R2 @ R1
    assert messages(debug_log) == [
        (
            "Semantic",
            "Composition of Orientation([a]|C,[b]|D) and Orientation([b]|D,[c]|E) is OK.",
        ),
        (
            "CoordSemantic",
            "Composition of Orientation([a]|C,[b]|D,[b]) and Orientation([b]|D,[c]|E,[c]) is OK.",
        ),
    ]
    assert orient2 @ orient1 == result


def test_box5_integration_needs_point_as_frame_origin() -> None:
    with pytest.raises(SemanticError) as exc:
        TwistCoordinatesSemantics("e", "C", "D", "r").integrate(1.0)
    assert nok(exc) == (
        "Twist(e|C,D,[r]).integrate() is NOK since:\n"
        "* Coordinate frame of Twist(e|C,D,[r]) != point of Twist(e|C,D,[r])"
    )
    assert exc.value.level == "CoordSemantic"
    pose = TwistCoordinatesSemantics("e", "C", "D", "e").integrate(0.1)
    assert pose == PoseCoordinatesSemantics("e", "e", "C", "e", "e", "D", "e")
    assert str(pose) == "Pose((e,[e])|C,(e,[e])|D,[e])"
    assert rules.integrate_semantics(TwistCoordinatesSemantics("e", "C", "D", "e")) == pose
    assert not hasattr(TwistSemantics("e", "C", "D"), "integrate")
    with pytest.raises(TypeError, match="needs coordinate semantics"):
        rules.integrate_semantics(TwistSemantics("e", "C", "D"))
    with pytest.raises(TypeError, match="integrate is not defined for WrenchCoordinatesSemantics"):
        rules.integrate_semantics(WrenchCoordinatesSemantics("e", "C", "D", "e"))


# --------------------------------------------------------------------------- compose, all kinds


def test_compose_position_both_orders() -> None:
    p1 = PositionSemantics("e", "C", "f", "D")
    p2 = PositionSemantics("f", "D", "g", "E")
    assert compose(p1, p2) == (PositionSemantics("e", "C", "g", "E"), "yx")
    assert compose(p2, p1) == (PositionSemantics("e", "C", "g", "E"), "xy")
    c1 = p1.with_coordinate_frame("r")
    c2 = p2.with_coordinate_frame("r")
    assert compose(c1, c2) == (PositionCoordinatesSemantics("e", "C", "g", "E", "r"), "yx")


def test_compose_position_no_chain_message() -> None:
    p1 = PositionSemantics("e", "C", "f", "D")
    p2 = PositionSemantics("f", "X", "g", "E")
    with pytest.raises(SemanticError) as exc:
        compose(p1, p2)
    assert exc.value.reasons == (
        "Either the reference point and reference body of Position(e|C,f|D) have to be equal to "
        "the point and body of Position(f|X,g|E) respectively\nOR\n"
        "the point and body of Position(e|C,f|D) have to be equal to the reference point and "
        "reference body of Position(f|X,g|E) respectively.",
    )


def test_compose_orientation_no_chain_message() -> None:
    o1 = OrientationSemantics("a", "C", "b", "D")
    o2 = OrientationSemantics("c", "E", "d", "F")
    with pytest.raises(SemanticError) as exc:
        compose(o1, o2)
    assert exc.value.reasons == (
        "Either the reference orientation frame and reference body of Orientation([a]|C,[b]|D) "
        "have to be equal to the orientation frame and body of Orientation([c]|E,[d]|F) "
        "respectively\nOR\n"
        "the orientation frame and body of Orientation([a]|C,[b]|D) have to be equal to the "
        "reference orientation frame and reference body of Orientation([c]|E,[d]|F) "
        "respectively.",
    )


def test_compose_pose_body_must_chain_too() -> None:
    # frames chain but bodies do not
    with pytest.raises(SemanticError, match="Either the reference point"):
        compose(
            PoseSemantics("a", "a", "A", "b", "b", "B"), PoseSemantics("b", "b", "X", "c", "c", "C")
        )


def test_compose_velocities() -> None:
    lin1 = LinearVelocitySemantics("e", "C", "D")
    lin2 = LinearVelocitySemantics("e", "D", "E")
    assert compose(lin1, lin2) == (LinearVelocitySemantics("e", "C", "E"), "yx")
    assert compose(lin2, lin1) == (LinearVelocitySemantics("e", "C", "E"), "xy")
    ang = compose(AngularVelocitySemantics("C", "D"), AngularVelocitySemantics("D", "E"))
    assert ang == (AngularVelocitySemantics("C", "E"), "yx")
    tw = compose(
        TwistCoordinatesSemantics("e", "D", "E", "r"), TwistCoordinatesSemantics("e", "C", "D", "r")
    )
    assert tw == (TwistCoordinatesSemantics("e", "C", "E", "r"), "xy")


def test_compose_velocities_no_chain_and_point_messages() -> None:
    with pytest.raises(SemanticError) as exc:
        compose(AngularVelocitySemantics("C", "D"), AngularVelocitySemantics("E", "F"))
    assert exc.value.reasons == (
        "Either the reference body of AngularVelocity(C,D) has to be equal to the body of "
        "AngularVelocity(E,F)\nOR\nthe body of AngularVelocity(C,D) has to be equal to the "
        "reference body of AngularVelocity(E,F).",
    )
    with pytest.raises(SemanticError) as exc:
        compose(LinearVelocitySemantics("e", "C", "D"), LinearVelocitySemantics("f", "E", "F"))
    assert exc.value.reasons == (
        "Either the reference body of LinearVelocity(e|C,D) has to be equal to the body of "
        "LinearVelocity(f|E,F)\nOR\nthe body of LinearVelocity(e|C,D) has to be equal to the "
        "reference body of LinearVelocity(f|E,F).",
        "The point of LinearVelocity(e|C,D) and LinearVelocity(f|E,F) have to be equal.",
    )


def test_compose_ambiguous() -> None:
    a = PoseSemantics("a", "a", "A", "b", "b", "B")
    b = PoseSemantics("b", "b", "B", "a", "a", "A")
    with pytest.raises(SemanticError) as exc:
        compose(a, b)
    assert exc.value.reasons == (
        "The composition order of Pose((a,[a])|A,(b,[b])|B) and Pose((b,[b])|B,(a,[a])|A) is "
        "ambiguous: both orders chain, since the point, orientation frame, and body of each are "
        "equal to the reference point, reference orientation frame, and reference body of the "
        "other",
    )
    with pytest.raises(
        SemanticError, match="ambiguous: both orders chain, since the body of each is"
    ):
        compose(AngularVelocitySemantics("C", "D"), AngularVelocitySemantics("D", "C"))
    # the strict matrix form is never ambiguous
    assert a @ b == PoseSemantics("b", "b", "B", "b", "b", "B")
    assert b @ a == PoseSemantics("a", "a", "A", "a", "a", "A")


def test_compose_pose_coordinate_frame_rule() -> None:
    x = PoseCoordinatesSemantics("o2", "o2", "O2", "o1", "o1", "O1", "o1")
    y = PoseCoordinatesSemantics("e", "e", "E", "o2", "o2", "O2", "w")
    with pytest.raises(SemanticError) as exc:
        compose(x, y)
    assert nok(exc) == (
        "Composition of Pose((o2,[o2])|O2,(o1,[o1])|O1,[o1]) and Pose((e,[e])|E,(o2,[o2])|O2,[w]) "
        "is NOK since:\n"
        "* Coordinate frame of Pose((e,[e])|E,(o2,[o2])|O2,[w]) != reference orientation frame of "
        "Pose((e,[e])|E,(o2,[o2])|O2,[w])"
    )
    assert exc.value.level == "CoordSemantic"


def test_compose_semantic_level_fails_first_at_coordinate_level() -> None:
    x = TwistCoordinatesSemantics("e", "C", "D", "r1")
    y = TwistCoordinatesSemantics("f", "D", "E", "r2")
    with pytest.raises(SemanticError) as exc:
        compose(x, y)
    assert exc.value.level == "Semantic"
    assert exc.value.operation == "Composition of Twist(e|C,D) and Twist(f|D,E)"


@pytest.mark.parametrize(
    ("x", "y", "match"),
    [
        (POSE_O1_B, C_POSE_O1_B, "same level"),
        (POSE_O1_B, PositionSemantics("a", "B", "b", "C"), "same relation type"),
        (ForceSemantics("e", "C", "D"), ForceSemantics("e", "D", "E"), "not defined for Force"),
        (POSE_O1_B, "Pose", "expects semantics objects"),
        (1, POSE_O1_B, "got int"),
    ],
)
def test_compose_type_errors(x: object, y: object, match: str) -> None:
    with pytest.raises(TypeError, match=match) as exc:
        compose(x, y)  # type: ignore[arg-type]
    assert not isinstance(exc.value, SemanticError)


# --------------------------------------------------------------------------- matmul


def test_matmul() -> None:
    t_b_a = PoseCoordinatesSemantics("a", "a", "A", "b", "b", "B", "b")
    t_a_c = PoseCoordinatesSemantics("c", "c", "C", "a", "a", "A", "a")
    expected = PoseCoordinatesSemantics("c", "c", "C", "b", "b", "B", "b")
    assert rules.matmul_semantics(t_b_a, t_a_c) == expected
    assert t_b_a @ t_a_c == expected
    assert POSE_O2_O1 @ POSE_O2_E.inverse() == compose(POSE_O2_O1, POSE_O2_E.inverse())[0]
    with pytest.raises(SemanticError) as exc:
        t_a_c @ t_b_a
    assert nok(exc) == (
        "Composition of Pose((c,[c])|C,(a,[a])|A) and Pose((a,[a])|A,(b,[b])|B) is NOK since:\n"
        "* For Pose((c,[c])|C,(a,[a])|A) @ Pose((a,[a])|A,(b,[b])|B), the point, orientation "
        "frame, and body of Pose((c,[c])|C,(a,[a])|A) have to be equal to the reference point, "
        "reference orientation frame, and reference body of Pose((a,[a])|A,(b,[b])|B) "
        "respectively.\n"
        "  (hint: point 'c' of the first ≠ reference point 'b' of the second)"
    )
    o1 = OrientationSemantics("a", "C", "b", "D")
    o2 = OrientationSemantics("b", "D", "c", "E")
    assert o2 @ o1 == OrientationSemantics("a", "C", "c", "E")
    with pytest.raises(SemanticError, match=r"For Orientation\(\[a\]\|C,\[b\]\|D\) @ "):
        o1 @ o2
    with pytest.raises(TypeError, match="not defined for PositionSemantics"):
        rules.matmul_semantics(
            PositionSemantics("a", "A", "b", "B"), PositionSemantics("b", "B", "c", "C")
        )
    with pytest.raises(TypeError):
        o1 @ 3


def test_matmul_coordinate_frame_rule() -> None:
    t_b_a = PoseCoordinatesSemantics("a", "a", "A", "b", "b", "B", "a")
    t_a_c = PoseCoordinatesSemantics("c", "c", "C", "a", "a", "A", "a")
    with pytest.raises(SemanticError) as exc:
        t_b_a @ t_a_c
    assert exc.value.reasons == (
        "Coordinate frame of Pose((a,[a])|A,(b,[b])|B,[a]) != reference orientation frame of "
        "Pose((a,[a])|A,(b,[b])|B,[a])",
    )


# --------------------------------------------------------------------------- inverse


@pytest.mark.parametrize(
    ("sem", "expected"),
    [
        (PositionSemantics("e", "C", "f", "D"), "Position(f|D,e|C)"),
        (PositionCoordinatesSemantics("e", "C", "f", "D", "r"), "Position(f|D,e|C,[r])"),
        (OrientationSemantics("a", "C", "b", "D"), "Orientation([b]|D,[a]|C)"),
        (OrientationCoordinatesSemantics("a", "C", "b", "D", "b"), "Orientation([b]|D,[a]|C,[a])"),
        (PoseSemantics("p", "o", "C", "q", "s", "D"), "Pose((q,[s])|D,(p,[o])|C)"),
        (
            PoseCoordinatesSemantics("o2", "o2", "O2", "e", "e", "E", "e"),
            "Pose((e,[e])|E,(o2,[o2])|O2,[o2])",
        ),
        (LinearVelocitySemantics("e", "C", "D"), "LinearVelocity(e|D,C)"),
        (LinearVelocityCoordinatesSemantics("e", "C", "D", "r"), "LinearVelocity(e|D,C,[r])"),
        (AngularVelocitySemantics("C", "D"), "AngularVelocity(D,C)"),
        (AngularVelocityCoordinatesSemantics("C", "D", "r"), "AngularVelocity(D,C,[r])"),
        (TwistSemantics("e", "C", "D"), "Twist(e|D,C)"),
        (TwistCoordinatesSemantics("e", "C", "D", "r"), "Twist(e|D,C,[r])"),
        (ForceSemantics("e", "C", "D"), "Force(e|D,C)"),
        (ForceCoordinatesSemantics("e", "C", "D", "r"), "Force(e|D,C,[r])"),
        (TorqueSemantics("C", "D"), "Torque(D,C)"),
        (TorqueCoordinatesSemantics("C", "D", "r"), "Torque(D,C,[r])"),
        (WrenchSemantics("e", "C", "D"), "Wrench(e|D,C)"),
        (WrenchCoordinatesSemantics("e", "C", "D", "r"), "Wrench(e|D,C,[r])"),
    ],
)
def test_inverse_all_kinds(sem: Semantics, expected: str) -> None:
    result = sem.inverse()
    assert str(result) == expected
    assert type(result) is type(sem)
    assert rules.inverse_semantics(sem) == result
    if sem.kind not in ("Pose", "Orientation"):
        assert result.inverse() == sem


def test_inverse_logs_both_levels(debug_log: pytest.LogCaptureFixture) -> None:
    WrenchCoordinatesSemantics("e", "C", "D", "r").inverse()
    assert messages(debug_log) == [
        ("Semantic", "Wrench(e|C,D).inverse() is OK."),
        ("CoordSemantic", "Wrench(e|C,D,[r]).inverse() is OK."),
    ]


def test_inverse_pose_needs_frame_equal_ref_orientation_frame() -> None:
    with pytest.raises(SemanticError) as exc:
        PoseCoordinatesSemantics("o2", "o2", "O2", "e", "e", "E", "w").inverse()
    assert nok(exc) == (
        "Pose((o2,[o2])|O2,(e,[e])|E,[w]).inverse() is NOK since:\n"
        "* Coordinate frame of Pose((o2,[o2])|O2,(e,[e])|E,[w]) != reference orientation frame "
        "of Pose((o2,[o2])|O2,(e,[e])|E,[w])"
    )
    with pytest.raises(SemanticError, match="reference orientation frame of Orientation"):
        OrientationCoordinatesSemantics("a", "C", "b", "D", "a").inverse()
    with pytest.raises(TypeError, match="got str"):
        rules.inverse_semantics("Pose")  # type: ignore[arg-type]


# --------------------------------------------------------------------------- frames and points


def test_change_coordinate_frame() -> None:
    twist = TwistCoordinatesSemantics("e", "C", "D", "r1")
    rot = OrientationCoordinatesSemantics("r1", "C", "r2", "D", "r2")
    assert twist.change_coordinate_frame(rot) == TwistCoordinatesSemantics("e", "C", "D", "r2")
    assert PositionCoordinatesSemantics("e", "C", "f", "D", "r1").change_coordinate_frame(rot) == (
        PositionCoordinatesSemantics("e", "C", "f", "D", "r2")
    )
    torque = TorqueCoordinatesSemantics("C", "D", "r1")
    assert rules.change_coordinate_frame_semantics(torque, rot) == (
        TorqueCoordinatesSemantics("C", "D", "r2")
    )
    bad = OrientationCoordinatesSemantics("r3", "C", "r2", "D", "r3")
    with pytest.raises(SemanticError) as exc:
        twist.change_coordinate_frame(bad)
    assert nok(exc) == (
        "Twist(e|C,D,[r1]).change_coordinate_frame(Orientation([r3]|C,[r2]|D,[r3])) is NOK "
        "since:\n"
        "* The orientation frame [r3] of Orientation([r3]|C,[r2]|D,[r3]) has to be equal to the "
        "coordinate frame [r1] of Twist(e|C,D,[r1])\n"
        "* Coordinate frame of Orientation([r3]|C,[r2]|D,[r3]) != reference orientation frame of "
        "Orientation([r3]|C,[r2]|D,[r3])"
    )
    assert exc.value.level == "CoordSemantic"


def test_change_coordinate_frame_type_errors() -> None:
    rot = OrientationCoordinatesSemantics("r1", "C", "r2", "D", "r2")
    with pytest.raises(TypeError, match="needs coordinate semantics"):
        rules.change_coordinate_frame_semantics(TwistSemantics("e", "C", "D"), rot)
    with pytest.raises(TypeError, match="not defined for PoseCoordinatesSemantics"):
        rules.change_coordinate_frame_semantics(C_POSE_O1_B, rot)
    with pytest.raises(TypeError, match="orientation to be a OrientationCoordinatesSemantics"):
        rules.change_coordinate_frame_semantics(
            TwistCoordinatesSemantics("e", "C", "D", "r1"), rot.semantics
        )


@pytest.mark.parametrize("cls", [TwistSemantics, WrenchSemantics])
def test_change_point_coordinate_free(cls: type[TwistSemantics]) -> None:
    x = cls("e", "C", "D")
    pos = PositionSemantics("f", "C", "e", "C")
    assert x.change_point(pos) == cls("f", "C", "D")
    assert rules.change_point_semantics(x, pos) == cls("f", "C", "D")
    with pytest.raises(SemanticError) as exc:
        x.change_point(PositionSemantics("f", "X", "g", "Y"))
    name = cls.kind
    assert nok(exc) == (
        f"{name}(e|C,D).change_point(Position(f|X,g|Y)) is NOK since:\n"
        f"* The reference point g of Position(f|X,g|Y) has to be equal to the point e of "
        f"{name}(e|C,D)\n"
        f"* The body X of Position(f|X,g|Y) has to be equal to the body C of {name}(e|C,D)\n"
        f"* The reference body Y of Position(f|X,g|Y) has to be equal to the body C of "
        f"{name}(e|C,D)"
    )


def test_change_point_coordinate_level() -> None:
    twist = TwistCoordinatesSemantics("e", "C", "D", "r")
    pos = PositionCoordinatesSemantics("f", "C", "e", "C", "r")
    assert twist.change_point(pos) == TwistCoordinatesSemantics("f", "C", "D", "r")
    wrench = WrenchCoordinatesSemantics("e", "C", "D", "r")
    assert wrench.change_point(pos) == WrenchCoordinatesSemantics("f", "C", "D", "r")
    with pytest.raises(SemanticError) as exc:
        twist.change_point(PositionCoordinatesSemantics("f", "C", "e", "C", "s"))
    assert exc.value.level == "CoordSemantic"
    assert exc.value.reasons == (
        "Coordinate frame of Twist(e|C,D,[r]) != coordinate frame of Position(f|C,e|C,[s])",
    )
    with pytest.raises(TypeError, match="position to be a PositionCoordinatesSemantics"):
        twist.change_point(pos.semantics)
    with pytest.raises(TypeError, match="change_point is not defined for LinearVelocity"):
        rules.change_point_semantics(LinearVelocitySemantics("e", "C", "D"), pos.semantics)


def test_power() -> None:
    rules.power_semantics(WrenchSemantics("e", "C", "D"), TwistSemantics("e", "C", "W"))
    rules.power_semantics(
        WrenchCoordinatesSemantics("e", "C", "D", "r"),
        TwistCoordinatesSemantics("e", "C", "D", "r"),
    )
    rules.power_semantics(ForceSemantics("e", "C", "D"), LinearVelocitySemantics("e", "C", "D"))
    rules.power_semantics(TorqueSemantics("C", "D"), AngularVelocitySemantics("C", "D"))
    with pytest.raises(SemanticError) as exc:
        rules.power_semantics(WrenchSemantics("e", "C", "D"), TwistSemantics("f", "E", "D"))
    assert nok(exc) == (
        "Power of Wrench(e|C,D) and Twist(f|E,D) is NOK since:\n"
        "* The point of Wrench(e|C,D) and Twist(f|E,D) have to be equal.\n"
        "* The body of Wrench(e|C,D) and Twist(f|E,D) have to be equal."
    )
    with pytest.raises(SemanticError) as exc:
        rules.power_semantics(
            WrenchCoordinatesSemantics("e", "C", "D", "r"),
            TwistCoordinatesSemantics("e", "C", "D", "s"),
        )
    assert exc.value.reasons == (
        "Coordinate frame of Wrench(e|C,D,[r]) != coordinate frame of Twist(e|C,D,[s])",
    )
    with pytest.raises(
        TypeError, match="Power of TwistSemantics and WrenchSemantics is not defined"
    ):
        rules.power_semantics(TwistSemantics("e", "C", "D"), WrenchSemantics("e", "C", "D"))
    with pytest.raises(TypeError, match="same level"):
        rules.power_semantics(
            WrenchSemantics("e", "C", "D"), TwistCoordinatesSemantics("e", "C", "D", "r")
        )


def test_pose_from_position_orientation() -> None:
    make = rules.pose_from_position_orientation_semantics
    pos = PositionSemantics("e", "C", "f", "D")
    ori = OrientationSemantics("a", "C", "b", "D")
    assert str(make(pos, ori)) == "Pose((e,[a])|C,(f,[b])|D)"
    cpos = pos.with_coordinate_frame("b")
    cori = ori.with_coordinate_frame("b")
    assert str(make(cpos, cori)) == "Pose((e,[a])|C,(f,[b])|D,[b])"
    with pytest.raises(SemanticError) as exc:
        make(pos, OrientationSemantics("a", "X", "b", "Y"))
    assert nok(exc) == (
        "Construction of a Pose from Position(e|C,f|D) and Orientation([a]|X,[b]|Y) is NOK "
        "since:\n"
        "* The body of Position(e|C,f|D) and Orientation([a]|X,[b]|Y) have to be equal.\n"
        "* The reference body of Position(e|C,f|D) and Orientation([a]|X,[b]|Y) have to be equal."
    )
    with pytest.raises(SemanticError) as exc:
        make(pos.with_coordinate_frame("r"), cori)
    assert exc.value.reasons == (
        "Coordinate frame of Position(e|C,f|D,[r]) != coordinate frame of "
        "Orientation([a]|C,[b]|D,[b])",
    )
    with pytest.raises(TypeError, match="same level"):
        make(pos, cori)
    with pytest.raises(TypeError, match="orientation argument"):
        make(pos, pos)


# --------------------------------------------------------------------------- representations


def test_representation_checks() -> None:
    check = rules.representation_semantics_check
    check(C_POSE_O1_B, "SE3")
    check(OrientationCoordinatesSemantics("a", "C", "b", "D", "b"), "SO3")
    check(TwistCoordinatesSemantics("e", "C", "D", "anything"), "vector6")
    check(PositionCoordinatesSemantics("e", "C", "f", "D", "r"), "vector3")
    check(WrenchCoordinatesSemantics("e", "C", "D", "r"), "vector")
    with pytest.raises(SemanticError) as exc:
        check(OrientationCoordinatesSemantics("a", "C", "b", "D", "a"), "SO3")
    assert nok(exc) == (
        "Orientation([a]|C,[b]|D,[a]) with SO3 coordinates is NOK since:\n"
        "* The coordinate frame [a] of Orientation([a]|C,[b]|D,[a]) has to be equal to its "
        "reference orientation frame [b]"
    )
    assert exc.value.level == "CoordSemantic"
    with pytest.raises(SemanticError) as exc:
        check(PoseCoordinatesSemantics("a", "b", "C", "c", "d", "D", "r"), "SE3")
    assert exc.value.reasons == (
        "The point a and the orientation frame [b] of Pose((a,[b])|C,(c,[d])|D,[r]) have to "
        "belong to the same frame",
        "The reference point c and the reference orientation frame [d] of "
        "Pose((a,[b])|C,(c,[d])|D,[r]) have to belong to the same frame",
        "The coordinate frame [r] of Pose((a,[b])|C,(c,[d])|D,[r]) has to be equal to its "
        "reference orientation frame [d]",
    )
    with pytest.raises(TypeError, match="SE3 representation is not defined for Orientation"):
        check(OrientationCoordinatesSemantics("a", "C", "b", "D", "b"), "SE3")
    with pytest.raises(TypeError, match="vector3 representation is not defined for Twist"):
        check(TwistCoordinatesSemantics("e", "C", "D", "e"), "vector3")
    with pytest.raises(TypeError, match="needs coordinate semantics"):
        check(POSE_O1_B, "SE3")
    with pytest.raises(ValueError, match="unknown coordinate representation 'quat'"):
        check(C_POSE_O1_B, "quat")


# --------------------------------------------------------------------------- interface checks


def test_expect_semantics() -> None:
    expect = rules.expect_semantics
    expect(C_POSE_O1_B, PoseCoordinatesSemantics("o1", "o1", "O1", "b", "b", "B", "b"))
    expect(C_POSE_O1_B, POSE_O1_B)  # coordinate-free expectation: frame not compared
    wanted = PoseSemantics("o1", "o1", "O1", "b", "b", "W")
    with pytest.raises(SemanticError) as exc:
        expect(C_POSE_O1_B, wanted)
    assert nok(exc) == (
        "Interface check of Pose((o1,[o1])|O1,(b,[b])|B,[b]) against expected "
        "Pose((o1,[o1])|O1,(b,[b])|W) is NOK since:\n"
        "* The ref_body of Pose((o1,[o1])|O1,(b,[b])|B,[b]) is 'B', expected 'W'"
    )
    assert exc.value.level == "Semantic"
    with pytest.raises(SemanticError) as exc:
        expect(C_POSE_O1_B, PoseCoordinatesSemantics("o1", "o1", "O1", "b", "b", "B", "o1"))
    assert exc.value.reasons == (
        "The coordinate_frame of Pose((o1,[o1])|O1,(b,[b])|B,[b]) is 'b', expected 'o1'",
    )
    assert exc.value.level == "CoordSemantic"
    with pytest.raises(SemanticError) as exc:
        expect(TwistCoordinatesSemantics("e", "E", "B", "b"), C_POSE_O1_B)
    assert exc.value.reasons == (
        "Twist(e|E,B,[b]) is a TwistCoordinatesSemantics, expected a PoseCoordinatesSemantics",
    )
    with pytest.raises(
        SemanticError, match="is a PoseSemantics, expected a PoseCoordinatesSemantics"
    ):
        expect(POSE_O1_B, C_POSE_O1_B)


def test_expect_semantics_refuses_a_non_semantics_argument_by_name() -> None:
    for args, got in (((1.0, POSE_O1_B), "float"), ((POSE_O1_B, "Pose"), "str")):
        with pytest.raises(
            TypeError,
            match=f"^expect expects semantics objects \\(e.g. PoseSemantics\\), got {got}$",
        ):
            rules.expect_semantics(*args)


def _coordinate_free_violations() -> dict[str, Any]:
    pose_ab = PoseSemantics("a", "a", "A", "b", "b", "B")
    pose_cd = PoseSemantics("c", "c", "C", "d", "d", "D")
    return {
        "compose": lambda: rules.compose_semantics(pose_ab, pose_cd),
        "matmul": lambda: rules.matmul_semantics(pose_ab, pose_cd),
        "change_point": lambda: rules.change_point_semantics(
            TwistSemantics("e", "C", "D"), PositionSemantics("f", "X", "g", "Y")
        ),
        "power": lambda: rules.power_semantics(
            WrenchSemantics("e", "C", "D"), TwistSemantics("f", "C", "D")
        ),
        "pose_from_position_orientation": lambda: rules.pose_from_position_orientation_semantics(
            PositionSemantics("a", "A", "b", "B"), OrientationSemantics("c", "C", "d", "D")
        ),
    }


@pytest.mark.parametrize("rule", list(_coordinate_free_violations()))
def test_a_coordinate_free_violation_is_reported_at_the_semantic_level(rule: str) -> None:
    with pytest.raises(SemanticError) as exc:
        _coordinate_free_violations()[rule]()
    assert exc.value.level == "Semantic"


_RULES = {
    "compose": rules.compose_semantics,
    "matmul": rules.matmul_semantics,
    "inverse": rules.inverse_semantics,
    "change_coordinate_frame": rules.change_coordinate_frame_semantics,
    "change_point": rules.change_point_semantics,
    "integrate": rules.integrate_semantics,
    "power": rules.power_semantics,
    "pose_from_position_orientation": rules.pose_from_position_orientation_semantics,
}
_ARGUMENTS = {
    "1.0": 1.0,
    "pose": PoseSemantics("a", "a", "A", "b", "b", "B"),
    "pose_c": PoseCoordinatesSemantics("a", "a", "A", "b", "b", "B", "b"),
    "twist": TwistSemantics("e", "C", "D"),
    "twist_c": TwistCoordinatesSemantics("e", "C", "D", "r"),
    "wrench": WrenchSemantics("e", "C", "D"),
    "wrench_c": WrenchCoordinatesSemantics("e", "C", "D", "r"),
    "orient": OrientationSemantics("r", "D", "s", "D"),
    "orient_c": OrientationCoordinatesSemantics("r", "D", "s", "D", "s"),
    "pos": PositionSemantics("f", "C", "e", "C"),
    "pos_c": PositionCoordinatesSemantics("f", "C", "e", "C", "r"),
    "lin": LinearVelocitySemantics("e", "C", "D"),
}
REFUSALS = [
    (
        "compose",
        ("1.0", "pose"),
        "Composition expects semantics objects (e.g. PoseSemantics), got float",
    ),
    (
        "compose",
        ("pose", "1.0"),
        "Composition expects semantics objects (e.g. PoseSemantics), got float",
    ),
    (
        "compose",
        ("twist", "pose"),
        (
            "Composition of TwistSemantics and PoseSemantics: both arguments must be "
            "semantics of the same relation type"
        ),
    ),
    (
        "matmul",
        ("1.0", "pose"),
        "Composition expects semantics objects (e.g. PoseSemantics), got float",
    ),
    (
        "matmul",
        ("twist", "twist"),
        "Composition is not defined for TwistSemantics (defined for: Orientation, Pose)",
    ),
    (
        "inverse",
        ("1.0",),
        "inverse expects semantics objects (e.g. PoseSemantics), got float",
    ),
    (
        "change_coordinate_frame",
        ("1.0", "orient_c"),
        ("change_coordinate_frame expects semantics objects (e.g. PoseSemantics), got float"),
    ),
    (
        "change_coordinate_frame",
        ("twist_c", "1.0"),
        (
            "change_coordinate_frame expects the orientation to be a "
            "OrientationCoordinatesSemantics, got float"
        ),
    ),
    (
        "change_coordinate_frame",
        ("twist", "orient_c"),
        (
            "change_coordinate_frame needs coordinate semantics: TwistSemantics has no "
            "coordinate frame (use TwistCoordinatesSemantics)"
        ),
    ),
    (
        "change_coordinate_frame",
        ("pose_c", "orient_c"),
        (
            "change_coordinate_frame is not defined for PoseCoordinatesSemantics (defined "
            "for: Position, LinearVelocity, AngularVelocity, Twist, Force, Torque, Wrench, "
            "SpatialAcceleration, LinearAcceleration, AngularAcceleration, SpatialInertia, "
            "Momentum)"
        ),
    ),
    (
        "change_point",
        ("1.0", "pos"),
        "change_point expects semantics objects (e.g. PoseSemantics), got float",
    ),
    (
        "change_point",
        ("twist", "1.0"),
        "change_point expects the position to be a PositionSemantics, got float",
    ),
    (
        "change_point",
        ("lin", "pos"),
        (
            "change_point is not defined for LinearVelocitySemantics (defined for: Twist, "
            "Wrench, SpatialAcceleration, SpatialInertia, Momentum)"
        ),
    ),
    (
        "integrate",
        ("1.0",),
        "integrate expects semantics objects (e.g. PoseSemantics), got float",
    ),
    (
        "integrate",
        ("pose_c",),
        "integrate is not defined for PoseCoordinatesSemantics (defined for: Twist)",
    ),
    (
        "integrate",
        ("twist",),
        (
            "integrate needs coordinate semantics: TwistSemantics has no coordinate frame "
            "(use TwistCoordinatesSemantics)"
        ),
    ),
    (
        "power",
        ("1.0", "twist"),
        "Power expects semantics objects (e.g. PoseSemantics), got float",
    ),
    (
        "power",
        ("wrench", "1.0"),
        "Power expects semantics objects (e.g. PoseSemantics), got float",
    ),
    (
        "power",
        ("wrench_c", "twist"),
        (
            "Power of WrenchCoordinatesSemantics and TwistSemantics: both arguments must be "
            "at the same level (both coordinate-free semantics or both coordinate semantics)"
        ),
    ),
    (
        "power",
        ("twist", "wrench"),
        (
            "Power of TwistSemantics and WrenchSemantics is not defined (defined for: "
            "(Wrench, Twist), (Force, LinearVelocity), (Torque, AngularVelocity))"
        ),
    ),
    (
        "pose_from_position_orientation",
        ("1.0", "orient"),
        "Pose construction expects semantics objects (e.g. PoseSemantics), got float",
    ),
    (
        "pose_from_position_orientation",
        ("pos", "1.0"),
        "Pose construction expects semantics objects (e.g. PoseSemantics), got float",
    ),
    (
        "pose_from_position_orientation",
        ("orient", "orient"),
        (
            "Pose construction (position argument) is not defined for OrientationSemantics "
            "(defined for: Position)"
        ),
    ),
    (
        "pose_from_position_orientation",
        ("pos", "pos"),
        (
            "Pose construction (orientation argument) is not defined for PositionSemantics "
            "(defined for: Orientation)"
        ),
    ),
    (
        "pose_from_position_orientation",
        ("pos_c", "orient"),
        (
            "Pose construction of PositionCoordinatesSemantics and OrientationSemantics: both"
            " arguments must be at the same level (both coordinate-free semantics or both "
            "coordinate semantics)"
        ),
    ),
]
"""Each argument check of each rule: the arguments (names of ``_ARGUMENTS``), the message."""


@pytest.mark.parametrize(("rule", "arguments", "message"), REFUSALS)
def test_each_argument_check_of_each_rule_names_the_operation(
    rule: str, arguments: tuple[str, ...], message: str
) -> None:
    with pytest.raises(TypeError) as exc:
        _RULES[rule](*(_ARGUMENTS[a] for a in arguments))
    assert str(exc.value) == message


VIOLATIONS: dict[str, tuple[Any, str, str]] = {
    "change_point": (
        lambda: rules.change_point_semantics(
            TwistCoordinatesSemantics("e", "C", "D", "r"),
            PositionCoordinatesSemantics("f", "C", "e", "C", "s"),
        ),
        "CoordSemantic",
        (
            "Twist(e|C,D,[r]).change_point(Position(f|C,e|C,[s])) is NOK since:\n"
            "* Coordinate frame of Twist(e|C,D,[r]) != coordinate frame of "
            "Position(f|C,e|C,[s])"
        ),
    ),
    "change_coordinate_frame": (
        lambda: rules.change_coordinate_frame_semantics(
            TwistCoordinatesSemantics("e", "C", "D", "r"),
            OrientationCoordinatesSemantics("q", "D", "s", "D", "s"),
        ),
        "CoordSemantic",
        (
            "Twist(e|C,D,[r]).change_coordinate_frame(Orientation([q]|D,[s]|D,[s])) is "
            "NOK since:\n"
            "* The orientation frame [q] of Orientation([q]|D,[s]|D,[s]) has to be equal "
            "to the coordinate frame [r] of Twist(e|C,D,[r])"
        ),
    ),
    "integrate": (
        lambda: rules.integrate_semantics(TwistCoordinatesSemantics("e", "C", "D", "r")),
        "CoordSemantic",
        (
            "Twist(e|C,D,[r]).integrate() is NOK since:\n"
            "* Coordinate frame of Twist(e|C,D,[r]) != point of Twist(e|C,D,[r])"
        ),
    ),
    "power": (
        lambda: rules.power_semantics(
            WrenchCoordinatesSemantics("e", "C", "D", "r"),
            TwistCoordinatesSemantics("e", "C", "D", "s"),
        ),
        "CoordSemantic",
        (
            "Power of Wrench(e|C,D,[r]) and Twist(e|C,D,[s]) is NOK since:\n"
            "* Coordinate frame of Wrench(e|C,D,[r]) != coordinate frame of "
            "Twist(e|C,D,[s])"
        ),
    ),
    "compose": (
        lambda: rules.compose_semantics(
            PoseCoordinatesSemantics("a", "a", "A", "b", "b", "B", "a"),
            PoseCoordinatesSemantics("b", "b", "B", "c", "c", "C", "c"),
        ),
        "CoordSemantic",
        (
            "Composition of Pose((a,[a])|A,(b,[b])|B,[a]) and "
            "Pose((b,[b])|B,(c,[c])|C,[c]) is NOK since:\n"
            "* Coordinate frame of Pose((a,[a])|A,(b,[b])|B,[a]) != reference orientation"
            " frame of Pose((a,[a])|A,(b,[b])|B,[a])"
        ),
    ),
    "inverse": (
        lambda: rules.inverse_semantics(
            PoseCoordinatesSemantics("a", "a", "A", "b", "b", "B", "a")
        ),
        "CoordSemantic",
        (
            "Pose((a,[a])|A,(b,[b])|B,[a]).inverse() is NOK since:\n"
            "* Coordinate frame of Pose((a,[a])|A,(b,[b])|B,[a]) != reference orientation"
            " frame of Pose((a,[a])|A,(b,[b])|B,[a])"
        ),
    ),
    "pose_from_position_orientation": (
        lambda: rules.pose_from_position_orientation_semantics(
            PositionCoordinatesSemantics("a", "A", "b", "B", "r"),
            OrientationCoordinatesSemantics("a", "A", "b", "B", "b"),
        ),
        "CoordSemantic",
        (
            "Construction of a Pose from Position(a|A,b|B,[r]) and "
            "Orientation([a]|A,[b]|B,[b]) is NOK since:\n"
            "* Coordinate frame of Position(a|A,b|B,[r]) != coordinate frame of "
            "Orientation([a]|A,[b]|B,[b])"
        ),
    ),
    "pose_from_position_orientation_free": (
        lambda: rules.pose_from_position_orientation_semantics(
            PositionSemantics("a", "A", "b", "B"), OrientationSemantics("a", "C", "b", "D")
        ),
        "Semantic",
        (
            "Construction of a Pose from Position(a|A,b|B) and Orientation([a]|C,[b]|D) "
            "is NOK since:\n"
            "* The body of Position(a|A,b|B) and Orientation([a]|C,[b]|D) have to be "
            "equal.\n"
            "* The reference body of Position(a|A,b|B) and Orientation([a]|C,[b]|D) have "
            "to be equal."
        ),
    ),
}
"""A violation of each rule at the coordinate level (and one coordinate-free): the call, the
verdict level and the whole message (subject, "is NOK since:", the reasons)."""


@pytest.mark.parametrize("rule", list(VIOLATIONS))
def test_each_violation_has_its_whole_message_and_level(rule: str) -> None:
    call, level, message = VIOLATIONS[rule]
    with pytest.raises(SemanticError) as exc:
        call()
    assert (exc.value.level, str(exc.value)) == (level, message)


def test_composition_and_representation_refusals_name_the_operation() -> None:
    pose = _ARGUMENTS["pose"]
    pose_c = _ARGUMENTS["pose_c"]
    with pytest.raises(TypeError) as exc:
        rules.compose_semantics(pose, pose_c)
    assert str(exc.value) == (
        "Composition of PoseSemantics and PoseCoordinatesSemantics: both arguments must be at "
        "the same level (both coordinate-free semantics or both coordinate semantics)"
    )
    check = rules.representation_semantics_check
    refusals = [
        (
            (1.0, "SE3"),
            "representation check expects semantics objects (e.g. PoseSemantics), got float",
        ),
        (
            (pose, "SE3"),
            "representation check needs coordinate semantics: PoseSemantics has no coordinate "
            "frame (use PoseCoordinatesSemantics)",
        ),
    ]
    for args, message in refusals:
        with pytest.raises(TypeError) as exc:
            check(*args)
        assert str(exc.value) == message
    with pytest.raises(ValueError) as value_error:
        check(pose_c, "SE4")
    assert str(value_error.value) == (
        "unknown coordinate representation 'SE4'; expected one of 'SO3', 'SE3', 'vector', "
        "'vector3', 'vector6'"
    )


def test_an_ambiguous_composition_has_no_hint() -> None:
    """Only a composition that chains in neither order says which label differs."""
    with pytest.raises(SemanticError) as exc:
        rules.compose_semantics(
            PoseSemantics("a", "a", "A", "b", "b", "B"), PoseSemantics("b", "b", "B", "a", "a", "A")
        )
    assert exc.value.hint is None
    assert "is ambiguous: both orders chain" in str(exc.value)


def test_labels_by_name_are_refused_with_what_is_missing_and_unexpected() -> None:
    cases = {
        (("point", "e"), ("body", "C")): "; missing ref_body",
        (("point", "e"), ("body", "C"), ("ref_body", "D"), ("frame", "r")): "; unexpected frame",
        (("point", "e"), ("frame", "r")): "; missing body, ref_body; unexpected frame",
    }
    for labels, tail in cases.items():
        with pytest.raises(TypeError) as exc:
            TwistSemantics.from_labels(dict(labels))
        assert str(exc.value) == "TwistSemantics takes the labels point, body, ref_body" + tail
    twist = TwistSemantics("e", "C", "D")
    with pytest.raises(TypeError) as exc:
        twist.replace(frame="r", colour="x")
    assert str(exc.value) == "TwistSemantics has no label frame, colour"
    with pytest.raises(AttributeError) as attribute_error:
        delattr(twist, "point")
    assert str(attribute_error.value) == "TwistSemantics is frozen: cannot delete 'point'"


def test_several_unexpected_labels_are_all_named() -> None:
    labels = {"point": "e", "body": "C", "ref_body": "D", "frame": "r", "colour": "x"}
    with pytest.raises(TypeError) as exc:
        TwistSemantics.from_labels(labels)
    assert str(exc.value) == (
        "TwistSemantics takes the labels point, body, ref_body; unexpected frame, colour"
    )


def test_matmul_of_semantics_is_left_to_python_outside_its_kinds() -> None:
    """``@`` is defined for Pose and Orientation semantics with semantics only; anything else
    is Python's own "unsupported operand" refusal."""
    twist = TwistSemantics("e", "C", "D")
    pose = PoseSemantics("a", "a", "A", "b", "b", "B")
    for x, y, names in (
        (twist, twist, "'TwistSemantics' and 'TwistSemantics'"),
        (pose, 1.0, "'PoseSemantics' and 'float'"),
    ):
        with pytest.raises(TypeError) as exc:
            x @ y  # noqa: B018
        assert str(exc.value) == f"unsupported operand type(s) for @: {names}"


# --------------------------------------------------------------------------- check modes


def test_default_mode_and_invalid_modes() -> None:
    assert get_checks() == "raise"
    for bad in ("RAISE", "warning", "", None, 1):
        with pytest.raises(ValueError, match="invalid check mode"):
            set_checks(bad)  # type: ignore[arg-type]
        with pytest.raises(ValueError, match="invalid check mode"):
            with checks(bad):  # type: ignore[arg-type]
                pass
    assert get_checks() == "raise"


def test_checks_context_nesting_restores() -> None:
    with checks("warn"):
        assert get_checks() == "warn"
        with checks("off"):
            assert get_checks() == "off"
        assert get_checks() == "warn"
    assert get_checks() == "raise"
    with pytest.raises(RuntimeError):
        with checks("off"):
            raise RuntimeError
    assert get_checks() == "raise"


def test_set_checks_is_context_local() -> None:
    import contextvars

    def body() -> str:
        set_checks("off")
        return get_checks()

    assert contextvars.copy_context().run(body) == "off"
    assert get_checks() == "raise"


def test_warn_mode_emits_warning_and_returns_fallback() -> None:
    pose1 = PoseSemantics("g", "g", "C", "h", "h", "D")
    pose2 = PoseSemantics("i", "i", "E", "h", "h", "D")
    with checks("warn"), pytest.warns(SemanticWarning) as record:
        result, order = compose(pose1, pose2)
    assert order == "xy"
    assert result == PoseSemantics("i", "i", "E", "h", "h", "D")  # y's point part w.r.t. x's ref
    assert len(record) == 1
    warning = record[0].message
    assert isinstance(warning, SemanticWarning)
    assert str(warning).startswith(
        "Composition of Pose((g,[g])|C,(h,[h])|D) and Pose((i,[i])|E,(h,[h])|D) is NOK since:\n"
    )
    assert warning.level == "Semantic" and len(warning.reasons) == 1
    assert record[0].filename == __file__  # stacklevel points at the caller


def test_warn_mode_runs_both_levels() -> None:
    x = TwistCoordinatesSemantics("e", "C", "D", "r1")
    y = TwistCoordinatesSemantics("f", "D", "E", "r2")
    with checks("warn"), pytest.warns(SemanticWarning) as record:
        result, order = compose(x, y)
    assert [w.message.level for w in record] == ["Semantic", "CoordSemantic"]  # type: ignore[union-attr]
    assert (result, order) == (TwistCoordinatesSemantics("e", "C", "E", "r1"), "yx")
    with checks("warn"), pytest.warns(SemanticWarning, match="point of Twist"):
        pose = TwistCoordinatesSemantics("e", "C", "D", "r").integrate(1.0)
    assert pose == PoseCoordinatesSemantics("e", "e", "C", "e", "e", "D", "e")


def test_off_mode_is_silent(debug_log: pytest.LogCaptureFixture) -> None:
    pose1 = PoseSemantics("g", "g", "C", "h", "h", "D")
    pose2 = PoseSemantics("i", "i", "E", "h", "h", "D")
    with checks("off"), warnings.catch_warnings():
        warnings.simplefilter("error")
        assert compose(pose1, pose2)[1] == "xy"
        assert compose(POSE_O2_O1, POSE_O2_E.inverse())[1] == "xy"
        a = PoseSemantics("a", "a", "A", "b", "b", "B")
        assert compose(a, a.inverse())[1] == "xy"  # ambiguous falls back to x @ y
        PoseCoordinatesSemantics("a", "a", "A", "b", "b", "B", "z").inverse()
    assert messages(debug_log) == []
    # type errors are programming errors, raised in every mode
    with checks("off"), pytest.raises(TypeError):
        compose(POSE_O1_B, C_POSE_O1_B)


def test_mode_is_thread_local() -> None:
    seen: list[str] = []
    errors: list[BaseException] = []

    def worker() -> None:
        seen.append(get_checks())
        try:
            compose(TwistSemantics("e", "C", "D"), TwistSemantics("f", "D", "E"))
        except SemanticError as exc:
            errors.append(exc)

    with checks("off"):
        thread = threading.Thread(target=worker)
        thread.start()
        thread.join()
        assert get_checks() == "off"
    assert seen == ["raise"]
    assert len(errors) == 1


def test_ok_lines_only_at_debug(caplog: pytest.LogCaptureFixture) -> None:
    caplog.set_level(logging.INFO, logger="geosem_jax")
    calls: list[int] = []

    def subject() -> str:
        calls.append(1)
        return "Thing"

    report(subject, (), "Semantic")
    assert calls == [] and messages(caplog) == []
    caplog.set_level(logging.DEBUG, logger="geosem_jax")
    report(subject, (), "CoordSemantic")
    assert calls == [1]
    assert messages(caplog) == [("CoordSemantic", "Thing is OK.")]
    assert caplog.records[-1].levelno == logging.DEBUG


def test_report_and_error_objects() -> None:
    with pytest.raises(SemanticError) as exc:
        report("Op of X and Y", ["first", "second"], "CoordSemantic")
    err = exc.value
    assert str(err) == "Op of X and Y is NOK since:\n* first\n* second"
    assert (err.operation, err.reasons, err.level) == (
        "Op of X and Y",
        ("first", "second"),
        "CoordSemantic",
    )
    clone = pickle.loads(pickle.dumps(err))
    assert (str(clone), clone.reasons, clone.level) == (str(err), err.reasons, err.level)
    assert format_message("S", ["r"]) == "S is NOK since:\n* r"
    assert issubclass(SemanticWarning, UserWarning)
    report("fine", (), "Semantic")  # passing verdicts never raise


# --------------------------------------------------------------------------- JAX pytrees


def test_semantics_are_leafless_pytrees() -> None:
    for sem, _ in STR_CASES:
        leaves, treedef = jax.tree_util.tree_flatten(sem)
        assert leaves == []
        assert jax.tree_util.tree_unflatten(treedef, []) is sem


def test_eval_shape_and_jit_pass_semantics_through() -> None:
    def step(sem: PoseCoordinatesSemantics, x: jax.Array) -> tuple[Semantics, jax.Array]:
        return sem.inverse(), 2.0 * x

    out_sem, out_x = jax.eval_shape(step, C_POSE_O2_E, jax.ShapeDtypeStruct((3,), jnp.float32))
    assert out_sem == PoseCoordinatesSemantics("e", "e", "E", "o2", "o2", "O2", "o2")
    assert out_x.shape == (3,)
    traces: list[int] = []

    @jax.jit
    def jitted(sem: Semantics, x: jax.Array) -> tuple[Semantics, jax.Array]:
        traces.append(1)
        return compose(sem, POSE_O1_B)[0], x + 1.0

    first = PoseSemantics("e", "e", "E", "o1", "o1", "O1")
    again = PoseSemantics("e", "e", "E", "o1", "o1", "O1")
    res_sem, res_x = jitted(first, jnp.zeros(2))
    assert res_sem == PoseSemantics("e", "e", "E", "b", "b", "B")
    assert float(res_x[0]) == 1.0
    jitted(again, jnp.zeros(2))
    assert len(traces) == 1  # equal semantics hit the jit cache
    jitted(PoseSemantics("f", "f", "F", "o1", "o1", "O1"), jnp.zeros(2))
    assert len(traces) == 2  # different semantics retrace


def test_semantic_error_raised_while_tracing() -> None:
    @jax.jit
    def bad(x: jax.Array) -> jax.Array:
        compose(TwistSemantics("e", "C", "D"), TwistSemantics("f", "D", "E"))
        return x

    with pytest.raises(SemanticError, match="The point of Twist"):
        bad(jnp.zeros(1))
    with pytest.raises(SemanticError):
        jax.eval_shape(
            lambda: TwistCoordinatesSemantics("e", "C", "D", "r").integrate(jnp.float32(0.1))
        )


# --------------------------------------------------------------------------- the kind table


@pytest.mark.parametrize("kind", list(KINDS))
def test_classes_follow_their_kind_entry(kind: str) -> None:
    spec = KINDS[kind]
    free, coord = semantics_class(kind), semantics_class(kind, True)
    assert free.fields == spec.fields and coord.fields == spec.fields + ("coordinate_frame",)
    labels = tuple(f"l{i}" for i in range(len(spec.fields)))
    sem = free(*labels)
    assert str(sem) == spec.notation.format(**dict(zip(spec.fields, labels, strict=True)))
    assert str(coord(*labels, "r")) == str(sem)[:-1] + ",[r])"
    assert free(**dict(zip(spec.fields, labels, strict=True))) == sem  # keywords work too
    for role, label in zip(spec.fields, labels, strict=True):
        assert getattr(sem, role) == label
    # An inverse swaps exactly the point part and the reference part (where one is defined).
    if spec.no_inverse is not None:
        with pytest.raises(TypeError, match=f"^inverse is not defined for {kind}Semantics: "):
            sem.inverse()
        return
    inverse = sem.inverse().as_dict()
    for a, b in zip(spec.point_part, spec.ref_part, strict=True):
        assert (inverse[a], inverse[b]) == (getattr(sem, b), getattr(sem, a))
    # The operation methods exist exactly where the table says.
    assert (
        hasattr(coord, "change_point")
        == hasattr(free, "change_point")
        == ("change_point" in spec.operations)
    )
    assert hasattr(coord, "integrate") == ("integrate" in spec.operations)
    assert not hasattr(free, "integrate") and not hasattr(free, "change_coordinate_frame")
    assert hasattr(coord, "change_coordinate_frame") == (
        "change_coordinate_frame" in spec.operations
    )
    assert (kind in rules.COMPOSABLE_KINDS) == ("compose" in spec.operations)


def test_the_tables_of_the_rules_come_from_the_kinds() -> None:
    assert rules.COMPOSABLE_KINDS == (
        "Position",
        "Orientation",
        "Pose",
        "LinearVelocity",
        "AngularVelocity",
        "Twist",
        "SpatialInertia",
    )
    assert rules.REPRESENTATIONS["vector6"] == (
        "Twist",
        "Wrench",
        "SpatialAcceleration",
        "Momentum",
    )
    assert rules.REPRESENTATIONS["SE3"] == ("Pose",)
    assert list(rules.POWER_PAIRS) == [
        ("Wrench", "Twist"),
        ("Force", "LinearVelocity"),
        ("Torque", "AngularVelocity"),
    ]
    with pytest.raises(TypeError, match="missing a required argument: 'ref_body'"):
        PoseSemantics("a", "a", "C", "b", "b")  # type: ignore[call-arg]
    with pytest.raises(TypeError, match="unexpected keyword argument 'frame'"):
        TwistSemantics("e", "C", "D", frame="r")  # type: ignore[call-arg]


def test_a_kind_with_an_unknown_operation_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match=r"^Spin: unknown operations \['spin', 'twirl'\]$"):
        Kind("Spin", ("body",), "{body}", ("body",), ("body",), "vector", 3, ("twirl", "spin"))


def test_a_second_class_for_a_kind_and_level_is_refused() -> None:
    with pytest.raises(
        TypeError, match=r"^PoseSemantics: \('Pose', False\) already has the class PoseSemantics$"
    ):
        register(PoseSemantics)
    assert class_of("Pose", False) is PoseSemantics


def test_an_unknown_kind_is_refused_with_the_kinds_listed() -> None:
    expected = ", ".join(KINDS)
    assert expected.startswith("Position, Orientation, Pose, ")
    with pytest.raises(
        ValueError, match=f"^unknown relation kind 'Spin'; expected one of {expected}$"
    ):
        class_of("Spin", True)


def _package_imports() -> dict[str, set[str]]:
    """Module -> the package modules it imports at module level (``geosem_jax._x``)."""
    package = Path(rules.__file__).parent
    graph: dict[str, set[str]] = {}
    for path in package.glob("*.py"):
        name = f"geosem_jax.{path.stem}"
        graph[name] = set()
        for node in ast.parse(path.read_text()).body:
            if (
                isinstance(node, ast.ImportFrom)
                and node.module
                and node.module.startswith("geosem_jax")
            ):
                targets = [node.module] if node.module != "geosem_jax" else []
                targets += [
                    f"geosem_jax.{a.name}" for a in node.names if node.module == "geosem_jax"
                ]
                graph[name].update(t for t in targets if t != "geosem_jax")
    return graph


def test_no_import_cycle_in_the_package() -> None:
    graph = _package_imports()
    assert "geosem_jax._semantics" not in graph["geosem_jax._rules"]
    assert "geosem_jax._rules" in graph["geosem_jax._semantics"]
    visiting: list[str] = []
    done: set[str] = set()

    def visit(module: str) -> None:
        assert module not in visiting, f"import cycle: {' -> '.join([*visiting, module])}"
        if module in done or module not in graph:
            return
        visiting.append(module)
        for target in sorted(graph[module]):
            visit(target)
        visiting.pop()
        done.add(module)

    for module in sorted(graph):
        if module != "geosem_jax.__init__":
            visit(module)


# --------------------------------------------------------------------------- shorthands


def test_between_and_at_build_the_long_forms() -> None:
    pose = PoseCoordinatesSemantics.between("obj", "cam", body="Object", ref_body="Camera")
    assert pose == PoseCoordinatesSemantics("obj", "obj", "Object", "cam", "cam", "Camera", "cam")
    assert PoseCoordinatesSemantics.between("a", "b") == PoseCoordinatesSemantics(
        "a", "a", "a", "b", "b", "b", "b"
    )
    assert OrientationCoordinatesSemantics.between("a", "b", body="A") == (
        OrientationCoordinatesSemantics("a", "A", "b", "b", "b")
    )
    assert PositionCoordinatesSemantics.between("e", "f", coordinate_frame="r") == (
        PositionCoordinatesSemantics("e", "e", "f", "f", "r")
    )
    assert TwistCoordinatesSemantics.at("e", "C", "D") == TwistCoordinatesSemantics(
        "e", "C", "D", "e"
    )
    assert WrenchCoordinatesSemantics.at("e", "C", "D", coordinate_frame="r") == (
        WrenchCoordinatesSemantics("e", "C", "D", "r")
    )
    assert not hasattr(AngularVelocityCoordinatesSemantics, "at")
    assert not hasattr(PoseCoordinatesSemantics, "at")
    with pytest.raises(ValueError, match="invalid ref_body label 'a,b'"):
        PoseCoordinatesSemantics.between("obj", "cam", ref_body="a,b")
    with pytest.raises(ValueError, match="invalid point label ''"):
        TwistCoordinatesSemantics.at("", "C", "D")


# --------------------------------------------------------------------------- hardening


def test_labels_are_nfc_normalised_and_invisible_characters_refused() -> None:
    composed, decomposed = "caf\u00e9", "cafe\u0301"
    assert composed != decomposed
    assert PositionSemantics(decomposed, "C", "f", "D") == PositionSemantics(
        composed, "C", "f", "D"
    )
    assert PositionSemantics(decomposed, "C", "f", "D").point == composed
    for bad, code in (
        ("a\u200bb", "U+200B"),
        ("a\u200db", "U+200D"),
        ("a\x00b", "U+0000"),
        ("a\nb", "U+000A"),
        ("a\u2028b", "U+2028"),
        ("a\ufeffb", "U+FEFF"),
    ):
        with pytest.raises(ValueError, match=rf"invalid body label .*{re.escape(code)}.*invisible"):
            PositionSemantics("e", bad, "f", "D")
        assert not is_valid_label(bad)


def test_composition_hint_names_the_first_differing_labels() -> None:
    camera = PoseSemantics("camera_link", "camera_link", "Camera", "base", "base", "Robot")
    optical = PoseSemantics("obj", "obj", "Object", "camera_optical", "camera_optical", "Camera")
    with pytest.raises(SemanticError) as exc:
        compose(camera, optical)
    lines = str(exc.value).splitlines()
    assert lines[-1] == (
        "  (hint: reference point 'base' of the first ≠ point 'obj' of the second; "
        "point 'camera_link' of the first ≠ reference point 'camera_optical' of the second)"
    )
    assert "\n".join(lines[:-1]) == format_message(exc.value.operation, exc.value.reasons)
    assert pickle.loads(pickle.dumps(exc.value)).hint == exc.value.hint
    with pytest.raises(SemanticError) as exc:
        camera @ optical
    assert (
        exc.value.hint
        == "point 'camera_link' of the first ≠ reference point 'camera_optical' of the second"
    )
    with checks("warn"), pytest.warns(SemanticWarning, match=r"\(hint: reference point 'base'"):
        compose(camera, optical)


def test_print_checks_is_context_local_and_leaves_the_logger_alone() -> None:
    import io

    level = logging.getLogger("geosem_jax").level
    barrier = threading.Barrier(2)
    outputs: dict[str, str] = {}

    def worker(name: str, printing: bool) -> None:
        stream = io.StringIO()
        if printing:
            with print_checks(stream):
                barrier.wait()
                compose(TwistSemantics("e", "C", "D"), TwistSemantics("e", "D", name))
                barrier.wait()
        else:
            barrier.wait()
            with print_checks(stream):
                pass  # an overlapping, empty block in the other thread
            compose(TwistSemantics("e", "C", "D"), TwistSemantics("e", "D", name))
            barrier.wait()
        outputs[name] = stream.getvalue()

    threads = [threading.Thread(target=worker, args=(n, n == "P")) for n in ("P", "Q")]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert outputs == {
        "P": "Semantic output: Composition of Twist(e|C,D) and Twist(e|D,P) is OK.\n",
        "Q": "",
    }
    assert logging.getLogger("geosem_jax").level == level
    assert not logging.getLogger("geosem_jax").isEnabledFor(logging.DEBUG) or level <= logging.DEBUG


def test_check_always_checks_whatever_the_mode() -> None:
    import geosem_jax as gs

    bad = (TwistSemantics("e", "C", "D"), TwistSemantics("f", "D", "E"))
    for mode in ("raise", "warn", "off"):
        with checks(mode), warnings.catch_warnings():
            warnings.simplefilter("error")
            verdict = gs.check(gs.compose, *bad)
            assert get_checks() == mode
        assert not verdict.ok and isinstance(verdict.error, SemanticError)
        assert verdict.error.reasons == (
            "The point of Twist(e|C,D) and Twist(f|D,E) have to be equal.",
        )
