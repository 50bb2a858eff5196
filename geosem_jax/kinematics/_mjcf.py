"""MJCF loading: MuJoCo's own compiler, converted into the tree description of the URDF loader.

The MJCF file or string is compiled by ``mujoco.MjModel`` (the ``mujoco`` package, the optional
extra ``geosem_jax[mujoco]``; there is no MJCF parser here), and the compiled model — where
MuJoCo has already resolved defaults, ``childclass``, ``<include>``, ``<frame>``, ``euler``/
``axisangle``/``xyaxes``/``zaxis`` orientations and angle units — is converted:

- every body is a link (the world body is ``"world"``, unnamed bodies ``"body<id>"``), every
  site a link fixed to its body at ``site_pos``/``site_quat`` (unnamed: ``"site<id>"``;
  unnamed joints ``"joint<id>"``; ``"<kind>#<id>"`` where an element already has that name);
- joints: ``hinge`` -> ``revolute`` (``continuous`` when not ``limited``), ``slide`` ->
  ``prismatic``, ``ball`` -> ``spherical``, ``free`` -> ``floating``; names and order are
  MuJoCo's (``q`` is ``qpos``: a free joint's ``x y z qw qx qy qz``, a ball joint's
  ``qw qx qy qz``);
- a body's pose w.r.t. its parent is ``T(pos, quat) · Π_k T(p_k) M_k(q) T(-p_k)`` over its
  joints ``k`` in order (``p_k``: the joint's ``pos``, the anchor; ``M_k``: its motion by
  ``qpos - qpos0`` along or about ``axis``), exactly ``mj_kinematics``; the frame at each
  anchor after its joint's motion is a link named after the joint whenever it differs from
  the body's frame (a body with several joints, a joint with a non-zero ``pos``); a free
  joint's body takes its pose w.r.t. the world from ``qpos`` (its ``pos``/``quat`` are
  ``qpos0``, the tree's ``neutral``);
- ``range`` of ``limited`` hinge and slide joints -> ``lower``/``upper``;
- inertias -> the description's ``inertials`` (URDF ``<inertial>``s: mass, centre of mass
  and rotational inertia about it in the body frame's axes), for the dynamics.

Elements that do not change the kinematics of the bodies (geoms, actuators, sensors, cameras,
lights, contacts, keyframes) are not read. Model features that constrain or drive the
kinematics but cannot be represented by a tree of joints — tendons, equality constraints
(joint couplings included: the joints stay independent so that ``q`` is ``qpos``), a ball
joint's cone ``range``, mocap bodies — are ignored with a ``MjcfWarning`` naming each.
Anything MuJoCo's compiler refuses is a ``MjcfError`` (a ``ValueError``) with its message.
"""

import math
import os
import sys
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from geosem_jax.kinematics._urdf import UrdfInertial, UrdfJoint, UrdfModel

__all__ = ["MjcfError", "MjcfModel", "MjcfWarning", "parse_mjcf"]


class MjcfError(ValueError):
    """An MJCF model cannot be compiled by MuJoCo or cannot be represented (names the element)."""


class MjcfWarning(UserWarning):
    """An MJCF element that constrains the kinematics is ignored (the message names it)."""


@dataclass(frozen=True)
class MjcfModel(UrdfModel):
    """A tree description compiled from MJCF (see the module): the links and joints of the
    URDF loader's ``UrdfModel`` (``inertials``: each body's, as a URDF ``<inertial>``), plus
    ``bodies`` and ``sites`` (the links that are MuJoCo bodies and sites, by id), and
    ``joint_frames`` (the links at joint anchors)."""

    bodies: tuple[str, ...] = ()
    sites: tuple[str, ...] = ()
    joint_frames: tuple[str, ...] = ()
    joint_order = "document"  # the children of a body in MuJoCo's order (qpos is body order)


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as error:  # pragma: no cover - mujoco is installed in the test env
        raise ImportError(
            "KinematicTree.from_mjcf needs the mujoco package: pip install 'geosem_jax[mujoco]'"
        ) from error
    return mujoco


def compile_mjcf(source: Any) -> Any:
    """``mujoco.MjModel`` of an MJCF path, XML string or ``MjModel`` (returned as is)."""
    mujoco = _mujoco()
    if isinstance(source, mujoco.MjModel):
        return source
    try:
        if isinstance(source, str) and source.strip().startswith("<"):
            return mujoco.MjModel.from_xml_string(source)
        if isinstance(source, str | os.PathLike):
            path = os.fspath(source)
            if not os.path.isfile(path):
                raise MjcfError(f"MJCF file not found: {path!r}")
            return mujoco.MjModel.from_xml_path(path)
    except MjcfError:
        raise
    except ValueError as error:
        raise MjcfError(f"MuJoCo cannot compile the MJCF model: {error}") from error
    raise TypeError(
        "MJCF source must be a path, an XML string or a mujoco.MjModel, got "
        f"{type(source).__name__}"
    )


def parse_mjcf(source: Any) -> MjcfModel:
    """The tree description of an MJCF model (a path, an XML string or a ``mujoco.MjModel``)."""
    mujoco = _mujoco()
    m = compile_mjcf(source)
    obj = mujoco.mjtObj

    def named(kind: Any, count: int, prefix: str, first: int = 0) -> list[str]:
        # unnamed elements: "<prefix><id>", or "<prefix>#<id>" if an element has that name
        found = [mujoco.mj_id2name(m, kind, i) for i in range(first, count)]
        named = {n for n in found if n}
        fallback = [f"{prefix}{i}" for i in range(first, count)]
        return [
            n if n else (f if f not in named else f"{prefix}#{i}")
            for i, (n, f) in enumerate(zip(found, fallback, strict=True), start=first)
        ]

    bodies = ["world", *named(obj.mjOBJ_BODY, m.nbody, "body", first=1)]
    sites = named(obj.mjOBJ_SITE, m.nsite, "site")
    joints = named(obj.mjOBJ_JOINT, m.njnt, "joint")
    taken: dict[str, str] = {}
    for what, names in (("body", bodies), ("site", sites)):
        for n in names:
            if n in taken:
                raise MjcfError(
                    f"the {what} {n!r} has the name of a {taken[n]}: bodies and sites are "
                    "both links here, so their names must differ (rename one)"
                )
            taken[n] = what

    links: list[str] = list(bodies)
    out: list[UrdfJoint] = []
    frames: list[str] = []
    mocap: list[str] = []
    cones: list[str] = []
    for i in range(1, m.nbody):
        body, parent = bodies[i], bodies[int(m.body_parentid[i])]
        if int(m.body_mocapid[i]) >= 0:
            mocap.append(body)
        start, count = int(m.body_jntadr[i]), int(m.body_jntnum[i])
        pre = (*_vec(m.body_pos[i]), *_quat(m.body_quat[i]))  # x y z | w x y z
        if count == 0:
            out.append(_fixed(f"{body}:weld", parent, body, pre))
            continue
        types = [int(m.jnt_type[j]) for j in range(start, start + count)]
        if int(mujoco.mjtJoint.mjJNT_FREE) in types:
            j = start + types.index(int(mujoco.mjtJoint.mjJNT_FREE))
            if count != 1 or parent != "world":  # MuJoCo's compiler refuses both
                raise MjcfError(
                    f"free joint {joints[j]!r} of body {body!r}: a free joint must be the only "
                    "joint of a top-level body"
                )
            adr = int(m.jnt_qposadr[j])
            out.append(
                UrdfJoint(
                    joints[j],
                    "floating",
                    parent,
                    body,
                    (0.0,) * 3,
                    (0.0,) * 3,
                    (0.0, 0.0, 1.0),
                    -math.inf,
                    math.inf,
                    origin_quat=(1.0, 0.0, 0.0, 0.0),
                    neutral=tuple(float(v) for v in m.qpos0[adr : adr + 7]),
                )  # fmt: skip
            )
            continue
        previous_anchor = (0.0, 0.0, 0.0)
        current, first = parent, True
        for k, j in enumerate(range(start, start + count)):
            anchor = _vec(m.jnt_pos[j])
            if first:  # T(pos, quat) T(p_0)
                xyz = tuple(p + r for p, r in zip(pre[:3], _rotate(pre[3:], anchor), strict=True))
                quat = pre[3:]
            else:  # T(-p_{k-1}) T(p_k)
                xyz = tuple(a - b for a, b in zip(anchor, previous_anchor, strict=True))
                quat = (1.0, 0.0, 0.0, 0.0)
            last = k == count - 1
            child = body if last and not any(anchor) else _frame_name(joints[j], taken)
            if child != body:
                taken[child] = "joint frame"
                frames.append(child)
                links.append(child)
            out.append(_joint(mujoco, m, j, joints[j], current, child, xyz, quat, cones))
            current, previous_anchor, first = child, anchor, False
        if current != body:  # T(-p_n) from the last anchor to the body frame
            back = tuple(-a for a in previous_anchor)
            out.append(_fixed(f"{body}:anchor", current, body, (*back, 1.0, 0.0, 0.0, 0.0)))
    for s in range(m.nsite):
        body = bodies[int(m.site_bodyid[s])]
        out.append(
            _fixed(
                f"{sites[s]}:site", body, sites[s], (*_vec(m.site_pos[s]), *_quat(m.site_quat[s]))
            )
        )
        links.append(sites[s])

    _warn_ignored(mujoco, m, mocap, cones)
    return MjcfModel(
        name=m.names.split(b"\0", 1)[0].decode() or "mjcf",
        links=tuple(links),
        joints=tuple(out),
        inertials=tuple((bodies[i], _inertial(m, i)) for i in range(1, m.nbody)),
        bodies=tuple(bodies),
        sites=tuple(sites),
        joint_frames=tuple(frames),
    )


def _frame_name(joint: str, taken: dict[str, str]) -> str:
    """The link at a joint's anchor: the joint's name, or ``joint:<name>`` if a body or site
    already has it."""
    return joint if joint not in taken else f"joint:{joint}"


def _joint(
    mujoco: Any,
    m: Any,
    j: int,
    name: str,
    parent: str,
    child: str,
    xyz: tuple[float, ...],
    quat: tuple[float, ...],
    cones: list[str],
) -> UrdfJoint:
    kind = int(m.jnt_type[j])
    adr = int(m.jnt_qposadr[j])
    limited = bool(m.jnt_limited[j])
    lower, upper = (float(m.jnt_range[j][0]), float(m.jnt_range[j][1])) if limited else (
        -math.inf, math.inf)  # fmt: skip
    axis = _unit(m.jnt_axis[j])
    origin_quat = _snapped_quat(quat)
    if kind == int(mujoco.mjtJoint.mjJNT_BALL):
        if limited:
            cones.append(name)
        return UrdfJoint(
            name, "spherical", parent, child, _xyz(xyz), (0.0,) * 3, (0.0, 0.0, 1.0),
            -math.inf, math.inf, origin_quat=origin_quat,
        )  # fmt: skip
    if kind == int(mujoco.mjtJoint.mjJNT_HINGE):
        joint_type = "revolute" if limited else "continuous"
    elif kind == int(mujoco.mjtJoint.mjJNT_SLIDE):
        joint_type = "prismatic"
    else:  # pragma: no cover - every MuJoCo joint type is handled above
        raise MjcfError(f"joint {name!r} has a joint type {kind} this loader does not know")
    return UrdfJoint(
        name, joint_type, parent, child, _xyz(xyz), (0.0,) * 3, axis, lower, upper,
        ref=float(m.qpos0[adr]), origin_quat=origin_quat,
    )  # fmt: skip


def _fixed(name: str, parent: str, child: str, pose: tuple[float, ...]) -> UrdfJoint:
    return UrdfJoint(
        name, "fixed", parent, child, _xyz(pose[:3]), (0.0,) * 3, (1.0, 0.0, 0.0), 0.0, 0.0,
        origin_quat=_snapped_quat(pose[3:]),
    )  # fmt: skip


def _vec(values: Any) -> tuple[float, float, float]:
    return (float(values[0]), float(values[1]), float(values[2]))


def _xyz(values: Any) -> tuple[float, float, float]:
    return (float(values[0]), float(values[1]), float(values[2]))


def _quat(values: Any) -> tuple[float, float, float, float]:
    q = np.asarray(values, np.float64)
    q = q / np.linalg.norm(q)
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def _snapped_quat(values: Any) -> tuple[float, float, float, float]:
    return _quat(values)


def _unit(values: Any) -> tuple[float, float, float]:
    v = np.asarray(values, np.float64)
    v = v / np.linalg.norm(v)
    return (float(v[0]), float(v[1]), float(v[2]))


def _rotate(q: tuple[float, ...], v: tuple[float, ...]) -> tuple[float, float, float]:
    w, x, y, z = q
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    out = r @ np.asarray(v, np.float64)
    return (float(out[0]), float(out[1]), float(out[2]))


def _inertial(m: Any, i: int) -> UrdfInertial:
    """Body ``i``'s mass, centre of mass ``body_ipos`` and rotational inertia about it, as a
    URDF ``<inertial>`` with the axes of the body frame (``R diag(body_inertia) Rᵀ``,
    ``R = R(body_iquat)``: no Euler angles in between)."""
    w, x, y, z = _quat(m.body_iquat[i])
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    c = r @ np.diag(np.asarray(m.body_inertia[i], np.float64)) @ r.T
    return UrdfInertial(
        float(m.body_mass[i]),
        _vec(m.body_ipos[i]),
        (0.0, 0.0, 0.0),
        (float(c[0, 0]), float(c[0, 1]), float(c[0, 2]), float(c[1, 1]), float(c[1, 2]),
         float(c[2, 2])),
    )  # fmt: skip


def _warn_ignored(mujoco: Any, m: Any, mocap: list[str], cones: list[str]) -> None:
    obj = mujoco.mjtObj
    if m.ntendon:
        names = [
            mujoco.mj_id2name(m, obj.mjOBJ_TENDON, t) or f"tendon{t}" for t in range(m.ntendon)
        ]
        _warn(
            f"tendons {names} are ignored: a tendon does not move the bodies of a kinematic "
            "tree (its length and wrapping are not modelled)"
        )
    if m.neq:
        names = [
            f"{mujoco.mj_id2name(m, obj.mjOBJ_EQUALITY, e) or f'equality{e}'} "
            f"({mujoco.mjtEq(int(m.eq_type[e])).name.removeprefix('mjEQ_').lower()})"
            for e in range(m.neq)
        ]
        _warn(
            f"equality constraints {names} are not enforced: the joints stay independent "
            "(q is MuJoCo's qpos), and forward kinematics and IK may violate them"
        )
    if cones:
        _warn(
            f"the range (a cone of rotation angles) of the ball joints {cones} is not applied: "
            "spherical joints are unbounded"
        )
    if mocap:
        _warn(
            f"mocap bodies {mocap} are fixed to their parent at their body pos/quat (MuJoCo "
            "moves them by mocap_pos/mocap_quat, which are not joints)"
        )


def _warn(message: str) -> None:
    """A ``MjcfWarning`` attributed to the first caller outside ``geosem_jax``."""
    level, frame = 2, sys._getframe(1)
    while frame.f_back is not None and frame.f_globals.get("__name__", "").startswith("geosem_jax"):
        frame, level = frame.f_back, level + 1
    warnings.warn(message, MjcfWarning, stacklevel=level)
