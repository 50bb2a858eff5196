"""Full-tree forward kinematics of real robots: geosem_jax, a pinocchio loop and MuJoCo MJX.

Robots (example-robot-data, as installed with pinocchio): the Unitree G1 with hands
(43 dof / 53 links) and the TIAGo dual (101 dof / 130 links), side by side in one run; a
500-joint random tree (``tests/robots.random_tree``) for compile times. float32, N = 1e4
configurations (uniform within the limits, ``±pi`` for continuous joints), all links.

Ops and implementations:

``fk_g1``, ``fk_tiago``: the pose of every link.
    ``geosem``: ``jax.jit(tree.forward_kinematics)`` (the kernel the model picks);
    ``geosem_<kernel>``: the same with another full-tree kernel forced (``levels``,
    ``vectorized``), for the choice per size; ``pinocchio``: ``forwardKinematics +
    updateFramePlacements`` in a Python loop (float64; timed on ``PIN_SAMPLE``
    configurations, extrapolated per configuration); ``mjx``: ``jax.jit(jax.vmap(
    mjx.kinematics))`` over ``mjx.put_data`` with the configurations as ``qpos``, on the model
    MuJoCo compiles from the same URDF text (meshes dropped, ``fusestatic="false"`` so every
    link stays a body; float32); ``xla_outputs_only``: the floor, XLA writing the one
    ``(N, L, 8)`` output (a scaled copy of an input of that shape), computing nothing.
``pose_one``: one link's pose on the TIAGo dual: ``tree.pose(q, link)`` (``geosem``) and
    ``tree.chain(link).pose`` on that path's columns (``geosem_chain``).
``compile``: compile time of ``jit(tree.forward_kinematics)`` (``geosem_fk``) and of the leaf
    Jacobian (``geosem_jacobian``) of each tree (N = 1e3).

The summary checks the bars: G1 >= 15x pinocchio and >= 20x MJX, TIAGo >= 10x pinocchio and
>= 15x MJX, compile <= 3 s (robots) and <= 15 s (500-joint tree), one link's pose within 1.5x
its chain's.
"""

from __future__ import annotations

import dataclasses
import re
import sysconfig
import warnings
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from benchmarks._report import Row, make_row
from benchmarks._timing import Case, Config, time_cases

try:  # pinocchio is optional (the "bench" extra)
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None

try:  # MuJoCo MJX is optional
    import mujoco
    from mujoco import mjx
except ImportError:  # pragma: no cover
    mujoco = mjx = None

GROUP = "tree"
N = 10_000
QUICK_N = 1_000
COMPILE_N = 1_000
PIN_SAMPLE = 1_000
ROBOTS = {
    "g1": "g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf",
    "tiago": "tiago_description/robots/tiago_dual.urdf",
}
ONE_LINK = ("tiago", "arm_left_tool_link")
RANDOM_JOINTS = 500
BARS = {"g1": (15.0, 20.0), "tiago": (10.0, 15.0)}
COMPILE_BARS = {"g1": 3.0, "tiago": 3.0, f"random{RANDOM_JOINTS}": 15.0}
POSE_BAR = 1.5
OTHER_KERNELS = {"g1": ("levels", "vectorized"), "tiago": ("vectorized",)}


def _robot_path(name: str) -> Path | None:
    root = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"
    path = root / ROBOTS[name]
    return path if path.exists() else None


def _tree(name: str) -> tuple[str, Any]:
    import geosem_jax as gs

    if name.startswith("random"):
        from benchmarks.kinematics import _robots

        xml = _robots().random_tree(np.random.default_rng(RANDOM_JOINTS), RANDOM_JOINTS)
    else:
        path = _robot_path(name)
        if path is None:
            raise FileNotFoundError(f"example-robot-data's {ROBOTS[name]} is not installed")
        xml = path.read_text()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # UrdfWarning: mimics urdfdom ignores
        return xml, gs.KinematicTree.from_urdf(xml)


def _configurations(tree: Any, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lower = np.where(np.isfinite(tree.lower), tree.lower, -np.pi)
    upper = np.where(np.isfinite(tree.upper), tree.upper, np.pi)
    return rng.uniform(lower, upper, size=(n, tree.dof))


def _forced(tree: Any, kernel: str) -> Any:
    """``tree.forward_kinematics`` traced with the full-tree kernel ``kernel`` forced."""
    from geosem_jax.kinematics import _model

    def fk(q: jax.Array) -> Any:
        saved = _model.FULL_TREE_KERNEL
        _model.FULL_TREE_KERNEL = kernel
        try:
            return tree.forward_kinematics(q)
        finally:
            _model.FULL_TREE_KERNEL = saved

    return fk


def _pinocchio_loop(xml: str, tree: Any) -> tuple[Any, Any]:
    """``(to_pin(q), loop(q_pin))``: pinocchio's ``q`` of ours, and the timed loop."""
    model = pin.buildModelFromXML(xml)
    data = model.createData()

    def to_pin(q: np.ndarray) -> np.ndarray:
        values = {name: q[:, i] for i, name in enumerate(tree.joint_names)}
        for joint, (master, multiplier, offset) in tree.mimic.items():
            values[joint] = multiplier * values[master] + offset
        out = np.zeros((len(q), model.nq))
        for joint_id in range(1, model.njoints):
            index, size = model.idx_qs[joint_id], model.nqs[joint_id]
            value = values[model.names[joint_id]]
            if size == 1:
                out[:, index] = value
            elif size == 2:
                out[:, index], out[:, index + 1] = np.cos(value), np.sin(value)
        return out

    def loop(q: np.ndarray) -> None:
        for sample in q:
            pin.forwardKinematics(model, data, sample)
            pin.updateFramePlacements(model, data)

    return to_pin, loop


def mujoco_model(xml: str) -> Any:
    """MuJoCo's model of a URDF text: meshes and collision shapes dropped and every inertial
    replaced by a unit one (kinematics only; MuJoCo refuses some real robots' inertias),
    fixed-joint links kept as bodies."""
    xml = re.sub(r"<(visual|collision|inertial)\b.*?</\1>", "", xml, flags=re.S)
    xml = re.sub(r"<(visual|collision|inertial)\b[^>]*/>", "", xml)
    unit = (
        '<inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" '
        'izz="0.01"/></inertial>'
    )
    xml = re.sub(r"(<link\b[^>]*[^/]>)", r"\1" + unit, xml)
    xml = re.sub(r"<link\b([^>]*)/>", r"<link\1>" + unit + "</link>", xml)
    compiler = '<mujoco><compiler discardvisual="true" fusestatic="false"/></mujoco>'
    xml = re.sub(r"(<robot\b[^>]*>)", r"\1" + compiler, xml, count=1)
    return mujoco.MjModel.from_xml_string(xml)


def _mjx_fk(xml: str) -> tuple[Any, int]:
    """``fk(qpos) -> (xpos, xquat)`` of every body, vmapped; and MuJoCo's ``nq``."""
    model = mujoco_model(xml)
    mx = mjx.put_model(model)
    dx = mjx.put_data(model, mujoco.MjData(model))

    def fk(qpos: jax.Array) -> Any:
        def one(q: jax.Array) -> Any:
            d = mjx.kinematics(mx, dx.replace(qpos=q))
            return d.xpos, d.xquat

        return jax.vmap(one)(qpos)

    return fk, model.nq


def _scaled(timing: Any, factor: float) -> Any:
    return dataclasses.replace(
        timing,
        seconds_median=timing.seconds_median * factor,
        seconds_min=timing.seconds_min * factor,
        seconds_q1=timing.seconds_q1 * factor,
        seconds_q3=timing.seconds_q3 * factor,
        round_medians=[m * factor for m in timing.round_medians],
    )


def _outputs_only(packed: jax.Array) -> jax.Array:
    return packed * 2.0


def _fk_rows(name: str, config: Config) -> list[Row]:
    xml, tree = _tree(name)
    n = QUICK_N if config.quick else N
    dtype = jnp.dtype(config.dtype)
    q64 = _configurations(tree, n, config.seed)
    q = jax.device_put(jnp.asarray(q64, dtype))
    cases = [Case("geosem", tree.forward_kinematics, (q,))]
    cases += [Case(f"geosem_{k}", _forced(tree, k), (q,)) for k in OTHER_KERNELS[name]]
    packed = jax.device_put(jnp.ones((n, len(tree.links), 8), dtype))
    cases.append(Case("xla_outputs_only", _outputs_only, (packed,)))
    n_pin = min(n, PIN_SAMPLE)
    if pin is not None:
        to_pin, loop = _pinocchio_loop(xml, tree)
        cases.append(
            Case("pinocchio", loop, (np.ascontiguousarray(to_pin(q64[:n_pin])),), jit=False)
        )
    if mjx is not None:
        fk, nq = _mjx_fk(xml)
        qpos = np.zeros((n, nq))
        qpos[:, : min(nq, tree.dof)] = q64[:, : min(nq, tree.dof)]  # any values: timing only
        cases.append(Case("mjx", fk, (jax.device_put(jnp.asarray(qpos, dtype)),)))
    config.log(f"  {GROUP}.fk_{name} N={n}: {', '.join(c.impl for c in cases)}")
    timings = time_cases(cases, config)
    rows = []
    for case in cases:
        timing = timings[case.impl]
        extra: dict[str, Any] = {"links": len(tree.links), "dof": tree.dof}
        if case.impl == "geosem":
            extra["kernel"] = tree._model.full_tree_kernel()
        if case.impl == "pinocchio":
            extra.update(dtype_computed="float64", call="forwardKinematics + updateFramePlacements")
            if n_pin < n:
                timing = _scaled(timing, n / n_pin)
                extra["extrapolated_from"] = n_pin
        rows.append(make_row(GROUP, f"fk_{name}", case.impl, n, config.dtype, timing, **extra))
    return rows


def _pose_rows(config: Config) -> list[Row]:
    name, link = ONE_LINK
    _, tree = _tree(name)
    n = QUICK_N if config.quick else N
    q = _configurations(tree, n, config.seed)
    chain = tree.chain(link)
    columns = [tree.joint_names.index(j) for j in chain.joint_names]
    dtype = jnp.dtype(config.dtype)
    cases = [
        Case("geosem", lambda q: tree.pose(q, link), (jax.device_put(jnp.asarray(q, dtype)),)),
        Case("geosem_chain", chain.pose, (jax.device_put(jnp.asarray(q[:, columns], dtype)),)),
    ]
    config.log(f"  {GROUP}.pose_one N={n}: {', '.join(c.impl for c in cases)}")
    timings = time_cases(cases, config)
    return [
        make_row(GROUP, "pose_one", c.impl, n, config.dtype, timings[c.impl], link=link, robot=name)
        for c in cases
    ]


def _compile_rows(config: Config) -> list[Row]:
    rows = []
    for name in (*ROBOTS, f"random{RANDOM_JOINTS}"):
        _, tree = _tree(name)
        q = jnp.asarray(_configurations(tree, COMPILE_N, config.seed), config.dtype)
        leaf = max(tree.links, key=lambda link: len(tree.chain(link).joint_names))
        cases = [
            Case("geosem_fk", tree.forward_kinematics, (q,)),
            Case("geosem_jacobian", lambda q, t=tree, leaf=leaf: t.jacobian(q, leaf).matrix, (q,)),
        ]
        config.log(f"  {GROUP}.compile {name}: {', '.join(c.impl for c in cases)}")
        timings = time_cases(cases, config)
        for case in cases:
            rows.append(
                make_row(
                    GROUP,
                    "compile",
                    case.impl,
                    COMPILE_N,
                    config.dtype,
                    timings[case.impl],
                    robot=name,
                    links=len(tree.links),
                    dof=tree.dof,
                    depth=tree._model.level_schedule().depth,
                    kernel=tree._model.full_tree_kernel(),
                    compile_bar_s=COMPILE_BARS[name],
                )
            )
    return rows


def trees(config: Config) -> list[Row]:
    """Full-tree FK of the G1 and the TIAGo dual against pinocchio and MJX; one link's pose;
    compile times."""
    rows: list[Row] = []
    for name in ROBOTS:
        if config.wants(GROUP, f"fk_{name}") and _robot_path(name) is not None:
            rows += _fk_rows(name, config)
    if config.wants(GROUP, "pose_one") and _robot_path(ONE_LINK[0]) is not None:
        rows += _pose_rows(config)
    if config.wants(GROUP, "compile") and all(_robot_path(n) is not None for n in ROBOTS):
        rows += _compile_rows(config)
    return rows


GROUPS = {GROUP: trees}


def _paired(a: Row, b: Row) -> float:
    """Median over rounds of ``time(b) / time(a)`` (a's speed-up over b), else the ratio of
    the medians."""
    ra, rb = a.get("round_medians") or [], b.get("round_medians") or []
    if ra and len(ra) == len(rb):
        return float(np.median([y / x for x, y in zip(ra, rb, strict=True)]))
    return b["seconds_median"] / a["seconds_median"]


def summarize(rows: list[Row], config: Config) -> str:
    """Ratios against pinocchio and MJX with the bars, the floor, compile times."""
    mine = [r for r in rows if r["group"] == GROUP]
    lines = []
    for name in ROBOTS:
        by_impl = {r["impl"]: r for r in mine if r["op"] == f"fk_{name}"}
        g = by_impl.get("geosem")
        if g is None:
            continue
        line = (
            f"fk_{name} ({g['dof']} dof / {g['links']} links, N={g['N']}, kernel "
            f"{g.get('kernel')}): geosem {g['seconds_median'] * 1e3:.2f} ms"
        )
        for impl, bar in zip(("pinocchio", "mjx"), BARS[name], strict=True):
            other = by_impl.get(impl)
            if other is not None:
                ratio = _paired(g, other)
                verdict = "PASS" if ratio >= bar else "FAIL"
                line += f"; {ratio:.1f}x {impl} ({verdict} >= {bar:g}x)"
        floor = by_impl.get("xla_outputs_only")
        if floor is not None:
            line += f"; floor {floor['seconds_median'] * 1e3:.2f} ms"
        for impl, row in by_impl.items():
            if impl.startswith("geosem_"):
                line += f"; {impl} {_paired(g, row):.2f}x slower than geosem"
        lines.append(line)
    by_impl = {r["impl"]: r for r in mine if r["op"] == "pose_one"}
    if "geosem" in by_impl and "geosem_chain" in by_impl:
        ratio = 1.0 / _paired(by_impl["geosem"], by_impl["geosem_chain"])
        verdict = "PASS" if ratio <= POSE_BAR else "FAIL"
        lines.append(
            f"pose_one ({by_impl['geosem']['link']}): tree.pose is {ratio:.2f}x its chain's time "
            f"({verdict} <= {POSE_BAR:g}x)"
        )
    for r in mine:
        if r["op"] == "compile":
            verdict = "PASS" if r["compile_s"] <= r["compile_bar_s"] else "FAIL"
            lines.append(
                f"compile {r['robot']} ({r['links']} links, depth {r['depth']}, {r['kernel']}) "
                f"{r['impl']}: {r['compile_s']:.2f} s ({verdict} <= {r['compile_bar_s']:g} s)"
            )
    return "\n".join(lines)
