"""The obstacles of the benchmark, as data.

An obstacle is a named tuple of :class:`Part` (boxes and cylinders) whose positions are
relative to the obstacle centre ``c``: a part at ``pos = (px, py, pz)`` sits at world
``(c + px, py, pz)`` while its obstacle is active. Ground pieces are parts too (flagged
``ground=True``, which only changes their colour): an active obstacle carries all the ground
the cheetah stands on in its section, which is how gaps and holes exist (there is no floor
plane). The ground surface is at ``z = GROUND_Z = -0.3``.

The five obstacles below are the bodies ``obstacleK`` and ``obstacleK-ground`` of
``reference/half_cheetah_obstacles.xml`` (gegelati-apps, branch obs-tests), with the same
sizes, positions, orientations, frictions and masses. The index of an obstacle is its
position in :data:`CATALOGUE` (0 Wall, 1 Down, 2 Jump, 3 Stairs, 4 Maze); ``-1``
(:data:`NO_OBSTACLE`) means "no obstacle", where the section only has the flat ground
:data:`FLAT_GROUND`.

Adding a sixth obstacle is adding an :class:`Obstacle` to a catalogue (a tuple), e.g.
``CATALOGUE + (Obstacle("ditch", (...)),)``, and passing it to
:func:`obstacles.model.build_xml` and the environment (``catalogue=...``).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "CATALOGUE",
    "FLAT_GROUND",
    "GROUND_Z",
    "NAMES",
    "NO_OBSTACLE",
    "Obstacle",
    "Part",
    "GROUNDS",
    "flat_intervals",
    "ground_catalogue",
    "index_of",
    "is_flat",
    "interval_union",
    "merge_ground",
]

GROUND_Z = -0.3
"""Height of the ground surface (m)."""

NO_OBSTACLE = -1
"""Obstacle index observed in episodes without obstacles."""

DEFAULT_FRICTION = (0.4, 0.1, 0.1)
OBSTACLE_RGBA = (0.9, 0.9, 0.9, 1.0)
GROUND_RGBA = (0.7, 0.7, 0.7, 1.0)


@dataclass(frozen=True)
class Part:
    """One rigid piece of an obstacle.

    Attributes:
        name: unique within its obstacle.
        shape: ``"box"`` or ``"cylinder"``.
        size: MuJoCo half-sizes: ``(hx, hy, hz)`` for a box, ``(radius, half_length)`` for a
            cylinder (whose axis is its local z).
        pos: ``(x, y, z)`` of the part's centre, x relative to the obstacle centre ``c``.
        axisangle: orientation ``(ax, ay, az, angle_rad)``; ``None`` for axis-aligned.
        friction: MuJoCo ``(slide, spin, roll)`` friction.
        mass: kg, before the total-mass scaling (static bodies: no effect on the dynamics).
        ground: a ground piece (only changes the default colour).
        rgba: colour; ``None`` for the default of obstacles or ground pieces.
    """

    name: str
    shape: str
    size: tuple[float, ...]
    pos: tuple[float, float, float]
    axisangle: tuple[float, float, float, float] | None = None
    friction: tuple[float, float, float] = DEFAULT_FRICTION
    mass: float = 0.0
    ground: bool = False
    rgba: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        expected = {"box": 3, "cylinder": 2}
        if self.shape not in expected:
            raise ValueError(
                f"Part {self.name!r}: shape must be 'box' or 'cylinder', found {self.shape!r}"
            )
        if len(self.size) != expected[self.shape]:
            raise ValueError(
                f"Part {self.name!r}: a {self.shape} needs {expected[self.shape]} sizes, "
                f"found {len(self.size)}"
            )
        if any(s <= 0 for s in self.size):
            raise ValueError(f"Part {self.name!r}: sizes must be positive, found {self.size}")

    @property
    def colour(self) -> tuple[float, float, float, float]:
        """The part's rgba."""
        if self.rgba is not None:
            return self.rgba
        return GROUND_RGBA if self.ground else OBSTACLE_RGBA


@dataclass(frozen=True)
class Obstacle:
    """A named set of parts placed together at a centre ``c``."""

    name: str
    parts: tuple[Part, ...]

    def __post_init__(self) -> None:
        names = [p.name for p in self.parts]
        if len(set(names)) != len(names):
            raise ValueError(f"Obstacle {self.name!r}: part names must be unique, found {names}")
        if not self.parts:
            raise ValueError(f"Obstacle {self.name!r} has no parts")


def _ground(name: str, x: float, half_length: float, mass: float = 0.001) -> Part:
    """A ground piece: a box 0.2 m thick whose top is the ground surface."""
    size, pos = (half_length, 0.5, 0.1), (x, 0.0, GROUND_Z - 0.1)
    return Part(name, "box", size, pos, mass=mass, ground=True)


def _pitch(angle: float) -> tuple[float, float, float, float]:
    """Rotation about y (MuJoCo convention: a negative angle raises the +x end)."""
    return (0.0, 1.0, 0.0, angle)


WALL = Obstacle(
    "wall",
    (
        # 0.5 m thick, top at z = 0.2 (0.5 m above the ground).
        Part("wall", "box", (0.25, 0.6, 0.5), (0.0, 0.0, -0.3)),
        _ground("ground", 0.0, 50.0, mass=0.0),
    ),
)

DOWN = Obstacle(
    "down",
    (
        # Cylinder along y, bottom at z = 0.1: a tunnel 0.4 m high.
        Part("roller", "cylinder", (0.5, 0.6), (0.0, 0.0, 0.6), axisangle=(1.0, 0.0, 0.0, 1.5708)),
        _ground("ground", 0.0, 50.0, mass=0.0),
    ),
)

JUMP = Obstacle(
    "jump",
    (
        # Ramp pitched 10 degrees, lip at z ~ 0.21, x ~ c + 1.48; gap up to c + 3.
        Part(
            "ramp",
            "box",
            (1.5, 0.6, 0.1),
            (0.0, 0.0, -0.15),
            axisangle=_pitch(-0.174533),
            friction=(0.8, 0.1, 0.1),
            mass=0.001,
        ),
        _ground("approach", -3.5, 2.5),
        _ground("landing", 5.5, 2.5),
        _ground("ground_back", -15.0, 10.0),
        _ground("ground_front", 15.0, 10.0),
    ),
)

STAIRS = Obstacle(
    "stairs",
    (
        # Steps 0.12 m and 0.24 m high, 0.4 m wide; holes [-1.8,-1.4], [-1,-0.6], [-0.2,0.3].
        Part("step_low", "box", (0.2, 0.6, 0.12), (-1.2, 0.0, -0.30), mass=0.001),
        Part("step_high", "box", (0.2, 0.6, 0.12), (-0.4, 0.0, -0.18), mass=0.001),
        _ground("approach", -4.3, 2.5),
        _ground("landing", 2.8, 2.5),
        _ground("ground_back", -13.0, 10.0),
        _ground("ground_front", 13.0, 10.0),
    ),
)

MAZE = Obstacle(
    "maze",
    (
        _ground("approach", -4.1, 1.5),
        _ground("exit", 5.17, 0.9),
        Part("ledge", "box", (0.4, 0.5, 0.1), (-1.4, 0.0, -1.3), mass=0.001, ground=True),
        Part("wall", "box", (0.1, 0.5, 1.1), (-1.0, 0.0, -0.3), mass=0.001, ground=True),
        Part("pit_floor", "box", (1.2, 0.5, 0.1), (-2.9, 0.0, -2.59)),
        Part(
            "ledge_slope", "box", (0.5, 0.5, 0.1), (-2.25, 0.0, -1.425), axisangle=_pitch(-0.261800)
        ),
        Part("back_wall", "box", (1.2, 0.5, 0.1), (-4.45, 0.0, -1.55), axisangle=_pitch(1.221731)),
        Part("corner", "box", (0.3, 0.5, 0.1), (-4.0, 0.0, -2.4), axisangle=_pitch(0.785399)),
        # Exit slope: 20 degrees, friction 1.0.
        Part(
            "slope",
            "box",
            (3.2, 0.5, 0.1),
            (1.3, 0.0, -1.49),
            axisangle=_pitch(-0.349066),
            friction=(1.0, 0.1, 0.1),
        ),
        _ground("ground_back", -15.0, 10.0),
        _ground("ground_front", 15.0, 10.0),
    ),
)

CATALOGUE: tuple[Obstacle, ...] = (WALL, DOWN, JUMP, STAIRS, MAZE)
"""The benchmark's obstacles; an obstacle's index is its position here."""

NAMES: tuple[str, ...] = tuple(o.name for o in CATALOGUE)

FLAT_GROUND = Obstacle("flat", (_ground("ground", 0.0, 50.0, mass=0.0),))
"""The section ground of episodes without obstacles (placed at ``c = 10k + 5``)."""


def index_of(name_or_index: str | int, catalogue: tuple[Obstacle, ...] = CATALOGUE) -> int:
    """Index of an obstacle given by name (case-insensitive) or index.

    Raises:
        ValueError: unknown name or index out of range.
    """
    if isinstance(name_or_index, str):
        names = [o.name for o in catalogue]
        key = name_or_index.lower()
        if key not in names:
            raise ValueError(f"Unknown obstacle {name_or_index!r}; expected one of {names}")
        return names.index(key)
    index = int(name_or_index)
    if not 0 <= index < len(catalogue):
        raise ValueError(f"Obstacle index must be in [0, {len(catalogue)}), found {index}")
    return index


def merge_ground(obstacle: Obstacle) -> Obstacle:
    """The same obstacle with its overlapping (or touching) ground pieces joined into one.

    Two ground pieces are joined when they are axis-aligned boxes of the same height,
    thickness, depth, friction and colour whose x extents overlap or touch: their union is
    one box with exactly the same top surface. The collidable surface is unchanged, but the
    cheetah touching the overlap meets one box instead of two (the reference's Jump, Stairs
    and Maze approach and landing pieces overlap their long ground pieces by 1 m, where
    the cheetah starts, so each foot there makes two contacts). Masses add up (static
    bodies: no effect on the dynamics). Other parts are kept as they are, in order, before
    the joined ground pieces.
    """

    def key(part: Part):
        return (part.pos[1], part.pos[2], part.size[1], part.size[2], part.friction, part.colour)

    def joinable(part: Part) -> bool:
        return part.ground and part.shape == "box" and part.axisangle is None

    kept = [p for p in obstacle.parts if not joinable(p)]
    groups: dict[tuple, list[Part]] = {}
    for part in obstacle.parts:
        if joinable(part):
            groups.setdefault(key(part), []).append(part)
    joined: list[Part] = []
    for pieces in groups.values():
        pieces = sorted(pieces, key=lambda p: p.pos[0] - p.size[0])
        run = [pieces[0]]
        for part in pieces[1:]:
            end = max(q.pos[0] + q.size[0] for q in run)
            if part.pos[0] - part.size[0] <= end:
                run.append(part)
            else:
                joined.append(_join(run))
                run = [part]
        joined.append(_join(run))
    return Obstacle(obstacle.name, tuple(kept + joined))


def _join(pieces: list[Part]) -> Part:
    """One box covering ``pieces`` (ground boxes sharing y, z, sizes but x; see merge_ground)."""
    if len(pieces) == 1:
        return pieces[0]
    first = pieces[0]
    lo = min(p.pos[0] - p.size[0] for p in pieces)
    hi = max(p.pos[0] + p.size[0] for p in pieces)
    return Part(
        "+".join(p.name for p in pieces),
        "box",
        ((hi - lo) / 2, first.size[1], first.size[2]),
        ((lo + hi) / 2, first.pos[1], first.pos[2]),
        friction=first.friction,
        mass=sum(p.mass for p in pieces),
        ground=True,
        rgba=first.rgba,
    )


GROUNDS = ("reference", "merged", "plane")
"""Values of the ``ground`` option."""


def ground_catalogue(catalogue: tuple[Obstacle, ...], ground: str) -> tuple[Obstacle, ...]:
    """The catalogue as the ``ground`` option builds it: as given (``"reference"``) or with
    overlapping ground pieces joined (``"merged"``, :func:`merge_ground`).

    Raises:
        ValueError: an unknown ``ground``.
    """
    if ground not in GROUNDS:
        raise ValueError(f"ground must be one of {list(GROUNDS)}, found {ground!r}")
    if ground == "merged":
        return tuple(merge_ground(o) for o in catalogue)
    return tuple(catalogue)  # "plane" keeps the reference's pieces (see obstacles.floor)


def is_flat(part: Part) -> bool:
    """A flat ground piece: an axis-aligned box with the default friction whose top is the
    ground surface, across the cheetah's plane (y = 0). ``ground="plane"`` replaces these
    by a plane (:mod:`obstacles.floor`)."""
    return (part.shape == "box" and part.axisangle is None and part.friction == DEFAULT_FRICTION
            and abs(part.pos[2] + part.size[2] - GROUND_Z) <= 1e-12
            and part.pos[1] - part.size[1] <= -0.1 and part.pos[1] + part.size[1] >= 0.1)


def flat_intervals(obstacle: Obstacle) -> tuple[tuple[float, float], ...]:
    """Where an obstacle's flat ground pieces (:func:`is_flat`) make one continuous surface:
    the union of their x extents (relative to the centre; sorted, disjoint; overlapping or
    touching pieces joined).

    Above these intervals, a cheetah whose torso is above the ground meets on the flat
    pieces the same surface as on the half-space ``z < GROUND_Z``; the obstacle's other
    parts (a wall, a ramp, steps) are not flat pieces and stay as they are.
    """
    return interval_union((p.pos[0] - p.size[0], p.pos[0] + p.size[0])
                          for p in obstacle.parts if is_flat(p))


def interval_union(spans) -> tuple[tuple[float, float], ...]:
    """The union of closed intervals ``spans`` (an iterable of ``(lo, hi)``), as disjoint
    intervals in increasing order, overlapping or touching ones joined (the endpoints are
    some of the given ones)."""
    union: list[list[float]] = []
    for lo, hi in sorted(spans):
        if union and lo <= union[-1][1]:
            union[-1][1] = max(union[-1][1], hi)
        else:
            union.append([lo, hi])
    return tuple((lo, hi) for lo, hi in union)
