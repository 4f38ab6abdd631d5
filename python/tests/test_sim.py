"""The twin from Python: in memory it gives the bytes the folder holds; its ground truth is the scene's geometry."""

import numpy as np

import ergbd
from conftest import PLANE_DEPTH_MM


def test_in_memory_equals_the_folder_and_the_counts(tmp_path):
    options = dict(scene="plane", depth=PLANE_DEPTH_MM, sequence="M2L1", duration=0.01, seed=3)
    run = ergbd.simulate(out=tmp_path, **options)
    sim = ergbd.simulate(**options)
    recorded = ergbd.read_all(run["recording"])
    assert sim.cd.dtype == ergbd.EVENT_CD_DTYPE and len(sim.cd) > 1000
    np.testing.assert_array_equal(sim.cd, recorded.cd)
    np.testing.assert_array_equal(sim.triggers, recorded.triggers)
    assert sim.counts["read_out"] == len(sim.cd) == run["counts"]["read_out"]
    assert sim.counts["triggers"] == len(sim.triggers)
    assert {p.name for p in run["files"]} >= {"recording.raw", "rig.yaml", "depth.tiff", "manifest.json"}


def test_a_plane_s_ground_truth_is_its_depth_and_the_seed_matters():
    sim = ergbd.simulate(scene="plane", depth=PLANE_DEPTH_MM, sequence="M2L1", duration=0.005, seed=1)
    depth, visible = sim.ground_truth["depth"], sim.ground_truth["visible"]
    assert depth.shape == (480, 640) and visible.dtype == np.uint8
    np.testing.assert_allclose(depth[depth > 0], PLANE_DEPTH_MM, rtol=1e-5)  # fronto-parallel: Z is the distance
    other = ergbd.simulate(scene="plane", depth=PLANE_DEPTH_MM, sequence="M2L1", duration=0.005, seed=2)
    assert not np.array_equal(sim.cd, other.cd)


def test_the_simulator_streams_in_time_order():
    sim = ergbd.Simulator(scene="plane", sequence="M1", duration=0.004, preset="ideal")
    last, n = -1, 0
    for batch in sim:
        t = np.concatenate([batch.cd["t"], batch.triggers["t"]])
        if len(t):
            assert t.min() >= last
            last = t.max()
        n += len(batch.cd)
    assert sim.progress == 1.0 and n == sim.counts["read_out"] > 0
