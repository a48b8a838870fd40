#!/usr/bin/python3
"""glTF outputs in Blender (background mode) and assimp:
- `export gltf` of a recording: Blender imports one shape key per exported frame whose positions
  are the recording's (via python/vrgarment), keyframed once per frame, and 52 animated hand
  joints; assimp reads the same mesh, morph targets and animation;
- a garment .glb stands up: Blender's world coordinates (z-up) are the canonical frame.
Blender 3.4's glTF importer needs numpy.bool, which numpy >= 1.24 removed; the script sets it.
Exits non-zero on a mismatch."""
import argparse
import json
import os
import re
import shutil
import struct
import subprocess
import sys

import numpy as np

BLENDER_SCRIPT = r"""
import sys, json
import numpy
numpy.bool = bool  # Blender 3.4's glTF importer uses the alias numpy 1.24 removed
import bpy
path, out = sys.argv[-2], sys.argv[-1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
result = {"objects": {}}
for ob in bpy.data.objects:
    if ob.type != "MESH":
        continue
    me = ob.data
    entry = {"vertices": len(me.vertices),
             "world": [list(ob.matrix_world @ v.co) for v in me.vertices]}
    if me.shape_keys:
        blocks = me.shape_keys.key_blocks
        entry["shape_keys"] = [[list(d.co) for d in kb.data] for kb in blocks[1:]]
        action = me.shape_keys.animation_data.action if me.shape_keys.animation_data else None
        entry["fcurves"] = len(action.fcurves) if action else 0
        entry["keyframes"] = [len(fc.keyframe_points) for fc in action.fcurves] if action else []
    ad = ob.animation_data
    entry["animated"] = bool(ad and ad.action and len(ad.action.fcurves) > 0)
    result["objects"][ob.name] = entry
json.dump(result, open(out, "w"))
"""


def blender(path, work):
    script = os.path.join(work, "read_gltf.py")
    open(script, "w").write(BLENDER_SCRIPT)
    out = os.path.join(work, os.path.basename(path) + ".json")
    r = subprocess.run(["blender", "--background", "--factory-startup", "--python-exit-code", "1",
                        "--python", script, "--", path, out], capture_output=True, text=True)
    assert r.returncode == 0 and os.path.exists(out), r.stdout[-2000:] + r.stderr[-2000:]
    return json.load(open(out))


def glb_json(path):
    data = open(path, "rb").read()
    length, kind = struct.unpack_from("<II", data, 12)
    assert kind == 0x4E4F534A, "the first GLB chunk is JSON"
    return json.loads(data[20:20 + length])


def to_blender(p):  # glTF (y-up) -> Blender (z-up)
    return np.stack([p[..., 0], -p[..., 2], p[..., 1]], axis=-1)


def check_episode(a, work):
    sys.path.insert(0, a.python)
    from vrgarment import open_recording
    subprocess.run([a.vrgarment, "record", "--task", "folding", "--category", "Top", "--seed", "2",
                    "--vertices", "400", "--out", work], check=True, capture_output=True)
    rec_path = os.path.join(work, "folding_Top_000002.vrgrec")
    glb = os.path.join(work, "episode.glb")
    report = json.loads(subprocess.run([a.vrgarment, "export", "gltf", rec_path, "--out", glb,
                                        "--fps", "4", "--json"], check=True, capture_output=True,
                                       text=True).stdout)
    rec = open_recording(rec_path)
    extras = glb_json(glb)["meshes"][0]["extras"]["vrgarment"]
    src = extras["source_frame_indices"]
    F = report["frames"]
    assert len(src) == F > 5 and extras["episode_id"] == "folding_Top_000002", extras
    got = blender(glb, work)["objects"]
    garment = [o for o in got.values() if "shape_keys" in o]
    assert len(garment) == 1, list(got)
    g = garment[0]
    assert g["vertices"] == report["vertices"] == rec.frames.positions.shape[1]
    assert len(g["shape_keys"]) == F and g["fcurves"] == F, (len(g["shape_keys"]), g["fcurves"])
    assert all(k == F for k in g["keyframes"]), g["keyframes"][:5]
    for k in [0, F // 2, F - 1]:
        want = to_blender(rec.frames.positions[src[k]].astype(np.float64))
        err = np.abs(np.asarray(g["shape_keys"][k]) - want).max()
        assert err < 1e-5, (k, err)
    joints = [n for n in got if re.match(r"(left|right)_\d+", n)]
    assert len(joints) == 52 and all(got[n]["animated"] for n in joints), len(joints)
    info = subprocess.run(["assimp", "info", glb], check=True, capture_output=True,
                          text=True).stdout
    assert re.search(r"Animations:\s+1\b", info), info
    assert re.search(r"Meshes:\s+2\b", info), info
    return F


def check_garment(a, work):
    glb = os.path.join(work, "garment.glb")
    subprocess.run([a.vrgarment, "garment", "make", "-c", "Trousers", "-s", "1", "-n", "600",
                    "-o", glb], check=True, capture_output=True)
    j = glb_json(glb)
    canonical = None
    # The canonical vertices, from the file's POSITION accessor (no node transform applied).
    data = open(glb, "rb").read()
    jlen = struct.unpack_from("<I", data, 12)[0]
    bin_start = 20 + jlen + 8
    acc = j["accessors"][j["meshes"][0]["primitives"][0]["attributes"]["POSITION"]]
    view = j["bufferViews"][acc["bufferView"]]
    canonical = np.frombuffer(data, "<f4", 3 * acc["count"],
                              bin_start + view.get("byteOffset", 0)).reshape(-1, 3)
    got = blender(glb, work)["objects"]
    assert len(got) == 1, list(got)
    world = np.asarray(next(iter(got.values()))["world"])
    assert world.shape == canonical.shape
    err = np.abs(world - canonical).max()
    assert err < 1e-6, err  # Blender's z-up world is the canonical frame: the garment stands
    extent = world.max(0) - world.min(0)
    assert extent[2] > 3 * extent[1], extent  # taller (z) than deep (y)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vrgarment", required=True)
    ap.add_argument("--python", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    frames = check_episode(a, a.work)
    check_garment(a, a.work)
    print("glTF: an episode of %d frames plays in Blender and assimp; a garment stands up" % frames)


if __name__ == "__main__":
    sys.exit(main())
