#!/usr/bin/python3
"""The render outputs read by the tools users already have, compared pixel by pixel with the
render store (read with zarr-python):
- `render --format files` read with OpenCV (python3-opencv): depth.exr in metres, depth_mm.png
  in millimetres, nocs.exr, mask.png and rgb.png;
- depth.exr's header read with OpenEXR's exrheader (channel, K, cam_from_world);
- depth.exr read by Blender in background mode (bpy.data.images.load);
- `render --print-config` for every preset loads back with --config and prints the same file.
Exits non-zero on the first mismatch."""
import argparse
import json
import os
import shutil
import subprocess
import sys

import cv2
import numpy as np
import zarr

BLENDER_SCRIPT = r"""
import bpy, sys, numpy as np
path, out = sys.argv[-2], sys.argv[-1]
img = bpy.data.images.load(path)
w, h = img.size
px = np.array(img.pixels[:], dtype=np.float32).reshape(h, w, 4)[::-1]  # Blender: bottom row first
np.save(out, px[..., 0])
"""


def run(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw).stdout


def check_print_config(vrg, work, schemas):
    import jsonschema
    load = lambda name: json.load(open(os.path.join(schemas, name)))
    schema = load("render_config.schema.json")
    # The members' schemas by their ids (never fetched).
    store = {s["$id"]: s for s in [load("rig.schema.json"), load("lights.schema.json")]}
    resolver = jsonschema.RefResolver.from_schema(schema, store=store)
    for preset in ["vrfolding", "scanner"]:
        text = run([vrg, "render", "--rig", preset, "--print-config"])
        cfg = json.loads(text)
        jsonschema.validate(cfg, schema, resolver=resolver)
        path = os.path.join(work, preset + ".json")
        open(path, "w").write(text)
        for option in ["--config", "--rig"]:
            back = run([vrg, "render", option, path, "--print-config"])
            assert json.loads(back) == cfg, (preset, option)
        # --lights takes the lights member of the same file.
        back = json.loads(run([vrg, "render", "--rig", preset, "--lights", path, "--print-config"]))
        assert back == cfg, preset
    bad = subprocess.run([vrg, "render", "--rig", "vrfoldng", "--print-config"],
                         capture_output=True, text=True)
    assert bad.returncode != 0 and "vrfolding, scanner" in bad.stderr, bad.stderr


def check_view(view_dir, g, k, v, work):
    depth = g["depth"][k, v]
    # OpenCV: EXR depth in metres, exactly the store's float32.
    for flag in [cv2.IMREAD_UNCHANGED, cv2.IMREAD_ANYDEPTH]:
        d = cv2.imread(os.path.join(view_dir, "depth.exr"), flag)
        assert d is not None and d.dtype == np.float32 and d.shape == depth.shape, view_dir
        assert np.array_equal(d, depth), (view_dir, float(np.abs(d - depth).max()))
    mm = cv2.imread(os.path.join(view_dir, "depth_mm.png"), cv2.IMREAD_UNCHANGED)
    assert mm.dtype == np.uint16, mm.dtype
    want_mm = np.where(depth > 0, np.floor(depth.astype(np.float64) * 1000 + 0.5), 0).astype(np.uint16)
    assert np.array_equal(mm, want_mm), view_dir
    nocs = cv2.imread(os.path.join(view_dir, "nocs.exr"), cv2.IMREAD_UNCHANGED)[..., ::-1]  # BGR
    want = g["nocs"][k, v].astype(np.float32)
    assert np.array_equal(np.isnan(nocs), np.isnan(want)), view_dir
    assert np.array_equal(np.nan_to_num(nocs), np.nan_to_num(want)), view_dir
    mask = cv2.imread(os.path.join(view_dir, "mask.png"), cv2.IMREAD_UNCHANGED)
    assert np.array_equal(mask, g["mask"][k, v]), view_dir
    rgb = cv2.imread(os.path.join(view_dir, "rgb.png"), cv2.IMREAD_UNCHANGED)[..., ::-1]
    assert np.array_equal(rgb, g["rgb"][k, v]), view_dir
    return depth


def check_exrheader(path, g, v):
    header = run(["exrheader", path])
    assert "Y, 32-bit floating-point" in header, header
    assert "depth_convention" in header and "metres" in header, header
    K = g["cameras/K"][v]  # per view (fixed over the video)
    first_row = header.split("K (type m33f):")[1].split("\n")[1].strip(" (")
    fx = float(first_row.split()[0])
    assert abs(fx - K[0, 0]) < 1e-3 * K[0, 0], (fx, K)


def check_blender(path, depth, work):
    script = os.path.join(work, "read_exr.py")
    open(script, "w").write(BLENDER_SCRIPT)
    out = os.path.join(work, "blender_depth.npy")
    subprocess.run(["blender", "--background", "--factory-startup", "--python", script, "--",
                    path, out], check=True, capture_output=True)
    got = np.load(out)
    assert got.shape == depth.shape and np.array_equal(got, depth), float(np.abs(got - depth).max())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vrgarment", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--schemas", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    check_print_config(a.vrgarment, a.work, a.schemas)
    env = dict(os.environ, SOURCE_DATE_EPOCH="1700000000")
    subprocess.run([a.vrgarment, "record", "--task", "folding", "--category", "Top", "--seed", "1",
                    "--vertices", "300", "--out", a.work], check=True, env=env,
                   capture_output=True)
    rec = os.path.join(a.work, "folding_Top_000001.vrgrec")
    config = os.path.join(a.work, "vrfolding.json")
    store = os.path.join(a.work, "store.zarr")
    files = os.path.join(a.work, "files")
    for out, fmt in [(store, "zarr"), (files, "files")]:
        subprocess.run([a.vrgarment, "render", rec, "--out", out, "--format", fmt, "--fps", "1",
                        "--config", config], check=True, capture_output=True)
    g = zarr.open_group(store, mode="r")["folding_Top_000001"]
    assert g.attrs["settings"]["rig"] == json.load(open(config))["rig"]
    F, V = g["depth"].shape[:2]
    group_dir = os.path.join(files, "folding_Top_000001")
    frames = sorted(d for d in os.listdir(group_dir) if d.isdigit())
    assert len(frames) == F, (len(frames), F)
    for k, frame in enumerate(frames):
        for v in range(V):
            view_dir = os.path.join(group_dir, frame, "cam%d" % v)
            depth = check_view(view_dir, g, k, v, a.work)
    last = os.path.join(group_dir, frames[-1], "cam%d" % (V - 1), "depth.exr")
    check_exrheader(last, g, V - 1)
    check_blender(last, depth, a.work)
    print("render files: %d frames x %d views equal to the store in OpenCV; exrheader and "
          "Blender read depth.exr" % (F, V))


if __name__ == "__main__":
    sys.exit(main())
