"""Collision distances and collision-aware IK (group ``collision``).

Rows:

- ``distances``: ``model.distances(q, world)`` of a 7-link capsule model (the Panda's
  ``panda_link1`` … ``panda_link7`` bounding capsules, its self pairs and 9 obstacles: 3
  spheres, 3 boxes, 2 capsules and a table half space) at N random configurations, jitted,
  forward kinematics included; against a Python loop of ``coal.distance`` over the same pairs
  on the same shapes, given the shapes' placements (computed beforehand, not timed: the
  loop's cost is coal's alone). The loop runs ``COAL_CONFIGS`` configurations and is scaled
  to per-configuration throughput. Bar: ours / coal >= 50 at N = 1e4.
- ``ik``: ``solvers.solve_ik`` with ``CollisionAvoidance`` (see ``_ik_rows``).
- ``trajectory``: ``solvers.solve_trajectory`` of 100 batched problems around a wall (see
  ``_trajectory_rows``).
"""

import os
import sys
import time
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

import geosem_jax as gs
from benchmarks._report import Row, make_row
from benchmarks._timing import Case, Config, time_cases
from geosem_jax import collision

GROUP = "collision"
FULL_SIZES = (10_000,)
QUICK_SIZES = (1_000,)
COAL_CONFIGS = 300


def panda_urdf() -> str:
    """The Panda URDF of example-robot-data (collision meshes included)."""
    share = os.path.join(
        sys.prefix,
        "lib",
        f"python{sys.version_info.major}.{sys.version_info.minor}",
        "site-packages",
        "cmeel.prefix",
        "share",
    )
    return os.path.join(
        share, "example-robot-data", "robots", "panda_description", "urdf", "panda.urdf"
    )


def _pose(name: str, matrix: np.ndarray, ref: str = "panda_link0") -> gs.Pose:
    return gs.Pose(
        gs.PoseCoordinatesSemantics(name, name, name.upper(), ref, ref, ref, ref),
        gs.SE3.from_matrix(jnp.asarray(matrix)),
    )


def _placed(xyz: tuple[float, float, float], rpy: tuple[float, float, float] = (0, 0, 0)) -> Any:
    m = np.eye(4)
    m[:3, :3] = np.asarray(gs.SO3.from_rpy(*rpy).as_matrix(), float)
    m[:3, 3] = xyz
    return m


def nine_obstacles() -> collision.CollisionWorld:
    """3 spheres, 3 boxes, 2 capsules and a table, around a Panda at the origin."""
    items = [
        (collision.Sphere(0.08), _placed((0.5, 0.3, 0.5))),
        (collision.Sphere(0.06), _placed((0.4, -0.4, 0.3))),
        (collision.Sphere(0.1), _placed((-0.3, 0.4, 0.7))),
        (collision.Box((0.1, 0.2, 0.05)), _placed((0.6, 0.0, 0.2), (0.0, 0.0, 0.3))),
        (collision.Box((0.05, 0.05, 0.3)), _placed((0.0, 0.6, 0.3))),
        (collision.Box((0.2, 0.05, 0.1)), _placed((-0.5, -0.3, 0.4), (0.2, 0.0, 0.0))),
        (collision.Capsule(0.04, 0.4), _placed((0.3, 0.5, 0.9), (1.2, 0.0, 0.0))),
        (collision.Capsule(0.05, 0.3), _placed((-0.4, -0.5, 0.8), (0.0, 1.0, 0.0))),
        (collision.HalfSpace(), _placed((0.0, 0.0, -0.05))),
    ]
    return collision.CollisionWorld(
        (shape, _pose(f"obstacle{k}", m)) for k, (shape, m) in enumerate(items)
    )


def _coal_shape(shape: Any) -> Any:
    import coal

    if isinstance(shape, collision.Sphere):
        return coal.Sphere(shape.radius)
    if isinstance(shape, collision.Capsule):
        return coal.Capsule(shape.radius, shape.length)
    if isinstance(shape, collision.Box):
        return coal.Box(2 * np.asarray(shape.half_extents))
    return coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)


def coal_loop(shapes: list[Any], placements: np.ndarray, pairs: list[tuple[int, int]]) -> Any:
    """``coal.distance`` over ``pairs`` for each configuration of ``placements (n, S, 4, 4)``."""
    import coal

    objects = [_coal_shape(s) for s in shapes]
    request = coal.DistanceRequest()
    request.enable_signed_distance = True
    result = coal.DistanceResult()
    out = np.empty((len(placements), len(pairs)))
    for c, config in enumerate(placements):
        transforms = [coal.Transform3s(m[:3, :3], m[:3, 3]) for m in config]
        for p, (i, j) in enumerate(pairs):
            result.clear()
            out[c, p] = coal.distance(
                objects[i], transforms[i], objects[j], transforms[j], request, result
            )
    return out


def capsule_model() -> tuple[gs.KinematicTree, collision.CollisionModel]:
    """The Panda tree and the bounding capsules of ``panda_link1`` … ``panda_link7``."""
    path = panda_urdf()
    tree = gs.KinematicTree.from_urdf(path)
    full = collision.CollisionModel.from_urdf(tree, path)
    keep = [f"panda_link{i}" for i in range(1, 8)]
    geometry = [
        (link, shape, pose.coordinates.as_matrix())
        for link, shape, pose in full.geometry
        if link in keep
    ]
    return tree, collision.CollisionModel(tree, geometry)


def _distance_rows(config: Config) -> list[Row]:
    if not config.wants(GROUP, "distances"):
        return []
    tree, model = capsule_model()
    world = nine_obstacles()
    pairs = model.pairs(world)
    n_geometry = len(model.geometry)
    flat = [(i, n_geometry + j[1] if isinstance(j, tuple) else j) for i, j in pairs]
    shapes = [s for _, s, _ in model.geometry] + list(world.shapes)
    rows: list[Row] = []
    dtype = jnp.dtype(config.dtype)
    for n in config.sizes_for(FULL_SIZES, QUICK_SIZES):
        rng = np.random.default_rng(config.seed)
        q = rng.uniform(tree.lower, tree.upper, (n, tree.dof)).astype(dtype)
        config.log(f"  {GROUP}.distances N={n}: {len(pairs)} pairs, ours vs a coal loop")
        timings = time_cases(
            [Case("geosem_jax", lambda q, w: model.distances(q, w), (jnp.asarray(q), world))],
            config,
            n=n,
            keep_outputs=True,
        )
        ours = timings["geosem_jax"]
        # the placements of every shape (float64, not timed), then the coal loop
        m = min(n, COAL_CONFIGS)
        with jax.enable_x64(True):
            poses = tree.forward_kinematics(jnp.asarray(q[:m], jnp.float64))
            links = np.asarray(poses.coordinates.as_matrix())
        index = [poses.links.index(link) for link, _, _ in model.geometry]
        local = np.stack(
            [np.asarray(p.coordinates.as_matrix(), float) for _, _, p in model.geometry]
        )
        robot = links[:, index] @ local
        obstacles = np.stack([np.asarray(p.coordinates.as_matrix(), float) for _, p in world.items])
        placements = np.concatenate(
            [robot, np.broadcast_to(obstacles, (m, *obstacles.shape))], axis=1
        )
        started = time.perf_counter()
        reference = coal_loop(shapes, placements, flat)
        coal_s = (time.perf_counter() - started) * n / m
        error = float(np.max(np.abs(np.asarray(ours.output)[:m] - reference)))
        row = make_row(GROUP, "distances", "geosem_jax", n, config.dtype, ours)
        speedup = coal_s / ours.seconds_median
        row.update(pairs=len(pairs), speedup_vs_coal=round(speedup, 1), max_abs_error=error)
        rows.append(row)
        rows.append(
            {
                "group": GROUP,
                "op": "distances",
                "impl": "coal_loop",
                "N": n,
                "dtype": "float64",
                "seconds_median": coal_s,
                "throughput_per_s": n / coal_s,
                "samples": 1,
                "configs_timed": m,
                "pairs": len(pairs),
            }
        )
    return rows


def panda_model() -> tuple[gs.KinematicTree, collision.CollisionModel]:
    """The whole Panda (arm capsules, hand capsule, finger boxes) with its SRDF's pairs."""
    path = panda_urdf()
    tree = gs.KinematicTree.from_urdf(path)
    srdf = path.replace(os.path.join("urdf", "panda.urdf"), os.path.join("srdf", "panda.srdf"))
    return tree, collision.CollisionModel.from_urdf(tree, path, srdf=srdf)


def coal_check(
    tree: gs.KinematicTree,
    model: collision.CollisionModel,
    world: collision.CollisionWorld,
    q: np.ndarray,
) -> np.ndarray:
    """The least signed distance of every configuration, by coal on float64 placements."""
    pairs = model.pairs(world)
    n_geometry = len(model.geometry)
    flat = [(i, n_geometry + j[1] if isinstance(j, tuple) else j) for i, j in pairs]
    shapes = [s for _, s, _ in model.geometry] + list(world.shapes)
    with jax.enable_x64(True):
        poses = tree.forward_kinematics(jnp.asarray(q, jnp.float64))
        links = np.asarray(poses.coordinates.as_matrix())
    index = [poses.links.index(link) for link, _, _ in model.geometry]
    local = np.stack([np.asarray(p.coordinates.as_matrix(), float) for _, _, p in model.geometry])
    obstacles = np.stack([np.asarray(p.coordinates.as_matrix(), float) for _, p in world.items])
    placements = np.concatenate(
        [links[:, index] @ local, np.broadcast_to(obstacles, (len(q), *obstacles.shape))], axis=1
    )
    return coal_loop(shapes, placements, flat).min(axis=1)


def _ik_rows(config: Config) -> list[Row]:
    """1000 reachable hand poses (of random configurations clear of the obstacles by 1 cm)
    among 8 obstacles and a table: converged rate, collisions by coal, time (warm)."""
    if not config.wants(GROUP, "ik"):
        return []
    import solvers

    tree, model = panda_model()
    world = nine_obstacles()
    n = 1000 if not config.quick else 100
    rng = np.random.default_rng(config.seed)
    dtype = jnp.dtype(config.dtype)
    q = rng.uniform(tree.lower, tree.upper, (6 * n, tree.dof)).astype(dtype)
    q[:, -1] = 0.02
    d = np.asarray(model.distances(jnp.asarray(q), world))
    q = q[np.all(d > 0.01, axis=-1)][:n]
    targets = tree.forward_kinematics(jnp.asarray(q))["panda_hand_tcp"]
    avoid = solvers.CollisionAvoidance(model, world)
    options = solvers.IKOptions(locked_joints={"panda_finger_joint1": 0.02})
    config.log(f"  {GROUP}.ik N={len(q)}: compile + first solve")
    started = time.perf_counter()
    solution = solvers.solve_ik(tree, [targets, avoid], options=options)
    jax.block_until_ready(solution.q)
    first_s = time.perf_counter() - started
    started = time.perf_counter()
    solution = solvers.solve_ik(tree, [targets, avoid], options=options)
    jax.block_until_ready(solution.q)
    seconds = time.perf_counter() - started
    converged = np.asarray(solution.converged)
    least = coal_check(tree, model, world, np.asarray(solution.q, float))
    plain = solvers.solve_ik(tree, targets, options=options)
    plain_least = coal_check(tree, model, world, np.asarray(plain.q, float))
    return [
        {
            "group": GROUP,
            "op": "ik",
            "impl": "geosem_jax",
            "N": len(q),
            "dtype": config.dtype,
            "seconds_median": seconds,
            "throughput_per_s": len(q) / seconds,
            "samples": 1,
            "first_call_s": first_s,
            "converged": float(np.mean(converged)),
            "converged_and_clear_by_coal": float(np.mean(converged & (least >= 0))),
            "converged_but_colliding_by_coal": int(np.sum(converged & (least < 0))),
            "without_avoidance_colliding_by_coal": float(np.mean(plain_least < 0)),
            "pairs": len(model.pairs(world)),
        }
    ]


def wall_world() -> collision.CollisionWorld:
    """A wall in front of the Panda (between ``y < 0`` and ``y > 0``) and the table."""
    return collision.CollisionWorld(
        [
            (collision.Box((0.15, 0.02, 0.25)), _pose("wall", _placed((0.5, 0.0, 0.25)))),
            (collision.HalfSpace(), _pose("table", _placed((0.0, 0.0, -0.05)))),
        ]
    )


def hand_down(tree: gs.KinematicTree, xyz: np.ndarray) -> gs.Pose:
    """``panda_hand_tcp`` poses pointing down at the points ``xyz`` ``(n, 3)``, float32."""
    m = np.tile(np.eye(4), (len(xyz), 1, 1))
    m[:, :3, :3] = np.asarray(gs.SO3.from_rpy(np.pi, 0.0, 0.0).as_matrix(), float)
    m[:, :3, 3] = xyz
    return gs.Pose(
        tree.pose_semantics("panda_hand_tcp"), gs.SE3.from_matrix(jnp.asarray(m, jnp.float32))
    )


TRAJECTORY_STEPS = 32
TRAJECTORY_SECONDS = 3.0


def _trajectory_rows(config: Config) -> list[Row]:
    """100 problems: the hand from a random point on one side of a wall to a random point on
    the other (pointing down, 10-35 cm above the table), 32 steps over
    3 s, ``CollisionAvoidance`` at every step (margin 1 cm), on the seven link capsules of the
    ``distances`` row (`capsule_model`: the arm, not the hand). Converged rate; the converged
    plans checked by coal (float64 placements) at every step and halfway between steps, and
    their speeds against the URDF velocity limits; time warm (a second call) and first call."""
    if not config.wants(GROUP, "trajectory"):
        return []
    import solvers

    tree, model = capsule_model()
    world = wall_world()
    n = 100 if not config.quick else 16
    rng = np.random.default_rng(config.seed)
    side = np.stack(
        [rng.uniform(0.35, 0.65, n), rng.uniform(0.25, 0.4, n), rng.uniform(0.1, 0.35, n)]
    )
    starts, goals = (side * np.array([[1.0], [-1.0], [1.0]])).T, side.T.copy()
    goals[:, 0] = rng.uniform(0.35, 0.65, n)
    lock = {"panda_finger_joint1": 0.02}
    avoid = solvers.CollisionAvoidance(model, world, margin=0.01)
    start = solvers.solve_ik(
        tree, [hand_down(tree, starts), avoid], options=solvers.IKOptions(locked_joints=lock)
    )
    keep = np.asarray(start.converged)
    q_start = np.asarray(start.q)[keep]
    goal = hand_down(tree, goals[keep])
    waypoints = [(-1, goal), (None, avoid)]
    kwargs = dict(
        num_steps=TRAJECTORY_STEPS,
        duration=TRAJECTORY_SECONDS,
        locked_joints=("panda_finger_joint1",),
    )
    config.log(f"  {GROUP}.trajectory N={len(q_start)}: compile + first solve")
    started = time.perf_counter()
    plan = solvers.solve_trajectory(tree, waypoints, q_start, **kwargs)
    jax.block_until_ready(plan.q)
    first_s = time.perf_counter() - started
    started = time.perf_counter()
    plan = solvers.solve_trajectory(tree, waypoints, q_start, **kwargs)
    jax.block_until_ready(plan.q)
    seconds = time.perf_counter() - started
    converged = np.asarray(plan.converged)
    q = np.asarray(plan.q, float)
    checked = np.concatenate([q, 0.5 * (q[:, 1:] + q[:, :-1])], axis=1)
    least = coal_check(tree, model, world, checked.reshape(-1, tree.dof)).reshape(len(q), -1)
    least = least.min(axis=1)
    dt = TRAJECTORY_SECONDS / (TRAJECTORY_STEPS - 1)
    speed = np.max(np.abs(np.diff(q, axis=1)) / dt / np.asarray(tree.velocity_limit), axis=(1, 2))
    line = coal_check(tree, model, world, 0.5 * (q[:, 0] + q[:, -1]))
    good = converged & (least >= 0.0) & (speed <= 1.0 + 1e-4)
    return [
        {
            "group": GROUP,
            "op": "trajectory",
            "impl": "geosem_jax",
            "N": len(q),
            "dtype": config.dtype,
            "seconds_median": seconds,
            "throughput_per_s": len(q) / seconds,
            "samples": 1,
            "first_call_s": first_s,
            "steps": TRAJECTORY_STEPS,
            "converged": float(np.mean(converged)),
            "converged_clear_and_within_limits": float(np.mean(good)),
            "converged_but_failing_the_checks": int(np.sum(converged & ~good)),
            "least_distance_by_coal": float(least[converged].min()) if converged.any() else None,
            "max_velocity_ratio": float(speed[converged].max()) if converged.any() else None,
            "joint_line_midpoint_collides": float(np.mean(line < 0)),
            "pairs": len(model.pairs(world)),
        }
    ]


def collision_benchmarks(config: Config) -> list[Row]:
    """Distances vs a coal loop, collision-aware IK, trajectories."""
    return _distance_rows(config) + _ik_rows(config) + _trajectory_rows(config)


GROUPS = {GROUP: collision_benchmarks}


def summarize(rows: list[Row], config: Config) -> str:
    """Speed-ups against coal and the IK bar."""
    lines = []
    for row in rows:
        if row["group"] != GROUP:
            continue
        if row["op"] == "distances" and row["impl"] == "geosem_jax":
            lines.append(
                f"distances N={row['N']} ({row['pairs']} pairs): "
                f"{row['seconds_median'] * 1e3:.1f} ms, {row['speedup_vs_coal']:.0f}x a coal "
                f"loop (bar 50x), max |ours - coal| {row['max_abs_error']:.1e} m"
            )
        if row["op"] == "ik":
            lines.append(
                f"collision IK N={row['N']} ({row['pairs']} pairs): {row['seconds_median']:.2f} s "
                f"warm (bar 0.5 s; first call {row['first_call_s']:.0f} s), converged "
                f"{row['converged']:.1%}, converged and clear by coal "
                f"{row['converged_and_clear_by_coal']:.1%} (bar 99%), converged but colliding "
                f"{row['converged_but_colliding_by_coal']} (bar 0); without CollisionAvoidance "
                f"{row['without_avoidance_colliding_by_coal']:.1%} collide"
            )
        if row["op"] == "trajectory":
            lines.append(
                f"trajectories N={row['N']} ({row['steps']} steps, {row['pairs']} pairs): "
                f"{row['seconds_median']:.2f} s warm (bar 2 s; first call "
                f"{row['first_call_s']:.0f} s), converged {row['converged']:.1%}, converged, "
                f"clear by coal and within the velocity limits "
                f"{row['converged_clear_and_within_limits']:.1%}, converged but failing "
                f"{row['converged_but_failing_the_checks']}; the joint-space line collides in "
                f"{row['joint_line_midpoint_collides']:.0%} of the problems"
            )
    return "\n".join(lines)
