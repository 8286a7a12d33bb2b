"""URDF generation: names, limits, inertials, validity in independent parsers, the CLI."""

import io
import json
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from hypothesis import given, settings
from hypothesis import strategies as st

from doors import PRESETS, DoorParams, MissingExtra, door_mjcf, door_urdf
from doors.errors import InvalidName
from doors.urdf import box_inertial, combine, cylinder_inertial, is_xml_name, template_folder
from doors.urdf.__main__ import main

ROOT = Path(__file__).resolve().parents[2]


def sample(seed=0, preset="busybox"):
    return DoorParams.sample(np.random.default_rng(seed), preset)


def inertia_is_physical(element):
    moments = [float(element.get(k)) for k in ("ixx", "iyy", "izz")]
    a, b, c = moments
    return min(moments) > 0 and a + b >= c and a + c >= b and b + c >= a


def check_urdf(text, params):
    root = ET.fromstring(text)
    links = [link.get("name") for link in root.findall("link")]
    joints = {joint.get("name"): joint for joint in root.findall("joint")}
    assert links == ["base", "door", "handle"]
    assert len(set(links)) == len(links) and set(joints) == {"hinge", "handle_mount"}
    hinge = joints["hinge"]
    assert hinge.get("type") == "revolute"
    assert hinge.find("parent").get("link") == "base" and hinge.find("child").get("link") == "door"
    axis = np.array([float(v) for v in hinge.find("axis").get("xyz").split()])
    assert np.linalg.norm(axis) == pytest.approx(1.0)
    limit = hinge.find("limit")
    assert float(limit.get("lower")) == 0.0
    assert float(limit.get("upper")) == pytest.approx(params.opening_limit)
    assert float(limit.get("effort")) > 0 and float(limit.get("velocity")) > 0
    assert hinge.find("dynamics") is not None
    for link in root.findall("link"):
        inertial = link.find("inertial")
        assert float(inertial.find("mass").get("value")) > 0
        assert inertia_is_physical(inertial.find("inertia"))
        for geometry in link.iter("geometry"):
            assert geometry.find("mesh") is None  # primitives only


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_structure_names_and_inertials(preset):
    for seed in range(5):
        params = sample(seed, preset)
        check_urdf(door_urdf(params), params)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), preset=st.sampled_from(sorted(PRESETS)))
def test_every_sampled_door_loads_in_pinocchio_and_yourdfpy(seed, preset):
    params = sample(seed, preset)
    text = door_urdf(params)
    model = pin.buildModelFromXML(text)
    assert model.nq == 1 and model.existFrame("handle")
    assert model.lowerPositionLimit[0] < model.upperPositionLimit[0]
    robot = yourdfpy.URDF.load(io.StringIO(text))
    assert robot.validate()
    check_urdf(text, params)


def test_masses_follow_the_densities():
    params = sample(2)
    root = ET.fromstring(door_urdf(params))
    door = root.find("link[@name='door']/inertial/mass")
    handle = root.find("link[@name='handle']/inertial/mass")
    assert float(door.get("value")) == pytest.approx(params.door_mass, rel=1e-9)
    assert float(handle.get("value")) == pytest.approx(params.handle_mass, rel=1e-9)


def test_combined_inertia_matches_the_parallel_axis_theorem():
    # Two equal cubes side by side along x form a 2:1:1 box.
    cube = [box_inertial(1.0, (1, 1, 1), (x, 0, 0)) for x in (-0.5, 0.5)]
    union = combine(cube)
    expected = box_inertial(2.0, (2, 1, 1), (0, 0, 0))
    assert union.com == pytest.approx((0, 0, 0))
    assert (union.ixx, union.iyy, union.izz) == pytest.approx(
        (expected.ixx, expected.iyy, expected.izz)
    )
    rod = cylinder_inertial(3.0, 0.1, 2.0, (0, 0, 0))
    assert rod.izz == pytest.approx(3.0 * 0.01 / 2)


def test_cli_writes_the_same_urdf_as_the_library(tmp_path):
    out = tmp_path / "door.urdf"
    assert main(["--preset", "cabinet", "--seed", "3", "-o", str(out)]) == 0
    assert out.read_text() == door_urdf(sample(3, "cabinet"))


def test_cli_writes_the_same_mjcf_as_the_library(tmp_path):
    out = tmp_path / "door.xml"
    assert main(["--preset", "cabinet", "--seed", "3", "--format", "mjcf", "-o", str(out)]) == 0
    assert out.read_text() == door_mjcf(sample(3, "cabinet"))


def test_mjcf_without_mujoco_names_the_extra(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco now raises ImportError
    with pytest.raises(MissingExtra, match=r"pip install 'ssnp-doors\[physics\]'"):
        door_mjcf(sample(0))
    out = tmp_path / "door.xml"
    with pytest.raises(SystemExit) as exit_info:
        main(["--format", "mjcf", "-o", str(out)])
    err = capsys.readouterr().err
    assert exit_info.value.code == 2 and err.count("\n") == 1 and "ssnp-doors[physics]" in err
    assert not out.exists()


def test_cli_unknown_format_is_one_line_exit_2(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--format", "sdf"])
    err = capsys.readouterr().err
    assert exit_info.value.code == 2 and err.count("\n") == 1 and "invalid choice" in err


def test_cli_params_round_trip(tmp_path, capsys):
    assert main(["--seed", "4", "--print-params"]) == 0
    params_file = tmp_path / "p.json"
    params_file.write_text(capsys.readouterr().out)
    assert main(["--params", str(params_file)]) == 0
    assert capsys.readouterr().out == door_urdf(sample(4))


def run_cli(*args, cwd=None):
    """``python -m doors.urdf`` of this checkout, wherever the package is installed from."""
    return subprocess.run(
        [sys.executable, "-m", "doors.urdf", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--preset", "garage"], "unknown preset"),
        (["--params", "missing.json"], "cannot read"),
        (["--params", "bad.json"], "not valid JSON"),
        (["--params", "impossible.json"], "width: must be positive"),
        (["--seed", "x"], "invalid int"),
        (["--seed", "-1"], "argument --seed: must be a non-negative integer, got -1"),
        (["--name", 'a"b<c'], "name 'a\"b<c' is not an XML name"),
        (["--name", 'a"b<c', "--format", "mjcf"], "is not an XML name"),
        (["--name", ""], "name '' is not an XML name"),
        (["--params", "door.json", "--preset", "cabinet"], "--params gives the door"),
        (["--params", "door.json", "--seed", "3"], "--params gives the door"),
        (["--print-params", "-o", "-"], "would both write to stdout"),
    ],
)
def test_cli_errors_are_one_line_exit_2_and_leave_no_file(tmp_path, args, message):
    (tmp_path / "bad.json").write_text("{not json")
    impossible = sample(0).to_dict() | {"width": -1}
    (tmp_path / "impossible.json").write_text(json.dumps(impossible))
    (tmp_path / "door.json").write_text(json.dumps(sample(0).to_dict()))
    result = run_cli("-o", "out.urdf", *args, cwd=tmp_path)
    assert result.returncode == 2
    assert message in result.stderr
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) <= 2
    assert not (tmp_path / "out.urdf").exists() and not (tmp_path / "-").exists()


@pytest.mark.parametrize("name", ["door", "my_door-2.v1", "_x", "ns:door", "Tür", "門"])
def test_any_xml_name_names_the_robot(name):
    assert is_xml_name(name)
    assert ET.fromstring(door_urdf(sample(0), name)).get("name") == name


@pytest.mark.parametrize("name", ["", "a b", 'a"b', "a<b", "a&b", "2door", "-x", ".x", None, 3])
def test_a_name_that_is_not_an_xml_name_is_refused(name):
    assert not is_xml_name(name)
    with pytest.raises(InvalidName) as caught:
        door_urdf(sample(0), name)
    assert isinstance(caught.value, ValueError) and caught.value.value == name
    with pytest.raises(InvalidName):
        door_mjcf(sample(0), name)


def test_cli_output_dash_is_stdout(tmp_path):
    result = run_cli("--seed", "3", "-o", "-", cwd=tmp_path)
    assert (result.returncode, result.stderr) == (0, "")
    assert result.stdout == door_urdf(sample(3))
    assert list(tmp_path.iterdir()) == []  # no file called "-"


def test_cli_output_into_a_missing_folder_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["-o", str(tmp_path / "missing" / "door.urdf")])
    err = capsys.readouterr().err
    assert exit_info.value.code == 2 and err.count("\n") == 1
    assert f"folder {tmp_path / 'missing'} does not exist" in err
    assert list(tmp_path.iterdir()) == []  # the folder is not created


def test_cli_params_or_preset_and_seed_give_the_door(tmp_path, capsys):
    """--preset and --seed choose a sampled door; --params alone gives the door's file."""
    params_file = tmp_path / "door.json"
    params_file.write_text(json.dumps(sample(5, "room").to_dict()))
    assert main(["--params", str(params_file), "--name", "room_door"]) == 0
    assert capsys.readouterr().out == door_urdf(sample(5, "room"), "room_door")
    assert main(["--preset", "room", "--seed", "5"]) == 0
    assert capsys.readouterr().out == door_urdf(sample(5, "room"))


def test_templates_come_from_the_checkout_folder():
    assert Path(str(template_folder())) == ROOT / "urdf_templates"


def test_docs_show_the_message_a_missing_extra_prints():
    text = " ".join((ROOT / "docs" / "urdf.md").read_text(encoding="utf-8").split())
    assert f"`{MissingExtra('mujoco', 'physics')}`" in text
