"""`ergbd run --view` as a Foxglove WebSocket client sees it: the server's info and channels, subscriptions,
depth frames equal to the ones `reconstruct` writes, nothing for a channel nobody subscribes to, and HTTP that
serves its folder and nothing outside it. (A slow client: tests/view/test_view.cpp.)"""

import asyncio
import json
import socket
import struct

import numpy as np
import websockets
from PIL import Image

from conftest import run_tool, serve

SUBPROTOCOL = "foxglove.websocket.v1"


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
