"""Sequences from Python: the paper's structure, the DMD images, the trigger pulses, the LightCrafter export."""

import json

import numpy as np
import pytest

import ergbd


def test_m3l45_is_an_id_45_lines_and_three_colours():
    seq = ergbd.Sequence("M3L45")
    labels = [p.label for p in seq.patterns]
    assert labels == ["ID"] + [f"D{m}" for m in range(1, 46)] + ["R", "G", "B"]
    assert seq.mode == 3 and len(seq) == 49
    assert [p.role for p in seq.patterns[:2]] == ["id", "depth"] and seq.patterns[-1].led == "blue"
    assert seq.duration_us == sum(p.period_us for p in seq.patterns)
    assert seq.patterns[0].exposure_us == 270  # mode 3's ID (240 + 10 x mode)
    assert len(seq.line_columns) == 45


def test_trigger_edges_are_the_exposures():
    seq = ergbd.Sequence("M3L45")
    edges = seq.trigger_edges(t0=1000, scans=2)
    assert edges.dtype == ergbd.EVENT_TRIGGER_DTYPE
    rising, falling = edges[edges["p"] == 1]["t"], edges[edges["p"] == 0]["t"]
    assert len(rising) == len(falling) == 2 * len(seq)
    exposures = [p.exposure_us for p in seq.patterns] * 2
    np.testing.assert_array_equal(falling - rising, exposures)
    assert rising[0] == 1000 and rising[len(seq)] == 1000 + seq.duration_us


def test_a_line_pattern_lights_exactly_its_columns():
    seq = ergbd.Sequence("M3L45")
    for m in (0, 22, 44):
        p = next(i for i, pat in enumerate(seq.patterns) if pat.depth_index == m)
        image = seq.image(p)
        assert image.shape == (1140, 912) and image.dtype == np.uint8
        first, width = seq.line_columns[m]
        lit = np.flatnonzero(image.max(axis=0))
        np.testing.assert_array_equal(lit, np.arange(first, first + width))
        assert np.all(image[:, first:first + width] == 255)  # every row
    assert seq.image(0).max() == 0  # the ID is blank


def test_unknown_names_and_impossible_sequences_are_refused():
    with pytest.raises(ValueError, match="M9"):
        ergbd.Sequence("M9L3")
    with pytest.raises(IndexError):
        ergbd.Sequence("M1").image(99)
    assert "M3L45" in ergbd.sequence_names() and "M1-gap" in ergbd.sequence_names()


def test_export_writes_the_lightcrafter_files(tmp_path):
    seq = ergbd.Sequence("M3L23")
    files = seq.export(tmp_path)
    assert len(files["native"]) == len(seq) and all(p.exists() for p in files["native"])
    lut = json.loads(files["lut_json"].read_text())
    assert json.loads(files["sequence_json"].read_text())["name"] == seq.to_dict()["name"] == "M3L23"
    # 24 one-bit planes to a 24-bit image: M3L23's 23 lines and one solid plane for its colours fit two at most.
    assert 1 <= len(files["flash_images"]) <= 2 and lut
    assert files["commands_bin"].stat().st_size % 64 == 0
    sheet = seq.contact_sheet()
    assert sheet.ndim == 3 and sheet.shape[2] == 3 and sheet.dtype == np.uint8
