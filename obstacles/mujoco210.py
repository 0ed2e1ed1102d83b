"""MuJoCo 2.1.0's capsule masses and inertias, for the application's tasks.

The GECCO 2025 runs (gegelati-apps) ran MuJoCo 2.1.0, whose model compiler approximated a
capsule's mass and inertia by a cylinder of the capsule's radius and of half-length
``h + r/2`` (its cylindrical middle, extended by half the radius at each end). MuJoCo 2.1.1
made them exact ("Simulation of a model with automatically-computed capsule inertias will be
numerically different", its changelog). Every body of the Half Cheetah, Hopper, Walker2d and
Humanoid is made of capsules, so the bodies the authors' agents were trained on are not the
bodies a current MuJoCo compiles from the same file: their agents score 0.87 of their logs in
MuJoCo 4 on the Half Cheetah and 0.98 with these inertias (docs/gegelati.md). The EuroGP 2026
obstacle runs (gegelati-apps' obs-tests branch) link the same MuJoCo 2.1.0 library.

The application's tasks (``matpg.envs.gegelati_app``) and the obstacle Half Cheetah
(``obstacles.model.build_xml``) take the choice as ``capsule_inertia``.

:func:`capsule_mass_properties` compiles a model file as 2.1.0 would have for the masses:
each capsule that gets its inertia from its shape is given a collision-free cylinder of that
size in its place (same density, or same explicit mass), and the capsule itself no mass.
The compiler then sums the bodies' inertias and applies ``settotalmass`` after, as 2.1.0's
did. :func:`use_mujoco210_capsules` writes the result into a model compiled from the same
file and recomputes the constants derived from masses (``mj_setConst``). Nothing else in the
model changes, bit for bit.
"""

from __future__ import annotations

import math
import warnings

import mujoco
import numpy as np

CAPSULE_INERTIA = ("exact", "mujoco210")
"""Values of the application's tasks' ``capsule_inertia`` argument: ``exact`` (MuJoCo 2.1.1
and later, the default) or ``mujoco210`` (the cylinder approximation the runs had)."""

FIELDS = ("body_mass", "body_inertia", "body_ipos", "body_iquat")
"""The model fields the approximation changes (besides those ``mj_setConst`` derives)."""


def capsule_mass_properties(xml_path: str) -> dict[str, np.ndarray]:
    """The :data:`FIELDS` of the model file ``xml_path`` as MuJoCo 2.1.0 compiled them:
    ``body_mass (nbody,)``, ``body_inertia (nbody, 3)``, ``body_ipos (nbody, 3)`` and
    ``body_iquat (nbody, 4)``, float64."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # settotalmass is deprecated in MuJoCo 4
        return _properties(mujoco.MjSpec.from_file(str(xml_path)))


def capsule_mass_properties_of_text(xml: str) -> dict[str, np.ndarray]:
    """:func:`capsule_mass_properties` of a model given as MJCF text."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return _properties(mujoco.MjSpec.from_string(xml))


def _properties(spec: mujoco.MjSpec) -> dict[str, np.ndarray]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        geoms = spec.worldbody.find_all(mujoco.mjtObj.mjOBJ_GEOM)
        for i, g in enumerate(geoms):
            if not g.name:
                g.name = f"_matpg_geom{i}"
        sizes = spec.compile()
        for g in geoms:
            if (g.type != mujoco.mjtGeom.mjGEOM_CAPSULE
                    or g.typeinertia != mujoco.mjtGeomInertia.mjINERTIA_VOLUME):
                continue
            gid = mujoco.mj_name2id(sizes, mujoco.mjtObj.mjOBJ_GEOM, g.name)
            r, h = sizes.geom_size[gid, 0], sizes.geom_size[gid, 1]
            cylinder = g.parent.add_geom(
                name=f"{g.name}_mujoco210", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                pos=sizes.geom_pos[gid].copy(), quat=sizes.geom_quat[gid].copy(),
                size=[r, h + r / 2, 0], density=g.density, contype=0, conaffinity=0,
                group=5)
            if not math.isnan(g.mass):
                cylinder.mass = g.mass
                g.mass = 0.0
            g.density = 0.0
        model = spec.compile()
    return {f: getattr(model, f).copy() for f in FIELDS}


def use_mujoco210_capsules(model: mujoco.MjModel, xml_path: str) -> None:
    """Give ``model`` (compiled from ``xml_path``) MuJoCo 2.1.0's capsule masses and
    inertias, in place, and recompute what depends on them (``mj_setConst``)."""
    for f, v in capsule_mass_properties(xml_path).items():
        getattr(model, f)[:] = v
    mujoco.mj_setConst(model, mujoco.MjData(model))


def check_capsule_inertia(value: object) -> str:
    """``value`` if it is one of :data:`CAPSULE_INERTIA`.

    Raises:
        ValueError: anything else, in one line.
    """
    if value not in CAPSULE_INERTIA:
        raise ValueError(f"capsule_inertia: expected one of {', '.join(CAPSULE_INERTIA)}, "
                         f"found {value!r}")
    return str(value)


__all__ = ["CAPSULE_INERTIA", "FIELDS", "capsule_mass_properties",
           "capsule_mass_properties_of_text", "check_capsule_inertia", "use_mujoco210_capsules"]
