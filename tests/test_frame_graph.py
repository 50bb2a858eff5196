"""The frame graph: lookups against NumPy 4x4 matrices composed by hand, errors, time, cost."""

import json
import os
import subprocess
import sys

import chex
import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg
from _tolerances import Tolerance, tolerance
from hypothesis import given, settings
from hypothesis import strategies as st
from robots import ROBOTS
from scipy.spatial.transform import Rotation, Slerp
from test_zero_cost import _normalised_hlo
from urdf_cases import pinocchio_configuration

import geosem_jax as gs

S = gs.PoseCoordinatesSemantics


def _frame(name: str) -> tuple[str, str, str]:
    return (name, name, name.upper())


def _random_matrix(rng: np.random.Generator) -> np.ndarray:
    """A random homogeneous matrix (scipy's uniform rotation, translation in [-1, 1])."""
    matrix = np.eye(4)
    matrix[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    matrix[:3, 3] = rng.uniform(-1.0, 1.0, 3)
    return matrix


def _pose(child: str, parent: str, matrix: np.ndarray) -> gs.Pose:
    """``Pose((child,[child])|CHILD,(parent,[parent])|PARENT,[parent])``: ``T_parent_child``."""
    semantics = S(child, child, child.upper(), parent, parent, parent.upper(), parent)
    return gs.Pose(semantics, gs.SE3.from_matrix(jnp.asarray(matrix)))


def _matrix(pose: gs.Pose) -> np.ndarray:
    return np.asarray(pose.coordinates.as_matrix())


def _expected(of: str, wrt: str) -> gs.PoseCoordinatesSemantics:
    return S(of, of, of.upper(), wrt, wrt, wrt.upper(), wrt)


class _Forest:
    """A random forest and its oracle: ``world[i] = T_root_i`` composed by hand in NumPy.

    Frame ``i > 0`` hangs below ``parents[i - 1] < i``, or starts a new tree when that is
    ``-1``; a frame no edge touches is not in the graph. The edge is stored as
    ``Pose(i wrt parent)`` holding ``T_parent_i`` or, flipped, ``Pose(parent wrt i)`` holding
    ``inv(T_parent_i)``; edges are added in a random order.
    """

    def __init__(self, parents: list[int], flips: list[bool], seed: int) -> None:
        rng = np.random.default_rng(seed)
        self.size = len(parents) + 1
        self.names = [f"f{i}" for i in range(self.size)]
        self.root = [0]
        self.world = [np.eye(4)]
        self.present: set[int] = set()
        edges = []
        for i, (parent, flip) in enumerate(zip(parents, flips, strict=True), start=1):
            if parent < 0:
                self.root.append(i)
                self.world.append(np.eye(4))
                continue
            local = _random_matrix(rng)
            self.root.append(self.root[parent])
            self.world.append(self.world[parent] @ local)
            self.present |= {i, parent}
            if flip:
                edges.append(_pose(self.names[parent], self.names[i], np.linalg.inv(local)))
            else:
                edges.append(_pose(self.names[i], self.names[parent], local))
        self.edges = [edges[k] for k in rng.permutation(len(edges))]


forests = st.integers(1, 10).flatmap(
    lambda n: st.tuples(
        st.lists(st.integers(-1, n - 1), min_size=n, max_size=n).map(
            lambda ps: [min(p, i) for i, p in enumerate(ps)]
        ),
        st.lists(st.booleans(), min_size=n, max_size=n),
        st.integers(0, 2**31 - 1),
    )
)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(forest=forests, data=st.data())
def test_random_forests_answer_every_query_as_numpy_and_refuse_every_wrong_one(
    forest: tuple[list[int], list[bool], int], data: st.DataObject
) -> None:
    parents, flips, seed = forest
    tol = tolerance(np.float64)
    with jax.enable_x64(True):
        f = _Forest(parents, flips, seed)
        graph = gs.FrameGraph(f.edges)
        for _ in range(4):
            of = data.draw(st.integers(0, f.size - 1))
            wrt = data.draw(st.integers(0, f.size - 1))
            a, b = f.names[of], f.names[wrt]
            if not {of, wrt} <= f.present:
                with pytest.raises(gs.FrameLookupError, match="names no frame"):
                    graph.pose(a, b)
            elif f.root[of] != f.root[wrt]:
                with pytest.raises(gs.FrameLookupError, match="are not connected"):
                    graph.pose(a, b)
            else:
                pose = graph.pose(a, b)  # no false positive: a connected query never raises
                assert pose.semantics == _expected(a, b)
                expected = np.linalg.inv(f.world[wrt]) @ f.world[of]
                np.testing.assert_allclose(_matrix(pose), expected, atol=tol.value, rtol=tol.value)
        with pytest.raises(gs.FrameLookupError, match="names no frame"):
            graph.pose(f"g{f.size}", f.names[0])
        # A new edge between two frames: refused exactly when they are connected already.
        x = data.draw(st.integers(0, f.size - 1))
        y = data.draw(st.integers(0, f.size - 1).filter(lambda k: k != x))
        new = _pose(f.names[x], f.names[y], np.eye(4))
        if f.root[x] == f.root[y]:
            with pytest.raises(gs.SemanticError, match="already connected by the path"):
                graph.add(new)
        else:
            joined = graph.add(new)
            np.testing.assert_allclose(
                _matrix(joined.pose(f.names[x], f.names[y])), np.eye(4), atol=tol.value
            )


def _chain_graph(rng: np.random.Generator) -> tuple[gs.FrameGraph, dict[str, np.ndarray]]:
    """w <- a <- b, w <- c (stored inverted): frames' ``T_w_x`` composed in NumPy."""
    t_w_a, t_a_b, t_w_c = (_random_matrix(rng) for _ in range(3))
    graph = gs.FrameGraph(
        [_pose("a", "w", t_w_a), _pose("b", "a", t_a_b), _pose("w", "c", np.linalg.inv(t_w_c))]
    )
    return graph, {"w": np.eye(4), "a": t_w_a, "b": t_w_a @ t_a_b, "c": t_w_c}


def test_lookup_equals_the_hand_composition_and_numpy(dtype: np.dtype, tol: Tolerance) -> None:
    rng = np.random.default_rng(3)
    graph, world = _chain_graph(rng)
    b_a, a_w, w_c = graph.edges[1], graph.edges[0], graph.edges[2]
    by_hand = gs.compose(w_c, gs.compose(a_w, b_a))
    looked_up = graph.pose("b", "c")
    assert looked_up.semantics == by_hand.semantics == _expected("b", "c")
    np.testing.assert_allclose(_matrix(looked_up), _matrix(by_hand), atol=tol.jit)
    np.testing.assert_allclose(
        _matrix(looked_up), np.linalg.inv(world["c"]) @ world["b"], atol=tol.oracle
    )
    jitted = jax.jit(lambda g: g.pose("c", "b"))(graph)
    np.testing.assert_allclose(
        _matrix(jitted), np.linalg.inv(world["b"]) @ world["c"], atol=tol.oracle
    )


def test_a_frame_is_named_by_its_point_or_its_triple_and_ambiguity_is_refused() -> None:
    rng = np.random.default_rng(4)
    first = gs.Pose(S("a", "a", "A", "w", "w", "W", "w"), gs.SE3.from_matrix(_random_matrix(rng)))
    second = gs.Pose(S("a", "a", "B", "w", "w", "W", "w"), gs.SE3.from_matrix(_random_matrix(rng)))
    graph = gs.FrameGraph([first, second])
    with pytest.raises(gs.FrameLookupError, match=r"'a' names 2 frames: \(a,\[a\]\)\|A"):
        graph.pose("a", "w")
    pose = graph.pose(("a", "a", "B"), "w")
    np.testing.assert_allclose(_matrix(pose), _matrix(second))
    assert pose.semantics == second.semantics
    between = graph.pose(("a", "a", "B"), ("a", "a", "A"))
    np.testing.assert_allclose(
        _matrix(between),
        np.linalg.inv(_matrix(first)) @ _matrix(second),
        atol=tolerance(between.coordinates.dtype).oracle,
    )
    with pytest.raises(gs.FrameLookupError, match=r"closest known: \(a,\[a\]\)\|A"):
        graph.pose(("a", "a", "AA"), "w")
    with pytest.raises(TypeError, match="triple of str"):
        graph.pose(("a", "A"), "w")
    assert ("a", "a", "B") in graph and "w" in graph and "a" not in graph
    assert graph.frames == (("w", "w", "W"), ("a", "a", "A"), ("a", "a", "B"))
    assert graph.edges == (first, second)


def test_unknown_frames_name_the_closest_known_ones() -> None:
    graph, _ = _chain_graph(np.random.default_rng(5))
    graph = graph.add(_pose("camera", "b", np.eye(4)))
    with pytest.raises(gs.FrameLookupError, match=r"'camra' names no frame.*\(camera,\[camera\]\)"):
        graph.pose("camra", "w")
    with pytest.raises(gs.FrameLookupError, match=r"known frames: \[\(w,\[w\]\)\|W"):
        graph.pose("zzzzzz", "w")
    error = pytest.raises(gs.FrameLookupError, graph.pose, "w", "cam").value
    assert isinstance(error, gs.SemanticError) and "(wrt)" in str(error)


def test_disconnected_frames_list_both_components() -> None:
    graph, _ = _chain_graph(np.random.default_rng(6))
    graph = graph.add(_pose("y", "x", np.eye(4)))
    with pytest.raises(gs.FrameLookupError) as info:
        jax.jit(lambda g: g.pose("y", "b"))(graph)  # raised while tracing
    message = str(info.value)
    assert "(y,[y])|Y is connected to [(x,[x])|X, (y,[y])|Y]" in message
    assert "(b,[b])|B to [(w,[w])|W, (a,[a])|A, (b,[b])|B, (c,[c])|C]" in message


def test_loops_are_refused_naming_the_existing_path() -> None:
    graph, _ = _chain_graph(np.random.default_rng(7))
    with pytest.raises(gs.SemanticError) as info:
        graph.add(_pose("c", "b", np.eye(4)))
    assert "(b,[b])|B -> (a,[a])|A -> (w,[w])|W -> (c,[c])|C" in str(info.value)
    assert "Pose((a,[a])|A,(w,[w])|W,[w])" in str(info.value)
    with pytest.raises(gs.SemanticError, match="already connected"):
        graph.add(graph.edges[0])  # the same edge twice
    with pytest.raises(gs.SemanticError, match="both"):
        graph.add(_pose("q", "q", np.eye(4)))
    with pytest.raises(TypeError, match="gs.Pose or a gs.PoseTrajectory"):
        graph.add(gs.SE3.identity())  # type: ignore[arg-type]


def test_bad_coordinates_and_labels_are_refused_by_the_relations() -> None:
    with pytest.raises(ValueError, match="label"):
        gs.FrameGraph([gs.Pose(S("a b,", "a", "A", "w", "w", "W", "w"), gs.SE3.identity())])
    with pytest.raises(gs.SemanticError):
        gs.FrameGraph([gs.Pose(S("a", "x", "A", "w", "w", "W", "w"), gs.SE3.identity())])
    with pytest.raises(ValueError, match="rotation"):
        gs.FrameGraph([_pose("a", "w", np.diag([2.0, 1.0, 1.0, 1.0]))])


def test_the_pose_of_a_frame_wrt_itself_is_the_identity_with_its_semantics() -> None:
    graph, _ = _chain_graph(np.random.default_rng(8))
    pose = graph.pose("b", "b")
    assert pose.semantics == _expected("b", "b")
    np.testing.assert_array_equal(_matrix(pose), np.eye(4))
    timed, valid = graph.pose("b", "b", time=jnp.zeros((3,)))
    assert timed.batch_axes == (3,) and bool(valid.all())


def test_express_changes_the_coordinate_frame_with_the_graphs_orientations(
    dtype: np.dtype, tol: Tolerance
) -> None:
    graph, world = _chain_graph(np.random.default_rng(9))
    xi = np.random.default_rng(10).normal(size=(5, 6))
    twist = gs.Twist(gs.TwistCoordinatesSemantics("p", "P", "Q", "b"), jnp.asarray(xi, dtype))
    expressed = graph.express(twist, "c")
    assert expressed.semantics == gs.TwistCoordinatesSemantics("p", "P", "Q", "c")
    r_c_b = (np.linalg.inv(world["c"]) @ world["b"])[:3, :3]
    expected = np.concatenate([xi[:, :3] @ r_c_b.T, xi[:, 3:] @ r_c_b.T], axis=-1)
    np.testing.assert_allclose(np.asarray(expressed), expected, atol=tol.oracle)
    force = gs.Force(gs.ForceCoordinatesSemantics("p", "P", "Q", "w"), jnp.asarray(xi[0, :3]))
    np.testing.assert_allclose(np.asarray(graph.express(force, "w")), xi[0, :3], atol=tol.value)
    with pytest.raises(gs.FrameLookupError, match=r"orientation frame \[nowhere\]"):
        graph.express(
            gs.Force(gs.ForceCoordinatesSemantics("p", "P", "Q", "nowhere"), xi[0, :3]), "w"
        )
    with pytest.raises(TypeError, match="vector relation"):
        graph.express(graph.edges[0], "w")  # type: ignore[arg-type]


# -- time -------------------------------------------------------------------------------------


def test_interpolate_is_the_se3_geodesic_and_slerp(x64: None) -> None:
    rng = np.random.default_rng(11)
    a_m, b_m = (
        np.stack([_random_matrix(rng) for _ in range(6)]),
        np.stack([_random_matrix(rng) for _ in range(6)]),
    )
    alpha = rng.uniform(0.0, 1.0, 6)
    semantics = S("o", "o", "O", "w", "w", "W", "w")
    a = gs.Pose(semantics, gs.SE3.from_matrix(a_m))
    b = gs.Pose(semantics, gs.SE3.from_matrix(b_m))
    result = gs.interpolate(a, b, alpha)
    assert result.semantics == semantics
    tol = tolerance(np.float64)
    for k in range(6):
        geodesic = a_m[k] @ scipy.linalg.expm(
            alpha[k] * scipy.linalg.logm(np.linalg.inv(a_m[k]) @ b_m[k]).real
        )
        np.testing.assert_allclose(_matrix(result)[k], geodesic, atol=tol.oracle)
        slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([a_m[k, :3, :3], b_m[k, :3, :3]])))
        np.testing.assert_allclose(
            _matrix(result)[k, :3, :3], slerp(alpha[k]).as_matrix(), atol=tol.oracle
        )
    orientation = gs.interpolate(a.orientation(), b.orientation(), alpha)
    np.testing.assert_allclose(
        np.asarray(orientation.coordinates.as_matrix()), _matrix(result)[:, :3, :3], atol=tol.value
    )
    np.testing.assert_allclose(_matrix(gs.interpolate(a, b, 0.0)), a_m, atol=tol.value)
    np.testing.assert_allclose(_matrix(gs.interpolate(a, b, 1.0)), b_m, atol=tol.value)


def test_interpolate_needs_equal_semantics() -> None:
    a = gs.Pose(S("o", "o", "O", "w", "w", "W", "w"), gs.SE3.identity())
    b = gs.Pose(S("o", "o", "O", "v", "v", "V", "v"), gs.SE3.identity())
    with pytest.raises(gs.SemanticError, match=r"Interpolation of .* is NOK since") as info:
        jax.jit(gs.interpolate)(a, b, 0.5)
    assert "The ref_body of Pose((o,[o])|O,(w,[w])|W,[w]) and Pose((o,[o])|O,(v,[v])|V,[v])" in (
        str(info.value)
    )
    with pytest.raises(TypeError, match="two Poses or two Orientations"):
        gs.interpolate(a, a.orientation(), 0.5)  # type: ignore[arg-type]
    with gs.checks("off"):
        gs.interpolate(a, b, 0.5)


def _trajectory(rng: np.random.Generator, times: np.ndarray, batch: tuple[int, ...] = ()):
    matrices = np.stack([_random_matrix(rng) for _ in range(len(times) * int(np.prod(batch)))])
    matrices = matrices.reshape(len(times), *batch, 4, 4)
    pose = gs.Pose(S("o", "o", "O", "w", "w", "W", "w"), gs.SE3.from_matrix(matrices))
    return gs.PoseTrajectory(times, pose), matrices


def _geodesic(a: np.ndarray, b: np.ndarray, alpha: float) -> np.ndarray:
    return a @ scipy.linalg.expm(alpha * scipy.linalg.logm(np.linalg.inv(a) @ b).real)


def test_pose_trajectory_checks_its_times_eagerly() -> None:
    rng = np.random.default_rng(12)
    _, matrices = _trajectory(rng, np.arange(3.0))
    pose = gs.Pose(S("o", "o", "O", "w", "w", "W", "w"), gs.SE3.from_matrix(matrices))
    with pytest.raises(ValueError, match=r"strictly increasing; times\[2\] = 1.0 follows"):
        gs.PoseTrajectory([0.0, 2.0, 1.0], pose)
    with pytest.raises(ValueError, match="strictly increasing"):
        gs.PoseTrajectory([0.0, 1.0, 1.0], pose)
    with pytest.raises(ValueError, match="finite"):
        gs.PoseTrajectory([0.0, 1.0, np.nan], pose)
    with pytest.raises(ValueError, match=r"shape \(T,\) with T = 3"):
        gs.PoseTrajectory([0.0, 1.0], pose)
    with pytest.raises(ValueError, match="leading time axis"):
        gs.PoseTrajectory([0.0], pose[0])
    with pytest.raises(TypeError, match="needs a Pose"):
        gs.PoseTrajectory([0.0, 1.0, 2.0], pose.coordinates)  # type: ignore[arg-type]


def test_timed_lookup_interpolates_clamps_and_masks(x64: None) -> None:
    rng = np.random.default_rng(13)
    times = np.array([0.0, 0.5, 1.5, 3.0])
    trajectory, samples = _trajectory(rng, times)
    t_c_w = _random_matrix(rng)
    t_o_cam = _random_matrix(rng)
    graph = gs.FrameGraph([_pose("w", "c", t_c_w), trajectory])
    graph = graph.add(_pose("cam", "o", t_o_cam))
    query = np.array([[-1.0, 0.0, 0.2], [1.5, 2.9, 3.5]])
    pose, valid = jax.jit(lambda g, t: g.pose("cam", "c", time=t))(graph, query)
    assert pose.semantics == _expected("cam", "c") and pose.batch_axes == (2, 3)
    np.testing.assert_array_equal(np.asarray(valid), [[False, True, True], [True, True, False]])
    tol = tolerance(np.float64)
    for index in np.ndindex(query.shape):
        t = float(np.clip(query[index], times[0], times[-1]))
        k = min(int(np.searchsorted(times, t, side="right")) - 1, len(times) - 2)
        alpha = (t - times[k]) / (times[k + 1] - times[k])
        t_w_o = _geodesic(samples[k], samples[k + 1], alpha)
        np.testing.assert_allclose(
            _matrix(pose)[index], t_c_w @ t_w_o @ t_o_cam, atol=tol.oracle, rtol=tol.oracle
        )
    # Static edges hold for all time; a lookup that passes no time series is always valid.
    static, always = graph.pose("w", "c", time=jnp.array([-10.0, 10.0]))
    np.testing.assert_allclose(_matrix(static), np.broadcast_to(t_c_w, (2, 4, 4)), atol=tol.value)
    assert bool(always.all())
    with pytest.raises(ValueError, match="pass time="):
        graph.pose("cam", "c")


def test_trajectory_batch_axes_follow_the_time_axes(x64: None) -> None:
    rng = np.random.default_rng(14)
    trajectory, samples = _trajectory(rng, np.array([1.0, 2.0]), batch=(5,))
    pose, valid = trajectory.at(jnp.array([1.25, 0.0, 2.0]))
    assert pose.batch_axes == (3, 5)
    np.testing.assert_array_equal(np.asarray(valid), [True, False, True])  # the span is closed
    tol = tolerance(np.float64)
    for j in range(5):
        np.testing.assert_allclose(
            _matrix(pose)[0, j], _geodesic(samples[0, j], samples[1, j], 0.25), atol=tol.oracle
        )
        np.testing.assert_allclose(_matrix(pose)[1, j], samples[0, j], atol=tol.value)
        np.testing.assert_allclose(_matrix(pose)[2, j], samples[1, j], atol=tol.value)
    single, inside = gs.PoseTrajectory([2.0], trajectory.pose[:1]).at(jnp.array([2.0, 3.0]))
    assert single.batch_axes == (2, 5)
    np.testing.assert_array_equal(np.asarray(inside), [True, False])
    np.testing.assert_allclose(_matrix(single)[1], samples[0], atol=tol.value)


def test_timed_lookups_are_differentiable_in_time_and_in_the_edges(x64: None) -> None:
    rng = np.random.default_rng(15)
    trajectory, _ = _trajectory(rng, np.array([0.0, 1.0, 2.5]))
    static = _pose("cam", "o", _random_matrix(rng))
    tol = tolerance(np.float64)
    h = tol.fd_step
    probe = jnp.array([0.3, -0.2, 0.7])

    def lookup(t, trajectory, static, tangent):  # type: ignore[no-untyped-def]
        moved = gs.Pose(static.semantics, static.coordinates @ gs.SE3.exp(tangent))
        pose, _ = gs.FrameGraph([trajectory, moved]).pose("cam", "w", time=t)
        return jnp.dot(pose.coordinates.apply(probe), jnp.array([1.0, -2.0, 0.5]))

    zero = jnp.zeros(6)
    for t in (0.4, 1.7):
        grad_t = jax.grad(lookup)(t, trajectory, static, zero)
        fd = (lookup(t + h, trajectory, static, zero) - lookup(t - h, trajectory, static, zero)) / (
            2 * h
        )
        np.testing.assert_allclose(
            grad_t, fd, rtol=tol.finite_difference, atol=tol.finite_difference
        )
        grad_xi = jax.grad(lookup, argnums=3)(t, trajectory, static, zero)
        fd_xi = [
            (
                lookup(t, trajectory, static, zero.at[i].set(h))
                - lookup(t, trajectory, static, zero.at[i].set(-h))
            )
            / (2 * h)
            for i in range(6)
        ]
        np.testing.assert_allclose(
            grad_xi, fd_xi, rtol=tol.finite_difference, atol=tol.finite_difference
        )
    # Outside the span the pose is clamped: d/dt is zero, and nothing raises under jit.
    assert float(jax.jit(jax.grad(lookup))(5.0, trajectory, static, zero)) == 0.0


# -- robots -----------------------------------------------------------------------------------


def test_add_robot_gives_the_links_of_pinocchios_forward_kinematics(x64: None) -> None:
    chain = gs.examples_data.spray_robot_chain()
    model = pin.buildModelFromUrdf(str(gs.examples_data.spray_robot_urdf_path()))
    data = model.createData()
    rng = np.random.default_rng(16)
    q = rng.uniform(chain.lower, chain.upper, size=(3, chain.dof))
    t_w_b = _random_matrix(rng)
    base_pose = gs.Pose(S("b", "b", "B", "w", "w", "W", "w"), gs.SE3.from_matrix(t_w_b))
    graph = gs.FrameGraph().add_robot(chain, q, base_pose=base_pose)
    t_w_b2 = _random_matrix(rng)
    base_pose_2 = gs.Pose(S("r2_b", "r2_b", "r2_B", "w", "w", "W", "w"), gs.SE3.from_matrix(t_w_b2))
    graph = graph.add_robot(chain, q[::-1], base_pose=base_pose_2, prefix="r2_")
    with pytest.raises(gs.SemanticError):
        graph.add_robot(chain, q, base_pose=base_pose)  # the same robot again: loops
    wrong_base = gs.Pose(S("e", "e", "E", "w", "w", "W", "w"), gs.SE3.identity())
    with pytest.raises(gs.SemanticError, match=r"the robot's base frame \(x_b,\[x_b\]\)\|x_B"):
        gs.FrameGraph().add_robot(chain, q, base_pose=wrong_base, prefix="x_")
    ids = [model.getJointId(name) for name in chain.joint_names]
    tol = tolerance(np.float64)
    for k in range(3):
        world = {"w": np.eye(4)}
        for tag, sample, t_w_base in (("", q[k], t_w_b), ("r2_", q[::-1][k], t_w_b2)):
            config = np.zeros(model.nq)
            for joint, value in zip(ids, sample, strict=True):
                config[model.idx_qs[joint]] = value
            pin.framesForwardKinematics(model, data, config)
            base = data.oMf[model.getFrameId(chain.base)].homogeneous
            for link, (frame, _) in chain.labels.items():
                oracle = np.linalg.inv(base) @ data.oMf[model.getFrameId(link)].homogeneous
                world[tag + frame] = t_w_base @ oracle
        for of, wrt in (("e", "w"), ("wrist_2_link", "r2_e"), ("r2_forearm_link", "b")):
            pose = graph.pose(of, wrt)
            np.testing.assert_allclose(
                _matrix(pose)[k], np.linalg.inv(world[wrt]) @ world[of], atol=tol.oracle
            )
    assert graph.pose("r2_e", "r2_b").semantics == S(
        "r2_e", "r2_e", "r2_E", "r2_b", "r2_b", "r2_B", "r2_b"
    )


def test_str_draws_the_tree_of_frames() -> None:
    graph, _ = _chain_graph(np.random.default_rng(17))
    trajectory, _ = _trajectory(np.random.default_rng(18), np.array([0.0, 2.5]))
    graph = graph.add(trajectory)
    assert str(graph) == "\n".join(
        [
            "FrameGraph: 5 frames, 4 edges",
            "(c,[c])|C",
            "└── (w,[w])|W  Pose((w,[w])|W,(c,[c])|C,[c])",
            "    ├── (a,[a])|A  Pose((a,[a])|A,(w,[w])|W,[w])",
            "    │   └── (b,[b])|B  Pose((b,[b])|B,(a,[a])|A,[a])",
            "    └── (o,[o])|O  Pose((o,[o])|O,(w,[w])|W,[w])  "
            "[trajectory: 2 samples, t in [0, 2.5]]",
        ]
    )
    flipped = gs.FrameGraph([_pose("a", "w", np.eye(4)), _pose("w", "z", np.eye(4))])
    lines = str(flipped.add(_pose("x", "y", np.eye(4)))).splitlines()
    assert lines[1:] == [
        "(z,[z])|Z",
        "└── (w,[w])|W  Pose((w,[w])|W,(z,[z])|Z,[z])",
        "    └── (a,[a])|A  Pose((a,[a])|A,(w,[w])|W,[w])",
        "(y,[y])|Y",
        "└── (x,[x])|X  Pose((x,[x])|X,(y,[y])|Y,[y])",
    ]


# -- zero cost --------------------------------------------------------------------------------


def _five_edge_graph(n: int) -> tuple[gs.FrameGraph, list[gs.SE3]]:
    """The path w - a - b - c - d - x, edges stored in mixed directions and shuffled, plus two
    edges off the path; returns the graph and the edge coordinates in stored order."""
    keys = jax.random.split(jax.random.PRNGKey(0), 7)
    c = [gs.SE3.sample_uniform(k, (n,)) for k in keys]

    def p(child: str, parent: str, coordinates: gs.SE3) -> gs.Pose:
        return gs.Pose(_expected(child, parent), coordinates)

    edges = [
        p("c", "d", c[0]),  # reversed on the path w -> x
        p("y", "a", c[1]),  # off the path
        p("a", "w", c[2]),
        p("x", "d", c[3]),
        p("a", "b", c[4]),  # reversed
        p("w", "z", c[5]),  # off the path
        p("c", "b", c[6]),
    ]
    return gs.FrameGraph(edges), c


@pytest.mark.parametrize("n", [1, 256])
def test_a_lookup_compiles_to_the_hand_written_composition(n: int) -> None:
    graph, _ = _five_edge_graph(n)

    def program(g):  # type: ignore[no-untyped-def]
        return g.pose("x", "w")

    checked = jax.jit(program).lower(graph)

    def program(c_d, y_a, a_w, x_d, a_b, w_z, c_b):  # type: ignore[no-untyped-def]  # noqa: F811 - same name, same HLO module name
        return a_w @ (a_b.inverse() @ (c_b @ (c_d.inverse() @ x_d)))

    bare = jax.jit(program).lower(*(edge.coordinates for edge in graph.edges))
    assert _normalised_hlo(checked) == _normalised_hlo(bare)


def test_one_trace_per_graph_structure() -> None:
    @jax.jit
    @chex.assert_max_traces(n=2)
    def lookup(graph):  # type: ignore[no-untyped-def]
        return graph.pose("x", "w")

    for seed in range(3):  # other coordinates, an equal structure built afresh: no retrace
        keys = jax.random.split(jax.random.PRNGKey(seed), 7)
        graph, _ = _five_edge_graph(4)
        edges = [
            gs.Pose(e.semantics, gs.SE3.sample_uniform(k, (4,)))
            for e, k in zip(graph.edges, keys, strict=True)
        ]
        lookup(gs.FrameGraph(edges))
    graph, _ = _five_edge_graph(4)
    lookup(graph.add(_pose("q", "x", np.eye(4))))  # a new structure: the second trace
    with pytest.raises(AssertionError, match="trace"):
        lookup(graph.add(_pose("r", "x", np.eye(4))))
    chex.clear_trace_counter()


def test_the_graph_is_a_pytree_that_vmaps() -> None:
    graph, _ = _five_edge_graph(3)
    leaves, treedef = jax.tree_util.tree_flatten(graph)
    assert len(leaves) == 7
    rebuilt = jax.tree_util.tree_unflatten(treedef, leaves)
    assert rebuilt.frames == graph.frames and str(rebuilt) == str(graph)
    looked_up = jax.vmap(lambda g: g.pose("x", "w").coordinates.parameters())(graph)
    np.testing.assert_allclose(
        looked_up, graph.pose("x", "w").coordinates.parameters(), atol=tolerance(np.float32).jit
    )


def test_a_lookup_is_checked_without_numbers() -> None:
    abstract = gs.SE3.abstract((1000,))
    graph = gs.FrameGraph(
        [gs.Pose(_expected(child, parent), abstract) for child, parent in (("a", "w"), ("w", "c"))]
    ).add(gs.Pose(_expected("y", "x"), abstract))
    verdict = gs.check(lambda g: g.pose("a", "c"), graph)
    assert verdict.ok and verdict.output.semantics == _expected("a", "c")
    assert verdict.output.coordinates.batch_axes == (1000,)
    verdict = gs.check(lambda g: g.pose("a", "y"), graph)
    assert not verdict.ok and isinstance(verdict.error, gs.FrameLookupError)


def test_express_at_a_time_uses_the_interpolated_orientation(x64: None) -> None:
    rng = np.random.default_rng(19)
    trajectory, _ = _trajectory(rng, np.array([0.0, 1.0, 2.0]))
    graph = gs.FrameGraph([trajectory, _pose("cam", "o", _random_matrix(rng))])
    force = gs.Force(gs.ForceCoordinatesSemantics("p", "P", "Q", "cam"), jnp.array([1.0, 2.0, 3.0]))
    t = jnp.array([0.5, 1.5, 2.5])
    expressed, valid = graph.express(force, "w", time=t)
    pose, pose_valid = graph.pose("cam", "w", time=t)
    assert expressed.semantics == gs.ForceCoordinatesSemantics("p", "P", "Q", "w")
    np.testing.assert_array_equal(np.asarray(valid), np.asarray(pose_valid))
    expected = np.einsum("nij,j->ni", _matrix(pose)[:, :3, :3], np.array([1.0, 2.0, 3.0]))
    np.testing.assert_allclose(np.asarray(expressed), expected, atol=tolerance(np.float64).value)


def test_add_robot_takes_a_kinematic_tree_with_mimic_joints(x64: None) -> None:
    xml = ROBOTS["humanoid"]
    tree = gs.KinematicTree.from_urdf(xml)
    assert tree.mimic  # the grippers' mimic joints are not degrees of freedom
    model = pin.buildModelFromXML(xml)  # every joint independent: mimic values set below
    data = model.createData()
    rng = np.random.default_rng(20)
    lower = np.where(np.isfinite(tree.lower), tree.lower, -np.pi)
    upper = np.where(np.isfinite(tree.upper), tree.upper, np.pi)
    q = rng.uniform(lower, upper, size=(2, tree.dof))
    t_w_base = _random_matrix(rng)
    base = tree.base
    base_pose = gs.Pose(
        S("h_" + base, "h_" + base, "h_" + base, "w", "w", "W", "w"), gs.SE3.from_matrix(t_w_base)
    )
    graph = gs.FrameGraph().add_robot(tree, q, base_pose=base_pose, prefix="h_")
    assert len(graph.frames) == len(tree.links) + 1
    queries = [tuple(rng.choice(tree.links, 2, replace=False)) for _ in range(6)]
    tol = tolerance(np.float64)
    for k in range(2):
        values = dict(zip(tree.joint_names, q[k], strict=True))
        for joint, (master, multiplier, offset) in tree.mimic.items():
            values[joint] = multiplier * values[master] + offset
        pin.framesForwardKinematics(model, data, pinocchio_configuration(model, values))
        world = {
            link: t_w_base @ data.oMf[model.getFrameId(link, pin.BODY)].homogeneous
            for link in tree.links
        }
        for of, wrt in queries:
            pose = graph.pose("h_" + of, "h_" + wrt)
            np.testing.assert_allclose(
                _matrix(pose)[k], np.linalg.inv(world[wrt]) @ world[of], atol=tol.oracle
            )
        tip = tree.links[-1]
        np.testing.assert_allclose(
            _matrix(graph.pose("h_" + tip, "w"))[k], world[tip], atol=tol.oracle
        )


_SHARDED_LOOKUP = """
import json, os
os.environ["XLA_FLAGS"] = "--xla_force_host_platform_device_count=2"
import jax, jax.numpy as jnp, numpy as np
from jax.sharding import Mesh, NamedSharding, PartitionSpec as P
import geosem_jax as gs

batch = NamedSharding(Mesh(np.array(jax.devices()), ("batch",)), P("batch"))
S = gs.PoseCoordinatesSemantics
keys = jax.random.split(jax.random.PRNGKey(0), 4)
edges = [
    gs.Pose(S(c, c, c.upper(), r, r, r.upper(), r), gs.SE3.sample_uniform(k, (8,)))
    for (c, r), k in zip([("a", "w"), ("a", "b"), ("c", "b")], keys)
]
samples = gs.Pose(S("o", "o", "O", "w", "w", "W", "w"), gs.SE3.sample_uniform(keys[3], (4,)))
trajectory = gs.PoseTrajectory(jnp.arange(4.0), samples)
plain = gs.FrameGraph(edges)
sharded = jax.device_put(plain, batch)
out = jax.jit(lambda g: g.pose("c", "w"))(sharded)
t = jnp.linspace(-0.5, 3.5, 8)
timed, valid = jax.jit(lambda g, t: g.pose("o", "w", time=t))(
    gs.FrameGraph([trajectory]), jax.device_put(t, batch)
)
reference, _ = gs.FrameGraph([trajectory]).pose("o", "w", time=t)

def leaf(x):
    return jax.tree_util.tree_leaves(x)[0]

def error(x, y):
    return float(np.abs(np.asarray(x.coordinates.parameters() - y.coordinates.parameters())).max())

print(json.dumps({
    "semantics": str(out.semantics),
    "sharded": [leaf(out).sharding.is_equivalent_to(batch, 2),
                leaf(timed).sharding.is_equivalent_to(batch, 2),
                valid.sharding.is_equivalent_to(batch, 1)],
    "errors": [error(out, plain.pose("c", "w")), error(timed, reference)],
}))
"""


def test_lookups_of_sharded_batches_stay_sharded() -> None:
    """Two CPU devices (a subprocess: the device count is fixed when JAX starts)."""
    result = subprocess.run(
        [sys.executable, "-c", _SHARDED_LOOKUP],
        capture_output=True,
        text=True,
        timeout=300,
        env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)),
        check=False,
    )
    assert result.returncode == 0, result.stderr[-4000:]
    report = json.loads(result.stdout.splitlines()[-1])
    assert report["semantics"] == "Pose((c,[c])|C,(w,[w])|W,[w])"
    assert report["sharded"] == [True, True, True]
    assert max(report["errors"]) <= tolerance(np.float32).jit


def test_a_long_path_multiplies_in_one_scan_and_equals_the_product(x64):
    """Paths longer than FOLDED_PATH multiply their edges of one shape in a ``lax.scan``; an
    edge of another shape (batched) on the way ends the fold; the result is the product."""
    from geosem_jax._frame_graph import FOLDED_PATH

    rng = np.random.default_rng(5)
    edges = FOLDED_PATH + 20
    poses, product = [], None
    for i in range(1, edges + 1):
        shape = (3, 6) if i == edges - 5 else (6,)
        T = gs.SE3.exp(jnp.asarray(0.3 * rng.normal(size=shape)))
        stored_inverted = i % 3 == 0
        child, parent = (f"f{i - 1}", f"f{i}") if stored_inverted else (f"f{i}", f"f{i - 1}")
        semantics = gs.PoseCoordinatesSemantics(
            child, child, child.upper(), parent, parent, parent.upper(), parent
        )
        poses.append(gs.Pose(semantics, T))
        step = T.inverse() if stored_inverted else T
        product = step if product is None else product @ step
    graph = gs.FrameGraph(poses)
    for lookup in (
        lambda g: g.pose(f"f{edges}", "f0"),
        jax.jit(lambda g: g.pose(f"f{edges}", "f0")),
    ):
        pose = lookup(graph)
        assert pose.semantics.point == f"f{edges}" and pose.semantics.ref_point == "f0"
        np.testing.assert_allclose(
            np.asarray(pose.coordinates.as_matrix()),
            np.asarray(product.as_matrix()),
            atol=1e-12,
        )
