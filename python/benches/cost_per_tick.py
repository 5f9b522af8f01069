"""The cost of a tick of a model written in Python, in-process against the
same model over the lockstep protocol's pipes (docs/python.md), in one run:

    python python/benches/cost_per_tick.py

Two models, each flown both ways through one scenario (20,000 ticks, one
step a tick): `still` answers the state it was reset to (the transport
alone), `rigid-body` is the example of examples/python_model. Then the
controller of examples/outside_controller/pd.py flying the reference, in
a process of its own and in-process (Scenario.with_controller). The
reference (equations) under the paper's PID is the baseline. Printed:
microseconds a tick, and each as a ratio to the baseline of this run."""
import os
import pathlib
import sys
import tempfile
import time

import quadcog

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples" / "python_model"))
sys.path.insert(0, str(ROOT / "examples" / "outside_controller"))
import pd  # noqa: E402
import rigid_body  # noqa: E402


class Still:
    name, version, order, dt = "still", "1", 1.0, 1e-3
    features = ["non_physical_inertia"]

    def __init__(self, hello):
        pass

    def reset(self, state):
        self.frame = list(state) + [0.0] * 4
        return self.frame

    def advance(self, ts, volts, wind):
        return self.frame


PIPE_ENGINE = '''
import sys
sys.path.insert(0, {engines!r})
sys.path.insert(0, {examples!r})
import numpy as np
import quadcog_engine as qe
import rigid_body

class Piped(qe.Engine):
    name, version, order, features = {name!r}, "1", 1.0, ["non_physical_inertia"]
    def __init__(self, hello):
        super().__init__(hello)
        self.model = {model}(hello)
    def reset(self, p, q, v, w):
        return self.split(self.model.reset(np.array([*p, *q, *v, *w])))
    def advance(self, ts, volts, wind):
        return self.split(self.model.advance(ts, np.array(volts), np.array(wind)))
    def split(self, s):
        s = [float(x) for x in s]
        return s[0:3], s[3:7], s[7:10], s[10:13], s[13:17]

qe.serve(Piped)
'''


def pipe_engine(folder, name, model):
    d = folder / name
    d.mkdir()
    (d / "engine.py").write_text(PIPE_ENGINE.format(engines=str(ROOT / "engines"), examples=str(ROOT / "examples" / "python_model"), name=name, model=model))
    (d / "engine.toml").write_text(f'command = ["{sys.executable}", "engine.py"]\norder = 1\ndt = 1e-3\nfeatures = ["non_physical_inertia"]\n')
    return d


def per_tick(scenario, model, engines=None, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        run = quadcog.fly(scenario, model=model, engines=engines)
        best = min(best, time.perf_counter() - start)
    return best / (len(run) - 1) * 1e6


def main():
    scenario = quadcog.Scenario.load("paper-payload-0.2kg")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        piped_still = pipe_engine(tmp, "still-pipe", "StillModel")
        (piped_still / "engine.py").write_text((piped_still / "engine.py").read_text().replace(
            "import rigid_body\n", "import rigid_body\nclass StillModel:\n    def __init__(self, hello): pass\n"
            "    def reset(self, state):\n        self.frame = list(state) + [0.0] * 4\n        return self.frame\n"
            "    def advance(self, ts, volts, wind):\n        return self.frame\n", 1))
        piped_rigid = pipe_engine(tmp, "rigid-pipe", "rigid_body.RigidBody")
        base = per_tick(scenario, "equations")
        piped_pd = quadcog.Scenario.load(str(ROOT / "examples" / "outside_controller" / "paper-pd.toml"))
        rows = [
            ("equations (the baseline)", base),
            ("still, in-process", per_tick(scenario, "still", [Still])),
            ("still, over the pipes", per_tick(scenario, "still-pipe", [os.fspath(piped_still)])),
            ("rigid-body, in-process", per_tick(scenario, "rigid-body", [rigid_body.RigidBody])),
            ("rigid-body, over the pipes", per_tick(scenario, "rigid-pipe", [os.fspath(piped_rigid)])),
            ("pd.py controller, over the pipes", per_tick(piped_pd, "equations")),
            ("pd.py controller, in-process", per_tick(piped_pd.with_controller(pd.Pd), "equations")),
        ]
    print(f"{'model':30} {'us a tick':>10} {'x baseline':>11}")
    for name, us in rows:
        print(f"{name:30} {us:10.2f} {us / base:11.1f}")


if __name__ == "__main__":
    main()
