"""ALVINN's output code: a curvature as a Gaussian hill over 45 units, and back."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from nrc_cli.nets.hill import Hill


@settings(max_examples=100, deadline=None)
@given(st.floats(-0.038, 0.038))  # a unit or more from either end of the row
def test_a_hill_decodes_to_the_curvature_it_encodes(kappa):
    hill = Hill()
    target = hill.encode(kappa)
    assert target.shape == (1, 45) and -1.0 <= target.min() and target.max() <= 1.0
    assert abs(hill.decode(target)[0] - kappa) < 1e-6 * hill.step  # a clean hill reads back exactly
    if abs(kappa) < 0.032:  # four units from the ends: the whole profile on the row
        assert np.sum(target[0] >= 2 * np.exp(-2) - 1 - 1e-12) in (8, 9)  # the 9-unit profile


def test_units_off_counts_output_units_and_a_flat_row_reads_as_its_first_peak():
    hill = Hill()
    k = np.array([0.0, 0.01])
    out = hill.encode(k + 2 * hill.step)  # every hill two units to the right
    assert np.allclose(hill.units_off(out, k), 2.0, atol=0.05)
    assert hill.decode(np.zeros((1, 45)))[0] == -hill.kappa_max
