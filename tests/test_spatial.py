"""The spatial algebra of ``_spatial`` against pinocchio, and the acceleration kinds' rules."""

import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest

import geosem_jax as gs

pytestmark = pytest.mark.usefixtures("x64")

RNG = np.random.default_rng(7)
XI = RNG.normal(size=(5, 6))
OTHER = RNG.normal(size=(5, 6))
TRANSFORMS = [pin.SE3.Random() for _ in range(5)]


def _se3(transforms: list[pin.SE3]) -> gs.SE3:
    return gs.SE3.from_matrix(jnp.asarray(np.stack([t.homogeneous for t in transforms])))


def _motion(x: np.ndarray) -> pin.Motion:
    return pin.Motion(x[:3], x[3:])


def _force(x: np.ndarray) -> pin.Force:
    return pin.Force(x[:3], x[3:])


def test_cross_products_and_transforms_equal_pinocchio() -> None:
    t = _se3(TRANSFORMS)
    expected = {
        "ad": [_motion(a).cross(_motion(b)).vector for a, b in zip(XI, OTHER, strict=True)],
        "ad_star": [_motion(a).cross(_force(b)).vector for a, b in zip(XI, OTHER, strict=True)],
        "act_twist": [m.act(_motion(b)).vector for m, b in zip(TRANSFORMS, OTHER, strict=True)],
        "act_twist_inverse": [
            m.actInv(_motion(b)).vector for m, b in zip(TRANSFORMS, OTHER, strict=True)
        ],
        "act_wrench": [m.act(_force(b)).vector for m, b in zip(TRANSFORMS, OTHER, strict=True)],
        "act_wrench_inverse": [
            m.actInv(_force(b)).vector for m, b in zip(TRANSFORMS, OTHER, strict=True)
        ],
    }
    got = {
        "ad": gs.spatial.ad(XI, OTHER),
        "ad_star": gs.spatial.ad_star(XI, OTHER),
        "act_twist": gs.spatial.act_twist(t, OTHER),
        "act_twist_inverse": gs.spatial.act_twist_inverse(t, OTHER),
        "act_wrench": gs.spatial.act_wrench(t, OTHER),
        "act_wrench_inverse": gs.spatial.act_wrench_inverse(t, OTHER),
    }
    for name, want in expected.items():
        np.testing.assert_allclose(np.asarray(got[name]), np.stack(want), atol=1e-12, err_msg=name)
    np.testing.assert_allclose(
        np.asarray(gs.spatial.ad_matrix(XI)),
        np.stack([_motion(a).action for a in XI]),
        atol=1e-12,
    )
    np.testing.assert_allclose(
        np.asarray(gs.spatial.adjoint_matrix(t)),
        np.stack([m.action for m in TRANSFORMS]),
        atol=1e-12,
    )


def test_the_spatial_algebra_builds_casadi_expressions() -> None:
    import casadi

    x = casadi.SX.sym("x", 6)
    y = casadi.SX.sym("y", 6)
    expression = gs.spatial.ad_star(x, y)
    f = casadi.Function("f", [x, y], [expression])
    np.testing.assert_allclose(
        np.asarray(f(XI[0], OTHER[0])).ravel(),
        _motion(XI[0]).cross(_force(OTHER[0])).vector,
        atol=1e-12,
    )
    t = gs.SE3.from_matrix(casadi.DM(TRANSFORMS[0].homogeneous))
    got = casadi.Function("g", [y], [gs.spatial.act_twist(t, y)])(OTHER[0])
    np.testing.assert_allclose(
        np.asarray(got).ravel(), TRANSFORMS[0].act(_motion(OTHER[0])).vector, atol=1e-12
    )


def test_the_classical_acceleration_is_pinocchios_and_checks_the_labels() -> None:
    a_sem = gs.SpatialAccelerationCoordinatesSemantics("e", "C", "D", "r")
    t_sem = gs.TwistCoordinatesSemantics("e", "C", "D", "r")
    acceleration = gs.SpatialAcceleration(a_sem, XI)
    twist = gs.Twist(t_sem, OTHER)
    classical = gs.spatial.classical(acceleration, twist)
    assert str(classical.semantics) == "LinearAcceleration(e|C,D,[r])"
    want = XI[:, :3] + np.cross(OTHER[:, 3:], OTHER[:, :3])
    np.testing.assert_allclose(np.asarray(classical.coordinates), want, atol=1e-12)
    with pytest.raises(gs.SemanticError, match=r"The point of SpatialAcceleration\(e\|C,D\) and "):
        gs.spatial.classical(
            acceleration, gs.Twist(gs.TwistCoordinatesSemantics("f", "C", "D", "r"), OTHER)
        )
    wrong_frame = gs.Twist(gs.TwistCoordinatesSemantics("e", "C", "D", "s"), OTHER)
    with pytest.raises(
        gs.SemanticError,
        match=r"Coordinate frame of SpatialAcceleration\(e\|C,D,\[r\]\) != coordinate frame of "
        r"Twist\(e\|C,D,\[s\]\)",
    ):
        jax.jit(gs.spatial.classical)(acceleration, wrong_frame)
    with pytest.raises(TypeError, match="needs a gs.SpatialAcceleration and a gs.Twist"):
        gs.spatial.classical(twist, acceleration)
    assert gs.spatial.classical(a_sem.semantics, t_sem.semantics) == gs.LinearAccelerationSemantics(
        "e", "C", "D"
    )


def test_an_acceleration_changes_point_and_frame_as_a_twist() -> None:
    sem = gs.SpatialAccelerationCoordinatesSemantics("e", "C", "D", "r")
    acceleration = gs.SpatialAcceleration(sem, XI[0])
    p = gs.Position(gs.PositionCoordinatesSemantics("f", "C", "e", "C", "r"), OTHER[0, :3])
    moved = acceleration.change_point(p)
    assert str(moved.semantics) == "SpatialAcceleration(f|C,D,[r])"
    np.testing.assert_allclose(
        np.asarray(moved.coordinates),
        pin.SE3(np.eye(3), -OTHER[0, :3]).act(_motion(XI[0])).vector,
        atol=1e-12,
    )
    rotation = TRANSFORMS[0].rotation
    o = gs.Orientation(
        gs.OrientationCoordinatesSemantics("r", "R", "s", "S", "s"),
        gs.SO3.from_matrix(jnp.asarray(rotation)),
    )
    expressed = acceleration.change_coordinate_frame(o)
    assert str(expressed.semantics) == "SpatialAcceleration(e|C,D,[s])"
    np.testing.assert_allclose(
        np.asarray(expressed.coordinates),
        np.concatenate([rotation @ XI[0, :3], rotation @ XI[0, 3:]]),
        atol=1e-12,
    )
    with pytest.raises(gs.SemanticError, match="The body D of "):
        acceleration.change_point(
            gs.Position(gs.PositionCoordinatesSemantics("f", "D", "e", "D", "r"), OTHER[0, :3])
        )
    linear = gs.LinearAcceleration(
        gs.LinearAccelerationCoordinatesSemantics("e", "C", "D", "r"), XI[0, :3]
    )
    with pytest.raises(TypeError, match="change_point is not defined for LinearAcceleration"):
        linear.change_point(p)  # a classical acceleration changes frame, never point
    with pytest.raises(TypeError, match="inverse is not defined for LinearAcceleration"):
        linear.inverse()
    with pytest.raises(TypeError, match="compose"):
        gs.compose(acceleration, acceleration)
    angular = gs.AngularAcceleration(
        gs.AngularAccelerationCoordinatesSemantics("C", "D", "r"), XI[0, 3:]
    )
    assert str(angular.inverse().semantics) == "AngularAcceleration(D,C,[r])"
    np.testing.assert_allclose(np.asarray(angular.inverse().coordinates), -XI[0, 3:])
