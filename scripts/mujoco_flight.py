#!/usr/bin/env python3
"""MuJoCo's flight of an exported quadcog vehicle, timed: the baseline the
verdict's cost is measured against (docs/performance.md, issue 22).

    .venv/bin/python scripts/mujoco_flight.py [--quadcog BIN] [--scenario NAME] [--seconds 20] [--dt 1e-4] [--repeat 3]

Exports the scenario's vehicle as MJCF, loads it as docs/interop.md says
(the non-physical centre mended), and steps it at `--dt` with RK4 for
`--seconds` under its hover voltages, setting the controls once a 1 ms
tick as a controller would. Prints the best of `--repeat` wall times, in
seconds, on its last line.
"""

import argparse
import json
import pathlib
import sys
import tempfile
import time

import mujoco

HERE = pathlib.Path(__file__).resolve().parent
for path in [HERE, HERE.parent / "engines", HERE.parent / "engines/mujoco"]:
    sys.path.insert(0, str(path))
from adapter import load  # noqa: E402  (engines/mujoco: the mend of docs/interop.md)
from mujoco_check import ROOT, quadcog  # noqa: E402

# MuJoCo's step, s: ten RK4 steps a 1 ms period.
MUJOCO_DT = 1e-4


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quadcog", default=str(ROOT / "target/release/quadcog"))
    parser.add_argument("--scenario", default="paper-payload-0.2kg")
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--dt", type=float, default=MUJOCO_DT)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        mjcf = pathlib.Path(tmp) / "v.xml"
        quadcog(args.quadcog, "export", args.scenario, "--format", "mjcf", "--out", str(mjcf))
        inspected = json.loads(quadcog(args.quadcog, "inspect", args.scenario, "--json"))
        model = load(str(mjcf))
    model.opt.timestep = args.dt
    per_tick = round(1e-3 / args.dt)
    ticks = round(args.seconds / 1e-3)
    thrust = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, "thrust_1")
    a = model.actuator_gainprm[thrust][0]
    hover = inspected["mass"] * 9.81 / 4 / a
    best = float("inf")
    for _ in range(args.repeat):
        data = mujoco.MjData(model)
        start = time.perf_counter()
        for _ in range(ticks):
            data.ctrl[:] = hover
            mujoco.mj_step(model, data, nstep=per_tick)
        best = min(best, time.perf_counter() - start)
    print(f"mujoco flight: {args.seconds:g} s of {args.scenario} at {args.dt:g} s (RK4, {ticks * per_tick} steps)")
    print(f"{best:.6f}")


if __name__ == "__main__":
    main()
