"""Velocities, accelerations, Jacobians in three representations, J̇ and Jᵀw against pinocchio.

Oracle: pinocchio (float64), ``buildModelFromXML(xml, mimic=True)``: ``forwardKinematics(q, v,
a)`` then ``getFrameVelocity``, ``getFrameAcceleration``, ``getFrameClassicalAcceleration``,
``computeJointJacobians`` + ``getFrameJacobian`` and ``computeJointJacobiansTimeVariation`` +
``getFrameJacobianTimeVariation``, in ``LOCAL``, ``WORLD`` and ``LOCAL_WORLD_ALIGNED``.

Pinocchio 4.1's ``getFrameJacobianTimeVariation`` (frames.hxx) leaves out the ``LOCAL`` and
``LOCAL_WORLD_ALIGNED`` correction for the column of a mimic joint's master when the master is
not an ancestor (the gripper's second finger mimics the first); its ``WORLD`` one, and its
extended-column ``getJointJacobianTimeVariation`` (jacobian.hxx), are right. So on models with
mimic joints J̇ is checked against ``getJointJacobianTimeVariation`` for links whose frame is
their joint's, and against central differences of pinocchio's Jacobian for the others.
"""

import math
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest
import robots

import geosem_jax as gs

pytestmark = pytest.mark.usefixtures("x64")

TOL = 1e-10
REPRESENTATIONS = {
    "local": pin.LOCAL,
    "world": pin.WORLD,
    "local_world_aligned": pin.LOCAL_WORLD_ALIGNED,
}


def _documents() -> dict[str, tuple[str, tuple[str, ...]]]:
    docs = {
        "arm_gripper": (robots.ROBOTS["arm_gripper"], ("finger2", "tcp")),
        "quadruped": (robots.ROBOTS["quadruped"], ("FL_foot", "RR_foot")),
    }
    seed = 100
    while sum(name.startswith("random") for name in docs) < 1:  # one pinocchio loads
        xml = robots.random_tree(np.random.default_rng(seed), 14)
        seed += 1
        try:
            pin.buildModelFromXML(xml, mimic=True)
        except ValueError:
            continue
        docs[f"random{seed}"] = (xml, ())
    return docs


DOCUMENTS = _documents()


class Case:
    """A tree, its pinocchio model and three random states, with pinocchio's results."""

    def __init__(self, name: str) -> None:
        xml, links = DOCUMENTS[name]
        self.tree = tree = gs.KinematicTree.from_urdf(xml)
        self.model = model = pin.buildModelFromXML(xml, mimic=True)
        self.links = links or tuple(tree.links[-2:])
        rng = np.random.default_rng(len(name))
        lower = np.where(np.isfinite(tree.lower), tree.lower, -np.pi)
        upper = np.where(np.isfinite(tree.upper), tree.upper, np.pi)
        self.q = rng.uniform(lower, upper, size=(3, tree.dof))
        self.qd = rng.normal(size=(3, tree.dof))
        self.qdd = rng.normal(size=(3, tree.dof))
        self.columns = [model.idx_vs[model.getJointId(n)] for n in tree.joint_names]
        self.expected: dict[tuple[str, str, str], np.ndarray] = {}
        data = model.createData()
        for q, qd, qdd in zip(self.q, self.qd, self.qdd, strict=True):
            qp, vp, ap = self.pin_q(q), self.pin_v(qd), self.pin_v(qdd)
            pin.forwardKinematics(model, data, qp, vp, ap)
            pin.updateFramePlacements(model, data)
            pin.computeJointJacobians(model, data, qp)
            pin.computeJointJacobiansTimeVariation(model, data, qp, vp)
            for link in self.links:
                f = model.getFrameId(link, pin.BODY)
                joint = model.frames[f].parentJoint
                for rep, rf in REPRESENTATIONS.items():
                    values = {
                        "J": pin.getFrameJacobian(model, data, f, rf)[:, self.columns],
                        "V": pin.getFrameVelocity(model, data, f, rf).vector,
                        "A": pin.getFrameAcceleration(model, data, f, rf).vector,
                        "C": pin.getFrameClassicalAcceleration(model, data, f, rf).linear,
                        "dJ": pin.getFrameJacobianTimeVariation(model, data, f, rf)[
                            :, self.columns
                        ],
                        "dJ_joint": pin.getJointJacobianTimeVariation(model, data, joint, rf)[
                            :, self.columns
                        ],
                    }
                    for key, value in values.items():
                        self.expected.setdefault((link, rep, key), []).append(value.copy())
        self.expected = {k: np.stack(v) for k, v in self.expected.items()}

    def pin_q(self, q: np.ndarray) -> np.ndarray:
        values = dict(zip(self.tree.joint_names, q, strict=True))
        out = np.zeros(self.model.nq)
        for joint_id in range(1, self.model.njoints):
            name = self.model.names[joint_id]
            index, size = self.model.idx_qs[joint_id], self.model.nqs[joint_id]
            if size == 1:
                out[index] = values[name]
            elif size == 2:
                out[index : index + 2] = (math.cos(values[name]), math.sin(values[name]))
        return out

    def pin_v(self, v: np.ndarray) -> np.ndarray:
        out = np.zeros(self.model.nv)
        out[self.columns] = v
        return out

    def frame_is_joint(self, link: str) -> bool:
        frame = self.model.frames[self.model.getFrameId(link, pin.BODY)]
        return bool(np.allclose(frame.placement.homogeneous, np.eye(4), atol=0.0))

    def fd_jacobian_rate(self, link: str, rf: Any, h: float = 1e-5) -> np.ndarray:
        """Central differences of pinocchio's frame Jacobian along ``q(t) = q + t qd``."""
        model, data = self.model, self.model.createData()
        f = model.getFrameId(link, pin.BODY)
        out = []
        for q, qd in zip(self.q, self.qd, strict=True):
            js = []
            for sign in (1.0, -1.0):
                qp = pin.integrate(model, self.pin_q(q), sign * h * self.pin_v(qd))
                js.append(pin.computeFrameJacobian(model, data, qp, f, rf)[:, self.columns])
            out.append((js[0] - js[1]) / (2 * h))
        return np.stack(out)


@pytest.fixture(scope="module", params=sorted(DOCUMENTS))
def case(request: pytest.FixtureRequest) -> Case:
    with jax.enable_x64(True):
        return Case(str(request.param))


def _close(actual: Any, expected: Any, tol: float = TOL) -> None:
    np.testing.assert_allclose(np.asarray(actual), np.asarray(expected), atol=tol, rtol=tol)


@pytest.mark.parametrize("rep", sorted(REPRESENTATIONS))
def test_jacobians_twists_and_accelerations_equal_pinocchio(case: Case, rep: str) -> None:
    tree, q, qd, qdd = case.tree, case.q, case.qd, case.qdd
    velocities = tree.velocities(q, qd, rep)
    for link in case.links:
        e = {key: case.expected[(link, rep, key)] for key in ("J", "V", "A", "C")}
        jacobian = tree.jacobian(q, link, representation=rep)
        _close(jacobian.matrix, e["J"])
        twist = tree.twist(q, qd, link, representation=rep)
        _close(twist.coordinates, e["V"])
        _close(velocities[link].coordinates, e["V"])
        _close(tree.acceleration(q, qd, qdd, link, rep).coordinates, e["A"])
        _close(tree.classical_acceleration(q, qd, qdd, link, rep).coordinates, e["C"])
        assert twist.semantics == jacobian.semantics == velocities[link].semantics
        assert (jacobian @ qd).semantics == twist.semantics


@pytest.mark.parametrize("rep", sorted(REPRESENTATIONS))
def test_jacobian_time_derivative_equals_pinocchio(case: Case, rep: str) -> None:
    mimic = bool(case.tree.mimic)
    for link in case.links:
        rate = case.tree.jacobian_time_derivative(case.q, case.qd, link, rep)
        assert rate.rate and rate.semantics == case.tree.jacobian(case.q, link, rep).semantics
        if not mimic or rep == "world":
            _close(rate.matrix, case.expected[(link, rep, "dJ")])
        elif case.frame_is_joint(link):
            _close(rate.matrix, case.expected[(link, rep, "dJ_joint")])
        else:
            _close(rate.matrix, case.fd_jacobian_rate(link, REPRESENTATIONS[rep]), 1e-6)


def test_jdot_qdot_plus_j_qddot_is_the_spatial_acceleration(case: Case) -> None:
    tree, q, qd, qdd = case.tree, case.q, case.qd, case.qdd
    link = case.links[0]
    for rep in ("local", "world"):
        bias = tree.jacobian_time_derivative(q, qd, link, rep) @ qd
        acceleration = tree.acceleration(q, qd, qdd, link, rep)
        assert bias.semantics == acceleration.semantics
        total = bias.coordinates + np.einsum("...ij,...j", tree.jacobian(q, link, rep).matrix, qdd)
        _close(total, acceleration.coordinates)
    with pytest.raises(TypeError, match="is not a spatial acceleration"):
        tree.jacobian_time_derivative(q, qd, link) @ qd


def test_joint_torques_are_pinocchios_jacobian_transpose_times_the_wrench(case: Case) -> None:
    tree, q = case.tree, case.q
    link = case.links[0]
    w = np.random.default_rng(3).normal(size=(3, 6))
    for rep in REPRESENTATIONS:
        jacobian = tree.jacobian(q, link, rep)
        s = jacobian.semantics
        wrench = gs.Wrench(
            gs.WrenchCoordinatesSemantics(s.point, s.body, "env", s.coordinate_frame), w
        )
        expected = np.einsum("nij,ni->nj", case.expected[(link, rep, "J")], w)
        _close(jacobian.joint_torques(wrench), expected)


def test_change_point_and_frame_reach_the_other_representations(case: Case) -> None:
    tree, q = case.tree, case.q
    link = case.links[0]
    lwa = tree.jacobian(q, link)
    pose = tree.pose(q, link)
    s = lwa.semantics
    base = tree.twist_semantics_in(link, "world").point
    to_base = gs.Position(
        gs.PositionCoordinatesSemantics(base, s.body, s.point, s.body, s.coordinate_frame),
        -pose.coordinates.translation(),
    )
    world = lwa.change_point(to_base)
    assert world.semantics == tree.jacobian(q, link, "world").semantics
    _close(world.matrix, case.expected[(link, "world", "J")])
    local = lwa.change_coordinate_frame(pose.orientation().inverse())
    assert local.semantics == tree.jacobian(q, link, "local").semantics
    _close(local.matrix, case.expected[(link, "local", "J")])


# ------------------------------------------------------------------------- single fixtures

ARM = robots.ROBOTS["arm_gripper"]


@pytest.fixture(scope="module")
def arm() -> gs.KinematicTree:
    return gs.KinematicTree.from_urdf(ARM)


def test_a_wrench_in_the_wrong_representation_is_refused_with_a_hint(arm: gs.KinematicTree) -> None:
    q = np.linspace(-0.5, 0.5, arm.dof)
    jacobian = arm.jacobian(q, "tcp", "local")
    base = arm.base
    wrong_point = gs.Wrench(gs.WrenchCoordinatesSemantics(base, "tcp", "env", "tcp"), np.ones(6))
    with pytest.raises(
        gs.SemanticError,
        match=r"(?s)The point of Wrench\(world_link\|tcp,env\).*"
        r"wrench.change_point\(Position\(tcp\|tcp,world_link\|tcp,\[tcp\]\)\)",
    ):
        jacobian.joint_torques(wrong_point)
    wrong_frame = gs.Wrench(gs.WrenchCoordinatesSemantics("tcp", "tcp", "env", base), np.ones(6))
    with pytest.raises(
        gs.SemanticError, match=r"(?s)Coordinate frame of .*change_coordinate_frame"
    ):
        jax.jit(lambda j, w: j.joint_torques(w))(jacobian, wrong_frame)
    wrong_body = gs.Wrench(
        gs.WrenchCoordinatesSemantics("tcp", "finger1", "env", "tcp"), np.ones(6)
    )
    with pytest.raises(gs.SemanticError, match="does no work"):
        jacobian.joint_torques(wrong_body)
    with pytest.raises(ValueError, match="representation must be one of 'local_world_aligned'"):
        arm.jacobian(q, "tcp", "body")
    with pytest.raises(ValueError, match=r"qdot must have shape \(\*batch, 8\)"):
        arm.twist(q, np.ones(3), "tcp")


def test_casadi_gives_the_same_twists_accelerations_and_rates(arm: gs.KinematicTree) -> None:
    import casadi

    rng = np.random.default_rng(5)
    q, qd, qdd = (rng.normal(size=arm.dof) for _ in range(3))
    sq, sqd, sqdd = (casadi.SX.sym(n, arm.dof) for n in ("q", "qd", "qdd"))
    outputs = {
        "twist": (
            arm.twist(sq, sqd, "tcp", "local").coordinates,
            arm.twist(q, qd, "tcp", "local").coordinates,
        ),
        "acc": (
            arm.acceleration(sq, sqd, sqdd, "finger2", "world").coordinates,
            arm.acceleration(q, qd, qdd, "finger2", "world").coordinates,
        ),
        "classical": (
            arm.classical_acceleration(sq, sqd, sqdd, "tcp").coordinates,
            arm.classical_acceleration(q, qd, qdd, "tcp").coordinates,
        ),
        "jdot": (
            arm.jacobian_time_derivative(sq, sqd, "tcp", "local").matrix,
            arm.jacobian_time_derivative(q, qd, "tcp", "local").matrix,
        ),
        "jacobian": (
            arm.jacobian(sq, "tcp", "world").matrix,
            arm.jacobian(q, "tcp", "world").matrix,
        ),
    }
    velocities = arm.velocities(sq, sqd)
    assert isinstance(velocities, gs.LinkTwists) and isinstance(velocities.coordinates, tuple)
    outputs["velocities"] = (
        velocities["finger2"].coordinates,
        arm.velocities(q, qd)["finger2"].coordinates,
    )
    for name, (expression, expected) in outputs.items():
        f = casadi.Function("f", [sq, sqd, sqdd], [expression])
        got = np.asarray(f(q, qd, qdd)).reshape(np.shape(expected))
        _close(got, expected, 1e-12)
        assert name


def test_link_twists_are_one_array_and_a_pytree(arm: gs.KinematicTree) -> None:
    q = jnp.zeros((2, arm.dof))
    qd = jnp.ones((2, arm.dof))
    twists = jax.jit(lambda q, qd: arm.velocities(q, qd, "local"))(q, qd)
    assert isinstance(twists, gs.LinkTwists)
    assert twists.coordinates.shape == (2, len(arm.links), 6)
    assert list(twists) == list(arm.links) and twists.batch_axes == (2,)
    assert str(twists["tcp"].semantics) == "Twist(tcp|tcp,world_link,[tcp])"
    leaves = jax.tree_util.tree_leaves(twists)
    assert len(leaves) == 1


def _normalised_hlo(lowered: Any) -> str:
    from test_zero_cost import _normalised_hlo as normalise

    return normalise(lowered)


def test_jacobian_change_point_and_frame_compile_to_the_bare_formula(arm: gs.KinematicTree) -> None:
    q = jnp.asarray(np.random.default_rng(0).normal(size=(64, arm.dof)))
    jacobian = arm.jacobian(q, "tcp")
    s = jacobian.semantics
    p = jnp.asarray(np.random.default_rng(1).normal(size=(64, 3)))
    position = gs.Position(
        gs.PositionCoordinatesSemantics("x", s.body, s.point, s.body, s.coordinate_frame), p
    )

    def program(j, p):  # type: ignore[no-untyped-def]
        return j.change_point(p).matrix

    checked = jax.jit(program).lower(jacobian, position)

    def program(m, p):  # type: ignore[no-untyped-def]  # noqa: F811
        rows = [m[..., i, :] for i in range(6)]
        px, py, pz = (c[..., None] for c in jnp.unstack(p, axis=-1))
        wx, wy, wz = rows[3:]
        moved = (
            rows[0] + (wy * pz - wz * py),
            rows[1] + (wz * px - wx * pz),
            rows[2] + (wx * py - wy * px),
        )
        return jnp.stack(jnp.broadcast_arrays(*moved, *rows[3:]), axis=-2)

    bare = jax.jit(program).lower(jacobian.matrix, p)
    assert _normalised_hlo(checked) == _normalised_hlo(bare)


def test_joint_torques_compile_to_the_bare_transpose_product(arm: gs.KinematicTree) -> None:
    q = jnp.asarray(np.random.default_rng(2).normal(size=(64, arm.dof)))
    jacobian = arm.jacobian(q, "tcp", "local")
    w = jnp.asarray(np.random.default_rng(3).normal(size=(64, 6)))
    wrench = gs.Wrench(gs.WrenchCoordinatesSemantics("tcp", "tcp", "env", "tcp"), w)

    def program(j, w):  # type: ignore[no-untyped-def]
        return j.joint_torques(w)

    checked = jax.jit(program).lower(jacobian, wrench)

    def program(m, w):  # type: ignore[no-untyped-def]  # noqa: F811
        return jnp.einsum("...ij,...i->...j", m, w)

    bare = jax.jit(program).lower(jacobian.matrix, w)
    assert _normalised_hlo(checked) == _normalised_hlo(bare)


def test_change_coordinate_frame_compiles_to_the_bare_rotation_of_the_columns(
    arm: gs.KinematicTree,
) -> None:
    q = jnp.asarray(np.random.default_rng(4).normal(size=(64, arm.dof)))
    jacobian = arm.jacobian(q, "tcp")
    s = jacobian.semantics
    rotation = gs.SO3.sample_uniform(jax.random.PRNGKey(5), (64,))
    orientation = gs.Orientation(
        gs.OrientationCoordinatesSemantics(s.coordinate_frame, "B", "f", "F", "f"), rotation
    )

    def program(j, o):  # type: ignore[no-untyped-def]
        return j.change_coordinate_frame(o).matrix

    checked = jax.jit(program).lower(jacobian, orientation)

    def program(m, r):  # type: ignore[no-untyped-def]  # noqa: F811
        w, x, y, z = (c[..., None] for c in jnp.unstack(r.parameters(), axis=-1))

        def rotate(v):  # type: ignore[no-untyped-def]  # v + w t + u x t, t = 2 u x v
            vx, vy, vz = v
            cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
            tx, ty, tz = cx + cx, cy + cy, cz + cz
            return (
                vx + w * tx + y * tz - z * ty,
                vy + w * ty + z * tx - x * tz,
                vz + w * tz + x * ty - y * tx,
            )

        rows = [m[..., i, :] for i in range(6)]
        return jnp.stack(jnp.broadcast_arrays(*rotate(rows[:3]), *rotate(rows[3:])), axis=-2)

    bare = jax.jit(program).lower(jacobian.matrix, rotation)
    checked_text, bare_text = _normalised_hlo(checked), _normalised_hlo(bare)
    assert checked_text == bare_text


# ------------------------------------------------------------------------- frame graph


def _fd_twist(before: gs.Pose, after: gs.Pose, h: float) -> np.ndarray:
    """``(v, ω)`` of a pose's point and frame, in its reference frame, by central differences."""
    ta, tb = np.asarray(before.coordinates.as_matrix()), np.asarray(after.coordinates.as_matrix())
    v = (tb[..., :3, 3] - ta[..., :3, 3]) / (2 * h)
    w = np.asarray(
        gs.SO3.from_matrix(
            jnp.asarray(tb[..., :3, :3] @ np.swapaxes(ta[..., :3, :3], -1, -2))
        ).log()
    )
    return np.concatenate([v, w / (2 * h)], axis=-1)


def test_graph_velocities_are_derivatives_of_graph_poses(arm: gs.KinematicTree) -> None:
    rng = np.random.default_rng(11)
    q0, qd = rng.normal(size=arm.dof), rng.normal(size=arm.dof)
    base = gs.Pose(
        gs.PoseCoordinatesSemantics.between(arm.base, "world"),
        gs.SE3.from_rpy(0.1, -0.2, 0.3, jnp.asarray([0.5, 0.1, 0.2])),
    )
    times = jnp.asarray([0.0, 1.0, 2.5])
    samples = gs.SE3.exp(jnp.asarray(rng.normal(size=(3, 6))))
    camera = gs.PoseTrajectory(
        times, gs.Pose(gs.PoseCoordinatesSemantics.between("camera", "world"), samples)
    )
    h, t = 1e-6, 1.7

    def graph(q: np.ndarray, qdot: Any = None) -> gs.FrameGraph:
        return gs.FrameGraph([base, camera]).add_robot(arm, q, qdot)

    g = graph(q0, qd)
    twist = g.velocity("tcp", "world")
    assert str(twist.semantics) == "Twist(tcp|tcp,world,[world])"
    fd = _fd_twist(
        graph(q0 - h * qd).pose("tcp", "world"), graph(q0 + h * qd).pose("tcp", "world"), h
    )
    _close(twist.coordinates, fd, 1e-7)
    moving, valid = g.velocity("camera", "world", time=t)
    assert bool(valid) and str(moving.semantics) == "Twist(camera|camera,world,[world])"
    before, after = (
        g.pose("camera", "world", time=t - h)[0],
        g.pose("camera", "world", time=t + h)[0],
    )
    _close(moving.coordinates, _fd_twist(before, after, h), 1e-7)
    # Through a robot edge and a moving one, at another point and in another frame.
    relative, _ = g.velocity("finger2", "camera", point="tcp", frame="camera", time=t)
    assert str(relative.semantics) == "Twist(tcp|finger2,camera,[camera])"
    lookups = []
    for sign in (-1.0, 1.0):
        gg = graph(q0 + sign * h * qd)
        tcp_cam = gg.pose("tcp", "camera", time=t + sign * h)[0]
        fin_cam = gg.pose("finger2", "camera", time=t + sign * h)[0]
        lookups.append((tcp_cam, fin_cam))
    omega = _fd_twist(lookups[0][1], lookups[1][1], h)[3:]
    # tcp is not fixed to finger2: its velocity as a point of finger2 is finger2's origin
    # velocity plus ω × (p_tcp - p_finger2), all in the camera frame.
    p_tcp = np.asarray(g.pose("tcp", "camera", time=t)[0].coordinates.translation())
    p_fin = np.asarray(g.pose("finger2", "camera", time=t)[0].coordinates.translation())
    v_fin = _fd_twist(lookups[0][1], lookups[1][1], h)[:3]
    _close(
        relative.coordinates, np.concatenate([v_fin + np.cross(omega, p_tcp - p_fin), omega]), 1e-6
    )
    with pytest.raises(
        gs.FrameLookupError, match="has no velocity: the robot was added without qdot"
    ):
        graph(q0).velocity("tcp", "world")
    still = gs.FrameGraph([base]).velocity(arm.base, "world")
    _close(still.coordinates, np.zeros(6))


def test_the_vectorised_kernel_gives_pinocchios_twists_and_rates(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from geosem_jax.kinematics import _model

    reference = Case("arm_gripper")
    monkeypatch.setattr(_model, "UNROLL_MAX_JOINTS", -1)  # trees above it use that kernel
    tree = gs.KinematicTree.from_urdf(DOCUMENTS["arm_gripper"][0])
    q, qd, qdd = reference.q, reference.qd, reference.qdd
    for rep in ("local", "world"):
        twists = tree.velocities(q, qd, rep)
        for link in reference.links:
            _close(twists[link].coordinates, reference.expected[(link, rep, "V")])
            _close(
                tree.acceleration(q, qd, qdd, link, rep).coordinates,
                reference.expected[(link, rep, "A")],
            )
        _close(
            tree.jacobian_time_derivative(q, qd, "finger2", rep).matrix,
            reference.expected[("finger2", rep, "dJ_joint")],
        )
