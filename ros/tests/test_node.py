"""The node on a roscore of the test's own, its topics received with rospy: the same depth and colour as the tool's
frames pixel for pixel, the tagged events' clouds as the tagged-event file's scans, the event packets on the wire
as event_camera_msgs defines them, and two rigs side by side in one graph."""

import os
import struct
import threading
import time

import numpy as np
import pytest
from PIL import Image

import ergbd
from conftest import Master, run_tool, start_node

UPSTREAM_MD5 = "8a6101b351a64529ac77bd8b71074e52"  # genmsg's, of event_camera_msgs' own EventPacket.msg


@pytest.fixture(scope="module")
def master(tmp_path_factory):
    m = Master(tmp_path_factory.mktemp("roshome"))
    yield m
    m.stop()


@pytest.fixture(scope="module")
def rospy(master):
    os.environ.update(ROS_MASTER_URI=master.uri, ROS_IP="127.0.0.1", ROS_HOME=master.env["ROS_HOME"])
    import rospy as rp
    rp.init_node("ergbd_test_listener", anonymous=True, disable_signals=True)
    yield rp
    rp.signal_shutdown("done")


@pytest.fixture(scope="module")
def reference(plane, tmp_path_factory):
    """What `ergbd reconstruct` makes of the recording: every frame, and the tagged events' clouds of its bag (which
    test_bag holds to the tagged-event file)."""
    import rosbag
    out = tmp_path_factory.mktemp("reference")
    run_tool("reconstruct", plane / "recording.raw", "--out", out, "--every-frame", "--bag", out / "run.bag",
             "--bag-rate", 0)
    depth = {np.array(Image.open(p)).astype("<u2").tobytes(): p for p in sorted((out / "frames").glob("scan_*_depth.png"))}
    with rosbag.Bag(str(out / "run.bag")) as bag:
        clouds = {tagged_key(m) for _, m, _ in bag.read_messages(topics=["/ergbd/events/tagged"])}
    return depth, clouds


def tagged_key(cloud):
    """A tagged-event cloud's pixels, patterns and times, as bytes to compare."""
    from test_bag import cloud_fields
    c = cloud_fields(cloud)
    return c["u"].tobytes() + c["v"].tobytes() + c["pattern"].tobytes() + c["t"].tobytes()


class Inbox:
    """Every message of some topics, as they come."""

    def __init__(self, rospy, topics):
        self.lock = threading.Lock()
        self.got = {t: [] for t in topics}
        self.subscribers = [rospy.Subscriber(t, cls, self.add, callback_args=t, queue_size=1000)
                            for t, cls in topics.items()]
        time.sleep(0.5)  # registered with the master before the node starts

    def add(self, message, topic):
        with self.lock:
            self.got[topic].append(message)

    def close(self):
        for s in self.subscribers:
            s.unregister()


def finish(node, timeout=120):
    out, _ = node.communicate(timeout=timeout)
    assert node.returncode == 0, out
    return out


def parse_event_packet(buff):
    """An EventPacket from its bytes on the wire, field by field as the definition lays them out."""
    at = 0

    def take(fmt):
        nonlocal at
        values = struct.unpack_from("<" + fmt, buff, at)
        at += struct.calcsize("<" + fmt)
        return values

    def string():
        (n,) = take("I")
        nonlocal at
        s = bytes(buff[at:at + n])
        at += n
        return s

    _, secs, nsecs = take("III")
    frame_id = string().decode()
    height, width, seq, time_base = take("IIQQ")
    encoding = string().decode()
    (big,) = take("B")
    events = string()
    assert at == len(buff)
    return dict(stamp=secs * 10**9 + nsecs, frame_id=frame_id, height=height, width=width, seq=seq,
                time_base=time_base, encoding=encoding, is_bigendian=big, events=events)


def test_every_topic_arrives_with_the_tools_values(rospy, master, plane, reference):
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import CameraInfo, Image as ImageMsg, PointCloud2, TimeReference
    from std_msgs.msg import UInt32
    from tf2_msgs.msg import TFMessage

    depth_frames, reference_clouds = reference
    inbox = Inbox(rospy, {
        # The tagged clouds as bytes, read after the run: deserialised as they come, a loaded machine's subscriber
        # falls behind the node's queue of 10 and roscpp drops the oldest (seen in a clean-clone run).
        "/ergbd/events": rospy.AnyMsg, "/ergbd/events/tagged": rospy.AnyMsg, "/ergbd/events_rate": UInt32,
        "/ergbd/depth/image_rect_raw": ImageMsg, "/ergbd/depth/camera_info": CameraInfo,
        "/ergbd/color/image_raw": ImageMsg, "/ergbd/aligned_depth_to_color/image_raw": ImageMsg,
        "/ergbd/depth/color/points": PointCloud2, "/ergbd/time_reference": TimeReference,
        "/diagnostics": DiagnosticArray, "/tf_static": TFMessage})
    # Three times through, at its own pace, every scan kept: the last pass arrives whole whatever the time the
    # subscriber takes to connect.
    node = start_node(master, f"replay:={plane / 'recording.raw'}", "loop:=3", "keep_every_scan:=true",
                      "frame_rate:=0", "status_period:=0.05")
    finish(node)
    time.sleep(1.0)  # the last messages on their way
    inbox.close()
    got = inbox.got

    depth = got["/ergbd/depth/image_rect_raw"]
    assert len(depth) >= len(depth_frames) >= 5  # a frame per scan: at least a pass's worth
    same = [np.frombuffer(m.data, "<u2").tobytes() in depth_frames for m in depth]
    assert sum(same) >= len(depth_frames)  # the last pass's frames are the tool's, pixel for pixel
    assert all(m.header.frame_id == "ergbd_optical_frame" and m.encoding == "16UC1" for m in depth)
    # Each frame on every image topic, stamped alike (a topic's first message may go before its subscriber is
    # connected: the last pass's are there on all).
    stamps = [{m.header.stamp.to_nsec() for m in got[t]} for t in (
        "/ergbd/depth/image_rect_raw", "/ergbd/color/image_raw", "/ergbd/aligned_depth_to_color/image_raw",
        "/ergbd/depth/color/points", "/ergbd/time_reference", "/ergbd/depth/camera_info")]
    assert len(set.intersection(*stamps)) >= len(depth_frames)
    refs = [m.time_ref.to_nsec() for m in got["/ergbd/time_reference"]]
    assert refs == sorted(refs)

    rig = ergbd.load_rig(plane / "rig.yaml")
    info = got["/ergbd/depth/camera_info"][-1]
    np.testing.assert_allclose(np.reshape(info.K, (3, 3)), rig.camera.K)
    (tf,) = got["/tf_static"]
    assert {t.child_frame_id for t in tf.transforms} == {"ergbd_optical_frame", "ergbd_projector_frame"}

    # The event packets: upstream's type, a sequence without gaps, each within a millisecond, and the last pass
    # decodes to the recording's events (their times one recording's span later).
    packets = got["/ergbd/events"]
    assert packets[0]._connection_header["md5sum"] == UPSTREAM_MD5
    assert packets[0]._connection_header["type"] == "event_camera_msgs/EventPacket"
    parsed = [parse_event_packet(p._buff) for p in packets]
    seqs = [p["seq"] for p in parsed]
    # No gap once connected (a packet or two may go while the subscriber's connection is being made).
    settled = seqs[20:]
    assert settled == list(range(settled[0], settled[0] + len(settled)))
    assert all(p["encoding"] == "evt3" and (p["width"], p["height"]) == (640, 480) for p in parsed)
    words = b"".join(p["events"] for p in parsed)
    cd = ergbd.concatenate([b.cd for b in ergbd.open_bytes(words, format="evt3", geometry=(640, 480))])
    want = ergbd.read_all(plane / "recording.raw").cd
    tail = cd[-len(want):]
    for field in ("x", "y", "p"):
        np.testing.assert_array_equal(tail[field], want[field])
    offset = tail["t"].astype(np.int64) - want["t"]
    assert (offset == offset[0]).all() and offset[0] > 0

    # The tagged events: a cloud per scan, each one of the tool's.
    clouds = [PointCloud2().deserialize(m._buff) for m in got["/ergbd/events/tagged"]]
    matched = sum(tagged_key(c) in reference_clouds for c in clouds)
    assert matched >= len(reference_clouds) - 1  # the pass's last scan is cut short where the next pass begins

    diagnostics = got["/diagnostics"]
    assert diagnostics and diagnostics[-1].status[0].name == "ergbd: ergbd"
    values = {kv.key: kv.value for kv in diagnostics[-1].status[0].values}
    assert int(values["scans"]) > 0 and values["sequence"] == "M3L45"
    assert max(m.data for m in got["/ergbd/events_rate"]) > 100  # events per millisecond


def test_two_rigs_in_one_graph(rospy, master, plane):
    from sensor_msgs.msg import Image as ImageMsg
    from tf2_msgs.msg import TFMessage
    inbox = Inbox(rospy, {"/left/depth/image_rect_raw": ImageMsg, "/right/depth/image_rect_raw": ImageMsg,
                          "/tf_static": TFMessage})
    nodes = [start_node(master, f"replay:={plane / 'recording.raw'}", f"camera:={name}", "loop:=3", "keep_every_scan:=true",
                        "frame_rate:=0",
                        name=f"{name}_node") for name in ("left", "right")]
    for node in nodes:
        finish(node)
    time.sleep(1.0)
    inbox.close()
    for name in ("left", "right"):
        images = inbox.got[f"/{name}/depth/image_rect_raw"]
        assert len(images) >= 4
        assert {m.header.frame_id for m in images} == {f"{name}_optical_frame"}
    children = {t.child_frame_id for m in inbox.got["/tf_static"] for t in m.transforms}
    assert {"left_projector_frame", "right_projector_frame"} <= children


def test_the_frame_rate_changes_while_it_runs_and_sigint_stops_it(rospy, master, plane):
    import signal
    from dynamic_reconfigure.client import Client
    from sensor_msgs.msg import TimeReference
    inbox = Inbox(rospy, {"/ergbd/time_reference": TimeReference})
    node = start_node(master, f"replay:={plane / 'recording.raw'}", "loop:=1000", "frame_rate:=0",
                      "keep_every_scan:=true", name="reconfigured")
    client = Client("/reconfigured", timeout=20)
    assert client.get_configuration(timeout=10)["frame_rate"] == 0.0

    def frame_spacing_ms(seconds):
        """The median sensor time between the frames published over the next `seconds` of wall time."""
        with inbox.lock:
            first = len(inbox.got["/ergbd/time_reference"])
        time.sleep(seconds)
        with inbox.lock:
            refs = [m.time_ref.to_nsec() for m in inbox.got["/ergbd/time_reference"][first + 1:]]
        assert len(refs) >= 4
        return np.median(np.diff(refs)) / 1e6

    time.sleep(1.0)
    every_scan = frame_spacing_ms(1.5)
    assert client.update_configuration({"frame_rate": 5.0})["frame_rate"] == 5.0
    time.sleep(0.5)
    thinned = frame_spacing_ms(4.0)
    assert rospy.get_param("/reconfigured/frame_rate") == 5.0
    # A frame a scan, then the first scan at least 200 ms (5 Hz) after the frame before.
    scan_ms = ergbd.Sequence("M3L45").duration_us / 1000
    assert abs(every_scan - scan_ms) < 0.05 * scan_ms
    assert abs(thinned - np.ceil(200 / scan_ms) * scan_ms) < 1
    node.send_signal(signal.SIGINT)  # stops as Ctrl-C does: the run finished, every sink closed, exit 0
    finish(node, timeout=30)
    inbox.close()
