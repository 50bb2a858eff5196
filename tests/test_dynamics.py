"""Dynamics of trees and chains against pinocchio (float64): RNEA, CRBA, ABA, gravity, bias,
centre of mass, centroidal momentum and its matrix, derivatives, external wrenches.

The formulas are written once and evaluated on JAX arrays or CasADi values (the same code, an
adapter apart). Compiling the JAX kernels of a 40-joint tree takes minutes on the shared test
machine, so the comparisons on every fixture evaluate them on CasADi numbers (``casadi.DM``,
float64, no compilation); the JAX path is compared with pinocchio, ``jax.jacfwd`` included, on
the small robots, and with the CasADi numbers.
"""

import math
from typing import Any

import casadi
import dynamics_robots
import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest
from _tolerances import tolerance

import geosem_jax as gs

TOL = tolerance(np.float64).dynamics
NAMES = ["g1", *dynamics_robots.ROBOTS]


class Case:
    """A tree, its pinocchio model (``mimic=True``), and the maps between their vectors."""

    def __init__(self, name: str) -> None:
        if name == "g1":
            path = dynamics_robots.g1_urdf()
            if path is None:
                pytest.skip("example-robot-data's G1 is not installed")
            self.tree = gs.KinematicTree.from_urdf(path)
            self.model = pin.buildModelFromUrdf(path, mimic=True)
        else:
            xml = dynamics_robots.ROBOTS[name]
            self.tree = gs.KinematicTree.from_urdf(xml)
            self.model = pin.buildModelFromXML(xml, mimic=True)
        self.data = self.model.createData()
        model, tree = self.model, self.tree
        assert model.nv == tree.dof
        self.ids = [model.getJointId(name) for name in tree.joint_names]
        self.v_index = np.array([model.idx_vs[i] for i in self.ids])

    def pin_q(self, q: np.ndarray) -> np.ndarray:
        out = np.zeros(self.model.nq)
        for value, joint in zip(q, self.ids, strict=True):
            index, size = self.model.idx_qs[joint], self.model.nqs[joint]
            if size == 1:
                out[index] = value
            else:  # continuous: (cos, sin)
                out[index : index + 2] = (math.cos(value), math.sin(value))
        return out

    def pin_v(self, v: np.ndarray) -> np.ndarray:
        out = np.zeros(self.model.nv)
        out[self.v_index] = v
        return out

    def ours(self, v: np.ndarray) -> np.ndarray:
        """A pinocchio velocity-space vector (or the last axis of an array) in our order."""
        return np.asarray(v)[..., self.v_index]

    def sample(self, rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
        tree = self.tree
        lower = np.where(np.isfinite(tree.lower), tree.lower, -np.pi)
        upper = np.where(np.isfinite(tree.upper), tree.upper, np.pi)
        q = rng.uniform(lower, upper, (n, tree.dof))
        return q, rng.normal(size=(n, tree.dof)), rng.normal(size=(n, tree.dof))


@pytest.fixture(scope="module", params=NAMES)
def case(request: pytest.FixtureRequest) -> Case:
    return Case(request.param)


def _close(actual: Any, expected: Any, scale: float = 1.0) -> None:
    np.testing.assert_allclose(np.asarray(actual), expected, rtol=TOL * scale, atol=TOL * scale)


ROUND_TRIP = 1e3
"""``forward_dynamics(inverse_dynamics(qddot)) == qddot`` loses the digits of the condition
number of ``M`` (~1e5 for the G1's finger links): the tolerance is scaled by this."""


class Numbers:
    """The results of one method on CasADi numbers, sample by sample, stacked."""

    def __init__(self, tree: gs.KinematicTree) -> None:
        self.tree = tree

    def __getattr__(self, name: str) -> Any:
        method = getattr(self.tree, name)

        def call(*args: Any, **kwargs: Any) -> Any:
            rows = []
            for sample in zip(*args, strict=True):
                out = method(*(casadi.DM(np.asarray(x, np.float64)) for x in sample), **kwargs)
                value = out.coordinates if isinstance(out, gs.Relation) else out
                value = np.asarray(value, np.float64)
                rows.append(value[:, 0] if value.ndim == 2 and value.shape[1] == 1 else value)
            return np.stack(rows)

        return call


def test_everything_matches_pinocchio(case: Case) -> None:
    """rnea, crba (symmetrised), aba (or M⁻¹(τ - b) with mimic joints), generalized
    gravity, nonLinearEffects, centerOfMass, computeCentroidalMomentum and ccrba."""
    tree, model, data = case.tree, case.model, case.data
    rng = np.random.default_rng(len(tree.joint_names))
    q, v, a = case.sample(rng, 3)
    numbers = Numbers(tree)
    tau = numbers.inverse_dynamics(q, v, a)
    mass = numbers.mass_matrix(q)
    gravity = numbers.gravity_torques(q)
    bias = numbers.bias_torques(q, v)
    momentum = numbers.centroidal_momentum(q, v)
    cmm = numbers.centroidal_momentum_matrix(q)
    qdd = numbers.forward_dynamics(q, v, tau)
    com = tree.center_of_mass(casadi.DM(q[0]))
    base = tree.labels[tree.base]
    assert com.semantics == gs.PositionCoordinatesSemantics(
        "com", tree.name, base[0], base[1], base[0]
    )
    assert tree.centroidal_momentum(
        casadi.DM(q[0]), casadi.DM(v[0])
    ).semantics == gs.MomentumCoordinatesSemantics("com", tree.name, base[1], base[0])
    for i in range(len(q)):
        qp, vp, ap = case.pin_q(q[i]), case.pin_v(v[i]), case.pin_v(a[i])
        _close(tau[i], case.ours(pin.rnea(model, data, qp, vp, ap)))
        if not tree.mimic:
            m = pin.crba(model, data, qp)
            m = np.triu(m) + np.triu(m, 1).T
        else:
            # pinocchio 4.1's crba disagrees with its own rnea on some mimic layouts (by 5e-5
            # on random30): the oracle is the mass matrix of pinocchio's rnea, column by column
            zero = np.zeros(model.nv)
            rest = pin.rnea(model, data, qp, zero, zero)
            m = np.stack(
                [pin.rnea(model, data, qp, zero, e) - rest for e in np.eye(model.nv)], axis=1
            )
        _close(mass[i], m[np.ix_(case.v_index, case.v_index)])
        _close(gravity[i], case.ours(pin.computeGeneralizedGravity(model, data, qp)))
        nle = pin.nonLinearEffects(model, data, qp, vp)
        _close(bias[i], case.ours(nle))
        if not tree.mimic:
            expected = pin.aba(model, data, qp, vp, case.pin_v(tau[i]))
        else:  # pinocchio's aba refuses mimic joints
            expected = np.linalg.solve(m, case.pin_v(np.asarray(tau[i])) - nle)
        _close(qdd[i], case.ours(expected), ROUND_TRIP)  # a solve: cond(M) digits lost
        _close(numbers.center_of_mass(q[i : i + 1])[0], pin.centerOfMass(model, data, qp))
        _close(momentum[i], pin.computeCentroidalMomentum(model, data, qp, vp).vector)
        _close(cmm[i], pin.ccrba(model, data, qp, vp)[:, case.v_index])
    # forward dynamics inverts inverse dynamics
    _close(qdd, a, ROUND_TRIP)
    if not tree.mimic:
        _close(numbers.forward_dynamics(q, v, tau, method="cholesky"), a, ROUND_TRIP)
    _close(tree.total_mass, data.mass[0])


def test_rnea_derivatives_match_pinocchio(x64: None) -> None:
    """``jax.jacfwd`` of inverse_dynamics against ``computeRNEADerivatives``."""
    case = Case("arm7")
    tree, model, data = case.tree, case.model, case.data
    q, v, a = (x[0] for x in case.sample(np.random.default_rng(3), 1))
    jac = jax.jacfwd(tree.inverse_dynamics, argnums=(0, 1, 2))(q, v, a)
    dq, dv, da = pin.computeRNEADerivatives(
        model, data, case.pin_q(q), case.pin_v(v), case.pin_v(a)
    )
    ix = np.ix_(case.v_index, case.v_index)
    _close(jac[0], dq[ix])
    _close(jac[1], dv[ix])
    _close(jac[2], np.triu(da)[ix] + np.triu(da, 1).T[ix])


def test_external_wrenches_at_other_points_and_frames_match_pinocchios_fext(x64: None) -> None:
    case = Case("humanoid44")
    tree, model, data = case.tree, case.model, case.data
    rng = np.random.default_rng(5)
    q, v, a = (x[0] for x in case.sample(rng, 1))
    qp = case.pin_q(q)
    pin.framesForwardKinematics(model, data, qp)
    # (link on which the wrench acts, point frame, coordinate frame)
    specs = [
        ("left_leg_foot", "left_leg_sole", "pelvis"),
        ("right_arm_link7", "right_hand_f1_l2", "right_arm_link3"),
        ("left_gripper_finger2", "left_gripper_finger2", "left_gripper_hand"),
    ]
    wrenches, fext = {}, [pin.Force.Zero() for _ in range(model.njoints)]
    for link, point, frame in specs:
        coords = rng.normal(size=6)
        wrenches[link] = gs.Wrench(
            gs.WrenchCoordinatesSemantics(point, link, "world", frame), coords
        )
        o_frame = data.oMf[model.getFrameId(frame)]
        o_point = data.oMf[model.getFrameId(point)].translation
        f_world = o_frame.rotation @ coords[:3]
        t_world = o_frame.rotation @ coords[3:]
        frame_id = model.getFrameId(link)
        joint = model.frames[frame_id].parentJoint
        o_joint = data.oMi[joint]
        # moment about the joint origin, then the joint frame
        t_joint = t_world + np.cross(o_point - o_joint.translation, f_world)
        local = pin.Force(o_joint.rotation.T @ f_world, o_joint.rotation.T @ t_joint)
        fext[joint] = fext[joint] + local
    expected = pin.rnea(model, data, qp, case.pin_v(v), case.pin_v(a), fext)
    _close(tree.inverse_dynamics(q, v, a, external_wrenches=wrenches), case.ours(expected))
    # and forward dynamics sees the same wrenches
    tau = tree.inverse_dynamics(q, v, a, external_wrenches=wrenches)
    _close(tree.forward_dynamics(q, v, tau, external_wrenches=wrenches), a)
    # a wrench on another body is caught
    wrong = {"left_leg_foot": wrenches["right_arm_link7"]}
    with pytest.raises(gs.SemanticError, match="has to be the body left_leg_foot"):
        tree.inverse_dynamics(q, v, a, external_wrenches=wrong)
    unknown = gs.Wrench(
        gs.WrenchCoordinatesSemantics("contact", "left_leg_foot", "world", "pelvis"), np.ones(6)
    )
    with pytest.raises(gs.SemanticError, match="point contact"):
        tree.inverse_dynamics(q, v, a, external_wrenches={"left_leg_foot": unknown})


def test_chain_is_the_serial_robot(x64: None) -> None:
    case = Case("arm7")
    chain = case.tree.chain("arm_flange")
    q, v, a = case.sample(np.random.default_rng(9), 2)
    _close(chain.inverse_dynamics(q, v, a), case.tree.inverse_dynamics(q, v, a))
    _close(chain.mass_matrix(q), case.tree.mass_matrix(q))
    _close(chain.forward_dynamics(q, v, chain.inverse_dynamics(q, v, a)), a)


def test_gravity_argument(x64: None) -> None:
    case = Case("quadruped")
    tree = case.tree
    q = case.sample(np.random.default_rng(1), 2)[0]
    g = np.array([0.3, -0.2, -9.7])
    case.model.gravity.linear = g
    expected = [pin.computeGeneralizedGravity(case.model, case.data, case.pin_q(x)) for x in q]
    case.model.gravity.linear = np.array([0.0, 0.0, -9.81])
    _close(tree.gravity_torques(q, gravity=g), case.ours(np.stack(expected)))
    _close(tree.gravity_torques(q, gravity=np.stack([g, g])), case.ours(np.stack(expected)))
    _close(tree.gravity_torques(q, gravity=np.zeros(3)), np.zeros((2, tree.dof)))
    with pytest.raises(ValueError, match="gravity must have shape"):
        tree.gravity_torques(q, gravity=np.zeros(2))
    with pytest.raises(TypeError, match="gravity must be a gs.LinearAcceleration"):
        tree.gravity_torques(q, gravity=gs.Twist.of("trunk", "trunk", "w", np.zeros(6)))


def test_jit_vmap_grad_float32_and_casadi() -> None:
    case = Case("arm_gripper")
    tree = case.tree
    q, v, a = (x.astype(np.float32) for x in case.sample(np.random.default_rng(2), 4))
    tau = tree.inverse_dynamics(q, v, a)
    assert tau.dtype == jnp.float32 and tau.shape == (4, tree.dof)
    jitted = jax.jit(tree.inverse_dynamics)(q, v, a)
    tol = tolerance(np.float32)
    np.testing.assert_allclose(jitted, tau, rtol=tol.dynamics, atol=tol.dynamics)
    mapped = jax.vmap(tree.inverse_dynamics)(q, v, a)
    np.testing.assert_allclose(mapped, tau, rtol=tol.dynamics, atol=tol.dynamics)
    grad = jax.grad(lambda q: tree.bias_torques(q, v[0]).sum())(q[0])
    assert np.all(np.isfinite(grad))
    with jax.enable_x64(True):
        q64, v64, a64 = (x.astype(np.float64) for x in (q, v, a))
        np.testing.assert_allclose(
            tau, tree.inverse_dynamics(q64, v64, a64), rtol=tol.dynamics, atol=tol.dynamics
        )
        import casadi

        qs, vs, as_ = (casadi.SX.sym(n, tree.dof) for n in ("q", "v", "a"))
        function = casadi.Function(
            "dynamics",
            [qs, vs, as_],
            [tree.inverse_dynamics(qs, vs, as_), tree.mass_matrix(qs), tree.gravity_torques(qs)],
        )
        t_c, m_c, g_c = (np.asarray(x) for x in function(q64[0], v64[0], a64[0]))
        _close(t_c[:, 0], tree.inverse_dynamics(q64[0], v64[0], a64[0]))
        _close(m_c, tree.mass_matrix(q64[0]))
        _close(g_c[:, 0], tree.gravity_torques(q64[0]))
        fd = tree.forward_dynamics(qs, vs, tree.inverse_dynamics(qs, vs, as_))
        _close(
            np.asarray(casadi.Function("fd", [qs, vs, as_], [fd])(q64[0], v64[0], a64[0]))[:, 0],
            a64[0],
        )


def test_bad_arguments_are_named() -> None:
    tree = Case("arm7").tree
    q = np.zeros(tree.dof)
    with pytest.raises(ValueError, match="qdot must have shape"):
        tree.inverse_dynamics(q, np.zeros(3), q)
    with pytest.raises(ValueError, match="do not broadcast"):
        tree.inverse_dynamics(q, np.zeros((2, tree.dof)), np.zeros((3, tree.dof)))
    with pytest.raises(ValueError, match="method must be"):
        tree.forward_dynamics(q, q, q, method="lu")
    gripper = Case("arm_gripper").tree
    with pytest.raises(ValueError, match="mimic joints"):
        gripper.forward_dynamics(np.zeros(8), np.zeros(8), np.zeros(8), method="aba")
    massless = gs.KinematicTree.from_urdf(
        '<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="continuous">'
        '<parent link="a"/><child link="b"/></joint></robot>'
    )
    with pytest.raises(ValueError, match="no mass"):
        massless.center_of_mass(np.zeros(1))
    np.testing.assert_array_equal(massless.inverse_dynamics([0.3], [1.0], [2.0]), [0.0])
