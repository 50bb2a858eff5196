"""The ``<collision>`` elements of a URDF as primitives placed on their links.

Primitives map one to one (``<box size>`` to [`Box`][] with half the sides, ``<sphere>``,
``<capsule>``), a ``<cylinder radius length>`` becomes the [`Capsule`][] of the same radius
and segment length (it contains the cylinder and is ``radius`` longer at each end: the usual
robot-collision choice, PyRoki's and cuRobo's), and a ``<mesh>`` becomes the smallest of a
few bounding capsules of its vertices (read with ``trimesh``; see [`bounding_capsule`][]).
"""

import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from geosem_jax.collision._shapes import Box, Capsule, Shape, Sphere
from geosem_jax.kinematics._urdf import _read_xml

__all__ = ["UrdfCollision", "bounding_capsule", "read_collisions", "resolve_mesh"]


@dataclass(frozen=True)
class UrdfCollision:
    """One collision shape: its link, shape and 4x4 pose ``T_link_shape``."""

    link: str
    shape: Shape
    transform: np.ndarray


def _floats(text: str | None, count: int, what: str, default: Sequence[float]) -> np.ndarray:
    if text is None:
        return np.asarray(default, float)
    try:
        values = np.array([float(word) for word in text.split()], float)
    except ValueError:
        raise ValueError(f"{what}: expected {count} numbers, got {text!r}") from None
    if values.shape != (count,) or not np.all(np.isfinite(values)):
        raise ValueError(f"{what}: expected {count} finite numbers, got {text!r}")
    return values


def _number(element: ET.Element, attribute: str, what: str) -> float:
    text = element.get(attribute)
    if text is None:
        raise ValueError(f"{what}: <{element.tag}> has no {attribute!r} attribute")
    return float(_floats(text, 1, f"{what} <{element.tag} {attribute}>", ())[0])


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF's ``rpy``: ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    cr, cp, cy = np.cos(rpy)
    sr, sp, sy = np.sin(rpy)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _origin(element: ET.Element | None, what: str) -> np.ndarray:
    transform = np.eye(4)
    if element is not None:
        xyz = _floats(element.get("xyz"), 3, f"{what} <origin xyz>", (0, 0, 0))
        rpy = _floats(element.get("rpy"), 3, f"{what} <origin rpy>", (0, 0, 0))
        transform[:3, :3] = _rpy_matrix(rpy)
        transform[:3, 3] = xyz
    return transform


def resolve_mesh(filename: str, urdf_dir: str | None, package_dirs: Sequence[str]) -> str:
    """The file a URDF mesh ``filename`` names: ``package://pkg/rest`` is looked up as
    ``dir/pkg/rest`` in each of ``package_dirs``, then in the URDF's directory and each of
    its parents (as pinocchio does); ``file://`` and plain paths are taken relative to the
    URDF's directory. ``ValueError`` naming the mesh and the places tried if none exists."""
    tried = []
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        roots = list(package_dirs)
        if urdf_dir is not None:
            here = os.path.abspath(urdf_dir)
            while True:
                roots.append(here)
                parent = os.path.dirname(here)
                if parent == here:
                    break
                here = parent
        candidates = [os.path.join(root, rest) for root in roots]
        package = rest.split("/", 1)
        if len(package) == 2 and urdf_dir is not None:
            # next to the URDF: the path inside the package, from the URDF's package root
            candidates += [os.path.join(root, package[1]) for root in roots[len(package_dirs) :]]
    else:
        path = filename[len("file://") :] if filename.startswith("file://") else filename
        candidates = [
            path if os.path.isabs(path) or urdf_dir is None else os.path.join(urdf_dir, path)
        ]
    for candidate in candidates:
        tried.append(candidate)
        if os.path.isfile(candidate):
            return candidate
    shown = ", ".join(repr(c) for c in tried[:6]) + (" ..." if len(tried) > 6 else "")
    raise ValueError(
        f"collision mesh {filename!r} not found (tried {shown}); pass package_dirs=[...] "
        f"holding the package"
    )


def bounding_capsule(vertices: np.ndarray) -> tuple[Capsule, np.ndarray]:
    """A capsule containing every vertex ``(n, 3)`` and its 4x4 pose in the vertices' frame.

    For each candidate axis (the three principal axes of the vertices and the three axes of
    their frame), the axis passes through the centre of the vertices' bounding box across it;
    the radius is the largest distance of a vertex from the axis, and the segment is the
    shortest along the axis whose hemispherical ends still hold every vertex
    (``lo = min_i s_i + sqrt(r^2 - rho_i^2)``, ``hi = max_i s_i - sqrt(r^2 - rho_i^2)``). The
    capsule of least volume is returned. Every vertex lies inside it (up to rounding).
    """
    v = np.asarray(vertices, float)
    if v.ndim != 2 or v.shape[1] != 3 or len(v) == 0:
        raise ValueError(f"bounding_capsule: vertices must be (n, 3), got shape {v.shape}")
    centred = v - v.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    candidates = list(vt) + list(np.eye(3))
    best: tuple[float, Capsule, np.ndarray] | None = None
    for axis in candidates:
        axis = axis / np.linalg.norm(axis)
        helper = np.array([1.0, 0, 0]) if abs(axis[0]) < 0.9 else np.array([0, 1.0, 0])
        u = np.cross(axis, helper)
        u /= np.linalg.norm(u)
        w = np.cross(axis, u)
        pu, pw, s = v @ u, v @ w, v @ axis
        cu = 0.5 * (pu.min() + pu.max())
        cw = 0.5 * (pw.min() + pw.max())
        rho = np.hypot(pu - cu, pw - cw)
        radius = max(float(rho.max()), 1e-6)
        slack = np.sqrt(np.maximum(radius**2 - rho**2, 0.0))
        lo = float(np.min(s + slack))
        hi = float(np.max(s - slack))
        if hi < lo:  # all vertices fit one sphere of that radius around the axis
            mid = 0.5 * (lo + hi)
            centre = cu * u + cw * w + mid * axis
            radius = max(radius, float(np.max(np.linalg.norm(v - centre, axis=1))))
            lo = hi = mid
        length = hi - lo
        volume = np.pi * radius**2 * length + 4.0 / 3.0 * np.pi * radius**3
        centre = cu * u + cw * w + 0.5 * (lo + hi) * axis
        transform = np.eye(4)
        transform[:3, :3] = np.stack([u, w, axis], axis=1)
        transform[:3, 3] = centre
        # a tiny outward margin so rounding never leaves a vertex outside
        capsule = Capsule(radius * (1 + 1e-9) + 1e-9, length)
        if best is None or volume < best[0]:
            best = (volume, capsule, transform)
    assert best is not None
    return best[1], best[2]


def _mesh_capsule(
    geometry: ET.Element, what: str, urdf_dir: str | None, package_dirs: Sequence[str]
) -> tuple[Capsule, np.ndarray]:
    filename = geometry.get("filename")
    if not filename:
        raise ValueError(f"{what}: <mesh> has no 'filename'")
    try:
        import trimesh
    except ImportError:
        raise ValueError(
            f"{what}: the collision mesh {filename!r} needs trimesh (pip install trimesh) to "
            f"compute its bounding capsule"
        ) from None
    path = resolve_mesh(filename, urdf_dir, package_dirs)
    try:
        mesh: Any = trimesh.load(path, force="mesh")
        vertices = np.asarray(mesh.vertices, float)
    except Exception as error:
        raise ValueError(f"{what}: cannot read the collision mesh {filename!r}: {error}") from None
    scale = _floats(geometry.get("scale"), 3, f"{what} <mesh scale>", (1, 1, 1))
    return bounding_capsule(vertices * scale)


def read_collisions(
    source: str | os.PathLike[str], links: Sequence[str], package_dirs: Sequence[str] = ()
) -> list[UrdfCollision]:
    """The collision shapes of ``links`` in the URDF ``source`` (path or XML text), in link
    order then document order."""
    root = _read_xml(source)
    urdf_dir = None
    if not (isinstance(source, str) and source.strip().startswith("<")):
        urdf_dir = os.path.dirname(os.path.abspath(os.fspath(source)))
    by_link: dict[str, list[UrdfCollision]] = {}
    for link_element in root.findall("link"):
        link = link_element.get("name", "")
        found = by_link.setdefault(link, [])
        for k, collision in enumerate(link_element.findall("collision")):
            what = f"link {link!r} <collision> {k}"
            origin = _origin(collision.find("origin"), what)
            geometry = collision.find("geometry")
            children = list(geometry) if geometry is not None else []
            if len(children) != 1:
                raise ValueError(f"{what}: <geometry> must hold exactly one shape element")
            shape_element = children[0]
            tag = shape_element.tag
            local = np.eye(4)
            shape: Shape
            if tag == "box":
                size = _floats(shape_element.get("size"), 3, f"{what} <box size>", ())
                shape = Box(tuple(0.5 * size))
            elif tag == "sphere":
                shape = Sphere(_number(shape_element, "radius", what))
            elif tag in ("cylinder", "capsule"):
                shape = Capsule(
                    _number(shape_element, "radius", what), _number(shape_element, "length", what)
                )
            elif tag == "mesh":
                shape, local = _mesh_capsule(shape_element, what, urdf_dir, package_dirs)
            else:
                raise ValueError(f"{what}: unknown collision geometry <{tag}>")
            found.append(UrdfCollision(link, shape, origin @ local))
    return [item for link in links for item in by_link.get(link, [])]


def read_disabled_pairs(source: str | os.PathLike[str]) -> list[tuple[str, str]]:
    """The ``<disable_collisions link1 link2>`` pairs of an SRDF (path or XML text)."""
    root = _read_xml(source)
    pairs = []
    for element in root.iter("disable_collisions"):
        a, b = element.get("link1"), element.get("link2")
        if not a or not b:
            raise ValueError("SRDF <disable_collisions> needs both 'link1' and 'link2'")
        pairs.append((a, b))
    return pairs
