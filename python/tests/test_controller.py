"""A controller written in Python flown in-process (Scenario.with_controller):
the class a scenario flies in a process of its own
(examples/outside_controller/pd.py) flies the same to the bit."""
import pathlib
import sys

import numpy as np
import pytest

import quadcog

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples" / "outside_controller"))
import pd  # noqa: E402  (after quadcog: it imports the shipped quadcog_controller)

# The scenario's doublets within their first seconds: enough to tell two
# controllers apart, short enough for CI.
SECONDS = 5.0


@pytest.fixture(scope="module")
def in_a_process():
    return quadcog.Scenario.load(str(ROOT / "examples" / "outside_controller" / "paper-pd.toml")).with_duration(SECONDS)


def test_the_same_class_flies_the_same_in_process_and_in_a_process(in_a_process):
    here = in_a_process.with_controller(pd.Pd)
    for model in ["equations", "compound"]:
        a, b = quadcog.fly(in_a_process, model=model), quadcog.fly(here, model=model)
        for name in quadcog.Trajectory.ARRAYS:
            assert np.array_equal(getattr(a, name), getattr(b, name)), (model, name)


def test_the_verdict_under_a_python_controller_passes(in_a_process):
    verdict = quadcog.compare(in_a_process.with_controller(pd.Pd))
    assert verdict.outcome == "PASS", str(verdict)


def test_a_controller_that_raises_stops_the_run_naming_it(in_a_process):
    class Raising(pd.Pd):
        def demand(self, tick, m, r, pilot):
            if tick == 50:
                raise ZeroDivisionError("a bug in the law")
            return super().demand(tick, m, r, pilot)

    with pytest.raises(quadcog.EngineError, match=r"the controller python failed .* at tick 50 .*Raising \(pd\.py 1\) raised in demand\(\): ZeroDivisionError: a bug in the law"):
        quadcog.fly(in_a_process.with_controller(Raising))


def test_what_is_not_a_controller_class_is_refused(in_a_process):
    class NoDemand:
        name, version, output = "x", "1", "demand"

    with pytest.raises(quadcog.InputError, match="has no demand"):
        in_a_process.with_controller(NoDemand)
