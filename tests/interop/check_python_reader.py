#!/usr/bin/python3
"""python/vrgarment/recording.py against `vrgarment recording dump` on a recording it makes: the
header, every frame (time, index, substep, vertices, hands, headset, grasped ids, events) and every
input record; a cut-off copy reads to its last intact frame, marked incomplete; a damaged byte is
named, or skipped with skip_damaged=True as `recording check` counts. Exits non-zero on a mismatch."""
import argparse
import json
import os
import shutil
import subprocess
import sys

import numpy as np


def hand_matches(h, j):
    assert bool(h["flags"] & 1) == j["active"]
    if not j["active"]:
        return
    assert h["time_ns"] == j["time_ns"]
    w = h["world_from_wrist"]
    assert np.array_equal(w[:3], np.float32(j["wrist"]["p"])), (w, j["wrist"])
    assert np.array_equal(w[3:], np.float32(j["wrist"]["q"]))
    for k, jj in enumerate(j["joints"]):
        assert np.array_equal(h["joints"]["pose"][k][:3], np.float32(jj["p"]))
        assert h["joints"]["radius"][k] == np.float32(jj["r"])
        assert bool(h["joints"]["flags"][k] & 1) == jj["valid"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vrgarment", required=True)
    ap.add_argument("--python", required=True, help="the folder holding the vrgarment package")
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    sys.path.insert(0, a.python)
    from vrgarment import RecordingError, open_recording
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    subprocess.run([a.vrgarment, "record", "--task", "folding", "--category", "Skirt", "--seed", "4",
                    "--vertices", "400", "--out", a.work], check=True, capture_output=True)
    path = os.path.join(a.work, "folding_Skirt_000004.vrgrec")
    rec = open_recording(path)
    lines = [json.loads(l) for l in subprocess.run(
        [a.vrgarment, "recording", "dump", path, "--header", "--inputs"], check=True,
        capture_output=True, text=True).stdout.splitlines()]
    assert rec.complete and rec.footer["frames"] == len(rec.frames)
    assert lines[0]["header"] == rec.header
    dumped_frames = [l for l in lines[1:] if l["record"] == "frame"]
    dumped_inputs = [l for l in lines[1:] if l["record"] == "input"]
    assert len(dumped_frames) == len(rec.frames) > 10, (len(dumped_frames), len(rec.frames))
    assert len(dumped_inputs) == len(rec.inputs.substep) > 2
    n = len(rec.header["garment"]["rest_positions"]) // 3
    events = 0
    for k, j in enumerate(dumped_frames):
        assert rec.frames.time_ns[k] == j["time_ns"] and rec.frames.index[k] == j["index"]
        assert rec.frames.substep[k] == j["substep"]
        assert np.array_equal(rec.frames.positions[k], np.float32(j["vertices"]).reshape(n, 3)), k
        for h, name in enumerate(["left", "right"]):
            hand_matches(rec.frames.hands[k, h], j[name])
            ids = [i for i in rec.frames.grip_vertex_ids[k, h] if i >= 0] or [-1]
            assert ids == j[name + "_grip_vertex_id"], (k, ids, j[name + "_grip_vertex_id"])
        assert rec.frames.headset_valid[k] == j["headset"]["valid"]
        assert np.array_equal(rec.frames.world_from_head[k][:3], np.float32(j["headset"]["p"]))
        mine = [dict((kk, v) for kk, v in e.items() if kk != "frame")
                for e in rec.events if e["frame"] == k]
        assert mine == j["events"], (k, mine, j["events"])
        events += len(mine)
    assert events == len(rec.events) and any(e["type"] == "grasp" for e in rec.events)
    for i, j in enumerate(dumped_inputs):
        assert rec.inputs.substep[i] == j["substep"] and rec.inputs.time_ns[i] == j["time_ns"]
        hand_matches(rec.inputs.hands[i, 0], j["left"])
        hand_matches(rec.inputs.hands[i, 1], j["right"])
    assert np.array_equal(rec.garment_array("nocs"), np.float32(rec.header["garment"]["nocs"]).reshape(-1, 3))

    data = open(path, "rb").read()
    cut = os.path.join(a.work, "cut.vrgrec")
    open(cut, "wb").write(data[:int(rec.frames.offsets[len(rec.frames) // 2]) + 100])
    part = open_recording(cut)
    assert not part.complete and part.footer is None
    assert len(part.frames) == len(rec.frames) // 2, (len(part.frames), len(rec.frames))
    assert np.array_equal(part.frames.positions, rec.frames.positions[:len(part.frames)])

    bad = bytearray(data)
    at = int(rec.frames.offsets[5]) + 40
    bad[at] ^= 0x40
    damaged = os.path.join(a.work, "damaged.vrgrec")
    open(damaged, "wb").write(bytes(bad))
    try:
        open_recording(damaged)
        raise AssertionError("a damaged record was read without an error")
    except RecordingError as e:
        assert "damaged.vrgrec: byte %d: checksum mismatch" % rec.frames.offsets[5] in str(e), e
    skipped = open_recording(damaged, skip_damaged=True)
    check = json.loads(subprocess.run([a.vrgarment, "recording", "check", damaged, "--json"],
                                      capture_output=True, text=True).stdout)
    assert len(skipped.frames) == len(rec.frames) - 1 == check["frames"], \
        (len(skipped.frames), check["frames"])
    assert skipped.damaged[0]["offset"] == rec.frames.offsets[5]
    print("python reader: %d frames, %d inputs, %d events equal to recording dump"
          % (len(rec.frames), len(rec.inputs.substep), len(rec.events)))


if __name__ == "__main__":
    sys.exit(main())
