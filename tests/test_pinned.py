"""Pinned full-precision values of bnp.evaluate: a silent change of the numbers fails here, even one that keeps
every identity the other tests check."""

import json
import math

import pytest

import bnp
from pinned import CRITICAL_POINTS, FILE, POINTS, THRESHOLD_POINTS, compute, compute_thresholds

RECORD = json.loads(FILE.read_text())


def test_the_pinned_values_belong_to_this_model_version():
    """The numbers may change only with a new MODEL_VERSION (and the file rewritten by tests/pinned.py)."""
    assert RECORD["model_version"] == bnp.MODEL_VERSION, (
        f"MODEL_VERSION is {bnp.MODEL_VERSION} but the pinned values are of {RECORD['model_version']}: rewrite "
        f"them with python tests/pinned.py --write and say in the commit why the numbers changed")
    assert RECORD["points"] == json.loads(json.dumps(POINTS))
    assert RECORD["threshold_points"] == json.loads(json.dumps(THRESHOLD_POINTS))
    assert RECORD["critical_points"] == json.loads(json.dumps(CRITICAL_POINTS))


def same(point, pinned, now):
    assert set(now) == set(pinned)
    for name, value in pinned.items():
        got = now[name]
        if math.isinf(value) or math.isnan(value):
            assert got == value or (math.isnan(value) and math.isnan(got)), (point, name, got, value)
        else:
            assert got == pytest.approx(value, rel=1e-12, abs=1e-300), (point, name, got, value)


@pytest.mark.parametrize("point", sorted(POINTS))
def test_every_output_equals_its_pinned_value_to_1e_12(point):
    same(point, RECORD["values"][point], compute()[point])


def test_thresholds_and_critical_size_ratios_equal_their_pinned_values_to_1e_12():
    now = compute_thresholds()
    assert set(now) == set(RECORD["threshold_values"])
    for point, pinned in RECORD["threshold_values"].items():
        same(point, pinned, now[point])
