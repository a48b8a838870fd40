#!/usr/bin/python3
"""Reads garment .glb files written by `vrgarment garment make` with readers that share no code
with ours: a plain-Python GLB parser with numpy, jsonschema against schemas/garment.schema.json,
and (when installed) Assimp's importer. Exits non-zero on the first mismatch."""
import argparse
import json
import os
import re
import shutil
import struct
import subprocess
import sys

import jsonschema
import numpy as np

COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
DTYPES = {5121: "u1", 5123: "<u2", 5125: "<u4", 5126: "<f4"}


def parse_glb(path):
    data = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and version == 2, f"{path}: bad GLB header"
    assert length == len(data), f"{path}: header length {length} != file size {len(data)}"
    json_len, json_type = struct.unpack_from("<II", data, 12)
    assert json_type == 0x4E4F534A, "first chunk must be JSON"
    doc = json.loads(data[20:20 + json_len])
    bin_len, bin_type = struct.unpack_from("<II", data, 20 + json_len)
    assert bin_type == 0x004E4942, "second chunk must be BIN"
    binary = data[28 + json_len:28 + json_len + bin_len]

    def accessor(i):
        a = doc["accessors"][i]
        view = doc["bufferViews"][a["bufferView"]]
        n = COMPONENTS[a["type"]]
        offset = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        assert offset % 4 == 0, "accessor data must be 4-byte aligned"
        arr = np.frombuffer(binary, dtype=DTYPES[a["componentType"]], count=a["count"] * n,
                            offset=offset)
        return a, arr.reshape(a["count"], n) if n > 1 else arr

    return doc, accessor


def check(path, schema, vrgarment):
    doc, accessor = parse_glb(path)
    assert doc["asset"]["version"] == "2.0"
    mesh = doc["meshes"][0]
    extras = mesh["extras"]["vrgarment"]
    jsonschema.validate(extras, schema)
    prim = mesh["primitives"][0]
    assert prim.get("mode", 4) == 4
    pos_acc, pos = accessor(prim["attributes"]["POSITION"])
    np.testing.assert_array_equal(pos.min(axis=0), np.float32(pos_acc["min"]))
    np.testing.assert_array_equal(pos.max(axis=0), np.float32(pos_acc["max"]))
    _, nocs = accessor(prim["attributes"]["_NOCS"])
    _, labels = accessor(prim["attributes"]["_LABELS"])
    _, twin = accessor(prim["attributes"]["_TWIN"])
    _, idx = accessor(prim["indices"])
    faces = idx.reshape(-1, 3)
    n = len(pos)
    assert faces.max() < n and faces.min() >= 0

    box_min = np.array(extras["canonical_box"]["min"])
    box_max = np.array(extras["canonical_box"]["max"])
    center = (box_min + box_max) / 2
    scale = 1 / (box_max - box_min).max()
    np.testing.assert_allclose(extras["nocs"]["center"], center, rtol=0, atol=1e-12)
    np.testing.assert_allclose(extras["nocs"]["scale"], scale, rtol=1e-12)
    # NOCS is of the worn shape (_WORN) in format 2 "worn" files, of POSITION in flat ones.
    shape = extras.get("nocs_shape", "flat")
    assert ("_WORN" in prim["attributes"]) == (shape == "worn"), shape
    canon = accessor(prim["attributes"]["_WORN"])[1] if shape == "worn" else pos
    assert canon.shape == pos.shape
    if shape == "worn":
        extent = canon.max(axis=0) - canon.min(axis=0)
        assert extent[1] >= 0.10, "worn shape only %.3f m deep" % extent[1]
    expected = (canon.astype(np.float64) - center) * scale + 0.5
    np.testing.assert_allclose(nocs, expected, rtol=0, atol=1e-6)
    assert nocs.min() >= 0 and nocs.max() <= 1, "NOCS outside [0,1]^3"
    assert np.all((canon >= box_min - 1e-6) & (canon <= box_max + 1e-6)), "vertex outside the box"

    assert labels[:, 0].max() < len(extras["panel_names"])
    assert labels[:, 1].max() < len(extras["region_names"])
    t = twin.astype(np.int64)
    assert np.all(t[t] == np.arange(n)), "twins must pair up"
    np.testing.assert_array_equal(pos[t][:, [0, 2]], pos[:, [0, 2]])

    # Edge-manifold and oriented: every directed edge at most once, every undirected edge <= 2.
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    assert len(np.unique(directed, axis=0)) == len(directed), "a directed edge repeats"
    undirected = np.sort(directed, axis=1)
    _, counts = np.unique(undirected, axis=0, return_counts=True)
    assert counts.max() <= 2

    info = json.loads(subprocess.run([vrgarment, "garment", "info", path, "--json"],
                                     check=True, capture_output=True, text=True).stdout)
    assert info["vertex_count"] == n and info["triangle_count"] == len(faces)
    assert info["category"] == extras["category"]
    assert int(extras["seed"]) == info["seed"]

    assimp = shutil.which("assimp")
    if assimp:
        out = subprocess.run([assimp, "info", path], check=True, capture_output=True,
                             text=True).stdout
        verts = int(re.search(r"^Vertices:\s+(\d+)", out, re.M).group(1))
        tris = int(re.search(r"^Faces:\s+(\d+)", out, re.M).group(1))
        assert (verts, tris) == (n, len(faces)), f"assimp read {verts} vertices, {tris} faces"
    return assimp is not None


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--vrgarment", required=True)
    ap.add_argument("--schema", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    schema = json.load(open(args.schema))
    jsonschema.Draft7Validator.check_schema(schema)
    os.makedirs(args.work, exist_ok=True)
    passed = failed = 0
    for category in ["Tshirt", "Trousers", "Top", "Skirt"]:
        for seed in [0, 123456789012]:
            path = os.path.join(args.work, f"{category}_{seed}.glb")
            subprocess.run([args.vrgarment, "garment", "make", "--category", category, "--seed",
                            str(seed), "--out", path], check=True, capture_output=True)
            try:
                with_assimp = check(path, schema, args.vrgarment)
                passed += 1
                print(f"ok   {path}" + ("" if with_assimp else " (assimp not installed)"))
            except (AssertionError, jsonschema.ValidationError) as e:
                failed += 1
                print(f"FAIL {path}: {e}")
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
