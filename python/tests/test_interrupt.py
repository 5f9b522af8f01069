"""Ctrl-C stops a long call within a second: KeyboardInterrupt, nothing
written."""
import signal
import subprocess
import sys
import time

# Longest wait from the signal to the process's end, s: the package's
# promise (a stopped study ends at its runs' next tick; the signal is
# polled every 50 ms).
WITHIN = 1.0

# The child takes Ctrl-C as an interactive Python does: a shell that runs
# a job in the background (as CI's may) starts it with SIGINT ignored, and
# Python then installs no KeyboardInterrupt handler of its own.
SCRIPT = """
import signal, sys, quadcog
signal.signal(signal.SIGINT, signal.default_int_handler)
s = quadcog.Scenario.load("paper-payload-0.2kg")
print("flying", flush=True)
try:
    quadcog.compare(s)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(7)
print("finished", flush=True)
"""


def test_ctrl_c_stops_a_compare_within_a_second(tmp_path):
    child = subprocess.Popen([sys.executable, "-c", SCRIPT], stdout=subprocess.PIPE, text=True, cwd=tmp_path)
    assert child.stdout.readline().strip() == "flying"
    time.sleep(2.0)  # well inside the study (it takes over ten seconds)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=30)
    took = time.monotonic() - sent
    assert child.returncode == 7 and out.strip() == "interrupted", out
    assert took < WITHIN, f"{took:.2f} s from Ctrl-C to the end"
    assert list(tmp_path.iterdir()) == [], "a stopped compare writes nothing"
