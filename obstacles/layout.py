"""The compiled model's layout: where each obstacle's body or geoms are, how an obstacle is
placed for an episode and parked after it, and the world body's bounding-volume tree refitted
when its geoms move (:class:`Layout`, :class:`WorldTree`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from obstacles.catalogue import (
    CATALOGUE,
    FLAT_GROUND,
    Obstacle,
    is_flat,
)
from obstacles.model import FLOOR_BODY, body_name

__all__ = ["BVH_SLACK", "Layout", "WorldTree"]

BVH_SLACK = 1e-9
"""Metres added to each refitted inner node's half-sizes (:meth:`WorldTree.refit`), so that
round-off in the unions never makes a box smaller than what it holds (boxes only prune)."""


@dataclass(frozen=True)
class WorldTree:
    """The world body's bounding-volume tree, as compiled, for refitting after its geoms move.

    MuJoCo's midphase tests a body pair's trees from the root down: inner nodes by their
    boxes (``bvh_aabb``, in the body's inertial frame, which is the world frame for the
    world body), leaves by their geoms' own boxes at the geoms' current poses. The compiler
    computes the boxes once, so when world geoms move (``geom_pos``) the inner boxes must
    follow, or the tree would prune pairs that touch.

    Attributes:
        adr: index of the tree's root in ``bvh_aabb``.
        leaves: ``(L,)`` int: the leaf nodes (relative to ``adr``).
        leaf_geom: ``(L,)`` int: each leaf's geom id.
        leaf_pos: ``(L, 3)`` float64: each leaf's geom position as compiled.
        levels: per depth, deepest first, the inner nodes there and their two children:
            ``(nodes, first, second)`` int arrays (relative to ``adr``).
        boxes: ``(N, 6)`` float64: every node's box as compiled (centre, half-sizes).
        rigid_boxes: ``(N, 6)`` float64: the boxes a rigid move translates: as compiled, the
            inner nodes' half-sizes widened by :data:`BVH_SLACK` times their height above the
            deepest level.
        rigid: the geoms always move together (one obstacle), so every box moves with them.
    """

    adr: int
    leaves: np.ndarray
    leaf_geom: np.ndarray
    leaf_pos: np.ndarray
    levels: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], ...]
    boxes: np.ndarray
    rigid_boxes: np.ndarray
    rigid: bool = False

    @classmethod
    def from_model(cls, model: mujoco.MjModel) -> WorldTree:
        """The world body's tree in ``model`` (compiled, never moved; not rigid).

        Raises:
            ValueError: the world body has no tree (no collidable geom).
        """
        adr, num = int(model.body_bvhadr[0]), int(model.body_bvhnum[0])
        if adr < 0 or num == 0:
            raise ValueError("the world body has no bounding-volume tree")
        children = np.array(model.bvh_child[adr:adr + num], dtype=np.intp)
        depth = np.array(model.bvh_depth[adr:adr + num], dtype=np.intp)
        leaves = np.flatnonzero((children < 0).all(axis=1))
        leaf_geom = np.array(model.bvh_nodeid[adr + leaves], dtype=np.intp)
        leaf_pos = np.array(model.geom_pos[leaf_geom])
        levels = []
        for d in range(int(depth.max()), -1, -1):
            nodes = np.flatnonzero((depth == d) & (children[:, 0] >= 0))
            if len(nodes):
                levels.append((nodes, children[nodes, 0], children[nodes, 1]))
        boxes = np.array(model.bvh_aabb[adr:adr + num])
        # Rigid moves: a parent's slack exceeds its children's, so it still holds them after
        # the translation's round-off.
        rigid_boxes = boxes.copy()
        inner = children[:, 0] >= 0
        rigid_boxes[inner, 3:] += (BVH_SLACK * (depth.max() - depth[inner] + 1))[:, None]
        for a in (leaves, leaf_geom, leaf_pos, boxes, rigid_boxes,
                  *(x for level in levels for x in level)):
            a.setflags(write=False)
        return cls(adr, leaves, leaf_geom, leaf_pos, tuple(levels), boxes, rigid_boxes)

    def refit(self, geom_pos: np.ndarray, bvh_aabb: np.ndarray) -> None:
        """Rewrite the tree's boxes in ``bvh_aabb`` for the geom positions ``geom_pos``.

        Geoms only translate, so a leaf's box moves with its geom; an inner node's box is
        the union of its children's, widened by :data:`BVH_SLACK`. A rigid tree's boxes all
        move with its first leaf's geom (the others' moves differ from it by round-off,
        which the slack covers).

        Args:
            geom_pos: ``(S, ngeom, 3)`` float64, the positions of ``S`` simulations.
            bvh_aabb: ``(S, nbvh, 6)`` float64, written in place for the tree's nodes.
        """
        n = len(self.boxes)
        if self.rigid:
            moved = geom_pos[:, self.leaf_geom[0]] - self.leaf_pos[0]  # (S, 3)
            bvh_aabb[:, self.adr:self.adr + n, 3:] = self.rigid_boxes[:, 3:]
            bvh_aabb[:, self.adr:self.adr + n, :3] = self.rigid_boxes[:, :3] + moved[:, None]
            return
        moved = geom_pos[:, self.leaf_geom] - self.leaf_pos  # (S, L, 3)
        boxes = np.repeat(self.boxes[None], geom_pos.shape[0], axis=0)
        boxes[:, self.leaves, :3] += moved
        for nodes, first, second in self.levels:
            a, b = boxes[:, first], boxes[:, second]
            lo = np.minimum(a[..., :3] - a[..., 3:], b[..., :3] - b[..., 3:])
            hi = np.maximum(a[..., :3] + a[..., 3:], b[..., :3] + b[..., 3:])
            boxes[:, nodes, :3] = (lo + hi) / 2
            boxes[:, nodes, 3:] = (hi - lo) / 2 + BVH_SLACK
        bvh_aabb[:, self.adr:self.adr + n] = boxes


@dataclass(frozen=True)
class Layout:
    """Where the obstacles of a compiled model are, and how to move them.

    An obstacle is either a static body (``body_ids``; moved through ``body_pos``) or, in a
    model built with ``bodies=False``, a set of world geoms (``geom_ids``; moved through
    ``geom_pos``, with the world body's tree refitted: ``tree``). :attr:`fields` names the
    model arrays that placing writes.

    Attributes:
        body_ids: ``(K + 1,)`` int: body id of catalogue obstacle ``i`` at ``[i]`` and of the
            flat ground at ``[K]`` (so ``body_ids[index]`` also works for ``index = -1``, no
            obstacle); ``-1`` for bodies the model leaves out, and for every obstacle of a
            world-geom layout.
        parking: ``(K + 1, 3)`` float64: each obstacle's parking position (its centre in the
            compiled model; zeros for absent obstacles).
        floor_id: body id of the floor plane (``build_xml(floor=True)``), ``-1`` without.
        floor_geom: its plane's geom id (``-1`` without).
        flat_geoms: ``(G,)`` int, ascending: the geoms of the flat ground pieces
            (:func:`obstacles.catalogue.is_flat`) of every obstacle present, which the floor
            plane replaces.
        geom_ids: ``(M,)`` int: a world-geom layout's obstacle geoms (empty with bodies).
        geom_owner: ``(M,)`` int: the obstacle of each (its row in ``body_ids``, ``K`` for
            the flat ground).
        geom_local: ``(M, 3)`` float64: each geom's position relative to its obstacle's
            centre (the part's ``pos``).
        geom_parked: ``(M, 3)`` float64: each geom's position when parked (as compiled).
        tree: the world body's tree (world-geom layouts only).
    """

    body_ids: np.ndarray
    parking: np.ndarray
    floor_id: int = -1
    floor_geom: int = -1
    flat_geoms: np.ndarray | None = None
    geom_ids: np.ndarray | None = None
    geom_owner: np.ndarray | None = None
    geom_local: np.ndarray | None = None
    geom_parked: np.ndarray | None = None
    tree: WorldTree | None = None

    @classmethod
    def from_model(cls, model: mujoco.MjModel, n_obstacles: int | None = None,
                   catalogue: Sequence[Obstacle] = CATALOGUE) -> Layout:
        """Find the obstacles ``0 .. n-1`` and the flat ground in ``model``, built by
        :func:`build_xml` from ``catalogue`` (``n_obstacles``: its length unless given): the
        bodies ``obstacle{i}`` and ``flat_ground``, or else the world geoms
        ``obstacle{i}_{part}`` and ``flat_ground_{part}``, and the geoms of their flat
        ground pieces (pieces the model lacks are left out).

        Raises:
            ValueError: an obstacle body is not static, or a model mixes the two layouts.
        """
        if n_obstacles is None:
            n_obstacles = len(catalogue)
        rows = [*range(n_obstacles), -1]
        ids = []
        for index in rows:
            name = body_name(index)
            body_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            if body_id >= 0 and model.body_weldid[body_id] != 0:
                raise ValueError(f"Body {name!r} must be static (welded to the world)")
            ids.append(body_id)
        body_ids = np.asarray(ids, dtype=np.intp)
        parking = np.zeros((len(ids), 3))
        parking[body_ids >= 0] = model.body_pos[body_ids[body_ids >= 0]]
        geoms, owners, local = [], [], []
        for row, index in enumerate(rows):
            obstacle = FLAT_GROUND if index < 0 else catalogue[index]
            for part in obstacle.parts:
                geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM,
                                         f"{body_name(index)}_{part.name}")
                if geom >= 0 and model.geom_bodyid[geom] == 0:
                    if not owners or owners[-1] != row:
                        parking[row] = model.geom_pos[geom] - part.pos
                    geoms.append(geom)
                    owners.append(row)
                    local.append(part.pos)
        geom_ids = np.asarray(geoms, dtype=np.intp)
        geom_owner = np.asarray(owners, dtype=np.intp)
        geom_local = np.asarray(local, dtype=np.float64).reshape(-1, 3)
        geom_parked = np.array(model.geom_pos[geom_ids]).reshape(-1, 3)
        if len(geom_ids) and (body_ids >= 0).any():
            raise ValueError("the model mixes obstacle bodies and obstacle world geoms")
        tree = None
        if len(geom_ids):
            tree = WorldTree.from_model(model)
            # One obstacle and nothing else in the world body: its geoms move together.
            if len(set(owners)) == 1 and set(tree.leaf_geom) <= set(geoms):
                tree = dataclasses.replace(tree, rigid=True)
        floor_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, FLOOR_BODY)
        if floor_id >= 0 and model.body_weldid[floor_id] != 0:
            raise ValueError(f"Body {FLOOR_BODY!r} must be static (welded to the world)")
        floor_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_BODY)
        flat = []
        for index in rows:
            obstacle = FLAT_GROUND if index < 0 else catalogue[index]
            for part in obstacle.parts:
                if is_flat(part):
                    name = f"{body_name(index)}_{part.name}"
                    geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
                    if geom >= 0:  # a model may leave pieces out
                        flat.append(geom)
        flat_geoms = np.sort(np.asarray(flat, dtype=np.intp))
        for a in (body_ids, parking, flat_geoms, geom_ids, geom_owner, geom_local, geom_parked):
            a.setflags(write=False)
        return cls(body_ids, parking, int(floor_id), int(floor_geom), flat_geoms,
                   geom_ids, geom_owner, geom_local, geom_parked, tree)

    @property
    def n_obstacles(self) -> int:
        """Number of catalogue obstacles K."""
        return len(self.body_ids) - 1

    @property
    def world(self) -> bool:
        """Whether the obstacles are world geoms (else static bodies)."""
        return self.geom_ids is not None and len(self.geom_ids) > 0

    @property
    def present(self) -> np.ndarray:
        """``(K + 1,)`` bool: which obstacles the model has."""
        present = self.body_ids >= 0
        if self.world:
            present = present.copy()
            present[self.geom_owner] = True
        return present

    @property
    def fields(self) -> tuple[str, ...]:
        """The model arrays that placing obstacles writes (:meth:`place`)."""
        return ("geom_pos", "bvh_aabb") if self.world else ("body_pos",)

    def model_arrays(self, model: mujoco.MjModel) -> dict[str, np.ndarray]:
        """``model``'s own :attr:`fields` arrays (live views), for :meth:`place`."""
        return {name: getattr(model, name) for name in self.fields}

    def geoms_of(self, model: mujoco.MjModel, index: int) -> np.ndarray:
        """``(n,)`` int: the geoms of obstacle ``index`` (``-1``: the flat ground)."""
        if self.world:
            return self.geom_ids[self.geom_owner == (index % len(self.body_ids))]
        return np.flatnonzero(model.geom_bodyid == self.body_ids[index])

    def check(self, obstacles: Sequence[int]) -> None:
        """Raise ValueError unless the model has every obstacle (``[]``: the flat ground)."""
        needed = list(obstacles) if len(obstacles) else [-1]
        present = self.present
        missing = [i for i in needed if not present[i]]
        if missing:
            names = [body_name(i) for i in missing]
            raise ValueError(f"Model lacks the obstacles {names} needed for obstacles "
                             f"{list(obstacles)}")

    def place(self, arrays: dict[str, np.ndarray], obstacle_index: np.ndarray,
              centre: np.ndarray, sims: np.ndarray | None = None) -> None:
        """Put each simulation's active obstacle at ``(centre, 0, 0)`` and park the others.

        Args:
            arrays: the :attr:`fields` arrays, ``(n, ...)`` per simulation (e.g. from
                ``batch.expand``), written in place; ``(...)`` without the leading axis for
                one simulation (e.g. :meth:`model_arrays`).
            obstacle_index: ``(n,)`` int (scalar for one simulation), ``-1``: the flat
                ground.
            centre: ``(n,)`` float64 (scalar for one simulation).
            sims: the simulations to write (indices; None: all).
        """
        single = np.ndim(obstacle_index) == 0
        if single:
            arrays = {name: a[None] for name, a in arrays.items()}
            obstacle_index = np.array([obstacle_index])
            centre = np.array([centre], dtype=np.float64)
            sims = None
        n = next(iter(arrays.values())).shape[0]
        sims = np.arange(n) if sims is None else np.asarray(sims)
        rows = np.asarray(obstacle_index)[sims] % len(self.body_ids)
        c = np.asarray(centre, dtype=np.float64)[sims]
        if self.world:
            # The active obstacle's geoms at local + (c, 0, 0): the sums a static body at
            # (c, 0, 0) gives its geoms, so poses (and trajectories) are the same bits.
            moved = self.geom_local + np.zeros((len(sims), 1, 3))
            moved[..., 0] += c[:, None]
            active = (self.geom_owner == rows[:, None])[..., None]
            geom_pos = arrays["geom_pos"]
            placed = geom_pos[sims]
            placed[:, self.geom_ids] = np.where(active, moved, self.geom_parked)
            geom_pos[sims] = placed
            bvh = arrays["bvh_aabb"][sims]
            self.tree.refit(placed, bvh)
            arrays["bvh_aabb"][sims] = bvh
            return
        body_pos = arrays["body_pos"]
        present = self.present
        bodies, parking = self.body_ids[present], self.parking[present]
        body_pos[sims[:, None], bodies[None, :]] = parking
        active = self.body_ids[rows]
        body_pos[sims, active, 0] = c
        body_pos[sims, active, 1:] = 0.0
