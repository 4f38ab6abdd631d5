"""Events from Python: the same as the tool's CSV conversion, Metavision's dtypes, batches, writers, errors."""

import json
import struct

import numpy as np
import pytest

import ergbd
from conftest import REAL, REAL_RECORDINGS, tool, tool_json

# Metavision's EventCD and EventExtTrigger (metavision_sdk_base), field for field.
METAVISION_CD = np.dtype({"names": ["x", "y", "p", "t"], "formats": ["<u2", "<u2", "<i2", "<i8"],
                          "offsets": [0, 2, 4, 8], "itemsize": 16})
METAVISION_TRIGGER = np.dtype({"names": ["p", "t", "id"], "formats": ["<i2", "<i8", "<i2"],
                               "offsets": [0, 8, 16], "itemsize": 24})


def read_csv(path):
    """The tool's CSV: '%geometry:W,H', then x,y,p,t lines (triggers: p,id,t), parsed without ergbd."""
    rows = np.loadtxt(path, delimiter=",", comments="%", dtype=np.int64, ndmin=2)
    return rows


@pytest.mark.parametrize("name", REAL_RECORDINGS)
def test_events_equal_the_tools_csv_conversion(name, tmp_path):
    csv = tmp_path / "events.csv"
    tool("convert", REAL / name, csv)
    rows = read_csv(csv)
    rec = ergbd.read_all(REAL / name)
    assert len(rec.cd) == len(rows) > 0
    for k, field in enumerate("xypt"):
        np.testing.assert_array_equal(rec.cd[field], rows[:, k], err_msg=field)
    trigger_csv = tmp_path / "events_trigger.csv"
    expected = read_csv(trigger_csv) if trigger_csv.exists() else np.zeros((0, 3), np.int64)
    assert len(rec.triggers) == len(expected)
    for k, field in enumerate(["p", "id", "t"]):
        np.testing.assert_array_equal(rec.triggers[field], expected[:, k], err_msg=field)
    # Iterated in batches, the same events.
    cd = np.concatenate([b.cd for b in ergbd.open(REAL / name, batch_events=4096)])
    np.testing.assert_array_equal(cd, rec.cd)


def test_reference_values_of_the_imx636_recording():
    # ../shared/data/real/README.md, from two independent decoders.
    rec = ergbd.read_all(REAL / "imx636_evt3_trigger.raw")
    cd = rec.cd
    assert len(cd) == 82_469 and int((cd["p"] == 1).sum()) == 41_439
    assert int(cd["x"].sum(dtype=np.int64)) == 42_078_718
    assert int(cd["y"].sum(dtype=np.int64)) == 31_656_267
    assert int(cd["t"].sum()) == 1_222_326_831_810
    assert tuple(cd[0]) == (354, 604, 1, 14224870) and tuple(cd[-1]) == (15, 157, 0, 15476187)
    assert rec.triggers.tolist() == [(0, 14547491, 0), (1, 14549491, 0)]
    assert rec.info["geometry"] == (1280, 720) and rec.info["format"] == "evt3"


def test_dtypes_are_metavisions():
    assert ergbd.EVENT_CD_DTYPE == METAVISION_CD and ergbd.EVENT_CD_DTYPE.itemsize == 16
    assert ergbd.EVENT_TRIGGER_DTYPE == METAVISION_TRIGGER
    batch = next(iter(ergbd.open(REAL / "gen3_evt2_faery.raw")))
    assert batch.cd.dtype == METAVISION_CD and batch.cd.ndim == 1
    assert batch.triggers.dtype == METAVISION_TRIGGER


def test_batches_are_bounded_in_time_order_and_views_that_outlive_the_batch():
    sizes, last_t = [], -1
    kept = None
    for batch in ergbd.open(REAL / "gen3_evt2_faery.raw", batch_events=10_000):
        sizes.append(len(batch.cd))
        assert batch.cd["t"][0] >= last_t and np.all(np.diff(batch.cd["t"]) >= 0)
        last_t = batch.cd["t"][-1]
        if kept is None:
            kept = batch.cd  # a view: the batch's memory stays alive while the array does
            assert not kept.flags["OWNDATA"]
    assert max(sizes) <= 10_000 and sum(sizes) == 521_252
    del batch
    assert tuple(kept[:3].tolist()) == ((35, 443, 1, 913716224), (36, 443, 1, 913716224), (74, 443, 1, 913716224))


@pytest.mark.parametrize("name", REAL_RECORDINGS)
def test_info_is_what_the_tool_reports(name):
    assert ergbd.info(REAL / name) == tool_json("info", "--json", REAL / name)


@pytest.mark.parametrize("fmt,suffix", [("evt2", ".raw"), ("evt3", ".raw"), ("dat", ".dat"), ("csv", ".csv")])
def test_every_writer_round_trips(fmt, suffix, tmp_path):
    rng = np.random.default_rng(7)
    n = 50_000
    cd = np.zeros(n, ergbd.EVENT_CD_DTYPE)
    cd["x"] = rng.integers(0, 640, n)
    cd["y"] = rng.integers(0, 480, n)
    cd["p"] = rng.integers(0, 2, n)
    cd["t"] = np.sort(rng.integers(1_000, 2_000_000, n))
    triggers = np.zeros(6, ergbd.EVENT_TRIGGER_DTYPE)
    triggers["t"] = [5_000, 5_235, 9_000, 9_235, 20_000, 20_235]
    triggers["p"] = [1, 0, 1, 0, 1, 0]
    path = tmp_path / f"events{suffix}"
    files = ergbd.write(path, cd, triggers, format=fmt, geometry=(640, 480))
    assert files[0] == path
    back = ergbd.read_all(path)
    np.testing.assert_array_equal(back.cd, cd)
    np.testing.assert_array_equal(back.triggers, triggers)
    assert back.info["geometry"] == (640, 480) and back.info["format"] == fmt


def test_a_structured_array_of_other_layout_is_converted_by_field():
    cd = np.array([(3, 4, 1, 10), (5, 6, 0, 20)], dtype=[("t", "<i8"), ("p", "<i4"), ("y", "<i4"), ("x", "<i4")])
    batch = ergbd.Batch(cd)
    assert batch.cd.tolist() == [(10, 1, 4, 3), (20, 0, 6, 5)]  # by name, not by position
    with pytest.raises(ValueError, match="structured"):
        ergbd.Batch(np.zeros(3))


def first_cd_word_offset(data, start):
    """The byte offset of the first EVT 2.0 CD word (type 0x0 or 0x1) at or after `start`: by the format's bits."""
    for offset in range(start, len(data), 4):
        (word,) = struct.unpack_from("<I", data, offset)
        if word >> 28 in (0, 1):
            return offset
    raise AssertionError("no CD word")


def test_an_event_outside_the_sensor_raises_input_error_with_its_offset(tmp_path):
    cd = np.zeros(100, ergbd.EVENT_CD_DTYPE)
    cd["x"], cd["y"], cd["p"], cd["t"] = 10, 20, 1, np.arange(100) * 10
    path = tmp_path / "good.raw"
    ergbd.write(path, cd, format="evt2", geometry=(640, 480))
    data = bytearray(path.read_bytes())
    offset = first_cd_word_offset(data, ergbd.open(path).info["data_offset"])
    offset = first_cd_word_offset(data, offset + 4 * 10)  # leave ten events before it
    (word,) = struct.unpack_from("<I", data, offset)
    struct.pack_into("<I", data, offset, (word & ~(0x7FF << 11)) | (2000 << 11))  # x = 2000 on a 640-wide sensor
    bad = tmp_path / "bad.raw"
    bad.write_bytes(bytes(data))
    seen = []
    with pytest.raises(ergbd.InputError) as caught:
        for batch in ergbd.open(bad, batch_events=1):
            seen.append(batch.cd.copy())
    error = caught.value
    assert error.offset == offset and error.file == str(bad)
    assert "2000" in error.problem and str(offset) in str(error)
    assert isinstance(error, ValueError)
    assert 0 < sum(len(s) for s in seen) < 100  # the events before it were handed out


def test_missing_file_and_bad_arguments():
    with pytest.raises(ergbd.FileError) as caught:
        ergbd.open("/nonexistent/recording.raw")
    assert isinstance(caught.value, OSError) and "/nonexistent/recording.raw" in str(caught.value)
    with pytest.raises(ValueError, match="format"):
        ergbd.open(REAL / "gen3_evt2_faery.raw", format="evt9")
    with pytest.raises(ValueError):
        ergbd.open(REAL / "gen3_evt2_faery.raw", geometry="640 by 480")


def test_a_long_recording_is_iterated_in_bounded_memory(tmp_path):
    def rss_mb():
        with open("/proc/self/status") as status:
            return next(int(line.split()[1]) for line in status if line.startswith("VmRSS")) / 1024

    path = tmp_path / "long.raw"
    rng = np.random.default_rng(1)
    chunk, chunks = 1_000_000, 24  # 24 M events: 384 MB as arrays
    with ergbd.Writer(path, "evt3", (640, 480)) as writer:
        for k in range(chunks):
            cd = np.zeros(chunk, ergbd.EVENT_CD_DTYPE)
            cd["x"] = rng.integers(0, 640, chunk)
            cd["y"] = rng.integers(0, 480, chunk)
            cd["p"] = 1
            cd["t"] = k * chunk + np.arange(chunk)
            writer.write(cd)
        del cd
    before = rss_mb()
    peak, total = before, 0
    for batch in ergbd.open(path, batch_events=1 << 16):
        total += len(batch.cd)
        peak = max(peak, rss_mb())
    assert total == chunk * chunks
    assert peak - before < 40, f"RSS grew by {peak - before:.0f} MB reading {total} events"
