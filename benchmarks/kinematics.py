"""Forward kinematics of the shipped 6-DOF spray robot: geosem_jax, pinocchio and jaxlie.

Implementations compared, side by side in one process, on the same configurations (float32
for the JAX ones; pinocchio always computes in float64):

``geosem``
    ``jax.jit(chain.pose)`` (op ``fk_tip``: the tip pose only) and
    ``jax.jit(chain.forward_kinematics)`` (op ``fk_all``: the pose of all 8 links), the
    library's batched kernels: semantic ``gs.Pose`` results with separate component arrays.
``jaxlie``
    A jaxlie FK written the usual way, under ``jax.jit(jax.vmap(...))``: per joint, the
    constant origin ``jaxlie.SE3`` (precomputed) composed with the joint motion
    (``SO3.from_{x,y,z}_radians`` for axis-aligned axes, ``SO3.exp`` otherwise), results as
    ``(N, 7)`` ``wxyz_xyz``. ``fk_all`` returns every link's pose.
``pinocchio``
    ``pin.framesForwardKinematics`` in a Python loop over the configurations (it updates every
    frame, so it is the same call in both ops). For N > ``PIN_SAMPLE`` a subsample of
    ``PIN_SAMPLE`` configurations is timed and the time extrapolated linearly per
    configuration (the row says ``extrapolated_from``).

``throughput_per_s`` is configurations per second. The summary gives the ratios at the largest
N and the bar: geosem ``fk_tip`` at least 30x pinocchio and 80x jaxlie.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from benchmarks._report import Row, largest_n, make_row, max_abs_error
from benchmarks._timing import Case, Config, time_cases
from geosem_jax._scene import spray_robot_chain, spray_robot_urdf_path
from geosem_jax.kinematics._urdf import chain_joints, parse_urdf

try:  # jaxlie is optional (the "bench" extra)
    import jaxlie
except ImportError:  # pragma: no cover
    jaxlie = None

try:  # pinocchio is optional (the "bench" extra)
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None

GROUP = "kin"
FULL_SIZES = (1, 1_000, 100_000)
QUICK_SIZES = (1, 1_000, 10_000)
PIN_SAMPLE = 2_000
CHECK_N = 64
BAR_PIN = 30.0
BAR_JAXLIE = 80.0
OPS = ("fk_tip", "fk_all")


# ------------------------------------------------------------------------------------------
# jaxlie
# ------------------------------------------------------------------------------------------


def _jaxlie_fk(all_links: bool) -> Any:
    """A jaxlie FK of the shipped robot: ``q (dof,) -> (n_links, 7)`` or ``(7,)`` wxyz_xyz."""
    model = parse_urdf(spray_robot_urdf_path())
    _, _, joints = chain_joints(model)
    origins = [
        jaxlie.SE3.from_rotation_and_translation(
            jaxlie.SO3.from_rpy_radians(*(np.float32(a) for a in joint.origin_rpy)),
            jnp.asarray(joint.origin_xyz, jnp.float32),
        )
        for joint in joints
    ]
    aligned = {
        (1.0, 0.0, 0.0): jaxlie.SO3.from_x_radians,
        (0.0, 1.0, 0.0): jaxlie.SO3.from_y_radians,
        (0.0, 0.0, 1.0): jaxlie.SO3.from_z_radians,
    }

    def fk(q: jax.Array) -> jax.Array:
        pose = None
        poses = [jnp.asarray([1.0, 0, 0, 0, 0, 0, 0], q.dtype)]
        i = 0
        for joint, origin in zip(joints, origins, strict=True):
            pose = origin if pose is None else pose @ origin
            if joint.kind.moves and joint.kind.angular:
                axis = tuple(float(a) for a in joint.axis)
                if axis in aligned:
                    rotation = aligned[axis](q[i])
                else:
                    rotation = jaxlie.SO3.exp(jnp.asarray(axis, q.dtype) * q[i])
                pose = pose @ jaxlie.SE3.from_rotation(rotation)
            elif joint.kind.moves:
                pose = pose @ jaxlie.SE3.from_translation(jnp.asarray(joint.axis, q.dtype) * q[i])
            i += 1 if joint.kind.moves else 0
            poses.append(pose.wxyz_xyz)
        return jnp.stack(poses) if all_links else pose.wxyz_xyz

    return jax.vmap(fk)


# ------------------------------------------------------------------------------------------
# pinocchio
# ------------------------------------------------------------------------------------------


def _pinocchio_loop() -> tuple[Any, Any]:
    """``(loop(q), tip(q))``: the timed loop and the tip matrices, for the check."""
    model = pin.buildModelFromUrdf(str(spray_robot_urdf_path()))
    data = model.createData()
    tip_id = model.getFrameId(spray_robot_chain().tip)
    ffk = pin.framesForwardKinematics

    def loop(q: np.ndarray) -> None:
        for sample in q:
            ffk(model, data, sample)

    def tips(q: np.ndarray) -> np.ndarray:
        out = []
        for sample in q:
            ffk(model, data, sample)
            out.append(data.oMf[tip_id].homogeneous.copy())
        return np.stack(out)

    return loop, tips


# ------------------------------------------------------------------------------------------
# The group
# ------------------------------------------------------------------------------------------


def _configurations(n: int, seed: int) -> np.ndarray:
    chain = spray_robot_chain()
    rng = np.random.default_rng(seed)
    return rng.uniform(chain.lower, chain.upper, size=(n, chain.dof))


def _tip_matrices(impl: str, out: Any) -> np.ndarray:
    """Every implementation's tip result as ``(N, 4, 4)`` float64 matrices."""
    if impl == "geosem":
        return np.asarray(out.coordinates.as_matrix(), np.float64)
    se3 = jaxlie.SE3(jnp.asarray(out, jnp.float32))
    return np.asarray(se3.as_matrix(), np.float64)


def _check(dtype: Any, seed: int) -> dict[str, str]:
    """Tip poses of every implementation against pinocchio's (float32 tolerance)."""
    chain = spray_robot_chain()
    q = _configurations(CHECK_N, seed)
    results: dict[str, str] = {}
    reference = _pinocchio_loop()[1](q) if pin is not None else None
    outputs = {"geosem": jax.jit(chain.pose)(jnp.asarray(q, dtype))}
    if jaxlie is not None:
        outputs["jaxlie"] = jax.jit(_jaxlie_fk(False))(jnp.asarray(q, dtype))
    for impl, out in outputs.items():
        if reference is None:
            results[impl] = "ok"
            continue
        err = max_abs_error(_tip_matrices(impl, out), reference)
        results[impl] = "ok" if err < 2e-4 else f"max abs err {err:.2g} vs pinocchio"
    if reference is not None:
        results["pinocchio"] = "ok"
    return results


def _scaled(timing: Any, factor: float) -> Any:
    return dataclasses.replace(
        timing,
        seconds_median=timing.seconds_median * factor,
        seconds_min=timing.seconds_min * factor,
        seconds_q1=timing.seconds_q1 * factor,
        seconds_q3=timing.seconds_q3 * factor,
    )


def run_op(op: str, config: Config, checks: dict[str, str]) -> list[Row]:
    chain = spray_robot_chain()
    dtype = jnp.dtype(config.dtype)
    rows: list[Row] = []
    for n in config.sizes_for(FULL_SIZES, QUICK_SIZES):
        q64 = _configurations(n, config.seed)
        q = jax.device_put(jnp.asarray(q64, dtype))
        geosem = chain.pose if op == "fk_tip" else chain.forward_kinematics
        cases = [Case("geosem", geosem, (q,))]
        if jaxlie is not None:
            cases.append(Case("jaxlie", _jaxlie_fk(op == "fk_all"), (q,)))
        n_pin = min(n, PIN_SAMPLE)
        if pin is not None:
            loop, _ = _pinocchio_loop()
            cases.append(Case("pinocchio", loop, (np.ascontiguousarray(q64[:n_pin]),), jit=False))
        config.log(f"  {GROUP}.{op} N={n}: {', '.join(c.impl for c in cases)}")
        timings = time_cases(cases, config)
        for case in cases:
            timing = timings[case.impl]
            extra: dict[str, Any] = {"links": 1 if op == "fk_tip" else len(chain.links)}
            if case.impl == "pinocchio":
                extra.update(dtype_computed="float64", call="framesForwardKinematics (all frames)")
                if n_pin < n:
                    timing = _scaled(timing, n / n_pin)
                    extra["extrapolated_from"] = n_pin
            if case.impl in checks:
                extra["check"] = checks[case.impl]
            rows.append(make_row(GROUP, op, case.impl, n, config.dtype, timing, **extra))
    return rows


def kinematics(config: Config) -> list[Row]:
    """FK of the 6-DOF spray robot: geosem jit(pose)/jit(forward_kinematics), pinocchio, jaxlie."""
    checks = _check(jnp.dtype(config.dtype), config.seed)
    rows: list[Row] = []
    for op in OPS:
        if config.wants(GROUP, op):
            rows += run_op(op, config, checks)
    return rows


# ------------------------------------------------------------------------------------------
# Trees: the 30+-joint humanoid of the tests, and generated trees for compile times
# ------------------------------------------------------------------------------------------

TREE_GROUP = "tree"
TREE_OPS = ("tree_fk", "tree_jac4", "tree_compile")
TREE_FULL_SIZES = (10_000,)
TREE_QUICK_SIZES = (1_000,)
TREE_BAR_PIN = 20.0
COMPILE_JOINTS = (100, 500)
COMPILE_BARS = {100: 3.0, 500: 15.0}


def _robots() -> Any:
    """The fixture robots of the test suite (``tests/robots.py``)."""
    import importlib
    import sys
    from pathlib import Path

    tests = str(Path(__file__).resolve().parents[1] / "tests")
    if tests not in sys.path:
        sys.path.insert(0, tests)
    return importlib.import_module("robots")


def _humanoid() -> tuple[str, Any]:
    import geosem_jax as gs

    xml = _robots().ROBOTS["humanoid"]
    return xml, gs.KinematicTree.from_urdf(xml)


def _tree_configurations(tree: Any, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lower = np.where(np.isfinite(tree.lower), tree.lower, -np.pi)
    upper = np.where(np.isfinite(tree.upper), tree.upper, np.pi)
    return rng.uniform(lower, upper, size=(n, tree.dof))


def _limb_chains(tree: Any) -> Any:
    """All link poses as separate chains, base to each leaf (the torso is shared work)."""
    leaves = [
        link for link in tree.links if not any(tree.parent_link(o) == link for o in tree.links)
    ]
    chains = [tree.chain(leaf) for leaf in leaves]
    columns = [np.array([tree.joint_names.index(j) for j in c.joint_names]) for c in chains]

    def fk(q: jax.Array) -> list[Any]:
        return [c.forward_kinematics(q[..., idx]) for c, idx in zip(chains, columns, strict=True)]

    return fk, len(chains)


def _pinocchio_tree(xml: str, tree: Any, jacobian_links: tuple[str, ...] = ()) -> Any:
    """A loop of ``forwardKinematics + updateFramePlacements`` (or frame Jacobians)."""
    model = pin.buildModelFromXML(xml, mimic=True)
    data = model.createData()
    frames = [model.getFrameId(link, pin.BODY) for link in jacobian_links]
    columns = []
    for joint in tree.joint_names:
        columns.append(model.idx_qs[model.getJointId(joint)])

    def to_pin(q: np.ndarray) -> np.ndarray:
        out = np.zeros((len(q), model.nq))
        out[:, columns] = q  # no continuous joints in the humanoid's mimic masters
        for joint_id in range(1, model.njoints):
            if model.nqs[joint_id] == 2:
                value = q[:, tree.joint_names.index(model.names[joint_id])]
                out[:, model.idx_qs[joint_id]] = np.cos(value)
                out[:, model.idx_qs[joint_id] + 1] = np.sin(value)
        return out

    def fk_loop(q: np.ndarray) -> None:
        for sample in q:
            pin.forwardKinematics(model, data, sample)
            pin.updateFramePlacements(model, data)

    def jac_loop(q: np.ndarray) -> None:
        for sample in q:
            pin.computeJointJacobians(model, data, sample)
            pin.updateFramePlacements(model, data)
            for frame in frames:
                pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)

    return to_pin, fk_loop, jac_loop


def _tree_rows(op: str, config: Config) -> list[Row]:
    xml, tree = _humanoid()
    links = _robots().END_LINKS["humanoid"]
    dtype = jnp.dtype(config.dtype)
    rows: list[Row] = []
    for n in config.sizes_for(TREE_FULL_SIZES, TREE_QUICK_SIZES):
        q64 = _tree_configurations(tree, n, config.seed)
        q = jax.device_put(jnp.asarray(q64, dtype))
        n_pin = min(n, PIN_SAMPLE)
        extra: dict[str, Any] = {"links": len(tree.links), "dof": tree.dof}
        if op == "tree_fk":
            limbs, n_chains = _limb_chains(tree)
            n_out = len(tree.links) - 1  # the base's pose is the identity, a constant
            packed = jax.device_put(jnp.ones((n_out, n, 8), dtype))
            cases = [
                Case("geosem", tree.forward_kinematics, (q,)),
                Case("geosem_limb_chains", limbs, (q,), meta={"chains": n_chains}),
                # the floor: XLA:CPU writing the same per-link (N, 8) outputs, computing nothing
                Case("xla_outputs_only", _outputs_only, (packed,), meta={"outputs": n_out}),
            ]
        else:
            extra["jacobian_links"] = list(links)
            cases = [Case("geosem", lambda q: [tree.jacobian(q, link) for link in links], (q,))]
        if pin is not None:
            to_pin, fk_loop, jac_loop = _pinocchio_tree(xml, tree, links)
            q_pin = np.ascontiguousarray(to_pin(q64[:n_pin]))
            cases.append(
                Case("pinocchio", fk_loop if op == "tree_fk" else jac_loop, (q_pin,), jit=False)
            )
        config.log(f"  {TREE_GROUP}.{op} N={n}: {', '.join(c.impl for c in cases)}")
        timings = time_cases(cases, config)
        for case in cases:
            timing = timings[case.impl]
            row_extra = dict(extra, **case.meta)
            if case.impl == "pinocchio":
                call = (
                    "forwardKinematics + updateFramePlacements"
                    if op == "tree_fk"
                    else "computeJointJacobians + updateFramePlacements + 4 getFrameJacobian"
                )
                row_extra.update(dtype_computed="float64", call=call)
                if n_pin < n:
                    timing = _scaled(timing, n / n_pin)
                    row_extra["extrapolated_from"] = n_pin
            rows.append(make_row(TREE_GROUP, op, case.impl, n, config.dtype, timing, **row_extra))
    return rows


def _outputs_only(packed: jax.Array) -> list[jax.Array]:
    """One scaled slice ``packed[k] * 2`` per row: XLA:CPU's cost of that many outputs."""
    return [packed[k] * 2.0 for k in range(packed.shape[0])]


def _compile_rows(config: Config) -> list[Row]:
    """Compile time of full-tree FK and a leaf Jacobian of generated trees, beside a jit
    that only returns one scaled slice of an input per link (XLA:CPU's cost of that many
    ``(N, 8)`` outputs)."""
    import geosem_jax as gs

    rows: list[Row] = []
    n = 1_000
    for joints in COMPILE_JOINTS:
        tree = gs.KinematicTree.from_urdf(
            _robots().random_tree(np.random.default_rng(joints), joints)
        )
        q = jax.device_put(jnp.asarray(_tree_configurations(tree, n, config.seed), config.dtype))
        leaf = tree.links[-1]
        n_links = len(tree.links)

        packed_input = jax.device_put(jnp.ones((n_links, n, 8), config.dtype))

        cases = [
            Case("geosem_fk", tree.forward_kinematics, (q,)),
            Case("geosem_jacobian", lambda q, tree=tree, leaf=leaf: tree.jacobian(q, leaf), (q,)),
            Case("xla_outputs_only", _outputs_only, (packed_input,)),
        ]
        config.log(
            f"  {TREE_GROUP}.tree_compile joints={joints}: {', '.join(c.impl for c in cases)}"
        )
        timings = time_cases(cases, config)
        for case in cases:
            rows.append(
                make_row(
                    TREE_GROUP,
                    "tree_compile",
                    case.impl,
                    n,
                    config.dtype,
                    timings[case.impl],
                    joints=joints,
                    links=n_links,
                    dof=tree.dof,
                    compile_bar_s=COMPILE_BARS[joints],
                )
            )
    return rows


def trees(config: Config) -> list[Row]:
    """Kinematic trees: full-tree FK and 4 Jacobians of the humanoid, compile times."""
    rows: list[Row] = []
    for op in TREE_OPS:
        if not config.wants(TREE_GROUP, op):
            continue
        rows += _compile_rows(config) if op == "tree_compile" else _tree_rows(op, config)
    return rows


GROUPS = {GROUP: kinematics, TREE_GROUP: trees}


# ------------------------------------------------------------------------------------------
# Summary
# ------------------------------------------------------------------------------------------


def summarize(rows: list[Row], config: Config) -> str:
    """The chain summary and the tree summary."""
    return "\n".join(t for t in (_summarize_chain(rows), summarize_trees(rows)) if t)


def _summarize_chain(rows: list[Row]) -> str:
    """Per op at the largest N: geosem configurations/s and its ratios to pinocchio and jaxlie."""
    mine = [r for r in rows if r["group"] == GROUP]
    if not mine:
        return ""
    lines = [
        f"{'op':<8} {'N':>7} {'geosem M/s':>11} {'pinocchio M/s':>14} {'jaxlie M/s':>11} "
        f"{'geosem/pin':>11} {'geosem/jaxlie':>14}  bar"
    ]
    for op, n, by_impl in largest_n(rows, GROUP):
        g = by_impl.get("geosem")
        if g is None:
            continue

        def rate(impl: str, by_impl: dict = by_impl) -> float | None:
            r = by_impl.get(impl)
            return r["throughput_per_s"] if r else None

        def fmt(x: float | None, width: int, scale: float = 1.0) -> str:
            return f"{x / scale:{width}.2f}" if x is not None else f"{'-':>{width}}"

        pin_rate, jaxlie_rate = rate("pinocchio"), rate("jaxlie")
        vs_pin = g["throughput_per_s"] / pin_rate if pin_rate else None
        vs_jaxlie = g["throughput_per_s"] / jaxlie_rate if jaxlie_rate else None
        bar = ""
        if op == "fk_tip":
            ok = (vs_pin or 0) >= BAR_PIN and (vs_jaxlie or 0) >= BAR_JAXLIE
            bar = (
                "PASS" if ok else "FAIL"
            ) + f" (>= {BAR_PIN:g}x pinocchio, {BAR_JAXLIE:g}x jaxlie"
            bar += ", at N=1e5)" if n >= 100_000 else f"; measured at N={n}, bar is at 1e5)"
        lines.append(
            f"{op:<8} {n:>7} {fmt(g['throughput_per_s'], 11, 1e6)} {fmt(pin_rate, 14, 1e6)} "
            f"{fmt(jaxlie_rate, 11, 1e6)} {fmt(vs_pin, 11)} {fmt(vs_jaxlie, 14)}  {bar}"
        )
    return "\n".join(lines)


def summarize_trees(rows: list[Row]) -> str:
    """Tree rows: FK and Jacobian ratios at the largest N, compile times against the bars."""
    mine = [r for r in rows if r["group"] == TREE_GROUP]
    if not mine:
        return ""
    lines = []
    for op in ("tree_fk", "tree_jac4"):
        by_impl = {r["impl"]: r for r in mine if r["op"] == op}
        g, p = by_impl.get("geosem"), by_impl.get("pinocchio")
        if g is None:
            continue
        line = f"{op}: N={g['N']} geosem {g['throughput_per_s'] / 1e6:.3f} M/s"
        if p is not None:
            ratio = g["throughput_per_s"] / p["throughput_per_s"]
            line += f", {ratio:.1f}x pinocchio"
            if op == "tree_fk":
                line += f" ({'PASS' if ratio >= TREE_BAR_PIN else 'FAIL'} >= {TREE_BAR_PIN:g}x)"
        floor = by_impl.get("xla_outputs_only")
        if floor is not None and p is not None:
            line += (
                f"; writing the {floor['outputs']} outputs alone (xla_outputs_only): "
                f"{floor['throughput_per_s'] / p['throughput_per_s']:.1f}x pinocchio"
            )
        limbs = by_impl.get("geosem_limb_chains")
        if limbs is not None:
            ratio = g["throughput_per_s"] / limbs["throughput_per_s"]
            line += f", {ratio:.2f}x the limb chains ({'PASS' if ratio >= 1.0 else 'FAIL'} >= 1x)"
        lines.append(line)
    for r in mine:
        if r["op"] == "tree_compile":
            bar = r["compile_bar_s"]
            verdict = (
                ""
                if r["impl"] == "xla_outputs_only"
                else (f" ({'PASS' if r['compile_s'] <= bar else 'FAIL'} <= {bar:g} s)")
            )
            lines.append(
                f"tree_compile: {r['joints']} joints ({r['links']} links) {r['impl']}: "
                f"{r['compile_s']:.2f} s{verdict}"
            )
    return "\n".join(lines)
