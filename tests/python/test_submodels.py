"""Contact sub-models from Python (issue 11): set_interaction keywords, the errors, the
registration table (clumpdem.contact_models()), the contact arrays, one physics check, and the
default path unchanged. Expected values are computed here from the closed forms."""
import math
import re

import numpy as np
import pytest

import clumpdem as cd

G = 9.81

# The sub-models and the parameters each one takes (the spec of issue 11).
MODELS = {
    ("normal", "hertz"): set(),
    ("normal", "hooke"): {"normal_stiffness", "characteristic_velocity"},
    ("tangential", "mindlin"): set(),
    ("tangential", "linear"): {"tangential_stiffness"},
    ("rolling", "cdt"): {"rolling_friction"},
    ("rolling", "epsd"): {"rolling_friction", "rolling_stiffness", "rolling_damping"},
    ("twisting", "marshall"): set(),
    ("cohesion", "sjkr"): {"cohesion_energy_density"},
    ("cohesion", "jkr"): {"surface_energy"},
    ("cohesion", "dmt"): {"surface_energy"},
}
PARAMETERS = sorted({p for ps in MODELS.values() for p in ps})


@pytest.fixture
def glass():
    return cd.Material(young_modulus=1e8, poisson_ratio=0.3, density=2500.0, name="glass")


@pytest.fixture
def wall():
    return cd.Material.rigid()


def rest_height(r=0.01, E=1e8, nu=0.3, rho=2500.0):
    """Centre height of a ball of `glass` resting on a rigid floor: r - d0, m g = 4/3 E* sqrt(r) d0^1.5."""
    m = rho * 4 / 3 * math.pi * r**3
    es = E / (1 - nu**2)
    return r - (3 * m * G / (4 * es * math.sqrt(r))) ** (2 / 3)


# Keyword sets that choose a sub-model with valid parameters (the base: restitution=0.5, friction=0.5).
VALID = [
    dict(normal_model="hooke", normal_stiffness=1e4),
    dict(normal_model="hooke", characteristic_velocity=1.0),
    dict(normal_model="hooke", normal_stiffness=1e4, tangential_model="linear"),
    dict(tangential_model="linear", tangential_stiffness=1e4),
    dict(rolling_model="cdt", rolling_friction=0.1),
    dict(rolling_model="epsd", rolling_friction=0.1),
    dict(rolling_model="epsd", rolling_friction=0.1, rolling_stiffness=2.0, rolling_damping=0.3),
    dict(rolling_model="epsd", rolling_friction=0.1, rolling_stiffness=None),
    dict(twisting_model="marshall"),
    dict(cohesion_model="sjkr", cohesion_energy_density=1e4),
    dict(cohesion_model="jkr", surface_energy=0.05),
    dict(cohesion_model="dmt", surface_energy=0.05),
    dict(normal_model="hertz", tangential_model="mindlin", rolling_model="none", twisting_model="none",
         cohesion_model="none"),
]


@pytest.mark.parametrize("kw", VALID, ids=lambda kw: "-".join(f"{k}={v}" for k, v in kw.items()))
def test_set_interaction_keywords_accepted(glass, wall, kw):
    w = cd.World()
    w.set_interaction(glass, wall, restitution=0.5, friction=0.5, **kw)
    w.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=wall)
    w.add_body(cd.Template.sphere(radius=0.01, material=glass), position=(0, 0, rest_height()),
               velocity=(0.01, 0, 0), angular_velocity=(0, 1, 1))
    w.dt = 1e-5
    w.step(20)
    assert np.all(np.isfinite(w.body_position)) and np.all(np.isfinite(w.body_angular_velocity))
    assert len(w.contacts()["wall"]) == 1


def test_unknown_keyword_lists_the_keywords(glass, wall):
    w = cd.World()
    with pytest.raises(ValueError) as e:
        w.set_interaction(glass, wall, restitution=0.5, rolling_fricton=0.1)
    msg = str(e.value)
    assert "rolling_fricton" in msg
    for name in PARAMETERS + ["rolling_model", "cohesion_model"]:
        assert name in msg, name


@pytest.mark.parametrize("kind, allowed", [
    ("normal", ["hertz", "hooke"]),
    ("tangential", ["mindlin", "linear"]),
    ("rolling", ["none", "cdt", "epsd"]),
    ("twisting", ["none", "marshall"]),
    ("cohesion", ["none", "sjkr", "jkr", "dmt"]),
])
def test_unknown_model_lists_the_models(glass, wall, kind, allowed):
    w = cd.World()
    with pytest.raises(ValueError) as e:
        w.set_interaction(glass, wall, restitution=0.5, **{kind + "_model": "bogus"})
    for name in allowed:
        assert re.search(r"\b" + name + r"\b", str(e.value)), (name, str(e.value))


# For each parameter, the keywords that choose a model taking it.
ENABLE = {
    "normal_stiffness": dict(normal_model="hooke"),
    "characteristic_velocity": dict(normal_model="hooke"),
    "tangential_stiffness": dict(tangential_model="linear"),
    "rolling_friction": dict(rolling_model="cdt"),
    "rolling_stiffness": dict(rolling_model="epsd", rolling_friction=0.1),
    "rolling_damping": dict(rolling_model="epsd", rolling_friction=0.1),
    "cohesion_energy_density": dict(cohesion_model="sjkr"),
    "surface_energy": dict(cohesion_model="jkr"),
}


@pytest.mark.parametrize("name", PARAMETERS)
@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf])
def test_bad_value_refused_naming_the_parameter(glass, wall, name, bad):
    w = cd.World()
    with pytest.raises(ValueError, match=name):
        w.set_interaction(glass, wall, restitution=0.5, **ENABLE[name], **{name: bad})


def test_parameter_of_model_not_chosen_and_missing_required(glass, wall):
    w = cd.World()
    with pytest.raises(ValueError, match="rolling_friction"):
        w.set_interaction(glass, wall, restitution=0.5, rolling_friction=0.1)  # rolling_model "none"
    with pytest.raises(ValueError, match="surface_energy"):
        w.set_interaction(glass, wall, restitution=0.5, surface_energy=0.05)
    with pytest.raises(ValueError, match="rolling_friction"):
        w.set_interaction(glass, wall, restitution=0.5, rolling_model="cdt")
    with pytest.raises(ValueError, match="surface_energy"):
        w.set_interaction(glass, wall, restitution=0.5, cohesion_model="jkr")
    with pytest.raises(ValueError, match="cohesion_energy_density"):
        w.set_interaction(glass, wall, restitution=0.5, cohesion_model="sjkr")
    with pytest.raises(ValueError, match="normal_stiffness"):
        w.set_interaction(glass, wall, restitution=0.5, normal_model="hooke")
    with pytest.raises(ValueError, match="hertz"):
        w.set_interaction(glass, wall, restitution=0.5, normal_model="hooke", normal_stiffness=1e4,
                          cohesion_model="jkr", surface_energy=0.05)


def test_contact_models_table():
    table = cd.contact_models()
    assert isinstance(table, list)
    by_key = {(m["kind"], m["name"]): m for m in table}
    for key, params in MODELS.items():
        assert key in by_key, key
        m = by_key[key]
        for field in ("kind", "name", "description", "history", "parameters"):
            assert field in m, (key, field)
        assert isinstance(m["description"], str) and m["description"]
        names = {p["name"] for p in m["parameters"]}
        assert params <= names, (key, names)
        for p in m["parameters"]:
            for field in ("name", "unit", "default", "min", "max", "description"):
                assert field in p, (key, p.get("name"), field)
            assert isinstance(p["unit"], str)
            if p["default"] is not None:
                assert p["min"] <= p["default"] <= p["max"], p
    # The new parameters: non-negative, unbounded above, default 0 (0 = none or derived).
    units = {"normal_stiffness": "N/m", "characteristic_velocity": "m/s", "tangential_stiffness": "N/m",
             "surface_energy": "J/m^2", "cohesion_energy_density": "J/m^3", "rolling_stiffness": "N m/rad"}
    for m in table:
        for p in m["parameters"]:
            if p["name"] in PARAMETERS:
                assert p["min"] == 0.0 and p["max"] == math.inf and p["default"] == 0.0, p
                if p["name"] in units:
                    assert p["unit"].replace(" ", "") == units[p["name"]].replace(" ", ""), p
    # The history each model keeps: none for the memoryless ones.
    assert by_key[("rolling", "cdt")]["history"] == 0 and by_key[("rolling", "epsd")]["history"] > 0
    assert by_key[("twisting", "marshall")]["history"] > 0


def test_contacts_arrays(glass, wall):
    w = cd.World()
    w.set_interaction(glass, wall, restitution=0.5, friction=0.5, rolling_model="cdt", rolling_friction=0.2,
                      twisting_model="marshall", cohesion_model="dmt", surface_energy=0.05)
    w.set_interaction(glass, glass, restitution=0.5)
    w.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=wall)
    t = cd.Template.sphere(radius=0.01, material=glass)
    w.add_body(t, position=(0, 0, rest_height()), velocity=(0.05, 0, 0), angular_velocity=(0, 5, 10))
    w.add_body(t, position=(0.1, 0, 0.5))  # in the air: no contact
    w.dt = 1e-5
    w.step(100)
    c = w.contacts()
    k = len(c["wall"])
    assert k == 1
    assert c["rolling_torque"].shape == (k, 3) and c["twisting_torque"].shape == (k, 3)
    assert c["cohesion_force"].shape == (k,)
    n = c["force"][0] @ c["normal"][0]
    # cdt on the sphere (body a): -mu_r r N' e_y, N' = |F_n + 2 F_pulloff| (dmt: F_pulloff = 4 pi gamma r).
    load = abs(n + 2 * 4 * math.pi * 0.05 * 0.01)
    assert c["rolling_torque"][0] == pytest.approx([0, -0.2 * 0.01 * load, 0], rel=1e-9, abs=1e-15)
    assert c["twisting_torque"][0][2] < 0 and abs(c["twisting_torque"][0][0]) < 1e-15
    assert c["cohesion_force"][0] == pytest.approx(-4 * math.pi * 0.05 * 0.01, rel=1e-12)
    # The default law reports zeros.
    w2 = cd.World()
    w2.set_interaction(glass, wall, restitution=0.5, friction=0.5)
    w2.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=wall)
    w2.add_body(t, position=(0, 0, rest_height()), velocity=(0.05, 0, 0), angular_velocity=(0, 5, 10))
    w2.dt = 1e-5
    w2.step(100)
    c2 = w2.contacts()
    assert len(c2["wall"]) == 1
    assert np.all(c2["rolling_torque"] == 0) and np.all(c2["twisting_torque"] == 0)
    assert np.all(c2["cohesion_force"] == 0)


def test_cdt_rolling_deceleration(glass, wall):
    # A ball rolling without slip on a floor with cdt decelerates at 5/7 mu_r g (I = 2/5 m r^2:
    # dv/dt = -mu_r g m r^2 / (I + m r^2)). E = 1e8 Pa: d0 / r = 3.7e-4 (the lever and overlap
    # corrections), far below the tolerance 1e-2. v from the engine at t_s/4 and 3 t_s/4.
    r, mu_r, v0 = 0.01, 0.2, 0.05
    w = cd.World(gravity=(0, 0, -G))
    w.set_interaction(glass, wall, restitution=0.3, friction=1.0, rolling_model="cdt", rolling_friction=mu_r)
    w.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=wall)
    w.add_body(cd.Template.sphere(radius=r, material=glass), position=(0, 0, rest_height(r)), velocity=(v0, 0, 0),
               angular_velocity=(0, v0 / r, 0))
    w.dt = 2e-5
    decel = 5 / 7 * mu_r * G
    t_s = v0 / decel
    w.step(round(0.25 * t_s / w.dt))
    t1, v1 = w.time, w.body_velocity[0, 0]
    w.step(round(0.5 * t_s / w.dt))
    t2, v2 = w.time, w.body_velocity[0, 0]
    assert (v1 - v2) / (t2 - t1) == pytest.approx(decel, rel=1e-2)


def scene(m, wall, **kw):
    w = cd.World(gravity=(0, 0, -G))
    w.set_interaction(m, m, restitution=0.5, friction=0.5, **kw)
    w.set_interaction(m, wall, restitution=0.5, friction=0.5, **kw)
    w.add_box(lower=(0, 0, 0), upper=(0.1, 0.1, 0.3), material=wall)
    t = cd.Template.sphere(radius=0.01, material=m)
    rng = np.random.default_rng(7)
    for k in range(24):
        w.add_body(t, position=(0.02 + 0.021 * (k % 3), 0.02 + 0.021 * (k // 3 % 3), 0.0105 + 0.0205 * (k // 9)),
                   velocity=rng.uniform(-0.2, 0.2, 3), angular_velocity=rng.uniform(-5, 5, 3))
    w.dt = 2e-5
    w.step(1500)
    return w


@pytest.mark.parametrize("kw", [
    dict(rolling_model="none"),
    dict(normal_model="hertz", tangential_model="mindlin", rolling_model="none", twisting_model="none",
         cohesion_model="none"),
])
def test_default_path_unchanged_bit_for_bit(glass, wall, kw):
    a = scene(glass, wall)
    b = scene(glass, wall, **kw)
    assert a.contact_counts()["sphere_wall"] > 0 and a.contact_counts()["sphere_sphere"] > 0
    for name in ("body_position", "body_velocity", "body_angular_velocity", "body_orientation"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
