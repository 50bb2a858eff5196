"""Inverse kinematics of the shipped 6-DOF spray robot: geosem's solvers, pinocchio and IPOPT.

Three comparisons, side by side in one process (CPU):

``random_targets`` (N = 1000 targets)
    Seeded random *reachable* targets: the pinocchio FK (float64) of joint vectors drawn
    uniformly within the limits. A target counts as solved when pinocchio's FK of the returned
    ``q`` is within ``SUCCESS_POSITION`` m and ``SUCCESS_ROTATION`` rad of it (the solvers'
    ``converged`` flags are not trusted; ``false_converged`` counts flags that lie).

    ``solve_ik_s{S}_i{I}``
        ``solvers.solve_ik`` on the whole float32 batch, ``num_seeds=S``, ``max_iterations=I``,
        one pass (``restart_seeds=()``), tolerances set to the success criterion. Full mode
        explores ``GRID``; the derived row ``solve_ik`` is the fastest configuration with
        success >= ``BAR_SUCCESS``.
    ``solve_ik_casadi``
        ``solvers.solve_ik_casadi`` called once per target in a Python loop (float64 targets:
        IPOPT computes in float64). ``--quick`` times the first ``QUICK_SUBSAMPLE`` targets and
        extrapolates linearly (``extrapolated_from``).
    ``solve_ik_casadi_s8``
        The same loop with ``num_seeds=8``: IPOPT restarts from random joint vectors within
        the limits while the FK check of a target fails.
    ``pin_dls``, ``pin_dls_limits``
        Pinocchio's classic damped-least-squares IK loop (the example of its documentation:
        ``err = log6(oMdes.actInv(oMi))``, ``J = Jlog6(.) @ computeJointJacobian(...)``,
        ``v = -J^T (J J^T + damp I)^-1 err``, ``q = integrate(q, v dt)``, ``dt = 0.1``,
        ``damp = 1e-12``, at most ``PIN_IT_MAX`` iterations) from ``q0 = neutral``, on the
        wrist_3 joint placement that puts ee_link on the target. Its stopping threshold is
        ``PIN_EPS`` on ``|err|``, the loosest that implies the success criterion (the example's
        ``1e-4`` does not). ``pin_dls_limits`` wraps angles towards the middle of their range
        and clips into the limits after every step. ``--quick``: subsample as above.

``spray_pose`` (N = 1, float64)
    The paper's pose (``gs.examples_data.pose_e_b()``), one solve per call, median latency
    after warm-up: ``solve_ik`` (default options), ``solve_ik_casadi`` (default options),
    ``ipopt_geosem`` (the same NLP as ``solve_ik_casadi``, built from the public
    ``ik_nlp_expressions`` with the same options, called bare: no target check, no FK
    verification) and ``ipopt_hand``: IPOPT on a *hand-written* CasADi SX model of the same
    robot -- the URDF read with ``xml.etree``, FK as plain 4x4 products of the joint origins
    and Rodrigues joint rotations, cost ``|log(T_t^-1 T(q))|^2`` with a standard SE3 log
    (rotation vector ``atan2(|a|, (tr R - 1)/2) a/|a|``, ``a = vee(R - R^T)/2``, Taylor series
    near the solution; ``v = V^-1 t``), target parameter ``wxyz_xyz`` as in geosem, and the
    IPOPT options of ``solvers/_ik_casadi.py``. Rows carry IPOPT's iteration counts and the
    size of each model's cost / Hessian graphs (``n_instructions``); ``check`` says whether the
    two cost functions agree (1e-9) at random joints and targets. (The matrix-based log loses
    accuracy near a rotation by pi; the spray pose's error starts at 2.09 rad.) Full mode
    adds ``solve_ik_f32``: the same pose in float32 (x64 off). ``solve_ik_sync_dispatch``
    (a reference, not a bar): the same call in a fresh process whose JAX CPU client runs
    every computation inline (``jax_cpu_enable_async_dispatch=False``), median of 200-call
    rounds -- the Python and kernel time without the caller/worker hand-offs.

``task_<robot>_<kind>`` (N = 1000 targets)
    The solvers with *no options* on seeded random reachable targets of ``spray6`` (the
    shipped arm) and ``panda7`` (``geosem_jax/data/panda_dh7.urdf``): full poses on both,
    ``gs.Position`` and ``solvers.AxisTarget`` (tool z axis) on ``spray6``. ``solve_ik`` on
    the float32 batch; ``solve_ik_casadi`` and the pinocchio DLS loop with limits (pose; on
    the frame Jacobian's 3 translation rows for position targets) per target in float64
    (``--quick``: first ``QUICK_SUBSAMPLE``, extrapolated). Success by pinocchio within
    ``SUCCESS_POSITION`` / ``SUCCESS_ROTATION`` on what the kind constrains. Bars: pose
    >= 99.5 % (spray6 <= 0.1 s, panda7 <= 0.25 s), position >= 99.9 %, axis >= 99.5 %,
    compile <= 2 s on spray6.

``task_humanoid_4pose`` (N = 1000 problems)
    Four pose targets at once on the 32-dof humanoid of the tests (``tests/robots.py``): both
    gripper tool points and both soles, from the pinocchio FK (``mimic=True`` model) of joint
    vectors uniform within the limits. ``solve_ik`` defaults on the float32 batch; the
    pinocchio DLS loop on the four frames stacked (:func:`pinocchio_dls_tree`, float64,
    ``--quick``: first ``QUICK_SUBSAMPLE``, extrapolated). Success: all four links within
    ``SUCCESS_POSITION`` / ``SUCCESS_ROTATION`` by pinocchio. Bar: >= 99 % in <= 1 s.

``task_g1_4pose`` (N = 1000 problems)
    Four pose targets at once (both ``*_ankle_roll_link`` feet and both ``*_hand_palm_link``
    palms) on example-robot-data's 43-dof Unitree G1 with hands (the tree below ``pelvis``),
    from pinocchio's FK of joint vectors uniform within the whole joint range; ``solve_ik``
    defaults on the float32 batch; success by pinocchio's FK. The 14 finger joints move no
    target and are left out of the LM systems. Bar (issue 27.4): >= 99.5 % in <= 1 s,
    compile <= 8 s.

``task_g1_floating_4pose`` (N = 1000 problems)
    The same four pose targets on the G1 with a floating base (``from_urdf(...,
    floating_base=True)``: ``nq = 50``, ``nv = 49``; the targets w.r.t. ``world``), from
    pinocchio's FK (``JointModelFreeFlyer`` root) of random valid configurations: the base at a
    uniform position in ``[-1, 1]³`` with a uniform orientation, the joints uniform within
    their limits. ``solve_ik`` defaults from ``q0 = tree.neutral()`` on the float32 batch (LM
    steps in the tangent space); success by pinocchio's FK; ``valid_rate``: returned ``q``
    with a unit base quaternion and the joints within their limits. Bar (issue 25): >= 99 % in
    <= 1.5 s, compile <= 8 s.

``compile_tree50``
    The compile of ``solve_ik`` (first call minus a steady call) on a generated 50-joint tree
    (``random_tree``) with pose targets on its four deepest leaves, beside the ahead-of-time
    compile of the same tree's full FK. Bar: <= 6 s.

``compile_s`` of a solver row is its first call minus a steady-state call (trace, lower and XLA
compile for ``solve_ik``; NLP build, IPOPT set-up and the jitted FK check for the CasADi
path). The summary checks the bars: batched ``solve_ik`` >= 99.5 % success on 1000 targets in
<= 0.25 s after compilation with compile <= 5 s; single spray pose ``solve_ik`` <= 0.2 ms;
``solve_ik_casadi`` <= 1.2x the hand-written IPOPT time; no false ``converged`` flag.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib.resources
import json
import math
import os
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable
from typing import Any

import casadi
import jax
import jax.numpy as jnp
import numpy as np
import pinocchio as pin

import geosem_jax as gs
import solvers
from benchmarks._report import Row, make_row
from benchmarks._timing import Case, Config, Timing, time_cases
from solvers._ik_casadi import ik_nlp_expressions, nlpsol_options

GROUP = "ik"
N_TARGETS = 1000
QUICK_SUBSAMPLE = 100
SUCCESS_POSITION = 1e-5
SUCCESS_ROTATION = 1e-4
GRID: tuple[tuple[int, int], ...] = (
    (1, 50),
    (8, 25),
    (8, 50),
    (12, 15),
    (12, 20),
    (12, 25),
    (16, 12),
    (16, 15),
    (20, 12),
    (24, 12),
)
"""``(num_seeds, max_iterations)`` explored in full mode (``(1, 50)`` is the default)."""
DEFAULT_CONFIG = (16, 15)
"""The configuration ``--quick`` runs: the fastest >= 99.5 % one of the full grid so far."""
PIN_IT_MAX = 1000
PIN_DT = 0.1
PIN_DAMP = 1e-12
PIN_EPS = 5e-6
BAR_SUCCESS = 0.995
BAR_BATCH_S = 0.25
BAR_COMPILE_S = 5.0
BAR_LATENCY_S = 2e-4
BAR_CASADI_RATIO = 1.2
IPOPT_OPTIONS: dict[str, Any] = nlpsol_options("ipopt", 200, 1e-14)
"""The options ``solve_ik_casadi`` gives IPOPT with its defaults (the baseline gets the same)."""


# ------------------------------------------------------------------------------------------
# Targets and the independent check (pinocchio, float64)
# ------------------------------------------------------------------------------------------


@functools.cache
def _pinocchio() -> tuple[Any, Any, int, int]:
    """``(model, data, ee_link frame id, wrist_3 joint id)`` of the shipped URDF."""
    model = pin.buildModelFromUrdf(str(gs.examples_data.spray_robot_urdf_path()))
    frame_id = model.getFrameId("ee_link")
    return model, model.createData(), frame_id, model.frames[frame_id].parentJoint


def _fk(q: np.ndarray) -> np.ndarray:
    """``T_base_ee`` ``(..., 4, 4)`` by pinocchio for joint vectors ``(..., 6)``."""
    model, data, frame_id, _ = _pinocchio()
    q = np.asarray(q, np.float64)
    out = np.empty((*q.shape[:-1], 4, 4))
    for index in np.ndindex(q.shape[:-1]):
        pin.framesForwardKinematics(model, data, q[index])
        out[index] = data.oMf[frame_id].homogeneous
    return out


def _errors(q: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position (m) and rotation (rad) errors of FK(q) against ``targets`` ``(n, 4, 4)``."""
    achieved = _fk(q)
    position = np.linalg.norm(achieved[:, :3, 3] - targets[:, :3, 3], axis=-1)
    relative = np.swapaxes(targets[:, :3, :3], -1, -2) @ achieved[:, :3, :3]
    rotation = np.array([np.linalg.norm(pin.log3(r)) for r in relative])
    return position, rotation


def _targets(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``(q_true, T)``: ``N_TARGETS`` random joint vectors within the limits and their FK."""
    chain = gs.examples_data.spray_robot_chain()
    rng = np.random.default_rng(seed)
    q = rng.uniform(chain.lower, chain.upper, size=(N_TARGETS, chain.dof))
    return q, _fk(q)


def _pose(matrices: np.ndarray, dtype: Any) -> gs.Pose:
    chain = gs.examples_data.spray_robot_chain()
    return gs.Pose(chain.pose_semantics(), gs.SE3.from_matrix(jnp.asarray(matrices, dtype)))


def _quality(q: Any, converged: Any, targets: np.ndarray) -> dict[str, Any]:
    """Success (by pinocchio's FK), the solver's honesty, and limits of solutions ``q``."""
    chain = gs.examples_data.spray_robot_chain()
    q = np.asarray(q, np.float64)
    position, rotation = _errors(q, targets)
    success = (position < SUCCESS_POSITION) & (rotation < SUCCESS_ROTATION)
    converged = np.asarray(converged, bool)
    within = np.all((q >= chain.lower) & (q <= chain.upper), axis=-1)
    return {
        "targets_checked": len(targets),
        "success_rate": float(np.mean(success)),
        "converged_rate": float(np.mean(converged)),
        "false_converged": int(np.sum(converged & ~success)),
        "within_limits_rate": float(np.mean(within)),
        "max_position_error_solved": float(np.max(position[success], initial=0.0)),
        "max_rotation_error_solved": float(np.max(rotation[success], initial=0.0)),
    }


def _first_call_compile(timing: Timing) -> Timing:
    """A non-jit case's timing with ``compile_s`` = its first call minus a steady call (trace,
    lower and compile of what the call jits) and its output dropped."""
    return dataclasses.replace(
        timing, compile_s=max(0.0, timing.compile_s - timing.seconds_median), output=None
    )


def _manual_timing(total_s: float, compile_s: float, per_call: list[float]) -> Timing:
    """A :class:`Timing` for a loop measured once (``seconds_median`` = the whole loop)."""
    q1, q3 = np.percentile(per_call, [25, 75]) if per_call else (total_s, total_s)
    median = float(np.median(per_call)) if per_call else total_s
    spread = (q3 - q1) / median if median > 0 else 0.0
    return Timing(
        compile_s=compile_s,
        seconds_median=total_s,
        seconds_min=total_s,
        seconds_q1=total_s * (1 - spread / 2),
        seconds_q3=total_s * (1 + spread / 2),
        samples=1,
        inner=1,
    )


# ------------------------------------------------------------------------------------------
# (a) random targets
# ------------------------------------------------------------------------------------------


def _solve_ik_rows(config: Config, targets: np.ndarray) -> list[Row]:
    chain = gs.examples_data.spray_robot_chain()
    with jax.enable_x64(False):
        target = jax.block_until_ready(_pose(targets, jnp.float32))
    grid = (DEFAULT_CONFIG,) if config.quick else GRID
    cases = []
    for seeds, iterations in grid:
        fn = functools.partial(
            solvers.solve_ik,
            chain,
            target,
            num_seeds=seeds,
            max_iterations=iterations,
            restart_seeds=(),
            position_tolerance=SUCCESS_POSITION,
            rotation_tolerance=SUCCESS_ROTATION,
        )
        cases.append(Case(f"solve_ik_s{seeds}_i{iterations}", fn, (), jit=False))
    config.log(f"  {GROUP}.random_targets N={N_TARGETS}: {', '.join(c.impl for c in cases)}")
    with jax.enable_x64(False):  # float32 whatever the global setting (--dtype float64)
        timings = time_cases(cases, config, N_TARGETS, keep_outputs=True)
    rows = []
    for case, (seeds, iterations) in zip(cases, grid, strict=True):
        timing = timings[case.impl]
        solution = timing.output
        timing = _first_call_compile(timing)
        quality = _quality(solution.q, solution.converged, targets)
        its = np.asarray(solution.iterations)
        rows.append(
            make_row(
                GROUP,
                "random_targets",
                case.impl,
                N_TARGETS,
                "float32",
                timing,
                solver="solve_ik",
                num_seeds=seeds,
                max_iterations=iterations,
                iterations_mean=float(np.mean(its)),
                iterations_max=int(np.max(its)),
                **quality,
            )
        )
    chosen = [r for r in rows if r["success_rate"] >= BAR_SUCCESS and r["false_converged"] == 0]
    if chosen:
        best = min(chosen, key=lambda r: r["seconds_median"])
        rows.append({**best, "impl": "solve_ik", "best_of": best["impl"]})
    return rows


def _solve_ik_casadi_row(config: Config, targets: np.ndarray, num_seeds: int = 1) -> Row:
    chain = gs.examples_data.spray_robot_chain()
    n = QUICK_SUBSAMPLE if config.quick else len(targets)
    impl = "solve_ik_casadi" if num_seeds == 1 else f"solve_ik_casadi_s{num_seeds}"
    config.log(f"  {GROUP}.random_targets {impl}: {n} targets in a loop")
    with jax.enable_x64(True):
        poses = [_pose(m, jnp.float64) for m in targets[:n]]
        solve = functools.partial(
            solvers.solve_ik_casadi,
            chain,
            num_seeds=num_seeds,
            position_tolerance=SUCCESS_POSITION,
            rotation_tolerance=SUCCESS_ROTATION,
        )
        start = time.perf_counter()
        solve(poses[0])  # NLP build, IPOPT set-up, FK check compile
        first = time.perf_counter() - start
        per_call, q, converged, iterations = [], [], [], []
        start = time.perf_counter()
        for pose in poses:
            t0 = time.perf_counter()
            solution = solve(pose)
            per_call.append(time.perf_counter() - t0)
            q.append(np.asarray(solution.q))
            converged.append(bool(solution.converged))
            iterations.append(int(solution.iterations))
        total = time.perf_counter() - start
    scale = len(targets) / n
    timing = _manual_timing(total * scale, max(0.0, first - per_call[0]), per_call)
    extra: dict[str, Any] = {
        "solver": "solve_ik_casadi",
        "num_seeds": num_seeds,
        "per_target_median_s": np.median(per_call),
    }
    return _loop_row(impl, targets, n, timing, q, converged, iterations, extra)


def _loop_row(
    impl: str,
    targets: np.ndarray,
    n: int,
    timing: Timing,
    q: list[np.ndarray],
    converged: list[bool],
    iterations: list[int],
    extra: dict[str, Any],
) -> Row:
    """The row of a solver called once per target on the first ``n`` of ``targets``."""
    if n < len(targets):
        extra["extrapolated_from"] = n
    extra.update(_quality(np.stack(q), converged, targets[:n]))
    return make_row(
        GROUP,
        "random_targets",
        impl,
        len(targets),
        "float64",
        timing,
        iterations_mean=float(np.mean(iterations)),
        iterations_max=int(np.max(iterations)),
        **extra,
    )


def _wrap_clip(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Angles wrapped by whole turns towards the middle of their range, then clipped."""
    center = 0.5 * (lower + upper)
    q = q - 2 * np.pi * np.round((q - center) / (2 * np.pi))
    return np.clip(q, lower, upper)


def pinocchio_dls(target: np.ndarray, limits: bool) -> tuple[np.ndarray, int, bool]:
    """The classic pinocchio IK loop for ee_link at ``target`` (4x4): ``(q, iterations, ok)``."""
    model, data, frame_id, joint_id = _pinocchio()
    return _dls_pose_loop(model, data, frame_id, joint_id, target, limits)


def _dls_pose_loop(
    model: Any, data: Any, frame_id: int, joint_id: int, target: np.ndarray, limits: bool
) -> tuple[np.ndarray, int, bool]:
    """Damped least squares on ``log6`` of joint ``joint_id``'s placement that puts frame
    ``frame_id`` (fixed on it) at ``target``; angles wrapped and clipped if ``limits``."""
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    oMdes = pin.SE3(target) * model.frames[frame_id].placement.inverse()
    q = pin.neutral(model)
    eye = np.eye(6)
    for i in range(PIN_IT_MAX):
        pin.forwardKinematics(model, data, q)
        dMi = oMdes.actInv(data.oMi[joint_id])
        err = pin.log6(dMi).vector
        if np.linalg.norm(err) < PIN_EPS:
            return q, i, True
        J = pin.Jlog6(dMi) @ pin.computeJointJacobian(model, data, q, joint_id)
        v = -J.T @ np.linalg.solve(J @ J.T + PIN_DAMP * eye, err)
        q = pin.integrate(model, q, v * PIN_DT)
        if limits:
            q = _wrap_clip(q, lower, upper)
    return q, PIN_IT_MAX, False


def _pinocchio_rows(config: Config, targets: np.ndarray) -> list[Row]:
    n = QUICK_SUBSAMPLE if config.quick else len(targets)
    rows = []
    for impl, limits in (("pin_dls", False), ("pin_dls_limits", True)):
        config.log(f"  {GROUP}.random_targets {impl}: {n} targets in a loop")
        pinocchio_dls(targets[0], limits)  # warm-up
        per_call, q, converged, iterations = [], [], [], []
        start = time.perf_counter()
        for target in targets[:n]:
            t0 = time.perf_counter()
            qi, its, ok = pinocchio_dls(target, limits)
            per_call.append(time.perf_counter() - t0)
            q.append(qi)
            converged.append(ok)
            iterations.append(its)
        total = time.perf_counter() - start
        timing = _manual_timing(total * len(targets) / n, 0.0, per_call)
        extra: dict[str, Any] = {
            "solver": "pinocchio DLS (classic example)",
            "dtype_computed": "float64",
            "per_target_median_s": float(np.median(per_call)),
            "dt": PIN_DT,
            "eps": PIN_EPS,
            "it_max": PIN_IT_MAX,
        }
        rows.append(_loop_row(impl, targets, n, timing, q, converged, iterations, extra))
    return rows


# ------------------------------------------------------------------------------------------
# (c) IPOPT on a hand-written CasADi model of the robot
# ------------------------------------------------------------------------------------------


def _rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF ``rpy``: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    cr, sr, cp, sp, cy, sy = (f(a) for a in (roll, pitch, yaw) for f in (math.cos, math.sin))
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _floats(element: Any, name: str, default: str) -> list[float]:
    return [
        float(v) for v in (element.get(name, default) if element is not None else default).split()
    ]


def hand_written_model(urdf_path: str) -> tuple[Any, Any, Any, np.ndarray, np.ndarray]:
    """``(q, p, cost, lower, upper)``: SX FK of the URDF's chain and the SE3 log cost, by hand.

    ``T(q)`` is the product, base to tip, of each joint's origin ``[R(rpy) xyz; 0 1]`` and, for
    a revolute joint, ``[Rodrigues(axis, q_i) 0; 0 1]``. ``p`` is the target ``wxyz_xyz``.
    """
    root = ET.parse(urdf_path).getroot()
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    children = {j.find("parent").get("link") for j in root.findall("joint")}
    tip = next(link for link in joints if link not in children)
    chain = []
    link = tip
    while link in joints:
        chain.append(joints[link])
        link = joints[link].find("parent").get("link")
    chain.reverse()
    moving = [j for j in chain if j.get("type") != "fixed"]
    q = casadi.SX.sym("q", len(moving))
    p = casadi.SX.sym("p", 7)
    transform = casadi.SX.eye(4)
    lower, upper = [], []
    i = 0
    for joint in chain:
        origin = joint.find("origin")
        constant = np.eye(4)
        constant[:3, :3] = _rpy(*_floats(origin, "rpy", "0 0 0"))
        constant[:3, 3] = _floats(origin, "xyz", "0 0 0")
        transform = casadi.mtimes(transform, casadi.DM(constant))
        if joint.get("type") == "fixed":
            continue
        if joint.get("type") not in ("revolute", "continuous"):
            raise ValueError(f"hand-written model: unsupported joint {joint.get('name')}")
        axis = np.asarray(_floats(joint.find("axis"), "xyz", "1 0 0"))
        axis = axis / np.linalg.norm(axis)
        k = casadi.DM([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        rotation = (
            casadi.DM.eye(3) + casadi.sin(q[i]) * k + (1 - casadi.cos(q[i])) * casadi.mtimes(k, k)
        )
        motion = casadi.SX.eye(4)
        motion[:3, :3] = rotation
        transform = casadi.mtimes(transform, motion)
        limit = joint.find("limit")
        lower.append(float(limit.get("lower")) if limit is not None else -np.inf)
        upper.append(float(limit.get("upper")) if limit is not None else np.inf)
        i += 1
    error = _se3_log(_inverse_of_parameters(p), transform)
    return q, p, casadi.dot(error, error), np.asarray(lower), np.asarray(upper)


def _inverse_of_parameters(p: Any) -> tuple[Any, Any]:
    """``(R^T, -R^T t)`` of the transform with parameters ``wxyz_xyz``."""
    w, x, y, z = p[0], p[1], p[2], p[3]
    r = casadi.vertcat(
        casadi.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
        casadi.horzcat(2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
        casadi.horzcat(2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
    )
    return r.T, -casadi.mtimes(r.T, p[4:7])


def _se3_log(target_inverse: tuple[Any, Any], transform: Any) -> Any:
    """``log(T_t^-1 T)`` as ``(v, omega)``: a standard SE3 log, smooth at the identity."""
    r_inv, t_inv = target_inverse
    rotation = casadi.mtimes(r_inv, transform[:3, :3])
    translation = casadi.mtimes(r_inv, transform[:3, 3]) + t_inv
    a = 0.5 * casadi.vertcat(
        rotation[2, 1] - rotation[1, 2],
        rotation[0, 2] - rotation[2, 0],
        rotation[1, 0] - rotation[0, 1],
    )
    cos = 0.5 * (rotation[0, 0] + rotation[1, 1] + rotation[2, 2] - 1)
    sin_sq = casadi.dot(a, a)
    # theta / sin(theta) = 1 + s^2/6 + 3 s^4/40 + ... in s = sin(theta) (for cos > 0).
    small = casadi.logic_and(sin_sq < 1e-6, cos > 0)
    sin = casadi.sqrt(casadi.if_else(small, 1.0, sin_sq))
    factor = casadi.if_else(
        small, 1 + sin_sq / 6 + 3 * sin_sq * sin_sq / 40, casadi.atan2(sin, cos) / sin
    )
    omega = factor * a
    # V^-1 t = t - omega x t / 2 + c omega x (omega x t), c = (1 - (h cot h)) / theta^2, h = theta/2
    theta_sq = casadi.dot(omega, omega)
    tiny = theta_sq < 1e-4
    theta = casadi.sqrt(casadi.if_else(tiny, 1.0, theta_sq))
    half = 0.5 * theta
    exact = (1 - half * casadi.cos(half) / casadi.sin(half)) / casadi.if_else(tiny, 1.0, theta_sq)
    c = casadi.if_else(tiny, 1 / 12 + theta_sq / 720 + theta_sq * theta_sq / 30240, exact)
    wt = casadi.cross(omega, translation)
    v = translation - 0.5 * wt + c * casadi.cross(omega, wt)
    return casadi.vertcat(v, omega)


def _check_costs(geosem: Any, hand: Any, seed: int, n: int = 16) -> str:
    """The two cost functions agree at random ``q`` and targets (either quaternion sign)."""
    rng = np.random.default_rng(seed)
    chain = gs.examples_data.spray_robot_chain()
    q = rng.uniform(chain.lower, chain.upper, (n, chain.dof))
    targets = _fk(rng.uniform(chain.lower, chain.upper, (n, chain.dof)))
    worst = 0.0
    for i in range(n):
        rotation = pin.Quaternion(targets[i, :3, :3])
        p = np.r_[rotation.w, rotation.x, rotation.y, rotation.z, targets[i, :3, 3]]
        p[:4] *= -1.0 if i % 2 else 1.0
        a, b = float(geosem(q[i], p)), float(hand(q[i], p))
        worst = max(worst, abs(a - b) / max(1.0, abs(b)))
    return "ok" if worst < 1e-9 else f"costs differ by {worst:.2g}"


def _nlp(q: Any, p: Any, cost: Any) -> Any:
    return casadi.nlpsol("ik", "ipopt", {"x": q, "p": p, "f": cost}, dict(IPOPT_OPTIONS))


def _graph_sizes(nlp: Any, q: Any, p: Any, cost: Any) -> dict[str, int]:
    sizes = {"cost_instructions": casadi.Function("f", [q, p], [cost]).n_instructions()}
    try:
        sizes["hessian_instructions"] = nlp.get_function("nlp_hess_l").n_instructions()
    except Exception:  # noqa: BLE001 - an optional diagnostic
        pass
    return sizes


# ------------------------------------------------------------------------------------------
# (b) + (c) the paper's spray pose
# ------------------------------------------------------------------------------------------


_SYNC_DISPATCH_PROBE = r"""
import json, sys, time
import jax
jax.config.update("jax_cpu_enable_async_dispatch", False)
jax.config.update("jax_enable_x64", True)
import numpy as np
import geosem_jax as gs, solvers
chain = gs.examples_data.spray_robot_chain()
target = gs.examples_data.pose_e_b(np.float64)
for _ in range(300):
    jax.block_until_ready(solvers.solve_ik(chain, target))
rounds, inner = int(sys.argv[1]), 200
per_round = []
for _ in range(rounds):
    start = time.perf_counter()
    for _ in range(inner):
        jax.block_until_ready(solvers.solve_ik(chain, target))
    per_round.append((time.perf_counter() - start) / inner)
solution = solvers.solve_ik(chain, target)
print(json.dumps({"per_round": per_round, "iterations": int(solution.iterations),
                  "position_error": float(solution.position_error),
                  "rotation_error": float(solution.rotation_error)}))
"""


def _sync_dispatch_row(config: Config) -> Row:
    """``solve_ik_sync_dispatch``: the spray pose solved in a fresh process whose JAX CPU
    client runs every computation inline (``jax_cpu_enable_async_dispatch=False``), 200
    back-to-back calls per round. A reference, not a bar: it is the same Python and kernel
    without the hand-offs between the caller and XLA's worker thread (two vCPU wake-ups per
    call on a VM), which JAX's default asynchronous client makes for any program its cost
    model does not call cheap."""
    rounds = 5 if config.quick else 15
    result = subprocess.run(
        [sys.executable, "-c", _SYNC_DISPATCH_PROBE, str(rounds)],
        capture_output=True,
        text=True,
        check=True,
    )
    probe = json.loads(result.stdout.strip().splitlines()[-1])
    per_round = probe.pop("per_round")
    q1, q3 = np.percentile(per_round, [25, 75])
    timing = Timing(0.0, float(np.median(per_round)), min(per_round), q1, q3, rounds, 200)
    return make_row(GROUP, "spray_pose", "solve_ik_sync_dispatch", 1, "float64", timing, **probe)


def _spray_pose_rows(config: Config) -> list[Row]:
    chain = gs.examples_data.spray_robot_chain()
    rows = []
    with jax.enable_x64(True):
        target = gs.examples_data.pose_e_b(np.float64)
        matrix = np.asarray(target.coordinates.as_matrix())[None]
        p = np.asarray(target.coordinates.parameters(), np.float64)
        middle = np.where(
            np.isfinite(chain.lower) & np.isfinite(chain.upper),
            0.5 * (np.nan_to_num(chain.lower) + np.nan_to_num(chain.upper)),
            0.0,
        )

        q_g, p_g, cost_g = ik_nlp_expressions(chain)
        nlp_geosem = _nlp(q_g, p_g, cost_g)
        q_h, p_h, cost_h, lower_h, upper_h = hand_written_model(
            str(gs.examples_data.spray_robot_urdf_path())
        )
        nlp_hand = _nlp(q_h, p_h, cost_h)
        bounds = {"lbx": chain.lower, "ubx": chain.upper}
        check = _check_costs(
            casadi.Function("g", [q_g, p_g], [cost_g]),
            casadi.Function("h", [q_h, p_h], [cost_h]),
            config.seed,
        )
        np.testing.assert_array_equal(lower_h, chain.lower)
        np.testing.assert_array_equal(upper_h, chain.upper)

        def ipopt(nlp: Any) -> Callable[[], Any]:
            return lambda: nlp(x0=middle, p=p, **bounds)

        cases = [
            Case("solve_ik", lambda: solvers.solve_ik(chain, target), (), jit=False),
            Case("solve_ik_casadi", lambda: solvers.solve_ik_casadi(chain, target), (), jit=False),
            Case("ipopt_geosem", ipopt(nlp_geosem), (), jit=False),
            Case("ipopt_hand", ipopt(nlp_hand), (), jit=False),
        ]
        config.log(f"  {GROUP}.spray_pose: {', '.join(c.impl for c in cases)}")
        timings = time_cases(cases, config, 1, keep_outputs=True)
    if not config.quick:
        # float32 with x64 off: under x64 a float32 target does not trace (JointLimits.apply).
        with jax.enable_x64(False):
            target32 = gs.examples_data.pose_e_b(np.float32)
            case32 = Case("solve_ik_f32", lambda: solvers.solve_ik(chain, target32), (), jit=False)
            config.log(f"  {GROUP}.spray_pose: {case32.impl}")
            timings.update(time_cases([case32], config, 1, keep_outputs=True))
        cases.append(case32)
    with jax.enable_x64(True):
        for case in cases:
            timing = timings[case.impl]
            out = timing.output
            timing = _first_call_compile(timing)
            extra: dict[str, Any] = {}
            if case.impl.startswith("ipopt"):
                nlp = nlp_geosem if case.impl == "ipopt_geosem" else nlp_hand
                ipopt(nlp)()  # the stats are those of the last call
                q = np.asarray(out["x"]).ravel()
                extra.update(iterations=int(nlp.stats()["iter_count"]))
                extra.update(
                    _graph_sizes(
                        nlp, *((q_g, p_g, cost_g) if nlp is nlp_geosem else (q_h, p_h, cost_h))
                    )
                )
                converged = None
            else:
                q = np.asarray(out.q, np.float64)
                extra.update(iterations=int(out.iterations), reported_converged=bool(out.converged))
                converged = bool(out.converged)
            position, rotation = _errors(q[None], matrix)
            extra.update(
                position_error=float(position[0]),
                rotation_error=float(rotation[0]),
                success=bool(position[0] < 1e-6 and rotation[0] < 1e-6),
                false_converged=int(
                    bool(converged) and not (position[0] < 1e-6 and rotation[0] < 1e-6)
                ),
            )
            if case.impl in ("ipopt_geosem", "ipopt_hand"):
                extra["check"] = check
            dtype = "float32" if case.impl == "solve_ik_f32" else "float64"
            rows.append(make_row(GROUP, "spray_pose", case.impl, 1, dtype, timing, **extra))
    config.log(f"  {GROUP}.spray_pose: solve_ik_sync_dispatch (a fresh process)")
    rows.append(_sync_dispatch_row(config))
    return rows


# ------------------------------------------------------------------------------------------
# (d) defaults on task targets: 6- and 7-joint arms, pose / position / axis targets
# ------------------------------------------------------------------------------------------

PANDA_URDF = str(importlib.resources.files("geosem_jax") / "data" / "panda_dh7.urdf")
ROBOTS = {
    "spray6": (str(gs.examples_data.spray_robot_urdf_path()), "ee_link"),
    "panda7": (PANDA_URDF, "panda_hand"),
}
"""``name: (URDF path, tip link)`` of the arms the task rows run on."""
TASKS = (("spray6", "pose"), ("panda7", "pose"), ("spray6", "position"), ("spray6", "axis"))
"""``(robot, kind)`` rows of ``task_targets``."""
TASK_BARS = {"pose": 0.995, "position": 0.999, "axis": 0.995, "pose x4": 0.99}
TASK_TIME_BARS = {
    "spray6": 0.1,
    "panda7": 0.25,
    "humanoid": 1.0,
    "g1_with_hands": 1.0,
    "g1_floating": 1.5,
}
AXIS = (0.0, 0.0, 1.0)


@functools.cache
def _robot(name: str) -> tuple[gs.KinematicChain, Any, Any, int]:
    """``(chain, pinocchio model, data, tip frame id)``."""
    path, tip = ROBOTS[name]
    chain = (
        gs.examples_data.spray_robot_chain()
        if name == "spray6"
        else gs.KinematicChain.from_urdf(path, tip=tip)
    )
    model = pin.buildModelFromUrdf(path)
    return chain, model, model.createData(), model.getFrameId(tip)


def _robot_fk(name: str, q: np.ndarray) -> np.ndarray:
    _, model, data, frame = _robot(name)
    out = np.empty((len(q), 4, 4))
    for i, qi in enumerate(np.asarray(q, np.float64)):
        pin.framesForwardKinematics(model, data, qi)
        out[i] = data.oMf[frame].homogeneous
    return out


def _task_success(name: str, kind: str, q: Any, targets: np.ndarray) -> np.ndarray:
    """Pinocchio's verdict: what ``kind`` constrains within SUCCESS_POSITION / _ROTATION."""
    achieved = _robot_fk(name, np.asarray(q))
    position = np.linalg.norm(achieved[:, :3, 3] - targets[:, :3, 3], axis=-1)
    ok = position < SUCCESS_POSITION
    if kind == "pose":
        relative = np.swapaxes(targets[:, :3, :3], -1, -2) @ achieved[:, :3, :3]
        ok &= np.array([np.linalg.norm(pin.log3(r)) for r in relative]) < SUCCESS_ROTATION
    elif kind == "axis":
        a, b = achieved[:, :3, :3] @ np.array(AXIS), targets[:, :3, :3] @ np.array(AXIS)
        angle = np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1))
        ok &= angle < SUCCESS_ROTATION
    return ok


def _task_target(name: str, kind: str, matrices: np.ndarray, dtype: Any) -> Any:
    chain = _robot(name)[0]
    s = chain.pose_semantics()
    pose = gs.Pose(s, gs.SE3.from_matrix(jnp.asarray(matrices, dtype)))
    if kind == "pose":
        return pose
    if kind == "axis":
        return solvers.AxisTarget(pose, AXIS)
    semantics = gs.PositionCoordinatesSemantics(
        s.point, s.body, s.ref_point, s.ref_body, s.coordinate_frame
    )
    return gs.Position(semantics, jnp.asarray(matrices[:, :3, 3], dtype))


def _task_quality(name: str, kind: str, q: Any, converged: Any, targets: np.ndarray) -> dict:
    chain = _robot(name)[0]
    q = np.asarray(q, np.float64)
    success = _task_success(name, kind, q, targets)
    converged = np.asarray(converged, bool)
    within = np.all((q >= chain.lower) & (q <= chain.upper), axis=-1)
    return {
        "robot": name,
        "target_kind": kind,
        "targets_checked": len(targets),
        "success_rate": float(np.mean(success)),
        "converged_rate": float(np.mean(converged)),
        "false_converged": int(np.sum(converged & ~success)),
        "within_limits_rate": float(np.mean(within)),
    }


def pinocchio_dls_position(name: str, target: np.ndarray) -> tuple[np.ndarray, int, bool]:
    """The DLS loop of :func:`pinocchio_dls` on the tip frame's position only (3 rows of its
    ``LOCAL_WORLD_ALIGNED`` frame Jacobian), angles wrapped and clipped into the limits."""
    _, model, data, frame = _robot(name)
    q = pin.neutral(model)
    eye = np.eye(3)
    for i in range(PIN_IT_MAX):
        pin.framesForwardKinematics(model, data, q)
        err = data.oMf[frame].translation - target[:3, 3]
        if np.linalg.norm(err) < PIN_EPS:
            return q, i, True
        J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        v = -J.T @ np.linalg.solve(J @ J.T + PIN_DAMP * eye, err)
        q = _wrap_clip(
            pin.integrate(model, q, v * PIN_DT), model.lowerPositionLimit, model.upperPositionLimit
        )
    return q, PIN_IT_MAX, False


def pinocchio_dls_pose(name: str, target: np.ndarray) -> tuple[np.ndarray, int, bool]:
    """:func:`pinocchio_dls` (with limits) on any of ``ROBOTS``: the tip frame's parent joint
    placed so that the tip frame is on the target."""
    _, model, data, frame = _robot(name)
    return _dls_pose_loop(model, data, frame, model.frames[frame].parentJoint, target, True)


def _task_rows(config: Config) -> list[Row]:
    rows: list[Row] = []
    for name, kind in TASKS:
        if config.wants(GROUP, f"task_{name}_{kind}"):
            rows += _task_rows_for(config, name, kind)
    return rows


def _task_rows_for(config: Config, name: str, kind: str) -> list[Row]:
    """The rows of one ``(robot, kind)``: solve_ik defaults, IPOPT and pinocchio loops."""
    rows: list[Row] = []
    chain = _robot(name)[0]
    rng = np.random.default_rng(config.seed)
    q_true = rng.uniform(chain.lower, chain.upper, (N_TARGETS, chain.dof))
    targets = _robot_fk(name, q_true)
    op = f"task_{name}_{kind}"
    with jax.enable_x64(False):
        target = jax.block_until_ready(_task_target(name, kind, targets, jnp.float32))
        case = Case("solve_ik", functools.partial(solvers.solve_ik, chain, target), (), jit=False)
        config.log(f"  {GROUP}.{op}: solve_ik defaults, N={N_TARGETS}")
        timing = time_cases([case], config, N_TARGETS, keep_outputs=True)["solve_ik"]
    solution = timing.output
    timing = _first_call_compile(timing)
    its = np.asarray(solution.iterations)
    with jax.enable_x64(False):  # the FK of the same chain and batch, compiled ahead of time
        q_batch = jnp.asarray(q_true, jnp.float32)
        start = time.perf_counter()
        jax.jit(lambda q: chain.pose(q).coordinates.parameters()).lower(q_batch).compile()
        fk_compile = time.perf_counter() - start
    rows.append(
        make_row(
            GROUP,
            op,
            "solve_ik",
            N_TARGETS,
            "float32",
            timing,
            fk_compile_s=fk_compile,
            solver="solve_ik defaults",
            iterations_mean=float(np.mean(its)),
            iterations_max=int(np.max(its)),
            **_task_quality(name, kind, solution.q, solution.converged, targets),
        )
    )
    n = QUICK_SUBSAMPLE if config.quick else len(targets)
    loops: list[tuple[str, Callable[[np.ndarray], tuple[np.ndarray, int, bool]]]] = []
    with jax.enable_x64(True):
        poses = [_task_target(name, kind, targets[i : i + 1], jnp.float64) for i in range(n)]

        def ipopt(i: int) -> tuple[np.ndarray, int, bool]:
            out = solvers.solve_ik_casadi(
                chain,
                poses[i],
                position_tolerance=SUCCESS_POSITION,
                rotation_tolerance=SUCCESS_ROTATION,
            )
            return np.asarray(out.q)[0], int(out.iterations[0]), bool(out.converged[0])

        loops.append(("solve_ik_casadi", ipopt))
        if kind == "pose":
            loops.append(("pin_dls_limits", lambda i: pinocchio_dls_pose(name, targets[i])))
        elif kind == "position":
            loops.append(("pin_dls_limits", lambda i: pinocchio_dls_position(name, targets[i])))
        for impl, solve in loops:
            config.log(f"  {GROUP}.{op}: {impl}, {n} targets in a loop")
            start = time.perf_counter()
            solve(0)  # NLP build / warm-up
            first = time.perf_counter() - start
            per_call, q, converged, iterations = [], [], [], []
            start = time.perf_counter()
            for i in range(n):
                t0 = time.perf_counter()
                qi, its_i, ok = solve(i)
                per_call.append(time.perf_counter() - t0)
                q.append(qi)
                converged.append(ok)
                iterations.append(its_i)
            total = time.perf_counter() - start
            timing = _manual_timing(
                total * len(targets) / n, max(0.0, first - per_call[0]), per_call
            )
            extra: dict[str, Any] = {
                "solver": impl,
                "per_target_median_s": float(np.median(per_call)),
            }
            if n < len(targets):
                extra["extrapolated_from"] = n
            extra.update(_task_quality(name, kind, np.stack(q), converged, targets[:n]))
            rows.append(
                make_row(
                    GROUP,
                    op,
                    impl,
                    len(targets),
                    "float64",
                    timing,
                    iterations_mean=float(np.mean(iterations)),
                    iterations_max=int(np.max(iterations)),
                    **extra,
                )
            )
    return rows


# ------------------------------------------------------------------------------------------
# (e) four pose targets on the humanoid tree; compile of solve_ik on a 50-joint tree
# ------------------------------------------------------------------------------------------

TREE_LINKS = ("left_gripper_tcp", "right_gripper_tcp", "left_leg_sole", "right_leg_sole")
"""Both hands (the gripper tool points, on a knuckle that mimics the finger) and both soles."""
TREE_BAR_SUCCESS = 0.99
TREE_BAR_S = 1.0
COMPILE_TREE_JOINTS = 50
COMPILE_TREE_BAR_S = 6.0
COMPILE_TREE_N = 16


def _test_robots() -> Any:
    """The fixture robots of the test suite (``tests/robots.py``)."""
    import importlib
    import sys
    from pathlib import Path

    tests = str(Path(__file__).resolve().parents[1] / "tests")
    if tests not in sys.path:
        sys.path.insert(0, tests)
    return importlib.import_module("robots")


@functools.cache
def _humanoid() -> tuple[Any, Any, Any, tuple[int, ...]]:
    """``(tree, pinocchio model (mimic joints as mimic), data, target frame ids)``."""
    xml = _test_robots().ROBOTS["humanoid"]
    model = pin.buildModelFromXML(xml, mimic=True)
    frames = tuple(model.getFrameId(link, pin.BODY) for link in TREE_LINKS)
    return gs.KinematicTree.from_urdf(xml), model, model.createData(), frames


def _tree_to_pin(q: np.ndarray) -> np.ndarray:
    """Tree joint vectors ``(n, dof)`` as pinocchio configurations (a continuous joint as
    ``(cos, sin)``; mimic joints have no entries)."""
    tree, model, _, _ = _humanoid()
    out = np.zeros((len(q), model.nq))
    for joint in range(1, model.njoints):
        if model.nqs[joint] == 0:
            continue
        value = q[:, tree.joint_names.index(model.names[joint])]
        index = model.idx_qs[joint]
        if model.nqs[joint] == 1:
            out[:, index] = value
        else:
            out[:, index], out[:, index + 1] = np.cos(value), np.sin(value)
    return out


def _tree_fk(q_pin: np.ndarray) -> np.ndarray:
    """``T_pelvis_link`` of the target links by pinocchio, ``(n, 4, 4, 4)``."""
    _, model, data, frames = _humanoid()
    out = np.empty((len(q_pin), len(frames), 4, 4))
    for i, sample in enumerate(q_pin):
        pin.framesForwardKinematics(model, data, sample)
        for k, frame in enumerate(frames):
            out[i, k] = data.oMf[frame].homogeneous
    return out


def _tree_success(q_pin: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Every target link within SUCCESS_POSITION / SUCCESS_ROTATION (pinocchio's FK)."""
    achieved = _tree_fk(q_pin)
    position = np.linalg.norm(achieved[..., :3, 3] - targets[..., :3, 3], axis=-1)
    relative = np.swapaxes(targets[..., :3, :3], -1, -2) @ achieved[..., :3, :3]
    rotation = np.array([[np.linalg.norm(pin.log3(r)) for r in row] for row in relative])
    return np.all((position < SUCCESS_POSITION) & (rotation < SUCCESS_ROTATION), axis=-1)


def pinocchio_dls_tree(targets: np.ndarray) -> tuple[np.ndarray, int, bool]:
    """The DLS loop of :func:`pinocchio_dls` on the four frames at once: the stacked errors
    ``log6(T_t^-1 T)`` and ``Jlog6 @ computeFrameJacobian(LOCAL)`` rows (24 x 32), one
    damped step ``v = -J^T (J J^T + damp I)^-1 err`` for all joints, then the angles
    wrapped and every single-entry joint clipped into its limits."""
    _, model, data, frames = _humanoid()
    desired = [pin.SE3(t) for t in targets]
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    scalar = np.zeros(model.nq, bool)
    for joint in range(1, model.njoints):
        if model.nqs[joint] == 1:
            scalar[model.idx_qs[joint]] = True
    q = pin.neutral(model)
    eye = np.eye(6 * len(frames))
    for i in range(PIN_IT_MAX):
        pin.framesForwardKinematics(model, data, q)
        errors, rows = [], []
        for frame, want in zip(frames, desired, strict=True):
            relative = want.actInv(data.oMf[frame])
            errors.append(pin.log6(relative).vector)
            jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL)
            rows.append(pin.Jlog6(relative) @ jacobian)
        err, jac = np.concatenate(errors), np.concatenate(rows)
        if np.linalg.norm(err) < PIN_EPS:
            return q, i, True
        v = -jac.T @ np.linalg.solve(jac @ jac.T + PIN_DAMP * eye, err)
        q = pin.integrate(model, q, v * PIN_DT)
        q[scalar] = _wrap_clip(q[scalar], lower[scalar], upper[scalar])
    return q, PIN_IT_MAX, False


def _tree_targets(q_pin: np.ndarray, dtype: Any) -> list[gs.Pose]:
    tree = _humanoid()[0]
    matrices = _tree_fk(q_pin)
    return [
        gs.Pose(tree.pose_semantics(link), gs.SE3.from_matrix(jnp.asarray(matrices[:, k], dtype)))
        for k, link in enumerate(TREE_LINKS)
    ]


def _tree_rows(config: Config) -> list[Row]:
    """``task_humanoid_4pose``: solve_ik defaults on 1000 four-target problems (float32),
    and the pinocchio DLS loop over the four frames with limits (float64, a loop)."""
    tree, model, _, _ = _humanoid()
    rng = np.random.default_rng(config.seed)
    lower = np.where(np.isfinite(tree.lower), tree.lower, -np.pi)
    upper = np.where(np.isfinite(tree.upper), tree.upper, np.pi)
    q_pin_true = _tree_to_pin(rng.uniform(lower, upper, (N_TARGETS, tree.dof)))
    targets = _tree_fk(q_pin_true)
    op = "task_humanoid_4pose"
    extra = {"robot": "humanoid", "dof": tree.dof, "links": list(TREE_LINKS)}
    rows: list[Row] = []
    with jax.enable_x64(False):
        poses = jax.block_until_ready(_tree_targets(q_pin_true, jnp.float32))
        case = Case("solve_ik", functools.partial(solvers.solve_ik, tree, poses), (), jit=False)
        config.log(f"  {GROUP}.{op}: solve_ik defaults, N={N_TARGETS}")
        timing = time_cases([case], config, N_TARGETS, keep_outputs=True)["solve_ik"]
    solution = timing.output
    timing = _first_call_compile(timing)
    success = _tree_success(_tree_to_pin(np.asarray(solution.q, np.float64)), targets)
    converged = np.asarray(solution.converged, bool)
    its = np.asarray(solution.iterations)
    rows.append(
        make_row(
            GROUP,
            op,
            "solve_ik",
            N_TARGETS,
            "float32",
            timing,
            solver="solve_ik defaults",
            target_kind="pose x4",
            success_rate=float(np.mean(success)),
            converged_rate=float(np.mean(converged)),
            false_converged=int(np.sum(converged & ~success)),
            iterations_mean=float(np.mean(its)),
            iterations_max=int(np.max(its)),
            **extra,
        )
    )
    n = QUICK_SUBSAMPLE if config.quick else N_TARGETS
    config.log(f"  {GROUP}.{op}: pin_dls_limits, {n} problems in a loop")
    pinocchio_dls_tree(targets[0])  # warm-up
    per_call, q, ok = [], [], []
    start = time.perf_counter()
    for i in range(n):
        t0 = time.perf_counter()
        qi, _, oki = pinocchio_dls_tree(targets[i])
        per_call.append(time.perf_counter() - t0)
        q.append(qi)
        ok.append(oki)
    total = time.perf_counter() - start
    success = _tree_success(np.stack(q), targets[:n])
    loop_extra: dict[str, Any] = {
        "solver": "pin_dls_limits",
        "target_kind": "pose x4",
        "per_target_median_s": float(np.median(per_call)),
        "success_rate": float(np.mean(success)),
        "converged_rate": float(np.mean(ok)),
        "false_converged": int(np.sum(np.asarray(ok) & ~success)),
        **extra,
    }
    if n < N_TARGETS:
        loop_extra["extrapolated_from"] = n
    timing = _manual_timing(total * N_TARGETS / n, 0.0, per_call)
    rows.append(make_row(GROUP, op, "pin_dls_limits", N_TARGETS, "float64", timing, **loop_extra))
    return rows


G1_LINKS = (
    "left_ankle_roll_link",
    "right_ankle_roll_link",
    "left_hand_palm_link",
    "right_hand_palm_link",
)
"""The four targets of ``task_g1_4pose``: both feet and both palms."""
G1_SUCCESS_BAR = 0.995
G1_COMPILE_BAR_S = 8.0


def _g1_urdf() -> str | None:
    """The 43-dof Unitree G1 with hands of example-robot-data (installed with pinocchio's
    ``cmeel`` wheels, under ``<prefix>/share/example-robot-data``; ``None``: not found)."""
    import sys
    from pathlib import Path

    relative = "example-robot-data/robots/g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf"
    roots = [Path(p) / "cmeel.prefix" / "share" for p in sys.path if p] + [
        Path(sys.prefix) / "share"
    ]
    for root in roots:
        if (root / relative).exists():
            return str(root / relative)
    return None


@functools.cache
def _g1() -> tuple[Any, Any, Any, tuple[int, ...], np.ndarray]:
    """``(tree, pinocchio model, data, target frame ids, tree joint -> pinocchio q index)``.
    The URDF's floating root joint is pinocchio's free flyer (held at the identity); the tree
    starts at ``pelvis``."""
    path = _g1_urdf()
    assert path is not None
    tree = gs.KinematicTree.from_urdf(path)
    model = pin.buildModelFromUrdf(path)
    index = np.array([model.idx_qs[model.getJointId(name)] for name in tree.joint_names])
    frames = tuple(model.getFrameId(link, pin.BODY) for link in (tree.base, *G1_LINKS))
    return tree, model, model.createData(), frames, index


def _g1_fk(q: np.ndarray) -> np.ndarray:
    """``T_pelvis_link`` of the four target links by pinocchio for tree joint vectors."""
    _, model, data, frames, index = _g1()
    out = np.empty((len(q), len(G1_LINKS), 4, 4))
    configuration = pin.neutral(model)
    for i, sample in enumerate(q):
        configuration[index] = sample
        pin.framesForwardKinematics(model, data, configuration)
        base = data.oMf[frames[0]]
        for k, frame in enumerate(frames[1:]):
            out[i, k] = base.actInv(data.oMf[frame]).homogeneous
    return out


def _g1_rows(config: Config) -> list[Row]:
    """``task_g1_4pose``: solve_ik defaults on 1000 four-target problems of the G1 with
    hands (float32); success by pinocchio's FK."""
    if _g1_urdf() is None:
        config.log("  ik.task_g1_4pose: example_robot_data not installed, skipped")
        return []
    tree = _g1()[0]
    rng = np.random.default_rng(config.seed)
    q_true = rng.uniform(tree.lower, tree.upper, (N_TARGETS, tree.dof))
    targets = _g1_fk(q_true)
    op = "task_g1_4pose"
    with jax.enable_x64(False):
        poses = [
            gs.Pose(
                tree.pose_semantics(link),
                gs.SE3.from_matrix(jnp.asarray(targets[:, k], jnp.float32)),
            )
            for k, link in enumerate(G1_LINKS)
        ]
        poses = jax.block_until_ready(poses)
        case = Case("solve_ik", functools.partial(solvers.solve_ik, tree, poses), (), jit=False)
        config.log(f"  {GROUP}.{op}: solve_ik defaults, N={N_TARGETS}")
        timing = time_cases([case], config, N_TARGETS, keep_outputs=True)["solve_ik"]
    solution = timing.output
    timing = _first_call_compile(timing)
    achieved = _g1_fk(np.asarray(solution.q, np.float64))
    position = np.linalg.norm(achieved[..., :3, 3] - targets[..., :3, 3], axis=-1)
    relative = np.swapaxes(targets[..., :3, :3], -1, -2) @ achieved[..., :3, :3]
    rotation = np.array([[np.linalg.norm(pin.log3(r)) for r in row] for row in relative])
    success = np.all((position < SUCCESS_POSITION) & (rotation < SUCCESS_ROTATION), axis=-1)
    converged = np.asarray(solution.converged, bool)
    its = np.asarray(solution.iterations)
    return [
        make_row(
            GROUP,
            op,
            "solve_ik",
            N_TARGETS,
            "float32",
            timing,
            solver="solve_ik defaults",
            target_kind="pose x4",
            success_rate=float(np.mean(success)),
            converged_rate=float(np.mean(converged)),
            false_converged=int(np.sum(converged & ~success)),
            iterations_mean=float(np.mean(its)),
            iterations_max=int(np.max(its)),
            robot="g1_with_hands",
            dof=tree.dof,
            links=list(G1_LINKS),
        )
    ]


G1_FLOATING_SUCCESS_BAR = 0.99
G1_FLOATING_TIME_BAR_S = 1.5
G1_FLOATING_COMPILE_BAR_S = 8.0


@functools.cache
def _g1_floating() -> tuple[Any, Any, Any, tuple[int, ...]]:
    """``(tree, pinocchio model, data, target frame ids)`` of the G1 with a floating base:
    ``from_urdf(..., floating_base=True)`` and pinocchio's ``JointModelFreeFlyer`` root (the
    same joint order: the free flyer, then the URDF's joints)."""
    path = _g1_urdf()
    assert path is not None
    tree = gs.KinematicTree.from_urdf(path, floating_base=True)
    model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer())
    assert model.nq == tree.nq and tree.joint_types[0] == "floating"
    frames = tuple(model.getFrameId(link, pin.BODY) for link in G1_LINKS)
    return tree, model, model.createData(), frames


def _g1_floating_fk(q: np.ndarray) -> np.ndarray:
    """``T_world_link`` of the four target links by pinocchio for our configurations (base
    ``x y z qw qx qy qz``; pinocchio's free flyer is ``x y z qx qy qz qw``)."""
    _, model, data, frames = _g1_floating()
    out = np.empty((len(q), len(G1_LINKS), 4, 4))
    for i, sample in enumerate(q):
        q_pin = np.concatenate([sample[:3], sample[4:7], sample[3:4], sample[7:]])
        pin.framesForwardKinematics(model, data, q_pin)
        for k, frame in enumerate(frames):
            out[i, k] = data.oMf[frame].homogeneous
    return out


def _g1_floating_configurations(tree: Any, n: int, seed: int) -> np.ndarray:
    """Random valid configurations (float64): the base at a uniform position in ``[-1, 1]³``
    with a Haar-uniform orientation, the joints uniform within their limits."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(np.maximum(tree.lower, -1.0), np.minimum(tree.upper, 1.0), (n, tree.nq))
    q[:, 7:] = rng.uniform(tree.lower[7:], tree.upper[7:], (n, tree.nq - 7))
    quaternion = rng.standard_normal((n, 4))
    q[:, 3:7] = quaternion / np.linalg.norm(quaternion, axis=-1, keepdims=True)
    return q


def _g1_floating_rows(config: Config) -> list[Row]:
    """``task_g1_floating_4pose``: solve_ik defaults from ``neutral()`` on 1000 four-target
    problems of the floating-base G1 (float32); success by pinocchio's FK."""
    if _g1_urdf() is None:
        config.log("  ik.task_g1_floating_4pose: example_robot_data not installed, skipped")
        return []
    tree = _g1_floating()[0]
    q_true = _g1_floating_configurations(tree, N_TARGETS, config.seed)
    targets = _g1_floating_fk(q_true)
    op = "task_g1_floating_4pose"
    with jax.enable_x64(False):
        poses = [
            gs.Pose(
                tree.pose_semantics(link),
                gs.SE3.from_matrix(jnp.asarray(targets[:, k], jnp.float32)),
            )
            for k, link in enumerate(G1_LINKS)
        ]
        poses = jax.block_until_ready(poses)
        q0 = tree.neutral().astype(np.float32)
        solve = functools.partial(solvers.solve_ik, tree, poses, q0)
        case = Case("solve_ik", solve, (), jit=False)
        config.log(f"  {GROUP}.{op}: solve_ik defaults from neutral(), N={N_TARGETS}")
        timing = time_cases([case], config, N_TARGETS, keep_outputs=True)["solve_ik"]
    solution = timing.output
    timing = _first_call_compile(timing)
    q = np.asarray(solution.q, np.float64)
    achieved = _g1_floating_fk(q)
    position = np.linalg.norm(achieved[..., :3, 3] - targets[..., :3, 3], axis=-1)
    relative = np.swapaxes(targets[..., :3, :3], -1, -2) @ achieved[..., :3, :3]
    rotation = np.array([[np.linalg.norm(pin.log3(r)) for r in row] for row in relative])
    success = np.all((position < SUCCESS_POSITION) & (rotation < SUCCESS_ROTATION), axis=-1)
    converged = np.asarray(solution.converged, bool)
    its = np.asarray(solution.iterations)
    unit = np.abs(np.linalg.norm(q[:, 3:7], axis=-1) - 1.0) <= 1e-6
    within = np.all((q[:, 7:] >= tree.lower[7:]) & (q[:, 7:] <= tree.upper[7:]), axis=-1)
    return [
        make_row(
            GROUP,
            op,
            "solve_ik",
            N_TARGETS,
            "float32",
            timing,
            solver="solve_ik defaults, q0 = neutral()",
            target_kind="pose x4",
            success_rate=float(np.mean(success)),
            converged_rate=float(np.mean(converged)),
            false_converged=int(np.sum(converged & ~success)),
            valid_rate=float(np.mean(unit & within)),
            iterations_mean=float(np.mean(its)),
            iterations_max=int(np.max(its)),
            robot="g1_floating",
            dof=tree.dof,
            nq=tree.nq,
            links=list(G1_LINKS),
        )
    ]


def _tree_compile_rows(config: Config) -> list[Row]:
    """``compile_tree50``: the first ``solve_ik`` call on a generated 50-joint tree (four pose
    targets on its deepest leaves, float32) minus a steady call, beside the compile of the
    same tree's full FK (``jax.jit(tree.forward_kinematics)``, ahead of time)."""
    robots = _test_robots()
    tree = gs.KinematicTree.from_urdf(
        robots.random_tree(np.random.default_rng(COMPILE_TREE_JOINTS), COMPILE_TREE_JOINTS)
    )
    depth = {tree.links[0]: 0}
    for link in tree.links[1:]:
        depth[link] = depth[tree.parent_link(link)] + 1
    leaves = [
        link for link in tree.links if not any(tree.parent_link(o) == link for o in tree.links)
    ]
    links = sorted(leaves, key=lambda link: -depth[link])[:4]
    rng = np.random.default_rng(config.seed)
    lower = np.where(np.isfinite(tree.lower), tree.lower, -np.pi)
    upper = np.where(np.isfinite(tree.upper), tree.upper, np.pi)
    with jax.enable_x64(False):
        q = jnp.asarray(rng.uniform(lower, upper, (COMPILE_TREE_N, tree.dof)), jnp.float32)
        poses = [tree.pose(q, link) for link in links]
        poses = jax.block_until_ready(poses)
        cases = [
            Case("solve_ik", functools.partial(solvers.solve_ik, tree, poses), (), jit=False),
            Case("tree_fk", tree.forward_kinematics, (q,)),
        ]
        config.log(f"  {GROUP}.compile_tree50: solve_ik, tree_fk (dof {tree.dof})")
        timings = time_cases(cases, config, COMPILE_TREE_N)
    rows = []
    for case in cases:
        timing = timings[case.impl]
        if not case.jit:
            timing = _first_call_compile(timing)
        rows.append(
            make_row(
                GROUP,
                "compile_tree50",
                case.impl,
                COMPILE_TREE_N,
                "float32",
                timing,
                joints=COMPILE_TREE_JOINTS,
                dof=tree.dof,
                links=list(links),
                compile_bar_s=COMPILE_TREE_BAR_S if case.impl == "solve_ik" else None,
            )
        )
    return rows


# ------------------------------------------------------------------------------------------
# The group
# ------------------------------------------------------------------------------------------


def ik(config: Config) -> list[Row]:
    """IK of the spray robot: solve_ik (batched), solve_ik_casadi, pinocchio DLS, hand IPOPT."""
    rows: list[Row] = []
    load = os.getloadavg()[0]
    if config.wants(GROUP, "random_targets"):
        _, targets = _targets(config.seed)
        rows += _solve_ik_rows(config, targets)
        rows.append(_solve_ik_casadi_row(config, targets))
        rows.append(_solve_ik_casadi_row(config, targets, num_seeds=8))
        rows += _pinocchio_rows(config, targets)
    if config.wants(GROUP, "spray_pose"):
        rows += _spray_pose_rows(config)
    rows += _task_rows(config)
    if config.wants(GROUP, "task_humanoid_4pose"):
        rows += _tree_rows(config)
    if config.wants(GROUP, "task_g1_4pose"):
        rows += _g1_rows(config)
    if config.wants(GROUP, "task_g1_floating_4pose"):
        rows += _g1_floating_rows(config)
    if config.wants(GROUP, "compile_tree50"):
        rows += _tree_compile_rows(config)
    for row in rows:
        row["loadavg_1min_start"] = round(load, 2)
        row["loadavg_1min_end"] = round(os.getloadavg()[0], 2)
    return rows


GROUPS = {GROUP: ik}


# ------------------------------------------------------------------------------------------
# Summary
# ------------------------------------------------------------------------------------------


def _fmt_s(seconds: float | None) -> str:
    if seconds is None:
        return "-"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.0f} us"
    if seconds < 1.0:
        return f"{seconds * 1e3:.1f} ms"
    return f"{seconds:.2f} s"


def _verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def summarize(rows: list[Row], config: Config) -> str:
    """The IK tables (success, time, compile, iterations) and the performance bars."""
    mine = [r for r in rows if r["group"] == GROUP]
    if not mine:
        return ""
    lines = []
    targets = [r for r in mine if r["op"] == "random_targets"]
    if targets:
        lines.append(
            f"random_targets: {N_TARGETS} reachable targets, success = FK within "
            f"{SUCCESS_POSITION:g} m and {SUCCESS_ROTATION:g} rad (pinocchio)"
        )
        lines.append(
            f"{'impl':<18} {'dtype':<8} {'success':>8} {'conv.':>7} {'false':>5} {'limits':>7} "
            f"{'total':>9} {'compile':>8} {'it mean':>7} {'it max':>6}  note"
        )
        for r in targets:
            note = []
            if "extrapolated_from" in r:
                note.append(f"timed on {r['extrapolated_from']} targets, extrapolated")
            if "best_of" in r:
                note.append(f"= {r['best_of']} (fastest with >= {100 * BAR_SUCCESS:g} %)")
            if (r.get("busy_other") or 0) > 0.1:
                note.append(f"contended {100 * r['busy_other']:.0f}%")
            lines.append(
                f"{r['impl']:<18} {r['dtype']:<8} {100 * r['success_rate']:7.1f}% "
                f"{100 * r['converged_rate']:6.1f}% {r['false_converged']:>5} "
                f"{100 * r['within_limits_rate']:6.1f}% {_fmt_s(r['seconds_median']):>9} "
                f"{_fmt_s(r.get('compile_s')):>8} {r['iterations_mean']:7.1f} "
                f"{r['iterations_max']:>6}  {'; '.join(note)}"
            )
        best = next((r for r in targets if r["impl"] == "solve_ik"), None)
        if best is None:
            lines.append(f"bar batched solve_ik: FAIL (no configuration reached {BAR_SUCCESS:.1%})")
        else:
            ok = best["seconds_median"] <= BAR_BATCH_S and best["compile_s"] <= BAR_COMPILE_S
            lines.append(
                f"bar batched solve_ik ({best['best_of']}): {_verdict(ok)} "
                f"(>= {BAR_SUCCESS:.1%}: {best['success_rate']:.1%}; <= {BAR_BATCH_S:g} s: "
                f"{best['seconds_median']:.3f} s; compile <= {BAR_COMPILE_S:g} s: "
                f"{best['compile_s']:.2f} s)"
            )
    pose = {r["impl"]: r for r in mine if r["op"] == "spray_pose"}
    if pose:
        lines.append("")
        lines.append("spray_pose: the paper's pose, one solve per call, float64 (median)")
        lines.append(
            f"{'impl':<16} {'median':>9} {'compile':>9} {'iters':>5} {'pos err':>9} "
            f"{'rot err':>9} {'cost/hess instr':>16}"
        )
        for impl, r in pose.items():
            graph = (
                f"{r['cost_instructions']}/{r.get('hessian_instructions', '-')}"
                if "cost_instructions" in r
                else ""
            )
            lines.append(
                f"{impl:<16} {_fmt_s(r['seconds_median']):>9} {_fmt_s(r.get('compile_s')):>9} "
                f"{r['iterations']:>5} {r['position_error']:9.1e} {r['rotation_error']:9.1e} "
                f"{graph:>16}"
            )
        if "solve_ik" in pose:
            t = pose["solve_ik"]["seconds_median"]
            sync = pose.get("solve_ik_sync_dispatch", {}).get("seconds_median")
            reference = f"; {_fmt_s(sync)} with synchronous dispatch" if sync else ""
            lines.append(
                f"bar single solve_ik <= {1e3 * BAR_LATENCY_S:g} ms: "
                f"{_verdict(t <= BAR_LATENCY_S)} ({_fmt_s(t)}{reference})"
            )
        if "solve_ik_casadi" in pose and "ipopt_hand" in pose:
            hand = pose["ipopt_hand"]["seconds_median"]
            ratio = pose["solve_ik_casadi"]["seconds_median"] / hand
            bare = pose["ipopt_geosem"]["seconds_median"] / hand if "ipopt_geosem" in pose else None
            lines.append(
                f"bar solve_ik_casadi <= {BAR_CASADI_RATIO:g}x hand-written IPOPT: "
                f"{_verdict(ratio <= BAR_CASADI_RATIO)} (ratio {ratio:.2f}; bare geosem NLP / "
                f"hand {bare:.2f}; IPOPT iterations {pose['solve_ik_casadi']['iterations']} vs "
                f"{pose['ipopt_hand']['iterations']})"
            )
    tasks = [r for r in mine if r["op"].startswith("task_")]
    if tasks:
        lines.append("")
        lines.append(
            f"task targets: defaults (no options), {N_TARGETS} random reachable targets, success "
            f"by pinocchio within {SUCCESS_POSITION:g} m / {SUCCESS_ROTATION:g} rad"
        )
        lines.append(
            f"{'op':<22} {'impl':<16} {'success':>8} {'false':>5} {'total':>9} {'compile':>8}  bar"
        )
        for r in tasks:
            bar = ""
            if r["impl"] == "solve_ik":
                wanted = TASK_BARS[r["target_kind"]]
                timed = r["target_kind"] in ("pose", "pose x4")
                limit = TASK_TIME_BARS.get(r["robot"]) if timed else None
                ok = r["success_rate"] >= wanted and r["false_converged"] == 0
                if limit is not None:
                    ok &= r["seconds_median"] <= limit
                bar = f"{_verdict(ok)} (>= {wanted:.1%}" + (
                    f", <= {limit:g} s)" if limit is not None else ")"
                )
            note = f" timed on {r['extrapolated_from']}" if "extrapolated_from" in r else ""
            lines.append(
                f"{r['op']:<22} {r['impl']:<16} {100 * r['success_rate']:7.1f}% "
                f"{r['false_converged']:>5} {_fmt_s(r['seconds_median']):>9} "
                f"{_fmt_s(r.get('compile_s')):>8}  {bar}{note}"
            )
        spray = [r for r in tasks if r["impl"] == "solve_ik" and r["robot"] == "spray6"]
        if spray:
            slowest = max(spray, key=lambda r: r["compile_s"])
            ratio = slowest["compile_s"] / slowest["fk_compile_s"]
            lines.append(
                f"bar solve_ik compile <= 2 s (6-joint chain): "
                f"{_verdict(slowest['compile_s'] <= 2.0)} ({slowest['compile_s']:.2f} s, the "
                f"slowest kind; {ratio:.1f}x the chain's FK compile, "
                f"{slowest['fk_compile_s']:.2f} s)"
            )
    g1 = [r for r in mine if r["op"] == "task_g1_4pose" and r["impl"] == "solve_ik"]
    if g1:
        r = g1[0]
        ok = (
            r["success_rate"] >= G1_SUCCESS_BAR
            and r["seconds_median"] <= 1.0
            and r["compile_s"] <= G1_COMPILE_BAR_S
        )
        lines.append(
            f"bar G1 4-target solve_ik (issue 27.4): {_verdict(ok)} (>= {G1_SUCCESS_BAR:.1%}: "
            f"{r['success_rate']:.1%}; <= 1 s: {r['seconds_median']:.2f} s; compile <= "
            f"{G1_COMPILE_BAR_S:g} s: {r['compile_s']:.1f} s)"
        )
    floating = [r for r in mine if r["op"] == "task_g1_floating_4pose" and r["impl"] == "solve_ik"]
    if floating:
        r = floating[0]
        ok = (
            r["success_rate"] >= G1_FLOATING_SUCCESS_BAR
            and r["seconds_median"] <= G1_FLOATING_TIME_BAR_S
            and r["compile_s"] <= G1_FLOATING_COMPILE_BAR_S
            and r["valid_rate"] == 1.0
        )
        lines.append(
            f"bar floating-base G1 4-target solve_ik (issue 25): {_verdict(ok)} "
            f"(>= {G1_FLOATING_SUCCESS_BAR:.0%}: {r['success_rate']:.1%}; "
            f"<= {G1_FLOATING_TIME_BAR_S:g} s: {r['seconds_median']:.2f} s; compile <= "
            f"{G1_FLOATING_COMPILE_BAR_S:g} s: {r['compile_s']:.1f} s; valid q: "
            f"{r['valid_rate']:.1%})"
        )
    compile_tree = {r["impl"]: r for r in mine if r["op"] == "compile_tree50"}
    if "solve_ik" in compile_tree:
        ik_compile = compile_tree["solve_ik"]["compile_s"]
        fk = compile_tree.get("tree_fk", {}).get("compile_s")
        ratio = f"; {ik_compile / fk:.1f}x the tree's FK compile ({fk:.2f} s)" if fk else ""
        lines.append(
            f"bar solve_ik compile <= {COMPILE_TREE_BAR_S:g} s ({COMPILE_TREE_JOINTS}-joint tree, "
            f"dof {compile_tree['solve_ik']['dof']}, 4 pose targets): "
            f"{_verdict(ik_compile <= COMPILE_TREE_BAR_S)} ({ik_compile:.2f} s{ratio})"
        )
    false = sum(r.get("false_converged", 0) for r in mine if r["impl"].startswith("solve_ik"))
    lines.append(
        f"bar converged only when FK-checked: {_verdict(false == 0)} ({false} false flags)"
    )
    loads = [r.get("loadavg_1min_start") for r in mine] + [r.get("loadavg_1min_end") for r in mine]
    loads = [x for x in loads if x is not None]
    if loads:
        lines.append(f"1-min load average during the run: {min(loads):.2f} .. {max(loads):.2f}")
    return "\n".join(lines)
