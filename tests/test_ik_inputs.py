"""IK inputs at their edges: empty batches, IKOptions validation and immutability, and the
joints that move no target (issue 28.16, 28.20, 27.4)."""

import copy
import pickle
from collections.abc import Iterator

import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest

import geosem_jax as gs
import solvers

SPRAY = gs.examples_data.spray_robot_chain()

TWO_BRANCHES = """<robot name="two_branches">
  <link name="base"/> <link name="a1"/> <link name="a2"/> <link name="a_tip"/>
  <link name="b1"/> <link name="b_tip"/>
  <joint name="ja1" type="revolute"><parent link="base"/><child link="a1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="ja2" type="revolute"><parent link="a1"/><child link="a2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="ja3" type="revolute"><parent link="a2"/><child link="a_tip"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="jb1" type="revolute"><parent link="base"/><child link="b1"/>
    <origin xyz="0 0.2 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="jb2" type="revolute"><parent link="b1"/><child link="b_tip"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
</robot>"""


@pytest.fixture(scope="module", autouse=True)
def _x64() -> Iterator[None]:
    with jax.enable_x64(True):
        yield


def test_an_empty_batch_gives_an_empty_solution() -> None:
    """``solve_ik`` and ``solve_ik_casadi`` of a batch with no targets: every field empty,
    shaped like the batch (as FK of an empty batch), nothing solved."""
    semantics = SPRAY.pose_semantics(SPRAY.tip)
    for solve, batch in ((solvers.solve_ik, (0,)), (solvers.solve_ik_casadi, (0, 3))):
        solution = solve(SPRAY, gs.Pose(semantics, gs.SE3.identity(batch)))
        assert np.shape(solution.q) == (*batch, SPRAY.dof)
        assert np.shape(solution.converged) == batch
        assert np.shape(solution.iterations) == batch
        assert np.shape(solution.target_position_errors) == (*batch, 1)
        assert solution.pose.semantics == semantics


@pytest.mark.parametrize(
    "key, message",
    [
        ("abc", "got 'abc'"),
        (np.zeros(5, np.uint32), "shape (5,)"),
        (1.5, "got 1.5"),
        (np.array([-1, 2]), "two uint32 words"),
        (np.zeros(2, np.float32), "dtype float32"),
    ],
)
def test_a_bad_key_is_refused_naming_the_forms(key: object, message: str) -> None:
    with pytest.raises(ValueError, match="key must") as error:
        solvers.IKOptions(key=key)
    assert message in str(error.value)


def test_keys_of_both_jax_forms_are_accepted_as_the_same_words() -> None:
    raw = solvers.IKOptions(key=jax.random.PRNGKey(7)).key
    typed = solvers.IKOptions(key=jax.random.key(7)).key
    np.testing.assert_array_equal(raw, typed)
    assert solvers.IKOptions(key=np.array([0, 7])).key.dtype == np.uint32


def test_locked_values_may_be_zero_dimensional_arrays() -> None:
    for value in (jnp.float32(0.3), np.float64(0.3), np.array(0.3), jnp.asarray(0.3)):
        options = solvers.IKOptions(locked_joints={"shoulder_pan_joint": value})
        assert options.locked_joints["shoulder_pan_joint"] == pytest.approx(0.3, abs=1e-7)
    with pytest.raises(ValueError, match="finite real number"):
        solvers.IKOptions(locked_joints={"shoulder_pan_joint": np.array(1 + 1j)})
    with pytest.raises(ValueError, match="finite real number"):
        solvers.IKOptions(locked_joints={"shoulder_pan_joint": np.zeros(2)})


def test_options_compare_hash_copy_and_pickle_by_value() -> None:
    options = solvers.IKOptions(
        rest=np.linspace(0, 1, 6), locked_joints={"elbow_joint": 0.5}, key=jax.random.key(2)
    )
    for same in (copy.copy(options), copy.deepcopy(options), pickle.loads(pickle.dumps(options))):
        assert same == options and hash(same) == hash(options)
    assert options == options.replace(rest=np.linspace(0, 1, 6))
    assert options != options.replace(rest=np.linspace(0, 2, 6))
    assert options != options.replace(locked_joints={"elbow_joint": 0.25})
    assert hash(solvers.IKOptions()) == hash(solvers.IKOptions())
    assert len({solvers.IKOptions(), solvers.IKOptions(), options}) == 2


def test_options_cannot_change_after_validation() -> None:
    """``rest`` and ``key`` are read-only copies, the mappings read-only (the caller's array
    and dict stay the caller's)."""
    rest, locked = np.zeros(6), {"elbow_joint": 0.5}
    options = solvers.IKOptions(rest=rest, locked_joints=locked, nlpsol_options={"a": 1})
    rest[0] = np.nan
    locked["elbow_joint"] = 99.0
    assert options.rest[0] == 0.0 and options.locked_joints["elbow_joint"] == 0.5
    with pytest.raises(ValueError, match="read-only"):
        options.rest[0] = 1.0
    with pytest.raises(TypeError):
        options.locked_joints["elbow_joint"] = 1.0  # type: ignore[index]
    with pytest.raises(TypeError):
        options.nlpsol_options["a"] = 2  # type: ignore[index]


def _pin_tip(tree: gs.KinematicTree, q: np.ndarray) -> np.ndarray:
    """Pinocchio's position of ``a_tip`` for the tree's joint vector ``q``."""
    model = pin.buildModelFromXML(TWO_BRANCHES)
    data = model.createData()
    q_pin = np.array([q[tree.joint_names.index(name)] for name in model.names[1:]])
    pin.framesForwardKinematics(model, data, q_pin)
    return np.array(data.oMf[model.getFrameId("a_tip")].translation)


@pytest.fixture(scope="module")
def branches() -> tuple[gs.KinematicTree, np.ndarray, gs.Position]:
    tree = gs.KinematicTree.from_urdf(TWO_BRANCHES)
    tip = _pin_tip(tree, np.array([0.4, -0.6, 0.9, 0.0, 0.0]))
    semantics = tree.pose_semantics("a_tip")
    target = gs.Position.of(semantics.point, semantics.ref_point, tip, coordinate_frame="base")
    return tree, tip, target


def test_joints_that_move_no_target_keep_their_start(
    branches: tuple[gs.KinematicTree, np.ndarray, gs.Position],
) -> None:
    """A Position target on one branch: the other branch's joints are no unknowns; they keep
    ``q0`` (or ``rest`` when given) exactly, and the target is met (pinocchio's FK)."""
    tree, tip, target = branches
    q0 = np.array([0.1, 0.2, 0.3, 0.7, -0.4])
    other = [tree.joint_names.index(name) for name in ("jb1", "jb2")]
    solution = solvers.solve_ik(tree, target, q0)
    assert bool(solution.converged)
    np.testing.assert_array_equal(np.asarray(solution.q)[other], q0[other])
    rest = np.array([0.0, 0.0, 0.0, -1.0, 1.5])
    rested = solvers.solve_ik(tree, target, q0, rest=rest)
    assert bool(rested.converged)
    np.testing.assert_array_equal(np.asarray(rested.q)[other], rest[other])
    for q in (solution.q, rested.q):
        np.testing.assert_allclose(_pin_tip(tree, np.asarray(q)), tip, atol=1e-5)


def test_every_joint_locked_leaves_nothing_to_solve() -> None:
    """No unknown at all: the locked values come back, unconverged for a target they miss."""
    locked = {name: 0.1 for name in SPRAY.joint_names}
    solution = solvers.solve_ik(SPRAY, gs.examples_data.pose_e_b(), locked_joints=locked)
    np.testing.assert_array_equal(np.asarray(solution.q), np.full(SPRAY.dof, 0.1))
    assert not bool(solution.converged)
