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
# The test suite's fixture robots (benchmarks/tree.py builds its random tree from them)
# ------------------------------------------------------------------------------------------


def _robots() -> Any:
    """The fixture robots of the test suite (``tests/robots.py``)."""
    import importlib
    import sys
    from pathlib import Path

    tests = str(Path(__file__).resolve().parents[1] / "tests")
    if tests not in sys.path:
        sys.path.insert(0, tests)
    return importlib.import_module("robots")


GROUPS = {GROUP: kinematics}


# ------------------------------------------------------------------------------------------
# Summary
# ------------------------------------------------------------------------------------------


def summarize(rows: list[Row], config: Config) -> str:
    """The chain summary (the tree group is ``benchmarks/tree.py``)."""
    return _summarize_chain(rows)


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
