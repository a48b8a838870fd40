#!/usr/bin/python3
"""Reads a .vrgrec written by `vrgarment record` with a reader that shares no code with ours: plain
Python (struct, zlib, numpy) following schemas/RECORDING.md, and jsonschema against
schemas/recording.schema.json. Exits non-zero on the first mismatch."""
import argparse
import json
import os
import shutil
import struct
import subprocess
import sys
import zlib

import jsonschema
import numpy as np

HAND = 1 + 8 + 28 + 26 * 33


def fnv1a64(chunks):
    h = 0xCBF29CE484222325
    for data in chunks:
        for b in data:
            h ^= b
            h = (h * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return "fnv1a64:%016x" % h


def parse_hand(p, o):
    active = p[o]
    assert active in (0, 1), f"hand flags {active}"
    wrist = np.frombuffer(p, "<f4", 7, o + 9)
    joints = []
    q = o + 37
    for _ in range(26):
        pose = np.frombuffer(p, "<f4", 8, q)
        joints.append((pose, p[q + 32]))
        q += 33
    return {"active": bool(active), "wrist": wrist, "joints": joints}, o + HAND


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vrgarment", required=True)
    ap.add_argument("--schema", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    env = dict(os.environ, SOURCE_DATE_EPOCH="1700000000")
    # 600 vertices: at 300 (3.5 cm edges) a second fold drags the whole garment 40-80 cm, with a
    # hinged pinch or a rigid one, and this one over the table's edge (docs/EPISODES.md).
    subprocess.run([a.vrgarment, "record", "--task", "folding", "--category", "Top", "--seed", "3",
                    "--vertices", "600", "--out", a.work], check=True, env=env,
                   stdout=subprocess.DEVNULL)
    path = os.path.join(a.work, "folding_Top_000003.vrgrec")
    data = open(path, "rb").read()
    assert data[:8] == b"VRGREC\r\n", "magic"
    version, flags = struct.unpack_from("<II", data, 8)
    assert version == 1 and flags == 0, (version, flags)
    footer_offset, end_magic = struct.unpack_from("<Q8s", data, len(data) - 16)
    assert end_magic == b"VRGEND\0\0", "trailer"

    records = []
    off = 16
    while off < len(data) - 16:
        sync, rtype, length, crc = struct.unpack_from("<IIII", data, off)
        assert sync == 0x52475256, f"sync at {off}"
        payload = data[off + 16:off + 16 + length]
        assert len(payload) == length
        assert zlib.crc32(data[off + 4:off + 12] + payload) == crc, f"crc at {off}"
        records.append((off, rtype, payload))
        off += 16 + length
    assert off == len(data) - 16, "records end at the trailer"
    assert records[0][1] == 1 and records[-1][1] == 4 and records[-1][0] == footer_offset

    header = json.loads(records[0][2])
    jsonschema.validate(header, json.load(open(a.schema)))
    g = header["garment"]
    n = len(g["rest_positions"]) // 3
    assert header["wall_clock_start"] == "2023-11-14T22:13:20Z", header["wall_clock_start"]
    content = fnv1a64([np.asarray(g["rest_positions"], "<f4").tobytes(),
                       np.asarray(g["faces"], "<i4").tobytes(),
                       np.asarray(g["nocs"], "<f4").tobytes(),
                       np.asarray(g["vertex_panel"], "u1").tobytes(),
                       np.asarray(g["vertex_region"], "u1").tobytes(),
                       np.asarray(g["twin"], "<i4").tobytes(),
                       np.asarray(g.get("worn_positions", []), "<f4").tobytes()])
    assert ("worn_positions" in g) == (g.get("nocs_shape", "flat") == "worn")
    assert content == g["content_hash"], (content, g["content_hash"])
    nocs = np.asarray(g["nocs"]).reshape(-1, 3)
    assert nocs.min() >= 0 and nocs.max() <= 1

    frames, inputs, last_t, last_substep = [], 0, -1, -1
    table = header["table"]["top_m"]
    for off, rtype, p in records[1:-1]:
        if rtype == 2:
            substep, t = struct.unpack_from("<qq", p, 0)
            assert substep >= last_substep
            last_substep = substep
            o = 16
            for _ in range(2):
                _, o = parse_hand(p, o)
            assert o == len(p)
            inputs += 1
            continue
        assert rtype == 3, rtype
        t, index, substep, count = struct.unpack_from("<qIqI", p, 0)
        assert count == n and index == len(frames) and t >= last_t
        last_t = t
        pos = np.frombuffer(p, "<f4", 3 * n, 24).reshape(n, 3)
        assert np.isfinite(pos).all()
        over = (np.abs(pos[:, 0]) < header["table"]["size_x_m"] / 2) & \
            (np.abs(pos[:, 2]) < header["table"]["size_z_m"] / 2)
        assert pos[over, 1].min() > table - 0.005, f"frame {index}: garment inside the table"
        o = 24 + 12 * n
        hands = []
        for _ in range(2):
            h, o = parse_hand(p, o)
            hands.append(h)
        headset_valid = p[o]
        o += 29
        grips = []
        for _ in range(2):
            k = p[o]
            ids = list(struct.unpack_from(f"<{k}i", p, o + 1)) if k else [-1]
            assert k <= 8 and all(-1 <= i < n for i in ids)
            grips.append(ids)
            o += 1 + 4 * k
        (elen,) = struct.unpack_from("<I", p, o)
        events = json.loads(p[o + 4:o + 4 + elen])
        assert o + 4 + elen == len(p)
        frames.append((off, t, pos, grips, events, headset_valid))
    footer = json.loads(records[-1][2])
    assert footer["frames"] == len(frames) and footer["inputs"] == inputs
    assert footer["frame_offsets"] == [f[0] for f in frames]
    grasps = sum(e["type"] == "grasp" for f in frames for e in f[4])
    assert grasps == footer["episode_metrics"]["grasp_events"] and grasps >= 2
    assert any(f[3][0] != [-1] for f in frames), "some frame has the left hand grasping"
    # 25 Hz over the episode.
    dt = np.diff([f[1] for f in frames[:-1]]) / 1e6
    assert abs(np.median(dt) - 40) < 4.2, np.median(dt)

    info = json.loads(subprocess.run([a.vrgarment, "recording", "info", path, "--json"],
                                     check=True, capture_output=True).stdout)
    for key in ["format_version", "task", "category", "frames", "duration_s", "vertices",
                "complete", "episode_metrics"]:
        assert key in info, key
    assert info["frames"] == len(frames) and info["vertices"] == n and info["complete"]
    dump = subprocess.run([a.vrgarment, "recording", "dump", path], check=True,
                          capture_output=True, text=True).stdout.splitlines()
    k = len(frames) // 2
    mid = json.loads(dump[k])
    assert np.array_equal(np.asarray(mid["vertices"], "<f4").reshape(-1, 3), frames[k][2])
    assert mid["left_grip_vertex_id"] == frames[k][3][0]
    print(f"ok: {path}: {len(frames)} frames, {inputs} inputs, {n} vertices, {grasps} grasps")


if __name__ == "__main__":
    try:
        main()
    except AssertionError as e:
        print(f"check_recording: FAILED: {e}", file=sys.stderr)
        raise
