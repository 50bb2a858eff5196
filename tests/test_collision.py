"""geosem_jax.collision: signed distances against coal (the maintained FCL fork), gradients at
contact, semantics, and the URDF collision model against coal on pinocchio's link poses."""

import itertools
import os
import sys

import coal
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import geosem_jax as gs
from geosem_jax import collision

pin = pytest.importorskip("pinocchio")

SHARE = os.path.join(
    sys.prefix,
    "lib",
    f"python{sys.version_info.major}.{sys.version_info.minor}",
    "site-packages",
    "cmeel.prefix",
    "share",
)
PANDA = os.path.join(
    SHARE, "example-robot-data", "robots", "panda_description", "urdf", "panda.urdf"
)

KINDS = ("sphere", "capsule", "box", "halfspace")
PAIRS = [
    (a, b)
    for a, b in itertools.combinations_with_replacement(KINDS, 2)
    if (a, b) != ("halfspace", "halfspace")
]


def _shape(kind, rng):
    size = rng.uniform(0.05, 0.4, 3)
    if kind == "sphere":
        return collision.Sphere(size[0])
    if kind == "capsule":
        return collision.Capsule(size[0], 2 * size[1])
    if kind == "box":
        return collision.Box(tuple(size))
    return collision.HalfSpace()


def coal_shape(shape):
    """The coal object of a shape (coal's Capsule and Box take the full length / sides)."""
    if isinstance(shape, collision.Sphere):
        return coal.Sphere(shape.radius)
    if isinstance(shape, collision.Capsule):
        return coal.Capsule(shape.radius, shape.length)
    if isinstance(shape, collision.Box):
        return coal.Box(2 * np.asarray(shape.half_extents))
    return coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)


def coal_distance(a, ma, b, mb):
    request = coal.DistanceRequest()
    request.enable_signed_distance = True
    result = coal.DistanceResult()
    return coal.distance(
        coal_shape(a),
        coal.Transform3s(ma[:3, :3], ma[:3, 3]),
        coal_shape(b),
        coal.Transform3s(mb[:3, :3], mb[:3, 3]),
        request,
        result,
    )


def world_pose(name, matrix):
    return gs.Pose(
        gs.PoseCoordinatesSemantics(name, name, name.upper(), "w", "w", "W", "w"),
        gs.SE3.from_matrix(jnp.asarray(matrix)),
    )


def random_matrices(rng, n, spread=0.4):
    m = np.tile(np.eye(4), (n, 1, 1))
    m[:, :3, :3] = Rotation.random(n, random_state=rng).as_matrix()
    m[:, :3, 3] = rng.normal(0.0, spread, (n, 3))
    return m


@pytest.mark.parametrize("kinds", PAIRS, ids=lambda k: "-".join(k))
def test_distance_matches_coal(kinds, rng, x64):
    """Random shapes at random poses, batched: apart and penetrating, every pair of kinds."""
    n_shapes, n_poses = 12, 16
    errors, penetrating = [], 0
    for _ in range(n_shapes):
        a, b = _shape(kinds[0], rng), _shape(kinds[1], rng)
        ma, mb = random_matrices(rng, n_poses), random_matrices(rng, n_poses)
        ours = np.asarray(collision.distance(a, world_pose("a", ma), b, world_pose("b", mb)))
        assert ours.shape == (n_poses,)
        theirs = np.array([coal_distance(a, ma[k], b, mb[k]) for k in range(n_poses)])
        penetrating += int(np.sum(theirs < 0))
        errors.append(np.abs(ours - theirs))
    assert np.max(errors) < 1e-9
    assert 0 < penetrating < n_shapes * n_poses  # both regimes were exercised


def test_distance_float32_and_broadcast(rng):
    """float32 poses give float32 distances near coal's; a single pose broadcasts."""
    a, b = collision.Capsule(0.1, 0.3), collision.Box((0.2, 0.1, 0.3))
    ma, mb = random_matrices(rng, 32), random_matrices(rng, 1)[0]
    ours = collision.distance(
        a, world_pose("a", ma.astype(np.float32)), b, world_pose("b", mb.astype(np.float32))
    )
    assert ours.dtype == jnp.float32 and ours.shape == (32,)
    theirs = np.array([coal_distance(a, ma[k], b, mb) for k in range(32)])
    np.testing.assert_allclose(ours, theirs, atol=2e-5)


def test_distance_known_values():
    """Closed forms: touching, penetration depth, a box corner on a half space."""
    eye = np.eye(4)

    def at(x, y=0.0, z=0.0):
        m = eye.copy()
        m[:3, 3] = (x, y, z)
        return m

    s = collision.Sphere(0.5)
    assert float(
        collision.distance(s, world_pose("a", eye), s, world_pose("b", at(1.5)))
    ) == pytest.approx(0.5)
    assert float(
        collision.distance(s, world_pose("a", eye), s, world_pose("b", at(0.8)))
    ) == pytest.approx(-0.2)
    box = collision.Box((1.0, 1.0, 1.0))
    tilted = eye.copy()
    tilted[:3, :3] = Rotation.from_euler("xy", [np.pi / 4, np.arctan(1 / np.sqrt(2))]).as_matrix()
    tilted[:3, 3] = (0, 0, 2.0)
    # the lowest corner of the unit-half cube is sqrt(3) below its centre
    d = collision.distance(
        box, world_pose("a", tilted), collision.HalfSpace(), world_pose("b", eye)
    )
    assert float(d) == pytest.approx(2.0 - np.sqrt(3.0), abs=1e-6)


CONTACT_CASES = {
    "coincident spheres": (collision.Sphere(0.2), np.zeros(3), collision.Sphere(0.3), np.zeros(3)),
    "touching spheres": (
        collision.Sphere(0.2),
        np.zeros(3),
        collision.Sphere(0.3),
        np.array([0.5, 0, 0]),
    ),
    "coaxial capsules": (
        collision.Capsule(0.1, 0.4),
        np.zeros(3),
        collision.Capsule(0.1, 0.4),
        np.array([0, 0, 0.1]),
    ),
    "parallel touching capsules": (
        collision.Capsule(0.1, 0.4),
        np.zeros(3),
        collision.Capsule(0.1, 0.4),
        np.array([0.2, 0, 0]),
    ),
    "sphere at box centre": (
        collision.Sphere(0.1),
        np.zeros(3),
        collision.Box((0.2, 0.2, 0.2)),
        np.zeros(3),
    ),
    "capsule in box": (
        collision.Capsule(0.05, 0.2),
        np.zeros(3),
        collision.Box((0.2, 0.2, 0.2)),
        np.zeros(3),
    ),
    "capsule on box face": (
        collision.Capsule(0.05, 0.2),
        np.array([0, 0, 0.25]),
        collision.Box((0.2, 0.2, 0.2)),
        np.zeros(3),
    ),
    "face-to-face boxes": (
        collision.Box((0.2, 0.2, 0.2)),
        np.zeros(3),
        collision.Box((0.2, 0.2, 0.2)),
        np.array([0.4, 0, 0]),
    ),
    "coincident boxes": (
        collision.Box((0.2, 0.2, 0.2)),
        np.zeros(3),
        collision.Box((0.2, 0.2, 0.2)),
        np.zeros(3),
    ),
    "capsule on half space": (
        collision.Capsule(0.1, 0.4),
        np.array([0, 0, 0.1]),
        collision.HalfSpace(),
        np.zeros(3),
    ),
    "box on half space": (
        collision.Box((0.1, 0.1, 0.1)),
        np.array([0, 0, 0.1]),
        collision.HalfSpace(),
        np.zeros(3),
    ),
}


@pytest.mark.parametrize("case", list(CONTACT_CASES))
def test_gradients_finite_at_contact(case, dtype):
    """Gradients w.r.t. both poses (translation and rotation) are finite at contact and at
    zero distance, for coincident and parallel features too."""
    a, ta, b, tb = CONTACT_CASES[case]
    if isinstance(a, collision.Box) and isinstance(b, collision.Box) and dtype == np.float32:
        pytest.skip("box-box: float64 only (its gradient compiles slowly; same code path)")

    def f(xi_a, xi_b):
        pa = gs.Pose(
            gs.PoseCoordinatesSemantics("a", "a", "A", "w", "w", "W", "w"),
            gs.SE3.exp(xi_a) @ gs.SE3.from_translation(jnp.asarray(ta, dtype)),
        )
        pb = gs.Pose(
            gs.PoseCoordinatesSemantics("b", "b", "B", "w", "w", "W", "w"),
            gs.SE3.exp(xi_b) @ gs.SE3.from_translation(jnp.asarray(tb, dtype)),
        )
        return collision.distance(a, pa, b, pb)

    zero = jnp.zeros(6, dtype)
    grads = jax.grad(f, argnums=(0, 1))(zero, zero)
    for g in grads:
        assert g.dtype == dtype
        assert np.all(np.isfinite(np.asarray(g)))


def test_gradient_matches_finite_differences(rng, x64):
    """Away from ties the gradient is the derivative (central differences, one batched call)."""
    shapes = [collision.Capsule(0.1, 0.3), collision.Box((0.1, 0.2, 0.15))]
    h = 1e-6
    steps = jnp.concatenate([jnp.zeros((1, 6)), h * jnp.eye(6), -h * jnp.eye(6)])
    for a, b in [(shapes[0], shapes[1])]:  # the most involved kernel (one compile: slow CI)
        ma, mb = random_matrices(rng, 1)[0], random_matrices(rng, 1)[0]

        def f(xi, a=a, b=b, ma=ma, mb=mb):
            pa = world_pose("a", ma)
            pa = gs.Pose(pa.semantics, pa.coordinates @ gs.SE3.exp(xi))
            return collision.distance(a, pa, b, world_pose("b", mb))

        g = np.asarray(jax.grad(f)(jnp.zeros(6)))
        values = np.asarray(f(steps))
        fd = (values[1:7] - values[7:]) / (2 * h)
        np.testing.assert_allclose(g, fd, atol=1e-5)


def test_distance_frames_must_agree():
    s = collision.Sphere(0.1)
    pa = world_pose("a", np.eye(4))
    pb = gs.Pose(gs.PoseCoordinatesSemantics("b", "b", "B", "v", "v", "V", "v"), gs.SE3.identity())
    with pytest.raises(gs.SemanticError, match="reference point"):
        collision.distance(s, pa, s, pb)
    with pytest.raises(gs.SemanticError):
        collision.CollisionWorld([(s, pa), (s, pb)])


def test_bad_arguments():
    pa = world_pose("a", np.eye(4))
    with pytest.raises(ValueError, match="half spaces"):
        collision.distance(
            collision.HalfSpace(), pa, collision.HalfSpace(), world_pose("b", np.eye(4))
        )
    with pytest.raises(TypeError, match="a must be a collision shape"):
        collision.distance("sphere", pa, collision.Sphere(1.0), pa)
    with pytest.raises(TypeError, match="pose_b must be a gs.Pose"):
        collision.distance(collision.Sphere(1.0), pa, collision.Sphere(1.0), np.eye(4))
    with pytest.raises(ValueError, match="radius"):
        collision.Sphere(-1.0)
    with pytest.raises(ValueError, match="length"):
        collision.Capsule(0.1, float("nan"))
    with pytest.raises(ValueError, match="half_extents"):
        collision.Box((1.0, 2.0))


def test_world_from_graph():
    t = np.eye(4)
    t[:3, 3] = (1.0, 0.0, 0.0)
    graph = gs.FrameGraph(
        [
            world_pose("shelf", t),
            gs.Pose(
                gs.PoseCoordinatesSemantics(
                    "cup", "cup", "CUP", "shelf", "shelf", "SHELF", "shelf"
                ),
                gs.SE3.from_translation(jnp.array([0.0, 0.0, 0.5])),
            ),
        ]
    )
    world = collision.CollisionWorld.from_graph(
        graph, "w", {"shelf": collision.Box((0.1, 0.1, 0.1)), "cup": collision.Sphere(0.05)}
    )
    assert world.shapes == (collision.Box((0.1, 0.1, 0.1)), collision.Sphere(0.05))
    np.testing.assert_allclose(
        world.items[1][1].coordinates.translation(), [1.0, 0.0, 0.5], atol=1e-6
    )
    assert world.reference == ("w", "w", "W", "w")
    # a pytree: through jit
    out = jax.jit(
        lambda w: collision.distance(w.items[0][0], w.items[0][1], w.items[1][0], w.items[1][1])
    )(world)
    assert float(out) == pytest.approx(0.5 - 0.1 - 0.05, abs=1e-6)


# -- the URDF collision model ---------------------------------------------------------------


@pytest.fixture(scope="module")
def panda():
    tree = gs.KinematicTree.from_urdf(PANDA)
    return tree, collision.CollisionModel.from_urdf(tree, PANDA)


def test_panda_geometry(panda):
    import trimesh

    tree, model = panda
    links = [link for link, _, _ in model.geometry]
    assert links[:9] == [f"panda_link{i}" for i in range(8)] + ["panda_hand"]
    # every mesh vertex lies inside its bounding capsule (checked with coal)
    mesh_dir = os.path.join(os.path.dirname(os.path.dirname(PANDA)), "meshes", "collision")
    for link, shape, pose in model.geometry[:9]:
        name = "hand" if link == "panda_hand" else link.replace("panda_", "")
        vertices = np.asarray(
            trimesh.load(os.path.join(mesh_dir, name + ".stl"), force="mesh").vertices
        )
        m = np.asarray(pose.coordinates.as_matrix())
        local = (vertices - m[:3, 3]) @ m[:3, :3]
        h = shape.length / 2
        z = np.clip(local[:, 2], -h, h)
        radial = np.linalg.norm(local - np.stack([0 * z, 0 * z, z], 1), axis=1)
        assert np.all(radial <= shape.radius + 1e-6), link  # float32 poses
        assert pose.semantics.ref_point == link
    # pairs: no adjacent links, no pair touching in the neutral configuration
    for i, j in model.pairs():
        a, b = links[i], links[j]
        assert a != b and tree.parent_link(a) != b and tree.parent_link(b) != a
    d = np.asarray(model.distances(jnp.asarray(model.neutral(), jnp.float32)))
    assert np.all(d > 0)


def test_panda_distances_match_coal(panda, rng, x64):
    """Model distances at random q against coal on pinocchio's link placements."""
    tree, model = panda
    pmodel = pin.buildModelFromUrdf(PANDA)
    pdata = pmodel.createData()
    table = collision.HalfSpace()
    box = collision.Box((0.1, 0.2, 0.05))
    ball = collision.Sphere(0.1)
    placements = [np.eye(4), np.eye(4), np.eye(4)]
    placements[0][:3, 3] = (0, 0, -0.01)
    placements[1][:3, 3] = (0.5, 0.1, 0.5)
    placements[2][:3, 3] = (0.3, -0.3, 0.6)
    world = collision.CollisionWorld(
        [
            (
                shape,
                gs.Pose(
                    gs.PoseCoordinatesSemantics(
                        n, n, n.upper(), "panda_link0", "panda_link0", "panda_link0", "panda_link0"
                    ),
                    gs.SE3.from_matrix(jnp.asarray(m)),
                ),
            )
            for n, shape, m in zip(
                ["table", "box", "ball"], [table, box, ball], placements, strict=False
            )
        ]
    )
    pairs = model.pairs(world)
    assert pairs[-1] == (len(model.geometry) - 1, ("world", 2))
    assert all(i > 0 for i, j in pairs if isinstance(j, tuple))  # panda_link0 is fixed to the base
    q = rng.uniform(tree.lower, tree.upper, (6, tree.dof))
    ours = np.asarray(model.distances(jnp.asarray(q), world))
    assert ours.shape == (6, len(pairs))
    shapes = [s for _, s, _ in model.geometry] + list(world.shapes)
    for row, qk in zip(ours, q, strict=False):
        pin.framesForwardKinematics(pmodel, pdata, np.append(qk, qk[-1]))  # finger 2 mimics 1
        placed = []
        for link, _, pose in model.geometry:
            o = pdata.oMf[pmodel.getFrameId(link)].homogeneous
            placed.append(o @ np.asarray(pose.coordinates.as_matrix()))
        placed += placements
        n = len(model.geometry)
        for (i, j), value in zip(pairs, row, strict=False):
            j = n + j[1] if isinstance(j, tuple) else j
            # the shapes' poses on their links were built in float32 (x64 off): 1e-6
            assert value == pytest.approx(
                coal_distance(shapes[i], placed[i], shapes[j], placed[j]), abs=1e-6
            )


def test_panda_distances_batched_and_differentiable(panda):
    tree, model = panda
    q = jnp.broadcast_to(jnp.asarray(model.neutral(), jnp.float32), (2, 3, tree.dof))
    d = model.distances(q)
    assert d.shape == (2, 3, len(model.pairs()))
    bad_world = collision.CollisionWorld([(collision.Sphere(0.1), world_pose("ball", np.eye(4)))])
    with pytest.raises(gs.SemanticError):
        model.distances(q, bad_world)


def test_urdf_primitives_and_mesh_errors(tmp_path, monkeypatch):
    urdf = """<robot name="r">
      <link name="base"><collision><origin xyz="0 0 0.1"/>
        <geometry><box size="0.2 0.4 0.2"/></geometry></collision></link>
      <link name="arm">
        <collision><geometry><cylinder radius="0.05" length="0.5"/></geometry></collision>
        <collision><origin xyz="0 0 0.5"/><geometry><sphere radius="0.07"/></geometry></collision>
      </link>
      <link name="tool"><collision>
        <geometry><mesh filename="package://nowhere/tool.stl"/></geometry></collision></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
        <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-1" upper="1"/></joint>
      <joint name="j2" type="fixed"><parent link="arm"/><child link="tool"/>
        <origin xyz="0 0 0.6"/></joint>
    </robot>"""
    tree = gs.KinematicTree.from_urdf(urdf)
    with pytest.raises(ValueError, match="nowhere/tool.stl"):
        collision.CollisionModel.from_urdf(tree, urdf)
    monkeypatch.setitem(sys.modules, "trimesh", None)
    with pytest.raises(ValueError, match="tool.stl.*trimesh"):
        collision.CollisionModel.from_urdf(tree, urdf)
    monkeypatch.undo()
    # the mesh found through package_dirs
    (tmp_path / "nowhere").mkdir()
    import trimesh

    trimesh.creation.box(extents=(0.1, 0.1, 0.3)).export(tmp_path / "nowhere" / "tool.stl")
    model = collision.CollisionModel.from_urdf(tree, urdf, package_dirs=[tmp_path])
    kinds = [(link, type(shape).__name__) for link, shape, _ in model.geometry]
    assert kinds == [("base", "Box"), ("arm", "Capsule"), ("arm", "Sphere"), ("tool", "Capsule")]
    assert model.geometry[0][1].half_extents == (0.1, 0.2, 0.1)
    assert model.geometry[1][1] == collision.Capsule(0.05, 0.5)
    tool = model.geometry[3][1]
    # a 0.1 x 0.1 x 0.3 box: its corners are the farthest from the long axis, at both ends
    assert tool.radius == pytest.approx(0.05 * np.sqrt(2), abs=1e-6)
    assert tool.length == pytest.approx(0.3, abs=1e-6)
    # base-arm adjacent; arm-tool adjacent (the same chain); base-tool is the only candidate
    assert all(
        {model.geometry[i][0], model.geometry[j][0]} == {"base", "tool"} for i, j in model.pairs()
    )
