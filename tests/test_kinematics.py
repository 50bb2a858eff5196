"""Kinematic chains against pinocchio, on the same URDF files, and the paper's scene.

Oracle: pinocchio's ``framesForwardKinematics`` (link poses) and ``computeFrameJacobian(...,
LOCAL_WORLD_ALIGNED)`` (twist of the link frame's origin, in world-aligned coordinates), both
re-expressed relative to the chain's base. Every case of ``urdf_cases.CASES`` is checked: the
shipped robot, fixed joints mid-chain with prismatic joints and rpy origins, a chain taken
through a branching tree, continuous joints. Tolerances come from ``_tolerances.TOL`` only.
"""

import subprocess
import sys
from pathlib import Path
from typing import Any

import casadi
import chex
import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest
from _tolerances import Tolerance, tolerance
from urdf_cases import (
    CASES,
    EXPECTED_LIMITS,
    PAPER_POSE_E_B_ROTATION,
    PAPER_POSE_E_B_TRANSLATION,
    SPRAY_ROBOT_PAPER_POSE_SOLUTIONS,
    UrdfCase,
    pinocchio_configuration,
)

import geosem_jax as gs
from geosem_jax import _scene
from geosem_jax.kinematics import JointJacobian, KinematicChain, _model
from geosem_jax.kinematics._joints import JOINT_TYPES, SNAP, snap
from geosem_jax.kinematics._urdf import parse_urdf

F64 = tolerance(np.float64)
N_CONFIGS = 6
SCENE_LABELS = {"base_link": ("b", "B"), "ee_link": ("e", "E")}
EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "batched_kinematics.py"


def _chain(name: str, labels: Any = None) -> KinematicChain:
    case = CASES[name]
    return KinematicChain.from_urdf(case.xml, case.base, case.tip, labels)


def _configurations(chain: KinematicChain, rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` configurations within the limits (continuous joints in ``[-pi, pi]``)."""
    lower = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
    upper = np.where(np.isfinite(chain.upper), chain.upper, np.pi)
    return rng.uniform(lower, upper, size=(n, chain.dof))


def _pinocchio(
    case: UrdfCase, chain: KinematicChain, q: np.ndarray
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Pinocchio's ``T_base_link`` ``(n, 4, 4)`` and Jacobians ``(n, 6, dof)`` for every link."""
    model = pin.buildModelFromXML(case.xml)
    data = model.createData()
    columns = [model.idx_vs[model.getJointId(name)] for name in chain.joint_names]
    poses: dict[str, list[np.ndarray]] = {link: [] for link in chain.links}
    jacobians: dict[str, list[np.ndarray]] = {link: [] for link in chain.links}
    for sample in q:
        q_pin = pinocchio_configuration(model, dict(zip(chain.joint_names, sample, strict=True)))
        pin.framesForwardKinematics(model, data, q_pin)
        base = data.oMf[model.getFrameId(chain.base)].homogeneous
        base_inv = np.linalg.inv(base)
        rotation = base[:3, :3].T  # world-aligned -> base-frame coordinates
        for link in chain.links:
            frame_id = model.getFrameId(link)
            poses[link].append(base_inv @ data.oMf[frame_id].homogeneous)
            j = pin.computeFrameJacobian(model, data, q_pin, frame_id, pin.LOCAL_WORLD_ALIGNED)
            j = j[:, columns]
            jacobians[link].append(np.vstack([rotation @ j[:3], rotation @ j[3:]]))
    return (
        {link: np.stack(v) for link, v in poses.items()},
        {link: np.stack(v) for link, v in jacobians.items()},
    )


def _matrix(pose: gs.Pose) -> np.ndarray:
    return np.asarray(pose.coordinates.as_matrix())


def _close(actual: Any, expected: Any, tol: float) -> None:
    np.testing.assert_allclose(np.asarray(actual), np.asarray(expected), atol=tol, rtol=tol)


@pytest.fixture(params=sorted(CASES))
def case_name(request: pytest.FixtureRequest) -> str:
    return request.param


# ---------------------------------------------------------------------------------------------
# Structure
# ---------------------------------------------------------------------------------------------


def test_chain_structure(case_name: str) -> None:
    case = CASES[case_name]
    chain = _chain(case_name)
    assert chain.joint_names == case.moving_joint_names
    assert chain.dof == len(case.moving_joint_names)
    model = parse_urdf(case.xml)
    children = tuple(model.joint(name).child for name in case.chain_joint_names)
    assert chain.links == (chain.base, *children)
    assert chain.base == (case.base or model.root) and chain.tip == children[-1]
    assert len(chain.joint_types) == chain.dof
    assert set(chain.joint_types) <= {"revolute", "continuous", "prismatic"}
    for array in (chain.lower, chain.upper):
        assert array.dtype == np.float64 and array.shape == (chain.dof,)
        assert not array.flags.writeable
    for joint, (lower, upper) in EXPECTED_LIMITS.get(case_name, {}).items():
        if joint in chain.joint_names:
            i = chain.joint_names.index(joint)
            assert (chain.lower[i], chain.upper[i]) == (lower, upper)


def test_continuous_joints_have_infinite_limits() -> None:
    chain = _chain("continuous_chain")
    assert chain.joint_types == ("continuous", "revolute", "continuous")
    assert np.all(np.isinf(chain.lower[[0, 2]])) and np.all(np.isinf(chain.upper[[0, 2]]))


# ---------------------------------------------------------------------------------------------
# Against pinocchio (float64)
# ---------------------------------------------------------------------------------------------


@pytest.mark.usefixtures("x64")
def test_link_poses_and_jacobians_match_pinocchio(case_name: str, rng: np.random.Generator) -> None:
    chain = _chain(case_name)
    q = _configurations(chain, rng, N_CONFIGS)
    expected_poses, expected_jacobians = _pinocchio(CASES[case_name], chain, q)
    poses = chain.forward_kinematics(q)
    assert tuple(poses) == chain.links
    for link in chain.links:
        assert poses[link].coordinates.dtype == jnp.float64
        _close(_matrix(poses[link]), expected_poses[link], F64.oracle)
        _close(_matrix(chain.pose(q, link)), expected_poses[link], F64.oracle)
        jacobian = chain.jacobian(q, link)
        chex.assert_shape(jacobian.matrix, (N_CONFIGS, 6, chain.dof))
        _close(jacobian.matrix, expected_jacobians[link], F64.oracle)


@pytest.mark.usefixtures("x64")
def test_vectorised_evaluation_matches_pinocchio(
    rng: np.random.Generator, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The vectorised kernel (used above ``UNROLL_MAX_JOINTS`` moving joints), forced on the
    chain with revolute, prismatic and fixed joints: its one formula for every joint type,
    ``a cos(v/2) + b sin(v/2)`` and ``t0 + v d``, needs the unused constants of each type to
    be exact zeros."""
    monkeypatch.setattr(_model, "UNROLL_MAX_JOINTS", -1)
    monkeypatch.setattr(_model, "FULL_TREE_KERNEL", "vectorized")
    name = "prismatic_fixed_chain"
    chain = _chain(name)
    q = _configurations(chain, rng, 2)
    expected_poses, _ = _pinocchio(CASES[name], chain, q)
    poses = chain.forward_kinematics(q)
    for link in chain.links:
        _close(_matrix(poses[link]), expected_poses[link], F64.oracle)


def test_snap_rounds_only_round_off_near_zero_and_plus_minus_one() -> None:
    """Folding rounds float64 round-off (up to and including ``SNAP``) near ``0`` and ``+-1``
    to the exact value and leaves every other value as it is."""
    tiny = SNAP / 10
    cases = {
        tiny: 0.0,
        -tiny: 0.0,
        SNAP: 0.0,
        1.0 - tiny: 1.0,
        -1.0 + tiny: -1.0,
        10 * SNAP: 10 * SNAP,
        2.0 - tiny: 2.0 - tiny,
        -2.0 + tiny: -2.0 + tiny,
        0.5: 0.5,
    }
    for value, expected in cases.items():
        assert snap(value) == expected, (value, snap(value), expected)


def test_joint_type_columns_written_by_hand() -> None:
    """The Jacobian column of each joint type: ``(axis x (point - origin), axis)`` for an
    angle, ``(axis, 0)`` for a prismatic joint, zero for a fixed joint."""
    axis, origin, point = (0.0, 0.6, 0.8), (1.0, -2.0, 0.5), (0.5, 1.0, 2.0)
    lever = np.subtract(point, origin)
    angular = (*np.cross(axis, lever), *axis)
    expected = {
        "revolute": angular,
        "continuous": angular,
        "prismatic": (*axis, 0.0, 0.0, 0.0),
        "fixed": (0.0,) * 6,
    }
    assert set(expected) == {name for name, kind in JOINT_TYPES.items() if kind.nv <= 1}
    for name, column in expected.items():
        np.testing.assert_allclose(
            JOINT_TYPES[name].column(axis, origin, point), column, atol=1e-15
        )


@pytest.mark.usefixtures("x64")
def test_base_pose_is_identity_and_its_jacobian_zero(case_name: str) -> None:
    chain = _chain(case_name)
    q = np.full((2, chain.dof), 0.3)
    _close(_matrix(chain.pose(q, chain.base)), np.broadcast_to(np.eye(4), (2, 4, 4)), 0.0)
    _close(chain.jacobian(q, chain.base).matrix, np.zeros((2, 6, chain.dof)), 0.0)


# ---------------------------------------------------------------------------------------------
# Batching and transformations
# ---------------------------------------------------------------------------------------------


@pytest.mark.usefixtures("x64")
def test_batched_equals_per_sample(rng: np.random.Generator) -> None:
    chain = _chain("prismatic_fixed_chain")
    q = _configurations(chain, rng, 6).reshape(2, 3, chain.dof)
    batched = chain.forward_kinematics(q)
    jacobian = chain.jacobian(q).matrix
    chex.assert_shape(jacobian, (2, 3, 6, chain.dof))
    for i in range(2):
        for j in range(3):
            poses, jacobian_ij = chain.forward_kinematics(q[i, j]), chain.jacobian(q[i, j]).matrix
            for link in chain.links:
                assert poses[link].batch_axes == ()
                _close(_matrix(batched[link])[i, j], _matrix(poses[link]), F64.jit)
            _close(jacobian[i, j], jacobian_ij, F64.jit)


@pytest.mark.usefixtures("x64")
def test_jit_and_vmap_equal_eager(case_name: str, rng: np.random.Generator) -> None:
    chain = _chain(case_name)
    q = jnp.asarray(_configurations(chain, rng, N_CONFIGS))

    @jax.jit
    def transformed(q: jax.Array) -> tuple[Any, ...]:
        return chain.pose(q), jax.vmap(chain.pose)(q), chain.forward_kinematics(q)

    pose, vmapped, fk = transformed(q)
    eager = chain.pose(q)
    for result in (pose, vmapped):
        assert result.semantics == eager.semantics
        _close(_matrix(result), _matrix(eager), F64.jit)
    for link, expected in chain.forward_kinematics(q).items():
        assert fk[link].semantics == expected.semantics
        _close(_matrix(fk[link]), _matrix(expected), F64.jit)


@pytest.mark.usefixtures("x64")
def test_jacobian_under_jit_and_vmap(rng: np.random.Generator) -> None:
    chain = _chain("prismatic_fixed_chain")
    q = jnp.asarray(_configurations(chain, rng, N_CONFIGS))
    jitted, vmapped = jax.jit(lambda q: (chain.jacobian(q), jax.vmap(chain.jacobian)(q)))(q)
    expected = chain.jacobian(q)
    for result in (jitted, vmapped):
        assert isinstance(result, JointJacobian)
        assert result.semantics == chain.twist_semantics()
        _close(result.matrix, expected.matrix, F64.jit)


@pytest.mark.usefixtures("x64")
def test_grad_of_position_is_the_jacobian_v_row(case_name: str, rng: np.random.Generator) -> None:
    chain = _chain(case_name)
    q = jnp.asarray(_configurations(chain, rng, 1)[0])

    def coordinate(q: jax.Array, k: int) -> jax.Array:
        return chain.pose(q).coordinates.translation()[k]

    grads = jax.jit(lambda q: [jax.grad(coordinate)(q, k) for k in range(3)])(q)
    jacobian = chain.jacobian(q).matrix
    for k in range(3):
        _close(grads[k], jacobian[k], F64.jacobian)


@pytest.mark.usefixtures("x64")
def test_jacobian_omega_rows_are_the_rotation_rate(rng: np.random.Generator) -> None:
    """``hat(omega) = dR/dt R^T`` for every joint column (an oracle-free check of the ω rows)."""
    chain = _chain("branching_tree")
    q = jnp.asarray(_configurations(chain, rng, 1)[0])
    rotation = chain.pose(q).coordinates.rotation().as_matrix()
    d_rotation = jax.jacfwd(lambda q: chain.pose(q).coordinates.rotation().as_matrix())(q)
    jacobian = chain.jacobian(q).matrix
    for i in range(chain.dof):
        omega_hat = d_rotation[..., i] @ rotation.T
        _close(gs.SO3.vee(omega_hat), jacobian[3:, i], F64.jacobian)


def test_float32_close_to_float64(dtype: np.dtype, rng: np.random.Generator) -> None:
    chain = _chain("spray_robot")
    q = _configurations(chain, rng, N_CONFIGS)
    pose = chain.pose(jnp.asarray(q, dtype))
    jacobian = chain.jacobian(jnp.asarray(q, dtype))
    assert pose.coordinates.dtype == dtype and jacobian.matrix.dtype == dtype
    with jax.enable_x64(True):
        reference = _matrix(chain.pose(q))
        reference_jacobian = np.asarray(chain.jacobian(q).matrix)
    tol = tolerance(dtype).oracle
    _close(_matrix(pose), reference, tol)
    _close(jacobian.matrix, reference_jacobian, tol)


def test_one_trace_per_batch_shape() -> None:
    chain = _chain("spray_robot")
    chex.clear_trace_counter()
    pose = jax.jit(chex.assert_max_traces(chain.pose, n=2))
    for shape in ((4, 6), (4, 6), (7, 6), (7, 6)):
        pose(jnp.ones(shape, jnp.float32) * shape[0])
    with pytest.raises(AssertionError):
        pose(jnp.ones((9, 6), jnp.float32))


def test_chain_passes_through_jit_as_an_argument() -> None:
    chain = _chain("continuous_chain")

    @jax.jit
    def tip(chain: KinematicChain, q: jax.Array) -> gs.Pose:
        return chain.pose(q)

    q = jnp.zeros((2, chain.dof))
    assert tip(chain, q).semantics == chain.pose_semantics()
    _close(_matrix(tip(chain, q)), _matrix(chain.pose(q)), tolerance(q.dtype).jit)


# ---------------------------------------------------------------------------------------------
# Semantics
# ---------------------------------------------------------------------------------------------


def test_semantics_with_default_labels() -> None:
    chain = _chain("spray_robot")
    q = jnp.zeros(6)
    assert str(chain.pose(q).semantics) == (
        "Pose((ee_link,[ee_link])|ee_link,(base_link,[base_link])|base_link,[base_link])"
    )
    assert str(chain.forward_kinematics(q)["shoulder_link"].semantics) == (
        "Pose((shoulder_link,[shoulder_link])|shoulder_link,"
        "(base_link,[base_link])|base_link,[base_link])"
    )
    jacobian = chain.jacobian(q)
    assert jacobian.semantics == gs.TwistCoordinatesSemantics(
        "ee_link", "ee_link", "base_link", "base_link"
    )
    twist = jacobian.twist(jnp.ones(6))
    assert isinstance(twist, gs.Twist)
    assert str(twist.semantics) == "Twist(ee_link|ee_link,base_link,[base_link])"


def test_semantics_with_scene_labels() -> None:
    chain = _chain("spray_robot", SCENE_LABELS)
    q = jnp.zeros(6)
    assert chain.labels["ee_link"] == ("e", "E")
    assert str(chain.pose(q).semantics) == "Pose((e,[e])|E,(b,[b])|B,[b])"
    assert chain.pose(q).semantics == gs.PoseCoordinatesSemantics("e", "e", "E", "b", "b", "B", "b")
    assert str(chain.forward_kinematics(q)["wrist_3_link"].semantics) == (
        "Pose((wrist_3_link,[wrist_3_link])|wrist_3_link,(b,[b])|B,[b])"
    )
    assert str(chain.jacobian(q).semantics) == "Twist(e|E,B,[b])"
    assert str(chain.jacobian(q).twist(jnp.ones(6)).semantics) == "Twist(e|E,B,[b])"
    # The chain's poses compose with the scene's by their semantics.
    o2_b = gs.compose(chain.pose(q), _scene.pose_o2_e(q.dtype))
    assert str(o2_b.semantics) == "Pose((o2,[o2])|O2,(b,[b])|B,[b])"
    with pytest.raises(gs.SemanticError):
        gs.compose(chain.pose(q), _scene.pose_o2_o1(q.dtype))


def test_twist_is_the_jacobian_times_qdot(rng: np.random.Generator) -> None:
    chain = _chain("prismatic_fixed_chain")
    q = jnp.asarray(_configurations(chain, rng, N_CONFIGS), jnp.float32)
    qdot = jnp.asarray(rng.normal(size=(N_CONFIGS, chain.dof)), jnp.float32)
    jacobian = chain.jacobian(q)
    twist = jacobian.twist(qdot)
    _close(
        twist.coordinates,
        np.einsum("nij,nj->ni", jacobian.matrix, qdot),
        tolerance(np.float32).value,
    )
    with pytest.raises(ValueError, match=r"\(\*batch, 4\)"):
        jacobian.twist(jnp.ones((N_CONFIGS, 5)))


# ---------------------------------------------------------------------------------------------
# CasADi
# ---------------------------------------------------------------------------------------------


@pytest.mark.usefixtures("x64")
def test_casadi_matches_jax(case_name: str, rng: np.random.Generator) -> None:
    chain = _chain(case_name)
    q_sym = casadi.SX.sym("q", chain.dof)
    configs = _configurations(chain, rng, 3)
    for link in chain.links:
        pose = chain.pose(q_sym, link)
        assert pose.semantics == chain.pose_semantics(link)
        assert all(isinstance(c, casadi.SX) for c in pose.coordinates.wxyz_components)
        fk = chain.casadi_function(link)
        translation = pose.coordinates.translation()
        d_translation = casadi.Function("dp", [q_sym], [casadi.jacobian(translation, q_sym)])
        jacobian_sym = chain.jacobian(q_sym, link)
        assert jacobian_sym.semantics == chain.twist_semantics(link)
        analytic = casadi.Function("J", [q_sym], [jacobian_sym.matrix])
        for q in configs:
            _close(np.array(fk(q)), _matrix(chain.pose(q, link)), F64.oracle)
            jacobian = np.asarray(chain.jacobian(q, link).matrix)
            _close(np.array(d_translation(q)), jacobian[:3], F64.oracle)
            _close(np.array(analytic(q)), jacobian, F64.oracle)


def test_casadi_function_signature() -> None:
    chain = _scene.spray_robot_chain()
    fk = chain.casadi_function()
    assert fk.name() == "fk" and fk.n_in() == 1 and fk.n_out() == 1
    assert fk.size_in(0) == (6, 1) and fk.size_out(0) == (4, 4)
    with pytest.raises(ValueError, match="6x1"):
        chain.pose(casadi.SX.sym("q", 5))


# ---------------------------------------------------------------------------------------------
# Errors
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("shape", [(), (5,), (7,), (3, 5), (6, 1)])
def test_bad_q_shape_raises(shape: tuple[int, ...]) -> None:
    chain = _chain("spray_robot")
    with pytest.raises(ValueError, match=r"\(\*batch, 6\)"):
        chain.pose(jnp.zeros(shape))
    with pytest.raises(ValueError, match=r"\(\*batch, 6\)"):
        jax.jit(chain.forward_kinematics)(jnp.zeros(shape))
    with pytest.raises(ValueError, match=r"\(\*batch, 6\)"):
        chain.jacobian(np.zeros(shape))


def test_non_finite_q_raises() -> None:
    chain = _chain("spray_robot")
    q = np.zeros((3, 6))
    q[1, 2] = np.nan
    with pytest.raises(ValueError, match="finite"):
        chain.pose(q)


def test_unknown_link_raises() -> None:
    chain = _chain("branching_tree")
    with pytest.raises(ValueError, match="'head' is not a link of the chain"):
        chain.pose(jnp.zeros(chain.dof), "head")


@pytest.mark.parametrize(
    ("labels", "match"),
    [
        ({"head": ("h", "H")}, "'head', which is not a link of the chain"),
        ({"nowhere": ("h", "H")}, "'nowhere', which is not a link of the chain"),
        ({"torso": ("t|x", "T")}, "invalid frame"),
        ({"torso": ("t", " T")}, "invalid body"),
        ({"torso": ("t", "")}, "invalid body"),
        ({"torso": ("t", 3)}, "invalid body"),
        ({"torso": "t"}, "pair"),
        ({"torso": ("t", "T", "x")}, "pair"),
        ({"torso": ("pelvis", "T")}, "same frame label 'pelvis'"),
        ({"torso": ("x", "T"), "right_hand": ("x", "H")}, "same frame label 'x'"),
    ],
)
def test_bad_labels_raise(labels: Any, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        _chain("branching_tree", labels)


def test_link_names_that_are_not_labels_need_labels() -> None:
    xml = CASES["continuous_chain"].xml.replace('"flange"', '"flange(1)"')
    with pytest.raises(ValueError, match=r"link name 'flange\(1\)' is not a valid label"):
        KinematicChain.from_urdf(xml)
    chain = KinematicChain.from_urdf(xml, labels={"flange(1)": ("f", "F")})
    assert str(chain.pose(jnp.zeros(3)).semantics) == "Pose((f,[f])|F,(base,[base])|base,[base])"


def test_chain_without_moving_joints() -> None:
    xml = (
        '<robot name="r"><link name="a"/><link name="b"/><joint name="f" type="fixed">'
        '<parent link="a"/><child link="b"/><origin xyz="1 2 3" rpy="0.1 0 0"/></joint></robot>'
    )
    chain = KinematicChain.from_urdf(xml)
    assert chain.dof == 0 and chain.joint_names == () and chain.links == ("a", "b")
    q = jnp.zeros((2, 0))
    expected = gs.SE3.from_rpy(0.1, 0.0, 0.0, jnp.asarray([1.0, 2.0, 3.0])).as_matrix()
    _close(_matrix(chain.pose(q)), np.broadcast_to(expected, (2, 4, 4)), tolerance(q.dtype).value)
    chex.assert_shape(chain.jacobian(q).matrix, (2, 6, 0))


# ---------------------------------------------------------------------------------------------
# The paper's scene
# ---------------------------------------------------------------------------------------------


def test_scene_poses_reproduce_the_paper(dtype: np.dtype, tol: Tolerance) -> None:
    o1_b, o2_e, o2_o1 = _scene.pose_o1_b(dtype), _scene.pose_o2_e(dtype), _scene.pose_o2_o1(dtype)
    assert str(o1_b.semantics) == "Pose((o1,[o1])|O1,(b,[b])|B,[b])"
    assert str(o2_e.semantics) == "Pose((o2,[o2])|O2,(e,[e])|E,[e])"
    assert str(o2_o1.semantics) == "Pose((o2,[o2])|O2,(o1,[o1])|O1,[o1])"
    assert o1_b.coordinates.dtype == dtype
    _close(_matrix(o2_o1)[:3, :3], PAPER_POSE_E_B_ROTATION, tol.value)
    e_b = gs.compose(gs.compose(o2_o1, o2_e.inverse()), o1_b)
    assert str(e_b.semantics) == "Pose((e,[e])|E,(b,[b])|B,[b])"
    expected = np.eye(4)
    expected[:3, :3] = PAPER_POSE_E_B_ROTATION
    expected[:3, 3] = PAPER_POSE_E_B_TRANSLATION
    _close(_matrix(e_b), expected, tol.value)


def test_scene_robot_reaches_the_paper_pose(tol: Tolerance, dtype: np.dtype) -> None:
    chain = _scene.spray_robot_chain()
    assert chain is _scene.spray_robot_chain()
    assert _scene.spray_robot_urdf_path().is_file()
    target = gs.compose(
        gs.compose(_scene.pose_o2_o1(dtype), _scene.pose_o2_e(dtype).inverse()),
        _scene.pose_o1_b(dtype),
    )
    poses = chain.pose(jnp.asarray(SPRAY_ROBOT_PAPER_POSE_SOLUTIONS, dtype))
    assert poses.semantics == target.semantics
    expected = np.broadcast_to(_matrix(target), (len(SPRAY_ROBOT_PAPER_POSE_SOLUTIONS), 4, 4))
    _close(_matrix(poses), expected, tol.oracle)


# ---------------------------------------------------------------------------------------------
# The example
# ---------------------------------------------------------------------------------------------


def test_batched_kinematics_example_runs() -> None:
    result = subprocess.run(
        [sys.executable, str(EXAMPLE), "--n", "1000", "--repeats", "2"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert "configurations/s" in result.stdout
    assert "Pose((e,[e])|E,(b,[b])|B,[b])" in result.stdout


@pytest.mark.usefixtures("x64")
def test_joint_jacobian_reads_as_its_matrix_and_maps_joint_rates_to_its_twist(
    rng: np.random.Generator,
) -> None:
    chain = _scene.spray_robot_chain()
    q = jnp.asarray(_configurations(chain, rng, 1)[0])
    jacobian = chain.jacobian(q)
    matrix = np.asarray(jacobian.matrix)
    assert jacobian.shape == (6, chain.dof) == matrix.shape and jacobian.ndim == 2
    np.testing.assert_array_equal(np.asarray(jacobian), matrix)
    np.testing.assert_array_equal(np.asarray(jacobian[:3]), matrix[:3])
    qdot = jnp.linspace(-1.0, 1.0, chain.dof)
    twist = jacobian @ qdot
    assert twist.semantics == jacobian.semantics == chain.twist_semantics()
    np.testing.assert_allclose(np.asarray(twist), matrix @ np.asarray(qdot), atol=1e-12)
