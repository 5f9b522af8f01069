"""quadcog's controller role of the lockstep protocol, version 1, for
controllers written in Python (docs/controllers.md).

A controller fills in a `Controller` (its `demand`, and `set_mass` and
`clear` if it needs them) and calls `serve`; this module reads the hello,
writes the welcome, then answers every tick frame with the controller's
demand until quadcog closes the pipe (one run a process).

    import quadcog_controller as qc

    class Mine(qc.Controller):
        name, version = "mine", "1"
        def demand(self, tick, m, r, pilot):
            ...
            return (thrust, tau_x, tau_y, tau_z)

    qc.serve(Mine)

A tick gives `m`, the measurement (`z`, `z_dot`, `phi`, `theta`, `psi`,
`phi_dot`, `theta_dot`, `psi_dot`, `cos_phi_cos_theta`, and the state of
the body origin O: `p_GO_G`, `q_GB` as (w, i, j, k), `v_GO_B`, `w_GB_B`),
`r`, the reference (`z`, `phi`, `theta`, `psi`, `x`, `y`, `v_G`, `a_G`,
and `attitude`: None, or during a flip's turn the attitude to track,
`q_GBd` as (w, i, j, k), `W_d`, `dW_d/dt` and the thrust as a fraction of
the nominal weight),
and `pilot`: None, or the Euler angles (phi, theta, psi) the pilot of a
verdict sensed at this tick (a law that wraps an angle error takes it on
the pilot's branch). The demand is the collective thrust along +z of {B},
N, and the moments about O in {B}, N m; quadcog's mixer and clamps turn
it into voltages. A controller must be deterministic: every run of a
verdict asks it the same ticks.
"""

import json
import math
import struct
import sys
from types import SimpleNamespace

PROTOCOL = 1
TICK = 1.0
MASS = 2.0
CLEAR = 3.0
_TAG = struct.Struct("<d")
_TICK = struct.Struct("<51d")
_MASS = struct.Struct("<d")
_DEMAND = struct.Struct("<4d")


class Controller:
    """An outside controller: `hello` is quadcog's handshake."""

    name = "controller"
    version = "0"
    # "demand": `demand` returns (thrust, tau_x, tau_y, tau_z), mixed by the
    # scenario's mixer; "voltages": it returns the four motor voltages, V,
    # which quadcog clamps but does not mix (an autopilot's motor outputs).
    output = "demand"

    def __init__(self, hello):
        self.hello = hello
        self.ts = hello["ts"]
        self.mass = hello["nominal_mass"]
        self.gravity = hello["gravity"]
        self.gains = hello["gains"]
        self.parameters = hello.get("parameters") or {}

    def demand(self, tick, m, r, pilot):
        """The answer at this tick: (thrust, tau_x, tau_y, tau_z), or with
        `output = "voltages"` the four motor voltages."""
        raise NotImplementedError

    def set_mass(self, mass):
        """Compensates `mass`, kg, from now on (a payload grasped or released)."""
        self.mass = mass

    def clear(self):
        """Clears the controller's state."""


def wrap_angle(a):
    """`a` wrapped to (-pi, pi], as quadcog wraps it (bit for bit)."""
    w = a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))
    return w + 2.0 * math.pi if w <= -math.pi else w


def _read(stream, n):
    data = stream.read(n)
    if len(data) < n:
        return None
    return data


def _tick(values):
    v = values
    m = SimpleNamespace(
        z=v[1], z_dot=v[2], phi=v[3], theta=v[4], psi=v[5],
        phi_dot=v[6], theta_dot=v[7], psi_dot=v[8], cos_phi_cos_theta=v[9],
        p_GO_G=v[10:13], q_GB=v[13:17], v_GO_B=v[17:20], w_GB_B=v[20:23],
    )
    r = SimpleNamespace(
        z=v[23], phi=v[24], theta=v[25], psi=v[26], x=v[27], y=v[28],
        v_G=v[29:32], a_G=v[32:35],
    )
    pilot = (v[36], v[37], v[38]) if v[35] != 0.0 else None
    r.attitude = (
        SimpleNamespace(q_GBd=v[40:44], w_d=v[44:47], w_d_dot=v[47:50], thrust=v[50]) if v[39] != 0.0 else None
    )
    return int(v[0]), m, r, pilot


def serve(make):
    """Speaks the controller role on standard input and output with the
    controller `make(hello)` returns."""
    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    hello = json.loads(stdin.readline())
    if hello.get("role") != "controller" or hello.get("protocol") != PROTOCOL:
        sys.exit(f"not the controller role of protocol {PROTOCOL}: {hello.get('role')} {hello.get('protocol')}")
    controller = make(hello)
    welcome = {
        "protocol": PROTOCOL,
        "role": "controller",
        "name": controller.name,
        "version": controller.version,
        "output": controller.output,
    }
    stdout.write((json.dumps(welcome) + "\n").encode())
    stdout.flush()
    while True:
        tag = _read(stdin, 8)
        if tag is None:
            return
        (tag,) = _TAG.unpack(tag)
        if tag == TICK:
            body = _read(stdin, _TICK.size)
            if body is None:
                return
            tick, m, r, pilot = _tick(_TICK.unpack(body))
            stdout.write(_DEMAND.pack(*controller.demand(tick, m, r, pilot)))
            stdout.flush()
        elif tag == MASS:
            body = _read(stdin, _MASS.size)
            if body is None:
                return
            controller.set_mass(_MASS.unpack(body)[0])
        elif tag == CLEAR:
            controller.clear()
        else:
            sys.exit(f"unknown frame tag {tag}")
