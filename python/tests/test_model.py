"""A model written in Python, judged in-process as an outside engine is:
the example (examples/python_model/rigid_body.py) PASSes, its two faults
FAIL by the rules that catch them, and one that raises stops the study."""
import numpy as np
import pytest

import quadcog
import rigid_body

# The paper's doublets within their first 5 s: the example flies each run
# in seconds (a numpy step costs tens of microseconds).
SECONDS = 5.0

# How far the example's O may be from the reference's over those 5 s, m:
# explicit Euler at 1 ms against RK4 (measured 2.3 mm). A sanity bound on
# the example's flight, not a judgement of it: the inertia fault stays
# inside it too (2.2 mm), and only the verdict tells the two apart.
EXAMPLE_POSITION_ERROR = 1e-2


@pytest.fixture(scope="module")
def scenario():
    return quadcog.Scenario.load("paper-payload-0.2kg").with_duration(SECONDS)


def judged(scenario, model):
    verdict = quadcog.compare(scenario, models=[model.name], engines=[model])
    return verdict, verdict.model(model.name)


def test_the_example_model_passes(scenario):
    verdict, m = judged(scenario, rigid_body.RigidBody)
    assert verdict.outcome == "PASS" and m.outcome == "PASS" and m.rule == "band", m.reason
    assert m.engine_dt[0] == rigid_body.RigidBody.dt


def test_a_flipped_reaction_sign_fails_by_the_flows(scenario):
    verdict, m = judged(scenario, rigid_body.ReactionSignFlipped)
    assert verdict.outcome == "FAIL" and m.outcome == "FAIL" and m.rule == "flows", m.reason


def test_the_inertia_about_o_fails_by_the_band(scenario):
    verdict, m = judged(scenario, rigid_body.InertiaAboutO)
    assert verdict.outcome == "FAIL" and m.outcome == "FAIL" and m.rule == "band", m.reason
    assert m.worst_ratio > 1.0


def test_the_example_flies_as_the_reference_does_within_its_own_error(scenario):
    run = quadcog.fly(scenario, model="rigid-body", engines=[rigid_body.RigidBody])
    reference = quadcog.fly(scenario)
    assert np.abs(run.position - reference.position).max() < EXAMPLE_POSITION_ERROR


def test_a_model_that_raises_is_an_engine_error_naming_the_call(scenario):
    class Raising(rigid_body.RigidBody):
        name = "raising"

        def advance(self, ts, volts, wind):
            if self.calls == 100:
                raise ValueError("a bug in the model")
            self.calls += 1
            return super().advance(ts, volts, wind)

        def reset(self, state):
            self.calls = 0
            return super().reset(state)

    with pytest.raises(quadcog.EngineError, match=r"raising failed .* at tick 101 .*raised in advance\(\): ValueError: a bug in the model"):
        quadcog.compare(scenario, models=["raising"], engines=[Raising])


def test_a_short_answer_is_refused_in_one_line(scenario):
    class Short(rigid_body.RigidBody):
        name = "short"

        def advance(self, ts, volts, wind):
            return super().advance(ts, volts, wind)[:13]

    with pytest.raises(quadcog.EngineError, match=r"advance\(\) answered 13 numbers, not the 17 of a state frame"):
        quadcog.fly(scenario, model="short", engines=[Short])
