"""What the package's tests share: the command line's binary (QUADCOG_BIN,
set by .ci/run and scripts/python-check) for the numbers it must equal, and
the example model of examples/python_model."""
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples" / "python_model"))


@pytest.fixture(scope="session")
def cli():
    """Runs the command line: `cli("compare", NAME, "--out", DIR)`."""
    binary = os.environ.get("QUADCOG_BIN", str(ROOT / "target" / "release" / "quadcog"))
    if not os.access(binary, os.X_OK):
        pytest.fail(f"no quadcog binary at {binary}: build it (cargo build --release -p quadcog) or set QUADCOG_BIN")

    def run(*args, check=True):
        return subprocess.run([binary, *args], capture_output=True, text=True, check=check)

    return run
