"""IK on configuration spaces that are not Rⁿ: floating, spherical and planar joints.

Both solvers take ``q`` of size ``nq`` (``solve_ik``: LM steps in the tangent space through
``tree.integrate``; ``solve_ik_casadi``: IPOPT over ``nq`` with unit-quaternion constraints).
Every result is judged independently of the solver: forward kinematics of the returned ``q``
(ours, and pinocchio's for the URDF trees, with its ``xyzw`` quaternions and ``(cos θ, sin
θ)`` planar angles) reaches the targets, quaternions have unit norm and the 1-number joints
are within their limits.
"""

import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import geosem_jax as gs
import solvers

sys.path.insert(0, str(Path(__file__).parent))
import robots  # noqa: E402

LIMIT = 'effort="1" velocity="1"'

MOBILE = f"""
<robot name="mobile">
  <link name="ground"/><link name="cart"/><link name="body"/><link name="arm"/>
  <link name="forearm"/><link name="hand"/><link name="tool"/>
  <joint name="plane" type="planar">
    <parent link="ground"/><child link="cart"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.2 -0.1 0.4"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="float" type="floating">
    <parent link="cart"/><child link="body"/><origin xyz="0.3 0.1 -0.2" rpy="-0.3 0.5 0.1"/>
  </joint>
  <joint name="shoulder" type="revolute">
    <parent link="body"/><child link="arm"/><origin xyz="0 0.2 0.1" rpy="0 0.3 0"/>
    <axis xyz="0 0.6 0.8"/><limit lower="-2" upper="2" {LIMIT}/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="arm"/><child link="forearm"/><origin xyz="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" {LIMIT}/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="forearm"/><child link="hand"/><origin xyz="0.4 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.3" upper="0.3" {LIMIT}/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="hand"/><child link="tool"/><origin xyz="0.05 0.02 0" rpy="0.1 0.2 0.3"/>
  </joint>
</robot>
"""
"""A planar cart carrying a floating body with a 3-joint arm (pinocchio loads it as is)."""

ROVER = f"""
<robot name="rover">
  <link name="ground"/><link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="drive" type="planar">
    <parent link="ground"/><child link="base"/><origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0.1 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" {LIMIT}/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" {LIMIT}/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="l2"/><child link="tip"/><origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1.5" upper="1.5" {LIMIT}/>
  </joint>
</robot>
"""
"""A planar base with a 3-joint arm: 6 velocities for one pose target."""

BALLS = """
<mujoco model="balls">
  <worldbody>
    <body name="upper" pos="0 0 0.5">
      <joint name="shoulder" type="ball"/><geom size="0.05"/>
      <body name="lower" pos="0.3 0 0">
        <joint name="elbow" type="hinge" axis="0 1 0" range="-2 2" limited="true"/>
        <geom size="0.05"/>
        <body name="hand" pos="0.3 0 0">
          <joint name="wrist" type="ball"/><geom size="0.05"/>
          <site name="tool" pos="0.1 0 0.02" quat="0.9 0.1 0.2 0.3"/>
        </body>
      </body>
    </body>
    <body name="head" pos="0 0.2 0.5">
      <joint name="free" type="free"/><geom size="0.05"/>
      <body name="eye" pos="0.1 0 0"><joint name="ball" type="ball"/><geom size="0.02"/></body>
    </body>
  </worldbody>
</mujoco>
"""
"""Spherical joints (a ball shoulder and wrist around a hinge) beside a free body."""


def _check_valid(tree: gs.KinematicTree, q: np.ndarray) -> None:
    """Unit quaternions; the 1-number joints within their limits."""
    q = np.asarray(q, np.float64)
    for name, kind in zip(tree.joint_names, tree.joint_types, strict=True):
        if kind in ("spherical", "floating"):
            start = tree.q_names.index(f"{name}:qw")
            norm = np.linalg.norm(q[..., start : start + 4], axis=-1)
            np.testing.assert_allclose(norm, 1.0, atol=1e-9, err_msg=name)
    scalar = np.array([":" not in n for n in tree.q_names])
    assert np.all(q[..., scalar] >= tree.lower[scalar]), "below a lower limit"
    assert np.all(q[..., scalar] <= tree.upper[scalar]), "above an upper limit"


def _check_reached(tree: gs.KinematicTree, q: np.ndarray, targets: dict, atol: float) -> None:
    """Our forward kinematics of ``q``, computed here, reaches every target."""
    poses = tree.forward_kinematics(jnp.asarray(q))
    for link, target in targets.items():
        got = poses[link].coordinates
        want = target.coordinates
        np.testing.assert_allclose(got.translation(), want.translation(), atol=atol)
        relative = (want.inverse() @ got).log()[..., 3:]
        np.testing.assert_allclose(np.linalg.norm(relative, axis=-1), 0.0, atol=atol)


def _to_pin(tree: gs.KinematicTree, q: np.ndarray) -> np.ndarray:
    """Our ``q`` as pinocchio's: quaternions ``xyzw``, a planar ``θ`` as ``cos θ, sin θ``."""
    out = []
    for name, kind in zip(tree.joint_names, tree.joint_types, strict=True):
        if kind == "floating":
            x = q[tree.q_names.index(f"{name}:x") :][:7]
            out.extend([*x[:3], *x[4:7], x[3]])
        elif kind == "planar":
            x, y, theta = q[tree.q_names.index(f"{name}:x") :][:3]
            out.extend([x, y, np.cos(theta), np.sin(theta)])
        else:
            out.append(q[tree.q_names.index(name)])
    return np.array(out)


@pytest.fixture(scope="module")
def mobile() -> gs.KinematicTree:
    return gs.KinematicTree.from_urdf(MOBILE)


def _targets(tree: gs.KinematicTree, links: tuple[str, ...], n: int, seed: int) -> tuple:
    q = tree.random_configuration(jax.random.key(seed), (n,), jnp.float64)
    return q, {link: tree.pose(q, link) for link in links}


@pytest.mark.usefixtures("x64")
def test_floating_and_planar_tree_reaches_pose_targets(mobile) -> None:
    """From ``neutral()``: both targets reached by our FK and pinocchio's; q valid."""
    pin = pytest.importorskip("pinocchio")
    _, targets = _targets(mobile, ("tool", "arm"), 6, 0)
    solution = solvers.solve_ik(mobile, list(targets.values()), mobile.neutral())
    assert np.all(solution.converged)
    q = np.asarray(solution.q)
    assert q.shape == (6, mobile.nq)
    _check_valid(mobile, q)
    _check_reached(mobile, q, targets, 1e-6)
    model = pin.buildModelFromXML(MOBILE)
    data = model.createData()
    for i in range(len(q)):
        pin.framesForwardKinematics(model, data, _to_pin(mobile, q[i]))
        for link, target in targets.items():
            want = np.asarray(target.coordinates.as_matrix()[i])
            got = data.oMf[model.getFrameId(link)].homogeneous
            np.testing.assert_allclose(got, want, atol=1e-6, err_msg=link)


def _position(tree: gs.KinematicTree, pose: gs.Pose) -> gs.Position:
    """The Position target of ``pose``'s link origin."""
    s = pose.semantics
    semantics = gs.PositionCoordinatesSemantics(
        s.point, s.body, s.ref_point, s.ref_body, s.coordinate_frame
    )
    return gs.Position(semantics, pose.coordinates.translation())


@pytest.mark.usefixtures("x64")
def test_floating_base_arm_from_urdf() -> None:
    """``from_urdf(..., floating_base=True)``: the arm's tip pose and its forearm's position;
    pinocchio's free flyer (``x y z qx qy qz qw``) puts the tip where the target is."""
    pin = pytest.importorskip("pinocchio")
    path = str(gs.examples_data.spray_robot_urdf_path())
    tree = gs.KinematicTree.from_urdf(path, floating_base=True)
    assert tree.joint_types[0] == "floating" and (tree.nq, tree.nv) == (13, 12)
    _, poses = _targets(tree, ("ee_link", "forearm_link"), 5, 1)
    targets = [poses["ee_link"], _position(tree, poses["forearm_link"])]
    solution = solvers.solve_ik(tree, targets, tree.neutral())
    assert np.all(solution.converged)
    q = np.asarray(solution.q)
    _check_valid(tree, q)
    _check_reached(tree, q, {"ee_link": poses["ee_link"]}, 1e-6)
    forearm = tree.pose(jnp.asarray(q), "forearm_link").coordinates.translation()
    np.testing.assert_allclose(forearm, poses["forearm_link"].coordinates.translation(), atol=1e-6)
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    data = model.createData()
    frame = model.getFrameId("ee_link")
    for i in range(len(q)):
        q_pin = np.concatenate([q[i, :3], q[i, 4:7], q[i, 3:4], q[i, 7:]])
        pin.framesForwardKinematics(model, data, q_pin)
        want = np.asarray(poses["ee_link"].coordinates.as_matrix()[i])
        np.testing.assert_allclose(data.oMf[frame].homogeneous, want, atol=1e-6)


@pytest.mark.usefixtures("x64")
def test_planar_base_reaches_a_pose() -> None:
    """A planar joint (``x, y, θ``; ``θ`` unbounded) under a 3-joint arm: 6 velocities for a
    6-D pose, from ``neutral()`` and from a start with ``θ`` several turns away."""
    tree = gs.KinematicTree.from_urdf(ROVER)
    assert tree.joint_types[0] == "planar" and tree.nq == tree.nv == 6
    _, targets = _targets(tree, ("tip",), 8, 2)
    for q0 in (tree.neutral(), tree.neutral() + np.array([0.3, -0.2, 4 * np.pi, 0, 0, 0])):
        solution = solvers.solve_ik(tree, targets["tip"], q0, num_seeds=4)
        assert np.all(solution.converged)
        _check_valid(tree, solution.q)
        _check_reached(tree, solution.q, targets, 1e-6)


@pytest.mark.usefixtures("x64")
def test_spherical_joints_of_an_mjcf_model() -> None:
    """Ball joints (MJCF ``ball`` -> ``spherical``) around a limited hinge: a site's pose;
    the free body beside them moves no target and keeps its start, quaternion included."""
    pytest.importorskip("mujoco")
    tree = gs.KinematicTree.from_mjcf(BALLS)
    assert tree.joint_types == ("spherical", "revolute", "spherical", "floating", "spherical")
    _, targets = _targets(tree, ("tool",), 6, 3)
    q0 = tree.random_configuration(jax.random.key(9), (), jnp.float64)
    solution = solvers.solve_ik(tree, targets["tool"], q0)
    assert np.all(solution.converged)
    q = np.asarray(solution.q)
    _check_valid(tree, q)
    _check_reached(tree, q, targets, 1e-6)
    idle = slice(tree.q_names.index("free:x"), tree.nq)  # the free body and its ball
    np.testing.assert_allclose(q[:, idle], np.broadcast_to(np.asarray(q0)[idle], q[:, idle].shape))


@pytest.mark.usefixtures("x64")
def test_one_target_rest_locked_joints_and_refusals(mobile) -> None:
    """A single concrete target (the host path: NumPy fields) from a ``q0`` whose quaternion is
    not unit (scaled to unit norm); ``rest`` (``nq`` numbers; the floating joint drawn towards
    it through ``difference``) with a locked 1-number joint; locking a floating joint, a zero
    quaternion in ``q0`` and a ``q0`` of ``nv`` numbers are refused by name."""
    _, targets = _targets(mobile, ("tool",), 4, 5)
    target = targets["tool"]
    one = gs.Pose(target.semantics, jax.tree.map(lambda x: x[0], target.coordinates))
    q0 = mobile.neutral()
    q0[6:10] = [2.0, 0.0, 0.0, 0.0]
    solution = solvers.solve_ik(mobile, one, q0)
    assert isinstance(solution.q, np.ndarray) and solution.q.shape == (mobile.nq,)
    assert solution.converged
    _check_valid(mobile, solution.q)
    rest = mobile.neutral()
    elbow = mobile.q_names.index("elbow")
    solution = solvers.solve_ik(mobile, target, rest, rest=rest, locked_joints={"elbow": 0.5})
    assert np.all(solution.converged)
    _check_valid(mobile, solution.q)
    _check_reached(mobile, solution.q, targets, 1e-6)
    np.testing.assert_allclose(np.asarray(solution.q)[:, elbow], 0.5)
    with pytest.raises(ValueError, match=r"locked_joints 'float' \(floating\)"):
        solvers.solve_ik(mobile, target, locked_joints={"float": 0.0})
    with pytest.raises(ValueError, match=r"zero quaternion for the floating joint 'float'"):
        solvers.solve_ik(mobile, target, np.zeros(mobile.nq))
    with pytest.raises(ValueError, match=r"q0 must have shape \(13,\)"):
        solvers.solve_ik(mobile, target, np.zeros(mobile.nv))


def test_collision_aware_ik_refuses_floating_joints(mobile) -> None:
    """``CollisionAvoidance`` (its LM steps ``q - dq``) names the joints it cannot take."""
    from solvers import _collision

    with pytest.raises(ValueError, match=r"CollisionAvoidance .* 'plane' \(planar\), 'float'"):
        _collision.solve_with_collision(mobile, [], None, None, solvers.IKOptions(), None)


@pytest.mark.usefixtures("x64")
def test_derivative_in_the_tangent_space() -> None:
    """The implicit derivative of a floating-base solution: forward kinematics of ``q(p)``
    follows the target to first order (``d FK(q(p)) = dp``) along a target twist."""
    tree = gs.KinematicTree.from_urdf(
        str(gs.examples_data.spray_robot_urdf_path()), floating_base=True
    )
    _, targets = _targets(tree, ("ee_link",), 1, 6)
    pose = targets["ee_link"]
    semantics = pose.semantics
    p0 = pose.coordinates.parameters()[0]

    def reached(p: jax.Array) -> jax.Array:
        target = gs.Pose(semantics, gs.SE3.from_parameters(p))
        q = solvers.solve_ik(tree, target, tree.neutral()).q
        return q, tree.pose(q, "ee_link").coordinates.parameters()

    twist = jnp.array([0.3, -0.1, 0.2, 0.5, 0.4, -0.6])

    def moved(t: jax.Array) -> jax.Array:
        return (gs.SE3.from_parameters(p0) @ gs.SE3.exp(t * twist)).parameters()

    dp = jax.jvp(moved, (jnp.float64(0.0),), (jnp.float64(1.0),))[1]
    (q, value), (dq, tangent) = jax.jvp(reached, (p0,), (dp,))
    # wxyz_xyz parameters; the quaternions q and -q are the same rotation
    sign = jnp.ones(7).at[:4].set(jnp.sign(jnp.dot(value[:4], p0[:4])))
    np.testing.assert_allclose(sign * value, p0, atol=1e-6)
    np.testing.assert_allclose(sign * tangent, dp, atol=1e-6)
    # the base quaternion's tangent keeps its norm
    assert abs(float(jnp.dot(q[3:7], dq[3:7]))) < 1e-9


@pytest.mark.usefixtures("x64")
def test_casadi_over_nq_with_unit_quaternions(mobile) -> None:
    """IPOPT over the ``nq`` numbers with ``|quaternion|² = 1``: two targets, two problems."""
    pytest.importorskip("casadi")
    _, targets = _targets(mobile, ("tool", "arm"), 2, 7)
    solution = solvers.solve_ik_casadi(mobile, list(targets.values()), mobile.neutral())
    assert np.all(solution.converged)
    _check_valid(mobile, solution.q)
    _check_reached(mobile, solution.q, targets, 1e-6)


def test_floating_humanoid_four_pose_targets() -> None:
    """The humanoid of the tests with a floating base: both soles and both gripper tool
    points as pose targets, the base free, from ``neutral()``, defaults, float32."""
    tree = gs.KinematicTree.from_urdf(robots.humanoid(), floating_base=True)
    links = ("left_leg_sole", "right_leg_sole", "left_gripper_tcp", "right_gripper_tcp")
    q_true = tree.random_configuration(jax.random.key(10), (6,), jnp.float32)
    targets = {link: tree.pose(q_true, link) for link in links}
    solution = solvers.solve_ik(tree, list(targets.values()), tree.neutral())
    assert np.all(solution.converged)
    q = np.asarray(solution.q)
    np.testing.assert_allclose(np.linalg.norm(q[:, 3:7], axis=-1), 1.0, atol=1e-6)
    within = (q[:, 7:] >= tree.lower[7:]) & (q[:, 7:] <= tree.upper[7:])
    assert np.all(within)
    _check_reached(tree, q, targets, 1e-4)
