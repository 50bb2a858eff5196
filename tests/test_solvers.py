"""Inverse kinematics: ``solvers.solve_ik`` (batched LM in JAX) and ``solvers.solve_ik_casadi``.

Every solution is verified by an *independent* forward kinematics: pinocchio's
``framesForwardKinematics`` on the same URDF (``T_base_tip = oMf[base]^-1 oMf[tip]``), never by
the solver's own report. Accuracy tests run in float64 (x64 on for the whole module).

Compiling one LM kernel takes seconds, so the tests share a handful of them: each kernel is
keyed by (chain, options, batch shape, dtypes), and the calls below reuse exactly those keys:

- spray robot, one target ``()``, default options: the paper's pose, limits, an unreachable
  target, the per-target reference of the batched solve;
- spray robot, ``(N_BATCH,)`` targets, default options (batched == per target) and
  ``(N_BATCH,)`` with ``SEEDS`` seeds (success rate, one compile, best seed kept);
- the prismatic/fixed chain of ``urdf_cases``, ``(N_BATCH,)`` and ``()``; its continuous-joint
  chain, ``(N_BATCH,)`` with 4 seeds;
- a small chain with narrow limits (and its wide-limit twin), ``()``, also under a user's jit.
"""

import math
from collections.abc import Callable, Iterator
from typing import Any

import casadi
import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest
from urdf_cases import CASES, SPRAY_ROBOT_PAPER_POSE_SOLUTIONS, pinocchio_configuration

import geosem_jax as gs
import solvers
from solvers import _ik_casadi, _ik_jax
from solvers._ik_casadi import ik_nlp_expressions
from solvers._problem import default_start

POSITION_TOLERANCE = 1e-6
"""Metres: the solvers' default ``position_tolerance`` and the bar of the paper-pose test."""
ROTATION_TOLERANCE = 1e-6
"""Radians: the solvers' default ``rotation_tolerance`` and the bar of the paper-pose test."""
REPORT_TOLERANCE = 1e-9
"""Reported errors against pinocchio's (float64), and CasADi expressions against JAX."""
N_BATCH = 16
SEEDS = 8
MIN_SUCCESS = 0.95

SPRAY_URDF = str(gs.examples_data.spray_robot_urdf_path())
SPRAY = gs.examples_data.spray_robot_chain()
SPRAY_TIP = ("base_link", "ee_link")
PRISMATIC = CASES["prismatic_fixed_chain"]
PRISMATIC_CHAIN = gs.KinematicChain.from_urdf(PRISMATIC.xml, PRISMATIC.base, PRISMATIC.tip)


@pytest.fixture(scope="module", autouse=True)
def _x64() -> Iterator[None]:
    with jax.enable_x64(True):
        yield


def _narrow_urdf(j1: tuple[float, float], j2: tuple[float, float]) -> str:
    """Two revolute joints and a prismatic one; ``j1``, ``j2`` are the revolute limits."""
    limit = 'effort="1" velocity="1"'
    return f"""<robot name="narrow_arm">
      <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tool"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
        <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
        <limit lower="{j1[0]}" upper="{j1[1]}" {limit}/></joint>
      <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
        <origin xyz="0 0 0.3" rpy="0.1 0 0"/><axis xyz="0 1 0"/>
        <limit lower="{j2[0]}" upper="{j2[1]}" {limit}/></joint>
      <joint name="p3" type="prismatic"><parent link="l2"/><child link="l3"/>
        <origin xyz="0.25 0 0"/><axis xyz="1 0 0"/>
        <limit lower="0" upper="0.1" {limit}/></joint>
      <joint name="tool_fixed" type="fixed"><parent link="l3"/><child link="tool"/>
        <origin xyz="0.05 0.02 0" rpy="0 0 0.5"/></joint>
    </robot>"""


NARROW_URDF = _narrow_urdf((-0.3, 0.3), (0.2, 0.6))
WIDE_URDF = _narrow_urdf((-3.0, 3.0), (-3.0, 3.0))
NARROW = gs.KinematicChain.from_urdf(NARROW_URDF)
WIDE = gs.KinematicChain.from_urdf(WIDE_URDF)
OUTSIDE_NARROW = np.array([0.7, -0.4, 0.05])
"""Joint values outside the narrow limits (j1 and j2); the target is their FK."""


# ---------------------------------------------------------------------------------------------
# Independent forward kinematics and checks
# ---------------------------------------------------------------------------------------------


class PinocchioFK:
    """``T_base_tip`` of a URDF by pinocchio (float64), for joint vectors in chain order."""

    def __init__(self, xml: str, chain: gs.KinematicChain, base: str, tip: str) -> None:
        self.model = pin.buildModelFromXML(xml)
        self.data = self.model.createData()
        self.joint_names = chain.joint_names
        self.base_id = self.model.getFrameId(base)
        self.tip_id = self.model.getFrameId(tip)

    def __call__(self, q: Any) -> np.ndarray:
        q = np.asarray(q, np.float64)
        out = np.empty((*q.shape[:-1], 4, 4))
        for index in np.ndindex(q.shape[:-1]):
            values = dict(zip(self.joint_names, q[index], strict=True))
            pin.framesForwardKinematics(
                self.model, self.data, pinocchio_configuration(self.model, values)
            )
            base = self.data.oMf[self.base_id]
            out[index] = (base.actInv(self.data.oMf[self.tip_id])).homogeneous
        return out


def _fk_of(chain: gs.KinematicChain) -> PinocchioFK:
    if chain is SPRAY:
        return PinocchioFK(open(SPRAY_URDF).read(), chain, *SPRAY_TIP)
    if chain is NARROW or chain is WIDE:
        return PinocchioFK(NARROW_URDF if chain is NARROW else WIDE_URDF, chain, "base", "tool")
    return PinocchioFK(PRISMATIC.xml, chain, chain.base, chain.tip)


def _errors(actual: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position error (m) and rotation angle of ``R_t^T R`` (rad) of ``(..., 4, 4)`` matrices."""
    position = np.linalg.norm(actual[..., :3, 3] - target[..., :3, 3], axis=-1)
    relative = np.swapaxes(target[..., :3, :3], -1, -2) @ actual[..., :3, :3]
    rotation = np.empty(position.shape)
    for index in np.ndindex(position.shape):
        rotation[index] = np.linalg.norm(pin.log3(relative[index]))
    return position, rotation


def _log_cost(actual: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``|log(T_t^-1 T)|^2`` by pinocchio's ``log6`` (the solvers' cost)."""
    cost = np.empty(actual.shape[:-2])
    for index in np.ndindex(cost.shape):
        error = pin.log6(np.linalg.inv(target[index]) @ actual[index]).vector
        cost[index] = float(error @ error)
    return cost


def _matrix(pose: gs.Pose) -> np.ndarray:
    return np.asarray(pose.coordinates.as_matrix(), np.float64)


def _target(chain: gs.KinematicChain, matrices: Any) -> gs.Pose:
    return gs.Pose(chain.pose_semantics(), gs.SE3.from_matrix(jnp.asarray(matrices, jnp.float64)))


def _random_joints(chain: gs.KinematicChain, rng: np.random.Generator, n: int) -> np.ndarray:
    lower = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
    upper = np.where(np.isfinite(chain.upper), chain.upper, np.pi)
    return rng.uniform(lower, upper, size=(n, chain.dof))


def assert_within_limits(chain: gs.KinematicChain, q: Any) -> None:
    q = np.asarray(q)
    assert q.shape[-1] == chain.dof and np.all(np.isfinite(q))
    assert np.all(q >= chain.lower) and np.all(q <= chain.upper), (q, chain.lower, chain.upper)


def assert_honest(
    chain: gs.KinematicChain,
    solution: solvers.IKSolution,
    target: np.ndarray,
    position_tolerance: float = POSITION_TOLERANCE,
    rotation_tolerance: float = ROTATION_TOLERANCE,
) -> tuple[np.ndarray, np.ndarray]:
    """The reported pose and errors are pinocchio's, ``converged`` is their verdict, q in limits.

    Returns pinocchio's position and rotation errors.
    """
    assert solution.pose.semantics == chain.pose_semantics()
    assert_within_limits(chain, solution.q)
    achieved = _fk_of(chain)(solution.q)
    np.testing.assert_allclose(_matrix(solution.pose), achieved, atol=REPORT_TOLERANCE, rtol=0)
    position, rotation = _errors(achieved, target)
    np.testing.assert_allclose(solution.position_error, position, atol=REPORT_TOLERANCE, rtol=0)
    np.testing.assert_allclose(solution.rotation_error, rotation, atol=REPORT_TOLERANCE, rtol=0)
    within = (position <= position_tolerance) & (rotation <= rotation_tolerance)
    # Where an error sits at the tolerance itself, the two computations may round either way.
    clear = (np.abs(position - position_tolerance) > REPORT_TOLERANCE) & (
        np.abs(rotation - rotation_tolerance) > REPORT_TOLERANCE
    )
    np.testing.assert_array_equal(np.asarray(solution.converged)[clear], within[clear])
    assert np.shape(solution.converged) == np.shape(target)[:-2]
    assert np.shape(solution.iterations) == np.shape(target)[:-2]
    return position, rotation


@pytest.fixture(scope="module")
def spray_target() -> gs.Pose:
    target = gs.examples_data.pose_e_b(np.float64)
    assert target.semantics == SPRAY.pose_semantics()
    return target


@pytest.fixture(scope="module")
def spray_random() -> tuple[np.ndarray, np.ndarray]:
    """``(q_true, T)``: ``N_BATCH`` seeded random joint vectors and their pinocchio FK."""
    q = _random_joints(SPRAY, np.random.default_rng(20240611), N_BATCH)
    return q, _fk_of(SPRAY)(q)


@pytest.fixture(scope="module")
def spray_batched(spray_random: tuple[np.ndarray, np.ndarray]) -> solvers.IKSolution:
    return solvers.solve_ik(SPRAY, _target(SPRAY, spray_random[1]))


@pytest.fixture(scope="module")
def spray_seeded(spray_random: tuple[np.ndarray, np.ndarray]) -> solvers.IKSolution:
    return solvers.solve_ik(SPRAY, _target(SPRAY, spray_random[1]), num_seeds=SEEDS)


class CompileCounter:
    """Counts XLA backend compilations (``jax.monitoring``) while active."""

    def __init__(self) -> None:
        self.count = 0

    def __call__(self, event: str, duration: float, **kwargs: Any) -> None:
        if event == "/jax/core/compile/backend_compile_duration":
            self.count += 1

    def __enter__(self) -> "CompileCounter":
        jax.monitoring.register_event_duration_secs_listener(self)
        return self

    def __exit__(self, *exc: Any) -> None:
        jax.monitoring.unregister_event_duration_listener(self)


def test_compile_counter_sees_compiles() -> None:
    """The counter behind the "no compilation" assertions does count compilations."""
    with CompileCounter() as compiles:
        jax.block_until_ready(jax.jit(lambda x: x * 3.0 + 1.0)(np.ones(3)))
    assert compiles.count == 1


# ---------------------------------------------------------------------------------------------
# The paper's spray pose, both solvers
# ---------------------------------------------------------------------------------------------


def _reaches_paper_pose(solution: solvers.IKSolution, target: gs.Pose) -> None:
    assert solution.pose.semantics == SPRAY.pose_semantics() == target.semantics
    assert solution.pose.coordinates.dtype == jnp.float64
    assert np.shape(solution.q) == (SPRAY.dof,)
    position, rotation = assert_honest(SPRAY, solution, _matrix(target))
    assert bool(solution.converged)
    assert position < POSITION_TOLERANCE and rotation < ROTATION_TOLERANCE
    assert int(solution.iterations) >= 1
    # One of the robot's 8 analytic solutions (modulo 2 pi).
    wrapped = np.asarray(solution.q) - 2 * np.pi * np.round(np.asarray(solution.q) / (2 * np.pi))
    distance = np.min(np.max(np.abs(wrapped - np.array(SPRAY_ROBOT_PAPER_POSE_SOLUTIONS)), 1))
    assert distance < 1e-5


def test_solve_ik_reaches_the_paper_pose(spray_target: gs.Pose) -> None:
    _reaches_paper_pose(solvers.solve_ik(SPRAY, spray_target), spray_target)


def test_solve_ik_casadi_reaches_the_paper_pose(spray_target: gs.Pose) -> None:
    _reaches_paper_pose(solvers.solve_ik_casadi(SPRAY, spray_target), spray_target)


# ---------------------------------------------------------------------------------------------
# Batched random reachable targets
# ---------------------------------------------------------------------------------------------


def test_batched_equals_per_target(
    spray_random: tuple[np.ndarray, np.ndarray], spray_batched: solvers.IKSolution
) -> None:
    _, matrices = spray_random
    assert np.shape(spray_batched.q) == (N_BATCH, SPRAY.dof)
    assert_honest(SPRAY, spray_batched, matrices)
    for i in range(N_BATCH):
        single = solvers.solve_ik(SPRAY, _target(SPRAY, matrices[i]))
        np.testing.assert_allclose(single.q, spray_batched.q[i], atol=1e-8, rtol=0)
        assert bool(single.converged) == bool(spray_batched.converged[i])
        assert int(single.iterations) == int(spray_batched.iterations[i])


def test_seeds_reach_random_targets(
    spray_random: tuple[np.ndarray, np.ndarray],
    spray_batched: solvers.IKSolution,
    spray_seeded: solvers.IKSolution,
) -> None:
    _, matrices = spray_random
    position, rotation = assert_honest(SPRAY, spray_seeded, matrices)
    assert np.mean(spray_seeded.converged) >= MIN_SUCCESS
    # Seed 0 is q0, whose run is the single-seed one (until another seed of the target is
    # done): the best seed is never worse, by the solver's cost |log(T_t^-1 FK(q))|^2.
    single, seeded = np.asarray(spray_batched.converged), np.asarray(spray_seeded.converged)
    assert np.all(seeded | ~single)
    assert np.mean(seeded) >= np.mean(single)
    cost_single = _log_cost(_fk_of(SPRAY)(spray_batched.q), matrices)
    cost_seeded = _log_cost(_fk_of(SPRAY)(spray_seeded.q), matrices)
    assert np.all(cost_seeded[~single] <= cost_single[~single] * (1 + 1e-9) + 1e-20)


def test_one_compile_for_new_targets_of_the_same_shape(
    spray_seeded: solvers.IKSolution,
) -> None:
    kernels = _ik_jax._kernel.cache_info().currsize
    q = _random_joints(SPRAY, np.random.default_rng(7), N_BATCH)
    matrices = _fk_of(SPRAY)(q)
    target = _target(SPRAY, matrices)
    with CompileCounter() as compiles:
        solution = solvers.solve_ik(SPRAY, target, num_seeds=SEEDS)
        jax.block_until_ready(solution.q)
    assert compiles.count == 0
    assert _ik_jax._kernel.cache_info().currsize == kernels
    assert np.mean(solution.converged) >= MIN_SUCCESS
    assert_honest(SPRAY, solution, matrices)


def test_batched_prismatic_chain() -> None:
    chain = PRISMATIC_CHAIN
    assert "prismatic" in chain.joint_types
    q_true = _random_joints(chain, np.random.default_rng(11), N_BATCH)
    matrices = _fk_of(chain)(q_true)
    batched = solvers.solve_ik(chain, _target(chain, matrices))
    assert_honest(chain, batched, matrices)
    assert np.mean(batched.converged) >= MIN_SUCCESS
    for i in range(0, N_BATCH, 4):
        single = solvers.solve_ik(chain, _target(chain, matrices[i]))
        np.testing.assert_allclose(single.q, batched.q[i], atol=1e-8, rtol=0)
        assert bool(single.converged) == bool(batched.converged[i])
    # The same targets through IPOPT (one NLP, solved target after target).
    casadi_solution = solvers.solve_ik_casadi(chain, _target(chain, matrices[:4]))
    assert_honest(chain, casadi_solution, matrices[:4])
    assert np.all(casadi_solution.converged)


def test_batched_continuous_chain() -> None:
    """Unbounded (continuous) joints: wrapped, never clipped; a few seeds reach every target."""
    case = CASES["continuous_chain"]
    chain = gs.KinematicChain.from_urdf(case.xml, case.base, case.tip)
    assert chain.joint_types.count("continuous") == 2
    q_true = _random_joints(chain, np.random.default_rng(13), N_BATCH)
    fk = PinocchioFK(case.xml, chain, chain.base, chain.tip)
    matrices = fk(q_true)
    solution = solvers.solve_ik(chain, _target(chain, matrices), num_seeds=4)
    assert_within_limits(chain, solution.q)
    assert np.mean(solution.converged) >= MIN_SUCCESS
    position, rotation = _errors(fk(solution.q), matrices)
    np.testing.assert_array_equal(
        solution.converged, (position <= POSITION_TOLERANCE) & (rotation <= ROTATION_TOLERANCE)
    )
    continuous = np.array([t == "continuous" for t in chain.joint_types])
    assert np.all(np.abs(np.asarray(solution.q)[:, continuous]) <= np.pi + 1e-9)


# ---------------------------------------------------------------------------------------------
# Joint limits
# ---------------------------------------------------------------------------------------------


def test_results_within_the_spray_robot_limits(
    spray_batched: solvers.IKSolution, spray_seeded: solvers.IKSolution
) -> None:
    for solution in (spray_batched, spray_seeded):
        assert_within_limits(SPRAY, solution.q)
    # Starts outside the limits are brought inside first.
    start = np.full(SPRAY.dof, 3.0 * np.pi, np.float32)  # the default q0's dtype: no recompile
    solution = solvers.solve_ik(SPRAY, gs.examples_data.pose_e_b(np.float64), q0=start)
    assert_within_limits(SPRAY, solution.q)


@pytest.mark.parametrize(
    "solve",
    [
        pytest.param(solvers.solve_ik, id="jax"),
        pytest.param(solvers.solve_ik_casadi, id="casadi"),
    ],
)
def test_narrow_limits_are_respected(solve: Callable[..., solvers.IKSolution]) -> None:
    matrix = _fk_of(WIDE)(OUTSIDE_NARROW)
    # The unconstrained (wide-limit) solution is the one outside the narrow limits ...
    free = solve(WIDE, _target(WIDE, matrix))
    assert bool(free.converged)
    np.testing.assert_allclose(free.q, OUTSIDE_NARROW, atol=1e-6)
    assert np.any(np.asarray(free.q) < NARROW.lower) or np.any(np.asarray(free.q) > NARROW.upper)
    # ... so with the narrow limits the solvers stay inside them and say they did not converge.
    constrained = solve(NARROW, _target(NARROW, matrix))
    assert_within_limits(NARROW, constrained.q)
    position, _ = assert_honest(NARROW, constrained, matrix)
    assert not bool(constrained.converged) and position > 1e-3
    # A target reached with every joint at a limit is found, and the limits are kept.
    at_limits = np.array([NARROW.upper[0], NARROW.lower[1], NARROW.upper[2]])
    matrix = _fk_of(NARROW)(at_limits)
    solution = solve(NARROW, _target(NARROW, matrix))
    assert_honest(NARROW, solution, matrix)
    assert bool(solution.converged)
    np.testing.assert_allclose(solution.q, at_limits, atol=1e-6)


# ---------------------------------------------------------------------------------------------
# Unreachable targets
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "solve", [solvers.solve_ik, solvers.solve_ik_casadi], ids=["jax", "casadi"]
)
def test_unreachable_target_is_not_converged(solve: Callable[..., solvers.IKSolution]) -> None:
    matrix = _matrix(gs.examples_data.pose_e_b(np.float64)).copy()
    matrix[:3, 3] += np.array([3.0, 4.0, 0.0])  # 5 m further out: the arm reaches ~1 m
    solution = solve(SPRAY, _target(SPRAY, matrix))
    position, _ = assert_honest(SPRAY, solution, matrix)
    assert not bool(solution.converged)
    assert 3.5 < position < 6.0
    assert np.isfinite(np.asarray(solution.q)).all()


# ---------------------------------------------------------------------------------------------
# Semantic refusal before any numeric work
# ---------------------------------------------------------------------------------------------


WRONG_TARGETS = (
    "wrong body",
    "wrong reference",
    "inverted",
    "wrong coordinate frame",
    "abstract wrong body",
    "SE3",
    "matrix",
    "Twist",
)


def _wrong_targets() -> dict[str, Any]:
    good = gs.examples_data.pose_e_b(np.float64)
    coordinates = good.coordinates
    with gs.checks("off"):  # a Pose whose coordinate frame is not its reference frame
        wrong_frame = gs.Pose(
            gs.PoseCoordinatesSemantics("e", "e", "E", "b", "b", "B", "w"), coordinates
        )
    return {
        "wrong body": gs.Pose(
            gs.PoseCoordinatesSemantics("e", "e", "X", "b", "b", "B", "b"), coordinates
        ),
        "wrong reference": gs.Pose(
            gs.PoseCoordinatesSemantics("e", "e", "E", "w", "w", "W", "w"), coordinates
        ),
        "inverted": good.inverse(),
        "wrong coordinate frame": wrong_frame,
        "abstract wrong body": gs.Pose(
            gs.PoseCoordinatesSemantics("e", "e", "X", "b", "b", "B", "b"), gs.SE3.abstract(())
        ),
        "SE3": coordinates,
        "matrix": np.eye(4),
        "Twist": gs.Twist(gs.TwistCoordinatesSemantics("e", "E", "B", "b"), np.zeros(6)),
    }


@pytest.fixture
def no_numeric_work(monkeypatch: pytest.MonkeyPatch) -> Iterator[dict[str, int]]:
    """Counts the solvers' kernel and NLP builds during the test."""
    calls = {"kernel": 0, "nlp": 0, "nlpsol": 0}

    def counting(name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            calls[name] += 1
            return fn(*args, **kwargs)

        return wrapper

    monkeypatch.setattr(_ik_jax, "_kernel", counting("kernel", _ik_jax._kernel))
    monkeypatch.setattr(_ik_casadi, "_build_solve", counting("nlp", _ik_casadi._build_solve))
    monkeypatch.setattr(casadi, "nlpsol", counting("nlpsol", casadi.nlpsol))
    yield calls


@pytest.mark.parametrize(
    "solve", [solvers.solve_ik, solvers.solve_ik_casadi], ids=["jax", "casadi"]
)
@pytest.mark.parametrize("name", WRONG_TARGETS)
def test_wrong_target_is_refused_before_numeric_work(
    solve: Callable[..., Any], name: str, no_numeric_work: dict[str, int]
) -> None:
    target = _wrong_targets()[name]
    assert tuple(_wrong_targets()) == WRONG_TARGETS
    semantic = isinstance(target, gs.Pose)
    with CompileCounter() as compiles:
        with pytest.raises(gs.SemanticError if semantic else TypeError) as error:
            solve(SPRAY, target)
    assert compiles.count == 0
    assert no_numeric_work == {"kernel": 0, "nlp": 0, "nlpsol": 0}
    message = str(error.value)
    if semantic:
        assert "NOK" in message and str(SPRAY.pose_semantics()) in message
    else:
        assert "gs.Pose" in message and type(target).__name__ in message


def test_solve_ik_checks_without_numbers() -> None:
    """Under ``eval_shape`` the kernel is traced, never compiled or run."""
    good = gs.Pose(SPRAY.pose_semantics(), gs.SE3.abstract((5,), jnp.float64))
    with CompileCounter() as compiles:
        verdict = gs.check(lambda t: solvers.solve_ik(SPRAY, t), good)
        assert verdict.ok
        assert verdict.output.pose.semantics == SPRAY.pose_semantics()
        assert verdict.output.q.shape == (5, SPRAY.dof)
        assert verdict.output.converged.shape == (5,)
        bad = gs.Pose(
            gs.PoseCoordinatesSemantics("e", "e", "E", "w", "w", "W", "w"), good.coordinates
        )
        verdict = gs.check(lambda t: solvers.solve_ik(SPRAY, t), bad)
        assert not verdict.ok and isinstance(verdict.error, gs.SemanticError)
    assert compiles.count == 0


# ---------------------------------------------------------------------------------------------
# Inside the user's jit; argument errors
# ---------------------------------------------------------------------------------------------


def test_solve_ik_under_jit_never_raises() -> None:
    reachable = _fk_of(NARROW)(np.array([0.1, 0.4, 0.05]))
    unreachable = reachable.copy()
    unreachable[:3, 3] += 5.0
    not_a_number = np.full((4, 4), np.nan)

    @jax.jit
    def solve(matrix: jax.Array) -> solvers.IKSolution:
        return solvers.solve_ik(
            NARROW, gs.Pose(NARROW.pose_semantics(), gs.SE3.from_matrix(matrix))
        )

    results = [solve(jnp.asarray(m)) for m in (reachable, unreachable, not_a_number)]
    assert solve._cache_size() == 1
    for result in results:
        assert result.pose.semantics == NARROW.pose_semantics()
        assert_within_limits(NARROW, result.q)
    assert [bool(r.converged) for r in results] == [True, False, False]
    eager = solvers.solve_ik(NARROW, _target(NARROW, reachable))
    np.testing.assert_allclose(results[0].q, eager.q, atol=1e-10, rtol=0)
    assert_honest(NARROW, results[0], reachable)
    assert_honest(NARROW, results[1], unreachable)
    # A NaN target keeps its start; the reported pose is still the FK of the joints returned.
    np.testing.assert_allclose(results[2].q, default_start(NARROW), atol=1e-12, rtol=0)
    np.testing.assert_allclose(
        _matrix(results[2].pose), _fk_of(NARROW)(results[2].q), atol=REPORT_TOLERANCE, rtol=0
    )
    assert int(results[2].iterations) == -1


def test_a_nan_target_in_a_batch_keeps_its_start_and_its_true_pose() -> None:
    """In the restart passes a target whose every start has a NaN cost keeps q0 (no
    iterations credited), reported with the forward kinematics of q0; its batch neighbours
    are solved as alone."""
    reachable = _fk_of(NARROW)(np.array([0.1, 0.4, 0.05]))
    matrices = jnp.asarray(np.stack([reachable, np.full((4, 4), np.nan)]))
    solution = jax.jit(
        lambda m: solvers.solve_ik(
            NARROW, gs.Pose(NARROW.pose_semantics(), gs.SE3.from_matrix(m)), num_seeds=2
        )
    )(matrices)
    assert [bool(c) for c in solution.converged] == [True, False]
    np.testing.assert_allclose(solution.q[1], default_start(NARROW), atol=1e-12, rtol=0)
    assert int(solution.iterations[1]) == -1
    np.testing.assert_allclose(
        _matrix(solution.pose), _fk_of(NARROW)(solution.q), atol=REPORT_TOLERANCE, rtol=0
    )


def test_kernels_carry_their_cpu_compile_options_only_at_top_level() -> None:
    """On the CPU the solver kernels are compiled with :data:`CPU_COMPILER_OPTIONS` (this XLA
    knows them: the probe must not fall back silently); inside a trace, without them (JAX
    refuses compile options on a nested jit) — the test above runs that path."""
    if jax.default_backend() != "cpu":
        pytest.skip("the options are CPU options")
    assert _ik_jax.compiler_options() == _ik_jax.CPU_COMPILER_OPTIONS
    assert _ik_jax._top_level()
    seen = []
    jax.eval_shape(lambda x: seen.append(_ik_jax._top_level()) or x, 1.0)
    assert seen == [False]


def test_float32_target_with_x64_on() -> None:
    matrix = _fk_of(NARROW)(np.array([0.1, 0.4, 0.05]))
    target = gs.Pose(NARROW.pose_semantics(), gs.SE3.from_matrix(jnp.asarray(matrix, jnp.float32)))
    solution = solvers.solve_ik(NARROW, target, position_tolerance=1e-5, rotation_tolerance=1e-4)
    assert solution.q.dtype == jnp.float32
    assert bool(solution.converged)
    assert_within_limits(NARROW, solution.q)


BAD_Q0 = [((), (5,)), ((), (2, 6)), ((3,), (4, 6)), ((3,), (3, 5)), ((3,), (1, 3, 6))]


@pytest.mark.parametrize(("batch", "q0_shape"), [*BAD_Q0, ((), ())])
def test_bad_q0_shape_raises(batch: tuple[int, ...], q0_shape: tuple[int, ...]) -> None:
    target = gs.Pose(SPRAY.pose_semantics(), gs.SE3.identity(batch, jnp.float64))
    with pytest.raises(ValueError, match="q0 must have shape"):
        solvers.solve_ik(SPRAY, target, q0=np.zeros(q0_shape))


@pytest.mark.parametrize(
    ("batch", "q0_shape"),
    [*BAD_Q0, ((), ())],
)
def test_bad_q0_shape_raises_casadi(batch: tuple[int, ...], q0_shape: tuple[int, ...]) -> None:
    target = gs.Pose(SPRAY.pose_semantics(), gs.SE3.identity(batch, jnp.float64))
    with pytest.raises(ValueError):
        solvers.solve_ik_casadi(SPRAY, target, q0=np.zeros(q0_shape))


@pytest.mark.parametrize("options", [{"num_seeds": 0}, {"max_iterations": 0}])
def test_bad_options_raise(options: dict[str, int]) -> None:
    with pytest.raises(ValueError):
        solvers.solve_ik(SPRAY, gs.examples_data.pose_e_b(np.float64), **options)


# ---------------------------------------------------------------------------------------------
# CasADi expressions against JAX
# ---------------------------------------------------------------------------------------------


def _cost_jax(chain: gs.KinematicChain, q: np.ndarray, target: gs.SE3) -> np.ndarray:
    error = (target.inverse() @ chain.pose(jnp.asarray(q)).coordinates).log()
    return np.asarray(jnp.sum(error * error, axis=-1))


@pytest.mark.parametrize("name", ["spray_robot", "prismatic_fixed_chain"])
def test_nlp_cost_equals_the_jax_log_error(name: str) -> None:
    chain = SPRAY if name == "spray_robot" else PRISMATIC_CHAIN
    rng = np.random.default_rng(3)
    q_sym, p_sym, cost = ik_nlp_expressions(chain)
    cost_fn = casadi.Function("cost", [q_sym, p_sym], [cost])
    q = _random_joints(chain, rng, 8)
    # Targets near and far from FK(q) (rotation angles up to ~pi), quaternion signs mixed.
    near = chain.pose(jnp.asarray(q + 0.05 * rng.standard_normal(q.shape))).coordinates
    quaternions = rng.standard_normal((8, 4))
    quaternions /= np.linalg.norm(quaternions, axis=1, keepdims=True)
    far = gs.SE3.from_parameters(
        jnp.asarray(np.concatenate([quaternions, rng.uniform(-1, 1, (8, 3))], axis=1))
    )
    for target in (near, far):
        p = np.array(target.parameters())
        p[::2, :4] *= -1.0
        target = gs.SE3.from_parameters(jnp.asarray(p))
        expected = _cost_jax(chain, q, target)
        got = np.array([float(cost_fn(q[i], p[i])) for i in range(len(q))])
        np.testing.assert_allclose(got, expected, atol=REPORT_TOLERANCE, rtol=REPORT_TOLERANCE)
        # And both against pinocchio's SE3 log of T_t^-1 FK(q).
        fk = _fk_of(chain)(q)
        targets = np.asarray(target.as_matrix())
        oracle = [
            float(np.sum(pin.log6(np.linalg.inv(targets[i]) @ fk[i]).vector ** 2))
            for i in range(len(q))
        ]
        np.testing.assert_allclose(got, oracle, atol=REPORT_TOLERANCE, rtol=REPORT_TOLERANCE)


@pytest.mark.parametrize("name", ["spray_robot", "prismatic_fixed_chain"])
def test_casadi_function_equals_jax_fk(name: str) -> None:
    chain = SPRAY if name == "spray_robot" else PRISMATIC_CHAIN
    fk = chain.casadi_function()
    q = _random_joints(chain, np.random.default_rng(5), 8)
    expected = _matrix(chain.pose(jnp.asarray(q)))
    got = np.stack([np.asarray(fk(q[i])) for i in range(len(q))])
    np.testing.assert_allclose(got, expected, atol=REPORT_TOLERANCE, rtol=0)
    np.testing.assert_allclose(got, _fk_of(chain)(q), atol=REPORT_TOLERANCE, rtol=0)


def test_casadi_nlp_is_built_once_per_chain_and_options(spray_target: gs.Pose) -> None:
    solvers.solve_ik_casadi(SPRAY, spray_target)
    before = _ik_casadi._build_solve.cache_info()
    other = gs.examples_data.pose_e_b(np.float64)
    solution = solvers.solve_ik_casadi(SPRAY, other)
    after = _ik_casadi._build_solve.cache_info()
    assert after.misses == before.misses and after.hits == before.hits + 1
    assert bool(solution.converged)


def test_iterations_are_reported() -> None:
    target = gs.examples_data.pose_e_b(np.float64)
    jax_solution = solvers.solve_ik(SPRAY, target)
    casadi_solution = solvers.solve_ik_casadi(SPRAY, target)
    assert 1 <= int(jax_solution.iterations) <= 50
    assert 1 <= int(casadi_solution.iterations) <= 200
    assert math.isfinite(float(casadi_solution.position_error))


@pytest.mark.parametrize("mode", ["off", "warn"])
def test_target_semantics_are_enforced_whatever_the_check_mode(mode: str) -> None:
    inverted = gs.examples_data.pose_e_b(np.float64).inverse()
    with gs.checks(mode):  # type: ignore[arg-type]
        for solve in (solvers.solve_ik, solvers.solve_ik_casadi):
            with pytest.raises(gs.SemanticError, match="Interface check"):
                solve(SPRAY, inverted)


def test_solve_ik_casadi_restarts_from_random_seeds_until_the_fk_check_passes() -> None:
    q_true = _random_joints(SPRAY, np.random.default_rng(11), 40)
    matrices = _fk_of(SPRAY)(q_true)
    target = _target(SPRAY, matrices)
    # One pass of starts (no restarts): q0 alone, then q0 and 5 random joint vectors.
    single = solvers.solve_ik_casadi(SPRAY, target, restart_seeds=())
    seeded = solvers.solve_ik_casadi(
        SPRAY, target, num_seeds=6, restart_seeds=(), key=jax.random.PRNGKey(1)
    )
    assert_honest(SPRAY, single, matrices)
    assert_honest(SPRAY, seeded, matrices)
    converged_single, converged_seeded = np.asarray(single.converged), np.asarray(seeded.converged)
    # IPOPT from the default start stops at a wrong pose for some of these targets.
    assert not converged_single.all()
    assert np.mean(converged_seeded) >= 0.95 and np.all(converged_seeded | ~converged_single)
    # Where the default start converged, no restart was made: the same solve is kept.
    np.testing.assert_array_equal(
        np.asarray(seeded.q)[converged_single], np.asarray(single.q)[converged_single]
    )
    with pytest.raises(ValueError, match="num_seeds"):
        solvers.solve_ik_casadi(SPRAY, target, num_seeds=0)
