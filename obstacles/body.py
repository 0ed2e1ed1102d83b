"""Body-size variants of the Half Cheetah: one body part made bigger or smaller.

The paper's Fig. 3 tests a MAPLE agent trained on the plain Half Cheetah on bodies whose
torso, thighs, shins or feet are bigger or smaller. Its factors are not published; matpg's
defaults are :data:`SIZE_FACTORS` (``big`` = 1.2, ``small`` = 0.8), and any factor can be
given per part.

A part scaled by ``s`` is that part made of the same material, uniformly ``s`` times
larger: in each of its bodies (:data:`PARTS`; ``thigh`` is both ``bthigh`` and ``fthigh``)
every geom's size, position and ``fromto`` are multiplied by ``s``, so are the positions of
the child bodies (a longer thigh carries its shin at its new end) and of the centre of
mass, the mass by ``s**3`` and the principal inertia by ``s**5``. Nothing else changes:
joints (ranges, stiffness, damping), actuators (gears), contact parameters, cameras,
the torso's start height and the other bodies' masses and inertias, bit for bit.

The scaling works on the model text (:func:`scale_xml`): the model is compiled once to
read every body's mass and inertia, which are then written as explicit inertials (so the
deprecated ``settotalmass`` of Gymnasium's ``half_cheetah.xml`` is no longer needed), and
the chosen bodies' numbers are multiplied. The
environments take the variant as their ``body`` argument:

* ``Obstacles/HalfCheetahObstacles-v0`` and matpg's batched engine: ``body=...``;
* ``HalfCheetah-v5``, whose constructor has no such argument, through the model file it
  accepts: ``xml_file=half_cheetah_xml_file(body)``; :func:`gym_kwargs` makes that
  translation, so matpg's configs accept ``env.kwargs.body`` for both environments.

A variant is ``None`` or ``"classic"`` (unchanged), a label ``"<part>,<size>"`` as in the
published ``dataBodyChanged.csv`` (``"foot,big"``), ``"<part>,<factor>"``
(``"foot,1.3"``), or a mapping part -> factor (``{"foot": 1.3, "shin": 0.9}``).
"""

from __future__ import annotations

import functools
import hashlib
import os
import sys
import tempfile
import threading
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

import mujoco
import numpy as np

__all__ = [
    "CLASSIC",
    "PARTS",
    "SIZE_FACTORS",
    "body_scales",
    "gym_kwargs",
    "half_cheetah_xml",
    "half_cheetah_xml_file",
    "quiet_settotalmass",
    "scale_xml",
    "variant_labels",
]

CLASSIC = "classic"
"""The label of the unchanged body."""

PARTS: dict[str, tuple[str, ...]] = {
    "torso": ("torso",),
    "thigh": ("bthigh", "fthigh"),
    "shin": ("bshin", "fshin"),
    "foot": ("bfoot", "ffoot"),
}
"""Body part -> the model bodies it scales (both legs for the limbs)."""

SIZE_FACTORS: dict[str, float] = {"big": 1.2, "small": 0.8}
"""Linear factor of the ``big`` and ``small`` variants (a choice of matpg: the paper does not
publish its factors). Mass scales with the cube: 1.728 and 0.512."""


def variant_labels(parts: tuple[str, ...] = tuple(PARTS),
                   sizes: tuple[str, ...] = ("big", "small")) -> list[str]:
    """``classic`` then every ``<part>,<size>`` (9 labels, the published file's set)."""
    return [CLASSIC] + [f"{p},{s}" for p in parts for s in sizes]


def _factor(value: object, what: str) -> float:
    try:
        f = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"body: {what}: expected a number, found {value!r}") from None
    if not np.isfinite(f) or f <= 0:
        raise ValueError(f"body: {what}: the factor must be a positive number, found {value!r}")
    return f


def body_scales(body: str | Mapping[str, float] | None,
                factors: Mapping[str, float] = SIZE_FACTORS) -> dict[str, float]:
    """The linear factor of each scaled part of a variant.

    Args:
        body: ``None``/``"classic"``, ``"<part>,<size>"``, ``"<part>,<factor>"`` or a
            mapping part -> factor (see the module docstring).
        factors: Size name -> linear factor for labels (default :data:`SIZE_FACTORS`).

    Returns:
        Part -> factor, empty for the classic body.

    Raises:
        ValueError: An unknown part or size, or a factor that is not a positive number.
    """
    if body is None or (isinstance(body, str) and body.strip() == CLASSIC):
        return {}
    if isinstance(body, str):
        part, sep, size = (s.strip() for s in body.partition(","))
        if not sep:
            raise ValueError(f"body: expected 'classic' or '<part>,<size>' such as "
                             f"'foot,big', found {body!r}")
        if size in factors:
            value: object = factors[size]
        else:
            try:
                value = float(size)
            except ValueError:
                raise ValueError(f"body: {body!r}: unknown size {size!r} (expected "
                                 f"{', '.join(factors)} or a number)") from None
        body = {part: value}  # type: ignore[dict-item]
    if not isinstance(body, Mapping):
        raise ValueError(f"body: expected a label or a mapping part -> factor, found {body!r}")
    scales = {}
    for part, value in body.items():
        if part not in PARTS:
            raise ValueError(f"body: unknown part {part!r} (expected one of {', '.join(PARTS)})")
        scales[str(part)] = _factor(value, str(part))
    return scales


def _numbers(text: str | None, n: int) -> np.ndarray:
    values = np.zeros(n) if text is None else np.array([float(v) for v in text.split()])
    return values


def _text(values) -> str:
    """Shortest exact decimals (they read back to the same float64)."""
    return " ".join(repr(float(v)) for v in np.ravel(values))


_QUIET = threading.Lock()
_quiet_handler = None


def quiet_settotalmass() -> None:
    """Stop MuJoCo printing its deprecation warning about ``settotalmass``, in this process.

    Gymnasium's ``half_cheetah.xml`` has that attribute, and MuJoCo 4 (the C library,
    on stderr, not through Python's ``warnings``) warns about it at every compilation,
    so in every worker process; the masses are the attribute's all the same. The filter
    is MuJoCo's warning callback, installed at the first call and never removed: swapping
    that process-wide callback while another thread compiles a model (the study pool
    plays runs in threads) can free the callback MuJoCo is about to call. Other warnings
    go to the callback that was set before (kept), or are printed as MuJoCo prints them.
    """
    global _quiet_handler
    with _QUIET:
        if _quiet_handler is not None:
            return
        previous = mujoco.get_mju_user_warning()

        def handler(message: str) -> None:
            if "settotalmass" in message:
                return
            if previous is not None:
                previous(message)
            else:  # MuJoCo's default handler's format
                sys.stderr.write(f"WARNING: {message}\n\n")

        _quiet_handler = handler
        mujoco.set_mju_user_warning(handler)


@functools.lru_cache(maxsize=8)
def _classic_model(xml: str) -> mujoco.MjModel:
    """The compiled model (once per text)."""
    quiet_settotalmass()
    return mujoco.MjModel.from_xml_string(xml)


def scale_xml(xml: str, body: str | Mapping[str, float] | None,
              factors: Mapping[str, float] = SIZE_FACTORS) -> str:
    """The MJCF text of a model with a body variant (the text itself for the classic body).

    Every body gets an explicit ``<inertial>`` with the mass and inertia the compiler gave
    it (scaled for the chosen parts), ``inertiafromgeom`` becomes ``auto`` and
    ``settotalmass`` goes: so the bodies that are not scaled keep their masses and
    inertias bit for bit. Numbers are written with all their digits
    (``mujoco.MjSpec.to_xml`` keeps 6, which changes every mass at round-off level).

    Args:
        xml: MJCF text of a Half Cheetah model (Gymnasium's, or the obstacle benchmark's).
        body: The variant (:func:`body_scales`).
        factors: Size name -> linear factor for labels.

    Returns:
        The XML text.

    Raises:
        ValueError: A bad variant (:func:`body_scales`), or a model without a body that the
            variant scales.
    """
    scales = body_scales(body, factors)
    if not scales:
        return xml
    model = _classic_model(xml)
    root = ET.fromstring(xml)
    elements = {b.get("name"): b for b in root.iter("body")}
    factor: dict[str, float] = {}
    for part, s in scales.items():
        for name in PARTS[part]:
            if name not in elements:
                raise ValueError(f"body: the model has no body {name!r} (part {part!r})")
            factor[name] = s
    for compiler in root.iter("compiler"):
        compiler.set("inertiafromgeom", "auto")
        compiler.attrib.pop("settotalmass", None)
    for name, element in elements.items():
        i = model.body(name).id
        if model.body_mass[i] <= 0:
            continue  # nothing to keep (a static body without mass)
        s = factor.get(name, 1.0)
        for old in element.findall("inertial"):
            element.remove(old)
        inertial = ET.Element("inertial", {
            "pos": _text(model.body_ipos[i] * s), "quat": _text(model.body_iquat[i]),
            "mass": _text(model.body_mass[i] * s**3),
            "diaginertia": _text(model.body_inertia[i] * s**5)})
        element.insert(0, inertial)
    for name, s in factor.items():
        element = elements[name]
        for geom in element.findall("geom"):
            for attr in ("size", "pos", "fromto"):
                if geom.get(attr) is not None:
                    geom.set(attr, _text(_numbers(geom.get(attr), 3) * s))
        for child in element.findall("body"):
            child.set("pos", _text(_numbers(child.get("pos"), 3) * s))
    return ET.tostring(root, encoding="unicode")


def half_cheetah_xml() -> str:
    """Gymnasium's ``half_cheetah.xml`` (the model of ``HalfCheetah-v5``)."""
    return (resources.files("gymnasium.envs.mujoco") / "assets" / "half_cheetah.xml").read_text()


def half_cheetah_xml_file(body: str | Mapping[str, float] | None,
                          factors: Mapping[str, float] = SIZE_FACTORS) -> Path:
    """A model file of ``HalfCheetah-v5`` with a body variant, for its ``xml_file`` argument.

    The file lives in the temporary folder (``matpg-bodies/``), named by a hash of its
    text, and is written atomically, so processes that ask for the same variant at once
    share one file.

    Args:
        body: The variant (:func:`body_scales`).
        factors: Size name -> linear factor for labels.

    Returns:
        The path of the file.
    """
    text = scale_xml(half_cheetah_xml(), body, factors)
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    folder = Path(tempfile.gettempdir()) / "matpg-bodies"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"half_cheetah_{digest}.xml"
    if not path.is_file() or path.read_text() != text:
        tmp = folder / f".{path.name}.tmp{os.getpid()}"
        tmp.write_text(text)
        os.replace(tmp, path)
    return path


def gym_kwargs(env_id: str, kwargs: Mapping[str, object]) -> dict[str, object]:
    """Keyword arguments for ``gymnasium.make(env_id, ...)`` with ``body`` translated.

    ``HalfCheetah-v5`` gets ``xml_file`` (:func:`half_cheetah_xml_file`) instead of
    ``body``; other environments (the obstacle benchmark) take ``body`` themselves.

    Raises:
        ValueError: ``body`` together with ``xml_file`` for ``HalfCheetah-v5``, or a bad
            variant.
    """
    out = dict(kwargs)
    if env_id == "HalfCheetah-v5" and "body" in out:
        body = out.pop("body")
        if body_scales(body):  # type: ignore[arg-type]
            if "xml_file" in out:
                raise ValueError("body: cannot be combined with xml_file for HalfCheetah-v5")
            out["xml_file"] = str(half_cheetah_xml_file(body))  # type: ignore[arg-type]
    return out
