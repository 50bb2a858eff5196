"""pinocchio ``SE3``, ``Motion``, ``Force`` and ``XYZQUAT`` vectors <-> coordinates/relations.

Conventions: pinocchio's ``SE3`` is the homogeneous matrix ``oMi`` with ``p_o = M * p_i``,
the same as ours (``Pose((i,[i])|I,(o,[o])|O,[o])`` holds ``oMi``). ``Motion.vector`` is
``(v, omega)`` and ``Force.vector`` ``(f, tau)``, the order of our Twist and Wrench 6-vectors.
``XYZQUAT`` is ``(x, y, z, qx, qy, qz, qw)``: translation first, quaternion *scalar last*.
A single pinocchio object gives unbatched coordinates; a sequence of them (a
``StdVec_SE3`` such as ``data.oMi``, a list) or an ``XYZQUAT`` array ``(*batch, 7)`` a batch.
pinocchio is imported only inside these functions.
"""

from collections.abc import Sequence
from typing import Any

import jax.numpy as jnp
import numpy as np

from geosem_jax._relations import Pose, Relation, Twist, Wrench
from geosem_jax._se3 import SE3
from geosem_jax.interop._common import (
    conversion_error,
    float_array,
    native_coordinates,
    relation_or_coordinates,
)

_KINDS = ("SE3", "XYZQUAT", "Motion", "Force")


def _kind_of(obj: Any, pin: Any) -> str:
    for kind in ("SE3", "Motion", "Force"):
        if isinstance(obj, getattr(pin, kind)):
            return kind
    raise TypeError(
        "from_pinocchio takes a pin.SE3, pin.Motion, pin.Force, a sequence of one of them or "
        f"an XYZQUAT array (*batch, 7), got {type(obj).__name__}"
    )


def from_pinocchio(obj: Any, semantics: Any = None) -> Any:
    """Coordinates (or, with ``semantics``, the relation) of a pinocchio object.

    - ``pin.SE3`` -> ``SE3`` (Pose): ``from_pinocchio(M).as_matrix() == M.homogeneous``;
    - an ``XYZQUAT`` array ``(*batch, 7)`` -> ``SE3`` (Pose), ``== pin.XYZQUATToSE3``;
    - ``pin.Motion`` -> ``(6,)`` array ``(v, omega)`` (Twist): ``== M.vector``;
    - ``pin.Force`` -> ``(6,)`` array ``(f, tau)`` (Wrench): ``== F.vector``;
    - a non-empty sequence of one of these types -> the batch ``(n, ...)``.

    A quaternion whose norm is not 1 (within the ``SO3`` tolerance) raises ``ValueError``.
    """
    import pinocchio as pin

    if isinstance(obj, np.ndarray):
        xyzquat = float_array(obj, "XYZQUAT vector", (7,))
        xyzw = xyzquat[..., 3:]
        wxyz = np.concatenate([xyzw[..., 3:], xyzw[..., :3]], axis=-1)
        try:
            se3 = SE3.from_quaternion_wxyz(
                jnp.asarray(wxyz), translation=jnp.asarray(xyzquat[..., :3])
            )
        except ValueError as error:
            raise conversion_error(error, "XYZQUAT vector") from None
        return relation_or_coordinates(se3, semantics, Pose, "XYZQUAT vector")
    single = not (isinstance(obj, Sequence) or type(obj).__name__.startswith("StdVec_"))
    if not single:
        items = list(obj)
        if not items:
            raise ValueError("from_pinocchio got an empty sequence; a batch needs one element")
        kind = _kind_of(items[0], pin)
        for i, item in enumerate(items):
            if _kind_of(item, pin) != kind:
                raise TypeError(
                    f"from_pinocchio: element {i} of the sequence is a {type(item).__name__}, "
                    f"element 0 a pin.{kind}; a batch holds one type"
                )
    else:
        kind = _kind_of(obj, pin)
        items = [obj]
    if kind == "SE3":
        matrices = np.stack([np.asarray(m.homogeneous) for m in items])
        coordinates: Any = SE3.from_matrix(jnp.asarray(matrices[0] if single else matrices))
        relation: type[Relation] = Pose
    else:
        vectors = np.stack([np.asarray(m.vector) for m in items])
        coordinates = jnp.asarray(vectors[0] if single else vectors)
        relation = Twist if kind == "Motion" else Wrench
    return relation_or_coordinates(coordinates, semantics, relation, f"pin.{kind}")


def to_pinocchio(x: Any, *, as_: str | None = None) -> Any:
    """The pinocchio object of coordinates or a relation; ``as_`` picks the type.

    ``as_`` is one of ``"SE3"`` (default for an ``SE3``/Pose), ``"XYZQUAT"`` (a NumPy array
    ``(*batch, 7)``), ``"Motion"`` (default for a Twist) or ``"Force"`` (default for a
    Wrench); a bare ``(*batch, 6)`` array needs ``as_="Motion"`` or ``"Force"``. A batch gives
    a list of pinocchio objects (of ``batch_axes[0]`` elements; one batch axis), except
    ``XYZQUAT``, which keeps every batch axis.
    """
    import pinocchio as pin

    if as_ is not None and as_ not in _KINDS:
        raise ValueError(f"to_pinocchio: as_ must be one of {_KINDS}, got {as_!r}")
    coordinates = native_coordinates(x)
    default = {Pose: "SE3", Twist: "Motion", Wrench: "Force"}.get(type(x))
    if isinstance(coordinates, SE3):
        kind = as_ or "SE3"
        if kind not in ("SE3", "XYZQUAT"):
            raise TypeError(f"to_pinocchio: an SE3 converts to pin.SE3 or XYZQUAT, not {kind}")
        parameters = np.asarray(coordinates.parameters(), dtype=np.float64)
        if kind == "XYZQUAT":
            wxyz, xyz = parameters[..., :4], parameters[..., 4:]
            return np.concatenate([xyz, wxyz[..., 1:], wxyz[..., :1]], axis=-1)
        matrices = np.asarray(coordinates.as_matrix(), dtype=np.float64)
        return _per_element(matrices, 2, lambda m: pin.SE3(m))
    if isinstance(x, Relation) and default is None:
        raise TypeError(
            f"to_pinocchio converts a Pose, Twist or Wrench (or their coordinates), "
            f"got a {type(x).__name__}"
        )
    kind = as_ or default or ""
    if kind not in ("Motion", "Force"):
        raise TypeError(
            "to_pinocchio: a (*batch, 6) array is a pin.Motion (v, omega) or a pin.Force "
            "(f, tau); say which with as_='Motion' or as_='Force'"
            if not kind
            else f"to_pinocchio: 6-vectors convert to pin.Motion or pin.Force, not {kind}"
        )
    if default is not None and kind != default:
        raise TypeError(f"to_pinocchio: a {type(x).__name__} is a pin.{default}, not a pin.{kind}")
    vectors = float_array(coordinates, f"pin.{kind} coordinates", (6,))
    make = pin.Motion if kind == "Motion" else pin.Force
    return _per_element(vectors, 1, lambda v: make(v))


def _per_element(array: np.ndarray, element_ndim: int, make: Any) -> Any:
    batch = array.shape[: array.ndim - element_ndim]
    if not batch:
        return make(array)
    if len(batch) > 1:
        raise ValueError(
            f"to_pinocchio gives a list for one batch axis, got batch axes {batch}; reshape "
            "first, or take as_='XYZQUAT' for poses"
        )
    return [make(a) for a in array]
