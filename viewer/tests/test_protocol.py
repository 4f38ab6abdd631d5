"""`ergbd run --view` and `ergbd view` as a Foxglove WebSocket client sees them: the server's info and channels,
subscriptions, depth frames equal to the ones `reconstruct` writes, nothing for a channel nobody subscribes to, the
controls as parameters, and HTTP that serves its folder and nothing outside it. (A slow client:
test_slow_client.py, tests/view/test_view.cpp; the page: browser.test.mjs.)"""

import asyncio
import json
import socket
import struct
import subprocess

import numpy as np
import websockets
from PIL import Image

from conftest import SUBPROTOCOL, TOOL, free_port, run_tool, serve, wait_for_port


async def connect(port, **kwargs):
    ws = await websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], max_size=None, **kwargs)
    info = json.loads(await ws.recv())
    advertise = json.loads(await ws.recv())
    return ws, info, {c["topic"]: c for c in advertise["channels"]}


def message_data(frame):
    """Opcode 0x01, the subscription id, the timestamp (ns), the payload."""
    op, subscription, stamp = struct.unpack_from("<BIQ", frame)
    assert op == 1
    return subscription, stamp, frame[13:]


def test_depth_frames_equal_the_tools_and_unwatched_channels_send_nothing(plane, tmp_path):
    from sensor_msgs.msg import Image as ImageMsg
    run_tool("reconstruct", plane / "recording.raw", "--out", tmp_path / "ref", "--every-frame")
    reference = {np.array(Image.open(p)).astype("<u2").tobytes()
                 for p in (tmp_path / "ref" / "frames").glob("scan_*_depth.png")}
    process, port = serve(plane / "recording.raw", tmp_path / "live", "--loop", 20, "--keep-every-scan")

    async def session():
        ws, info, channels = await connect(port)
        assert info["op"] == "serverInfo" and ws.subprotocol == SUBPROTOCOL
        depth = channels["/ergbd/depth/image_rect_raw"]
        assert (depth["encoding"], depth["schemaName"]) == ("ros1", "sensor_msgs/Image")
        assert "uint32 height" in depth["schema"]  # the message definition, as a bag stores it
        assert {"/ergbd/events", "/ergbd/events/tagged", "/ergbd/depth/color/points", "/tf_static"} <= set(channels)
        # Nothing before a subscription.
        try:
            await asyncio.wait_for(ws.recv(), timeout=1.0)
            raise AssertionError("a message came unasked")
        except asyncio.TimeoutError:
            pass
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 42, "channelId": depth["id"]}]}))
        images = []
        while len(images) < 6:
            subscription, stamp, payload = message_data(await ws.recv())
            assert subscription == 42 and stamp > 0
            images.append(ImageMsg().deserialize(payload))
        await ws.send(json.dumps({"op": "frobnicate"}))
        while True:
            m = await ws.recv()
            if isinstance(m, str):
                status = json.loads(m)
                break
        await ws.close()
        return images, status

    images, status = asyncio.run(session())
    process.kill()
    process.wait()
    assert all((img.encoding, img.width, img.height) == ("16UC1", 640, 480) for img in images)
    # Pixel for pixel reconstruct's frames, bar those of a scan cut where the loop starts the recording again.
    same = sum(np.frombuffer(img.data, "<u2").tobytes() in reference for img in images)
    assert same >= len(images) - 2
    assert status["op"] == "status" and status["level"] == 1 and "frobnicate" in status["message"]


def http_get(port, path):
    with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
        s.sendall(f"GET {path} HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n".encode())
        data = b""
        while chunk := s.recv(65536):
            data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    return int(head.split()[1]), body


def test_http_serves_the_page_folder_and_nothing_outside_it(plane, tmp_path):
    page = tmp_path / "page"
    page.mkdir()
    (page / "index.html").write_text("<html>ergbd</html>")
    (tmp_path / "secret.txt").write_text("not yours")
    process, port = serve(plane / "recording.raw", tmp_path / "live", "--loop", 20, "--view-page", page)
    try:
        assert http_get(port, "/") == (200, b"<html>ergbd</html>")
        assert http_get(port, "/index.html?v=1")[0] == 200
        for escape in ("/../secret.txt", "/..%2fsecret.txt", f"/{tmp_path}/secret.txt", "//etc/passwd",
                       "/../../../../etc/passwd"):
            status, body = http_get(port, escape)
            assert status == 404 and b"not yours" not in body and b"root:" not in body, escape
    finally:
        process.kill()
        process.wait()


async def parameters(ws, request):
    """Sends a parameter request; returns the parameterValues answer (and any status messages before it)."""
    await ws.send(json.dumps(request))
    statuses = []
    while True:
        m = await ws.recv()
        if isinstance(m, str):
            m = json.loads(m)
            if m["op"] == "parameterValues" and m.get("id") == request.get("id"):
                return {p["name"]: p["value"] for p in m["parameters"]}, statuses
            if m["op"] == "status":
                statuses.append(m["message"])


def test_the_controls_are_parameters_and_pause_stops_the_frames(plane, tmp_path):
    process, port = serve(plane / "recording.raw", tmp_path / "live", "--loop", 5000, "--keep-every-scan")  # ended by the test

    async def session():
        ws, info, channels = await connect(port)
        assert {"parameters", "parametersSubscribe"} <= set(info["capabilities"])
        values, _ = await parameters(ws, {"op": "getParameters", "parameterNames": [], "id": "all"})
        assert values == {"paused": False, "frame_rate": 30, "recording": ""}
        # A wrong type, a value out of range, a read-only or unknown name: refused with a status naming it.
        values, statuses = await parameters(ws, {"op": "setParameters", "id": "bad", "parameters": [
            {"name": "frame_rate", "value": "fast"}, {"name": "recording", "value": "mp4"},
            {"name": "nonsense", "value": 1}]})
        assert values == {"frame_rate": 30, "recording": ""}
        assert any("frame_rate" in s and "type" in s for s in statuses)
        assert any("recording" in s and '"bag" or "raw"' in s for s in statuses)
        assert any("nonsense" in s for s in statuses)
        depth = channels["/ergbd/depth/image_rect_raw"]["id"]
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": depth}]}))

        async def frames_within(seconds, enough=None):
            """Depth frames received in `seconds`, or as soon as `enough` have (a loaded machine is slow to make
            them: the run reconstructs as it goes)."""
            n, end = 0, asyncio.get_running_loop().time() + seconds
            while (left := end - asyncio.get_running_loop().time()) > 0 and n != enough:
                try:
                    m = await asyncio.wait_for(ws.recv(), timeout=left)
                except asyncio.TimeoutError:
                    break
                n += isinstance(m, bytes) and message_data(m)[0] == 1
            return n

        assert await frames_within(30, enough=4) == 4
        values, _ = await parameters(ws, {"op": "setParameters", "id": "p", "parameters": [
            {"name": "paused", "value": True}]})
        assert values == {"paused": True}
        await frames_within(0.3)  # those already sent
        assert await frames_within(1.5) == 0
        await parameters(ws, {"op": "setParameters", "id": "r", "parameters": [{"name": "paused", "value": False}]})
        assert await frames_within(30, enough=4) == 4
        await ws.close()

    try:
        asyncio.run(session())
    finally:
        process.kill()
        process.wait()


def test_view_serves_a_finished_runs_frames_one_by_one(plane, tmp_path):
    run_tool("reconstruct", plane / "recording.raw", "--out", tmp_path / "rec", "--every-frame")
    scans = sorted((tmp_path / "rec" / "frames").glob("scan_*_depth.png"))
    port = free_port()
    process = subprocess.Popen([TOOL, "view", tmp_path / "rec", "--rig", plane / "rig.yaml", "--port", str(port)],
                               stderr=subprocess.PIPE, text=True)
    wait_for_port(port, process)

    async def session():
        ws, info, channels = await connect(port)
        values, _ = await parameters(ws, {"op": "getParameters", "parameterNames": ["frame_count", "frame_name"],
                                          "id": "n"})
        assert values == {"frame_count": len(scans), "frame_name": f"scan {int(scans[0].name[5:10])}"}
        depth = channels["/ergbd/depth/image_rect_raw"]["id"]
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": depth}]}))
        for index in (len(scans) - 1, 1):
            await parameters(ws, {"op": "setParameters", "id": f"i{index}",
                                  "parameters": [{"name": "frame_index", "value": index}]})
            expected = np.array(Image.open(scans[index])).astype("<u2").tobytes()
            for _ in range(20):  # the frame shown before may still be on its way
                m = await ws.recv()
                if isinstance(m, bytes) and ImageMsg().deserialize(message_data(m)[2]).data == expected:
                    break
            else:
                raise AssertionError(f"frame {index} never came")
        values, statuses = await parameters(ws, {"op": "setParameters", "id": "x",
                                                 "parameters": [{"name": "frame_index", "value": len(scans)}]})
        assert values == {"frame_index": 1} and any(f"0 to {len(scans) - 1}" in s for s in statuses)
        await ws.close()

    from sensor_msgs.msg import Image as ImageMsg
    try:
        asyncio.run(session())
    finally:
        process.terminate()
        assert process.wait(timeout=10) == 0


def test_view_names_what_is_missing(plane, tmp_path):
    (tmp_path / "empty").mkdir()
    done = subprocess.run([TOOL, "view", tmp_path / "empty", "--rig", plane / "rig.yaml"], capture_output=True,
                          text=True, timeout=30)
    assert done.returncode != 0 and "no frame here" in done.stderr and str(tmp_path / "empty") in done.stderr
    done = subprocess.run([TOOL, "view", tmp_path / "empty"], capture_output=True, text=True, timeout=30)
    assert done.returncode != 0 and "--rig" in done.stderr

