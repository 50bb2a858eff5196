"""``solve_ik`` differentiated by JAX: the implicit derivative against finite differences.

Oracles: central finite differences of the solver's own output (the solves at the perturbed
targets run as one batch, tolerances far below the step), and pinocchio's Jacobian for the
row space of a redundant arm. Targets are moved by ``T(ξ) = exp(ξ) @ T₀`` and the solution is
differentiated w.r.t. ``ξ`` (6).
"""

import importlib.resources
from collections.abc import Callable, Iterator
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest

import geosem_jax as gs
import solvers

PANDA_URDF = (importlib.resources.files("geosem_jax") / "data" / "panda_dh7.urdf").read_text()
PANDA = gs.KinematicChain.from_urdf(PANDA_URDF, tip="panda_hand")
SPRAY = gs.examples_data.spray_robot_chain()
SPRAY_URDF = gs.examples_data.spray_robot_urdf_path().read_text()
TIGHT = solvers.IKOptions(
    restart_seeds=(), position_tolerance=1e-11, rotation_tolerance=1e-11, max_iterations=80
)
STEP = 1e-5
FD_TOLERANCE = 1e-4


@pytest.fixture(scope="module", autouse=True)
def _x64() -> Iterator[None]:
    with jax.enable_x64(True):
        yield


def _pin_pose_and_jacobian(xml: str, chain: gs.KinematicChain, q: np.ndarray) -> Any:
    """Pinocchio's ``T_base_tip`` and the tip's Jacobian (LOCAL_WORLD_ALIGNED, ``(v, ω)``)."""
    model = pin.buildModelFromXML(xml)
    data = model.createData()
    frame = model.getFrameId(chain.tip)
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    jacobian = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
    base = data.oMf[model.getFrameId(chain.base)]
    assert np.allclose(base.homogeneous, np.eye(4))
    return data.oMf[frame].homogeneous, jacobian


def _problem(chain: gs.KinematicChain, xml: str, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A joint vector well inside the limits and its tip pose (pinocchio)."""
    rng = np.random.default_rng(seed)
    middle, half = (chain.lower + chain.upper) / 2, (chain.upper - chain.lower) / 2
    q = middle + 0.6 * half * rng.uniform(-1, 1, chain.dof)
    return q, _pin_pose_and_jacobian(xml, chain, q)[0]


def _solver(chain: gs.KinematicChain, base: np.ndarray, options: Any = TIGHT) -> Callable:
    """``(ξ (*batch, 6), q0) -> q``: the IK solution for the targets ``exp(ξ) @ base``."""
    semantics = chain.pose_semantics(chain.tip)
    start = gs.SE3.from_matrix(jnp.asarray(base))

    def solve(xi: jax.Array, q0: Any) -> jax.Array:
        target = gs.Pose(semantics, gs.SE3.exp(xi) @ start)
        return solvers.solve_ik(chain, target, q0, options=options).q

    return solve


def _finite_differences(solve: Callable, q0: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(q(0), dq/dξ)`` by central differences, all solves in one batch."""
    steps = np.concatenate([np.zeros((1, 6)), STEP * np.eye(6), -STEP * np.eye(6)])
    q = np.asarray(solve(jnp.asarray(steps), q0))
    return q[0], (q[1:7] - q[7:]).T / (2 * STEP)


def _check(derivative: Any, expected: np.ndarray) -> None:
    np.testing.assert_allclose(np.asarray(derivative), expected, atol=FD_TOLERANCE, rtol=0)


@pytest.fixture(scope="module")
def spray() -> dict[str, Any]:
    q_true, base = _problem(SPRAY, SPRAY_URDF, 3)
    solve = _solver(SPRAY, base)
    cold = q_true + 0.15  # not a solution: LM iterates to it
    q_star, fd_cold = _finite_differences(solve, cold)
    np.testing.assert_allclose(q_star, q_true, atol=1e-8)
    _, fd_warm = _finite_differences(solve, q_star)
    return {"solve": solve, "cold": cold, "q": q_star, "fd_cold": fd_cold, "fd_warm": fd_warm}


def test_spray_jacfwd_equals_finite_differences_cold_and_warm(spray: dict[str, Any]) -> None:
    """6 joints, a pose target: the derivative is unique; from a start that is not a solution
    and from one that is (where the iterations stop at once), ``jacfwd`` equals FD."""
    jacfwd = jax.jacfwd(spray["solve"])
    zero = jnp.zeros(6)
    _check(jacfwd(zero, spray["cold"]), spray["fd_cold"])
    _check(jacfwd(zero, spray["q"]), spray["fd_warm"])
    np.testing.assert_allclose(spray["fd_cold"], spray["fd_warm"], atol=FD_TOLERANCE)


def test_spray_jacrev_and_grad_equal_finite_differences(spray: dict[str, Any]) -> None:
    """Reverse mode (the custom JVP rule is linear in the tangent, so JAX transposes it):
    ``jacrev`` and ``grad`` of one joint."""
    solve, cold = spray["solve"], spray["cold"]
    _check(jax.jacrev(solve)(jnp.zeros(6), cold), spray["fd_cold"])
    gradient = jax.grad(lambda xi: solve(xi, spray["q"])[2])(jnp.zeros(6))
    _check(gradient, spray["fd_warm"][2])


def test_achieved_pose_and_errors_follow_the_solution(spray: dict[str, Any]) -> None:
    """The solution's ``pose`` moves with the target (d pose/dξ by FD of FK), and the errors
    of a converged solution stay ~0 (their derivative is ~0)."""
    semantics = SPRAY.pose_semantics(SPRAY.tip)
    _, base = _problem(SPRAY, SPRAY_URDF, 3)
    start = gs.SE3.from_matrix(jnp.asarray(base))

    def translation(xi: jax.Array) -> jax.Array:
        target = gs.Pose(semantics, gs.SE3.exp(xi) @ start)
        solution = solvers.solve_ik(SPRAY, target, spray["q"], options=TIGHT)
        return jnp.concatenate(
            [solution.pose.coordinates.translation(), solution.position_error[None]]
        )

    jacobian = np.asarray(jax.jacfwd(translation)(jnp.zeros(6)))
    # exp(ξ) @ T₀ moves the target's origin t₀ by v + ω × t₀.
    t0 = base[:3, 3]
    expected = np.concatenate([np.eye(3), -np.array(pin.skew(t0))], axis=1)
    np.testing.assert_allclose(jacobian[:3], expected, atol=FD_TOLERANCE)
    np.testing.assert_allclose(jacobian[3], 0.0, atol=FD_TOLERANCE)


@pytest.fixture(scope="module")
def panda() -> dict[str, Any]:
    q_true, base = _problem(PANDA, PANDA_URDF, 5)
    solve = _solver(PANDA, base)
    q_star, _ = _finite_differences(solve, q_true)
    _, fd_warm = _finite_differences(solve, q_star)
    cold = q_true + 0.1 * np.sign(np.sin(np.arange(7.0) + 1))
    q_cold, fd_cold = _finite_differences(solve, cold)
    return {
        "solve": solve,
        "q": q_star,
        "fd_warm": fd_warm,
        "cold": cold,
        "q_cold": q_cold,
        "fd_cold": fd_cold,
    }


def test_panda_warm_started_jacfwd_and_grad_equal_finite_differences(
    panda: dict[str, Any],
) -> None:
    """7 joints, a pose target (redundant): from a start that solves the target, LM's steps
    to a perturbed target are minimum-norm, and so is the implicit derivative."""
    solve, q_star = panda["solve"], panda["q"]
    _check(jax.jacfwd(solve)(jnp.zeros(6), q_star), panda["fd_warm"])
    gradient = jax.grad(lambda xi: jnp.sum(solve(xi, q_star) ** 2))(jnp.zeros(6))
    _check(gradient, 2 * panda["fd_warm"].T @ q_star)


def test_panda_cold_start_derivative_is_the_minimum_norm_one(panda: dict[str, Any]) -> None:
    """From a start that is not a solution the redundant arm's solution also drifts along
    the self-motion manifold as the target moves (path dependent); the implicit derivative
    is its row-space part: ``J⁺J (dq/dξ)_FD`` with pinocchio's Jacobian ``J``, and ``J``
    times either moves the tip alike."""
    jacobian = np.asarray(jax.jacfwd(panda["solve"])(jnp.zeros(6), panda["cold"]))
    _, link_jacobian = _pin_pose_and_jacobian(PANDA_URDF, PANDA, panda["q_cold"])
    row_space = np.linalg.pinv(link_jacobian) @ link_jacobian
    _check(jacobian, row_space @ panda["fd_cold"])
    _check(link_jacobian @ jacobian, link_jacobian @ panda["fd_cold"])
    np.testing.assert_allclose(row_space @ jacobian, jacobian, atol=1e-9)


def test_locked_joint_panda_cold_start_equals_finite_differences(panda: dict[str, Any]) -> None:
    """The Panda with one joint locked is not redundant: from a cold start FD and ``jacfwd``
    agree, and the locked joint's derivative is 0."""
    locked = TIGHT.replace(locked_joints={"panda_joint3": float(panda["q"][2])})
    q_true, base = panda["q"], _pin_pose_and_jacobian(PANDA_URDF, PANDA, panda["q"])[0]
    solve = _solver(PANDA, base, locked)
    cold = q_true + 0.1
    _, fd = _finite_differences(solve, cold)
    jacobian = np.asarray(jax.jacfwd(solve)(jnp.zeros(6), cold))
    _check(jacobian, fd)
    np.testing.assert_array_equal(jacobian[2], 0.0)


def test_unconverged_solution_has_a_finite_gauss_newton_derivative() -> None:
    """An unreachable target: ``converged`` is False and the derivative is finite: that of
    the linearised least-squares solution at the returned joints (documented)."""
    semantics = SPRAY.pose_semantics(SPRAY.tip)
    far = gs.SE3.from_translation(jnp.array([5.0, 0.0, 0.0]))

    def solve(xi: jax.Array) -> Any:
        target = gs.Pose(semantics, gs.SE3.exp(xi) @ far)
        solution = solvers.solve_ik(SPRAY, target, options=TIGHT)
        return solution.q, solution.converged

    jacobian, converged = jax.jacfwd(solve, has_aux=True)(jnp.zeros(6))
    assert not bool(converged)
    assert jacobian.shape == (6, 6) and np.all(np.isfinite(np.asarray(jacobian)))
