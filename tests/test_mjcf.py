"""MJCF models through MuJoCo's compiler: FK, site poses and Jacobians equal MuJoCo's.

The oracle is MuJoCo itself: ``mj_kinematics`` (``xpos``/``xmat`` of bodies, ``site_xpos``/
``site_xmat``) and ``mj_jacBody``/``mj_jacSite`` after ``mj_comPos``, at random configurations
(quaternions normalised), in float64, on every MJCF model that the ``mujoco`` package ships in
``mjx/test_data`` and on models written here.

MuJoCo's free-joint velocity is ``(linear velocity in the world frame, angular velocity in the
body frame)``; ours is the body's twist in its own frame (pinocchio's ``"local"``), so a free
joint's three linear Jacobian columns are compared as ``J_mujoco[:, lin] @ R_body``.
"""

import glob
import os
import warnings

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import geosem_jax as gs

mujoco = pytest.importorskip("mujoco")

TEST_DATA = os.path.join(os.path.dirname(mujoco.__file__), "mjx", "test_data")
MODELS = sorted(
    os.path.relpath(path, TEST_DATA)
    for path in glob.glob(os.path.join(TEST_DATA, "**", "*.xml"), recursive=True)
)

REFUSED: dict[str, str] = {}
"""Models of test_data refused by the loader, with the reason (none today: every one loads)."""

TOL = 1e-9

REPLICAS = {f"humanoid/{k:02d}_humanoids.xml" for k in range(2, 10)}
"""``01_humanoids`` and ``10_humanoids`` (the vectorised kernel) are compared in full; the 2 to
9 copies of the same humanoid between them only at ``qpos0`` (test time)."""


def _random_qpos(m: "mujoco.MjModel", rng: np.random.Generator) -> np.ndarray:
    q = m.qpos0 + 0.7 * rng.standard_normal(m.nq)
    for j in range(m.njnt):
        adr, kind = int(m.jnt_qposadr[j]), int(m.jnt_type[j])
        if kind == mujoco.mjtJoint.mjJNT_FREE:
            q[adr + 3 : adr + 7] /= np.linalg.norm(q[adr + 3 : adr + 7])
        elif kind == mujoco.mjtJoint.mjJNT_BALL:
            q[adr : adr + 4] /= np.linalg.norm(q[adr : adr + 4])
    return q


def _mujoco_jacobians(m, d, kind: str, index: int) -> np.ndarray:
    """``(6, nv)`` rows ``(v, ω)`` in the world frame, free joints' linear columns turned into
    the body frame (see the module)."""
    jacp, jacr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    if kind == "body":
        mujoco.mj_jacBody(m, d, jacp, jacr, index)
    else:
        mujoco.mj_jacSite(m, d, jacp, jacr, index)
    jac = np.vstack([jacp, jacr])
    for j in range(m.njnt):
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            v = int(m.jnt_dofadr[j])
            body = int(m.jnt_bodyid[j])
            jac[:, v : v + 3] = jac[:, v : v + 3] @ d.xmat[body].reshape(3, 3)
    return jac


def _compare(tree: gs.KinematicTree, m, rng: np.random.Generator, configurations: int = 2) -> None:
    d = mujoco.MjData(m)
    model = tree._urdf_args[0]
    bodies = [b for b in model.bodies[1:]]
    sites = list(model.sites)
    # A few Jacobians per model: the last bodies (deepest in qpos order) and every site.
    jac_links = [("body", i, b) for i, b in enumerate(model.bodies) if i][-3:] + [
        ("site", i, s) for i, s in enumerate(sites)
    ][:4]

    @jax.jit
    def kinematics(q):
        poses = tree.forward_kinematics(q).coordinates.as_matrix()
        jacobians = [tree.jacobian(q, link).matrix for _, _, link in jac_links]
        return poses, jnp.stack(jacobians) if jacobians else jnp.zeros((0, 6, tree.nv))

    rows = {link: k for k, link in enumerate(tree.links)}
    for _ in range(configurations):
        q = _random_qpos(m, rng)
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        poses, jacobians = (np.asarray(x) for x in kinematics(jnp.asarray(q)))
        for i, body in enumerate(bodies, start=1):
            pose = poses[rows[body]]
            np.testing.assert_allclose(pose[:3, 3], d.xpos[i], atol=TOL, err_msg=body)
            np.testing.assert_allclose(pose[:3, :3], d.xmat[i].reshape(3, 3), atol=TOL)
        for s, site in enumerate(sites):
            pose = poses[rows[site]]
            np.testing.assert_allclose(pose[:3, 3], d.site_xpos[s], atol=TOL, err_msg=site)
            np.testing.assert_allclose(pose[:3, :3], d.site_xmat[s].reshape(3, 3), atol=TOL)
        for k, (kind, index, link) in enumerate(jac_links):
            expected = _mujoco_jacobians(m, d, kind, index)
            np.testing.assert_allclose(jacobians[k], expected, atol=TOL, err_msg=link)


@pytest.mark.usefixtures("x64")
@pytest.mark.parametrize("name", MODELS)
def test_every_shipped_model_equals_mujoco(name: str, rng: np.random.Generator) -> None:
    path = os.path.join(TEST_DATA, name)
    if name in REFUSED:
        with pytest.raises(ValueError, match=REFUSED[name]):
            gs.KinematicTree.from_mjcf(path)
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gs.MjcfWarning)
        tree = gs.KinematicTree.from_mjcf(path)
    m = mujoco.MjModel.from_xml_path(path)
    assert tree.nq == m.nq and tree.nv == m.nv == tree.dof
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(m.njnt)]
    assert all(a == b for a, b in zip(tree.joint_names, names, strict=True) if b)  # qpos order
    np.testing.assert_array_equal(tree.neutral(), m.qpos0)
    if name in REPLICAS:  # the same humanoid, repeated: loaded and checked at qpos0 only
        poses = tree.forward_kinematics(tree.neutral()).coordinates.translation()
        d = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d)
        rows = [tree.links.index(b) for b in tree._urdf_args[0].bodies[1:]]
        np.testing.assert_allclose(np.asarray(poses)[rows], d.xpos[1:], atol=TOL)
        return
    _compare(tree, m, rng, configurations=1 if m.nbody > 40 else 2)


ARM = """
<mujoco model="written">
  <compiler angle="radian"/>
  <worldbody>
    <site name="origin_site" pos="0.1 0 0"/>
    <body name="base" pos="0.1 0.2 0.3" quat="0.9 0.1 -0.2 0.3">
      <joint name="free" type="free"/>
      <geom size="0.1"/>
      <body name="link1" pos="0 0 0.4" euler="0.3 -0.2 0.1">
        <joint name="ball" type="ball" pos="0.05 -0.02 0.01"/>
        <geom size="0.05"/>
        <body pos="0.2 0.1 0" xyaxes="0 1 0 -1 0 0">
          <joint name="hinge_ref" type="hinge" axis="1 1 0" ref="0.4" pos="0.01 0.02 0.03"
                 range="-1 1" limited="true"/>
          <joint name="slide" type="slide" axis="0 0.6 0.8" ref="0.1" pos="0.1 0 0"/>
          <joint name="hinge2" type="hinge" axis="0 0 1" pos="-0.03 0 0.02"/>
          <geom size="0.05"/>
          <site name="tool" pos="0.1 0.2 0.3" quat="0.5 0.5 0.5 0.5"/>
          <body name="tip" pos="0 0 0.3">
            <joint name="last" type="hinge" axis="0 1 0"/>
            <geom size="0.02"/>
            <site pos="0.01 0 0"/>
          </body>
        </body>
      </body>
      <body name="welded" pos="0.3 0 0" quat="0 1 0 0"><geom size="0.02"/></body>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.fixture(scope="module")
def arm() -> gs.KinematicTree:
    return gs.KinematicTree.from_mjcf(ARM)


def test_written_model_structure(arm: gs.KinematicTree) -> None:
    assert arm.joint_names == ("free", "ball", "hinge_ref", "slide", "hinge2", "last")
    assert arm.joint_types == ("floating", "spherical", "revolute", "prismatic", "continuous",
                               "continuous")  # fmt: skip
    assert (arm.nq, arm.nv) == (7 + 4 + 4, 6 + 3 + 4)
    assert arm.q_names[:8] == ("free:x", "free:y", "free:z", "free:qw", "free:qx", "free:qy",
                               "free:qz", "ball:qw")  # fmt: skip
    assert arm.v_names[6:9] == ("ball:wx", "ball:wy", "ball:wz")
    # bodies, sites and the frames at the joint anchors are links; unnamed ones get ids
    for link in ("world", "base", "link1", "body3", "tip", "welded", "tool", "origin_site",
                 "site2", "ball", "hinge_ref", "slide", "hinge2"):  # fmt: skip
        assert link in arm.links, link
    assert arm.parent_link("tool") == "body3" and arm.parent_link("body3") == "hinge2"
    np.testing.assert_allclose(arm.lower[7 + 4], -1.0)
    np.testing.assert_allclose(arm.upper[7 + 4], 1.0)
    m = mujoco.MjModel.from_xml_string(ARM)
    np.testing.assert_array_equal(arm.neutral(), m.qpos0)
    inertial = arm._urdf_args[0].inertial("link1")
    assert inertial is not None and inertial.mass == pytest.approx(float(m.body_mass[2]))


@pytest.mark.usefixtures("x64")
def test_written_model_equals_mujoco(arm: gs.KinematicTree, rng: np.random.Generator) -> None:
    _compare(arm, mujoco.MjModel.from_xml_string(ARM), rng, configurations=3)


@pytest.mark.usefixtures("x64")
def test_jacobian_is_the_derivative_along_integrate(
    arm: gs.KinematicTree, rng: np.random.Generator
) -> None:
    """``J v`` is the derivative of the link pose along ``integrate(q, t v)`` (central finite
    differences: the Jacobian's columns are the tangent directions of ``integrate``)."""
    m = mujoco.MjModel.from_xml_string(ARM)
    q, v = _random_qpos(m, rng), rng.standard_normal(arm.nv)
    eps = 1e-6
    for link in ("tool", "tip"):
        plus = arm.pose(arm.integrate(q, eps * v), link).coordinates
        minus = arm.pose(arm.integrate(q, -eps * v), link).coordinates
        twist = np.asarray(arm.jacobian(q, link).matrix) @ v
        linear = (np.asarray(plus.translation()) - np.asarray(minus.translation())) / (2 * eps)
        rotation = np.asarray((minus.rotation().inverse() @ plus.rotation()).log()) / (2 * eps)
        r = np.asarray(arm.pose(q, link).coordinates.rotation().as_matrix())
        np.testing.assert_allclose(twist[:3], linear, atol=1e-7)
        np.testing.assert_allclose(twist[3:], r @ rotation, atol=1e-7)


def test_written_model_float32_and_batches(arm: gs.KinematicTree, rng: np.random.Generator) -> None:
    m = mujoco.MjModel.from_xml_string(ARM)
    d = mujoco.MjData(m)
    q = np.stack([_random_qpos(m, rng) for _ in range(3)])
    poses = arm.forward_kinematics(q.astype(np.float32))
    assert poses.coordinates.parameters().dtype == jnp.float32
    for b in range(3):
        d.qpos[:] = q[b]
        mujoco.mj_kinematics(m, d)
        got = np.asarray(poses["tip"].coordinates.translation())[b]
        np.testing.assert_allclose(got, d.xpos[m.body("tip").id], atol=1e-5)


@pytest.mark.parametrize(
    ("xml", "message"),
    [
        ("<mujoco><worldbody><body><joint/></body></worldbody>", "MuJoCo cannot compile"),
        (
            '<mujoco><worldbody><body name="a"><geom size="1"/><site name="a"/></body>'
            "</worldbody></mujoco>",
            "the site 'a' has the name of a body",
        ),
    ],
)
def test_refused_models_name_the_element(xml: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        gs.KinematicTree.from_mjcf(xml)


def test_missing_file_and_bad_source() -> None:
    with pytest.raises(ValueError, match="MJCF file not found"):
        gs.KinematicTree.from_mjcf("/nonexistent/model.xml")
    with pytest.raises(TypeError, match="MJCF source must be"):
        gs.KinematicTree.from_mjcf(3)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("tendon/fixed.xml", r"tendons \[.*\] are ignored"),
        ("constraints.xml", r"equality constraints \[.*\] are not enforced"),
        ("pendula.xml", r"mocap bodies \[.*\] are fixed"),
    ],
)
def test_ignored_features_warn_by_name(name: str, message: str) -> None:
    with pytest.warns(gs.MjcfWarning, match=message):
        gs.KinematicTree.from_mjcf(os.path.join(TEST_DATA, name))


def test_ball_range_warns() -> None:
    xml = (
        '<mujoco><worldbody><body><joint name="b" type="ball" range="0 1" limited="true"/>'
        '<geom size="1"/></body></worldbody></mujoco>'
    )
    with pytest.warns(gs.MjcfWarning, match=r"ball joints \['b'\] is not applied"):
        gs.KinematicTree.from_mjcf(xml)


def test_mjmodel_source_and_subtree(arm: gs.KinematicTree) -> None:
    m = mujoco.MjModel.from_xml_string(ARM)
    tree = gs.KinematicTree.from_mjcf(m, base="link1")
    assert tree.base == "link1"
    assert tree.joint_names == ("hinge_ref", "slide", "hinge2", "last")
    np.testing.assert_allclose(tree.neutral(), m.qpos0[11:])


@pytest.mark.usefixtures("x64")
@pytest.mark.parametrize("kernel", ["levels", "vectorized", "unrolled"])
def test_every_full_tree_kernel_takes_the_new_joint_types(
    kernel: str, monkeypatch: pytest.MonkeyPatch, rng: np.random.Generator
) -> None:
    """The level kernel's `ConfigurationMotion`, the vectorised kernel's hook and the unrolled
    kernel's per-type formulas all give MuJoCo's body poses."""
    import geosem_jax.kinematics._model as model_module

    monkeypatch.setattr(model_module, "FULL_TREE_KERNEL", kernel)
    m = mujoco.MjModel.from_xml_string(ARM)
    tree = gs.KinematicTree.from_mjcf(m)
    d = mujoco.MjData(m)
    q = np.stack([_random_qpos(m, rng) for _ in range(3)])
    poses = np.asarray(tree.forward_kinematics(q).coordinates.as_matrix())
    rows = [tree.links.index(b) for b in tree._urdf_args[0].bodies[1:]]
    for b in range(3):
        d.qpos[:] = q[b]
        mujoco.mj_kinematics(m, d)
        np.testing.assert_allclose(poses[b, rows, :3, 3], d.xpos[1:], atol=TOL)
        np.testing.assert_allclose(poses[b, rows, :3, :3], d.xmat[1:].reshape(-1, 3, 3), atol=TOL)


HINGES = """<mujoco><worldbody>
  <body name="a" pos="0 0 1" quat="0.9 0.1 0.2 0.3"><joint name="j1" axis="0 1 0" pos="0 0 0.1"/>
    <geom type="box" size=".1 .2 .3" pos=".1 0 0" euler="0.3 0.2 0.1"/>
    <body name="b" pos="0.3 0 0"><joint name="j2" axis="1 0 0"/><joint name="j3" type="slide"/>
      <geom type="capsule" size=".05 .2" pos="0 .1 0" euler="1 0 0"/></body></body>
</worldbody></mujoco>"""


@pytest.mark.usefixtures("x64")
def test_inertias_give_mujocos_mass_matrix_and_bias_forces() -> None:
    """MuJoCo's body inertias become the tree's ``<inertial>``s: the dynamics' CRBA and bias
    torques equal ``mj_fullM`` and ``qfrc_bias``."""
    m = mujoco.MjModel.from_xml_string(HINGES)
    d = mujoco.MjData(m)
    tree = gs.KinematicTree.from_mjcf(HINGES)
    d.qpos[:], d.qvel[:] = [0.3, -0.5, 0.2], [0.4, -0.3, 0.2]
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    np.testing.assert_allclose(np.asarray(tree.mass_matrix(d.qpos)), full, atol=1e-12)
    bias = tree.bias_torques(d.qpos, d.qvel, gravity=np.array([0.0, 0.0, -9.81]))
    np.testing.assert_allclose(np.asarray(bias), d.qfrc_bias, atol=1e-12)


def test_dynamics_refuse_joints_of_several_velocities(arm: gs.KinematicTree) -> None:
    with pytest.raises(ValueError, match="joint 'free' is a 'floating' joint: the dynamics"):
        arm.mass_matrix(arm.neutral())


@pytest.mark.usefixtures("x64")
def test_casadi_forward_kinematics_and_integrate(arm: gs.KinematicTree) -> None:
    """CasADi expressions of the same formulas: FK of a free/ball/hinge/slide tree and
    ``integrate`` on its configuration space equal the JAX values."""
    casadi = pytest.importorskip("casadi")
    m = mujoco.MjModel.from_xml_string(ARM)
    q = _random_qpos(m, np.random.default_rng(0))
    v = np.random.default_rng(1).standard_normal(arm.nv)
    fk = arm.casadi_function("tool")
    expected = np.asarray(arm.pose(q, "tool").coordinates.as_matrix())
    np.testing.assert_allclose(np.array(fk(q)), expected, atol=1e-12)
    qs, vs = casadi.SX.sym("q", arm.nq), casadi.SX.sym("v", arm.nv)
    step = casadi.Function("step", [qs, vs], [arm.integrate(qs, vs)])
    np.testing.assert_allclose(
        np.array(step(q, v)).ravel(), np.asarray(arm.integrate(q, v)), atol=1e-12
    )


@pytest.mark.usefixtures("x64")
def test_frame_graph_takes_configurations_of_size_nq(arm: gs.KinematicTree) -> None:
    m = mujoco.MjModel.from_xml_string(ARM)
    d = mujoco.MjData(m)
    q = _random_qpos(m, np.random.default_rng(0))
    graph = gs.FrameGraph().add_robot(arm, q, qdot=np.zeros(arm.nv))
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    got = np.asarray(graph.pose("tool", "world").coordinates.translation())
    np.testing.assert_allclose(got, d.site_xpos[m.site("tool").id], atol=TOL)
