"""Velocity-level kinematics of the Unitree G1 with hands (example-robot-data, 43 dof / 53
links, as ``benchmarks/tree.py``): Jacobians in each representation and the twists of every
link, geosem_jax beside pinocchio.

Ops (group ``velocity``), side by side in one process on the same configurations:

``jac_rep``
    ``jax.jit(lambda q: tree.jacobian(q, link, representation=r))`` for the left hand's
    index fingertip link, ``r`` in ``local_world_aligned`` (today's Jacobian, the reference),
    ``local`` and ``world``. The bar: each representation within 1.1x of
    ``local_world_aligned``'s time.
``twists_all``
    ``jax.jit(tree.velocities)``: the twist of every link (one ``(N, L, 6)`` array), against a
    pinocchio loop of ``forwardKinematics(q, v)`` + ``getFrameVelocity`` per link
    (``LOCAL_WORLD_ALIGNED``; float64; for N > ``PIN_SAMPLE`` timed on a subsample and
    extrapolated per configuration). The bar: geosem at least 10x pinocchio.
"""

from __future__ import annotations

from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from benchmarks._report import Row, make_row
from benchmarks._timing import Case, Config, time_cases
from benchmarks.tree import _configurations, _scaled, _tree

try:  # pinocchio is optional (the "bench" extra)
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None

GROUP = "velocity"
FULL_SIZES = (10_000,)
QUICK_SIZES = (1_000,)
PIN_SAMPLE = 1_000
BAR_REPRESENTATION = 1.1
BAR_PIN = 10.0
REPRESENTATIONS = ("local_world_aligned", "local", "world")
ROBOT = "g1"
LINK = "left_hand_index_1_link"


def _pinocchio_twists(xml: str, tree: Any) -> tuple[Any, Any]:
    model = pin.buildModelFromXML(xml, mimic=True)
    data = model.createData()
    frames = [model.getFrameId(link, pin.BODY) for link in tree.links]
    columns = [model.idx_vs[model.getJointId(j)] for j in tree.joint_names]
    q_columns = [model.idx_qs[model.getJointId(j)] for j in tree.joint_names]
    assert model.nq == model.nv == tree.dof  # revolute joints only: q is pinocchio's q

    def to_pin(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q_out, v_out = np.zeros((len(q), model.nq)), np.zeros((len(q), model.nv))
        q_out[:, q_columns] = q
        v_out[:, columns] = v
        return q_out, v_out

    def loop(q: np.ndarray, v: np.ndarray) -> None:
        for qs, vs in zip(q, v, strict=True):
            pin.forwardKinematics(model, data, qs, vs)
            for frame in frames:
                pin.getFrameVelocity(model, data, frame, pin.LOCAL_WORLD_ALIGNED)

    return to_pin, loop


def velocity(config: Config) -> list[Row]:
    xml, tree = _tree(ROBOT)
    link = LINK
    dtype = jnp.dtype(config.dtype)
    rows: list[Row] = []
    extra = {"links": len(tree.links), "dof": tree.dof}
    for n in config.sizes_for(FULL_SIZES, QUICK_SIZES):
        q64 = _configurations(tree, n, config.seed)
        v64 = np.random.default_rng(config.seed + 1).normal(size=q64.shape)
        q = jax.device_put(jnp.asarray(q64, dtype))
        v = jax.device_put(jnp.asarray(v64, dtype))
        if config.wants(GROUP, "jac_rep"):
            cases = [
                Case(
                    rep,
                    (lambda r: lambda q: tree.jacobian(q, link, representation=r).matrix)(rep),
                    (q,),
                )
                for rep in REPRESENTATIONS
            ]
            config.log(f"  {GROUP}.jac_rep N={n}: {', '.join(c.impl for c in cases)}")
            timings = time_cases(cases, config)
            for case in cases:
                rows.append(
                    make_row(
                        GROUP,
                        "jac_rep",
                        case.impl,
                        n,
                        config.dtype,
                        timings[case.impl],
                        link=link,
                        **extra,
                    )
                )
        if config.wants(GROUP, "twists_all"):
            cases = [Case("geosem", lambda q, v: tree.velocities(q, v).coordinates, (q, v))]
            n_pin = min(n, PIN_SAMPLE)
            if pin is not None:
                to_pin, loop = _pinocchio_twists(xml, tree)
                qp, vp = to_pin(q64[:n_pin], v64[:n_pin])
                cases.append(Case("pinocchio", loop, (qp, vp), jit=False))
            config.log(f"  {GROUP}.twists_all N={n}: {', '.join(c.impl for c in cases)}")
            timings = time_cases(cases, config)
            for case in cases:
                timing, row_extra = timings[case.impl], dict(extra)
                if case.impl == "pinocchio":
                    row_extra.update(
                        dtype_computed="float64",
                        call="forwardKinematics(q, v) + getFrameVelocity per link",
                    )
                    if n_pin < n:
                        timing = _scaled(timing, n / n_pin)
                        row_extra["extrapolated_from"] = n_pin
                rows.append(
                    make_row(GROUP, "twists_all", case.impl, n, config.dtype, timing, **row_extra)
                )
    return rows


GROUPS = {GROUP: velocity}


def summarize(rows: list[Row], config: Config) -> str:
    """The ratios at the largest N against the bars."""
    mine = [r for r in rows if r["group"] == GROUP]
    if not mine:
        return ""
    n = max(r["N"] for r in mine)
    at = {(r["op"], r["impl"]): r["seconds_median"] for r in mine if r["N"] == n}
    lines = []
    ref = at.get(("jac_rep", "local_world_aligned"))
    for rep in REPRESENTATIONS[1:]:
        if ref and ("jac_rep", rep) in at:
            ratio = at[("jac_rep", rep)] / ref
            verdict = "meets" if ratio <= BAR_REPRESENTATION else "misses"
            lines.append(
                f"velocity.jac_rep N={n}: {rep} {ratio:.2f}x local_world_aligned's time "
                f"({verdict} the {BAR_REPRESENTATION}x bar)"
            )
    if ("twists_all", "geosem") in at and ("twists_all", "pinocchio") in at:
        ratio = at[("twists_all", "pinocchio")] / at[("twists_all", "geosem")]
        verdict = "meets" if ratio >= BAR_PIN else "misses"
        lines.append(
            f"velocity.twists_all N={n}: geosem {ratio:.1f}x pinocchio ({verdict} the "
            f"{BAR_PIN:.0f}x bar)"
        )
    return "\n".join(lines)
