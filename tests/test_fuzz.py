"""Property-based fuzzing of the public constructors with random, mostly bad, input.

The contract (issue 13): every outcome is a clean ``ValueError``, ``TypeError`` (which
includes ``SemanticError``) or ``IndexError`` — or a correct result: a group element whose
quaternion is a unit quaternion of finite numbers and that reproduces a matrix it accepted, a
relation with finite coordinates, a kinematic chain whose forward kinematics is finite. Never
another exception type, a NaN without an error, or a hang (each example has a deadline).

Inputs are drawn from small sets of shapes and dtypes, so that eager JAX compiles few
primitives and the module runs in well under a minute.
"""

from pathlib import Path
from typing import Any

import jax
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import geosem_jax as gs

CLEAN_ERRORS = (ValueError, TypeError, IndexError)
"""The exception types a user may meet (``SemanticError`` is a ``TypeError``)."""

FUZZ = settings(
    max_examples=40,
    deadline=10_000,  # ms per example: generous for a first eager compile on a busy machine
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    derandomize=True,  # reproducible in CI; the seed is the test's name
)

SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.5, 1e-300, 1e-30, 1e20, 3e38, 1e300, np.nan, np.inf, -np.inf]
DTYPES = ["float32", "float64", "int64", "bool", "complex64", "float16", "<U3", "object"]
SHAPES = [(), (0,), (3,), (4,), (6,), (7,), (2, 3), (3, 3), (4, 4), (2, 3, 3), (2, 4), (1, 7)]


@st.composite
def arrays(draw: st.DrawFn, natural: tuple[int, ...] | None = None) -> Any:
    """An array of a random small shape and dtype, values from ``SPECIAL`` and uniform noise;
    sometimes a Python list, scalar or ``None`` instead."""
    kind = draw(st.sampled_from(["array", "array", "array", "list", "scalar", "none", "string"]))
    if kind == "none":
        return None
    if kind == "string":
        return draw(st.text(max_size=5))
    if kind == "scalar":
        return draw(st.sampled_from(SPECIAL + [3, True, 1j]))
    shape = draw(st.sampled_from(SHAPES + [natural] * len(SHAPES) if natural else SHAPES))
    size = int(np.prod(shape))
    values = draw(
        st.lists(
            st.one_of(st.sampled_from(SPECIAL), st.floats(-4.0, 4.0)),
            min_size=size,
            max_size=size,
        )
    )
    base = np.asarray(values, dtype=np.float64).reshape(shape)
    if draw(st.booleans()):  # often start from something valid
        valid = {
            (3, 3): np.eye(3),
            (4, 4): np.eye(4),
            (4,): np.array([1.0, 0, 0, 0]),
            (7,): np.array([1.0, 0, 0, 0, 0.1, 0.2, 0.3]),
        }
        base = valid.get(shape, base) + 1e-3 * draw(st.floats(-1, 1)) * np.ones(shape)
    if kind == "list":
        return base.tolist()
    dtype = draw(st.sampled_from(DTYPES))
    with np.errstate(all="ignore"):
        if dtype == "<U3":
            return base.astype(str).astype("<U3")
        if dtype == "object":
            return base.astype(object)
        if dtype == "int64":
            return np.nan_to_num(base, posinf=7, neginf=-7).clip(-9, 9).astype(np.int64)
        return base.astype(dtype)


def _finite(x: Any) -> bool:
    return bool(np.all(np.isfinite(np.asarray(x, dtype=np.float64))))


def _check_element(x: Any, group: Any) -> None:
    """A returned element is a correct one: finite parameters, a unit quaternion."""
    assert isinstance(x, group)
    p = np.asarray(x.parameters(), dtype=np.float64)
    assert _finite(p), f"{group.__name__} with non-finite parameters and no error: {p}"
    norm = np.linalg.norm(p[..., :4], axis=-1)
    assert np.all(np.abs(norm - 1.0) < 1e-3), f"not a unit quaternion: norms {norm}"


def _check_accepted_dtype(value: Any) -> None:
    """Accepted input is real: float32/float64, or integers/booleans (cast); never complex or
    half precision, which the constructors must refuse."""
    dtype = np.asarray(value).dtype
    assert dtype.kind in "fiub" and dtype != np.float16, f"accepted an input of dtype {dtype}"


def _outcome(make: Any, *args: Any) -> Any:
    """``make(*args)`` or ``None`` when it raised a clean error (any other error propagates)."""
    try:
        return make(*args)
    except CLEAN_ERRORS:
        return None


CONSTRUCTORS_1 = {
    "SO3.from_matrix": (gs.SO3.from_matrix, (3, 3)),
    "SE3.from_matrix": (gs.SE3.from_matrix, (4, 4)),
    "SO3.from_quaternion_wxyz": (gs.SO3.from_quaternion_wxyz, (4,)),
    "SO3.from_quaternion_xyzw": (gs.SO3.from_quaternion_xyzw, (4,)),
    "SE3.from_quaternion_wxyz": (gs.SE3.from_quaternion_wxyz, (4,)),
    "SE3.from_parameters": (gs.SE3.from_parameters, (7,)),
    "SE3.from_translation": (gs.SE3.from_translation, (3,)),
    "SO3.exp": (gs.SO3.exp, (3,)),
    "SE3.exp": (gs.SE3.exp, (6,)),
}


@st.composite
def constructor_cases(draw: st.DrawFn) -> tuple[str, Any]:
    name = draw(st.sampled_from(sorted(CONSTRUCTORS_1)))
    return name, draw(arrays(CONSTRUCTORS_1[name][1]))


@settings(FUZZ, max_examples=200)
@given(case=constructor_cases())
def test_group_constructors_of_one_argument(case: tuple[str, Any]) -> None:
    name, value = case
    make = CONSTRUCTORS_1[name][0]
    group = gs.SO3 if name.startswith("SO3") else gs.SE3
    x = _outcome(make, value)
    if x is None:
        return
    _check_element(x, group)
    _check_accepted_dtype(value)
    if "quaternion" in name:
        q = np.asarray(value, np.float64)
        q = q if "wxyz" in name else np.roll(q, 1, axis=-1)
        q = q / np.linalg.norm(q, axis=-1, keepdims=True)
        got = np.asarray(x.as_quaternion_wxyz(), np.float64)
        assert np.allclose(got, q, atol=1e-3) or np.allclose(got, -q, atol=1e-3)
    if name.endswith("from_matrix"):
        np.testing.assert_allclose(
            np.asarray(x.as_matrix(), np.float64), np.asarray(value, np.float64), atol=1e-3
        )


@FUZZ
@given(
    name=st.sampled_from(["from_rpy", "from_euler_zyx", "from_axis_angle", "rotation_translation"]),
    a=arrays(()),
    b=arrays((3,)),
    c=arrays(()),
)
def test_group_constructors_of_several_arguments(name: str, a: Any, b: Any, c: Any) -> None:
    if name == "from_rpy":
        x, group = _outcome(gs.SO3.from_rpy, a, b, c), gs.SO3
    elif name == "from_euler_zyx":
        x, group = _outcome(gs.SE3.from_euler_zyx, a, b, c), gs.SE3
    elif name == "from_axis_angle":
        x, group = _outcome(gs.SO3.from_axis_angle, a, b), gs.SO3
    else:
        rotation = _outcome(gs.SO3.from_quaternion_wxyz, a)
        x, group = _outcome(gs.SE3.from_rotation_translation, rotation, b), gs.SE3
    if x is not None:
        _check_element(x, group)


@FUZZ
@given(value=arrays(), index=st.one_of(st.integers(-6, 6), st.none(), st.text(max_size=2)))
def test_group_methods_on_random_arguments(value: Any, index: Any) -> None:
    x = gs.SE3.sample_uniform(jax.random.key(0), (3,))
    for method in (x.apply, gs.SO3.hat, gs.SE3.vee, gs.SE3.right_jacobian, x.__getitem__):
        argument = index if method == x.__getitem__ else value
        out = _outcome(method, argument)
        if out is None:
            continue
        if isinstance(out, gs.SE3):
            _check_element(out, gs.SE3)


# ---------------------------------------------------------------------------------------------
# Semantics and relations
# ---------------------------------------------------------------------------------------------

LABEL = st.one_of(
    st.sampled_from(["a", "b", "B", "e", "world", "o1", "cam_link"]),
    st.text(max_size=6),
    st.sampled_from(["", " a", "a|b", "a,b", "(", "[x]", "é", "a\u200bb", "a\nb", None, 3]),
)

SEMANTICS = {
    "Position": (gs.PositionCoordinatesSemantics, 5, (3,)),
    "Orientation": (gs.OrientationCoordinatesSemantics, 5, None),
    "Pose": (gs.PoseCoordinatesSemantics, 7, None),
    "LinearVelocity": (gs.LinearVelocityCoordinatesSemantics, 4, (3,)),
    "AngularVelocity": (gs.AngularVelocityCoordinatesSemantics, 3, (3,)),
    "Twist": (gs.TwistCoordinatesSemantics, 4, (6,)),
    "Force": (gs.ForceCoordinatesSemantics, 4, (3,)),
    "Torque": (gs.TorqueCoordinatesSemantics, 3, (3,)),
    "Wrench": (gs.WrenchCoordinatesSemantics, 4, (6,)),
}


@FUZZ
@given(
    kind=st.sampled_from(sorted(SEMANTICS)),
    labels=st.lists(LABEL, min_size=0, max_size=8),
    coordinates=arrays(),
    use_group=st.booleans(),
)
def test_semantics_and_relation_constructors(
    kind: str, labels: list[Any], coordinates: Any, use_group: bool
) -> None:
    cls, arity, _ = SEMANTICS[kind]
    semantics = _outcome(cls, *labels)
    if semantics is None:
        return
    assert len(labels) == arity
    relation_cls = getattr(gs, kind)
    if use_group and kind in ("Pose", "Orientation"):
        group = gs.SE3 if kind == "Pose" else gs.SO3
        coordinates = _outcome(group.from_matrix, coordinates) or coordinates
    relation = _outcome(relation_cls, semantics, coordinates)
    if relation is None:
        return
    leaves = jax.tree_util.tree_leaves(relation)
    assert all(_finite(leaf) for leaf in leaves), f"{kind} accepted non-finite coordinates"


# ---------------------------------------------------------------------------------------------
# The URDF loader on mutated URDF text
# ---------------------------------------------------------------------------------------------


URDF = (Path(gs.__file__).parent / "data" / "spray_robot.urdf").read_text()
"""The shipped 6-DOF robot: the text the mutations start from."""

MUTATIONS = ["delete", "duplicate", "replace", "attribute", "number"]
NUMBERS = ["nan", "inf", "-inf", "1e400", "abc", "", "1 2", "0x10", "1e-400", "--1"]


@FUZZ
@given(
    mutations=st.lists(
        st.tuples(
            st.sampled_from(MUTATIONS),
            st.integers(0, len(URDF) - 1),
            st.integers(1, 40),
            st.sampled_from(NUMBERS + ["<", ">", '"', "</joint>", "<link name='x'/>"]),
        ),
        min_size=1,
        max_size=3,
    )
)
def test_urdf_loader_on_mutated_text(mutations: list[tuple[str, int, int, str]]) -> None:
    text = URDF
    for kind, at, length, token in mutations:
        at %= max(len(text), 1)
        if kind == "delete":
            text = text[:at] + text[at + length :]
        elif kind == "duplicate":
            text = text[:at] + text[at : at + length] + text[at:]
        elif kind == "replace":
            text = text[:at] + token + text[at + length :]
        else:  # replace the value of the next attribute (any, or a number)
            start = text.find('"', at)
            end = text.find('"', start + 1)
            if start >= 0 and end > start:
                text = text[: start + 1] + token + text[end:]
    chain = _outcome(gs.KinematicChain.from_urdf, text)
    if chain is None:
        return
    q = np.zeros(len(chain.joint_names))
    pose = chain.pose(q)
    assert _finite(pose.coordinates.parameters()), "a loaded chain gives non-finite FK"


def test_fuzz_catches_what_it_should() -> None:
    """The harness itself: an unclean error type would propagate out of ``_outcome``."""

    def boom(_: Any) -> Any:
        raise KeyError("not a clean error")

    with pytest.raises(KeyError):
        _outcome(boom, None)
