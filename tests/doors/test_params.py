"""DoorParams: presets, validation, JSON round trip."""

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from doors import PRESETS, DoorParams, InvalidDoorParams, UnknownPreset, get_preset


def sample(seed=0, preset="busybox"):
    return DoorParams.sample(np.random.default_rng(seed), preset)


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_sampled_doors_lie_in_the_preset_ranges(preset):
    ranges = get_preset(preset)
    for seed in range(50):
        p = sample(seed, preset)
        assert ranges.width[0] <= p.width <= ranges.width[1]
        assert ranges.height[0] <= p.height <= ranges.height[1]
        assert ranges.opening_limit[0] <= p.opening_limit <= ranges.opening_limit[1]
        fraction = p.handle_offset / p.width
        assert fraction <= ranges.handle_offset_fraction[1] + 1e-12
        if ranges.handle_height is not None:
            assert ranges.handle_height[0] - 1e-12 <= p.handle_height
            assert p.handle_height <= ranges.handle_height[1] + 1e-12


def test_room_preset_matches_doorgym_ranges():
    room = get_preset("room")
    assert room.width == (0.75, 1.20) and room.height == (2.00, 2.50)
    assert room.handle_height == (0.86, 1.22)


def test_both_hinge_sides_and_varied_offsets_are_sampled():
    doors = [sample(seed) for seed in range(200)]
    assert {p.hinge_side for p in doors} == {"left", "right"}
    fractions = np.array([p.handle_offset / p.width for p in doors])
    # The offset is a real unknown, independent of the width.
    assert fractions.min() < 0.6 and fractions.max() > 0.85
    widths = np.array([p.width for p in doors])
    assert abs(np.corrcoef(widths, fractions)[0, 1]) < 0.3


def test_sampling_is_deterministic_given_the_generator():
    assert sample(7) == sample(7)
    assert sample(7) != sample(8)


def test_round_trip_through_json():
    p = sample(3)
    again = DoorParams.from_dict(json.loads(json.dumps(p.to_dict())))
    assert again == p


def test_derived_quantities():
    p = sample(5)
    assert p.hinge_x == pytest.approx(p.door_x - p.hinge_sign * p.width / 2)
    assert p.handle_grasp_radius == pytest.approx(math.hypot(p.handle_offset, p.handle_standoff))
    assert p.door_mass == pytest.approx(p.density * p.width * p.height * p.thickness)
    assert p.handle_mass > 0


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("width", 0.0),
        ("width", -0.1),
        ("height", float("nan")),
        ("thickness", float("inf")),
        ("handle_offset", 10.0),
        ("handle_height", 5.0),
        ("opening_limit", 0.0),
        ("opening_limit", 3.5),
        ("hinge_side", "up"),
        ("door_color", (1.2, 0.0, 0.0)),
        ("door_color", (0.1, 0.2)),
        ("damping", -1.0),
        ("width", "wide"),
        ("width", True),
        ("door_x", 5.0),
    ],
)
def test_invalid_values_raise_naming_the_field(field, value):
    with pytest.raises(InvalidDoorParams) as info:
        sample(1).replace(**{field: value})
    assert info.value.field == field
    assert field in str(info.value)


def test_unknown_and_missing_keys_in_dicts():
    data = sample(1).to_dict()
    with pytest.raises(InvalidDoorParams, match="colour"):
        DoorParams.from_dict({**data, "colour": 1})
    del data["width"]
    with pytest.raises(InvalidDoorParams, match="width: missing"):
        DoorParams.from_dict(data)
    with pytest.raises(InvalidDoorParams):
        DoorParams.from_dict([1, 2])


def test_from_dict_fills_in_exactly_the_defaults_its_docstring_names():
    """The fields with a default may be left out of a dict; the docstring says which, and what
    they become, as the code does."""
    defaults = {
        f.name: f.default
        for f in dataclasses.fields(DoorParams)
        if f.default is not dataclasses.MISSING
    }
    doc = " ".join(DoorParams.from_dict.__doc__.split())
    for name, value in defaults.items():
        shown = ", ".join(f"{v:g}" for v in value) if isinstance(value, tuple) else f"{value:g}"
        assert f"``{name}`` ({shown})" in doc, name
    data = sample(2).to_dict()
    given_only = {k: v for k, v in data.items() if k not in defaults}
    assert DoorParams.from_dict(given_only) == sample(2).replace(**defaults)
    for name in given_only:  # every other field is required
        with pytest.raises(InvalidDoorParams, match=f"{name}: missing"):
            DoorParams.from_dict({k: v for k, v in given_only.items() if k != name})


def test_unknown_preset():
    with pytest.raises(UnknownPreset, match="preset"):
        sample(0, "garage")
    assert issubclass(UnknownPreset, InvalidDoorParams)
    assert issubclass(InvalidDoorParams, ValueError)


numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-5, 5),
    st.text(max_size=3),
    st.none(),
    st.booleans(),
)


@settings(max_examples=300, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    field=st.sampled_from(sorted(sample(0).to_dict())),
    value=numbers,
)
def test_arbitrary_values_either_validate_or_raise_invalid_door_params(seed, field, value):
    base = sample(seed % 1000)
    try:
        door = base.replace(**{field: value})
    except InvalidDoorParams:
        return
    # Whatever was accepted is a buildable door: the checks hold.
    assert door.handle_offset + door.handle_radius <= door.width
    assert 0 < door.opening_limit <= math.pi
