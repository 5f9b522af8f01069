"""The package's API on the shipped scenarios: the numbers are the command
line's, bit for bit."""
import csv
import json

import numpy as np
import pytest

import quadcog

# Three scenarios the Python verdict must equal the command line's
# verdict.json on, number for number: the paper's (its roll doublet at
# 3 s), one with a payload event (the grasp at 1.5 s), one under the
# geometric controller (its circle from 2 s); each cut short after what
# it is chosen for, to keep CI short.
# How far the roll computed here from the quaternion may be from the
# loop's Euler angle: the same formula in another order of operations,
# a few ulps of a radian.
ROLL_FROM_QUATERNION = 1e-12

VERDICT_SCENARIOS = [("paper-payload-0.2kg", "5"), ("grasp-climb-release", "3"), ("paper-circle-geometric", "4")]


def test_the_shipped_scenarios_are_the_command_lines(cli):
    listed = [line.split()[0] for line in cli("scenarios").stdout.splitlines() if line.strip()]
    assert [name for name, _ in quadcog.scenarios()] == listed


def test_a_scenario_reads_as_its_file_says():
    s = quadcog.Scenario.load("paper-payload-0.2kg")
    assert s.name == "paper-payload-0.2kg"
    assert s.duration == 20.0 and s.ts == 1e-3 and s.ticks == 20000
    assert s.payload == (0.2, (0.02, 0.0, -0.15))
    assert s.models == ["equations", "compound", "welded"]
    assert s.vehicle["mass"] == quadcog.inspect("paper-payload-0.2kg")["mass"]
    r = s.reference
    assert r["t"].shape == (20001,) and r["position"].shape == (20001, 3) and r["euler"].shape == (20001, 3)


def test_changed_copies_leave_the_original_as_it_was():
    s = quadcog.Scenario.load("paper-payload-0.2kg")
    lighter = s.with_payload(0.1, (0.0, 0.01, -0.1))
    short = s.with_duration(2.0)
    assert lighter.payload == (0.1, (0.0, 0.01, -0.1)) and s.payload == (0.2, (0.02, 0.0, -0.15))
    assert short.duration == 2.0 and s.duration == 20.0
    assert s.with_payload(None).payload is None
    assert lighter.vehicle["mass"] < s.vehicle["mass"]


def test_a_flight_is_the_command_lines_run_to_the_bit(cli, tmp_path):
    run = quadcog.fly("paper-payload-0.2kg", model="compound")
    assert run.position.shape == (20001, 3) and run.thrust.shape == (20001, 4) and run.quaternion.shape == (20001, 4)
    # Handed to numpy without a copy: a view of the one buffer.
    assert run.position.base is not None and not run.position.flags["OWNDATA"]
    cli("run", "paper-payload-0.2kg", "--model", "compound", "--out", str(tmp_path))
    with open(tmp_path / "compound-paper-payload-0.2kg.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(run)
    columns = {"t": run.t, "x": run.position[:, 0], "z": run.position[:, 2], "theta": run.euler[:, 1],
               "u": run.velocity[:, 0], "r": run.rates[:, 2], "F1": run.thrust[:, 0], "F4": run.thrust[:, 3]}
    for name, values in columns.items():
        assert np.array_equal(np.array([float(row[name]) for row in rows]), values), name
    # The quaternion is the attitude the Euler angles are of (w first).
    w, x, y, z = run.quaternion[-1]
    phi = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    assert phi == pytest.approx(run.euler[-1, 0], abs=ROLL_FROM_QUATERNION)


@pytest.mark.parametrize("name,seconds", VERDICT_SCENARIOS)
def test_the_verdict_is_the_command_lines_verdict_json(cli, tmp_path, name, seconds):
    scenario = quadcog.Scenario.load(name)
    args = ["compare", name, "--out", str(tmp_path / "cli")]
    if seconds is not None:
        scenario = scenario.with_duration(float(seconds))
        args += ["--duration", seconds]
    verdict = quadcog.compare(scenario)
    cli(*args, check=False)
    with open(tmp_path / "cli" / "verdict.json") as f:
        expected = json.load(f)
    assert verdict.data == expected
    assert verdict.outcome == expected["verdict"].upper()
    assert [m.model for m in verdict.models] == [m["model"] for m in expected["models"]]
    # What report() writes is what the command line wrote.
    files = verdict.report(tmp_path / "py")
    assert any(f.endswith("verdict.json") for f in files)
    assert (tmp_path / "py" / "verdict.json").read_text() == (tmp_path / "cli" / "verdict.json").read_text()
    assert "<table>" in verdict._repr_html_() and verdict.outcome in str(verdict)
    for m in verdict.models:
        # PASS is every column inside its band (a ratio of at most 1); a
        # FAIL by the band has one outside.
        if m.outcome == "PASS":
            assert m.worst_ratio <= 1.0, (m.model, m.ratios)
        if m.outcome == "FAIL" and m.rule == "band":
            assert m.worst_ratio > 1.0, (m.model, m.ratios)
