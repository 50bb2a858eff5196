"""The solvers on configuration spaces that are not Rⁿ: what they accept today.

Both IK solvers iterate on ``q`` as a vector of independent numbers (steps ``q - dq``, box
limits, uniform restarts). A tree with ``spherical``, ``floating`` or ``planar`` joints (a
quaternion, or a planar angle with its positions) needs steps in the tangent space through
``tree.integrate`` instead; until the solvers take them, such a tree is refused by name here,
before any numeric work, rather than solved on the wrong manifold.
"""

from typing import Any

__all__ = ["check_vector_space"]

NOT_RN = ("spherical", "floating", "planar")


def check_vector_space(model: Any) -> None:
    """``ValueError`` naming the joints of ``model`` whose configuration is not a number."""
    types = getattr(model, "joint_types", ())
    names = getattr(model, "joint_names", ())
    found = [f"{n!r} ({t})" for n, t in zip(names, types, strict=False) if t in NOT_RN]
    if found:
        raise ValueError(
            f"IK on joints whose configuration is not a number is not supported yet: "
            f"{', '.join(found)}; solve for the other joints of a tree loaded without them "
            "(e.g. base= below a floating base) and give the base's pose as base_pose=..."
        )
