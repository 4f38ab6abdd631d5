"""ergbd: an event camera and a DLP projector as a colour-and-depth sensor (E-RGB-D), from Python.

The C++ library, not a subprocess: events come as numpy structured arrays with Metavision's field names and types,
images as arrays viewing the C++ memory, and the long calls release the GIL.

    import ergbd
    for batch in ergbd.open("recording.raw"):      # bounded memory, batch by batch
        batch.cd["x"], batch.cd["t"], batch.triggers["p"]

    rec = ergbd.Reconstructor(ergbd.load_rig("rig.yaml"), ["M3L45"])
    for batch in ergbd.open("recording.raw"):
        rec.push(batch)
        for frame in rec.take_frames():
            frame.depth, frame.colour_srgb, frame.cloud()

docs/python.md walks through it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Iterator, Optional, Sequence as _Seq, Union

import numpy as np

from ._ergbd import (  # noqa: F401  (the public names)
    EVENT_CD_DTYPE,
    EVENT_TRIGGER_DTYPE,
    OUTCOME_NAMES,
    TAGGED_EVENT_DTYPE,
    Batch,
    Calibration,
    CalibrationError,
    FileError,
    Frame,
    InputError,
    Intrinsics,
    Pattern,
    Reader,
    Reconstructor,
    Rig,
    Sequence,
    SequenceError,
    Simulator,
    Writer,
    __version__,
    calibrate,
    calibrate_colour,
    default_candidates,
    default_rig,
    default_rig_path,
    evaluate,
    info,
    load_rig,
    open,
    open_bytes,
    sequence_names,
    simulate_to,
)
from . import _ergbd

PathLike = Union[str, "os.PathLike[str]"]


def concatenate(parts, dtype=None) -> np.ndarray:
    """Joins arrays of events (batch.cd of every batch, ...) keeping their dtype as it is: numpy's own concatenate
    drops the padding of Metavision's layout (16 bytes a CD event), so its result would not be EVENT_CD_DTYPE."""
    parts = list(parts)
    if dtype is None:
        if not parts:
            raise ValueError("concatenate: no arrays, and no dtype given")
        dtype = parts[0].dtype
    out = np.empty(sum(len(p) for p in parts), dtype)
    at = 0
    for p in parts:
        out[at:at + len(p)] = p  # same fields in the same order: numpy assigns them by position
        at += len(p)
    return out


@dataclass
class Recording:
    """A whole recording in memory: CD events, trigger edges and what the file says about itself."""

    cd: np.ndarray
    triggers: np.ndarray
    info: dict


def read_all(path: PathLike, format: Optional[str] = None, geometry=None) -> Recording:
    """Reads a whole recording into memory (for small files; prefer open() for anything large)."""
    cd, triggers, file_info = _ergbd._read_all(path, format, geometry)
    return Recording(cd, triggers, file_info)


def write(path: PathLike, cd=None, triggers=None, format: Optional[str] = None, geometry=None, date: str = ""):
    """Writes events to a file in one go (format from the extension unless given); returns the files written."""
    with Writer(path, format, geometry, date) as writer:
        writer.write(cd, triggers)
        return writer.close()


@dataclass
class Simulation:
    """The twin's output kept in memory: events, trigger edges, the ground truth per pixel and the counts."""

    cd: np.ndarray
    triggers: np.ndarray
    ground_truth: dict
    counts: dict
    sequence: Sequence


def simulate(scene: str = "duck", sequence: str = "M3L45", duration: float = 0.1, seed: int = 1,
             out: Optional[PathLike] = None, format: str = "evt2", **options):
    """Runs the digital twin.

    With `out`, writes the folder `ergbd simulate` writes (recording.raw, rig.yaml, the ground truth, previews,
    manifest.json) and returns a dict of the recording's path, every file, the counts and the time taken. Without,
    returns a Simulation with the events as arrays (for short runs: a second of the default scene is ~4 M events).
    Options as Simulator's: rig, preset ('default', 'ideal', 'noisy'), depth, latency_us, off_events.
    """
    if out is not None:
        return simulate_to(out, format, scene, sequence, duration, seed, **options)
    sim = Simulator(scene, sequence, duration, seed, **options)
    cds, triggers = [], []
    for batch in sim:
        cds.append(batch.cd)
        triggers.append(batch.triggers)
    return Simulation(concatenate(cds, EVENT_CD_DTYPE), concatenate(triggers, EVENT_TRIGGER_DTYPE), sim.ground_truth,
                      sim.counts, sim.sequence)


def frames(path: PathLike, rig: Union[Rig, PathLike, None] = None, sequences=None,
           batch_events: int = 1 << 16, **options) -> Iterator[Frame]:
    """The frames of a recording, one by one as they complete (bounded memory, whatever its length).

    rig: a Rig or a rig file; default, as `ergbd reconstruct`, the session file's or rig.yaml beside the recording.
    sequences: default those of the session file beside it, else every sequence the project names. Options as
    Reconstructor's.
    """
    if rig is None:
        rig = default_rig_path(path)
        if rig is None:
            raise InputError(f"{path}: no rig given, and neither a session file nor a rig.yaml beside it names one")
    if not isinstance(rig, Rig):
        rig = load_rig(rig)
    if sequences is None:
        sequences, _ = default_candidates(path)
    rec = Reconstructor(rig, sequences, **options)
    with open(path, batch_events=batch_events) as reader:
        for batch in reader:
            rec.push(batch)
            yield from rec.take_frames()
    rec.finish()
    yield from rec.take_frames()


__all__ = [name for name in dir() if not name.startswith("_") and name not in ("annotations", "os", "np")]
