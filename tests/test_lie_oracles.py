"""SO3 and SE3 against independent implementations, on seeded random data, in float64.

Oracles: pinocchio (``exp3``/``log3``/``Jexp3``/``Jlog3``, ``exp6``/``log6``/``Jexp6``/``Jlog6``,
``SE3.action``, products and actions of its ``SE3``), scipy's ``Rotation`` (quaternions in
``xyzw`` order, matrices, rotation vectors, intrinsic ``'ZYX'`` Euler angles) and
``scipy.linalg.expm`` of the Lie-algebra matrices.

Conventions mapped: a pinocchio ``Motion`` vector is ``(linear, angular)``, the same order as
our twists ``(v, omega)``. Pinocchio's ``Jexp3``/``Jexp6`` are the Jacobians of ``exp`` in the
local (body) frame, ``exp(xi + d) ≈ exp(xi) @ exp(J d)``: our *right* Jacobians; ``Jlog3``/
``Jlog6`` at ``X`` are their inverses at ``log X`` (checked here, they match to rounding).
scipy's intrinsic ``'ZYX'`` angles ``(z, y, x)`` give ``Rz(z) @ Ry(y) @ Rx(x)``: our
``from_euler_zyx(z, y, x) == from_rpy(x, y, z)``.
"""

import math
from typing import Any

import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg
from _tolerances import tolerance
from scipy.spatial.transform import Rotation

import geosem_jax as gs

pytestmark = pytest.mark.usefixtures("x64")

TOL = tolerance(np.float64)
BATCH = (3, 1, 2)
"""The group suite's largest batch shape (``lie_cases.FLAT_BATCH``): primitives compiled already."""
ANGLES = {
    "uniform": (0.0, np.pi),
    "small": (1e-9, 1e-2),
    "near_pi": (np.pi - 1e-2, np.pi - 1e-6),
    "moderate": (0.1, np.pi - 1e-2),
}
"""Angle ranges; "small" and "near_pi" are sampled log-uniformly in their distance to the end.
Near pi the distance stays above 1e-6 so that the logarithm has one answer."""
REGIMES = ("uniform", "small", "near_pi")


@pytest.fixture(params=REGIMES)
def regime(request: pytest.FixtureRequest) -> str:
    return request.param


def rotation_vectors(rng: np.random.Generator, regime: str) -> np.ndarray:
    """Rotation vectors of shape ``(*BATCH, 3)``."""
    n = math.prod(BATCH)
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    lo, hi = ANGLES[regime]
    if regime in ("uniform", "moderate"):
        angle = rng.uniform(lo, hi, n)
    elif regime == "small":
        angle = 10.0 ** rng.uniform(np.log10(lo), np.log10(hi), n)
    else:
        angle = np.pi - 10.0 ** rng.uniform(np.log10(np.pi - hi), np.log10(np.pi - lo), n)
    return (axis * angle[:, None]).reshape(*BATCH, 3)


def twists(rng: np.random.Generator, regime: str) -> np.ndarray:
    """Twists ``(v, omega)`` of shape ``(*BATCH, 6)``, ``v`` uniform in ``[-1, 1]³``."""
    v = rng.uniform(-1.0, 1.0, (*BATCH, 3))
    return np.concatenate([v, rotation_vectors(rng, regime)], axis=-1)


def flat(a: Any, trailing: int) -> np.ndarray:
    """The batch of ``a`` flattened: shape ``(-1, *last trailing axes)``."""
    a = np.asarray(a, np.float64)
    return a.reshape(-1, *a.shape[a.ndim - trailing :])


def assert_close(actual: Any, expected: Any, what: str) -> None:
    np.testing.assert_allclose(
        np.asarray(actual, np.float64), expected, rtol=TOL.oracle, atol=TOL.oracle, err_msg=what
    )


def assert_same_quaternion(actual: Any, expected: np.ndarray, what: str) -> None:
    """Quaternions equal up to their sign (``q`` and ``-q`` are one rotation)."""
    actual = flat(actual, 1)
    expected = expected.reshape(actual.shape)
    sign = np.where(np.sum(actual * expected, axis=-1, keepdims=True) < 0, -1.0, 1.0)
    assert_close(actual, sign * expected, what)


# ---------------------------------------------------------------------------------------------
# pinocchio
# ---------------------------------------------------------------------------------------------


def test_so3_exp_log_match_pinocchio(regime: str, rng: np.random.Generator) -> None:
    omega = rotation_vectors(rng, regime)
    x = gs.SO3.exp(jnp.asarray(omega))
    expected = np.stack([pin.exp3(w) for w in flat(omega, 1)])
    assert_close(flat(x.as_matrix(), 2), expected, "SO3.exp vs pin.exp3")
    # log of the oracle's matrices.
    ours = flat(gs.SO3.from_matrix(jnp.asarray(expected.reshape(*BATCH, 3, 3))).log(), 1)
    assert_close(ours, np.stack([pin.log3(m) for m in expected]), "SO3.log vs pin.log3")


def test_se3_exp_log_match_pinocchio(regime: str, rng: np.random.Generator) -> None:
    xi = twists(rng, regime)
    x = gs.SE3.exp(jnp.asarray(xi))
    expected = np.stack([pin.exp6(pin.Motion(t)).homogeneous for t in flat(xi, 1)])
    assert_close(flat(x.as_matrix(), 2), expected, "SE3.exp vs pin.exp6")
    ours = flat(gs.SE3.from_matrix(jnp.asarray(expected.reshape(*BATCH, 4, 4))).log(), 1)
    oracle = np.stack([pin.log6(pin.SE3(m)).vector for m in expected])
    assert_close(ours, oracle, "SE3.log vs pin.log6")


@pytest.mark.parametrize("regime", ["moderate", "near_pi"])
def test_right_jacobians_match_pinocchio(regime: str, rng: np.random.Generator) -> None:
    """``pin.Jexp*`` are our right Jacobians; ``pin.Jlog*(X)`` their inverses at ``log X``.

    Not at small angles: there pinocchio's ``Jexp6`` loses digits to cancellation (1.1e-9 at
    an angle of 4e-3, where ours matches jacfwd to 1e-16 and central differences to 4e-13);
    ``test_group_autodiff.py`` checks small angles against jacfwd and finite differences."""
    xi = twists(rng, regime)
    omega = xi[..., 3:]
    j3 = flat(gs.SO3.right_jacobian(jnp.asarray(omega)), 2)
    assert_close(j3, np.stack([pin.Jexp3(w) for w in flat(omega, 1)]), "pin.Jexp3")
    j3_inv = flat(gs.SO3.right_jacobian_inverse(jnp.asarray(omega)), 2)
    jlog3 = np.stack([pin.Jlog3(pin.exp3(w)) for w in flat(omega, 1)])
    assert_close(j3_inv, jlog3, "pin.Jlog3")
    j6 = flat(gs.SE3.right_jacobian(jnp.asarray(xi)), 2)
    assert_close(j6, np.stack([pin.Jexp6(pin.Motion(t)) for t in flat(xi, 1)]), "pin.Jexp6")
    j6_inv = flat(gs.SE3.right_jacobian_inverse(jnp.asarray(xi)), 2)
    jlog6 = np.stack([pin.Jlog6(pin.exp6(pin.Motion(t))) for t in flat(xi, 1)])
    assert_close(j6_inv, jlog6, "pin.Jlog6")


def test_se3_group_operations_match_pinocchio(rng: np.random.Generator) -> None:
    """Products, inverses, actions on points and adjoints (``pin.SE3.action``)."""
    a = gs.SE3.exp(jnp.asarray(twists(rng, "uniform")))
    b = gs.SE3.exp(jnp.asarray(twists(rng, "uniform")))
    points = rng.uniform(-1.0, 1.0, (*BATCH, 3))
    pa = [pin.SE3(m) for m in flat(a.as_matrix(), 2)]
    pb = [pin.SE3(m) for m in flat(b.as_matrix(), 2)]
    products = np.stack([(x * y).homogeneous for x, y in zip(pa, pb, strict=True)])
    assert_close(flat((a @ b).as_matrix(), 2), products, "pin SE3 product")
    inverses = np.stack([x.inverse().homogeneous for x in pa])
    assert_close(flat(a.inverse().as_matrix(), 2), inverses, "pin SE3 inverse")
    moved = np.stack([x.act(p) for x, p in zip(pa, flat(points, 1), strict=True)])
    assert_close(flat(a @ jnp.asarray(points), 1), moved, "pin SE3 act")
    assert_close(flat(a.adjoint(), 2), np.stack([x.action for x in pa]), "pin SE3.action")


# ---------------------------------------------------------------------------------------------
# scipy
# ---------------------------------------------------------------------------------------------


def elementary(axis: int, angle: float) -> np.ndarray:
    """The rotation by ``angle`` about coordinate axis ``axis`` (0: x, 1: y, 2: z)."""
    i, j = [k for k in range(3) if k != axis]
    m = np.eye(3)
    m[i, i] = m[j, j] = np.cos(angle)
    m[i, j], m[j, i] = -np.sin(angle), np.sin(angle)
    if axis == 1:  # Ry has +sin above the diagonal: the cyclic order z, x.
        m[i, j], m[j, i] = m[j, i], m[i, j]
    return m


def test_quaternions_and_matrices_match_scipy(regime: str, rng: np.random.Generator) -> None:
    omega = rotation_vectors(rng, regime)
    oracle = Rotation.from_rotvec(flat(omega, 1))
    xyzw = oracle.as_quat()  # scipy's order is scalar-last: x, y, z, w.
    x = gs.SO3.from_quaternion_xyzw(jnp.asarray(xyzw.reshape(*BATCH, 4)))
    assert_close(flat(x.as_matrix(), 2), oracle.as_matrix(), "from_quaternion_xyzw vs scipy")
    assert_same_quaternion(x.as_quaternion_xyzw(), xyzw, "as_quaternion_xyzw vs scipy")
    assert_same_quaternion(x.as_quaternion_wxyz(), np.roll(xyzw, 1, axis=-1), "wxyz vs scipy")
    from_matrix = gs.SO3.from_matrix(jnp.asarray(oracle.as_matrix().reshape(*BATCH, 3, 3)))
    assert_same_quaternion(from_matrix.as_quaternion_xyzw(), xyzw, "from_matrix vs scipy")
    # Rotation vectors: exp and log.
    assert_close(
        flat(gs.SO3.exp(jnp.asarray(omega)).as_matrix(), 2),
        oracle.as_matrix(),
        "exp vs from_rotvec",
    )
    assert_close(flat(from_matrix.log(), 1), oracle.as_rotvec(), "log vs as_rotvec")


def test_composition_inverse_apply_match_scipy(rng: np.random.Generator) -> None:
    a_vec, b_vec = rotation_vectors(rng, "uniform"), rotation_vectors(rng, "uniform")
    a, b = gs.SO3.exp(jnp.asarray(a_vec)), gs.SO3.exp(jnp.asarray(b_vec))
    ra, rb = Rotation.from_rotvec(flat(a_vec, 1)), Rotation.from_rotvec(flat(b_vec, 1))
    points = rng.uniform(-1.0, 1.0, (*BATCH, 3))
    assert_close(flat((a @ b).as_matrix(), 2), (ra * rb).as_matrix(), "compose vs scipy *")
    assert_close(flat(a.inverse().as_matrix(), 2), ra.inv().as_matrix(), "inverse vs scipy inv")
    assert_close(flat(a @ jnp.asarray(points), 1), ra.apply(flat(points, 1)), "apply vs scipy")


def test_euler_zyx_and_rpy_match_scipy(rng: np.random.Generator) -> None:
    """scipy intrinsic 'ZYX' (z, y, x) == Rz(z) Ry(y) Rx(x) == EulerZYX(z, y, x) == RPY(x, y, z)."""
    n = math.prod(BATCH)
    z, x_angle = rng.uniform(-3.0, 3.0, (2, n))
    y = rng.uniform(-1.4, 1.4, n)  # Away from gimbal lock (|y| = pi/2), where angles are unique.
    oracle = Rotation.from_euler("ZYX", np.stack([z, y, x_angle], axis=-1))
    # The oracle's own convention, on explicit matrices.
    explicit = np.stack(
        [
            elementary(2, a) @ elementary(1, b) @ elementary(0, c)
            for a, b, c in zip(z, y, x_angle, strict=True)
        ]
    )
    assert_close(oracle.as_matrix(), explicit, "scipy 'ZYX' is Rz Ry Rx")
    zb, yb, xb = (jnp.asarray(a.reshape(BATCH)) for a in (z, y, x_angle))
    assert_close(
        flat(gs.SO3.from_euler_zyx(zb, yb, xb).as_matrix(), 2), oracle.as_matrix(), "from_euler_zyx"
    )
    rpy = gs.SO3.from_rpy(xb, yb, zb)
    assert_close(flat(rpy.as_matrix(), 2), oracle.as_matrix(), "from_rpy")
    got = rpy.as_rpy()
    angles = oracle.as_euler("ZYX")  # (z, y, x) = (yaw, pitch, roll)
    assert_close(np.asarray(got.yaw).ravel(), angles[:, 0], "yaw vs as_euler('ZYX')[0]")
    assert_close(np.asarray(got.pitch).ravel(), angles[:, 1], "pitch vs as_euler('ZYX')[1]")
    assert_close(np.asarray(got.roll).ravel(), angles[:, 2], "roll vs as_euler('ZYX')[2]")


# ---------------------------------------------------------------------------------------------
# The matrix exponential
# ---------------------------------------------------------------------------------------------


def numpy_hat(omega: np.ndarray) -> np.ndarray:
    x, y, z = omega
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def test_exp_matches_matrix_exponential(regime: str, rng: np.random.Generator) -> None:
    """``exp(xi) == expm([[hat(omega), v], [0, 0]])`` (scipy's Padé approximant)."""
    xi = twists(rng, regime)
    algebra = np.zeros((math.prod(BATCH), 4, 4))
    for row, t in zip(algebra, flat(xi, 1), strict=True):
        row[:3, :3] = numpy_hat(t[3:])
        row[:3, 3] = t[:3]
    assert_close(flat(gs.SE3.hat(jnp.asarray(xi)), 2), algebra, "SE3.hat")
    expected = np.stack([scipy.linalg.expm(a) for a in algebra])
    assert_close(flat(gs.SE3.exp(jnp.asarray(xi)).as_matrix(), 2), expected, "SE3.exp vs expm")
    so3 = flat(gs.SO3.exp(jnp.asarray(xi[..., 3:])).as_matrix(), 2)
    assert_close(so3, expected[:, :3, :3], "SO3.exp vs expm")


def test_non_unit_quaternions_are_normalised_as_scipy_does(rng: np.random.Generator) -> None:
    """``from_quaternion_wxyz(normalize=True)`` of ``s q`` (``s`` far from 1) is scipy's
    ``Rotation.from_quat``, which divides by the norm: the quaternion is ``q / |q|``."""
    xyzw = Rotation.random(math.prod(BATCH), random_state=rng.integers(2**31)).as_quat()
    scale = rng.uniform(0.2, 5.0, (len(xyzw), 1))
    scaled = np.roll(xyzw * scale, 1, axis=-1).reshape(*BATCH, 4)
    x = gs.SO3.from_quaternion_wxyz(jnp.asarray(scaled), normalize=True)
    oracle = Rotation.from_quat(xyzw * scale)
    assert_same_quaternion(x.as_quaternion_xyzw(), oracle.as_quat(), "normalize=True vs scipy")
    assert_close(flat(x.as_matrix(), 2), oracle.as_matrix(), "normalised matrix vs scipy")


@pytest.mark.parametrize("branch", ["w", "x", "y", "z", "balanced"])
def test_matrix_to_quaternion_kernel_in_each_pivot_branch(
    branch: str, rng: np.random.Generator
) -> None:
    """The kernel behind ``from_matrix`` (before its final normalisation) returns the unit
    quaternion of the matrix with ``w >= 0`` in each of its four pivot branches: rotations by
    small angles (``w`` largest), by angles near pi about axes near ±x, ±y and ±z (the
    pivot's candidate then has ``w < 0`` for half of them), and near-balanced quaternions
    (all ``|q_i|`` near 1/2: the smallest pivots, ``4 q_i² ≈ 1``)."""
    from geosem_jax._backend import JAX
    from geosem_jax._quaternion import quat_from_matrix_rows

    n = 16
    if branch == "w":
        oracle = Rotation.from_rotvec(rng.normal(size=(n, 3)) * 0.3)
    elif branch == "balanced":
        signs = rng.choice([-1.0, 1.0], size=(n, 4))
        oracle = Rotation.from_quat(0.5 * signs + 0.02 * rng.normal(size=(n, 4)))
    else:
        axis = np.eye(3)["xyz".index(branch)] + 0.1 * rng.normal(size=(n, 3))
        axis *= rng.choice([-1.0, 1.0], size=(n, 1)) / np.linalg.norm(axis, axis=-1, keepdims=True)
        oracle = Rotation.from_rotvec(axis * rng.uniform(2.6, 3.1, (n, 1)))
    matrices = oracle.as_matrix()
    rows = tuple(tuple(jnp.asarray(matrices[:, i, j]) for j in range(3)) for i in range(3))
    wxyz = np.stack([np.asarray(c, np.float64) for c in quat_from_matrix_rows(JAX, rows)], -1)
    expected = np.roll(oracle.as_quat(), 1, axis=-1)
    expected *= np.where(expected[:, :1] < 0, -1.0, 1.0)  # w >= 0, as the kernel promises
    np.testing.assert_allclose(wxyz, expected, rtol=1e-6, atol=1e-6, err_msg=branch)


def test_so3_jacobians_of_casadi_symbols_match_pinocchio() -> None:
    """The four SO3 Jacobians built on CasADi symbols (the IPOPT backend) evaluate to
    pinocchio's: ``J_r = Jexp3(w)``, ``J_l = Jexp3(-w)``, their inverses ``Jlog3(exp3(±w))``;
    at a small angle (the series) and moderate ones."""
    casadi = pytest.importorskip("casadi")
    symbol = casadi.SX.sym("w", 3)
    kinds = {
        "right_jacobian": lambda w: pin.Jexp3(w),
        "left_jacobian": lambda w: pin.Jexp3(-w),
        "right_jacobian_inverse": lambda w: pin.Jlog3(pin.exp3(w)),
        "left_jacobian_inverse": lambda w: pin.Jlog3(pin.exp3(-w)),
    }
    omegas = [np.array([1e-3, -2e-3, 5e-4]), np.array([0.3, -0.2, 0.9]), np.array([-1.5, 2.0, 0.7])]
    for kind, oracle in kinds.items():
        function = casadi.Function(kind, [symbol], [getattr(gs.SO3, kind)(symbol)])
        for w in omegas:
            assert_close(np.array(function(w)), oracle(w), f"casadi SO3.{kind} at {w}")


def test_se3_jacobians_of_casadi_symbols_match_pinocchio() -> None:
    """The four SE3 Jacobians on CasADi symbols evaluate to pinocchio's ``Jexp6(±xi)`` and
    ``Jlog6(exp6(±xi))`` (``pin.Motion`` is ``(v, omega)`` as ours)."""
    casadi = pytest.importorskip("casadi")
    symbol = casadi.SX.sym("xi", 6)
    kinds = {
        "right_jacobian": lambda xi: pin.Jexp6(pin.Motion(xi)),
        "left_jacobian": lambda xi: pin.Jexp6(pin.Motion(-xi)),
        "right_jacobian_inverse": lambda xi: pin.Jlog6(pin.exp6(pin.Motion(xi))),
        "left_jacobian_inverse": lambda xi: pin.Jlog6(pin.exp6(pin.Motion(-xi))),
    }
    twists_ = [
        np.array([0.4, -0.3, 0.8, 0.3, -0.2, 0.9]),
        np.array([-1.0, 0.5, 0.2, -1.5, 2.0, 0.7]),
    ]
    for kind, oracle in kinds.items():
        function = casadi.Function(kind, [symbol], [getattr(gs.SE3, kind)(symbol)])
        for xi in twists_:
            assert_close(np.array(function(xi)), oracle(xi), f"casadi SE3.{kind} at {xi}")


@pytest.mark.parametrize(
    "wxyz", [[0.0, 1.0, 0.0, 0.0], [0.0, 0.6, 0.0, -0.8], [0.0, 0.0, 0.0, -1.0]], ids=str
)
def test_log_of_a_half_turn_keeps_the_stored_quaternion(wxyz: list[float]) -> None:
    """At ``w = 0`` (a turn by exactly pi) ``q`` is already in the ``w >= 0`` form that log's
    angle in ``[0, pi]`` maps back to: ``exp(log q)`` is ``q`` itself, not ``-q``; the rotation
    vector is pi times ``xyz``, the sign written."""
    x = gs.SO3.from_quaternion_wxyz(jnp.asarray(wxyz))
    omega = x.log()
    assert_close(omega, np.pi * np.asarray(wxyz[1:]), "log at w = 0")
    assert_close(gs.SO3.exp(omega).parameters(), np.asarray(wxyz), "exp(log q) at w = 0")


def test_log_of_negative_w_quaternions_matches_scipy(rng: np.random.Generator) -> None:
    """A stored quaternion with ``w < 0`` (from a constructor or a composition) is the rotation
    of ``-q``: its log has the angle in ``[0, pi]``, as scipy's ``as_rotvec``."""
    q = rng.normal(size=(*BATCH, 4))
    q[..., 0] = -np.abs(q[..., 0]) - 0.1
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    omega = gs.SO3.from_quaternion_wxyz(jnp.asarray(q)).log()
    expected = Rotation.from_quat(np.roll(flat(q, 1), -1, axis=-1)).as_rotvec()
    assert_close(flat(omega, 1), expected, "SO3.log at w < 0 vs scipy")
