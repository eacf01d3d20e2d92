"""Every check of nrc_cli.testing over every registered plant and method."""

from __future__ import annotations

import pytest

from nrc_cli.testing import method_cases, plant_cases

PLANT_CASES = plant_cases()
METHOD_CASES = method_cases()


@pytest.mark.parametrize("check", [c for _, c in PLANT_CASES], ids=[i for i, _ in PLANT_CASES])
def test_plant(check):
    check()


@pytest.mark.parametrize("check", [c for _, c in METHOD_CASES], ids=[i for i, _ in METHOD_CASES])
def test_method(check):
    check()
