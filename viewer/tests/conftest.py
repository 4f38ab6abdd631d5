"""What the viewer's tests share: the tool, a short simulated recording, a free port, a run serving the topics."""

import importlib.util
import os
import socket
import subprocess
import time
from pathlib import Path

# The ROS tests' helpers and fixtures (the tool, a free port, the simulated plane), under a name of their own.
_spec = importlib.util.spec_from_file_location("ros_tests_conftest", Path(__file__).parents[2] / "ros/tests/conftest.py")
_ros = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_ros)
free_port, plane, run_tool = _ros.free_port, _ros.plane, _ros.run_tool

TOOL = os.environ.get("ERGBD_TOOL", "ergbd")
SUBPROTOCOL = "foxglove.websocket.v1"


def wait_for_port(port, process, seconds=20):
    """Returns once something listens on the port; raises if the process ends first."""
    deadline = time.monotonic() + seconds
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
            return
        except OSError:
            if time.monotonic() > deadline or process.poll() is not None:
                process.kill()
                raise AssertionError(f"the server did not listen: {process.communicate()}")
            time.sleep(0.1)


def serve(recording, out, *args, port=None):
    """`ergbd run --replay ... --view` on a free port; returns the process and the port once it listens."""
    port = port or free_port()
    process = subprocess.Popen([TOOL, "run", "--replay", str(recording), "--quiet", "--view", "--port", str(port),
                                "--out", str(out), *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    wait_for_port(port, process)
    return process, port
