"""`ergbd reconstruct --bag`, read back with Debian's python3-rosbag: indexed, LZ4, in time order, and the same
values as the tool's own files: the frames' depth and colour, the tagged events, the recording's events, the rig."""

import csv
import struct

import numpy as np
import pytest
import rosbag
from PIL import Image

import ergbd
from conftest import PLANE_DEPTH_MM, run_tool

TOPICS = {
    "/ergbd/events": "event_camera_msgs/EventPacket",
    "/ergbd/events/tagged": "sensor_msgs/PointCloud2",
    "/ergbd/events_rate": "std_msgs/UInt32",
    "/ergbd/depth/image_rect_raw": "sensor_msgs/Image",
    "/ergbd/depth/camera_info": "sensor_msgs/CameraInfo",
    "/ergbd/color/image_raw": "sensor_msgs/Image",
    "/ergbd/color/camera_info": "sensor_msgs/CameraInfo",
    "/ergbd/aligned_depth_to_color/image_raw": "sensor_msgs/Image",
    "/ergbd/depth/color/points": "sensor_msgs/PointCloud2",
    "/ergbd/time_reference": "sensor_msgs/TimeReference",
    "/tf_static": "tf2_msgs/TFMessage",
    "/diagnostics": "diagnostic_msgs/DiagnosticArray",
}


@pytest.fixture(scope="module")
def run(plane, tmp_path_factory):
    out = tmp_path_factory.mktemp("rec")
    run_tool("reconstruct", plane / "recording.raw", "--out", out, "--every-frame", "--events", out / "tagged.csv",
             "--bag", out / "run.bag", "--bag-rate", 0)
    bag = rosbag.Bag(str(out / "run.bag"))  # refuses a bag that is not indexed
    yield out, bag
    bag.close()


def messages(bag, topic):
    return [m for _, m, _ in bag.read_messages(topics=[topic])]


def test_indexed_lz4_every_topic_in_time_order(run):
    _, bag = run
    info = bag.get_type_and_topic_info()
    assert {t: v.msg_type for t, v in info.topics.items()} == TOPICS
    assert info.msg_types["event_camera_msgs/EventPacket"] == "8a6101b351a64529ac77bd8b71074e52"  # upstream's MD5
    assert bag.get_compression_info().compression == "lz4"
    # Written in time order: no chunk starts before the one before it ends.
    chunks = sorted(bag._chunks, key=lambda c: c.pos)
    assert len(chunks) > 1
    for a, b in zip(chunks, chunks[1:]):
        assert b.start_time >= a.end_time


def test_depth_and_colour_are_the_frames_the_tool_wrote(run):
    out, bag = run
    pngs = sorted((out / "frames").glob("scan_*_depth.png"))
    depth = messages(bag, "/ergbd/depth/image_rect_raw")
    colour = messages(bag, "/ergbd/color/image_raw")
    aligned = messages(bag, "/ergbd/aligned_depth_to_color/image_raw")
    assert len(depth) == len(colour) == len(aligned) == len(pngs) >= 5
    for d, c, a, png in zip(depth, colour, aligned, pngs):
        assert (d.encoding, d.width, d.height, d.header.frame_id) == ("16UC1", 640, 480, "ergbd_optical_frame")
        mm = np.frombuffer(d.data, dtype="<u2").reshape(480, 640)
        np.testing.assert_array_equal(mm, np.array(Image.open(png)))
        assert a.data == d.data and a.header.stamp == d.header.stamp
        assert c.encoding == "rgb8" and c.header.stamp == d.header.stamp
        rgb = np.frombuffer(c.data, dtype=np.uint8).reshape(480, 640, 3)
        want = np.array(Image.open(str(png).replace("_depth.png", "_colour.png")).convert("RGB"))
        np.testing.assert_array_equal(rgb, want)
    # The plane at its depth, in the frames' middle.
    mm = np.frombuffer(depth[2].data, dtype="<u2")
    assert abs(np.median(mm[mm > 0]) - PLANE_DEPTH_MM) < 0.005 * PLANE_DEPTH_MM


def cloud_fields(cloud):
    """A PointCloud2 as a numpy structured array, from its own field table."""
    types = {2: "u1", 1: "i1", 4: "<u2", 3: "<i2", 6: "<u4", 5: "<i4", 7: "<f4", 8: "<f8"}
    dtype = np.dtype({"names": [f.name for f in cloud.fields], "formats": [types[f.datatype] for f in cloud.fields],
                      "offsets": [f.offset for f in cloud.fields], "itemsize": cloud.point_step})
    return np.frombuffer(cloud.data, dtype=dtype, count=cloud.width * cloud.height)


def test_the_tagged_clouds_hold_the_tagged_events_files_points(run):
    out, bag = run
    with open(out / "tagged.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["outcome"] in ("0", "1")]  # depth, colour
    clouds = messages(bag, "/ergbd/events/tagged")
    assert len(clouds) >= 5
    points = np.concatenate([cloud_fields(c) for c in clouds])
    assert len(points) == len(rows)
    u = np.array([int(r["x"]) for r in rows])
    v = np.array([int(r["y"]) for r in rows])
    np.testing.assert_array_equal(points["u"], u)
    np.testing.assert_array_equal(points["v"], v)
    np.testing.assert_array_equal(points["pattern"], [int(r["pattern"]) for r in rows])
    np.testing.assert_array_equal(points["polarity"], [int(r["p"]) for r in rows])
    depth = np.array([r["outcome"] == "0" for r in rows])
    z_mm = np.array([float(r["Z"]) if r["Z"] else np.nan for r in rows])
    np.testing.assert_allclose(points["z"][depth] * 1000, z_mm[depth], atol=0.006)  # the CSV has 0.01 mm
    assert np.isnan(points["z"][~depth]).all()
    # Each event's time: its cloud's first event's plus t, in ns.
    t_us = np.array([int(r["t"]) for r in rows])
    start = 0
    for c in clouds:
        n = c.width
        np.testing.assert_array_equal(cloud_fields(c)["t"], (t_us[start:start + n] - t_us[start]) * 1000)
        start += n


def test_the_event_packets_decode_to_the_recordings_events(run, plane):
    _, bag = run
    packets = messages(bag, "/ergbd/events")
    assert [p.seq for p in packets] == list(range(len(packets)))
    assert all(p.encoding == "evt3" and (p.width, p.height) == (640, 480) for p in packets)
    words = b"".join(p.events for p in packets)
    reader = ergbd.open_bytes(words, format="evt3", geometry=(640, 480))
    cd = ergbd.concatenate([b.cd for b in reader])
    reader = ergbd.open_bytes(words, format="evt3", geometry=(640, 480))
    triggers = np.concatenate([b.triggers for b in reader])
    want = ergbd.read_all(plane / "recording.raw")
    np.testing.assert_array_equal(cd, want.cd)
    np.testing.assert_array_equal(triggers, want.triggers)
    # A millisecond a packet, each stamped in order.
    stamps = [p.header.stamp.to_nsec() for p in packets]
    assert stamps == sorted(stamps)
    span_ms = (want.cd["t"][-1] - want.cd["t"][0]) / 1000
    assert span_ms <= len(packets) <= span_ms + 2


def test_the_transforms_and_camera_info_are_the_rigs(run, plane):
    _, bag = run
    rig = ergbd.load_rig(plane / "rig.yaml")
    info = messages(bag, "/ergbd/depth/camera_info")[0]
    k = rig.camera.K
    np.testing.assert_allclose(np.reshape(info.K, (3, 3)), k)
    assert (info.width, info.height, info.distortion_model) == (640, 480, "plumb_bob")
    (tf,) = messages(bag, "/tf_static")
    by_child = {t.child_frame_id: t for t in tf.transforms}
    proj = by_child["ergbd_projector_frame"]
    assert proj.header.frame_id == "ergbd_optical_frame"
    t = proj.transform.translation
    # The projector's centre in the camera frame: -R^T T, in metres.
    np.testing.assert_allclose([t.x, t.y, t.z], -rig.R.T @ rig.T / 1000, atol=1e-9)
    q = proj.transform.rotation
    x, y, z, w = q.x, q.y, q.z, q.w
    rotation = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    np.testing.assert_allclose(rotation, rig.R.T, atol=1e-9)
    assert by_child["ergbd_optical_frame"].header.frame_id == "ergbd_link"


def test_a_bag_split_by_size_is_complete_parts(plane, tmp_path):
    run_tool("reconstruct", plane / "recording.raw", "--out", tmp_path, "--bag", tmp_path / "split.bag",
             "--bag-split-mb", 4, "--bag-rate", 0)
    parts = sorted(tmp_path.glob("split_*.bag"))
    assert len(parts) >= 3 and not list(tmp_path.glob("*.active"))
    total = 0
    for part in parts:
        with rosbag.Bag(str(part)) as bag:
            topics = bag.get_type_and_topic_info().topics
            assert "/tf_static" in topics  # each part stands alone
            if "/ergbd/depth/image_rect_raw" in topics:
                total += topics["/ergbd/depth/image_rect_raw"].message_count
    assert parts[0].stat().st_size < 4e6 + 3e6  # a part ends with the chunk that passes the size
    assert total >= 5


def test_a_bag_that_cannot_be_written_is_a_clear_error(plane, tmp_path):
    import subprocess
    from conftest import TOOL
    done = subprocess.run([TOOL, "reconstruct", str(plane / "recording.raw"), "--out", str(tmp_path), "--bag",
                           str(tmp_path / "missing" / "run.bag")], capture_output=True, text=True)
    assert done.returncode != 0
    assert "missing/run.bag: cannot write the bag" in done.stderr


def test_a_live_runs_bag_is_stamped_in_host_time(plane, tmp_path):
    import time
    start = time.time()
    run_tool("run", "--replay", plane / "recording.raw", "--quiet", "--keep-every-scan", "--out", tmp_path,
             "--bag", tmp_path / "live.bag", "--camera-name", "rig2")
    end = time.time()
    with rosbag.Bag(str(tmp_path / "live.bag")) as bag:
        packets = [(m.header.stamp.to_sec(), m) for _, m, _ in bag.read_messages(topics=["/rig2/events"])]
        depth = [m for _, m, _ in bag.read_messages(topics=["/rig2/depth/image_rect_raw"])]
    assert depth and depth[0].header.frame_id == "rig2_optical_frame"
    # Paced at its own speed: the stamps are the host's clock while it ran, and span the recording's time.
    assert start <= packets[0][0] and packets[-1][0] <= end
    want = ergbd.read_all(plane / "recording.raw").cd["t"]
    assert abs((packets[-1][0] - packets[0][0]) - (want[-1] - want[0]) * 1e-6) < 0.005
