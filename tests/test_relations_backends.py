"""The relation operations on both coordinate backends, JAX arrays and CasADi SX expressions.

The IPOPT solver builds relations on CasADi SX (``solvers/_ik_casadi.py``: vectors are
``n x 1`` SX columns, SE3/SO3 hold SX components); every operation that exists on both is
run here on each backend with the same numbers (CasADi expressions are evaluated with a
``casadi.Function``) and compared with pinocchio, the oracle: ``pin.exp6``/``pin.exp3`` for
the coordinates, ``SE3.act``/``actInv`` for changes of frame and point.
"""

from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest

import geosem_jax as gs

casadi = pytest.importorskip("casadi")


@pytest.fixture(autouse=True)
def _x64():
    with jax.enable_x64(True):
        yield


class JaxSide:
    """Coordinates as JAX arrays."""

    def vector(self, values: Any) -> Any:
        return jnp.asarray(values, dtype=jnp.float64)

    def se3(self, xi: Any) -> gs.SE3:
        return gs.SE3.exp(jnp.asarray(xi, dtype=jnp.float64))

    def so3(self, omega: Any) -> gs.SO3:
        return gs.SO3.exp(jnp.asarray(omega, dtype=jnp.float64))

    def value(self, x: Any) -> np.ndarray:
        return np.asarray(x.as_matrix() if isinstance(x, (gs.SE3, gs.SO3)) else x)


class CasadiSide:
    """Coordinates as CasADi SX symbols, evaluated at the same numbers afterwards."""

    def __init__(self) -> None:
        self.symbols: list[Any] = []
        self.numbers: list[np.ndarray] = []

    def _symbol(self, values: Any) -> Any:
        values = np.asarray(values, dtype=np.float64)
        symbol = casadi.SX.sym(f"s{len(self.symbols)}", values.size)
        self.symbols.append(symbol)
        self.numbers.append(values)
        return symbol

    def vector(self, values: Any) -> Any:
        return self._symbol(values)

    def se3(self, xi: Any) -> gs.SE3:
        return gs.SE3.exp(self._symbol(xi))

    def so3(self, omega: Any) -> gs.SO3:
        return gs.SO3.exp(self._symbol(omega))

    def value(self, x: Any) -> np.ndarray:
        expression = x.as_matrix() if isinstance(x, (gs.SE3, gs.SO3)) else x
        function = casadi.Function("f", self.symbols, [expression])
        return np.array(function(*self.numbers))


@pytest.fixture(params=["jax", "casadi"])
def side(request: pytest.FixtureRequest) -> JaxSide | CasadiSide:
    return JaxSide() if request.param == "jax" else CasadiSide()


def _vec(x: np.ndarray) -> np.ndarray:
    return np.ravel(x)


XI_A = np.array([0.3, -0.2, 0.5, 0.4, -0.7, 0.2])
XI_B = np.array([-0.1, 0.6, 0.2, -0.3, 0.1, 0.9])
OMEGA = np.array([0.2, -0.5, 1.1])
TWIST = np.array([0.1, 0.2, 0.3, -0.4, 0.5, 0.6])
WRENCH = np.array([1.0, -2.0, 0.5, 0.3, 0.2, -0.1])
OFFSET = np.array([0.7, -0.1, 0.4])


def _T(xi: np.ndarray) -> np.ndarray:
    return pin.exp6(pin.Motion(xi[:3], xi[3:])).homogeneous


def test_compose_and_inverse_of_poses(side: Any) -> None:
    a_b = gs.Pose.of("a", "b", side.se3(XI_A), body="A", ref_body="B")
    b_c = gs.Pose.of("b", "c", side.se3(XI_B), body="B", ref_body="C")
    for result in (gs.compose(a_b, b_c), gs.compose(b_c, a_b), b_c @ a_b):
        assert str(result.semantics) == "Pose((a,[a])|A,(c,[c])|C,[c])"
        np.testing.assert_allclose(side.value(result.coordinates), _T(XI_B) @ _T(XI_A), atol=1e-12)
    inverse = a_b.inverse()
    assert str(inverse.semantics) == "Pose((b,[b])|B,(a,[a])|A,[a])"
    np.testing.assert_allclose(side.value(inverse.coordinates), np.linalg.inv(_T(XI_A)), atol=1e-12)
    with pytest.raises(gs.SemanticError, match="is NOK since"):
        a_b @ b_c
    position, orientation = a_b.position(), a_b.orientation()
    assert str(position.semantics) == "Position(a|A,b|B,[b])"
    np.testing.assert_allclose(_vec(side.value(position.coordinates)), _T(XI_A)[:3, 3], atol=1e-12)
    np.testing.assert_allclose(side.value(orientation.coordinates), _T(XI_A)[:3, :3], atol=1e-12)


def test_compose_and_inverse_of_orientations(side: Any) -> None:
    a_b = gs.Orientation.of("a", "b", side.so3(OMEGA), body="A", ref_body="B")
    b_c = gs.Orientation.of("b", "c", side.so3(-2 * OMEGA), body="B", ref_body="C")
    result = gs.compose(a_b, b_c)
    assert str(result.semantics) == "Orientation([a]|A,[c]|C,[c])"
    expected = pin.exp3(-2 * OMEGA) @ pin.exp3(OMEGA)
    np.testing.assert_allclose(side.value(result.coordinates), expected, atol=1e-12)
    np.testing.assert_allclose(side.value(a_b.inverse().coordinates), pin.exp3(OMEGA).T, atol=1e-12)


def test_compose_and_inverse_of_vectors(side: Any) -> None:
    t1 = gs.Twist.of("e", "C", "D", side.vector(TWIST), coordinate_frame="r")
    t2 = gs.Twist.of("e", "D", "E", side.vector(XI_A), coordinate_frame="r")
    total = gs.compose(t1, t2)
    assert str(total.semantics) == "Twist(e|C,E,[r])"
    np.testing.assert_allclose(_vec(side.value(total.coordinates)), TWIST + XI_A, atol=1e-12)
    inverse = t1.inverse()
    assert str(inverse.semantics) == "Twist(e|D,C,[r])"
    np.testing.assert_allclose(_vec(side.value(inverse.coordinates)), -TWIST, atol=1e-12)
    with pytest.raises(gs.SemanticError, match="Coordinate frame of Twist"):
        gs.compose(t1, gs.Twist.of("e", "D", "E", side.vector(XI_A), coordinate_frame="s"))


def test_change_coordinate_frame(side: Any) -> None:
    r_s = gs.Orientation.of("r", "s", side.so3(OMEGA), body="R", ref_body="S")
    twist = gs.Twist.of("e", "C", "D", side.vector(TWIST), coordinate_frame="r")
    moved = twist.change_coordinate_frame(r_s)
    assert str(moved.semantics) == "Twist(e|C,D,[s])"
    expected = pin.SE3(pin.exp3(OMEGA), np.zeros(3)).act(pin.Motion(TWIST[:3], TWIST[3:]))
    np.testing.assert_allclose(_vec(side.value(moved.coordinates)), expected.vector, atol=1e-12)
    force = gs.Force.of("e", "C", "D", side.vector(WRENCH[:3]), coordinate_frame="r")
    np.testing.assert_allclose(
        _vec(side.value(force.change_coordinate_frame(r_s).coordinates)),
        pin.exp3(OMEGA) @ WRENCH[:3],
        atol=1e-12,
    )


def test_change_point_of_twists_and_wrenches(side: Any) -> None:
    f_wrt_e = gs.Position(
        gs.PositionCoordinatesSemantics("f", "C", "e", "C", "r"), side.vector(OFFSET)
    )
    at_f = pin.SE3(np.eye(3), OFFSET)  # the frame at the new point, axes of r
    twist = gs.Twist.of("e", "C", "D", side.vector(TWIST), coordinate_frame="r")
    moved = twist.change_point(f_wrt_e)
    assert str(moved.semantics) == "Twist(f|C,D,[r])"
    expected = at_f.actInv(pin.Motion(TWIST[:3], TWIST[3:])).vector
    np.testing.assert_allclose(_vec(side.value(moved.coordinates)), expected, atol=1e-12)
    wrench = gs.Wrench.of("e", "C", "D", side.vector(WRENCH), coordinate_frame="r")
    moved_wrench = wrench.change_point(f_wrt_e)
    assert str(moved_wrench.semantics) == "Wrench(f|C,D,[r])"
    expected = at_f.actInv(pin.Force(WRENCH[:3], WRENCH[3:])).vector
    np.testing.assert_allclose(_vec(side.value(moved_wrench.coordinates)), expected, atol=1e-12)
    power = gs.power(moved_wrench, moved)
    oracle = pin.Motion(TWIST[:3], TWIST[3:]).dot(pin.Force(WRENCH[:3], WRENCH[3:]))
    np.testing.assert_allclose(_vec(side.value(power)), [oracle], atol=1e-12)


@pytest.mark.parametrize("symbolic", ["twist", "position"])
def test_change_point_refuses_operands_on_two_backends(symbolic: str) -> None:
    """A JAX operand with a CasADi one is refused, whichever of the two is symbolic: the
    backend is chosen from both operands (CasADi), and it takes CasADi vectors only."""
    jax_side, casadi_side = JaxSide(), CasadiSide()
    twist_side = casadi_side if symbolic == "twist" else jax_side
    offset_side = casadi_side if symbolic == "position" else jax_side
    f_wrt_e = gs.Position(
        gs.PositionCoordinatesSemantics("f", "C", "e", "C", "r"), offset_side.vector(OFFSET)
    )
    twist = gs.Twist.of("e", "C", "D", twist_side.vector(TWIST), coordinate_frame="r")
    size = 6 if symbolic == "position" else 3
    with pytest.raises(ValueError, match=f"^expected a CasADi {size}-vector, got shape"):
        twist.change_point(f_wrt_e)


def test_change_coordinate_frame_of_a_symbolic_vector_by_a_numeric_rotation() -> None:
    """A CasADi twist rotated by a JAX orientation is a CasADi expression of ``R @ v`` per
    block (the backend is chosen from both operands); the converse is refused."""
    casadi_side = CasadiSide()
    rotation = gs.SO3.exp(jnp.asarray(OMEGA))
    r_s = gs.Orientation(gs.OrientationCoordinatesSemantics("r", "D", "s", "D", "s"), rotation)
    twist = gs.Twist.of("e", "C", "D", casadi_side.vector(TWIST), coordinate_frame="r")
    moved = twist.change_coordinate_frame(r_s)
    r = pin.exp3(OMEGA)
    expected = np.concatenate([r @ TWIST[:3], r @ TWIST[3:]])
    np.testing.assert_allclose(_vec(casadi_side.value(moved.coordinates)), expected, atol=1e-12)
    symbolic_r_s = gs.Orientation(
        gs.OrientationCoordinatesSemantics("r", "D", "s", "D", "s"),
        CasadiSide().so3(OMEGA),
    )
    numeric = gs.Twist.of("e", "C", "D", jnp.asarray(TWIST), coordinate_frame="r")
    with pytest.raises(ValueError, match="^expected a CasADi 6-vector, got shape"):
        numeric.change_coordinate_frame(symbolic_r_s)


def test_change_point_needs_a_position() -> None:
    twist = gs.Twist.of("e", "C", "D", jnp.asarray(TWIST), coordinate_frame="r")
    with pytest.raises(TypeError, match="^change_point needs a Position, got Twist$"):
        twist.change_point(twist)


def test_integrate(side: Any) -> None:
    twist = gs.Twist.of("e", "C", "D", side.vector(TWIST))
    pose = twist.integrate(0.5)
    assert str(pose.semantics) == "Pose((e,[e])|C,(e,[e])|D,[e])"
    np.testing.assert_allclose(side.value(pose.coordinates), _T(0.5 * TWIST), atol=1e-12)
    with pytest.raises(gs.SemanticError, match="Coordinate frame of Twist"):
        gs.Twist.of("e", "C", "D", side.vector(TWIST), coordinate_frame="r").integrate(1.0)
