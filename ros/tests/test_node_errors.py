"""The node on bad input: no master, a master that goes away, no rig, a bag it cannot write. Each a clear message
and exit 1, never a hang."""

import shutil
import subprocess
import time

import pytest

from conftest import Master, free_port, start_node


class NoMaster:
    def __init__(self, home):
        self.uri = f"http://127.0.0.1:{free_port()}"
        import os
        self.env = dict(os.environ, ROS_MASTER_URI=self.uri, ROS_IP="127.0.0.1", ROS_HOME=str(home))


def fails(node, timeout=30):
    out, _ = node.communicate(timeout=timeout)  # a hang fails the test here
    assert node.returncode == 1, out
    return out


@pytest.fixture(scope="module")
def master(tmp_path_factory):
    m = Master(tmp_path_factory.mktemp("roshome"))
    yield m
    m.stop()


def test_no_master(plane, tmp_path):
    absent = NoMaster(tmp_path)
    out = fails(start_node(absent, f"replay:={plane / 'recording.raw'}"), timeout=15)
    assert f"no ROS master at {absent.uri}" in out


def test_no_rig(master, plane, tmp_path):
    shutil.copy(plane / "recording.raw", tmp_path / "alone.raw")  # no rig.yaml or session beside it
    out = fails(start_node(master, f"replay:={tmp_path / 'alone.raw'}"))
    assert "~rig not given" in out and "alone.raw" in out


def test_no_source(master):
    assert "give one source" in fails(start_node(master))


def test_a_bag_it_cannot_write(master, plane, tmp_path):
    out = fails(start_node(master, f"replay:={plane / 'recording.raw'}", f"bag:={tmp_path / 'missing' / 'run.bag'}"))
    assert "missing/run.bag: cannot write the bag" in out


def test_a_master_that_goes_away(plane, tmp_path):
    master = Master(tmp_path / "home")
    bag = tmp_path / "run.bag"
    node = start_node(master, f"replay:={plane / 'recording.raw'}", "loop:=1000", f"bag:={bag}",
                      "status_period:=0.5")
    time.sleep(3)
    assert node.poll() is None  # running
    master.stop()
    out = fails(node, timeout=30)
    assert "went away" in out
    # It stopped as a signal stops it: the bag complete and indexed.
    import rosbag
    with rosbag.Bag(str(bag)) as b:
        assert b.get_message_count() > 0
