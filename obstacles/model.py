"""Build the MuJoCo model of the benchmark from the obstacle catalogue.

The model is the Gymnasium Half Cheetah (same bodies, joints, actuators and contact
parameters as ``reference/half_cheetah_obstacles.xml``) without a floor plane, plus each
catalogue obstacle's parts and ground pieces (a static body per obstacle, or geoms of the
world body; see Speed below) and the flat ground of obstacle-free episodes. The model never
changes during an episode: an obstacle is activated by writing its position (its body's
``body_pos``, or its geoms' ``geom_pos`` when they belong to the world body; see
:func:`obstacles.task.place_obstacles`); the others stay at their parking spots, which are
their positions in the compiled model.

Mass. The reference XML uses ``settotalmass="14"``, deprecated in MuJoCo 4. That option
scaled every body, including the 0.017 kg of obstacle geoms, so that the whole model weighs
14 kg: the cheetah itself weighs slightly less (13.989 kg). :func:`build_xml` writes the
resulting masses explicitly (an ``<inertial>`` per cheetah body, scaled part masses), so the
cheetah's masses and inertias equal the reference's bit for bit, and the model with all five
obstacles as static bodies again weighs 14 kg (as world geoms, the parts weigh nothing: the
world body has no mass, and static parts never move, so masses do not enter the dynamics).

Speed (``optimise=True``, the default; same dynamics as ``optimise=False``):

* the model holds only the obstacles of the episode list (every static body and geom costs
  kinematics and bounding-box work at each substep, even parked);
* obstacle geoms have ``contype=0, conaffinity=1``: they still collide with the cheetah
  (``contype=1, conaffinity=0``) but static pairs are never even proposed;
* parked obstacles sit 1 km apart (``x = -1000 (slot + 1)``) instead of all at ``x = -100``,
  so the broad phase never pairs their bounding boxes with each other or with the cheetah;
* without the floor plane (the ``reference`` and ``merged`` grounds), the obstacles' parts
  are geoms of the world body instead of static bodies (``bodies=False``): a static body
  costs kinematics, ``mj_comPos`` and ``mj_rne`` work at every substep, a world geom only its
  pose. An obstacle then moves through ``geom_pos``, and the world body's bounding-volume
  tree (``bvh_aabb``, computed at compile time for the parked layout) is recomputed with it
  (:meth:`Layout.place`). Trajectories are the same bits as with bodies. With the floor
  plane, bodies stay: the world body is paired with every body at every substep, while a
  static body whose ground is switched off is left out by the broad phase, which is worth
  more there (see the README's Performance section).

``optimise=False`` reproduces the reference's layout (all obstacles, collision masks, common
parking spot, static bodies), for tests that check that the optimisation does not change
trajectories.
The ground stays boxes (the reference's). ``build_xml(..., floor=True)`` adds one more
static body, ``floor``: an invisible plane at the ground surface that collides with nothing
as compiled; ``ground="plane"`` switches it on where the boxes within the cheetah's reach
are exactly flat, and the obstacle's geoms off (:mod:`obstacles.floor`). With it,
:func:`open_ground_xml` is the cheetah and that plane alone, where the batched engine steps
simulations on open ground.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Sequence
from importlib import resources
from pathlib import Path

import mujoco

from obstacles.catalogue import (
    CATALOGUE,
    DEFAULT_FRICTION,
    FLAT_GROUND,
    GROUND_Z,
    Obstacle,
    Part,
)
from obstacles.mujoco210 import FIELDS, capsule_mass_properties_of_text, check_capsule_inertia

__all__ = [
    "ASSET_NAME",
    "CHEETAH_BODIES",
    "FLOOR_BODY",
    "REFERENCE_STATIC_MASS",
    "TOTAL_MASS",
    "asset_path",
    "body_name",
    "build_xml",
    "cheetah_mass_scale",
    "open_ground_xml",
    "write_asset",
]

ASSET_NAME = "half_cheetah_obstacles.xml"
TOTAL_MASS = 14.0
"""The reference's ``settotalmass``."""
REFERENCE_STATIC_MASS = 0.017
"""Mass (kg, unscaled) of the reference XML's obstacle geoms, included by its ``settotalmass``."""
CHEETAH_BODIES = ("torso", "bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot")
FLAT_BODY = "flat_ground"
FLOOR_BODY = "floor"
PARKING_SPACING = 1000.0
REFERENCE_PARKING = (-100.0, 0.0, 0.0)

# The cheetah, as in the reference XML (and Gymnasium's half_cheetah.xml); build_xml adds each
# body's <inertial>.
_CHEETAH = """\
    <body name="torso" pos="0 0 .7">
      <camera name="track" mode="trackcom" pos="0 -5 0.25" xyaxes="1 0 0 0 0 1"/>
      <joint armature="0" axis="1 0 0" damping="0" limited="false" name="rootx" pos="0 0 0" stiffness="0" type="slide"/>
      <joint armature="0" axis="0 0 1" damping="0" limited="false" name="rootz" pos="0 0 0" stiffness="0" type="slide"/>
      <joint armature="0" axis="0 1 0" damping="0" limited="false" name="rooty" pos="0 0 0" stiffness="0" type="hinge"/>
      <geom fromto="-.5 0 0 .5 0 0" name="torso" size="0.046" type="capsule"/>
      <geom axisangle="0 1 0 .87" name="head" pos=".6 0 .1" size="0.046 .15" type="capsule"/>
      <body name="bthigh" pos="-.5 0 0">
        <joint axis="0 1 0" damping="6" name="bthigh" pos="0 0 0" range="-.52 1.05" stiffness="240" type="hinge"/>
        <geom axisangle="0 1 0 -3.8" name="bthigh" pos=".1 0 -.13" size="0.046 .145" type="capsule"/>
        <body name="bshin" pos=".16 0 -.25">
          <joint axis="0 1 0" damping="4.5" name="bshin" pos="0 0 0" range="-.785 .785" stiffness="180" type="hinge"/>
          <geom axisangle="0 1 0 -2.03" name="bshin" pos="-.14 0 -.07" rgba="0.9 0.6 0.6 1" size="0.046 .15" type="capsule"/>
          <body name="bfoot" pos="-.28 0 -.14">
            <joint axis="0 1 0" damping="3" name="bfoot" pos="0 0 0" range="-.4 .785" stiffness="120" type="hinge"/>
            <geom axisangle="0 1 0 -.27" name="bfoot" pos=".03 0 -.097" rgba="0.9 0.6 0.6 1" size="0.046 .094" type="capsule"/>
          </body>
        </body>
      </body>
      <body name="fthigh" pos=".5 0 0">
        <joint axis="0 1 0" damping="4.5" name="fthigh" pos="0 0 0" range="-1 .7" stiffness="180" type="hinge"/>
        <geom axisangle="0 1 0 .52" name="fthigh" pos="-.07 0 -.12" size="0.046 .133" type="capsule"/>
        <body name="fshin" pos="-.14 0 -.24">
          <joint axis="0 1 0" damping="3" name="fshin" pos="0 0 0" range="-1.2 .87" stiffness="120" type="hinge"/>
          <geom axisangle="0 1 0 -.6" name="fshin" pos=".065 0 -.09" rgba="0.9 0.6 0.6 1" size="0.046 .106" type="capsule"/>
          <body name="ffoot" pos=".13 0 -.18">
            <joint axis="0 1 0" damping="1.5" name="ffoot" pos="0 0 0" range="-.5 .5" stiffness="60" type="hinge"/>
            <geom axisangle="0 1 0 -.6" name="ffoot" pos=".045 0 -.07" rgba="0.9 0.6 0.6 1" size="0.046 .07" type="capsule"/>
          </body>
        </body>
      </body>
    </body>
"""

_HEADER = """\
<mujoco model="half_cheetah_obstacles">
  <!-- Generated by obstacles.model.build_xml: edit obstacles/builtin.yaml, not this file. -->
  <compiler angle="radian" inertiafromgeom="{inertiafromgeom}"/>
  <default>
    <joint armature=".1" damping=".01" limited="true" solimplimit="0 .8 .03" solreflimit=".02 1" stiffness="8"/>
    <geom conaffinity="0" condim="3" contype="1" friction=".4 .1 .1" rgba="0.8 0.6 .4 1" solimp="0.0 0.8 0.01" solref="0.02 1"/>
    <motor ctrllimited="true" ctrlrange="-1 1"/>
    <default class="obstacle">
      <geom contype="{obstacle_contype}" conaffinity="1"/>
    </default>
  </default>
  <option gravity="0 0 -9.81" timestep="0.01"/>
  <!-- Fixed statistic: the default one would span the parking spots and push the near clipping
       plane away (it only affects visualisation). -->
  <statistic center="0 0 0" extent="4"/>
  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>
  <asset>
    <texture builtin="gradient" height="100" rgb1="1 1 1" rgb2="0 0 0" type="skybox" width="100"/>
  </asset>
  <worldbody>
    <light cutoff="100" diffuse="1 1 1" dir="-0 0 -1.3" directional="true" exponent="1" pos="0 0 1.3" specular=".1 .1 .1"/>
"""

_FOOTER = """\
  </worldbody>
  <actuator>
    <motor gear="120" joint="bthigh" name="bthigh"/>
    <motor gear="90" joint="bshin" name="bshin"/>
    <motor gear="60" joint="bfoot" name="bfoot"/>
    <motor gear="120" joint="fthigh" name="fthigh"/>
    <motor gear="60" joint="fshin" name="fshin"/>
    <motor gear="30" joint="ffoot" name="ffoot"/>
  </actuator>
</mujoco>
"""


def _num(x: float) -> str:
    """Shortest exact decimal of a float (round-trips)."""
    return repr(float(x))


def _nums(xs: Sequence[float]) -> str:
    return " ".join(_num(x) for x in xs)


def body_name(index: int) -> str:
    """Name of catalogue obstacle ``index``'s static body, and the prefix of its geoms' names
    (``-1``: the flat ground)."""
    return FLAT_BODY if index < 0 else f"obstacle{index}"


@functools.cache
def _reference_mass_scale_and_inertials(capsule_inertia: str = "exact"
                                        ) -> tuple[float, dict[str, str]]:
    """The reference's ``settotalmass`` factor and the cheetah's scaled ``<inertial>`` elements.

    The reference compiler computed every body's mass and inertia from its geoms (density
    1000), then multiplied them by ``TOTAL_MASS / total``, ``total`` being the sum over all
    bodies, cheetah and the 0.017 kg of obstacle geoms. Writing the products explicitly gives
    the cheetah bit-identical masses and inertias, hence bit-identical dynamics.
    ``capsule_inertia="mujoco210"``: the capsules' masses and inertias as MuJoCo 2.1.0
    computed them (:mod:`obstacles.mujoco210`; the obstacle geoms are boxes, unchanged).
    """
    check_capsule_inertia(capsule_inertia)
    xml = _HEADER.format(inertiafromgeom="true", obstacle_contype=0) + _CHEETAH + _FOOTER
    model = mujoco.MjModel.from_xml_string(xml)
    fields = {f: getattr(model, f) for f in FIELDS}
    if capsule_inertia == "mujoco210":
        fields = capsule_mass_properties_of_text(xml)
    ids = {body: model.body(body).id for body in CHEETAH_BODIES}
    total = 0.0
    for body in CHEETAH_BODIES:
        total += float(fields["body_mass"][ids[body]])
    scale = TOTAL_MASS / (total + REFERENCE_STATIC_MASS)
    inertials = {}
    for body in CHEETAH_BODIES:
        i = ids[body]
        inertials[body] = (
            f'<inertial pos="{_nums(fields["body_ipos"][i])}" '
            f'quat="{_nums(fields["body_iquat"][i])}" '
            f'mass="{_num(fields["body_mass"][i] * scale)}" '
            f'diaginertia="{_nums(fields["body_inertia"][i] * scale)}"/>'
        )
    return scale, inertials


def cheetah_mass_scale(capsule_inertia: str = "exact") -> float:
    """The factor the reference's ``settotalmass="14"`` applied to every mass (0.66035...;
    with ``capsule_inertia="mujoco210"`` the factor MuJoCo 2.1.0 applied)."""
    return _reference_mass_scale_and_inertials(capsule_inertia)[0]


def _cheetah_xml(capsule_inertia: str = "exact") -> str:
    inertials = _reference_mass_scale_and_inertials(capsule_inertia)[1]

    def add(match: re.Match[str]) -> str:
        indent = match.group(1)
        return f"{match.group(0)}\n{indent}  {inertials[match.group(2)]}"

    return re.sub(r'( *)<body name="(\w+)" pos="[^"]*">', add, _CHEETAH)


def _part_xml(prefix: str, part: Part, mass_scale: float | None,
              offset: Sequence[float] = (0.0, 0.0, 0.0), indent: str = "      ") -> str:
    """One part's geom, at ``part.pos + offset``; no mass with ``mass_scale=None`` (a geom
    of the world body, which has no mass)."""
    pos = [p + o for p, o in zip(part.pos, offset, strict=True)]
    attrs = [
        f'name="{prefix}_{part.name}"',
        'class="obstacle"',
        f'type="{part.shape}"',
        f'size="{_nums(part.size)}"',
        f'pos="{_nums(pos)}"',
    ]
    if part.axisangle is not None:
        attrs.append(f'axisangle="{_nums(part.axisangle)}"')
    attrs.append(f'friction="{_nums(part.friction)}"')
    if mass_scale is not None:
        attrs.append(f'mass="{_num(part.mass * mass_scale)}"')
    attrs.append(f'rgba="{_nums(part.colour)}"')
    return f"{indent}<geom " + " ".join(attrs) + "/>\n"


def _body_xml(name: str, obstacle: Obstacle, pos: Sequence[float], mass_scale: float) -> str:
    lines = [f'    <body name="{name}" pos="{_nums(pos)}">\n']
    lines += [_part_xml(name, part, mass_scale) for part in obstacle.parts]
    lines.append("    </body>\n")
    return "".join(lines)


def _world_xml(name: str, obstacle: Obstacle, pos: Sequence[float]) -> str:
    """The obstacle's parts as geoms of the world body, its centre at ``pos``."""
    return "".join(_part_xml(name, part, None, pos, indent="    ") for part in obstacle.parts)


def build_xml(
    obstacles: Sequence[int] | None = None,
    catalogue: Sequence[Obstacle] = CATALOGUE,
    *,
    optimise: bool = True,
    floor: bool = False,
    bodies: bool | None = None,
    capsule_inertia: str = "exact",
) -> str:
    """The MJCF text of the benchmark model for an episode obstacle list.

    Each obstacle of the list gets one static body ``obstacle{i}`` (all its parts, ground
    pieces included), or its parts as world geoms ``obstacle{i}_{part}`` (``bodies=False``);
    an empty list gets the flat ground ``flat_ground`` instead. All obstacles start parked
    (see the module docstring).

    Args:
        obstacles: catalogue indices the episodes use (repeats ignored); ``None``: all of
            the catalogue. With ``optimise=False`` every catalogue obstacle and the flat
            ground are in the model whatever the list, as in the reference.
        catalogue: the obstacles, indexed by position.
        optimise: leave unused obstacles out, use cheap collision masks and park bodies
            apart (same dynamics).
        floor: add the floor plane (body ``floor``) of ``ground="plane"``, switched off.
        bodies: obstacles as static bodies (True) or as geoms of the world body (False);
            None: bodies with the floor plane or ``optimise=False``, world geoms otherwise
            (whichever is cheaper, see the module docstring).
        capsule_inertia: the cheetah's masses and inertias: ``"exact"`` (the current
            MuJoCo's, as the reference XML compiles today) or ``"mujoco210"`` (MuJoCo
            2.1.0's, which the EuroGP runs had; :mod:`obstacles.mujoco210`).

    Returns:
        The XML text.

    Raises:
        ValueError: an index outside the catalogue, or ``bodies=False`` with
            ``optimise=False`` (the reference's layout has bodies).
    """
    indices = (list(range(len(catalogue))) if obstacles is None
               else sorted({int(i) for i in obstacles}))
    for i in indices:
        if not 0 <= i < len(catalogue):
            raise ValueError(f"Obstacle index must be in [0, {len(catalogue)}), found {i}")
    if bodies is None:
        bodies = floor or not optimise
    if not optimise and not bodies:
        raise ValueError("optimise=False is the reference's layout, with bodies (bodies=False "
                         "is for optimised models)")
    if not optimise:
        indices = list(range(len(catalogue))) + [-1]
    elif not indices:
        indices = [-1]
    mass_scale = cheetah_mass_scale(capsule_inertia)
    header = _HEADER.format(inertiafromgeom="auto", obstacle_contype=0 if optimise else 1)
    parts = [header, _cheetah_xml(capsule_inertia)]
    for slot, index in enumerate(indices):
        obstacle = FLAT_GROUND if index < 0 else catalogue[index]
        pos = (-PARKING_SPACING * (slot + 1), 0.0, 0.0) if optimise else REFERENCE_PARKING
        if bodies:
            parts.append(_body_xml(body_name(index), obstacle, pos, mass_scale))
        else:
            parts.append(_world_xml(body_name(index), obstacle, pos))
    if floor:
        # conaffinity 0: inert until obstacles.floor.arm and set_floor switch it on.
        parts.append(f'    <body name="{FLOOR_BODY}" pos="0 0 0">\n'
                     f'{_floor_geom_xml(0, "      ")}    </body>\n')
    parts.append(_FOOTER)
    return "".join(parts)


def _floor_geom_xml(conaffinity: int, indent: str) -> str:
    """The floor plane's geom: at the ground surface, the ground pieces' defaults; group 3
    and alpha 0, never drawn (the obstacles stay where they are, drawn)."""
    return (f'{indent}<geom name="{FLOOR_BODY}" class="obstacle" type="plane" size="0 0 1" '
            f'pos="0.0 0.0 {_num(GROUND_Z)}" conaffinity="{conaffinity}" group="3" '
            f'friction="{_nums(DEFAULT_FRICTION)}" rgba="0 0 0 0"/>\n')


def open_ground_xml(capsule_inertia: str = "exact") -> str:
    """The MJCF text of the open-ground model of ``ground="plane"``: the cheetah and the
    floor plane alone, the plane a geom of the world body and switched on (as Gymnasium's
    Half Cheetah has its floor).

    Where the cheetah is on open ground (:func:`obstacles.floor.ground_check`: flat ground,
    and no other part of its section's obstacle within reach) the obstacle model gives it the
    plane's contacts only, and a simulation moved onto this model steps the same bits, for
    a step without the obstacle's static bodies (``matpg.envs.obstacle_batch``);
    ``capsule_inertia`` as :func:`build_xml`.
    """
    header = _HEADER.format(inertiafromgeom="auto", obstacle_contype=0)
    return header + _cheetah_xml(capsule_inertia) + _floor_geom_xml(1, "    ") + _FOOTER


def asset_path() -> Path:
    """Path of the packaged model (all five obstacles, optimised)."""
    return Path(str(resources.files("obstacles") / "assets" / ASSET_NAME))


def write_asset(path: str | Path | None = None) -> Path:
    """Regenerate the packaged XML (``obstacles/assets/half_cheetah_obstacles.xml``)."""
    path = Path(path) if path is not None else asset_path()
    path.write_text(build_xml())
    return path
