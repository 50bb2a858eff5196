"""Kinematic trees against pinocchio: joint order, FK of every link, Jacobians, mimic joints.

Oracle: pinocchio's URDF loader (``buildModelFromXML(xml, mimic=True)`` for mimic joints, and
``mimic=False`` with the mimic joints' values set by hand, whose Jacobian columns are then added
into the masters' by hand), ``framesForwardKinematics`` for the link poses and
``computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)`` for the Jacobians. Fixtures: the robots of
``robots.ROBOTS`` and random trees (``robots.random_tree``); every full-tree kernel of the
model (unrolled, level by level, vectorised) is checked.
"""

import copy
import math
import pickle
import re
from collections.abc import Mapping
from typing import Any

import casadi
import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest
import robots
from _tolerances import tolerance

import geosem_jax as gs
from geosem_jax.kinematics import _model

F64 = tolerance(np.float64)
N_CONFIGS = 4
RANDOM_SEEDS = tuple(range(5))


@pytest.fixture(params=["unrolled", "levels", "vectorized"])
def strategy(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> str:
    """Run the test with each full-tree kernel of the model (``levels``: the level-by-level
    kernel, links' paths unrolled; ``vectorized``: paths vectorised too)."""
    monkeypatch.setattr(_model, "FULL_TREE_KERNEL", request.param)
    if request.param == "unrolled":
        monkeypatch.setattr(_model, "UNROLL_MAX_JOINTS", 10**6)
    if request.param == "vectorized":
        monkeypatch.setattr(_model, "UNROLL_MAX_JOINTS", -1)
    return str(request.param)


def _configurations(tree: Any, rng: np.random.Generator, n: int) -> np.ndarray:
    lower = np.where(np.isfinite(tree.lower), tree.lower, -np.pi)
    upper = np.where(np.isfinite(tree.upper), tree.upper, np.pi)
    return rng.uniform(lower, upper, size=(n, tree.dof))


def _joint_values(tree: gs.KinematicTree, q: np.ndarray) -> dict[str, float]:
    """Every moving joint's value (mimic joints from their masters), by name."""
    values = dict(zip(tree.joint_names, map(float, q), strict=True))
    for joint, (master, multiplier, offset) in tree.mimic.items():
        values[joint] = multiplier * values[master] + offset
    return values


def _pin_q(model: Any, values: dict[str, float]) -> np.ndarray:
    q = np.zeros(model.nq)
    for joint_id in range(1, model.njoints):
        index, size = model.idx_qs[joint_id], model.nqs[joint_id]
        value = values[model.names[joint_id]]
        if size == 1:
            q[index] = value
        elif size == 2:
            q[index : index + 2] = (math.cos(value), math.sin(value))
    return q


def pinocchio_oracle(
    xml: str, tree: gs.KinematicTree, q: np.ndarray, links: tuple[str, ...], mimic: bool
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Pinocchio's ``T_root_link`` ``(n, 4, 4)`` and Jacobians ``(n, 6, dof)`` of ``links``."""
    model = pin.buildModelFromXML(xml, mimic=mimic)
    data = model.createData()
    poses: dict[str, list[np.ndarray]] = {link: [] for link in links}
    jacobians: dict[str, list[np.ndarray]] = {link: [] for link in links}
    for sample in q:
        values = _joint_values(tree, sample)
        q_pin = _pin_q(model, values) if not mimic else _pin_q_independent(model, values)
        pin.framesForwardKinematics(model, data, q_pin)
        for link in links:
            frame = model.getFrameId(link, pin.BODY)
            poses[link].append(data.oMf[frame].homogeneous.copy())
            j = pin.computeFrameJacobian(model, data, q_pin, frame, pin.LOCAL_WORLD_ALIGNED)
            ours = np.zeros((6, tree.dof))
            for column, name in enumerate(tree.joint_names):
                ours[:, column] = j[:, model.idx_vs[model.getJointId(name)]]
            if not mimic:
                for joint, (master, multiplier, _) in tree.mimic.items():
                    column = tree.joint_names.index(master)
                    ours[:, column] += multiplier * j[:, model.idx_vs[model.getJointId(joint)]]
            jacobians[link].append(ours)
    return (
        {link: np.stack(v) for link, v in poses.items()},
        {link: np.stack(v) for link, v in jacobians.items()},
    )


def _pin_q_independent(model: Any, values: dict[str, float]) -> np.ndarray:
    """The ``q`` of a ``mimic=True`` model (mimic joints hold no entries)."""
    q = np.zeros(model.nq)
    for joint_id in range(1, model.njoints):
        index, size = model.idx_qs[joint_id], model.nqs[joint_id]
        if size == 1:
            q[index] = values[model.names[joint_id]]
        elif size == 2:
            value = values[model.names[joint_id]]
            q[index : index + 2] = (math.cos(value), math.sin(value))
    return q


def _documents() -> dict[str, str]:
    docs = dict(robots.ROBOTS)
    for seed in RANDOM_SEEDS:
        rng = np.random.default_rng(seed)
        docs[f"random{seed}"] = robots.random_tree(rng, 12 + 4 * seed)
        docs[f"random_any_master{seed}"] = robots.random_tree(rng, 20, True, False)
    return docs


DOCUMENTS = _documents()


def _loads_with_mimic(xml: str) -> bool:
    try:
        pin.buildModelFromXML(xml, mimic=True)
    except ValueError:  # pinocchio refuses some mimic layouts (see robots.random_tree)
        return False
    return True


def _matrix(pose: gs.Pose) -> np.ndarray:
    return np.asarray(pose.coordinates.as_matrix())


def _close(actual: Any, expected: Any, tol: float) -> None:
    np.testing.assert_allclose(np.asarray(actual), np.asarray(expected), atol=tol, rtol=tol)


# ---------------------------------------------------------------------------------------------
# Structure
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(DOCUMENTS))
def test_joint_order_and_limits_are_pinocchios(name: str) -> None:
    xml = DOCUMENTS[name]
    tree = gs.KinematicTree.from_urdf(xml)
    mimic = _loads_with_mimic(xml)
    model = pin.buildModelFromXML(xml, mimic=mimic)
    names = [model.names[i] for i in range(1, model.njoints) if not mimic or model.nqs[i] > 0]
    if not mimic:
        names = [n for n in names if n not in tree.mimic]
    assert list(tree.joint_names) == names
    assert tree.dof == len(names)
    for column, joint in enumerate(tree.joint_names):
        joint_id = model.getJointId(joint)
        if model.nqs[joint_id] == 1:
            assert tree.lower[column] == model.lowerPositionLimit[model.idx_qs[joint_id]]
            assert tree.upper[column] == model.upperPositionLimit[model.idx_qs[joint_id]]
            assert not tree.wraps[column]
        else:  # continuous: (cos, sin) in pinocchio, an unbounded angle here
            assert tree.lower[column] == -np.inf and tree.upper[column] == np.inf
            assert tree.wraps[column] and tree.angular[column]
    links = {frame.name for frame in model.frames if frame.type == pin.BODY} - {"universe"}
    assert set(tree.links) == links and len(tree.links) == len(links)


def test_humanoid_fixture_is_humanoid_sized() -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["humanoid"])
    assert tree.dof >= 30 and len(tree.mimic) == 4
    assert tree.parent_link("pelvis") is None
    assert tree.parent_link("left_gripper_finger2") == "left_gripper_hand"
    assert tree.mimic["left_gripper_knuckle_joint"] == ("left_gripper_finger_joint1", -12.5, 0.1)
    assert tree.links[0] == "pelvis"


# ---------------------------------------------------------------------------------------------
# Against pinocchio (float64)
# ---------------------------------------------------------------------------------------------


@pytest.mark.usefixtures("x64")
@pytest.mark.parametrize("name", sorted(DOCUMENTS))
def test_every_link_pose_and_jacobian_match_pinocchio(
    name: str, strategy: str, rng: np.random.Generator
) -> None:
    xml = DOCUMENTS[name]
    tree = gs.KinematicTree.from_urdf(xml)
    q = _configurations(tree, rng, N_CONFIGS)
    poses = tree.forward_kinematics(q)
    assert tuple(poses) == tree.links
    oracles = [False] + ([True] if _loads_with_mimic(xml) else [])
    if name in robots.ROBOTS:
        assert oracles == [False, True]
    for mimic in oracles:
        expected_poses, expected_jacobians = pinocchio_oracle(xml, tree, q, tree.links, mimic)
        for link in tree.links:
            assert poses[link].coordinates.dtype == jnp.float64
            _close(_matrix(poses[link]), expected_poses[link], F64.oracle)
            if strategy != "levels":  # one link's path is unrolled as in "unrolled"
                _close(tree.jacobian(q, link).matrix, expected_jacobians[link], F64.oracle)
        for link in tree.links[:: max(1, len(tree.links) // 5)] if strategy != "levels" else ():
            _close(_matrix(tree.pose(q, link)), expected_poses[link], F64.oracle)


@pytest.mark.usefixtures("x64")
@pytest.mark.parametrize("name", sorted(robots.QUIRKS))
def test_mimics_urdfdom_ignores_are_ignored_with_a_warning(
    name: str, rng: np.random.Generator
) -> None:
    """The shapes of example-robot-data's Talos gripper and Alex hand load as pinocchio loads
    them (``mimic=False``: the two ``<mimic>`` elements play no part), with one warning each."""
    xml, joints = robots.QUIRKS[name]
    with pytest.warns(gs.UrdfWarning) as record:
        tree = gs.KinematicTree.from_urdf(xml)
    assert [j for j in joints if any(f"'{j}'" in str(w.message) for w in record)] == list(joints)
    assert tree.mimic == {}
    q = _configurations(tree, rng, 2)
    poses, jacobians = pinocchio_oracle(xml, tree, q, tree.links, mimic=False)
    fk = tree.forward_kinematics(q)
    for link in tree.links:
        _close(_matrix(fk[link]), poses[link], F64.oracle)
    for link in ("gripper_inner_double", "index_tip"):
        _close(tree.jacobian(q, link).matrix, jacobians[link], F64.oracle)


def test_float32_close_to_float64(rng: np.random.Generator) -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["humanoid"])
    q = _configurations(tree, rng, N_CONFIGS)
    poses = tree.forward_kinematics(jnp.asarray(q, jnp.float32))
    jacobian = tree.jacobian(jnp.asarray(q, jnp.float32), "left_gripper_tcp")
    with jax.enable_x64(True):
        reference = {link: _matrix(p) for link, p in tree.forward_kinematics(q).items()}
        reference_jacobian = np.asarray(tree.jacobian(q, "left_gripper_tcp").matrix)
    tol = tolerance(np.float32).oracle
    for link, pose in poses.items():
        assert pose.coordinates.dtype == jnp.float32
        _close(_matrix(pose), reference[link], tol)
    _close(jacobian.matrix, reference_jacobian, tol)


# ---------------------------------------------------------------------------------------------
# Transformations, CasADi
# ---------------------------------------------------------------------------------------------


def test_link_poses_are_a_mapping_over_one_se3(rng: np.random.Generator) -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["quadruped"])
    q = jnp.asarray(_configurations(tree, rng, 3), jnp.float32)
    poses = tree.forward_kinematics(q)
    assert isinstance(poses, gs.LinkPoses) and isinstance(poses, Mapping)
    assert poses.links == tuple(poses) == tuple(poses.keys()) == tree.links
    assert len(poses) == len(tree.links) and "FL_foot" in poses and "hand" not in poses
    assert isinstance(poses.coordinates, gs.SE3)
    assert poses.coordinates.batch_axes == (3, len(tree.links)) and poses.batch_axes == (3,)
    (leaf,) = jax.tree_util.tree_leaves(poses)
    assert leaf.shape == (3, len(tree.links), 8)
    for row, (link, pose) in enumerate(poses.items()):
        assert pose.semantics == tree.pose_semantics(link) == poses.semantics[row]
        _close(_matrix(pose), poses.coordinates[:, row].as_matrix(), 0.0)
    with pytest.raises(KeyError, match="'hand' is not a link of these poses; links: \\['trunk'"):
        poses["hand"]
    clone = pickle.loads(pickle.dumps(poses))
    assert type(clone) is gs.LinkPoses and clone.semantics == poses.semantics
    _close(np.asarray(clone.coordinates), np.asarray(poses.coordinates), 0.0)
    with pytest.raises(AttributeError, match="immutable"):
        poses._links = ()  # type: ignore[misc]
    with pytest.raises(TypeError, match="is returned by the kinematics"):
        gs.LinkPoses()


@pytest.mark.usefixtures("x64")
def test_jit_vmap_grad(strategy: str, rng: np.random.Generator) -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["quadruped"])
    q = jnp.asarray(_configurations(tree, rng, N_CONFIGS))
    fk = jax.jit(tree.forward_kinematics)(q)
    vmapped = jax.vmap(tree.forward_kinematics)(q)
    eager = tree.forward_kinematics(q)
    assert type(fk) is type(vmapped) is gs.LinkPoses and fk.links == vmapped.links
    for link in tree.links:
        assert fk[link].semantics == vmapped[link].semantics == eager[link].semantics
        _close(_matrix(fk[link]), _matrix(eager[link]), F64.jit)
        _close(_matrix(vmapped[link]), _matrix(eager[link]), F64.jit)
    _close(
        _matrix(jax.vmap(lambda q: tree.pose(q, "FL_foot"))(q)), _matrix(eager["FL_foot"]), F64.jit
    )
    grad = jax.grad(lambda q: tree.pose(q, "RR_foot").coordinates.translation()[2])(q[0])
    _close(grad, tree.jacobian(q[0], "RR_foot").matrix[2], F64.jacobian)
    grad = jax.grad(lambda q: tree.forward_kinematics(q)["RR_foot"].coordinates.translation()[2])
    _close(grad(q[0]), tree.jacobian(q[0], "RR_foot").matrix[2], F64.jacobian)


@pytest.mark.usefixtures("x64")
def test_casadi_function_matches_jax(rng: np.random.Generator) -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["arm_gripper"])
    q_sym = casadi.SX.sym("q", tree.dof)
    for link in ("finger2", "tcp"):
        fk = tree.casadi_function(link)
        analytic = casadi.Function("J", [q_sym], [tree.jacobian(q_sym, link).matrix])
        for q in _configurations(tree, rng, 2):
            _close(np.array(fk(q)), _matrix(tree.pose(q, link)), F64.oracle)
            _close(np.array(analytic(q)), tree.jacobian(q, link).matrix, F64.oracle)


# ---------------------------------------------------------------------------------------------
# Base pose, chains
# ---------------------------------------------------------------------------------------------


@pytest.mark.usefixtures("x64")
def test_base_pose_composes_by_the_semantics(strategy: str, rng: np.random.Generator) -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["quadruped"])
    q = _configurations(tree, rng, N_CONFIGS)
    world = gs.PoseCoordinatesSemantics("trunk", "trunk", "trunk", "w", "w", "W", "w")
    base_pose = gs.Pose(world, gs.SE3.sample_uniform(jax.random.key(1), (N_CONFIGS,)))
    poses = tree.forward_kinematics(q, base_pose)
    for link, pose in tree.forward_kinematics(q).items():
        expected = gs.compose(base_pose, pose)
        assert poses[link].semantics == expected.semantics
        assert str(poses[link].semantics).endswith(",(w,[w])|W,[w])")
        _close(_matrix(poses[link]), _matrix(expected), F64.value)
    _close(_matrix(tree.pose(q, "FR_foot", base_pose)), _matrix(poses["FR_foot"]), F64.value)
    wrong = gs.Pose(
        gs.PoseCoordinatesSemantics("w", "w", "W", "trunk", "trunk", "trunk", "trunk"),
        base_pose.coordinates,
    )
    with pytest.raises(gs.SemanticError):
        tree.forward_kinematics(q, wrong)
    with pytest.raises(TypeError, match="base_pose must be a gs.Pose"):
        tree.pose(q, "FR_foot", base_pose.coordinates)


@pytest.mark.usefixtures("x64")
def test_chain_through_a_mimic_joint(rng: np.random.Generator) -> None:
    xml = robots.ROBOTS["humanoid"]
    tree = gs.KinematicTree.from_urdf(xml)
    chain = gs.KinematicChain.from_urdf(xml, "torso", "left_gripper_finger2")
    # The path's independent joints, then the master of the path's mimic finger.
    assert chain.joint_names == (
        *(f"left_arm_joint{i}" for i in range(1, 8)),
        "left_gripper_finger_joint1",
    )
    assert chain.mimic == {"left_gripper_finger_joint2": ("left_gripper_finger_joint1", 1.0, 0.0)}
    assert tree.chain("left_gripper_finger2", "torso").joint_names == chain.joint_names
    q = _configurations(tree, rng, N_CONFIGS)
    columns = [tree.joint_names.index(j) for j in chain.joint_names]
    torso = tree.forward_kinematics(q)["torso"]
    for link in chain.links:
        expected = torso.coordinates.inverse() @ tree.pose(q, link).coordinates
        _close(_matrix(chain.pose(q[:, columns], link)), expected.as_matrix(), F64.value)
    full = tree.jacobian(q, "left_gripper_finger2").matrix
    rotation = np.asarray(torso.coordinates.rotation().as_matrix())
    expected = np.einsum("nij,njk->nik", np.swapaxes(rotation, -1, -2), full[..., :3, columns])
    _close(chain.jacobian(q[:, columns]).matrix[..., :3, :], expected, F64.value)


@pytest.mark.usefixtures("x64")
def test_fixed_only_tree_with_a_base_pose(strategy: str) -> None:
    xml = (
        '<robot name="f"><link name="a"/><link name="b"/><link name="c"/>'
        '<joint name="ab" type="fixed"><parent link="a"/><child link="b"/>'
        '<origin xyz="1 2 3" rpy="0.1 0.2 0.3"/></joint>'
        '<joint name="bc" type="fixed"><parent link="b"/><child link="c"/>'
        '<origin xyz="0 0 1" rpy="0.3 0 0"/></joint></robot>'
    )
    tree = gs.KinematicTree.from_urdf(xml)
    assert tree.dof == 0 and tree.joint_names == ()
    q = jnp.zeros((3, 0))
    base = gs.Pose(
        gs.PoseCoordinatesSemantics("a", "a", "a", "w", "w", "W", "w"),
        gs.SE3.sample_uniform(jax.random.key(0), (3,)),
    )
    b_a = gs.SE3.from_rpy(0.1, 0.2, 0.3, jnp.asarray([1.0, 2.0, 3.0]))
    c_b = gs.SE3.from_rpy(0.3, 0.0, 0.0, jnp.asarray([0.0, 0.0, 1.0]))
    poses = tree.forward_kinematics(q, base)
    _close(_matrix(poses["c"]), (base.coordinates @ b_a @ c_b).as_matrix(), F64.value)
    _close(_matrix(poses["a"]), base.coordinates.as_matrix(), F64.value)
    _close(
        _matrix(tree.forward_kinematics(q)["b"]),
        np.broadcast_to(b_a.as_matrix(), (3, 4, 4)),
        F64.value,
    )


def test_tree_chain_shares_labels() -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["arm_gripper"], labels={"tcp": ("t", "T")})
    chain = tree.chain("tcp")
    assert chain.base == tree.base and chain.tip == "tcp"
    assert (
        str(chain.pose_semantics())
        == "Pose((t,[t])|T,(world_link,[world_link])|world_link,[world_link])"
    )
    with pytest.raises(ValueError, match="'nowhere' is not a link of the tree"):
        tree.chain("nowhere")


def test_tree_below_an_inner_link() -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["humanoid"], base="left_gripper_knuckle")
    assert tree.links == ("left_gripper_knuckle", "left_gripper_tcp")
    assert tree.joint_names == ("left_gripper_finger_joint1",) or tree.dof == 0


# ---------------------------------------------------------------------------------------------
# Copies and bad input
# ---------------------------------------------------------------------------------------------


@pytest.mark.usefixtures("x64")
def test_models_and_jacobians_pickle_and_copy() -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["arm_gripper"])
    chain = tree.chain("finger2")
    q = jnp.linspace(0.0, 0.02, tree.dof)
    jacobian = tree.jacobian(q, "finger2")
    for original in (tree, chain, jacobian):
        for clone in (
            pickle.loads(pickle.dumps(original)),
            copy.copy(original),
            copy.deepcopy(original),
        ):
            assert type(clone) is type(original)
            if isinstance(original, gs.JointJacobian):
                assert clone.semantics == original.semantics
                _close(clone.matrix, original.matrix, 0.0)
            else:
                assert clone.joint_names == original.joint_names
                assert clone.links == original.links and clone.mimic == original.mimic
    _close(
        _matrix(pickle.loads(pickle.dumps(tree)).pose(q, "tcp")), _matrix(tree.pose(q, "tcp")), 0.0
    )


def test_complex_q_is_refused() -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["arm_gripper"])
    chain = tree.chain("tcp")
    with pytest.raises(TypeError, match="float32 or float64"):
        chain.pose(jnp.zeros(chain.dof) + 1j)
    with pytest.raises(TypeError, match="complex"):
        tree.forward_kinematics(np.zeros(tree.dof, np.complex64))


def test_wrong_q_length_names_the_joints() -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["quadruped"])
    with pytest.raises(ValueError, match=r"\(\*batch, 12\) for the 12 joints \['FL_hip_joint'"):
        tree.forward_kinematics(jnp.zeros((3, 11)))
    with pytest.raises(ValueError, match="got shape"):
        tree.jacobian(jnp.zeros(13), "FL_foot")


def test_unknown_link_is_refused() -> None:
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["quadruped"])
    with pytest.raises(ValueError, match="'hand' is not a link of the tree"):
        tree.pose(jnp.zeros(12), "hand")
    with pytest.raises(ValueError, match="unknown base link 'hand'"):
        gs.KinematicTree.from_urdf(robots.ROBOTS["quadruped"], base="hand")


# ---------------------------------------------------------------------------------------------
# URDF defaults and ignored elements
# ---------------------------------------------------------------------------------------------


@pytest.mark.usefixtures("x64")
def test_urdf_spec_defaults_match_pinocchio() -> None:
    xml = (
        '<robot name="d"><link name="a"/><link name="b"/><link name="c"/><link name="e"/>'
        '<transmission name="t"><type>x</type></transmission><gazebo><plugin name="p"/></gazebo>'
        '<joint name="j1" type="revolute"><parent link="a"/><child link="b"/>'
        '<limit upper="1.5"/><dynamics damping="0.1"/><calibration rising="0"/></joint>'
        '<joint name="j2" type="prismatic"><parent link="b"/><child link="c"/>'
        '<origin xyz="0 0 1"/><limit lower="-0.5" effort="1"/><safety_controller k_velocity="1"/>'
        "</joint>"
        '<joint name="j3" type="revolute"><parent link="c"/><child link="e"/><origin rpy="0 1 0"/>'
        '<axis xyz="0 2 0"/><limit lower="-1" upper="1"/><mimic joint="j1"/><unknown/></joint>'
        "<sensor name='s'/></robot>"
    )
    tree = gs.KinematicTree.from_urdf(xml)
    assert tree.joint_names == ("j1", "j2")
    np.testing.assert_array_equal(tree.lower, [0.0, -0.5])
    np.testing.assert_array_equal(tree.upper, [1.5, 0.0])
    assert tree.mimic == {"j3": ("j1", 1.0, 0.0)}
    q = np.array([[0.7, -0.3]])
    # urdfdom insists on effort and velocity (optional here); they change no kinematics.
    pin_xml = re.sub(r'effort="[^"]*" ?', "", xml).replace(
        "<limit ", '<limit effort="1" velocity="1" '
    )
    poses, jacobians = pinocchio_oracle(pin_xml, tree, q, tree.links, mimic=True)
    for link in tree.links:
        _close(_matrix(tree.pose(q, link)), poses[link], F64.oracle)
        _close(tree.jacobian(q, link).matrix, jacobians[link], F64.oracle)


# ---------------------------------------------------------------------------------------------
# The level-by-level kernel
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def large_tree() -> tuple[str, gs.KinematicTree]:
    """A random tree of more moving joints than the unrolled kernel takes: the level kernel's."""
    xml = robots.random_tree(np.random.default_rng(7), 90)
    tree = gs.KinematicTree.from_urdf(xml)
    assert tree._model.n_moving > _model.UNROLL_MAX_JOINTS
    assert tree._model.full_tree_kernel() == "levels"
    return xml, tree


@pytest.mark.usefixtures("x64")
def test_level_kernel_matches_pinocchio_on_a_large_random_tree(
    large_tree: tuple[str, gs.KinematicTree], rng: np.random.Generator
) -> None:
    xml, tree = large_tree
    q = _configurations(tree, rng, 3)
    expected, jacobians = pinocchio_oracle(xml, tree, q, tree.links, mimic=_loads_with_mimic(xml))
    poses = tree.forward_kinematics(q)
    assert poses.coordinates.batch_axes == (3, len(tree.links))
    for link in tree.links:
        _close(_matrix(poses[link]), expected[link], F64.oracle)
    deepest = max(tree.links, key=lambda link: len(tree.chain(link).joint_names))
    for link in (deepest, tree.links[len(tree.links) // 2]):
        _close(_matrix(tree.pose(q, link)), expected[link], F64.oracle)
        _close(tree.jacobian(q, link).matrix, jacobians[link], F64.oracle)
    # batch shapes the tiles do not divide evenly, and a batched base pose
    q5 = _configurations(tree, rng, 5).reshape(5, 1, tree.dof)
    flat = tree.forward_kinematics(q5[:, 0])
    _close(
        np.asarray(tree.forward_kinematics(q5).coordinates)[:, 0], np.asarray(flat.coordinates), 0.0
    )


def test_level_schedule_reads_only_the_level_above(
    large_tree: tuple[str, gs.KinematicTree],
) -> None:
    _, tree = large_tree
    model = tree._model
    schedule = model.level_schedule()
    seen = sorted(int(i) for level in schedule.levels for i in level.steps)
    assert seen == list(range(len(model.steps)))
    for depth, level in enumerate(schedule.levels):
        assert level.depth == depth
        np.testing.assert_array_equal(level.links, level.steps + 1)
        for step, anchor, row in zip(level.steps, level.anchors, level.anchor_rows, strict=True):
            assert model.steps[step].anchor == anchor
            if depth == 0:
                assert anchor == -1 and row == -1
            else:
                assert schedule.levels[depth - 1].steps[row] == anchor
                assert model.steps[anchor].kind.moves
    order = np.array([0, *(schedule.order + 1)])
    np.testing.assert_array_equal(order[schedule.link_order], np.arange(len(model.links)))


@pytest.mark.parametrize("kernel", ["levels", "unrolled", "vectorized"])
def test_full_tree_fk_compiles_to_one_output_array(
    kernel: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(_model, "FULL_TREE_KERNEL", kernel)
    tree = gs.KinematicTree.from_urdf(robots.ROBOTS["quadruped"])
    lowered = jax.jit(tree.forward_kinematics).lower(jnp.zeros((16, tree.dof), jnp.float32))
    (output,) = jax.tree_util.tree_leaves(lowered.out_info)
    assert output.shape == (16, len(tree.links), 8)
    entry = lowered.compile().as_text().split("ENTRY", 1)[1].split("\n")[0]
    assert f"-> f32[16,{len(tree.links)},8]" in entry
