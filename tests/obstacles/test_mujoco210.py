"""MuJoCo 2.1.0's capsule masses and inertias (obstacles.mujoco210), against the cylinder
formulas by hand and the masses mujoco-py users of MuJoCo 2.0/2.1.0 read off the Hopper."""

import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from matpg.envs.gegelati_app import TASKS
from obstacles.mujoco210 import FIELDS, capsule_mass_properties, use_mujoco210_capsules

R, H, RHO = 0.05, 0.2, 1000.0


def _xml(tmp_path, body: str, compiler: str = "") -> str:
    path = tmp_path / "m.xml"
    path.write_text(f"<mujoco><compiler {compiler}/><worldbody>{body}</worldbody></mujoco>")
    return str(path)


def _capsule_body(name: str, extra: str = "", pos: str = "0 0 1") -> str:
    return (f'<body name="{name}" pos="{pos}"><freejoint/>'
            f'<geom type="capsule" size="{R} {H}" density="{RHO}" {extra}/></body>')


def test_a_capsule_weighs_and_turns_as_its_cylinder_of_half_length_h_plus_r_over_2(tmp_path):
    xml = _xml(tmp_path, _capsule_body("c") + '<body pos="1 0 1"><freejoint/>'
               '<geom type="box" size=".1 .2 .3" density="500"/></body>')
    props = capsule_mass_properties(xml)
    length = 2 * H + R
    mass = RHO * math.pi * R**2 * length
    assert props["body_mass"][1] == pytest.approx(mass, rel=1e-12)
    side = mass * (3 * R**2 + length**2) / 12
    assert sorted(props["body_inertia"][1]) == pytest.approx(
        sorted([side, side, mass * R**2 / 2]), rel=1e-10)
    exact = mujoco.MjModel.from_xml_path(xml)
    assert exact.body_mass[1] == pytest.approx(
        RHO * (math.pi * R**2 * 2 * H + 4 / 3 * math.pi * R**3), rel=1e-12)
    # The box's body is as the current compiler makes it.
    for f in FIELDS:
        assert np.array_equal(props[f][2], getattr(exact, f)[2])


def test_an_explicit_mass_stays_and_settotalmass_scales_after(tmp_path):
    xml = _xml(tmp_path, _capsule_body("c", 'mass="2"'))
    props = capsule_mass_properties(xml)
    length = 2 * H + R
    assert props["body_mass"][1] == pytest.approx(2.0, rel=1e-12)
    side = 2.0 * (3 * R**2 + length**2) / 12
    assert max(props["body_inertia"][1]) == pytest.approx(side, rel=1e-10)
    # Two capsules of different radii, scaled to 10 kg after the cylinder approximation.
    big = f'<body pos="1 0 1"><freejoint/><geom type="capsule" size="{2 * R} {H}"/></body>'
    xml = _xml(tmp_path, _capsule_body("c") + big, 'settotalmass="10"')
    m = capsule_mass_properties(xml)["body_mass"]
    volumes = [math.pi * R**2 * (2 * H + R), math.pi * (2 * R) ** 2 * (2 * H + 2 * R)]
    assert m[1:].sum() == pytest.approx(10.0, rel=1e-12)
    assert m[2] / m[1] == pytest.approx(volumes[1] / volumes[0], rel=1e-12)


def test_the_hopper_gets_the_masses_of_mujoco_2_1_0_and_nothing_else_changes():
    """Torso, thigh, leg and foot: 3.5343, 3.9270, 2.7143, 5.0894 kg (mujoco-py era)."""
    exact = gym.make(TASKS["hopper"].short_id).unwrapped.model
    old = gym.make(TASKS["hopper"].short_id, capsule_inertia="mujoco210").unwrapped.model
    assert np.round(old.body_mass[1:], 4).tolist() == [3.5343, 3.927, 2.7143, 5.0894]
    assert old.body_subtreemass[0] == pytest.approx(old.body_mass.sum(), rel=1e-12)
    assert not np.allclose(old.dof_M0, exact.dof_M0)
    for name in ("geom_size", "geom_pos", "body_pos", "jnt_range", "actuator_gear",
                 "geom_friction", "opt.timestep"):
        a, b = exact, old
        for part in name.split("."):
            a, b = getattr(a, part), getattr(b, part)
        assert np.array_equal(a, b), name


def test_patching_a_compiled_model_equals_compiling_the_approximation(tmp_path):
    """use_mujoco210_capsules on a model from the file gives the constants mj_setConst
    derives, as a compile of the cylinder model does (the Half Cheetah: settotalmass)."""
    env = gym.make(TASKS["half_cheetah"].short_id).unwrapped
    model = mujoco.MjModel.from_xml_path(env.fullpath)
    use_mujoco210_capsules(model, env.fullpath)
    assert model.body_mass.sum() == pytest.approx(14.0, rel=1e-12)
    assert model.body_mass[1] > env.model.body_mass[1]  # the torso: a long capsule
    patched = gym.make(TASKS["half_cheetah"].short_id, capsule_inertia="mujoco210").unwrapped
    for f in (*FIELDS, "body_subtreemass", "dof_invweight0", "actuator_acc0"):
        assert np.array_equal(getattr(model, f), getattr(patched.model, f)), f


def test_an_unknown_capsule_inertia_is_refused():
    with pytest.raises(ValueError, match="capsule_inertia: expected one of exact, mujoco210"):
        gym.make(TASKS["walker2d"].short_id, capsule_inertia="2.1.0")


def test_the_obstacle_cheetah_gets_the_same_bodies_as_the_applications():
    """The obstacle model's cheetah (explicit inertials, settotalmass over cheetah and
    obstacle geoms) and the application's Half Cheetah (the XML with settotalmass="14"):
    the same relative masses and the same inertia per mass, body by body, for both
    choices; and the reference choice is the XML's, bit for bit."""
    from obstacles.model import CHEETAH_BODIES, build_xml

    for choice in ("exact", "mujoco210"):
        ours = mujoco.MjModel.from_xml_string(build_xml([0], capsule_inertia=choice))
        app = gym.make(TASKS["half_cheetah"].short_id, capsule_inertia=choice).unwrapped.model
        m = np.array([ours.body(b).mass[0] for b in CHEETAH_BODIES])
        a = np.array([app.body(b).mass[0] for b in CHEETAH_BODIES])
        assert m / m.sum() == pytest.approx(a / a.sum(), rel=1e-9)
        for b in CHEETAH_BODIES:
            assert ours.body(b).inertia / ours.body(b).mass[0] == pytest.approx(
                app.body(b).inertia / app.body(b).mass[0], rel=1e-9)
    assert build_xml([0]) == build_xml([0], capsule_inertia="exact")
    with pytest.raises(ValueError, match="capsule_inertia"):
        build_xml([0], capsule_inertia="old")


def test_each_capsule_becomes_its_cylinder_in_place_and_orientation(tmp_path):
    """Oracle: the same body written with explicit cylinders of half-length h + r/2 (the
    current compiler's cylinder inertia is exact), capsules turned by fromto and axisangle,
    two per body so that their orientations add up."""
    body = ('<body pos="0 0 1"><freejoint/>'
            '<geom type="capsule" fromto="-.3 0 0 .3 0 .1" size=".05"/>'
            '<geom type="capsule" pos=".35 0 .1" axisangle="0 1 0 .87" size=".04 .15"/>'
            '</body>')
    half = math.hypot(0.6, 0.1) / 2
    turn = math.atan2(0.6, 0.1)  # the fromto axis, from z towards x
    cylinders = ('<body pos="0 0 1"><freejoint/>'
                 f'<geom type="cylinder" pos="0 0 .05" axisangle="0 1 0 {turn!r}" '
                 f'size=".05 {half + 0.025!r}"/>'
                 f'<geom type="cylinder" pos=".35 0 .1" axisangle="0 1 0 .87" '
                 f'size=".04 {0.15 + 0.02!r}"/></body>')
    compiler = 'angle="radian" settotalmass="3"'
    props = capsule_mass_properties(_xml(tmp_path, body, compiler))
    (tmp_path / "c").mkdir()
    oracle = mujoco.MjModel.from_xml_path(_xml(tmp_path / "c", cylinders, compiler))
    assert props["body_mass"][1] == pytest.approx(oracle.body_mass[1], rel=1e-12)
    for f in ("body_inertia", "body_ipos"):
        assert props[f][1] == pytest.approx(getattr(oracle, f)[1], rel=1e-9, abs=1e-12), f
    # The principal frame up to sign.
    q, r = props["body_iquat"][1], oracle.body_iquat[1]
    assert abs(float(np.dot(q, r))) == pytest.approx(1.0, abs=1e-9)


def test_a_shell_capsule_keeps_the_current_compilers_inertia(tmp_path):
    xml = _xml(tmp_path, _capsule_body("c", 'shellinertia="true"'))
    props = capsule_mass_properties(xml)
    exact = mujoco.MjModel.from_xml_path(xml)
    for f in FIELDS:
        assert np.array_equal(props[f], getattr(exact, f)), f


def test_the_obstacle_models_masses_make_the_reference_total_for_both_choices():
    """As the reference's ``settotalmass="14"``: the cheetah's bodies and the obstacle geoms'
    0.017 kg, all scaled by ``cheetah_mass_scale``, weigh 14 kg, with MuJoCo 2.1.0's
    capsules as with the current compiler's (the scale is that of the bodies chosen)."""
    from obstacles.model import (
        CHEETAH_BODIES,
        REFERENCE_STATIC_MASS,
        TOTAL_MASS,
        build_xml,
        cheetah_mass_scale,
    )

    for choice in ("exact", "mujoco210"):
        model = mujoco.MjModel.from_xml_string(build_xml([0], capsule_inertia=choice))
        cheetah = sum(float(model.body(b).mass[0]) for b in CHEETAH_BODIES)
        scale = cheetah_mass_scale(choice)
        assert cheetah + REFERENCE_STATIC_MASS * scale == pytest.approx(TOTAL_MASS, rel=1e-12)
