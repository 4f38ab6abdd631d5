"""The package as a user starts it: installed (cmake --install, component ros) into a prefix of its own, found by
roslaunch, its launch file run on the twin with a master roslaunch starts itself."""

import os
import subprocess

from conftest import free_port


def test_roslaunch_finds_the_installed_node_and_runs_it(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", os.environ["ERGBD_BUILD_DIR"], "--prefix", str(prefix), "--component",
                    "ros"], check=True, capture_output=True)
    assert (prefix / "share/ergbd/package.xml").exists() and (prefix / "lib/ergbd/ergbd_ros").exists()
    env = dict(os.environ, ROS_PACKAGE_PATH=f"{prefix / 'share'}:/usr/share", CMAKE_PREFIX_PATH=str(prefix),
               ROS_HOME=str(tmp_path / "home"), ROS_IP="127.0.0.1", ROS_MASTER_URI="http://127.0.0.1:1")
    port = free_port()
    done = subprocess.run(["roslaunch", "-p", str(port), "ergbd", "ergbd.launch", "sim:=plane", "duration:=0.04",
                           "camera:=twin"], env=env, capture_output=True, text=True, timeout=120)
    out = done.stdout + done.stderr
    assert f"{prefix}/lib/ergbd/ergbd_ros" in out or "twin_node (ergbd/ergbd_ros)" in out
    assert "topics under /twin" in out
    assert "frames" in out and "messages published" in out
    assert "has died" not in out or "process has finished cleanly" in out, out
