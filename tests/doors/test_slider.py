"""SliderParams (presets, validation, JSON), its URDF and its Pinocchio kinematics, and the
``--mechanism slider`` CLI."""

import io
import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import yourdfpy

from doors import (
    MECHANISMS,
    SLIDER_PRESETS,
    InvalidDoorParams,
    InvalidSliderParams,
    SliderKinematics,
    SliderParams,
    UnknownMechanism,
    get_slider_preset,
    mechanism_kind,
    mechanism_urdf,
    slider_urdf,
)
from doors.mechanism import check_mechanism, mechanism_from_dict, sample_mechanism
from doors.urdf.__main__ import main


def sample(seed=0, preset="busybox"):
    return SliderParams.sample(np.random.default_rng(seed), preset)


@pytest.mark.parametrize("preset", sorted(SLIDER_PRESETS))
def test_sampled_sliders_lie_in_the_preset_ranges(preset):
    ranges = get_slider_preset(preset)
    for seed in range(50):
        p = sample(seed, preset)
        assert ranges.travel[0] <= p.travel <= ranges.travel[1]
        assert p.rest_fraction == ranges.rest_fraction
        assert ranges.reach[0] - 1e-12 <= p.reach <= ranges.reach[1] + 1e-12
        if ranges.axis_angles is None:
            assert 0 <= p.axis_angle < math.pi
        else:
            assert p.axis_angle in ranges.axis_angles
        if ranges.track_height is not None:
            assert ranges.track_height[0] - 1e-12 <= p.track_z


def test_busybox_follows_cpp_any_direction_centred_on_its_travel():
    sliders = [sample(seed) for seed in range(300)]
    angles = np.array([p.axis_angle for p in sliders])
    assert angles.min() < 0.2 and angles.max() > math.pi - 0.2
    assert all(p.lower == -p.upper for p in sliders)
    # Drawer-scale presets rest closed and open one way, along a horizontal track.
    cabinet = sample(1, "cabinet")
    assert cabinet.lower == 0 and cabinet.upper == cabinet.travel
    assert abs(math.sin(cabinet.axis_angle)) < 1e-12


def test_sampling_is_deterministic_and_round_trips_through_json():
    assert sample(7) == sample(7) and sample(7) != sample(8)
    p = sample(3, "room")
    assert SliderParams.from_dict(json.loads(json.dumps(p.to_dict()))) == p
    assert mechanism_from_dict("slider", p.to_dict()) == p


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"travel": -0.1}, "travel"),
        ({"rest_fraction": 1.5}, "rest_fraction"),
        ({"axis_angle": 7.0}, "axis_angle"),
        ({"handle_standoff": 0.001}, "handle_standoff"),
        ({"handle_radius": 0.5}, "handle_radius"),
        ({"track_x": 5.0}, "track_x"),
        ({"track_z": -1.0}, "track_z"),
        ({"travel": 3.0}, "track_x"),
        ({"damping": float("nan")}, "damping"),
        ({"slider_color": (2.0, 0.0, 0.0)}, "slider_color"),
        ({"friction": "a lot"}, "friction"),
    ],
)
def test_a_bad_value_names_its_field(change, field):
    with pytest.raises(InvalidSliderParams) as caught:
        sample(2).replace(**change)
    assert caught.value.field == field
    assert isinstance(caught.value, InvalidDoorParams) and isinstance(caught.value, ValueError)


def test_from_dict_names_unknown_and_missing_fields():
    data = sample(2).to_dict()
    with pytest.raises(InvalidSliderParams, match="width: unknown parameter"):
        SliderParams.from_dict({**data, "width": 0.1})
    del data["travel"]
    with pytest.raises(InvalidSliderParams, match="travel: missing"):
        SliderParams.from_dict(data)


def test_the_mechanism_table_names_each_kind():
    assert MECHANISMS == ("door", "slider")
    assert mechanism_kind(sample(1)) == "slider"
    assert isinstance(sample_mechanism("slider", np.random.default_rng(1)), SliderParams)
    with pytest.raises(UnknownMechanism, match="unknown mechanism 'lever'"):
        check_mechanism("lever")


def test_the_urdf_has_the_contracts_names_and_a_physical_inertial():
    p = sample(4)
    root = ET.fromstring(slider_urdf(p))
    assert [link.get("name") for link in root.findall("link")] == ["base", "handle"]
    (joint,) = root.findall("joint")
    assert (joint.get("name"), joint.get("type")) == ("slide", "prismatic")
    limit = joint.find("limit")
    assert float(limit.get("lower")) == pytest.approx(p.lower)
    assert float(limit.get("upper")) == pytest.approx(p.upper)
    handle = root.find("link[@name='handle']/inertial")
    mass = float(handle.find("mass").get("value"))
    assert mass == pytest.approx(p.handle_mass, rel=1e-9)
    a, b, c = (float(handle.find("inertia").get(k)) for k in ("ixx", "iyy", "izz"))
    assert min(a, b, c) > 0 and a + b >= c and a + c >= b and b + c >= a
    assert mechanism_urdf(p) == slider_urdf(p, "slider")
    with pytest.raises(TypeError, match="expects SliderParams"):
        slider_urdf(p.to_dict())


def test_yourdfpy_loads_it_and_the_handle_frame_is_the_grasp_point():
    p = sample(5)
    robot = yourdfpy.URDF.load(io.StringIO(slider_urdf(p)), load_meshes=False)
    robot.update_cfg({"slide": p.upper})
    np.testing.assert_allclose(
        robot.get_transform("handle")[:3, 3], p.rest_point + p.upper * p.axis, atol=1e-9
    )


@pytest.mark.parametrize("preset", sorted(SLIDER_PRESETS))
def test_kinematics_is_the_straight_track(preset):
    p = sample(11, preset)
    k = SliderKinematics(p)
    assert k.q_limits == pytest.approx((p.lower, p.upper))
    q = np.linspace(p.lower, p.upper, 7)
    np.testing.assert_allclose(k.handle_position(q), p.rest_point + q[:, None] * p.axis, atol=1e-9)
    np.testing.assert_allclose(k.slide_axis, p.axis, atol=1e-9)


def test_jacobian_matches_finite_differences_and_shapes_are_vectorised():
    k = SliderKinematics(sample(6))
    q = np.array([[-0.02, 0.0], [0.01, 0.03]])
    step = 1e-6
    numeric = (k.handle_position(q + step) - k.handle_position(q - step)) / (2 * step)
    np.testing.assert_allclose(k.handle_jacobian(q), numeric, atol=1e-7)
    assert k.handle_position(q).shape == (2, 2, 3)
    assert k.handle_rotation(q).shape == (2, 2, 3, 3)
    assert k.handle_position(0.0).shape == (3,)


def test_cli_writes_the_librarys_slider(tmp_path, capsys):
    out = tmp_path / "slider.urdf"
    assert main(["--mechanism", "slider", "--seed", "3", "-o", str(out)]) == 0
    assert out.read_text() == slider_urdf(sample(3))
    assert main(["--mechanism", "slider", "--seed", "3", "--print-params"]) == 0
    params = tmp_path / "slider.json"
    params.write_text(capsys.readouterr().out)
    assert main(["--mechanism", "slider", "--params", str(params)]) == 0
    assert capsys.readouterr().out == out.read_text()
    assert main(["--mechanism", "slider", "--seed", "3", "--format", "mjcf"]) == 0
    assert '<joint name="slide" type="slide"' in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--mechanism", "lever"], "invalid choice: 'lever'"),
        (["--mechanism", "slider", "--preset", "garage"], "unknown preset 'garage'"),
    ],
)
def test_cli_bad_mechanism_or_preset_is_one_line_exit_2(tmp_path, capsys, args, message):
    out = tmp_path / "x.urdf"
    with pytest.raises(SystemExit) as caught:
        main([*args, "-o", str(out)])
    assert caught.value.code == 2
    error = capsys.readouterr().err
    assert message in error and len(error.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_a_door_file_given_as_a_slider_names_the_field(tmp_path, capsys):
    door = tmp_path / "door.json"
    assert main(["--seed", "3", "--print-params"]) == 0
    door.write_text(capsys.readouterr().out)
    with pytest.raises(SystemExit) as caught:
        main(["--mechanism", "slider", "--params", str(door)])
    assert caught.value.code == 2
    assert "unknown parameter" in capsys.readouterr().err
