"""Task-space IK (issue 11) and solver hardening (issue 13): targets, options, defaults.

Every solution is judged by pinocchio's forward kinematics of the same URDF (float64), never
by the solvers' own report. The 7-joint arm is ``geosem_jax/data/panda_dh7.urdf``, written
from the Franka Emika Panda's public DH parameters. x64 is on for the module; float32 runs
build float32 targets explicitly.

Kernels are compiled per (model, targets' kinds and links, seeds schedule, locked names, rest
given, chunk, batch bucket, dtype); the tests reuse a few of them.
"""

import copy
import dataclasses
import importlib.resources
import math
import pickle
from collections.abc import Callable, Iterator
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest
from _tolerances import tolerance
from test_solvers import CompileCounter
from urdf_cases import SPRAY_ROBOT_PAPER_POSE_SOLUTIONS

import geosem_jax as gs
import solvers
from solvers import _ik_jax, _lm, _residuals, _targets

PANDA_URDF = (importlib.resources.files("geosem_jax") / "data" / "panda_dh7.urdf").read_text()
PANDA = gs.KinematicChain.from_urdf(PANDA_URDF, tip="panda_hand")
SPRAY = gs.examples_data.spray_robot_chain()
SPRAY_URDF = gs.examples_data.spray_robot_urdf_path().read_text()
N = 24


@pytest.fixture(scope="module", autouse=True)
def _x64() -> Iterator[None]:
    with jax.enable_x64(True):
        yield


class Oracle:
    """``T_base_link`` of every link by pinocchio (float64), for joint vectors in chain order."""

    def __init__(self, xml: str, chain: gs.KinematicChain) -> None:
        self.model = pin.buildModelFromXML(xml)
        self.data = self.model.createData()
        self.chain = chain
        assert tuple(self.model.names[1:]) == chain.joint_names

    def __call__(self, q: Any, link: str) -> np.ndarray:
        q = np.asarray(q, np.float64)
        frame = self.model.getFrameId(link)
        base = self.model.getFrameId(self.chain.base)
        out = np.empty((*q.shape[:-1], 4, 4))
        for index in np.ndindex(q.shape[:-1]):
            pin.framesForwardKinematics(self.model, self.data, q[index])
            out[index] = self.data.oMf[base].actInv(self.data.oMf[frame]).homogeneous
        return out


PANDA_FK = Oracle(PANDA_URDF, PANDA)
SPRAY_FK = Oracle(SPRAY_URDF, SPRAY)


def _random_q(chain: gs.KinematicChain, seed: int, n: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(chain.lower, chain.upper, (n, chain.dof))


def _pose(chain: gs.KinematicChain, link: str, matrices: Any, dtype: Any = jnp.float64) -> gs.Pose:
    return gs.Pose(chain.pose_semantics(link), gs.SE3.from_matrix(jnp.asarray(matrices, dtype)))


def _position(
    chain: gs.KinematicChain, link: str, matrices: Any, dtype: Any = jnp.float64
) -> gs.Position:
    s = chain.pose_semantics(link)
    semantics = gs.PositionCoordinatesSemantics(
        s.point, s.body, s.ref_point, s.ref_body, s.coordinate_frame
    )
    return gs.Position(semantics, jnp.asarray(np.asarray(matrices)[..., :3, 3], dtype))


def _orientation(chain: gs.KinematicChain, link: str, matrices: Any) -> gs.Orientation:
    s = chain.pose_semantics(link)
    semantics = gs.OrientationCoordinatesSemantics(
        s.orientation_frame, s.body, s.ref_orientation_frame, s.ref_body, s.coordinate_frame
    )
    return gs.Orientation(
        semantics, gs.SO3.from_matrix(jnp.asarray(np.asarray(matrices)[..., :3, :3]))
    )


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    return np.arctan2(cross, np.sum(a * b, axis=-1))


def _rotation_angle(actual: np.ndarray, target: np.ndarray) -> np.ndarray:
    relative = np.swapaxes(target[..., :3, :3], -1, -2) @ actual[..., :3, :3]
    cos = np.clip((np.trace(relative, axis1=-2, axis2=-1) - 1) / 2, -1, 1)
    return np.arccos(cos)


def _check_limits(chain: gs.KinematicChain, q: Any) -> None:
    q = np.asarray(q)
    assert np.all(np.isfinite(q)) and np.all(q >= chain.lower) and np.all(q <= chain.upper)


# ---------------------------------------------------------------------------------------------
# Options: one object, validated field by field
# ---------------------------------------------------------------------------------------------

BAD_OPTIONS = [
    ({"initial_damping": -1.0}, "damping"),
    ({"damping": 0.0}, "damping"),
    ({"position_tolerance": float("nan")}, "position_tolerance"),
    ({"rotation_tolerance": -1e-3}, "rotation_tolerance"),
    ({"num_seeds": 2.7}, "num_seeds"),
    ({"num_seeds": 0}, "num_seeds"),
    ({"num_seeds": True}, "num_seeds"),
    ({"max_iterations": 0}, "max_iterations"),
    ({"restart_seeds": (8, 0)}, "restart_seeds"),
    ({"restart_seeds": 8}, "restart_seeds"),
    ({"chunk_size": 0}, "chunk_size"),
    ({"rest_weight": float("inf")}, "rest_weight"),
    ({"locked_joints": {"shoulder_pan_joint": float("nan")}}, "locked_joints"),
    ({"locked_joints": {"no_such_joint": 0.0}}, "locked_joints"),
    ({"locked_joints": {"shoulder_pan_joint": 100.0}}, "locked_joints"),
    ({"rest": np.zeros(5)}, "rest"),
    ({"rest": [np.nan] * 6}, "rest"),
]


@pytest.mark.parametrize(
    "solve", [solvers.solve_ik, solvers.solve_ik_casadi], ids=["jax", "casadi"]
)
@pytest.mark.parametrize(("override", "name"), BAD_OPTIONS, ids=[str(o) for o, _ in BAD_OPTIONS])
def test_bad_options_name_the_option(
    solve: Callable[..., Any], override: dict[str, Any], name: str
) -> None:
    target = gs.examples_data.pose_e_b(np.float64)
    with CompileCounter() as compiles:
        with pytest.raises(ValueError, match=name):
            solve(SPRAY, target, **override)
        if "initial_damping" not in override:  # the same through an IKOptions object
            with pytest.raises(ValueError, match=name):
                solve(SPRAY, target, options=solvers.IKOptions().replace(**override))
    assert compiles.count == 0


@pytest.mark.parametrize(
    "solve", [solvers.solve_ik, solvers.solve_ik_casadi], ids=["jax", "casadi"]
)
@pytest.mark.parametrize(
    ("q0", "message"),
    [
        (np.full(6, np.nan), "finite"),
        ("abcdef", "real joint values"),
        ([[0.0] * 6, [0.0] * 5], "q0"),
    ],
    ids=["nan", "string", "ragged"],
)
def test_bad_q0_is_refused(solve: Callable[..., Any], q0: Any, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        solve(SPRAY, gs.examples_data.pose_e_b(np.float64), q0)


def test_unknown_option_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="unknown IK option 'num_seed'"):
        solvers.solve_ik(SPRAY, gs.examples_data.pose_e_b(np.float64), num_seed=3)
    with pytest.raises(TypeError, match="IKOptions"):
        solvers.solve_ik(SPRAY, gs.examples_data.pose_e_b(np.float64), options={"num_seeds": 3})


def test_default_tolerances_follow_the_dtype() -> None:
    options = solvers.IKOptions()
    assert options.tolerances(np.float32) == (1e-5, 1e-4)
    assert options.tolerances(np.float64) == (1e-6, 1e-6)
    assert solvers.IKOptions(position_tolerance=1e-3).tolerances(np.float32) == (1e-3, 1e-4)


def test_options_object_equals_keyword_overrides() -> None:
    target = gs.examples_data.pose_e_b(np.float64)
    a = solvers.solve_ik(SPRAY, target, options=solvers.IKOptions(num_seeds=3, max_iterations=20))
    b = solvers.solve_ik(SPRAY, target, num_seeds=3, max_iterations=20)
    c = solvers.solve_ik(SPRAY, target, options=solvers.IKOptions(num_seeds=3), max_iterations=20)
    for other in (b, c):
        np.testing.assert_array_equal(a.q, other.q)


# ---------------------------------------------------------------------------------------------
# Targets: found by their semantics, refused with the forms expected
# ---------------------------------------------------------------------------------------------


def test_target_on_no_link_lists_the_forms_expected() -> None:
    matrix = SPRAY_FK(np.zeros(6), "ee_link")
    good = _position(SPRAY, "ee_link", matrix)
    wrong_reference = gs.Position(
        gs.PositionCoordinatesSemantics("e", "E", "w", "W", "w"), good.coordinates
    )
    wrong_frame = gs.Position(
        gs.PositionCoordinatesSemantics("e", "E", "b", "B", "e"), good.coordinates
    )
    axis_wrong = solvers.AxisTarget(_pose(SPRAY, "ee_link", matrix).inverse())
    for solve in (solvers.solve_ik, solvers.solve_ik_casadi):
        for bad in (wrong_reference, wrong_frame, axis_wrong, [good, wrong_frame]):
            with pytest.raises(gs.SemanticError) as error:
                solve(SPRAY, bad)
            message = str(error.value)
            assert "NOK" in message and "a link of the model" in message
            # the forms expected, with the chain's labels
            kind = "Pose" if isinstance(bad, solvers.AxisTarget) else "Position"
            assert (
                f"{kind}(e|E,b|B,[b])" in message or f"{kind}((e,[e])|E,(b,[b])|B,[b])" in message
            )
    with pytest.raises(TypeError, match="gs.Position"):
        solvers.solve_ik(
            SPRAY, gs.Twist(gs.TwistCoordinatesSemantics("e", "E", "B", "b"), np.zeros(6))
        )
    with pytest.raises(ValueError, match="same kind on the same link"):
        solvers.solve_ik(SPRAY, [good, good])
    with pytest.raises(ValueError, match="axis"):
        solvers.AxisTarget(_pose(SPRAY, "ee_link", matrix), axis=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="weight"):
        solvers.Weighted(good, -1.0)


def _fd_task_jacobian(
    spec: _targets.TargetSpec, chain: gs.KinematicChain, q: np.ndarray, target: gs.SE3
) -> np.ndarray:
    def r(qq: np.ndarray) -> np.ndarray:
        return np.asarray(
            _targets.residual(spec, chain.pose(jnp.asarray(qq), spec.link).coordinates, target)
        )

    step = 1e-6
    columns = [(r(q + step * e) - r(q - step * e)) / (2 * step) for e in np.eye(len(q))]
    return np.stack(columns, axis=-1)


@pytest.mark.parametrize("kind", _targets.KINDS)
def test_task_jacobian_matches_finite_differences(kind: str) -> None:
    """The LM's analytic ``dr/dq`` of each kind equals central differences of the residual."""
    rng = np.random.default_rng(2)
    q = _random_q(PANDA, 3, 1)[0]
    near = PANDA_FK(q + 0.2 * rng.standard_normal(7), "panda_hand")
    spec = _targets.TargetSpec(kind, "panda_hand", (0.0, 0.6, 0.8) if kind == "axis" else None, 1.0)
    target = gs.SE3.from_matrix(jnp.asarray(near))
    pose, jacobian = PANDA.pose_and_jacobian(jnp.asarray(q[None]), "panda_hand")
    residual = _targets.residual(spec, pose.coordinates, target)
    rows = _residuals.task_jacobian(
        spec,
        pose.coordinates,
        [residual[:, i] for i in range(residual.shape[-1])],
        [[jacobian.matrix[:, i, j] for j in range(7)] for i in range(6)],
    )
    analytic = np.array([[np.asarray(x)[0] for x in row] for row in rows])
    expected = _fd_task_jacobian(spec, PANDA, q, target)
    # The pose/orientation Jacobians use J_r(e)^-1 ~ I + ad(e)/2: exact to first order in e.
    error = np.linalg.norm(np.asarray(residual))
    tolerance = 1e-6 if kind in ("position", "axis") else 0.1 * error**2 + 1e-6
    np.testing.assert_allclose(analytic, expected, atol=tolerance, rtol=0)


def test_position_orientation_axis_and_weighted_targets() -> None:
    q_true = _random_q(SPRAY, 5, N)
    matrices = SPRAY_FK(q_true, "ee_link")
    targets = {
        "position": _position(SPRAY, "ee_link", matrices),
        "orientation": _orientation(SPRAY, "ee_link", matrices),
        "axis": solvers.AxisTarget(_pose(SPRAY, "ee_link", matrices), axis=(1.0, 0.0, 0.0)),
        "weighted": solvers.Weighted(_pose(SPRAY, "ee_link", matrices), 3.0),
    }
    for name, target in targets.items():
        solution = solvers.solve_ik(SPRAY, target)
        _check_limits(SPRAY, solution.q)
        achieved = SPRAY_FK(solution.q, "ee_link")
        position = np.linalg.norm(achieved[:, :3, 3] - matrices[:, :3, 3], axis=-1)
        if name == "axis":
            rotation = _angle(achieved[:, :3, 0], matrices[:, :3, 0])
        else:
            rotation = _rotation_angle(achieved, matrices)
        if name == "position":
            rotation = np.zeros(N)
        if name == "orientation":
            position = np.zeros(N)
        np.testing.assert_allclose(solution.target_position_errors[:, 0], position, atol=1e-9)
        np.testing.assert_allclose(solution.target_rotation_errors[:, 0], rotation, atol=1e-7)
        within = (position <= 1e-6) & (rotation <= 1e-6)
        np.testing.assert_array_equal(solution.converged, within)
        assert np.mean(within) >= 0.95, name
        assert solution.pose.semantics == SPRAY.pose_semantics("ee_link")
    # Roll about the axis is free: solutions differ from the full pose in the roll angle.
    axis_solution = solvers.solve_ik(SPRAY, targets["axis"])
    roll = _angle(SPRAY_FK(axis_solution.q, "ee_link")[:, :3, 1], matrices[:, :3, 1])
    assert np.max(roll) > 1e-2


def test_several_links_at_once() -> None:
    """A Position on the elbow plus an AxisTarget on the tip of the Panda (3 + 5 constraints)."""
    q_true = _random_q(PANDA, 8, N)
    elbow = PANDA_FK(q_true, "panda_link4")
    hand = PANDA_FK(q_true, "panda_hand")
    targets = [
        _position(PANDA, "panda_link4", elbow),
        solvers.AxisTarget(_pose(PANDA, "panda_hand", hand)),
    ]
    solution = solvers.solve_ik(PANDA, targets)
    assert solution.target_position_errors.shape == (N, 2)
    assert [p.semantics for p in solution.poses] == [
        PANDA.pose_semantics("panda_link4"),
        PANDA.pose_semantics("panda_hand"),
    ]
    p_elbow = np.linalg.norm(
        PANDA_FK(solution.q, "panda_link4")[:, :3, 3] - elbow[:, :3, 3], axis=-1
    )
    achieved = PANDA_FK(solution.q, "panda_hand")
    p_hand = np.linalg.norm(achieved[:, :3, 3] - hand[:, :3, 3], axis=-1)
    a_hand = _angle(achieved[:, :3, 2], hand[:, :3, 2])
    within = (p_elbow <= 1e-6) & (p_hand <= 1e-6) & (a_hand <= 1e-6)
    np.testing.assert_array_equal(solution.converged, within)
    np.testing.assert_allclose(solution.position_error, np.maximum(p_elbow, p_hand), atol=1e-9)
    assert np.mean(within) >= 0.95
    casadi = solvers.solve_ik_casadi(PANDA, targets_subset(targets, 4))
    achieved = PANDA_FK(casadi.q, "panda_hand")
    assert np.all(casadi.converged)
    assert np.all(np.linalg.norm(achieved[:, :3, 3] - hand[:4, :3, 3], axis=-1) <= 1e-6)


def targets_subset(targets: list[Any], n: int) -> list[Any]:
    """The first ``n`` problems of each target of a batch."""
    out = []
    for target in targets:
        if isinstance(target, solvers.AxisTarget):
            pose = target.pose
            out.append(
                solvers.AxisTarget(gs.Pose(pose.semantics, pose.coordinates[:n]), target.axis)
            )
        else:
            out.append(type(target)(target.semantics, target.coordinates[:n]))
    return out


# ---------------------------------------------------------------------------------------------
# Defaults that solve; nearest to q0; locked joints; rest
# ---------------------------------------------------------------------------------------------


def test_defaults_solve_the_7_joint_arm_in_float32() -> None:
    q_true = _random_q(PANDA, 21, 64)
    matrices = PANDA_FK(q_true, "panda_hand")
    solution = solvers.solve_ik(PANDA, _pose(PANDA, "panda_hand", matrices, jnp.float32))
    assert solution.q.dtype == jnp.float32
    _check_limits(PANDA, solution.q)
    achieved = PANDA_FK(solution.q, "panda_hand")
    position = np.linalg.norm(achieved[:, :3, 3] - matrices[:, :3, 3], axis=-1)
    rotation = _rotation_angle(achieved, matrices)
    within = (position <= 1e-5) & (rotation <= 1e-4)
    assert np.mean(within) >= 0.98
    # converged is never a lie (float32 FK against float64 pinocchio: 1e-6 of slack).
    assert not np.any(np.asarray(solution.converged) & ((position > 1.1e-5) | (rotation > 1.1e-4)))


def test_the_solution_nearest_q0_is_returned() -> None:
    target = gs.examples_data.pose_e_b(np.float64)
    solutions = np.array(SPRAY_ROBOT_PAPER_POSE_SOLUTIONS)
    rng = np.random.default_rng(4)
    for k in range(len(solutions)):
        wanted = np.clip(solutions[k], SPRAY.lower, SPRAY.upper)
        q0 = wanted + 0.05 * rng.standard_normal(6)
        solution = solvers.solve_ik(SPRAY, target, q0, num_seeds=4)
        assert bool(solution.converged)
        wrapped = np.asarray(solution.q)
        distances = np.abs((wrapped[None] - solutions + np.pi) % (2 * np.pi) - np.pi).max(axis=1)
        assert int(np.argmin(distances)) == k


def test_locked_joints_and_rest() -> None:
    q_true = _random_q(PANDA, 31, N)
    hand = PANDA_FK(q_true, "panda_hand")
    target = _position(PANDA, "panda_hand", hand)
    locked = {"panda_joint1": 0.3, "panda_joint7": -1.0}
    solution = solvers.solve_ik(PANDA, target, locked_joints=locked)
    q = np.asarray(solution.q)
    np.testing.assert_array_equal(q[:, 0], 0.3)
    np.testing.assert_array_equal(q[:, 6], -1.0)
    p = np.linalg.norm(PANDA_FK(q, "panda_hand")[:, :3, 3] - hand[:, :3, 3], axis=-1)
    np.testing.assert_array_equal(solution.converged, p <= 1e-6)
    # Reachable with joint 1 at 0.3 only where the target's azimuth allows; most are.
    assert np.mean(solution.converged) >= 0.5
    casadi = solvers.solve_ik_casadi(PANDA, targets_subset([target], 4)[0], locked_joints=locked)
    np.testing.assert_array_equal(np.asarray(casadi.q)[:, 0], 0.3)
    # rest: converged solutions nearer rest than without it (position targets: 4 free dof).
    rest = np.asarray(PANDA.lower + PANDA.upper) / 2 + 0.4
    free = solvers.solve_ik(PANDA, target)
    pulled = solvers.solve_ik(PANDA, target, rest=rest, rest_weight=1.0)
    assert np.mean(pulled.converged) >= 0.95
    both = np.asarray(free.converged) & np.asarray(pulled.converged)
    d_free = np.linalg.norm(np.asarray(free.q) - rest, axis=1)[both]
    d_pulled = np.linalg.norm(np.asarray(pulled.q) - rest, axis=1)[both]
    assert np.median(d_pulled) < 0.8 * np.median(d_free)


# ---------------------------------------------------------------------------------------------
# Compilation buckets, chunks, batch independence
# ---------------------------------------------------------------------------------------------


def test_buckets_and_traced_options_do_not_recompile() -> None:
    q_true = _random_q(SPRAY, 41, 12)
    matrices = SPRAY_FK(q_true, "ee_link")
    targets = {n: _pose(SPRAY, "ee_link", matrices[:n]) for n in (9, 10, 11, 12)}
    first = solvers.solve_ik(SPRAY, targets[11])
    with CompileCounter() as compiles:
        for n, options in (
            (9, {}),
            (10, {"position_tolerance": 1e-5}),
            (11, {"rotation_tolerance": 1e-5, "key": np.array([0, 7], np.uint32)}),
            (12, {"max_iterations": 12, "damping": 1e-2}),
        ):
            solution = solvers.solve_ik(SPRAY, targets[n], **options)
            jax.block_until_ready(solution.q)
    assert _ik_jax.padded_size(9) == _ik_jax.padded_size(12) == 12
    assert compiles.count == 0
    # Targets solve independently of their batch: a sub-batch gives the same joints.
    whole = solvers.solve_ik(SPRAY, targets[12])
    np.testing.assert_allclose(whole.q[:11], first.q, atol=1e-9)
    single = solvers.solve_ik(SPRAY, _pose(SPRAY, "ee_link", matrices[3]))
    np.testing.assert_allclose(single.q, first.q[3], atol=1e-9)


def test_a_single_target_that_needs_restarts_equals_its_batched_solve() -> None:
    """A batch of one runs a one-slot first pass, then the restart kernel only if it missed:
    the result is the batched solve's, also when the first pass fails (3 iterations)."""
    q_true = _random_q(SPRAY, 47, 2)
    matrices = SPRAY_FK(q_true, "ee_link")
    batch = solvers.solve_ik(SPRAY, _pose(SPRAY, "ee_link", matrices), max_iterations=3)
    first_pass = solvers.solve_ik(
        SPRAY, _pose(SPRAY, "ee_link", matrices[0]), max_iterations=3, restart_seeds=()
    )
    assert not bool(first_pass.converged)  # so the single solve below needs its restarts
    single = solvers.solve_ik(SPRAY, _pose(SPRAY, "ee_link", matrices[0]), max_iterations=3)
    np.testing.assert_allclose(single.q, batch.q[0], atol=1e-9)
    assert int(single.iterations) == int(batch.iterations[0])
    assert bool(single.converged) == bool(batch.converged[0])


def test_a_single_concrete_solve_is_the_traced_kernels_result_as_numpy() -> None:
    """One concrete target runs the packed kernel and comes back as NumPy arrays: the same
    values, dtypes, shapes and semantics as the same solve traced inside the user's jit (the
    unpacked kernel), field by field, for one pose target and for a pose + position pair."""
    q_true = _random_q(SPRAY, 53, 1)[0]
    tip, wrist = SPRAY_FK(q_true, "ee_link"), SPRAY_FK(q_true, "wrist_2_link")[:3, 3]
    wrist_semantics = _position(SPRAY, "wrist_2_link", np.eye(4)).semantics

    def targets(tip: Any, wrist: Any, pair: bool) -> Any:
        pose = _pose(SPRAY, "ee_link", tip)
        return [pose, gs.Position(wrist_semantics, wrist)] if pair else pose

    for pair in (False, True):
        concrete = solvers.solve_ik(SPRAY, targets(tip, wrist, pair), max_iterations=4)
        traced = jax.jit(
            lambda t, w, pair=pair: solvers.solve_ik(SPRAY, targets(t, w, pair), max_iterations=4)
        )(jnp.asarray(tip), jnp.asarray(wrist))
        concrete_leaves, concrete_tree = jax.tree_util.tree_flatten(concrete)
        traced_leaves, traced_tree = jax.tree_util.tree_flatten(traced)
        assert concrete_tree == traced_tree  # the same fields and pose semantics
        for got, want in zip(concrete_leaves, traced_leaves, strict=True):
            assert isinstance(got, np.ndarray)
            assert got.dtype == want.dtype and got.shape == want.shape
            np.testing.assert_allclose(got, np.asarray(want), atol=1e-10, rtol=0)
        assert concrete.pose.semantics == SPRAY.pose_semantics("ee_link")


def test_pack_solution_round_trips_every_leaf() -> None:
    """``unpack_solution(layout, *pack_solution(s))`` gives back ``s`` bit for bit, bool and
    int32 leaves (including ``iterations = -1``) included."""
    target = _pose(SPRAY, "ee_link", SPRAY_FK(_random_q(SPRAY, 59, 1)[0], "ee_link"))
    problem = _ik_jax.make_problem(SPRAY, target)
    static = _ik_jax._Static(
        model=SPRAY,
        specs=problem.specs,
        num_seeds=1,
        restart_seeds=(),
        locked=(False,) * SPRAY.dof,
        has_rest=False,
        chunk=None,
        single=True,
    )
    solution = solvers.solve_ik(SPRAY, target, restart_seeds=())
    solution = dataclasses.replace(solution, iterations=np.int32(-1), converged=np.bool_(False))
    packed = _ik_jax.pack_solution(jax.tree.map(jnp.asarray, solution))
    layout = _ik_jax._solution_layout(static, np.dtype(solution.q.dtype))
    unpacked = _ik_jax.unpack_solution(layout, *packed)
    assert jax.tree_util.tree_structure(unpacked) == jax.tree_util.tree_structure(solution)
    for got, want in zip(jax.tree.leaves(unpacked), jax.tree.leaves(solution), strict=True):
        assert got.dtype == np.asarray(want).dtype
        np.testing.assert_array_equal(got, want)


def test_a_concrete_target_inside_a_trace_is_solved_in_the_trace() -> None:
    """``solve_ik`` on a concrete target called while JAX traces (a closure constant of the
    user's jit) stays in the trace: no host round trip, the same joints as eagerly."""
    target = _pose(SPRAY, "ee_link", SPRAY_FK(_random_q(SPRAY, 61, 1)[0], "ee_link"))
    eager = solvers.solve_ik(SPRAY, target)
    inside = jax.jit(lambda x: solvers.solve_ik(SPRAY, target).q + x)(0.0)
    np.testing.assert_allclose(inside, eager.q, atol=1e-9, rtol=0)


def test_joints_at_a_limit_pushed_outwards_leave_the_step() -> None:
    """The projected step's active set: a joint at its lower (upper) limit is frozen exactly
    when the descent direction ``-gradient`` points below (above) the range."""
    lower, upper = np.array([-1.0, -1.0, -1.0, -1.0]), np.array([1.0, 1.0, 1.0, 1.0])
    q = jnp.array([[-1.0, -1.0, 1.0, 1.0], [0.5, -1.0, 1.0, 0.0]])
    gradient = jnp.array([[2.0, -2.0, -2.0, 2.0], [2.0, 0.0, 0.0, -2.0]])
    free = np.array([True, True, True, False])
    movable = _lm.movable_joints(gradient, q, lower, upper, free)
    expected = [[False, True, False, False], [True, True, True, False]]
    np.testing.assert_array_equal(np.asarray(movable), expected)


def test_chunks_equal_the_unchunked_run() -> None:
    q_true = _random_q(SPRAY, 43, 12)
    target = _pose(SPRAY, "ee_link", SPRAY_FK(q_true, "ee_link"))
    whole = solvers.solve_ik(SPRAY, target)
    chunked = solvers.solve_ik(SPRAY, target, chunk_size=4)
    np.testing.assert_allclose(chunked.q, whole.q, atol=1e-9)
    np.testing.assert_array_equal(chunked.converged, whole.converged)
    np.testing.assert_array_equal(chunked.iterations, whole.iterations)


# ---------------------------------------------------------------------------------------------
# Issue 13: no uninitialised memory, solutions that can be saved
# ---------------------------------------------------------------------------------------------


def test_casadi_refuses_nan_and_jit() -> None:
    good = gs.examples_data.pose_e_b(np.float64)
    nan_matrix = jnp.full((4, 4), jnp.nan)
    with jax.disable_jit(False):
        nan_target = jax.jit(lambda m: gs.SE3.from_matrix(m))(nan_matrix)
        # Built under jit, where values are not checked, a relation can hold the NaN ...
        bad = jax.jit(lambda m: gs.Pose(good.semantics, gs.SE3.from_matrix(m)))(nan_matrix)
    with pytest.raises(ValueError, match="non-finite"):  # ... which eager construction refuses
        gs.Pose(good.semantics, nan_target)
    for solve in (solvers.solve_ik, solvers.solve_ik_casadi):
        with pytest.raises(ValueError, match="non-finite"):
            solve(SPRAY, bad)
    with pytest.raises(TypeError, match="outside the jitted function"):
        jax.jit(lambda t: solvers.solve_ik_casadi(SPRAY, t).q)(good)


def test_casadi_failure_is_finite_and_unconverged() -> None:
    target = gs.examples_data.pose_e_b(np.float64)
    solution = solvers.solve_ik_casadi(
        SPRAY, target, max_iterations=1, num_seeds=1, restart_seeds=()
    )
    assert not bool(solution.converged)
    for field in ("q", "position_error", "rotation_error", "target_position_errors"):
        assert np.all(np.isfinite(np.asarray(getattr(solution, field))))
    assert 0 <= int(solution.iterations) <= 1
    _check_limits(SPRAY, solution.q)


def test_ik_solution_pickles_and_copies() -> None:
    target = gs.examples_data.pose_e_b(np.float64)
    solution = solvers.solve_ik(SPRAY, target)
    for clone in (
        pickle.loads(pickle.dumps(solution)),
        copy.deepcopy(solution),
        copy.copy(solution),
    ):
        assert isinstance(clone, solvers.IKSolution)
        for name in (
            "q",
            "converged",
            "position_error",
            "rotation_error",
            "iterations",
            "target_position_errors",
            "target_rotation_errors",
        ):
            np.testing.assert_array_equal(
                np.asarray(getattr(clone, name)), np.asarray(getattr(solution, name))
            )
        assert len(clone.poses) == len(solution.poses) == 1
        for got, want in (
            (clone.pose, solution.pose),
            *zip(clone.poses, solution.poses, strict=True),
        ):
            assert got.semantics == want.semantics
            np.testing.assert_array_equal(
                np.asarray(got.coordinates.parameters()), np.asarray(want.coordinates.parameters())
            )
    # The per-target fields may be None (their default): they come back None.
    bare = dataclasses.replace(solution, target_position_errors=None, target_rotation_errors=None)
    for clone in (pickle.loads(pickle.dumps(bare)), copy.deepcopy(bare)):
        assert clone.target_position_errors is None and clone.target_rotation_errors is None
        np.testing.assert_array_equal(np.asarray(clone.q), np.asarray(solution.q))


def test_joint_limits_sample_within_finite_limits_and_pm_pi_elsewhere() -> None:
    """``JointLimits.sample`` draws each joint uniformly within its finite limits, within
    ``[-pi, pi]`` where a limit is infinite, in the dtype asked for."""
    from solvers._problem import JointLimits

    limits = JointLimits(
        lower=np.array([0.1, -np.inf, -2.0]),
        upper=np.array([0.2, np.inf, np.inf]),
        angular=np.array([True, True, False]),
    )
    q = limits.sample(jax.random.key(1), (4, 64), np.float32)
    assert (q.dtype, q.shape) == (np.dtype(np.float32), (4, 64, 3))
    q = np.asarray(q, np.float64).reshape(-1, 3)
    low, high = np.array([0.1, -np.pi, -2.0]), np.array([0.2, np.pi, np.pi])
    assert np.all(q >= low.astype(np.float32)) and np.all(q <= high.astype(np.float32))
    # Uniform over the whole range: each quarter of it is hit (256 draws per joint).
    quarters = np.floor(4.0 * (q - low) / (high - low)).clip(0, 3)
    for joint in range(3):
        assert set(quarters[:, joint]) == {0.0, 1.0, 2.0, 3.0}, joint


# ---------------------------------------------------------------------------------------------
# A kinematic tree: both hands and both feet of a 32-joint humanoid at once
# ---------------------------------------------------------------------------------------------

HUMANOID_LINKS = ("left_gripper_tcp", "right_gripper_tcp", "left_leg_sole", "right_leg_sole")


def test_four_targets_on_a_humanoid_tree() -> None:
    from robots import humanoid
    from test_tree import pinocchio_oracle

    xml = humanoid()
    tree = gs.KinematicTree.from_urdf(xml)
    assert tree.dof >= 30
    rng = np.random.default_rng(12)
    lower = np.where(np.isfinite(tree.lower), tree.lower, -np.pi)
    upper = np.where(np.isfinite(tree.upper), tree.upper, np.pi)
    q_true = rng.uniform(lower, upper, (16, tree.dof))
    wanted, _ = pinocchio_oracle(xml, tree, q_true, HUMANOID_LINKS, mimic=False)
    targets = [
        gs.Pose(tree.pose_semantics(link), gs.SE3.from_matrix(jnp.asarray(wanted[link])))
        for link in HUMANOID_LINKS
    ]
    solution = solvers.solve_ik(tree, targets)
    assert solution.target_position_errors.shape == (16, 4)
    reached, _ = pinocchio_oracle(xml, tree, np.asarray(solution.q), HUMANOID_LINKS, mimic=False)
    within = np.ones(16, bool)
    for k, link in enumerate(HUMANOID_LINKS):
        position = np.linalg.norm(reached[link][:, :3, 3] - wanted[link][:, :3, 3], axis=-1)
        rotation = _rotation_angle(reached[link], wanted[link])
        np.testing.assert_allclose(solution.target_position_errors[:, k], position, atol=1e-9)
        np.testing.assert_allclose(solution.target_rotation_errors[:, k], rotation, atol=1e-6)
        within &= (position <= 1e-6) & (rotation <= 1e-6)
    np.testing.assert_array_equal(solution.converged, within)
    # The projected LM step and the restarts that keep the limbs already met: 16 of 16 at
    # float64's 1e-6 tolerances (benchmarks/ik.py task_humanoid_4pose: the 99 % bar).
    assert np.mean(within) >= 0.9
    assert [p.semantics for p in solution.poses] == [tree.pose_semantics(k) for k in HUMANOID_LINKS]


@pytest.mark.parametrize(
    ("position_tolerance", "rotation_tolerance"),
    [(2e-3, 2e-2), (2e-3, 5e-3), (5e-4, 2e-2), (5e-4, 5e-3), (2e-2, 2e-3), (2e-4, 2e-1)],
)
def test_converged_is_each_error_within_its_own_tolerance(
    position_tolerance: float, rotation_tolerance: float
) -> None:
    """A solution 1e-3 m and 1e-2 rad off its target is converged exactly when 1e-3 is within
    the position tolerance and 1e-2 within the rotation tolerance (each its own)."""
    from solvers._problem import build_solution, make_problem

    q = np.array([0.3, -1.1, 1.2, -0.4, 0.9, 0.2])
    achieved = SPRAY.pose(q)
    offset = gs.SE3.exp(np.array([0.0, 0.0, 1e-3, 0.0, 1e-2, 0.0]))  # in the tip frame
    target = gs.Pose(achieved.semantics, achieved.coordinates @ offset)
    problem = make_problem(SPRAY, target)
    solution = build_solution(problem, q, 0, (position_tolerance, rotation_tolerance))
    position, rotation = float(solution.position_error), float(solution.rotation_error)
    np.testing.assert_allclose([position, rotation], [1e-3, 1e-2], rtol=1e-3)
    expected = position <= position_tolerance and rotation <= rotation_tolerance
    assert bool(solution.converged) is expected


def _rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    return pin.exp3(angle * axis / np.linalg.norm(axis))


@pytest.mark.parametrize("backend", ["jax", "casadi"])
@pytest.mark.parametrize("kind", _targets.KINDS)
def test_residual_and_errors_of_each_kind_are_the_documented_formulas(
    kind: str, backend: str
) -> None:
    """Each kind's residual and ``(position, rotation)`` errors, on JAX arrays and on CasADi
    symbols, against the table of ``solvers/_targets.py`` computed with pinocchio and numpy
    (float64): pose ``log6(T_t^-1 T)``, position ``t - t_t``, orientation ``log3(R_t^T R)``,
    axis ``(t - t_t, R a - R_t a)``; errors ``|t - t_t|`` and the angle of ``R_t^T R`` (axis: the
    angle between ``R a`` and ``R_t a``), 0 for what the kind does not constrain."""
    T = pin.SE3(_rotation_about(np.array([0.3, -0.5, 0.8]), 1.1), np.array([0.4, -0.2, 0.7]))
    T_t = pin.SE3(_rotation_about(np.array([-0.6, 0.2, 0.5]), 0.7), np.array([0.1, 0.3, 0.5]))
    axis = np.array([0.0, 0.6, 0.8])
    spec = _targets.TargetSpec(kind, "ee", tuple(axis) if kind == "axis" else None, 1.0)
    delta = T.translation - T_t.translation
    ra, rta = T.rotation @ axis, T_t.rotation @ axis
    expected_residual = {
        "pose": pin.log6(T_t.inverse() * T).vector,
        "position": delta,
        "orientation": pin.log3(T_t.rotation.T @ T.rotation),
        "axis": np.concatenate([delta, ra - rta]),
    }[kind]
    angle = np.linalg.norm(pin.log3(T_t.rotation.T @ T.rotation))
    between = math.atan2(np.linalg.norm(np.cross(ra, rta)), ra @ rta)
    expected_errors = {
        "pose": (np.linalg.norm(delta), angle),
        "position": (np.linalg.norm(delta), 0.0),
        "orientation": (0.0, angle),
        "axis": (np.linalg.norm(delta), between),
    }[kind]

    def parameters(x: pin.SE3) -> np.ndarray:
        wxyz = np.roll(pin.Quaternion(x.rotation).coeffs(), 1)
        return np.concatenate([wxyz, x.translation])

    if backend == "jax":
        achieved, target = (gs.SE3.from_parameters(jnp.asarray(parameters(x))) for x in (T, T_t))
        residual = np.asarray(_targets.residual(spec, achieved, target))
        errors = tuple(float(e) for e in _targets.errors(spec, achieved, target))
    else:
        casadi = pytest.importorskip("casadi")
        a, b = casadi.SX.sym("a", 7), casadi.SX.sym("b", 7)
        achieved, target = gs.SE3.from_parameters(a), gs.SE3.from_parameters(b)
        function = casadi.Function(
            "f",
            [a, b],
            [_targets.residual(spec, achieved, target), *_targets.errors(spec, achieved, target)],
        )
        out = function(parameters(T), parameters(T_t))
        residual = np.array(out[0]).ravel()
        errors = tuple(float(e) for e in out[1:])
    assert residual.shape == (_targets.RESIDUAL_SIZE[kind],)
    tol = tolerance(np.float64).value
    np.testing.assert_allclose(residual, expected_residual, rtol=tol, atol=tol)
    np.testing.assert_allclose(errors, expected_errors, rtol=tol, atol=tol)


def test_target_refusals_by_message_and_target_parameters() -> None:
    """Bad targets are refused with the whole message (what was given, what is expected);
    good ones resolve to their kind, link, unit axis and weight, carried as SE3 parameters
    (a Position with the identity rotation, an Orientation with zero translation)."""
    matrix = SPRAY_FK(np.array([0.3, -1.1, 1.2, -0.4, 0.9, 0.2]), "ee_link")
    position, orientation = (
        _position(SPRAY, "ee_link", matrix),
        _orientation(SPRAY, "ee_link", matrix),
    )
    pose = _pose(SPRAY, "ee_link", matrix)
    twist = gs.Twist(gs.TwistCoordinatesSemantics("e", "E", "B", "b"), np.zeros(6))
    refusals: list[tuple[Callable[[], Any], type, str]] = [
        (
            lambda: _targets.resolve_targets(SPRAY, []),
            ValueError,
            "targets is an empty sequence; give at least one target",
        ),
        (
            lambda: _targets.resolve_targets(SPRAY, twist),
            TypeError,
            f"a target must be a {_targets.TARGET_FORMS} with the semantics of a link of the "
            "model (e.g. gs.Pose Pose((e,[e])|E,(b,[b])|B,[b])), got Twist",
        ),
        (
            lambda: _targets.resolve_targets(SPRAY, [position, pose, position]),
            ValueError,
            "two targets of the same kind on the same link: [('ee_link', 'position'), "
            "('ee_link', 'pose'), ('ee_link', 'position')]",
        ),
        (
            lambda: solvers.AxisTarget(position),  # type: ignore[arg-type]
            TypeError,
            "AxisTarget.pose must be a gs.Pose, got Position",
        ),
        (
            lambda: solvers.Weighted(solvers.Weighted(position, 2.0), 2.0),
            TypeError,
            "Weighted(Weighted(...)): give one weight",
        ),
    ]
    for axis in [(0.0, 0.0, 0.0), (0.0, 0.0, 1e-10), (0.0, np.inf, 1.0), (1.0, 0.0)]:
        refusals.append(
            (
                lambda axis=axis: solvers.AxisTarget(pose, axis),  # type: ignore[misc]
                ValueError,
                f"AxisTarget.axis must be a finite non-zero 3-vector, got {axis!r}",
            )
        )
    for weight in [True, "2", 0.0, -1.0, np.inf, np.nan]:
        refusals.append(
            (
                lambda weight=weight: solvers.Weighted(position, weight),  # type: ignore[misc]
                ValueError,
                f"Weighted.weight must be a finite number > 0, got {weight!r}",
            )
        )
    for make, error, message in refusals:
        with pytest.raises(error) as info:
            make()
        assert str(info.value) == message
    axis = solvers.AxisTarget(pose, (0.0, 1e-8, 0.0))
    weighted = solvers.Weighted(orientation, np.float32(2.0))
    assert axis.axis == (0.0, 1.0, 0.0) and solvers.AxisTarget(pose).axis == (0.0, 0.0, 1.0)
    assert type(weighted.weight) is float and weighted.weight == 2.0
    specs, parameters = _targets.resolve_targets(SPRAY, [position, weighted, axis])
    assert specs == (
        _targets.TargetSpec("position", "ee_link", None, 1.0),
        _targets.TargetSpec("orientation", "ee_link", None, 2.0),
        _targets.TargetSpec("axis", "ee_link", (0.0, 1.0, 0.0), 1.0),
    )
    wxyz = np.roll(pin.Quaternion(matrix[:3, :3]).coeffs(), 1)
    wxyz *= np.sign(np.asarray(pose.coordinates.parameters())[0] * wxyz[0])  # one sign of q
    expected = [
        np.concatenate([[1.0, 0.0, 0.0, 0.0], matrix[:3, 3]]),
        np.concatenate([wxyz, np.zeros(3)]),
        np.concatenate([wxyz, matrix[:3, 3]]),
    ]
    tol = tolerance(np.float64).value
    for got, want in zip(parameters, expected, strict=True):
        np.testing.assert_allclose(np.asarray(got), want, rtol=tol, atol=tol)


def test_problem_checks_by_message() -> None:
    """``make_problem``, ``check_start``, ``check_target_values``, ``locked_values`` and
    ``rest_values`` refuse with the whole message (what is wrong, what was expected) and
    otherwise give the documented values."""
    from solvers._options import IKOptions
    from solvers._problem import (
        check_start,
        check_target_values,
        locked_values,
        make_problem,
        rest_values,
    )

    q = np.array([0.3, -1.1, 1.2, -0.4, 0.9, 0.2])
    matrix = SPRAY_FK(q, "ee_link")
    position = _position(SPRAY, "ee_link", np.broadcast_to(matrix, (2, 4, 4)))
    orientation = _orientation(SPRAY, "ee_link", np.broadcast_to(matrix, (3, 4, 4)))
    pose32 = _pose(SPRAY, "ee_link", matrix, jnp.float32)
    names = list(SPRAY.joint_names)
    refusals: list[tuple[Callable[[], Any], type, str]] = [
        (
            lambda: make_problem(object(), position),
            TypeError,
            "model must be a gs.KinematicChain or gs.KinematicTree (it has no 'links'), got object",
        ),
        (
            lambda: make_problem(SPRAY, [position, orientation]),
            ValueError,
            "the targets' batch shapes [(2,), (3,)] do not broadcast",
        ),
        (
            lambda: make_problem(SPRAY, [position[0], pose32]),
            ValueError,
            "the targets have different dtypes ['float32', 'float64']",
        ),
        (
            lambda: check_start(SPRAY, np.zeros((3, 6)), (2,)),
            ValueError,
            f"q0 must have shape (6,) or (*batch, 6) with batch (2,) (joints {names}), got (3, 6)",
        ),
        (
            lambda: check_start(SPRAY, np.zeros(5), (), "seed"),
            ValueError,
            f"seed must have shape (6,) or (*batch, 6) with batch () (joints {names}), got (5,)",
        ),
        (
            lambda: locked_values(SPRAY, IKOptions(locked_joints={"elbow": 0.0, "b": 1.0})),
            ValueError,
            f"locked_joints names ['b', 'elbow'], not joints of the model; joints: {names}",
        ),
        (
            lambda: locked_values(
                SPRAY, IKOptions(locked_joints={"elbow_joint": 7.0, "wrist_1_joint": -7.0})
            ),
            ValueError,
            "locked_joints values outside the joint limits for ['elbow_joint', 'wrist_1_joint']",
        ),
        (
            lambda: rest_values(SPRAY, IKOptions(rest=np.zeros(5))),
            ValueError,
            "rest must have shape (6,), got (5,)",
        ),
    ]
    for make, error, message in refusals:
        with pytest.raises(error) as info:
            make()
        assert str(info.value) == message
    bad = np.array(position.coordinates)
    bad[1, 2] = np.nan
    # Built under jit, where values are not checked, a relation can hold the NaN.
    with_nan = jax.jit(lambda c: gs.Position(position.semantics, c))(bad)
    problem = make_problem(SPRAY, [with_nan, orientation[:1]])
    with pytest.raises(ValueError) as info:
        check_target_values(problem)
    assert str(info.value) == (
        "target 0 (batch index (1,)) holds non-finite coordinates (NaN or inf); IK needs finite "
        "targets"
    )
    # The values: broadcast batch, one (*batch, n, 7) parameter array, the start defaults.
    problem = make_problem(SPRAY, [position, orientation[:1]])
    assert (problem.batch, problem.parameters.shape, problem.dtype) == ((2,), (2, 2, 7), np.float64)
    np.testing.assert_array_equal(problem.parameters[:, 0, 4:], np.asarray(position.coordinates))
    check_target_values(problem)
    assert make_problem(SPRAY, position).parameters.shape == (2, 1, 7)
    start = check_start(SPRAY, None, (2,))
    assert start.dtype == np.float32
    np.testing.assert_array_equal(start, np.zeros(6))  # the middle of +-2 pi
    np.testing.assert_array_equal(check_start(SPRAY, np.ones((2, 6)), (2,)), np.ones((2, 6)))
    mask, values = locked_values(SPRAY, IKOptions(locked_joints={"elbow_joint": 0.5}))
    assert mask == (False, False, True, False, False, False)
    np.testing.assert_array_equal(values, [0.0, 0.0, 0.5, 0.0, 0.0, 0.0])
    assert locked_values(SPRAY, IKOptions())[0] == (False,) * 6
    assert rest_values(SPRAY, IKOptions()) is None
    np.testing.assert_array_equal(rest_values(SPRAY, IKOptions(rest=np.ones(6))), np.ones(6))


def test_joint_limits_center_apply_and_inward() -> None:
    """The middle of each range (0 where a limit is infinite); ``apply`` wraps angles by whole
    turns towards it, then clips (a prismatic joint is only clipped); ``inward`` rounds float32
    limits into the float64 range."""
    from solvers._problem import JointLimits

    limits = JointLimits(
        lower=np.array([0.1, -np.inf, -1.0, 0.7]),
        upper=np.array([0.3, np.inf, 3.0, 0.9]),
        angular=np.array([True, True, False, False]),
    )
    np.testing.assert_allclose(
        limits.center, [0.2, 0.0, 1.0, 0.8], rtol=tolerance(np.float64).value
    )
    q = jnp.asarray([0.2 + 2 * np.pi, 0.5 - 4 * np.pi, 5.0, 0.2 + 2 * np.pi])
    expected = [0.2, 0.5, 3.0, 0.9]
    np.testing.assert_allclose(
        np.asarray(limits.apply(q)), expected, atol=tolerance(np.float64).value
    )
    lower, upper = limits.inward(np.float32)
    assert lower.dtype == upper.dtype == np.float32
    assert np.all(lower.astype(np.float64) >= limits.lower)
    assert np.all(upper.astype(np.float64) <= limits.upper)
    # float32(0.1) is above 0.1: kept; float32(0.3) is above 0.3: one float32 step down.
    assert lower[0] == np.float32(0.1) and upper[0] == np.float32(0.29999998)
    assert float(upper[0]) < 0.3 < float(np.float32(0.3))
    np.testing.assert_array_equal(lower[1:3], [-np.inf, -1.0])
    np.testing.assert_array_equal(upper[1:3], [np.inf, 3.0])
    # float32(0.7) is below 0.7: one step up; float32(0.9) is below 0.9: kept.
    assert lower[3] == np.nextafter(np.float32(0.7), np.float32(1.0)) and upper[3] == np.float32(
        0.9
    )
    assert float(np.float32(0.7)) < 0.7 < float(lower[3]) and float(upper[3]) < 0.9


def test_target_weights_below_one_and_the_example_link_of_a_tree() -> None:
    """Any finite weight above 0 is a weight (0.5 and 1 too); a tree, which has no tip, takes
    its last link as the example of the refusal message."""
    from urdf_cases import BRANCHING_TREE

    position = _position(SPRAY, "ee_link", SPRAY_FK(np.zeros(6), "ee_link"))
    for weight in (0.5, 1.0, 1e-3):
        assert solvers.Weighted(position, weight).weight == weight
    tree = gs.KinematicTree.from_urdf(BRANCHING_TREE)
    assert tree.links[-1] == "right_hand"
    twist = gs.Twist(gs.TwistCoordinatesSemantics("e", "E", "B", "b"), np.zeros(6))
    with pytest.raises(TypeError) as info:
        _targets.resolve_targets(tree, twist)
    assert str(info.value) == (
        f"a target must be a {_targets.TARGET_FORMS} with the semantics of a link of the model "
        "(e.g. gs.Pose Pose((right_hand,[right_hand])|right_hand,(world,[world])|world,[world])), "
        "got Twist"
    )


def test_axis_targets_in_float32_and_their_stored_axis() -> None:
    """An axis target's residual and errors keep float32 (x64 on: no float64 axis promotes
    them); the stored axis is a float64 unit vector whatever the dtype given (a float32 axis is
    normalised in float64), and a norm of 1e-9 is still a direction."""
    matrix = SPRAY_FK(np.array([0.3, -1.1, 1.2, -0.4, 0.9, 0.2]), "ee_link")
    pose = _pose(SPRAY, "ee_link", matrix)
    given = np.array([0.0, 0.6, 0.8], np.float32)
    axis = solvers.AxisTarget(pose, given).axis  # type: ignore[arg-type]
    assert all(type(c) is float for c in axis)
    assert abs(math.hypot(*axis) - 1.0) <= tolerance(np.float64).value
    np.testing.assert_allclose(
        axis, given / np.linalg.norm(given.astype(np.float64)), rtol=tolerance(np.float64).value
    )
    assert solvers.AxisTarget(pose, (0.0, 0.0, 1e-9)).axis == (0.0, 0.0, 1.0)
    spec = _targets.TargetSpec("axis", "ee_link", axis, 1.0)

    def residual_and_errors(a: jax.Array, b: jax.Array) -> tuple[Any, ...]:
        achieved, target = gs.SE3.from_parameters(a), gs.SE3.from_parameters(b)
        return (
            _targets.residual(spec, achieved, target),
            *_targets.errors(spec, achieved, target),
        )

    out = jax.jit(residual_and_errors)(
        jnp.asarray([0.5, 0.5, -0.5, 0.5, 0.1, 0.2, 0.3], jnp.float32),
        jnp.asarray([0.6, 0.0, 0.8, 0.0, -0.1, 0.0, 0.4], jnp.float32),
    )
    assert [x.dtype for x in out] == [jnp.float32] * 3


def test_unconstrained_errors_are_zero_where_the_link_sits_on_an_axis() -> None:
    """An Orientation target's position error and a Position target's rotation error are 0,
    also for a link whose x coordinate is exactly 0 (the zero is not made from a division)."""
    orientation = _targets.TargetSpec("orientation", "ee_link", None, 1.0)
    position = _targets.TargetSpec("position", "ee_link", None, 1.0)

    def unconstrained(a: jax.Array, b: jax.Array) -> tuple[Any, Any]:
        achieved, target = gs.SE3.from_parameters(a), gs.SE3.from_parameters(b)
        return (
            _targets.errors(orientation, achieved, target)[0],
            _targets.errors(position, achieved, target)[1],
        )

    errors = jax.jit(unconstrained)(
        jnp.asarray([0.5, 0.5, -0.5, 0.5, 0.0, 0.2, 0.3]),
        jnp.asarray([0.6, 0.0, 0.8, 0.0, 0.0, 0.0, 0.4]),
    )
    assert [float(e) for e in errors] == [0.0, 0.0]


def test_joints_may_be_locked_at_their_limits() -> None:
    """A locked value equal to the joint's lower or upper limit is within the limits."""
    from solvers._options import IKOptions
    from solvers._problem import locked_values

    at_limits = {"elbow_joint": float(SPRAY.upper[2]), "wrist_1_joint": float(SPRAY.lower[3])}
    mask, values = locked_values(SPRAY, IKOptions(locked_joints=at_limits))
    assert mask == (False, False, True, True, False, False)
    np.testing.assert_array_equal(values[2:4], [SPRAY.upper[2], SPRAY.lower[3]])


def test_build_solution_tolerances_are_inclusive_and_its_dtypes_documented() -> None:
    """An error equal to its tolerance is within it (one float step less is not), for the
    position and the rotation separately; ``q`` takes the targets' dtype and ``iterations`` is
    int32 (x64 on); the "nothing locked" values are a read-only cached array."""
    from solvers._options import IKOptions
    from solvers._problem import build_solution, locked_values, make_problem

    q = np.array([0.3, -1.1, 1.2, -0.4, 0.9, 0.2])
    achieved = SPRAY.pose(q)
    offset = gs.SE3.exp(np.array([0.0, 0.0, 1e-3, 0.0, 1e-2, 0.0]))
    problem = make_problem(SPRAY, gs.Pose(achieved.semantics, achieved.coordinates @ offset))
    typed = build_solution(problem, q.astype(np.float32), 3, (1.0, 1.0))
    assert (typed.q.dtype, typed.iterations.dtype) == (np.float64, np.int32)
    assert int(typed.iterations) == 3
    first = build_solution(problem, q, 0, (1.0, 1.0))
    position, rotation = float(first.position_error), float(first.rotation_error)
    for tolerances, converged in (
        ((position, rotation), True),
        ((np.nextafter(position, 0.0), rotation), False),
        ((position, np.nextafter(rotation, 0.0)), False),
    ):
        assert bool(build_solution(problem, q, 0, tolerances).converged) is converged, tolerances
    assert not locked_values(SPRAY, IKOptions())[1].flags.writeable


def test_check_start_of_a_traced_q0() -> None:
    """Under ``jit`` ``q0`` is checked by its shape only: a ``(*batch, dof)`` tracer passes, a
    wrong shape is refused with the message of a concrete one."""
    from solvers._problem import check_start

    names = list(SPRAY.joint_names)
    assert jax.jit(lambda q: check_start(SPRAY, q, (2,)))(jnp.ones((2, 6))).shape == (2, 6)
    with pytest.raises(ValueError) as info:
        jax.jit(lambda q: check_start(SPRAY, q, (2,)))(jnp.ones((3, 6)))
    assert str(info.value) == (
        f"q0 must have shape (6,) or (*batch, 6) with batch (2,) (joints {names}), got (3, 6)"
    )


def _straight_chain(links: int) -> gs.KinematicChain:
    """A chain ``l0 .. l{links-1}`` of revolute joints ``j0 ..``, labels the link names."""
    declared = "".join(f'<link name="l{i}"/>' for i in range(links))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        '<origin xyz="0 0 0.1"/><limit lower="-1" upper="1"/></joint>'
        for i in range(links - 1)
    )
    return gs.KinematicChain.from_urdf(f'<robot name="r">{declared}{joints}</robot>')


@pytest.mark.parametrize("links", [12, 13])
def test_target_on_no_link_names_the_closest_link_and_at_most_12_forms(links: int) -> None:
    """A target whose point is an inner link but whose reference is wrong is compared with
    that link (not the tip), and the message lists the forms of the first 12 links, then how
    many more there are."""
    chain = _straight_chain(links)
    bad = gs.Position(gs.PositionCoordinatesSemantics("l5", "l5", "l1", "l1", "l1"), np.zeros(3))
    with pytest.raises(gs.SemanticError) as info:
        _targets.resolve_targets(chain, bad)
    forms = "; ".join(f"Position(l{i}|l{i},l0|l0,[l0])" for i in range(12))
    more = f" (and {links - 12} more links)" if links > 12 else ""
    got = "Position(l5|l5,l1|l1,[l1])"
    assert str(info.value) == (
        f"Interface check of {got} against expected Position(l5|l5,l0|l0,[l0]) is NOK since:\n"
        f"* The ref_point of {got} is 'l1', expected 'l0'\n"
        f"* The ref_body of {got} is 'l1', expected 'l0'\n"
        f"* The coordinate_frame of {got} is 'l1', expected 'l0'\n"
        "* An IK target must be a Position of a link of the model w.r.t. its base 'l0', in the "
        f"base frame: one of {forms}{more}"
    )


def test_position_target_parameters_with_zero_coordinates() -> None:
    """A Position target is carried as ``(1, 0, 0, 0, t)`` exactly, zeros in ``t`` included."""
    chain = _straight_chain(3)
    semantics = gs.PositionCoordinatesSemantics("l2", "l2", "l0", "l0", "l0")
    target = gs.Position(semantics, np.array([0.0, 0.3, 0.0]))
    (spec,), (parameters,) = _targets.resolve_targets(chain, target)
    assert spec == _targets.TargetSpec("position", "l2", None, 1.0)
    np.testing.assert_array_equal(np.asarray(parameters), [1.0, 0.0, 0.0, 0.0, 0.0, 0.3, 0.0])


def test_problem_of_batch_sharded_targets_stays_on_device() -> None:
    """Targets whose batch is sharded (a one-device mesh here) are checked and stacked on the
    device: the parameters stay a JAX array (NumPy targets give NumPy parameters), and a NaN is
    reported with its full batch index."""
    from jax.sharding import Mesh, NamedSharding, PartitionSpec

    from solvers._problem import Problem, check_target_values, make_problem

    sharding = NamedSharding(Mesh(np.array(jax.devices()[:1]), ("b",)), PartitionSpec("b"))
    semantics = SPRAY.pose_semantics("ee_link")
    position_semantics = gs.PositionCoordinatesSemantics(
        semantics.point, semantics.body, semantics.ref_point, semantics.ref_body, "b"
    )
    coordinates = np.tile([0.1, 0.2, 0.3], (2, 2, 1))
    sharded = gs.Position(position_semantics, jax.device_put(coordinates, sharding))
    problem = make_problem(SPRAY, sharded)
    assert isinstance(problem.parameters, jax.Array) and problem.parameters.shape == (2, 2, 1, 7)
    check_target_values(problem)
    plain = make_problem(SPRAY, gs.Position(position_semantics, coordinates))
    assert isinstance(plain.parameters, np.ndarray)
    # Two targets are stacked where they are: by JAX when sharded, else in NumPy.
    wrist = SPRAY.pose_semantics("wrist_2_link")
    wrist_semantics = gs.PositionCoordinatesSemantics(
        wrist.point, wrist.body, wrist.ref_point, wrist.ref_body, "b"
    )
    pair = make_problem(
        SPRAY, [sharded, gs.Position(wrist_semantics, jax.device_put(coordinates, sharding))]
    )
    assert isinstance(pair.parameters, jax.Array) and pair.parameters.shape == (2, 2, 2, 7)
    plain_pair = make_problem(
        SPRAY,
        [gs.Position(position_semantics, coordinates), gs.Position(wrist_semantics, coordinates)],
    )
    assert isinstance(plain_pair.parameters, np.ndarray)
    with_nan = np.array(plain.parameters)
    with_nan[1, 0, 0, 5] = np.nan
    bad = Problem(SPRAY, problem.specs, jax.device_put(with_nan, sharding), (2, 2), np.float64)
    with pytest.raises(ValueError) as info:
        check_target_values(bad)
    assert str(info.value) == (
        "target 0 (batch index (1, 0)) holds non-finite coordinates (NaN or inf); IK needs "
        "finite targets"
    )


def test_ik_solution_pickles_its_poses_and_none_fields() -> None:
    """A solution (here packaged by ``build_solution``) pickles and deep-copies with every
    target's pose, and with the per-target fields None when they are (their default)."""
    from solvers._problem import build_solution, make_problem

    q = np.array([0.3, -1.1, 1.2, -0.4, 0.9, 0.2])
    solution = build_solution(make_problem(SPRAY, SPRAY.pose(q)), q, 0, (1.0, 1.0))
    bare = dataclasses.replace(solution, target_position_errors=None, target_rotation_errors=None)
    for clone in (pickle.loads(pickle.dumps(bare)), copy.deepcopy(bare)):
        assert clone.target_position_errors is None and clone.target_rotation_errors is None
        assert len(clone.poses) == 1 and clone.poses[0].semantics == solution.poses[0].semantics
        np.testing.assert_array_equal(
            np.asarray(clone.poses[0].coordinates.parameters()),
            np.asarray(solution.poses[0].coordinates.parameters()),
        )
