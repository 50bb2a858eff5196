"""URDF loading: a strict parser into plain frozen dataclasses (pure Python + numpy, no JAX).

Only what kinematics and dynamics need is read: links and their ``<inertial>`` (mass, centre
of mass and rotational inertia; a link without one is massless), and joints of the types of
`JOINT_TYPES` (revolute, continuous, prismatic, fixed) with
their origin, axis, position limits and ``<mimic>``. Everything else in a URDF (visuals,
collisions, transmissions, ``<gazebo>``/sensor blocks, ``<dynamics>``, ``<calibration>``,
``<safety_controller>``, unknown elements) is ignored. Anything malformed or unsupported raises
[`UrdfError`][] (a ``ValueError``) naming the element and attribute: the parser never drops
or guesses.

Conventions (those of the URDF specification):

- a joint's ``origin`` is the pose of the child link frame w.r.t. the parent link frame at
  ``q = 0``: ``T_parent_child(q) = T(origin_xyz, origin_rpy) @ motion(axis, q)``;
- ``origin_rpy = (roll, pitch, yaw)`` means ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``;
- the ``axis`` is expressed in the child (joint) frame and stored unit-normalised;
- optional elements and attributes take the specification's defaults: no ``<origin>`` (or no
  ``xyz``/``rpy``) is the identity, no ``<axis>`` is ``1 0 0``, a ``<limit>`` without
  ``lower``/``upper`` means ``0``, ``effort``/``velocity`` are optional (checked when present),
  a ``<mimic>`` without ``multiplier``/``offset`` means ``1``/``0``;
- a mimic joint's value is ``multiplier * q_master + offset``; its master must be a moving,
  non-mimic joint of the same robot.

Two ``<mimic>`` elements that urdfdom and pinocchio ignore are ignored here too, each with a
[`UrdfWarning`][] naming the joint: one on a ``fixed`` joint (it does not move, so there is
nothing to couple), and one naming a joint the robot does not have (the joint is then an
independent degree of freedom, as in pinocchio's default loader).
"""

import dataclasses
import math
import os
import sys
import unicodedata
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from geosem_jax.kinematics._joints import (
    JOINT_TYPES,
    REFUSED_JOINT_TYPES,
    URDF_JOINT_TYPES,
    JointType,
)

__all__ = [
    "SUPPORTED_JOINT_TYPES",
    "Mimic",
    "UrdfInertial",
    "UrdfError",
    "UrdfJoint",
    "UrdfWarning",
    "UrdfModel",
    "chain_joints",
    "parse_urdf",
]

SUPPORTED_JOINT_TYPES: tuple[str, ...] = URDF_JOINT_TYPES
"""Joint types this loader accepts (those of the joint-type table that URDF has)."""

_ZERO_AXIS_NORM = 1e-12

Vec3 = tuple[float, float, float]


class UrdfError(ValueError):
    """A URDF document is malformed or uses a feature this loader does not support."""


class UrdfWarning(UserWarning):
    """A URDF element was ignored, as urdfdom and pinocchio ignore it (the message names it)."""


@dataclass(frozen=True)
class Mimic:
    """``<mimic joint=master multiplier offset>``: the joint's value is ``multiplier * q_master
    + offset`` (defaults ``1`` and ``0``); the joint is then not a degree of freedom."""

    joint: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class UrdfInertial:
    """A link's ``<inertial>``: ``mass`` (kg), the centre of mass and the axes of ``inertia``
    given by ``origin_xyz``/``origin_rpy`` in the link frame, and the rotational inertia about
    the centre of mass in those axes, ``inertia = (ixx, ixy, ixz, iyy, iyz, izz)`` (the URDF
    attributes, kg m²)."""

    mass: float
    origin_xyz: Vec3 = (0.0, 0.0, 0.0)
    origin_rpy: Vec3 = (0.0, 0.0, 0.0)
    inertia: tuple[float, float, float, float, float, float] = (0.0,) * 6


@dataclass(frozen=True)
class UrdfJoint:
    """One URDF joint: the pose of ``child`` w.r.t. ``parent`` is ``T(origin) @ motion(axis, q)``.

    ``axis`` is unit-normalised (default ``(1, 0, 0)``, as the URDF specification says; for a
    fixed joint it carries no meaning). ``lower``/``upper`` are the position limits: radians
    for revolute, metres for prismatic, ``(-inf, inf)`` for continuous and ``(0, 0)`` for fixed.
    """

    name: str
    type: str
    parent: str
    child: str
    origin_xyz: Vec3
    origin_rpy: Vec3
    axis: Vec3
    lower: float
    upper: float
    mimic: Mimic | None = None
    origin_quat: tuple[float, float, float, float] | None = None
    """The origin's rotation as a unit quaternion ``wxyz``, used instead of ``origin_rpy``
    when given (models converted from MJCF keep MuJoCo's quaternions exactly)."""
    neutral: tuple[float, ...] | None = None
    """The configuration numbers of this joint in ``neutral()`` (default: ``ref`` for a 1-dof
    joint, the identity for the others; MJCF models give MuJoCo's ``qpos0``)."""
    ref: float = 0.0
    """The joint value at which the child's pose is ``T(origin)`` (MJCF's ``ref``, a 1-dof
    joint's ``qpos0``; ``0`` for URDF): the motion is by ``q - ref``."""
    velocity: float = math.inf
    """The ``<limit velocity>`` attribute (rad/s or m/s; ``inf`` when absent or not
    positive): the largest joint speed, e.g. for trajectory optimisation."""

    @property
    def kind(self) -> JointType:
        """The entry of the joint-type table for `type`."""
        return JOINT_TYPES[self.type]

    @property
    def is_fixed(self) -> bool:
        """Whether the joint has no degree of freedom (it never moves its child)."""
        return not self.kind.moves


@dataclass(frozen=True)
class UrdfModel:
    """A URDF robot: its links and joints, in document order, forming one tree.

    Construction checks the tree structure (declared links, unique names, one parent joint per
    link, no cycle, exactly one root) and raises [`UrdfError`][] otherwise. ``inertials``
    pairs each link that has an ``<inertial>`` with it (the others are massless).
    """

    name: str
    links: tuple[str, ...]
    joints: tuple[UrdfJoint, ...]
    inertials: tuple[tuple[str, UrdfInertial], ...] = ()

    def __post_init__(self) -> None:
        """Check that links and joints form a single tree."""
        _check_tree(self.links, self.joints)
        _check_normalised_names("link", self.links)
        _check_normalised_names("joint", tuple(joint.name for joint in self.joints))
        _check_mimic(self.joints)

    @property
    def root(self) -> str:
        """The root link: the only link that is no joint's child."""
        children = {joint.child for joint in self.joints}
        return next(link for link in self.links if link not in children)

    @property
    def leaves(self) -> tuple[str, ...]:
        """The links that are no joint's parent, in document order."""
        parents = {joint.parent for joint in self.joints}
        return tuple(link for link in self.links if link not in parents)

    def inertial(self, link: str) -> UrdfInertial | None:
        """The ``<inertial>`` of ``link``, ``None`` if it has none (a massless link)."""
        self._check_link(link)
        return next((value for name, value in self.inertials if name == link), None)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The names of all joints, in document order."""
        return tuple(joint.name for joint in self.joints)

    def joint(self, name: str) -> UrdfJoint:
        """The joint called ``name``; ``UrdfError`` listing the joints if there is none."""
        for joint in self.joints:
            if joint.name == name:
                return joint
        raise UrdfError(
            f"no joint named {name!r} in robot {self.name!r}; joints: {_listing(self.joint_names)}"
        )

    def parent_joint(self, link: str) -> UrdfJoint | None:
        """The joint whose child is ``link``, or ``None`` for the root link."""
        self._check_link(link)
        return next((joint for joint in self.joints if joint.child == link), None)

    def child_joints(self, link: str) -> tuple[UrdfJoint, ...]:
        """The joints whose parent is ``link``, in document order."""
        self._check_link(link)
        return tuple(joint for joint in self.joints if joint.parent == link)

    def ancestors(self, link: str) -> tuple[str, ...]:
        """The links from ``link``'s parent up to the root (excluding ``link``)."""
        return tuple(joint.parent for joint in self._joints_to_root(link))

    def descendants(self, link: str) -> tuple[str, ...]:
        """The links below ``link`` (excluding ``link``), depth first in document order."""
        found: list[str] = []
        stack = [joint.child for joint in reversed(self.child_joints(link))]
        while stack:
            current = stack.pop()
            found.append(current)
            stack.extend(joint.child for joint in reversed(self.child_joints(current)))
        return tuple(found)

    def _joints_to_root(self, link: str) -> Iterator[UrdfJoint]:
        """Yield the joints from ``link`` up to the root, the parent joint of ``link`` first."""
        joint = self.parent_joint(link)
        while joint is not None:
            yield joint
            joint = self.parent_joint(joint.parent)

    def _check_link(self, link: str, role: str = "link") -> None:
        """Raise ``UrdfError`` listing the known links if ``link`` is not one of them."""
        if link not in self.links:
            raise UrdfError(
                f"unknown {role} {link!r} in robot {self.name!r}; "
                f"known links: {_listing(self.links)}"
            )


def parse_urdf(source: str | os.PathLike[str]) -> UrdfModel:
    """Parse a URDF file or XML string into a checked [`UrdfModel`][].

    ``source`` is a path (``str`` or ``os.PathLike``) or the XML text itself (a ``str`` whose
    stripped text starts with ``<``). Raises [`UrdfError`][] (a ``ValueError``) naming the
    offending element for anything malformed or unsupported.
    """
    root = _read_xml(source)
    if root.tag != "robot":
        raise UrdfError(f"URDF root element must be <robot>, got <{root.tag}>")
    robot_name = root.get("name")
    if not robot_name:
        raise UrdfError("<robot> has no 'name' attribute")
    link_elements = root.findall("link")
    links = tuple(_parse_link(element) for element in link_elements)
    inertials = tuple(
        (name, inertial)
        for name, element in zip(links, link_elements, strict=True)
        if (inertial := _parse_inertial(element, f"link {name!r}")) is not None
    )
    joints = _without_unknown_masters(tuple(_parse_joint(e) for e in root.findall("joint")))
    return UrdfModel(name=robot_name, links=links, joints=joints, inertials=inertials)


FLOATING_BASE_LINK = "world"
"""The base link that ``from_urdf(..., floating_base=True)`` adds above the robot."""

FLOATING_BASE_JOINT = "root_joint"
"""The floating joint it adds (pinocchio's name for the free-flyer of ``buildModel``)."""


def with_floating_base(model: UrdfModel, base: str) -> UrdfModel:
    """``model`` below ``base`` with a ``floating`` joint ``FLOATING_BASE_JOINT`` from a new
    link ``FLOATING_BASE_LINK`` to ``base``."""
    model._check_link(base, "base link")
    for taken, what in ((FLOATING_BASE_LINK, "link"), (FLOATING_BASE_JOINT, "joint")):
        names = model.links if what == "link" else model.joint_names
        if taken in names:
            raise UrdfError(
                f"floating_base=True adds a {what} named {taken!r}, but robot {model.name!r} "
                f"already has one; load it without floating_base and pass base_pose=..."
            )
    keep = {base, *model.descendants(base)}
    joints = tuple(joint for joint in model.joints if joint.child in keep and joint.parent in keep)
    free = UrdfJoint(
        FLOATING_BASE_JOINT, "floating", FLOATING_BASE_LINK, base, (0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), -math.inf, math.inf,
    )  # fmt: skip
    links = (FLOATING_BASE_LINK, *(link for link in model.links if link in keep))
    return UrdfModel(name=model.name, links=links, joints=(free, *joints))


def chain_joints(
    model: UrdfModel, base: str | None = None, tip: str | None = None
) -> tuple[str, str, tuple[UrdfJoint, ...]]:
    """The joints on the path from ``base`` down to ``tip``, in order: ``(base, tip, joints)``.

    ``base`` defaults to the root link; ``tip`` to the single leaf below ``base`` (``UrdfError``
    listing the leaves if there are several). ``base`` must be ``tip`` or one of its ancestors;
    in a branching tree only the joints on the path are returned, fixed joints included.
    """
    base = model.root if base is None else base
    model._check_link(base, "base link")
    if tip is not None:
        model._check_link(tip, "tip link")
    else:
        tip = _single_leaf_below(model, base)
    path: list[UrdfJoint] = []
    link = tip
    while link != base:
        joint = model.parent_joint(link)
        if joint is None:
            hint = " (did you swap base and tip?)" if tip in model.ancestors(base) else ""
            raise UrdfError(
                f"base link {base!r} is not an ancestor of tip link {tip!r}{hint}; "
                f"ancestors of {tip!r}: {_listing(model.ancestors(tip))}"
            )
        path.append(joint)
        link = joint.parent
    return base, tip, tuple(reversed(path))


def _single_leaf_below(model: UrdfModel, base: str) -> str:
    """The only leaf link in the subtree of ``base``; ``UrdfError`` if there are several."""
    subtree = {base, *model.descendants(base)}
    leaves = tuple(leaf for leaf in model.leaves if leaf in subtree)
    if len(leaves) != 1:
        raise UrdfError(
            f"the tree below base link {base!r} has {len(leaves)} leaf links "
            f"{_listing(leaves)}; pass tip= to choose the end of the chain"
        )
    return leaves[0]


def _read_xml(source: str | os.PathLike[str]) -> ET.Element:
    """Parse ``source`` (XML text or a path to a file) into its root element."""
    text: str | bytes
    if isinstance(source, str) and source.strip().startswith("<"):
        # Strip leading white space: an XML declaration must open the document.
        text, where = source.lstrip(), "URDF string"
    elif isinstance(source, str | os.PathLike):
        path = os.fspath(source)
        if not os.path.isfile(path):
            raise UrdfError(f"URDF file not found: {path!r}")
        try:
            with open(path, "rb") as handle:
                data = handle.read()
        except OSError as error:
            raise UrdfError(f"cannot read URDF file {path!r}: {error}") from error
        text, where = data, f"URDF file {path!r}"
    else:
        raise TypeError(f"URDF source must be a path or an XML string, got {type(source).__name__}")
    try:
        return ET.fromstring(text)
    except ET.ParseError as error:
        raise UrdfError(f"{where} is not well-formed XML: {error}") from error


def _parse_link(element: ET.Element) -> str:
    """The name of a ``<link>`` element."""
    name = element.get("name")
    if not name:
        raise UrdfError("<link> element without a 'name' attribute")
    return name


_INERTIA_ATTRIBUTES = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def _parse_inertial(element: ET.Element, what: str) -> UrdfInertial | None:
    """The ``<inertial>`` of a ``<link>`` (``None`` if absent): ``<mass value>`` and all six
    ``<inertia>`` attributes are required, ``<origin>`` is optional (identity)."""
    inertial = _single_child(element, what, "inertial")
    if inertial is None:
        return None
    what = f"{what} <inertial>"
    mass_element = _single_child(inertial, what, "mass")
    if mass_element is None:
        raise UrdfError(f"{what} has no <mass value=...>")
    mass = _number(mass_element, what, "mass", "value")
    if mass < 0.0:
        raise UrdfError(f"{what}: <mass value={mass_element.get('value')!r}> must be >= 0")
    inertia_element = _single_child(inertial, what, "inertia")
    if inertia_element is None:
        raise UrdfError(f"{what} has no <inertia ixx=... ixy=... ixz=... iyy=... iyz=... izz=...>")
    ixx, ixy, ixz, iyy, iyz, izz = (
        _number(inertia_element, what, "inertia", name) for name in _INERTIA_ATTRIBUTES
    )
    for name, value in (("ixx", ixx), ("iyy", iyy), ("izz", izz)):
        if value < 0.0:
            raise UrdfError(f"{what}: <inertia {name}={value!r}> must be >= 0")
    origin = _single_child(inertial, what, "origin")
    return UrdfInertial(
        mass=mass,
        origin_xyz=_vec3(origin, what, "origin", "xyz", (0.0, 0.0, 0.0)),
        origin_rpy=_vec3(origin, what, "origin", "rpy", (0.0, 0.0, 0.0)),
        inertia=(ixx, ixy, ixz, iyy, iyz, izz),
    )


def _parse_joint(element: ET.Element) -> UrdfJoint:
    """Parse one ``<joint>`` element."""
    name = element.get("name")
    if not name:
        raise UrdfError("<joint> element without a 'name' attribute")
    what = f"joint {name!r}"
    joint_type = element.get("type")
    if not joint_type:
        raise UrdfError(f"{what} has no 'type' attribute")
    _check_joint_type(what, joint_type)
    origin = _single_child(element, what, "origin")
    origin_xyz = _vec3(origin, what, "origin", "xyz", (0.0, 0.0, 0.0))
    origin_rpy = _vec3(origin, what, "origin", "rpy", (0.0, 0.0, 0.0))
    axis = _parse_axis(element, what, joint_type)
    lower, upper = _parse_limits(element, what, joint_type)
    return UrdfJoint(
        name=name,
        type=joint_type,
        parent=_link_reference(element, what, "parent"),
        child=_link_reference(element, what, "child"),
        origin_xyz=origin_xyz,
        origin_rpy=origin_rpy,
        axis=axis,
        lower=lower,
        upper=upper,
        mimic=_parse_mimic(element, what, joint_type),
        velocity=_parse_velocity(element, what),
    )


def _check_joint_type(what: str, joint_type: str) -> None:
    """Raise ``UrdfError`` unless ``joint_type`` is one of [`SUPPORTED_JOINT_TYPES`][]."""
    if joint_type in URDF_JOINT_TYPES:
        return
    if joint_type in REFUSED_JOINT_TYPES:
        raise UrdfError(
            f"{what} has unsupported joint type {joint_type!r}: {REFUSED_JOINT_TYPES[joint_type]}"
            f"; supported: {_listing(SUPPORTED_JOINT_TYPES)}"
        )
    raise UrdfError(
        f"{what} has unknown joint type {joint_type!r}; "
        f"supported: {_listing(SUPPORTED_JOINT_TYPES)}"
    )


def _link_reference(element: ET.Element, what: str, tag: str) -> str:
    """The ``link`` attribute of the single ``<parent>`` or ``<child>`` of a joint."""
    reference = _single_child(element, what, tag)
    link = None if reference is None else reference.get("link")
    if not link:
        raise UrdfError(f"{what} has no <{tag} link=...>")
    return link


def _parse_axis(element: ET.Element, what: str, joint_type: str) -> Vec3:
    """The unit-normalised joint axis (``(1, 0, 0)`` when absent, and for fixed joints)."""
    axis = _vec3(_single_child(element, what, "axis"), what, "axis", "xyz", (1.0, 0.0, 0.0))
    if joint_type == "floating":
        return (0.0, 0.0, 1.0)  # a floating joint has no axis
    if joint_type == "planar":
        # The plane is the xy-plane of the joint frame, as in pinocchio (which ignores
        # <axis>): a missing axis means z; another explicit normal is refused, not ignored.
        if _single_child(element, what, "axis") is not None and not np.allclose(
            np.asarray(axis) / max(math.sqrt(sum(a * a for a in axis)), 1e-300),
            (0.0, 0.0, 1.0),
            atol=1e-12,
        ):
            raise UrdfError(
                f"{what} of type 'planar' has <axis xyz> {axis}: only the normal 0 0 1 is "
                "supported (the plane is the joint frame's xy-plane); rotate the joint's "
                "<origin> so that the plane normal is its z axis"
            )
        return (0.0, 0.0, 1.0)
    norm = math.sqrt(sum(component * component for component in axis))
    if norm <= _ZERO_AXIS_NORM:
        if not JOINT_TYPES[joint_type].moves:
            # Exporters write <axis xyz="0 0 0"/> on fixed joints, where an axis means nothing.
            return (1.0, 0.0, 0.0)
        raise UrdfError(f"{what}: <axis xyz> must be a non-zero vector, got {axis}")
    unit = np.asarray(axis, dtype=np.float64) / norm
    return (float(unit[0]), float(unit[1]), float(unit[2]))


def _parse_limits(element: ET.Element, what: str, joint_type: str) -> tuple[float, float]:
    """The ``(lower, upper)`` position limits of a joint of type ``joint_type``."""
    limit = _single_child(element, what, "limit")
    for attribute in ("effort", "velocity"):
        if limit is not None and limit.get(attribute) is not None:
            _number(limit, what, "limit", attribute)
    kind = JOINT_TYPES[joint_type]
    if not kind.scalar:  # fixed, or a multi-dof joint (positions unbounded)
        return (-math.inf, math.inf) if kind.moves else (0.0, 0.0)
    if not kind.limited:
        return kind.limits(0.0, 0.0)
    if limit is None:
        raise UrdfError(f"{what} of type {joint_type!r} needs a <limit lower=... upper=...>")
    # The URDF specification: lower and upper default to 0.
    lower = _number(limit, what, "limit", "lower", 0.0)
    upper = _number(limit, what, "limit", "upper", 0.0)
    if lower > upper:
        raise UrdfError(f"{what}: <limit lower> = {lower} is greater than <limit upper> = {upper}")
    return lower, upper


def _parse_velocity(element: ET.Element, what: str) -> float:
    """The ``<limit velocity>`` of a joint; ``inf`` when absent or not positive (exporters
    write ``velocity="0"`` for "unknown")."""
    limit = _single_child(element, what, "limit")
    if limit is None or limit.get("velocity") is None:
        return math.inf
    velocity = _number(limit, what, "limit", "velocity")
    return velocity if velocity > 0 else math.inf


def _parse_mimic(element: ET.Element, what: str, joint_type: str) -> Mimic | None:
    """The ``<mimic>`` of a joint, if any (multiplier and offset default to 1 and 0)."""
    mimic = _single_child(element, what, "mimic")
    if mimic is None:
        return None
    if not JOINT_TYPES[joint_type].moves:
        _warn(
            f"{what} of type {joint_type!r} has a <mimic joint={mimic.get('joint')!r}>; a joint "
            "that does not move mimics nothing, so the <mimic> is ignored (as urdfdom and "
            "pinocchio do)"
        )
        return None
    if not JOINT_TYPES[joint_type].scalar:
        raise UrdfError(
            f"{what} of type {joint_type!r} has a <mimic>: only 1-dof joints (revolute, "
            "continuous, prismatic) can mimic another joint"
        )
    master = mimic.get("joint")
    if not master:
        raise UrdfError(f"{what}: <mimic> has no 'joint' attribute (the joint it mimics)")
    return Mimic(
        master,
        _number(mimic, what, "mimic", "multiplier", 1.0),
        _number(mimic, what, "mimic", "offset", 0.0),
    )


def _warn(message: str) -> None:
    """A [`UrdfWarning`][] attributed to the first caller outside ``geosem_jax``."""
    level, frame = 2, sys._getframe(1)
    while frame.f_back is not None and frame.f_globals.get("__name__", "").startswith("geosem_jax"):
        frame, level = frame.f_back, level + 1
    warnings.warn(message, UrdfWarning, stacklevel=level)


def _without_unknown_masters(joints: tuple[UrdfJoint, ...]) -> tuple[UrdfJoint, ...]:
    """``joints`` with each ``<mimic>`` that names no joint of the robot dropped (with a
    [`UrdfWarning`][]): that joint is then independent, as in pinocchio's default loader."""
    names = {joint.name for joint in joints}
    kept = []
    for joint in joints:
        if joint.mimic is not None and joint.mimic.joint not in names:
            _warn(
                f"joint {joint.name!r}: <mimic joint={joint.mimic.joint!r}> names no joint of "
                "the robot; the <mimic> is ignored and the joint is an independent degree of "
                "freedom (as pinocchio's default loader treats it)"
            )
            joint = dataclasses.replace(joint, mimic=None)
        kept.append(joint)
    return tuple(kept)


def _code_points(name: str) -> str:
    return " ".join(f"U+{ord(c):04X}" for c in name)


def _check_normalised_names(what: str, names: tuple[str, ...]) -> None:
    """Raise ``UrdfError`` where two distinct names are one label after Unicode NFC
    normalisation (issue 28.10: labels are compared in NFC, so ``"é"`` and ``"e\u0301"``
    would be one frame, and a target on the second would solve the first)."""
    seen: dict[str, str] = {}
    for name in names:
        key = unicodedata.normalize("NFC", name)
        other = seen.setdefault(key, name)
        if other != name:
            raise UrdfError(
                f"{what}s {other!r} ({_code_points(other)}) and {name!r} ({_code_points(name)}) "
                f"differ in the URDF but are the same label after Unicode NFC normalisation "
                f"(the library compares labels in NFC); rename one of them"
            )


def _mimic_range(joint: UrdfJoint) -> None:
    """Raise ``UrdfError`` for a mimic multiplier or offset beyond float32's range (issue
    28.11: ``multiplier="1e300"`` made float32 forward kinematics NaN even at ``q = 0``)."""
    assert joint.mimic is not None
    limit = float(np.finfo(np.float32).max) / 4
    for attribute in ("multiplier", "offset"):
        value = getattr(joint.mimic, attribute)
        if abs(value) > limit:
            raise UrdfError(
                f"joint {joint.name!r}: <mimic {attribute}={value!r}> is beyond the float32 "
                f"range of the kinematics (|{attribute}| <= {limit:.3g}); a joint value "
                "multiplier * q + offset that large has no meaningful angle or position"
            )


def _check_mimic(joints: tuple[UrdfJoint, ...]) -> None:
    """Raise ``UrdfError`` unless every mimic joint's master is a moving, non-mimic joint."""
    by_name = {joint.name: joint for joint in joints}
    for joint in joints:
        if joint.mimic is None:
            continue
        _mimic_range(joint)
        master = by_name.get(joint.mimic.joint)
        what = f"joint {joint.name!r}: <mimic joint={joint.mimic.joint!r}>"
        if master is None:
            raise UrdfError(f"{what} names an unknown joint; joints: {_listing(by_name)}")
        if master is joint:
            raise UrdfError(f"{what}: a joint cannot mimic itself")
        if not master.kind.scalar:
            raise UrdfError(
                f"{what}: the master is a {master.type!r} joint; it must be a 1-dof moving "
                f"joint ({_listing(t for t, k in JOINT_TYPES.items() if k.scalar)})"
            )
        if master.mimic is not None:
            cycle = " (a cycle)" if master.mimic.joint == joint.name else ""
            raise UrdfError(
                f"{what}: the master itself mimics {master.mimic.joint!r}{cycle}; mimic the "
                "independent joint directly"
            )


def _single_child(element: ET.Element, what: str, tag: str) -> ET.Element | None:
    """The ``<tag>`` child of ``element``, ``None`` if absent; ``UrdfError`` if repeated."""
    found = element.findall(tag)
    if len(found) > 1:
        raise UrdfError(f"{what} has {len(found)} <{tag}> elements, expected at most one")
    return found[0] if found else None


def _vec3(element: ET.Element | None, what: str, tag: str, attribute: str, default: Vec3) -> Vec3:
    """Three finite numbers from ``<tag attribute="x y z">``, or ``default`` if absent."""
    text = None if element is None else element.get(attribute)
    if text is None:
        return default
    words = text.split()
    if len(words) != 3:
        raise UrdfError(
            f"{what}: <{tag} {attribute}={text!r}> must hold 3 numbers, got {len(words)}"
        )
    x, y, z = (_finite(word, what, tag, attribute, text) for word in words)
    return (x, y, z)


def _number(
    element: ET.Element, what: str, tag: str, attribute: str, default: float | None = None
) -> float:
    """One finite number from ``<tag attribute="x">`` (``default`` if absent and given);
    ``UrdfError`` if missing without a default, or malformed."""
    text = element.get(attribute)
    if text is None:
        if default is not None:
            return default
        raise UrdfError(f"{what}: <{tag}> has no {attribute!r} attribute")
    return _finite(text.strip(), what, tag, attribute, text)


def _finite(word: str, what: str, tag: str, attribute: str, text: str) -> float:
    """``float(word)``, or ``UrdfError`` naming the element if it is not a finite number."""
    try:
        value = float(word)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise UrdfError(f"{what}: <{tag} {attribute}={text!r}>: {word!r} is not a finite number")
    return value


def _check_tree(links: tuple[str, ...], joints: tuple[UrdfJoint, ...]) -> None:
    """Raise ``UrdfError`` unless ``links`` and ``joints`` form exactly one tree."""
    if not links:
        raise UrdfError("the robot declares no <link>")
    _check_unique("link", links)
    _check_unique("joint", tuple(joint.name for joint in joints))
    declared = set(links)
    parent_of: dict[str, str] = {}
    for joint in joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in declared:
                raise UrdfError(
                    f"joint {joint.name!r}: {role} link {link!r} is not declared as a <link>"
                )
        if joint.child in parent_of:
            raise UrdfError(
                f"link {joint.child!r} has two parent joints: "
                f"{parent_of[joint.child]!r} and {joint.name!r}"
            )
        parent_of[joint.child] = joint.name
    _check_acyclic(joints)
    roots = tuple(link for link in links if link not in parent_of)
    if len(roots) != 1:
        raise UrdfError(
            f"the links must form one tree, but {len(roots)} links have no parent joint: "
            f"{_listing(roots)}"
        )


def _check_unique(kind: str, names: tuple[str, ...]) -> None:
    """Raise ``UrdfError`` naming the first name that occurs twice."""
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise UrdfError(f"duplicate {kind} name {name!r}")
        seen.add(name)


def _check_acyclic(joints: tuple[UrdfJoint, ...]) -> None:
    """Raise ``UrdfError`` naming the joints of a cycle (each link has at most one parent)."""
    parent_joint = {joint.child: joint for joint in joints}
    acyclic: set[str] = set()  # links known to lead up to a root
    for start in parent_joint:
        walk: list[str] = []
        link = start
        while link in parent_joint and link not in acyclic:
            if link in walk:
                cycle = walk[walk.index(link) :]
                names = [parent_joint[member].name for member in cycle]
                raise UrdfError(
                    f"the joints {_listing(names)} form a cycle through links {_listing(cycle)}"
                )
            walk.append(link)
            link = parent_joint[link].parent
        acyclic.update(walk)


def _listing(names: Iterable[str]) -> str:
    """``['a', 'b']``-style listing of names for error messages."""
    return "[" + ", ".join(repr(name) for name in names) + "]"
