"""What the Python tests share: the tool, the real recordings, a short simulation of a plane at a known depth."""

import json
import os
import subprocess
from pathlib import Path

import pytest

TOOL = os.environ.get("ERGBD_TOOL", "ergbd")
REAL = Path(os.environ.get("ERGBD_REAL_DATA", Path(__file__).parents[2] / ".." / "shared" / "data" / "real"))
SOURCE = Path(os.environ.get("ERGBD_SOURCE_DIR", Path(__file__).parents[2]))

# Every real recording the decoders read, with the format it is in.
REAL_RECORDINGS = sorted(p.name for p in REAL.iterdir() if p.suffix in (".raw", ".dat", ".aedat4"))

PLANE_DEPTH_MM = 800.0


def tool(*args, check=True):
    """Runs the ergbd tool; returns its standard output."""
    done = subprocess.run([TOOL, *map(str, args)], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"ergbd {' '.join(map(str, args))}: exit {done.returncode}\n{done.stderr}")
    return done.stdout


def tool_json(*args):
    return json.loads(tool(*args))


@pytest.fixture(scope="session")
def plane(tmp_path_factory):
    """A fronto-parallel plane 800 mm away, 60 ms of the twin (five scans of M3L45), written by the tool."""
    out = tmp_path_factory.mktemp("plane")
    tool("simulate", "--scene", "plane", "--depth", PLANE_DEPTH_MM, "--duration", 0.06, "--out", out)
    return out
