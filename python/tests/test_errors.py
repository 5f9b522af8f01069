"""Errors are Python exceptions naming the file and the field."""
import pytest

import quadcog


def test_an_unknown_scenario_is_an_input_error():
    with pytest.raises(quadcog.InputError, match="no scenario"):
        quadcog.Scenario.load("no-such-scenario")


def test_a_bad_field_names_the_file_and_the_field(tmp_path):
    bad = tmp_path / "bad.toml"
    text = (quadcog.data_dir() + "/fixtures/scenarios/paper-payload-0.2kg.toml")
    source = open(text).read().replace("duration = 20.0", "duration = -1.0")
    vehicle = quadcog.data_dir() + "/fixtures/vehicles/"
    bad.write_text(source.replace('"../vehicles/', '"' + vehicle))
    with pytest.raises(quadcog.InputError) as caught:
        quadcog.Scenario.load(str(bad))
    assert caught.value.field == "duration"
    assert caught.value.file == str(bad)


def test_an_unphysical_payload_is_refused_by_field():
    s = quadcog.Scenario.load("paper-payload-0.2kg")
    with pytest.raises(quadcog.InputError) as caught:
        s.with_payload(-0.2, (0.0, 0.0, 0.0))
    assert caught.value.field is not None and "mass" in caught.value.field


def test_an_unknown_model_is_an_input_error():
    with pytest.raises(quadcog.InputError, match="model"):
        quadcog.fly("paper-payload-0.2kg", model="rapier")


def test_a_model_class_without_its_attributes_is_refused():
    class NoOrder:
        name, dt = "no-order", 1e-3

        def reset(self, state):
            return state

        def advance(self, ts, volts, wind):
            return volts

    with pytest.raises(quadcog.InputError) as caught:
        quadcog.compare("paper-payload-0.2kg", engines=[NoOrder])
    assert caught.value.field == "order"
