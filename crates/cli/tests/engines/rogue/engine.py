"""Breaks quadcog's engine protocol as its fault says (see engine.toml):
crash, eof, nan and quaternion (scaled to norm 1.9) at advance 100, hang at advance 10 (sleeping, deaf to
its input), welcome (a malformed welcome), order (a welcome of another
order), silent (no welcome at all), none (a well-behaved still body);
fork (a child forked at the start that sleeps holding the output, the
engine well behaved), setsid-hang (such a child that leaves the process
group, and the engine hangs at advance 10). With ROGUE_PIDS set, it and
its child leave a file named by their pid in that folder."""

import json
import math
import os
import sys
import time

import quadcog_engine as qe

fault = json.loads(sys.stdin.readline()).get("fault") or "none"
if fault in ("fork", "setsid-hang") and os.fork() == 0:
    # The child: it keeps the output pipe open and outlives a well-behaved run.
    if fault == "setsid-hang":
        os.setsid()
    if os.environ.get("ROGUE_PIDS"):
        open(os.path.join(os.environ["ROGUE_PIDS"], str(os.getpid())), "w").close()
    time.sleep(1000)
    os._exit(0)
if os.environ.get("ROGUE_PIDS"):
    open(os.path.join(os.environ["ROGUE_PIDS"], str(os.getpid())), "w").close()
out = sys.stdout.buffer
if fault == "silent":
    time.sleep(1000)
if fault == "welcome":
    out.write(b"{\"protocol\": 1, \"engine\": \n")
    out.flush()
    time.sleep(1000)
order = 2.0 if fault == "order" else 1.0
out.write(json.dumps({"protocol": 1, "engine": "rogue", "version": "1", "order": order,
                      "features": ["non_physical_inertia"]}).encode() + b"\n")
out.flush()
state, n = None, 0
while True:
    tag = qe._read(sys.stdin.buffer, 8)
    if tag is None:
        sys.exit(0)
    (tag,) = qe._TAG.unpack(tag)
    body = qe._read(sys.stdin.buffer, qe._RESET.size if tag == qe.RESET else qe._ADVANCE.size)
    if tag == qe.RESET:
        x = qe._RESET.unpack(body)
        state = (x[0:3], x[3:7], x[7:10], x[10:13], (0.0,) * 4)
    else:
        n += 1
        if n == 100 and fault == "crash":
            sys.stderr.write("rogue: a crash on purpose\n")
            sys.exit(3)
        if n == 100 and fault == "eof":
            os.close(1)
            time.sleep(1000)
        if n == 10 and fault in ("hang", "setsid-hang"):
            time.sleep(1000)
        if n == 100 and fault == "nan":
            state = ((math.nan, 0.0, 0.0),) + state[1:]
        if n == 100 and fault == "quaternion":
            # A rotation's quaternion scaled: 1.9 was taken as a rotation.
            state = (state[0], tuple(1.9 * x for x in state[1])) + state[2:]
    out.write(qe._flat(state))
    out.flush()
