"""What the ROS tests share: the tool and the node, a short simulated recording, a master of their own."""

import os
import socket
import subprocess
import time
from pathlib import Path

import pytest

TOOL = os.environ.get("ERGBD_TOOL", "ergbd")
NODE = os.environ.get("ERGBD_ROS_NODE", "ergbd_ros")
PLANE_DEPTH_MM = 700.0


def run_tool(*args):
    done = subprocess.run([TOOL, *map(str, args)], capture_output=True, text=True)
    if done.returncode != 0:
        raise AssertionError(f"ergbd {' '.join(map(str, args))}: exit {done.returncode}\n{done.stderr}")
    return done.stdout


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def plane(tmp_path_factory):
    """A plane 700 mm away, 80 ms of the twin (six scans of M3L45)."""
    out = tmp_path_factory.mktemp("plane")
    run_tool("simulate", "--scene", "plane", "--depth", PLANE_DEPTH_MM, "--duration", 0.08, "--out", out)
    return out


class Master:
    """A roscore on a free port, with its logs in a folder of its own; stopped (or killed) at will."""

    def __init__(self, home: Path):
        self.port = free_port()
        self.uri = f"http://127.0.0.1:{self.port}"
        self.env = dict(os.environ, ROS_MASTER_URI=self.uri, ROS_IP="127.0.0.1", ROS_HOME=str(home))
        self.process = subprocess.Popen(["roscore", "-p", str(self.port)], env=self.env, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, start_new_session=True)
        deadline = time.monotonic() + 30
        while not self.up():
            if time.monotonic() > deadline or self.process.poll() is not None:
                self.stop()
                raise AssertionError("roscore did not start")
            time.sleep(0.2)

    def up(self):
        import xmlrpc.client
        try:
            return xmlrpc.client.ServerProxy(self.uri).getPid("/test")[0] == 1
        except OSError:
            return False

    def stop(self):
        if self.process.poll() is None:
            os.killpg(self.process.pid, 15)
            try:
                self.process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, 9)
                self.process.wait()


_nodes = iter(range(1, 1 << 30))


def start_node(master, *params, name=None):
    """The node with private parameters ("replay:=...", given as "_replay:=..."), on `master`. Each under a name of
    its own: the parameters of a node stay on the master after it ends."""
    args = [NODE, f"__name:={name or f'ergbd_{next(_nodes)}'}", *(f"_{p}" for p in params)]
    return subprocess.Popen(args, env=master.env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
