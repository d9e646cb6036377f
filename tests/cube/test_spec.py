"""Study specs: parsing, defaults, normalisation and hash, and every class of validation error."""

import numpy as np
import pytest

from bnp.cube.spec import SpecError, load_spec, parse_spec

MINIMAL = """
name = "mini"
[axes]
e = 0.95
phi = 0.5
size_ratio = 2.5
density_ratio = [0.5, 1.0, 2.0]
"""


def problems(text):
    with pytest.raises(SpecError) as info:
        parse_spec(text, "s.toml")
    for p in info.value.problems:
        assert "\n" not in p and p.startswith("s.toml: ")
    return info.value.problems


def test_minimal_spec_fills_documented_defaults():
    s = parse_spec(MINIMAL)
    assert s.dims == ("density_ratio",) and s.shape == (3,)
    assert [a.name for a in s.axes] == ["e", "phi", "phi_ratio", "size_ratio", "density_ratio"]
    assert s.model["dimension"] == 3 and s.model["temperature"] == "barrat-trizac"
    assert s.shaking == {"Gamma": 5.0, "frequency": 50.0, "bed_height": 10.0, "amplitude_ratio": 0.01}
    phi_ratio = next(a for a in s.axes if a.name == "phi_ratio")
    assert phi_ratio.scalar and phi_ratio.values[0] == 1e-8


def test_ranges_expand_linearly_and_logarithmically():
    s = parse_spec(MINIMAL.replace("density_ratio = [0.5, 1.0, 2.0]",
                                   "density_ratio = { start = 0.1, stop = 10, num = 5, log = true }")
                   .replace("e = 0.95", "e = { start = 0.9, stop = 1.0, num = 3 }"))
    axes = {a.name: a.values for a in s.axes}
    np.testing.assert_allclose(axes["density_ratio"], [0.1, 10**-0.5, 1, 10**0.5, 10])
    np.testing.assert_allclose(axes["e"], [0.9, 0.95, 1.0])


def test_hash_ignores_title_and_formatting_but_not_numbers():
    a = parse_spec(MINIMAL)
    b = parse_spec('title = "another title"\n' + MINIMAL.replace("e = 0.95", "e   =   0.95   # comment"))
    c = parse_spec(MINIMAL.replace("e = 0.95", "e = 0.96"))
    d = parse_spec(MINIMAL + "\n[model]\ntemperature = 'equipartition'\n")
    assert a.hash == b.hash and len({a.hash, c.hash, d.hash}) == 3
    assert a.filename == f"mini-{a.hash}.nc"


@pytest.mark.parametrize("change, expected", [
    (("name = \"mini\"", ""), "name: missing"),
    (("name = \"mini\"", "name = \"Bad Name!\""), "name: found 'Bad Name!'"),
    (("e = 0.95", "e = 1.5"), "axes.e: found 1.5; allowed 0 <= e <= 1"),
    (("e = 0.95", "e = []"), "axes.e: found an empty list"),
    (("e = 0.95", "e = [0.9, 0.8, 0.95]"), "not strictly monotonic"),
    (("e = 0.95", "e = [0.9, 0.9]"), "not strictly monotonic"),
    (("e = 0.95", "e = 'high'"), "axes.e: found 'high'; allowed a number, a list of numbers"),
    (("e = 0.95", "e = [0.9, 'x']"), "found 'x' in the list"),
    (("phi = 0.5", "phi = { start = 0.1, stop = 0.5 }"), "axes.phi: missing num"),
    (("phi = 0.5", "phi = { start = 0.1, stop = 0.5, num = 0 }"), "axes.phi.num: found 0"),
    (("phi = 0.5", "phi = { start = 0.1, stop = 0.5, num = 3, step = 1 }"), "unknown key(s) step"),
    (("phi = 0.5", "phi = { start = 0.0, stop = 0.5, num = 3, log = true }"), "axes.phi.start: found 0.0"),
    (("phi = 0.5", "phi = { start = 0.5, stop = 0.5, num = 3 }"), "start = stop"),
    (("size_ratio = 2.5", "size_ratio = -1"), "axes.size_ratio: found -1"),
    (("size_ratio = 2.5", ""), "axes.size_ratio: missing"),
    (("density_ratio = [0.5, 1.0, 2.0]", ""), "neither density_ratio nor mass_ratio"),
    (("density_ratio = [0.5, 1.0, 2.0]", "density_ratio = 1.0\nmass_ratio = 2.0"), "both density_ratio and mass_ratio"),
    (("[axes]", "[axes]\ntemperature = 3"), "axes.temperature: unknown axis"),
    (("name = \"mini\"", "name = \"mini\"\ncolour = 'red'"), "colour: unknown key"),
])
def test_each_validation_error_names_file_key_and_what_is_allowed(change, expected):
    found = problems(MINIMAL.replace(*change))
    assert any(expected in p for p in found), found


@pytest.mark.parametrize("extra, expected", [
    ("[model]\ndimension = 4", "model.dimension: found 4; allowed 2, 3"),
    ("[model]\ntemperature = 'maxwell'", "model.temperature: found 'maxwell'"),
    ("[model]\ne_ss = 1.2", "model.e_ss: found 1.2"),
    ("[model]\ndrag = 1", "model.drag: unknown key"),
    ("[shaking]\nGamma = -5", "shaking.Gamma: found -5"),
    ("[shaking]\nfrequency = 'fast'", "shaking.frequency: found 'fast'; allowed a number"),
    ("[output]\nvariables = ['F_net', 'nonsense']", "unknown variable 'nonsense'"),
    ("[output]\nchunks = { e = 0 }", "output.chunks.e: found 0"),
])
def test_validation_of_the_other_sections(extra, expected):
    found = problems(MINIMAL + "\n" + extra + "\n")
    assert any(expected in p for p in found), found


def test_several_errors_are_all_reported():
    text = MINIMAL.replace("e = 0.95", "e = 2").replace("phi = 0.5", "phi = -1") + "\n[model]\ndimension = 7\n"
    found = problems(text)
    assert len(found) == 3


def test_not_toml_and_missing_file(tmp_path):
    assert "not valid TOML" in problems("name = ")[0]
    with pytest.raises(SpecError, match="no such file"):
        load_spec(tmp_path / "absent.toml")


def test_the_recorded_only_frequency_does_not_change_the_hash_but_gamma_does():
    a = parse_spec(MINIMAL)
    b = parse_spec(MINIMAL + "\n[shaking]\nfrequency = 20.0\n")
    c = parse_spec(MINIMAL + "\n[shaking]\nGamma = 3.0\n")
    assert a.hash == b.hash != c.hash and b.shaking["frequency"] == 20.0
    assert "frequency" not in a.model_options() and a.model_options()["Gamma"] == 5.0


def test_spec_defaults_are_the_evaluate_signature_defaults():
    """One source: bnp.defaults gives the spec's [model] and [shaking] defaults and bnp.evaluate's."""
    import inspect

    import bnp
    from bnp.defaults import MODEL_DEFAULTS, SHAKING_DEFAULTS

    sig = inspect.signature(bnp.evaluate).parameters
    opts = parse_spec(MINIMAL).model_options()
    for name, value in {**MODEL_DEFAULTS, **SHAKING_DEFAULTS}.items():
        if name in sig:
            assert sig[name].default == value == opts[name], name
