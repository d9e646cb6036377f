"""Pinned full-precision values of bnp.evaluate: a silent change of the numbers fails here, even one that keeps
every identity the other tests check."""

import json
import math

import pytest

import bnp
from pinned import FILE, POINTS, compute

RECORD = json.loads(FILE.read_text())


def test_the_pinned_values_belong_to_this_model_version():
    """The numbers may change only with a new MODEL_VERSION (and the file rewritten by tests/pinned.py)."""
    assert RECORD["model_version"] == bnp.MODEL_VERSION, (
        f"MODEL_VERSION is {bnp.MODEL_VERSION} but the pinned values are of {RECORD['model_version']}: rewrite "
        f"them with python tests/pinned.py --write and say in the commit why the numbers changed")
    assert RECORD["points"] == json.loads(json.dumps(POINTS))


@pytest.mark.parametrize("point", sorted(POINTS))
def test_every_output_equals_its_pinned_value_to_1e_12(point):
    now = compute()[point]
    pinned = RECORD["values"][point]
    assert set(now) == set(pinned)
    for name, value in pinned.items():
        got = now[name]
        if math.isinf(value) or math.isnan(value):
            assert got == value or (math.isnan(value) and math.isnan(got)), (point, name, got, value)
        else:
            assert got == pytest.approx(value, rel=1e-12, abs=1e-300), (point, name, got, value)
