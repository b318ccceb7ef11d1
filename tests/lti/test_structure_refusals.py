"""Refusals and degenerate answers of railcar.lti.structure: no bare numpy or Python error, no warning."""

from __future__ import annotations

import numpy as np
import pytest

from railcar.errors import ValidationError
from railcar.lti import controllability_margin, observability_margin, relative_degree_of


def test_relative_degree_of_a_system_without_outputs_is_refused_by_name():
    with pytest.raises(ValidationError, match=r"C .*no rows|at least one output") as caught:
        relative_degree_of(np.eye(2), np.ones((2, 1)), np.zeros((0, 2)))
    assert "(0, 2)" in str(caught.value)


@pytest.mark.parametrize("inputs", [1, 0])
def test_a_zero_pencil_column_is_an_uncontrollable_mode(inputs):
    # A = 0, B = 0: [lambda I - A, B] is the zero matrix at lambda = 0, rank 0 < n: by the PBH test
    # every mode is uncontrollable, so the margin is 0 (not inf), and no division by zero is warned of
    # (the suite runs with filterwarnings = error).
    margin, eigenvalue = controllability_margin(np.zeros((2, 2)), np.zeros((2, inputs)))
    assert margin == 0.0
    assert eigenvalue == 0j


def test_a_zero_pencil_row_is_an_unobservable_mode():
    margin, eigenvalue = observability_margin(np.zeros((2, 2)), np.zeros((1, 2)))
    assert margin == 0.0 and eigenvalue == 0j


def test_a_zero_state_matrix_with_a_full_input_is_controllable():
    # A = 0, B = I: [0 - 0, I] = [0, I] has singular values (1, 1): the ratio is exactly 1.
    margin, _ = controllability_margin(np.zeros((2, 2)), np.eye(2))
    assert margin == pytest.approx(1.0, rel=1e-12)
