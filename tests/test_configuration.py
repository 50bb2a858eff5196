"""Configuration spaces that are not Rⁿ, judged by pinocchio.

URDF ``floating`` and ``planar`` joints and ``from_urdf(..., floating_base=True)``: forward
kinematics and Jacobians equal pinocchio's (``JointModelFreeFlyer``, ``JointModelPlanar``;
Jacobians ``LOCAL_WORLD_ALIGNED``, whose joint velocities are pinocchio's ``"local"`` ones, as
ours). ``integrate``/``difference`` equal ``pinocchio.integrate``/``difference`` on trees with
floating, spherical, planar, revolute and prismatic joints.

Pinocchio stores a quaternion ``xyzw`` (ours ``wxyz``) and a planar angle as ``(cos, sin)``
(ours ``θ``); :func:`to_pin` converts.
"""

import jax
import numpy as np
import pytest

import geosem_jax as gs

pin = pytest.importorskip("pinocchio")

LIMIT = 'effort="1" velocity="1"'

URDF = f"""
<robot name="mobile">
  <link name="ground"/><link name="cart"/><link name="body"/><link name="arm"/>
  <link name="hand"/><link name="tool"/>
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
  <joint name="slide" type="prismatic">
    <parent link="arm"/><child link="hand"/><origin xyz="0.4 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" {LIMIT}/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="hand"/><child link="tool"/><origin xyz="0.05 0.02 0" rpy="0.1 0.2 0.3"/>
  </joint>
</robot>
"""


def to_pin(tree: gs.KinematicTree, q: np.ndarray) -> np.ndarray:
    """Our ``q`` as pinocchio's (quaternions ``xyzw``, planar ``θ`` as ``cos θ, sin θ``)."""
    out = []
    for name, kind in zip(tree.joint_names, tree.joint_types, strict=True):
        start = tree.q_names.index(name if kind not in _MULTI else f"{name}:{_MULTI[kind]}")
        if kind == "floating":
            x = q[start : start + 7]
            out.extend([*x[:3], *x[4:7], x[3]])
        elif kind == "spherical":
            x = q[start : start + 4]
            out.extend([*x[1:4], x[0]])
        elif kind == "planar":
            x, y, theta = q[start : start + 3]
            out.extend([x, y, np.cos(theta), np.sin(theta)])
        else:
            out.append(q[start])
    return np.array(out)


_MULTI = {"floating": "x", "spherical": "qw", "planar": "x"}


def from_pin(tree: gs.KinematicTree, q: np.ndarray) -> np.ndarray:
    """Pinocchio's ``q`` as ours (the inverse of :func:`to_pin`)."""
    out, k = [], 0
    for kind in tree.joint_types:
        if kind == "floating":
            x = q[k : k + 7]
            out.extend([*x[:3], x[6], *x[3:6]])
            k += 7
        elif kind == "spherical":
            x = q[k : k + 4]
            out.extend([x[3], *x[:3]])
            k += 4
        elif kind == "planar":
            out.extend([q[k], q[k + 1], np.arctan2(q[k + 3], q[k + 2])])
            k += 4
        else:
            out.append(q[k])
            k += 1
    return np.array(out)


@pytest.fixture(scope="module")
def mobile() -> tuple[gs.KinematicTree, "pin.Model"]:
    return gs.KinematicTree.from_urdf(URDF), pin.buildModelFromXML(URDF)


def _random(tree: gs.KinematicTree, seed: int) -> np.ndarray:
    with jax.enable_x64(True):
        return np.asarray(tree.random_configuration(jax.random.key(seed)))


def _check_against_pinocchio(tree: gs.KinematicTree, model: "pin.Model", q: np.ndarray) -> None:
    data = model.createData()
    qp = to_pin(tree, q)
    pin.forwardKinematics(model, data, qp)
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobians(model, data, qp)
    with jax.enable_x64(True):
        poses = tree.forward_kinematics(q)
        for link in tree.links[1:]:
            frame = model.getFrameId(link)
            expected = data.oMf[frame].homogeneous
            got = np.asarray(poses[link].coordinates.as_matrix())
            np.testing.assert_allclose(got, expected, atol=1e-12, err_msg=link)
            jac = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
            np.testing.assert_allclose(
                np.asarray(tree.jacobian(q, link).matrix), jac, atol=1e-12, err_msg=link
            )


def test_floating_and_planar_urdf_joints_equal_pinocchio(mobile) -> None:
    tree, model = mobile
    assert tree.joint_types == ("planar", "floating", "revolute", "prismatic")
    assert (tree.nq, tree.nv, tree.dof) == (3 + 7 + 2, 3 + 6 + 2, 11)
    assert (model.nq, model.nv) == (tree.nq + 1, tree.nv)  # pinocchio's planar has cos, sin
    for seed in range(3):
        _check_against_pinocchio(tree, model, _random(tree, seed))


def test_floating_base_equals_pinocchio_free_flyer() -> None:
    from robots import ROBOTS

    urdf = ROBOTS["quadruped"]
    tree = gs.KinematicTree.from_urdf(urdf, floating_base=True)
    model = pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer())
    assert tree.base == "world" and tree.joint_names[0] == "root_joint"
    assert tree.joint_names == tuple(model.names[1:])
    assert tree.joint_types[0] == "floating" and tree.nq == model.nq and tree.nv == model.nv
    _check_against_pinocchio(tree, model, _random(tree, 7))


def test_floating_base_refuses_a_taken_name() -> None:
    urdf = '<robot name="r"><link name="world"/><link name="b"/><joint name="j" type="fixed">' \
        '<parent link="world"/><child link="b"/></joint></robot>'  # fmt: skip
    with pytest.raises(ValueError, match="adds a link named 'world'"):
        gs.KinematicTree.from_urdf(urdf, floating_base=True)


# -- integrate / difference on every joint type ------------------------------------------------

MJCF = """
<mujoco><worldbody><body name="b0"><joint name="free" type="free"/><geom size=".1"/>
  <body name="b1" pos="0 0 .2"><joint name="ball" type="ball"/><geom size=".1"/>
    <body name="b2" pos="0 .2 0"><joint name="hinge" axis="0 1 0"/><geom size=".1"/>
      <body name="b3" pos=".2 0 0"><joint name="slide" type="slide" axis="1 0 0"/>
        <geom size=".1"/></body></body></body></body></worldbody></mujoco>
"""


def _pin_model_of_types() -> "pin.Model":
    """free flyer, spherical, revolute, prismatic: the joint types of :data:`MJCF`."""
    model = pin.Model()
    parent = 0
    for name, joint in (
        ("free", pin.JointModelFreeFlyer()),
        ("ball", pin.JointModelSpherical()),
        ("hinge", pin.JointModelRY()),
        ("slide", pin.JointModelPX()),
    ):
        parent = model.addJoint(parent, joint, pin.SE3.Identity(), name)
    return model


@pytest.fixture(scope="module")
def typed() -> list[tuple[gs.KinematicTree, "pin.Model"]]:
    mobile = gs.KinematicTree.from_urdf(URDF), pin.buildModelFromXML(URDF)
    return [mobile, (gs.KinematicTree.from_mjcf(MJCF), _pin_model_of_types())]


def _assert_same_configuration(
    tree: gs.KinematicTree, got: np.ndarray, expected: np.ndarray
) -> None:
    """Pinocchio ``q``s equal, each quaternion up to its sign (``q`` and ``-q`` are one
    rotation; pinocchio's ``exp`` and ours may pick either for angles beyond ``π``)."""
    got, k = got.copy(), 0
    for kind in tree.joint_types:
        width = {"floating": 7, "spherical": 4, "planar": 4}.get(kind, 1)
        if kind in ("floating", "spherical"):
            quat = slice(k + width - 4, k + width)
            if np.dot(got[quat], expected[quat]) < 0:
                got[quat] *= -1
        k += width
    np.testing.assert_allclose(got, expected, atol=1e-12)


@pytest.mark.usefixtures("x64")
def test_integrate_and_difference_equal_pinocchio(typed, rng: np.random.Generator) -> None:
    for tree, model in typed:
        for seed in range(4):
            q0, q1 = _random(tree, 2 * seed), _random(tree, 2 * seed + 1)
            v = rng.standard_normal(tree.nv) * (1e-9 if seed == 0 else 1.0)
            expected = pin.integrate(model, to_pin(tree, q0), v)
            got = np.asarray(tree.integrate(q0, v))
            _assert_same_configuration(tree, to_pin(tree, got), expected)
            np.testing.assert_allclose(
                np.asarray(tree.difference(q0, q1)),
                pin.difference(model, to_pin(tree, q0), to_pin(tree, q1)),
                atol=1e-10,
            )
        # batched: one call for many configurations
        q0 = np.stack([_random(tree, s) for s in range(3)])
        v = rng.standard_normal((3, tree.nv))
        batch = np.asarray(tree.integrate(q0, v))
        for b in range(3):
            expected = pin.integrate(model, to_pin(tree, q0[b]), v[b])
            _assert_same_configuration(tree, to_pin(tree, batch[b]), expected)


def test_neutral_random_and_normalize(typed) -> None:
    tree, model = typed[1]
    np.testing.assert_array_equal(tree.neutral(), [0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0])
    mobile, pmodel = typed[0]
    np.testing.assert_allclose(to_pin(mobile, mobile.neutral()), pin.neutral(pmodel))
    q = np.asarray(tree.random_configuration(jax.random.key(0), (50,)))
    assert q.shape == (50, tree.nq)
    np.testing.assert_allclose(np.linalg.norm(q[:, 3:7], axis=-1), 1.0, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(q[:, 7:11], axis=-1), 1.0, atol=1e-6)
    assert np.all(np.abs(q[:, :3]) <= 1.0)
    scaled = q.copy()
    scaled[:, 3:7] *= 3.0
    np.testing.assert_allclose(np.asarray(tree.normalize(scaled)), q, atol=1e-6)


def test_configuration_arguments_are_checked(typed) -> None:
    tree, _ = typed[1]
    with pytest.raises(ValueError, match=r"v must have shape \(\*batch, 11\)"):
        tree.integrate(tree.neutral(), np.zeros(13))
    with pytest.raises(ValueError, match=r"q0 must have shape \(\*batch, 13\)"):
        tree.difference(np.zeros(10), tree.neutral())
    with pytest.raises(ValueError, match=r"q must have shape \(\*batch, 13\)"):
        tree.forward_kinematics(np.zeros(10))


@pytest.mark.usefixtures("x64")
def test_twists_and_accelerations_of_floating_and_planar_joints_equal_pinocchio(mobile) -> None:
    """The velocity pass over joints of several velocities: pinocchio's frame velocity and
    spatial acceleration (``LOCAL``), with ``v`` and ``a`` pinocchio's own."""
    tree, model = mobile
    data = model.createData()
    rng = np.random.default_rng(3)
    q = _random(tree, 11)
    v, a = rng.standard_normal(tree.nv), rng.standard_normal(tree.nv)
    pin.forwardKinematics(model, data, to_pin(tree, q), v, a)
    pin.updateFramePlacements(model, data)
    for link in ("body", "tool"):
        frame = model.getFrameId(link)
        twist = pin.getFrameVelocity(model, data, frame, pin.LOCAL).vector
        got = tree.twist(q, v, link, representation="local").coordinates
        np.testing.assert_allclose(np.asarray(got), twist, atol=1e-12, err_msg=link)
        acc = pin.getFrameAcceleration(model, data, frame, pin.LOCAL).vector
        got = tree.acceleration(q, v, a, link, representation="local").coordinates
        np.testing.assert_allclose(np.asarray(got), acc, atol=1e-12, err_msg=link)
