"""quadcog: a quadrotor whose payload moves its centre of gravity, flown by
two independent models (the Newton-Euler equations with the CoG offset, and
the vehicle assembled from its parts in the rapier physics engine) under one
controller, and the verdict on whether they agree.

    >>> import quadcog
    >>> s = quadcog.Scenario.load("paper-payload-0.2kg")
    >>> run = quadcog.fly(s)                 # a Trajectory of numpy arrays
    >>> verdict = quadcog.compare(s)         # every model through the verdict
    >>> verdict.outcome
    'PASS'

Frames and units (SI throughout): {G} is the ground frame (z up), {B} the
body frame at the body origin O (the geometric centre, not the centre of
mass C). Positions are of O in {G}; velocities of O and angular rates are
in {B}; Euler angles are Z-Y-X (roll phi, pitch theta, yaw psi); the
attitude quaternion q_GB is ordered (w, x, y, z), scalar first.

A model of your own, written in Python, is judged in-process exactly as an
outside engine is: pass its class in ``engines=[...]`` (docs/python.md).
"""

from __future__ import annotations

import json
import os
import sys
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

from ._quadcog import (  # noqa: F401  (the package's API)
    EngineError,
    InputError,
    QuadcogError,
    Scenario,
    __version__,
    data_dir,
)
from . import _quadcog

# The shipped helpers of the lockstep protocol (quadcog_engine for an
# outside engine, quadcog_controller for an outside controller) are
# importable once quadcog is: a controller class written for a process of
# its own then flies in-process too (Scenario.with_controller).
_helpers = os.path.join(data_dir(), "engines")
if _helpers not in sys.path:
    sys.path.append(_helpers)

__all__ = [
    "Scenario",
    "Trajectory",
    "Verdict",
    "ModelVerdict",
    "scenarios",
    "fly",
    "compare",
    "check",
    "inspect",
    "data_dir",
    "QuadcogError",
    "InputError",
    "EngineError",
]

PathLike = Union[str, "os.PathLike[str]"]


def _scenario(scenario: Union[Scenario, PathLike]) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    return Scenario.load(os.fspath(scenario))


def scenarios() -> List[Tuple[str, str]]:
    """The shipped scenarios: ``(name, description)`` pairs, as ``quadcog
    scenarios`` lists them."""
    return _quadcog.scenarios()


class Trajectory:
    """One model's flight of a scenario: one sample per controller tick,
    t = 0 and the end included (N = ticks + 1).

    Each array is a numpy float64 array handed over without a copy:

    - ``t`` (N,): time, s.
    - ``position`` (N,3): x, y, z of the body origin O in the ground frame
      {G}, m (z up).
    - ``euler`` (N,3): phi, theta, psi, rad: Z-Y-X Euler angles (roll,
      pitch, yaw) of {B} in {G}; psi is unwrapped by the controller's
      branch, not folded into (-pi, pi].
    - ``quaternion`` (N,4): q_GB, the attitude of {B} in {G}, ordered
      (w, x, y, z), scalar first.
    - ``velocity`` (N,3): u, v, w, the velocity of O in {B}, m/s.
    - ``rates`` (N,3): p, q, r, the angular velocity of {B} in {G},
      expressed in {B}, rad/s.
    - ``thrust`` (N,4): the thrust acting at each propeller joint, N (with
      motor lag: the motors' state, not the command).
    - ``voltage`` (N,4): the clamped motor voltages commanded, V.
    """

    #: The names of the arrays, in the order ``to_dict`` gives them.
    ARRAYS = ("t", "position", "euler", "quaternion", "velocity", "rates", "thrust", "voltage")

    def __init__(self, columns: Dict[str, Any]):
        self.model: str = columns["model"]
        self.scenario: str = columns["scenario"]
        for name in self.ARRAYS:
            setattr(self, name, columns[name])

    def __len__(self) -> int:
        return len(self.t)

    def to_dict(self) -> Dict[str, Any]:
        """The arrays by name (the same arrays, not copies), with
        ``model`` and ``scenario``."""
        out: Dict[str, Any] = {"model": self.model, "scenario": self.scenario}
        out.update({name: getattr(self, name) for name in self.ARRAYS})
        return out

    def to_pandas(self):
        """A pandas DataFrame indexed by t, one column a channel (x, y, z,
        phi, theta, psi, qw, qx, qy, qz, u, v, w, p, q, r, F1..F4,
        V1..V4). Needs pandas."""
        try:
            import pandas
        except ImportError as e:  # pragma: no cover - depends on the venv
            raise ImportError("Trajectory.to_pandas needs pandas (pip install pandas)") from e
        names = {
            "position": ("x", "y", "z"),
            "euler": ("phi", "theta", "psi"),
            "quaternion": ("qw", "qx", "qy", "qz"),
            "velocity": ("u", "v", "w"),
            "rates": ("p", "q", "r"),
            "thrust": ("F1", "F2", "F3", "F4"),
            "voltage": ("V1", "V2", "V3", "V4"),
        }
        data = {}
        for array, cols in names.items():
            values = getattr(self, array)
            for i, col in enumerate(cols):
                data[col] = values[:, i]
        return pandas.DataFrame(data, index=pandas.Index(self.t, name="t"))

    def __repr__(self) -> str:
        end = float(self.t[-1]) if len(self.t) else 0.0
        return f"Trajectory({self.model} in {self.scenario}: {len(self)} samples, 0 to {end:g} s)"


def fly(
    scenario: Union[Scenario, PathLike],
    model: str = "equations",
    engines: Optional[Sequence[Any]] = None,
) -> Trajectory:
    """Flies ``scenario`` (a Scenario, a shipped name or a file) through one
    model and returns its Trajectory.

    ``model``: "equations" (the reference), "compound", "welded", an outside
    engine's name, or the ``name`` of a model class in ``engines``.
    ``engines``: folders of outside engines and model classes written in
    Python. The GIL is released while it flies; Ctrl-C stops it
    (KeyboardInterrupt). Raises InputError, EngineError, or QuadcogError
    when the run leaves the scenario's limits (naming the time).
    """
    return Trajectory(_quadcog.fly(_scenario(scenario), model, _engines(engines)))


def _engines(engines: Optional[Sequence[Any]]) -> Optional[List[Any]]:
    if engines is None:
        return None
    if isinstance(engines, (str, os.PathLike, type)):
        engines = [engines]
    return [e if isinstance(e, type) else os.fspath(e) for e in engines]


def _ratio(difference: float, band: float) -> float:
    # As the verdict computes it (a column is outside above 1).
    if difference == 0.0:
        return 0.0
    return difference / band if band > 0.0 else float("inf")


class ModelVerdict:
    """One engine model's verdict: ``outcome`` (PASS, FAIL, INCONCLUSIVE),
    ``rule`` (the rule that decided it), ``reason`` (in words), the engine
    steps ``engine_dt`` (s), the window judged (``judged_until_s``), and
    ``channels``: one dict a judged column (``channel``: phi, theta, psi as
    one rotation, x, y, z, their rates ...) with its ``band`` (the allowed
    difference, in the column's unit), ``extrapolated`` (the peak
    difference of the model's Richardson extrapolation from the reference),
    ``t_at_max`` (s), its observed ``order`` and more (the keys of
    verdict.json, docs/cross-validation.md); ``ratios`` gives each
    column's extrapolated difference over its band (1 is the band's
    edge)."""

    def __init__(self, data: Dict[str, Any]):
        self.data = data
        self.model: str = data["model"]
        self.outcome: str = data["outcome"].upper()
        self.rule: str = data["rule"]
        self.reason: str = data["reason"]
        self.engine_dt: List[float] = data["engine_dt"]
        self.judged_until_s: float = data["judged_until_s"]
        self.channels: List[Dict[str, Any]] = data["channels"]

    @property
    def ratios(self) -> Dict[str, float]:
        """Each judged column's extrapolated difference over its band."""
        return {c["channel"]: _ratio(c["extrapolated"], c["band"]) for c in self.channels}

    @property
    def worst_ratio(self) -> float:
        """The largest of ``ratios``: at most 1 inside every band."""
        return max(self.ratios.values(), default=0.0)

    def __repr__(self) -> str:
        return f"ModelVerdict({self.model}: {self.outcome} by {self.rule})"


class Verdict:
    """What ``quadcog compare`` says of a scenario: every engine model judged
    against the reference on its own convergence sequence.

    - ``outcome``: PASS, FAIL or INCONCLUSIVE (a quick screen's: PASS or
      FAIL of its fixed tolerances).
    - ``window`` (``judged_until_s``, ``horizon_s``) and ``cause``: how far
      the comparison is judged and why it stops there (``window_reason``).
    - ``models``: a ModelVerdict per engine model.
    - ``departures``: where a run left the pilot's decisions.
    - ``data``: verdict.json as a dict, number for number the file the
      command line writes.
    - ``report(dir)`` writes what ``quadcog compare --out DIR`` writes;
      ``plot()`` draws each model's ratio to its band (matplotlib).
    """

    def __init__(self, study: "_quadcog.Study"):
        self._study = study
        text = study.verdict_json
        self.data: Optional[Dict[str, Any]] = None if text is None else json.loads(text)
        self.lines: List[Tuple[str, str]] = study.lines()
        self.preflight: List[str] = study.preflight
        d = self.data or {}
        self.outcome: str = study.outcome
        self.judged_until_s: Optional[float] = d.get("judged_until_s")
        self.horizon_s: Optional[float] = d.get("horizon_s")
        self.duration_s: Optional[float] = d.get("duration_s")
        self.cause = d.get("window_cause")
        self.window_reason: Optional[str] = d.get("window_reason")
        self.departures: List[Any] = d.get("departures", [])
        self.models: List[ModelVerdict] = [ModelVerdict(m) for m in d.get("models", [])]

    @property
    def window(self) -> Tuple[float, Optional[float]]:
        """(judged until, s; the horizon, s, or None)."""
        return (self.judged_until_s, self.horizon_s)

    def model(self, name: str) -> ModelVerdict:
        """The verdict of the model ``name``."""
        for m in self.models:
            if m.model == name:
                return m
        raise KeyError(f"no model {name!r} in this verdict (it judged {', '.join(m.model for m in self.models)})")

    def to_dict(self) -> Dict[str, Any]:
        """verdict.json as a dict."""
        return dict(self.data or {})

    def markdown(self) -> str:
        """report.md, as the command line writes it."""
        return self._study.markdown()

    def report(self, dir: PathLike) -> List[str]:
        """Writes into ``dir`` what ``quadcog compare --out DIR`` writes (the
        CSVs, the figures, report.md, verdict.json), all of it or nothing;
        returns the files written."""
        return self._study.report(os.fspath(dir))

    def plot(self, ax=None):
        """Each model's worst ratio of its difference to its band, a column
        each (1 is the band's edge). Needs matplotlib; returns the axes."""
        try:
            import matplotlib.pyplot as plt
        except ImportError as e:  # pragma: no cover - depends on the venv
            raise ImportError("Verdict.plot needs matplotlib (pip install matplotlib)") from e
        if ax is None:
            _, ax = plt.subplots()
        for m in self.models:
            ratios = m.ratios
            ax.plot(list(ratios), list(ratios.values()), marker="o", label=f"{m.model}: {m.outcome}")
        ax.set_yscale("log")
        ax.axhline(1.0, color="k", linestyle="--", linewidth=0.8)
        ax.set_ylabel("difference / band")
        ax.set_title(f"verdict: {self.outcome}")
        ax.legend()
        return ax

    def __str__(self) -> str:
        lines = [f"{outcome} {line}" for outcome, line in self.lines]
        lines.extend(f"pre-flight: {p}" for p in self.preflight)
        lines.append(f"{self.outcome}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        models = ", ".join(f"{m.model} {m.outcome}" for m in self.models)
        return f"Verdict({self.outcome}: {models})"

    def _repr_html_(self) -> str:
        from html import escape

        rows = []
        for m in self.models:
            worst = m.worst_ratio
            rows.append(
                f"<tr><td>{escape(m.model)}</td><td><b>{escape(m.outcome)}</b></td>"
                f"<td>{escape(m.rule)}</td><td>{worst:.3g}</td><td>{escape(m.reason)}</td></tr>"
            )
        head = (
            f"<p>verdict <b>{escape(str(self.outcome))}</b>, judged until "
            f"{self.judged_until_s} s of {self.duration_s} s</p>"
        )
        table = (
            "<table><tr><th>model</th><th>outcome</th><th>rule</th><th>worst ratio</th>"
            f"<th>reason</th></tr>{''.join(rows)}</table>"
        )
        return head + table


def compare(
    scenario: Union[Scenario, PathLike],
    models: Optional[Iterable[str]] = None,
    engines: Optional[Sequence[Any]] = None,
    quick: bool = False,
) -> Verdict:
    """Flies ``scenario`` through every model and judges each engine model
    against the reference (``quadcog compare``): a Verdict.

    ``models``: the names to fly (the built-ins by default; the reference,
    equations, always flies). ``engines``: folders of outside engines and
    model classes written in Python (each flown beside the built-ins, or as
    ``models`` says). ``quick``: the screen only (one run a model, no
    verdict). The GIL is released while it flies; Ctrl-C stops it within a
    tick (KeyboardInterrupt), nothing written. Raises InputError, and
    EngineError when an outside engine or a Python model fails.
    """
    names = None if models is None else list(models)
    return Verdict(_quadcog.compare(_scenario(scenario), names, _engines(engines), quick))


def check(vehicle: PathLike) -> Dict[str, Any]:
    """A vehicle's conventions before any flight (``quadcog check --json``):
    a dict with ``holds`` and each configuration's findings. ``vehicle``: a
    vehicle file, a shipped scenario's name or a scenario file."""
    return _quadcog.check(os.fspath(vehicle))


def inspect(vehicle: PathLike) -> Dict[str, Any]:
    """A vehicle's composite mass properties (``quadcog inspect --json``):
    mass, the CoG from O, the inertias, the principal axes, the rotors and
    the parts, SI units. ``vehicle``: a vehicle file, a shipped scenario's
    name or a scenario file (its payload aboard)."""
    return _quadcog.inspect(os.fspath(vehicle))
