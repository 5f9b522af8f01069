"""The outside engines under the verdict, in CI (docs/engines.md).

On physical vehicles, MuJoCo and Drake fly against the equation model and
must PASS the verdict over the whole run; FAIL with a 1e-5 slip of a part's
mass in the vehicle they are handed, by the band; and FAIL with each fault
their adapters make on purpose (a flipped reaction sign, the thrust at O
instead of J_i), by the rules FAULTS names. Then both fly a scenario this script
writes and that is not shipped (another payload, other gains and
reference), and must PASS; MuJoCo flies the two flights through pi of
fixtures/tumbling/ and must PASS them, and FAIL with a 1e-5 slip. Prints the table docs/engines.md holds
(--markdown) and exits 1 if any check fails.
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# (scenario, seconds flown, engines, the part whose mass is slipped): the
# Crazyflie as shipped (no effect), with lagged motors, and with every
# effect (MuJoCo alone: Drake's adapter has no air loads).
CASES = [
    ("crazyflie-plus-payload", 4.0, ["mujoco", "drake"], "base_link"),
    ("fixtures/engines/crazyflie-lagged.toml", None, ["mujoco", "drake"], "base_link"),
    ("fixtures/engines/crazyflie-effects.toml", 3.0, ["mujoco"], "base_link"),
    # The paper's vehicle, whose centre MuJoCo refuses: flown with the mend
    # of docs/interop.md (Drake validates inertia: none).
    ("paper-payload-0.2kg", 3.0, ["mujoco"], "centre"),
]

# The slip each engine must be caught with: 1e-5 of a part's mass.
SLIP = "mass=1.00001"

# Each fault and the rules expected to catch it. A flipped reaction sign
# turns the yaw loop into positive feedback: the flow amplifies (the flows
# rule). Thrust at O takes away the rotors' roll and pitch moments: the
# flow amplifies and the attitude leaves the band within the same tenth of
# a second, and the verdict names the rule whose tick comes first (the band
# with MuJoCo and lagged motors, the flows otherwise).
FAULTS = [("reaction-sign", ("the flows differ",)), ("thrust-at-o", ("the flows differ", "exceeds its band"))]

LINE = re.compile(r"^(PASS|FAIL|INCONCLUSIVE) (\S+) vs equations over (\S+): (.*)$")


def compare(binary, scenario, duration, engines, out, slips=(), fault=None):
    args = [binary, "compare", scenario, "--models", ",".join(["equations"] + engines), "--out", out]
    if duration:
        args += ["--duration", str(duration)]
    for s in slips:
        args += ["--slip", s]
    env = dict(os.environ)
    env.pop("QUADCOG_ENGINE_FAULT", None)
    if fault:
        env["QUADCOG_ENGINE_FAULT"] = fault
    start = time.time()
    p = subprocess.run(args, cwd=ROOT, env=env, capture_output=True, text=True)
    lines = {}
    for line in p.stdout.splitlines():
        m = LINE.match(line)
        if m:
            lines[m.group(2)] = (m.group(1), m.group(4))
    if p.returncode == 2:
        sys.exit(f"engines-check: {' '.join(args)}: {p.stderr.strip()}")
    return lines, time.time() - start


def unshipped(tmp):
    """A scenario written here: the Crazyflie with a 3 g payload forward and
    right, gains 20 % softer, a descent and a pitch doublet."""
    vehicle = ROOT / "fixtures/vehicles/crazyflie2-plus.toml"
    path = Path(tmp) / "crazyflie-unshipped.toml"
    path.write_text(
        f'name = "crazyflie-unshipped"\nvehicle = "{vehicle}"\nduration = 3.0\n'
        "[payload]\nmass = 0.003\nposition = [0.006, -0.004, -0.015]\n"
        "[gains]\naltitude = { kp = 0.04, ki = 0.006, kd = 0.008 }\n"
        "roll = { kp = 4.3e-4, ki = 6.5e-5, kd = 8.6e-5 }\npitch = { kp = 4.3e-4, ki = 6.5e-5, kd = 8.6e-5 }\n"
        "yaw = { kp = 2.5e-3, ki = 3.8e-4, kd = 5.1e-4 }\n"
        "[reference]\nz = [{ kind = \"step\", start = 0.3, amplitude = -0.3 }]\n"
        "theta = [{ kind = \"doublet\", start = 1.0, width = 0.6, amplitude = 0.15 }]\n"
    )
    return str(path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quadcog", default=str(ROOT / "target/release/quadcog"))
    parser.add_argument("--markdown", action="store_true", help="print the table as markdown")
    args = parser.parse_args()
    rows, failures = [], []
    with tempfile.TemporaryDirectory() as tmp:
        n = 0

        def check(label, scenario, duration, engines, expect, rule=None, **kw):
            nonlocal n
            n += 1
            lines, seconds = compare(args.quadcog, scenario, duration, engines, f"{tmp}/{n}", **kw)
            for e in engines:
                outcome, text = lines.get(e, ("MISSING", "no verdict line"))
                ok = outcome == expect and (rule is None or any(r in text for r in rule))
                rows.append((Path(scenario).name.removesuffix(".toml"), e, label, outcome, text, f"{seconds:.1f}", ok))
                if not ok:
                    failures.append(f"{scenario} {e} {label}: expected {expect} ({rule}), got {outcome}: {text}")

        for scenario, duration, engines, part in CASES:
            check("as it is", scenario, duration, engines, "PASS")
            check("1e-5 slip of the body's mass", scenario, duration, engines, "FAIL", ("exceeds its band",),
                  slips=[f"{e}:part.{part}.{SLIP}" for e in engines])
            for fault, rule in FAULTS:
                check(f"fault {fault}", scenario, duration, engines, "FAIL", rule, fault=fault)
        # The mend matters: the compiler's placeholder kept in place of the
        # exact inertia of the paper's centre is caught.
        check("fault placeholder-inertia", "paper-payload-0.2kg", 3.0, ["mujoco"], "FAIL", ("exceeds its band",),
              fault="mujoco:placeholder-inertia")
        check("written here, not shipped", unshipped(tmp), None, ["mujoco", "drake"], "PASS")
        # Flights through pi (docs/cross-validation.md): a deliberate roll
        # flip and a roll-over after the motors saturate, MuJoCo under the
        # verdict (the built-in engines': tests/tumbling.rs).
        for scenario in ("fixtures/tumbling/roll-flip.toml", "fixtures/tumbling/roll-over-saturated.toml"):
            check("through pi", scenario, None, ["mujoco"], "PASS")
            check("through pi, 1e-5 slip of the payload's mass", scenario, None, ["mujoco"], "FAIL",
                  ("exceeds its band",), slips=[f"mujoco:payload.{SLIP}"])
    if args.markdown:
        print("| scenario | engine | run | verdict | rule, orders, band | s |")
        print("|---|---|---|---|---|---|")
        for scenario, e, label, outcome, text, seconds, _ in rows:
            print(f"| {scenario} | {e} | {label} | {outcome} | {text} | {seconds} |")
    else:
        for scenario, e, label, outcome, text, seconds, ok in rows:
            print(f"{'ok  ' if ok else 'FAIL'} {scenario} {e} {label}: {outcome} {text} ({seconds} s)")
    if failures:
        print("\n".join(["engines-check failed:"] + failures), file=sys.stderr)
        sys.exit(1)
    print(f"engines-check: {len(rows)} of {len(rows)} checks hold")


if __name__ == "__main__":
    main()
