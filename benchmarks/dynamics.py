"""Rigid-body dynamics of the Unitree G1 with hands (example-robot-data, 43 dof / 53 links,
the model of ``benchmarks/tree.py``): RNEA, CRBA and ABA, geosem_jax beside pinocchio, MuJoCo
MJX and frax, with our own full-tree FK on the same tree and batch for scale.

Ops (group ``dynamics``), side by side in one process on the same configurations
(``q`` inside the joint limits, ``qdot``, ``qddot``, ``tau`` standard normal):

``rnea``
    ``tree.inverse_dynamics(q, qdot, qddot)`` on the ``(N, 43)`` batch (jitted; the library
    batches over leading axes itself) and ``jax.vmap`` of it on single configurations
    (``geosem_vmap``); a pinocchio loop of ``pin.rnea`` (float64; for N > ``PIN_SAMPLE``
    timed on a subsample and extrapolated per configuration); MJX ``jax.vmap`` of
    ``mjx.inverse(m, d.replace(qpos=q, qvel=v, qacc=a))`` (MuJoCo's inverse dynamics, which
    runs the position and velocity stages -- kinematics, com, crb, the constraint rows of the
    joint limits -- then ``rne``; MuJoCo has no cheaper public call that takes ``qacc``);
    frax ``jax.vmap`` of ``Robot.rnea(q, v, a, g, None)``.
``crba``
    ``tree.mass_matrix(q)``; ``pin.crba`` loop; MJX ``vmap`` of ``kinematics`` +
    ``com_pos`` + ``crb`` (MuJoCo's sparse mass matrix ``qM``); frax ``vmap`` of
    ``Robot.crba``.
``aba``
    ``tree.forward_dynamics(q, qdot, tau)``; ``pin.aba`` loop; frax ``vmap`` of
    ``Robot.forward_dynamics(q, v, tau, None)`` (frax forms M and solves, no ABA). MJX is
    not timed here: its only forward call, ``mjx.forward``, also runs the constraint solver.
``fk``
    ``tree.forward_kinematics(q)`` (all 53 links), the scale of the "RNEA <= 4x FK" bar.

``compile_s`` of each row is the ahead-of-time compile (trace, lower, XLA) at that N. MJX
and frax compile on the URDF with its visuals and collision shapes removed (MuJoCo) or as it
is (frax); MuJoCo keeps the URDF's inertials; the numbers of the three libraries are not
compared against each other beyond timing.
"""

from __future__ import annotations

import re
import warnings
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from benchmarks._report import Row, make_row
from benchmarks._timing import Case, Config, time_cases
from benchmarks.tree import _configurations, _robot_path, _scaled, _tree

try:  # pinocchio is optional (the "bench" extra)
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None
try:
    import mujoco
    from mujoco import mjx
except Exception:  # pragma: no cover - ImportError, or a broken optional backend
    mujoco = mjx = None

GROUP = "dynamics"
ROBOT = "g1"
FULL_SIZES = (1_000,)
QUICK_SIZES = (100,)
PIN_SAMPLE = 1_000
BAR_PIN = {"rnea": 3.0, "crba": 2.0, "aba": 3.0}
BAR_FK = 4.0
BAR_MJX = 5.0
BAR_COMPILE_S = {"rnea": 5.0, "crba": 8.0, "aba": 8.0}
OPS = ("rnea", "crba", "aba", "fk")


def _pinocchio(xml: str, tree: Any) -> tuple[Any, dict[str, Any]]:
    """``(to_pin(q, v, a), {op: loop})``: pinocchio's coordinates of ours and the loops."""
    model = pin.buildModelFromXML(xml)
    data = model.createData()
    assert model.nq == model.nv == tree.dof, "revolute joints only: q is pinocchio's q"
    columns = [model.idx_vs[model.getJointId(j)] for j in tree.joint_names]

    def to_pin(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
        out = []
        for x in arrays:
            y = np.zeros((len(x), model.nv))
            y[:, columns] = x
            out.append(np.ascontiguousarray(y))
        return tuple(out)

    def rnea(q: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
        for qs, vs, as_ in zip(q, v, a, strict=True):
            pin.rnea(model, data, qs, vs, as_)

    def crba(q: np.ndarray) -> None:
        for qs in q:
            pin.crba(model, data, qs)

    def aba(q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> None:
        for qs, vs, ts in zip(q, v, tau, strict=True):
            pin.aba(model, data, qs, vs, ts)

    return to_pin, {"rnea": rnea, "crba": crba, "aba": aba}


def mujoco_dynamics_model(xml: str) -> Any:
    """MuJoCo's model of a URDF text with its inertials kept (visuals and collision shapes
    dropped, fixed-joint links kept as bodies)."""
    xml = re.sub(r"<(visual|collision)\b.*?</\1>", "", xml, flags=re.S)
    xml = re.sub(r"<(visual|collision)\b[^>]*/>", "", xml)
    compiler = '<mujoco><compiler discardvisual="true" fusestatic="false"/></mujoco>'
    xml = re.sub(r"(<robot\b[^>]*>)", r"\1" + compiler, xml, count=1)
    return mujoco.MjModel.from_xml_string(xml)


def _mjx(xml: str, tree: Any) -> tuple[Any, dict[str, Any]]:
    """``(to_mj(x), {op: batched fn})`` for MJX; ``to_mj`` reorders our columns into
    MuJoCo's dofs."""
    model = mujoco_dynamics_model(xml)
    assert model.nq == model.nv == tree.dof
    mx = mjx.put_model(model)
    dx = mjx.put_data(model, mujoco.MjData(model))
    names = [model.joint(i).name for i in range(model.njnt)]
    order = np.array([tree.joint_names.index(name) for name in names])

    def to_mj(x: Any) -> Any:
        return x[:, order]

    def inverse(q: jax.Array, v: jax.Array, a: jax.Array) -> jax.Array:
        def one(q: jax.Array, v: jax.Array, a: jax.Array) -> jax.Array:
            return mjx.inverse(mx, dx.replace(qpos=q, qvel=v, qacc=a)).qfrc_inverse

        return jax.vmap(one)(q, v, a)

    def crb(q: jax.Array) -> jax.Array:
        def one(q: jax.Array) -> jax.Array:
            d = mjx.kinematics(mx, dx.replace(qpos=q))
            d = mjx.com_pos(mx, d)
            return mjx.crb(mx, d)._impl.M  # qM, sparse (MJX keeps it private)

        return jax.vmap(one)(q)

    return to_mj, {"rnea": inverse, "crba": crb}


def _frax(tree: Any) -> dict[str, Any]:
    """frax's batched RNEA, CRBA and forward dynamics of the same URDF file (fixed base, our
    joint order)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # frax's advice on XLA flags for the CPU
        import frax

    robot = frax.Robot(str(_robot_path(ROBOT)), joint_ordering=list(tree.joint_names))
    assert robot.nv == tree.dof
    g = jnp.array([0.0, 0.0, 9.81, 0.0, 0.0, 0.0])  # frax's own gravity_vector's

    def rnea(q: jax.Array, v: jax.Array, a: jax.Array) -> jax.Array:
        return jax.vmap(lambda q, v, a: robot.rnea(q, v, a, g.astype(q.dtype), None))(q, v, a)

    def crba(q: jax.Array) -> jax.Array:
        return jax.vmap(robot.crba)(q)

    def aba(q: jax.Array, v: jax.Array, tau: jax.Array) -> jax.Array:
        return jax.vmap(lambda q, v, t: robot.forward_dynamics(q, v, t, None))(q, v, tau)

    return {"rnea": rnea, "crba": crba, "aba": aba}


def dynamics(config: Config) -> list[Row]:
    """RNEA, CRBA, ABA and FK of the G1 against pinocchio, MJX and frax."""
    if _robot_path(ROBOT) is None:
        return []
    xml, tree = _tree(ROBOT)
    dtype = jnp.dtype(config.dtype)
    extra = {"links": len(tree.links), "dof": tree.dof, "robot": ROBOT}
    to_pin, pin_loops = _pinocchio(xml, tree) if pin is not None else (None, {})
    to_mj, mjx_fns = _mjx(xml, tree) if mjx is not None else (None, {})
    frax_fns: dict[str, Any] = {}
    frax_error = ""
    try:
        frax_fns = _frax(tree)
    except Exception as error:  # a model frax cannot load: say so in the rows
        frax_error = f"{type(error).__name__}: {error}"[:200]
    rows: list[Row] = []
    for n in config.sizes_for(FULL_SIZES, QUICK_SIZES):
        rng = np.random.default_rng(config.seed + 1)
        q64 = _configurations(tree, n, config.seed)
        v64, a64, t64 = (rng.normal(size=q64.shape) for _ in range(3))
        q, v, a, tau = (jax.device_put(jnp.asarray(x, dtype)) for x in (q64, v64, a64, t64))
        n_pin = min(n, PIN_SAMPLE)
        inputs = {"rnea": (q, v, a), "crba": (q,), "aba": (q, v, tau), "fk": (q,)}
        ours = {
            "rnea": lambda q, v, a: tree.inverse_dynamics(q, v, a),
            "crba": tree.mass_matrix,
            "aba": lambda q, v, t: tree.forward_dynamics(q, v, t),
            "fk": tree.forward_kinematics,
        }
        pin_inputs = {
            "rnea": (q64, v64, a64),
            "crba": (q64,),
            "aba": (q64, v64, t64),
        }
        for op in OPS:
            if not config.wants(GROUP, op):
                continue
            cases = [Case("geosem", ours[op], inputs[op])]
            if op == "rnea":
                single = jax.vmap(lambda q, v, a: tree.inverse_dynamics(q, v, a))
                cases.append(Case("geosem_vmap", single, inputs[op]))
            if op in pin_loops and to_pin is not None:
                args = to_pin(*(x[:n_pin] for x in pin_inputs[op]))
                cases.append(Case("pinocchio", pin_loops[op], args, jit=False))
            if op in mjx_fns and to_mj is not None:
                cases.append(Case("mjx", mjx_fns[op], tuple(to_mj(x) for x in inputs[op])))
            if op in frax_fns:
                cases.append(Case("frax", frax_fns[op], inputs[op]))
            config.log(f"  {GROUP}.{op} N={n}: {', '.join(c.impl for c in cases)}")
            timings = time_cases(cases, config)
            for case in cases:
                timing, row_extra = timings[case.impl], dict(extra)
                if case.impl == "pinocchio":
                    row_extra.update(dtype_computed="float64", call=f"pin.{op} per configuration")
                    if n_pin < n:
                        timing = _scaled(timing, n / n_pin)
                        row_extra["extrapolated_from"] = n_pin
                if case.impl == "mjx":
                    row_extra["call"] = {
                        "rnea": "vmap(mjx.inverse)",
                        "crba": "vmap(kinematics + com_pos + crb)",
                    }[op]
                if case.impl == "frax":
                    row_extra["call"] = {
                        "rnea": "vmap(Robot.rnea)",
                        "crba": "vmap(Robot.crba)",
                        "aba": "vmap(Robot.forward_dynamics) (M solve, not ABA)",
                    }[op]
                rows.append(make_row(GROUP, op, case.impl, n, config.dtype, timing, **row_extra))
        if frax_error:
            config.log(f"  {GROUP}: frax could not load {ROBOT}: {frax_error}")
    return rows


GROUPS = {GROUP: dynamics}


def summarize(rows: list[Row], config: Config) -> str:
    """The ratios at the largest N against issue 24's bars."""
    mine = [r for r in rows if r["group"] == GROUP]
    if not mine:
        return ""
    n = max(r["N"] for r in mine)
    at = {(r["op"], r["impl"]): r for r in mine if r["N"] == n}

    def t(op: str, impl: str) -> float | None:
        row = at.get((op, impl))
        return None if row is None else float(row["seconds_median"])

    def verdict(ok: bool) -> str:
        return "meets" if ok else "misses"

    lines = []
    for op in ("rnea", "crba", "aba"):
        ours = t(op, "geosem")
        if ours is None:
            continue
        us = 1e6 * ours / n
        parts = [f"dynamics.{op} N={n}: geosem {us:.2f} us/config"]
        pin_t = t(op, "pinocchio")
        if pin_t is not None:
            ratio = pin_t / ours
            parts.append(
                f"{ratio:.1f}x pinocchio ({verdict(ratio >= BAR_PIN[op])} the "
                f"{BAR_PIN[op]:.0f}x bar)"
            )
        for impl in ("mjx", "frax"):
            other = t(op, impl)
            if other is not None:
                ratio = other / ours
                text = f"{ratio:.1f}x {impl}"
                if op == "rnea" and impl == "mjx":
                    text += f" ({verdict(ratio >= BAR_MJX)} the {BAR_MJX:.0f}x bar)"
                parts.append(text)
        fk = t("fk", "geosem")
        if op == "rnea" and fk is not None:
            ratio = ours / fk
            parts.append(f"{ratio:.1f}x our FK's time ({verdict(ratio <= BAR_FK)} the <= 4x bar)")
        compile_s = float(at[(op, "geosem")]["compile_s"])
        parts.append(
            f"compile {compile_s:.1f} s ({verdict(compile_s <= BAR_COMPILE_S[op])} the "
            f"<= {BAR_COMPILE_S[op]:.0f} s bar)"
        )
        lines.append("; ".join(parts))
    return "\n".join(lines)
