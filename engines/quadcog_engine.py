"""quadcog's engine protocol, version 2, for adapters written in Python.

An adapter fills in an `Engine` (its `reset` and `advance`) and calls
`serve`; this module speaks the protocol of docs/engines.md: it reads the
hello, writes the welcome, then answers every reset, advance and carry
frame with the engine's state frame; at a next frame it reads the next
run's hello and makes a new engine for it, in the same process (the
library's import is paid once), until quadcog closes the pipe.
`QUADCOG_ENGINE_PROTOCOL=1` in the environment makes it speak protocol 1:
one run per process.

    import quadcog_engine as qe

    class Mine(qe.Engine):
        name, version, order, features = "mine", "1", 1.0, []
        def reset(self, p_GO_G, q_GB, v_GO_B, w_GB_B): ...; return self.answer()
        def advance(self, ts, volts, wind_G): ...; return self.answer()

    qe.serve(Mine)

Every state is (p_GO_G, q_GB as (w, i, j, k), v_GO_B, w_GB_B, thrusts):
the body origin O's position in {G}, the attitude, O's velocity in {G}
expressed in {B}, the body rate in {B}, and the four acting thrusts, N.
"""

import json
import os
import signal
import struct
import sys

PROTOCOL = int(os.environ.get("QUADCOG_ENGINE_PROTOCOL") or 2)
RESET = 1.0
ADVANCE = 2.0
CARRY = 3.0
NEXT = 4.0
_RESET = struct.Struct("<13d")
_CARRY = struct.Struct("<23d")
_ADVANCE = struct.Struct("<8d")
_STATE = struct.Struct("<17d")
_TAG = struct.Struct("<d")


class Engine:
    """An outside engine: `hello` is quadcog's handshake (docs/engines.md)."""

    name = "engine"
    version = "0"
    order = 1.0
    features = []

    def __init__(self, hello):
        self.hello = hello
        self.vehicle = hello["vehicle"]
        self.dt = hello["dt"]
        self.fault = hello.get("fault")

    def reset(self, p_GO_G, q_GB, v_GO_B, w_GB_B):
        """Takes the state of O; returns the state (motors start at the next advance's voltages)."""
        raise NotImplementedError

    def advance(self, ts, volts, wind_G):
        """Advances `ts` seconds in steps of `self.dt` under `volts` and `wind_G` held; returns the state."""
        raise NotImplementedError

    def carry(self, mass, p_OC_B, I_C_B, p_GO_G, q_GB, v_GO_B, w_GB_B):
        """Takes the vehicle's new mass properties (a payload grasped or
        released: the mass, the CoG from O, the inertia about C as rows)
        and the state of O after the change; the motors carry on. Returns
        the state. Only an engine that lists `payload_events` is sent it."""
        raise NotImplementedError(f"{self.name} does not take payload changes")

    def steps(self, ts):
        """How many steps of `self.dt` make `ts` (at least one)."""
        return max(1, round(ts / self.dt))


# Small 3-vector and 3x3 helpers on tuples, for adapters in plain Python
# (no numpy): the example engine's arithmetic.


def cross(a, b):
    """a x b."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def mat(m, x):
    """m x, m a 3x3 matrix as rows."""
    return tuple(m[i][0] * x[0] + m[i][1] * x[1] + m[i][2] * x[2] for i in range(3))


def rot(q):
    """R_GB of the unit quaternion q = (w, i, j, k)."""
    w, x, y, z = q
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))


def inverse(m):
    """The inverse of a 3x3 matrix (rows)."""
    (a, b, c), (d, e, f), (g, h, k) = m
    det = a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g)
    return ((( e * k - f * h) / det, (c * h - b * k) / det, (b * f - c * e) / det),
            ((f * g - d * k) / det, (a * k - c * g) / det, (c * d - a * f) / det),
            ((d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det))


def air_loads_B(a_B, w_B, k_r, thrusts, p_OJ_B, half_rho_cda, p_OCp_B):
    """The air's loads (docs/model.md section 8) as one wrench about O in
    {B}, (fx, fy, fz, tx, ty, tz): rotor drag at each joint J_i (against
    J_i's airspeed in the rotor plane, by its acting thrust) and body drag
    at the centre of pressure Cp (quadratic in each axis of {B}). a_B is
    O's airspeed (its velocity less the wind) and w_B the body rate, both
    in {B}; `thrusts()` gives the acting thrusts, called only with rotor
    drag on. Plain floats: an engine calls it at every integrator stage,
    and numpy on 3-vectors cost 550 us a call against 20 us."""
    ax, ay, az = a_B
    p, q, r = w_B
    fx = fy = fz = tx = ty = tz = 0.0
    if k_r:
        for (jx, jy, jz), F in zip(p_OJ_B, thrusts()):
            # J_i's airspeed in the rotor plane: O's plus w x p_OJ_B, z dropped.
            gx = -k_r * F * (ax + q * jz - r * jy)
            gy = -k_r * F * (ay + r * jx - p * jz)
            fx, fy = fx + gx, fy + gy
            tx, ty, tz = tx - jz * gy, ty + jz * gx, tz + jx * gy - jy * gx
    if any(half_rho_cda):
        cx, cy, cz = p_OCp_B
        ux, uy, uz = ax + q * cz - r * cy, ay + r * cx - p * cz, az + p * cy - q * cx
        hx, hy, hz = half_rho_cda
        gx, gy, gz = -hx * abs(ux) * ux, -hy * abs(uy) * uy, -hz * abs(uz) * uz
        fx, fy, fz = fx + gx, fy + gy, fz + gz
        tx, ty, tz = tx + cy * gz - cz * gy, ty + cz * gx - cx * gz, tz + cx * gy - cy * gx
    return fx, fy, fz, tx, ty, tz


def _read(stream, n):
    data = b""
    while len(data) < n:
        chunk = stream.read(n - len(data))
        if not chunk:
            return None
        data += chunk
    return data


def _flat(state):
    p, q, v, w, thrusts = state
    return _STATE.pack(*p, *q, *v, *w, *thrusts)


def serve(make):
    """Runs the engine `make(hello)` for each run, until quadcog closes
    standard input."""
    # Ctrl-C reaches the whole process group: quadcog ends the engine itself.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    try:
        while True:
            line = stdin.readline()
            if not line:
                return
            if not _run(make(json.loads(line)), stdin, stdout):
                return
    except BrokenPipeError:
        # quadcog went away: nothing more to say.
        os._exit(0)


def _run(engine, stdin, stdout):
    """One run: the welcome, then every frame answered; whether the next
    frame asked for another run (else quadcog closed the pipe)."""
    welcome = {
        "protocol": PROTOCOL,
        "engine": engine.name,
        "version": str(engine.version),
        "order": float(engine.order),
        "features": list(engine.features),
    }
    stdout.write(json.dumps(welcome).encode() + b"\n")
    stdout.flush()
    while True:
        tag = _read(stdin, _TAG.size)
        if tag is None:
            return False
        (tag,) = _TAG.unpack(tag)
        if tag == RESET:
            body = _read(stdin, _RESET.size)
            if body is None:
                return False
            x = _RESET.unpack(body)
            state = engine.reset(x[0:3], x[3:7], x[7:10], x[10:13])
        elif tag == ADVANCE:
            body = _read(stdin, _ADVANCE.size)
            if body is None:
                return False
            x = _ADVANCE.unpack(body)
            state = engine.advance(x[0], x[1:5], x[5:8])
        elif tag == CARRY:
            body = _read(stdin, _CARRY.size)
            if body is None:
                return False
            x = _CARRY.unpack(body)
            xx, yy, zz, xy, xz, yz = x[4:10]
            inertia = ((xx, xy, xz), (xy, yy, yz), (xz, yz, zz))
            state = engine.carry(x[0], x[1:4], inertia, x[10:13], x[13:17], x[17:20], x[20:23])
        elif tag == NEXT and PROTOCOL >= 2:
            return True
        else:
            sys.stderr.write(f"{engine.name}: unknown frame tag {tag}\n")
            sys.exit(2)
        stdout.write(_flat(state))
        stdout.flush()
