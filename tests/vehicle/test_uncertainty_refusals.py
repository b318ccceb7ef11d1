"""Refusals of railcar.vehicle.uncertainty: a source that is not a name or a path, corners and points
that do not fit the model."""

from __future__ import annotations

from itertools import product

import numpy as np
import pytest

from railcar.errors import UncertaintyError
from railcar.vehicle import UncertaintyModel, load_uncertainty


@pytest.fixture(scope="module")
def model():
    return load_uncertainty()


@pytest.mark.parametrize("source", [3, 3.0, ["default"], b"default"])
def test_a_source_that_is_not_a_name_or_a_path_is_refused_by_name(source):
    with pytest.raises(UncertaintyError, match=r"uncertainty") as caught:
        load_uncertainty(source)
    assert repr(source) in str(caught.value)


@pytest.mark.parametrize(("keywords", "fragment"), [({"seed": -1, "limit": 1}, "seed"),
                                                    ({"seed": 1.5}, "seed"), ({"limit": 0}, "limit"),
                                                    ({"limit": -3}, "limit"), ({"limit": 2.0}, "limit")])
def test_a_bad_seed_or_limit_of_the_corners_is_refused(model, keywords, fragment):
    with pytest.raises(UncertaintyError, match=fragment):
        model.corners(**keywords)


def test_the_corners_within_the_limit_are_every_one_of_the_cube():
    small = UncertaintyModel.from_toml_string("[parameters]\nM_c = { relative = [-0.2, 0.2] }\n"
                                              "gamma = { interval = [0.05, 0.4] }\nK_y = { relative = [-0.3, 0.3] }\n")
    np.testing.assert_array_equal(small.corners(limit=8), np.array(list(product((0.0, 1.0), repeat=3))))
    chosen = small.corners(seed=0, limit=1)
    assert chosen.shape == (1, 3) and set(chosen.ravel()) <= {0.0, 1.0}


@pytest.mark.parametrize("point", ["short", "long", "nan", "outside", "text"])
def test_a_point_that_is_not_in_the_unit_cube_of_the_model_is_refused(model, default_vehicle, point):
    d = len(model.independent)
    unit = {"short": np.zeros(d - 1), "long": np.zeros(d + 1), "nan": np.full(d, np.nan),
            "outside": np.full(d, 1.5), "text": ["a"] * d}[point]
    with pytest.raises(UncertaintyError, match=r"point"):
        model.values_at(default_vehicle, unit)


def test_the_unit_cube_centre_of_a_symmetric_relative_range_is_the_nominal_vehicle(model, default_vehicle):
    values = model.values_at(default_vehicle, np.full(len(model.independent), 0.5))
    for name, value in zip(model.names, values, strict=True):
        spec = next((p for p in model.parameters if p.name == name), None)
        if spec is not None and spec.same_as is None and spec.kind == "relative" and spec.low == -spec.high:
            assert value == pytest.approx(getattr(default_vehicle, name), rel=1e-12), name
