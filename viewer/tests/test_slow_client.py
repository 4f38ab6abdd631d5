"""A Foxglove WebSocket client that subscribes to everything and never reads does not slow `ergbd run --view`. (Its
own ctest entry, run alone: whether a paced run drops scans depends on what else the machine is doing.)"""

import asyncio
import json

import websockets

from conftest import SUBPROTOCOL, run_tool, serve


def test_a_client_that_never_reads_costs_the_run_no_scan(tmp_path):
    """Subscribed to every channel, it reads nothing (its library stops reading after one message): the server drops
    what it cannot send, and the run, paced, never waits for it: it drops no scan. (A client the run waited for
    would hold it up for good; 1 s of lag allowed, a tenth of the speed and the machine to itself (ctest runs it
    alone) keep the drops that are not the client's out: the default 40 ms drops a few scans at the start while the
    latency is estimated, other tests' load some more, and a looped replay those at its seams. At a quarter of the
    speed, a CI machine that ran 2.5 times slower than usual made frames barely faster than the scans came, and
    dropped 15 of them.)"""
    run_tool("simulate", "--scene", "plane", "--depth", 700, "--duration", 0.6, "--out", tmp_path / "sim")
    process, port = serve(tmp_path / "sim" / "recording.raw", tmp_path / "live", "--speed", 0.1, "--max-lag-ms", 1000)

    async def stall():
        ws = await websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], max_size=None,
                                      max_queue=1, read_limit=1024, close_timeout=0.5)
        json.loads(await ws.recv())
        channels = json.loads(await ws.recv())["channels"]
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": c["id"], "channelId": c["id"]} for c in channels]}))
        out, err = await asyncio.get_running_loop().run_in_executor(None, process.communicate)
        await ws.close()
        return out, err

    out, err = asyncio.run(stall())
    assert process.returncode == 0, err  # it closed the connection of a client that does not read, too
    summary = json.loads((tmp_path / "live" / "summary.json").read_text())
    assert summary["scans_dropped"] == 0 and summary["frames"] > 40
    dropped = int(out.split("messages dropped for slow clients")[0].split()[-1].replace(",", ""))
    assert dropped > 0
