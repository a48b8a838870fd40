#!/usr/bin/python3
"""Reads a render store written by `vrgarment render` with Debian's zarr-python (the reference
reader) and checks its contents with numpy alone: shapes and dtypes, the OpenCV pixel convention
(every fused point re-projects with K and cam_from_world onto a pixel whose depth is its z), masks
partition the pixels, depth > 0 exactly where something was hit, NOCS in [0, 1] exactly on
garment pixels, float16 NOCS equal numpy's rounding of the point cloud's, GT copied from the
recording. Exits non-zero on the first mismatch."""
import argparse
import json
import os
import shutil
import subprocess
import sys

import numpy as np
import zarr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vrgarment", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--schemas", required=True)
    a = ap.parse_args()
    # The presets validate against the published schemas.
    import jsonschema
    rig_schema = json.load(open(os.path.join(a.schemas, "rig.schema.json")))
    lights_schema = json.load(open(os.path.join(a.schemas, "lights.schema.json")))
    for preset in ["vrfolding", "scanner"]:
        cfg = json.loads(subprocess.run([a.vrgarment, "render", "--rig", preset, "--print-config"],
                                        check=True, capture_output=True).stdout)
        jsonschema.validate(cfg["rig"], rig_schema)
        jsonschema.validate(cfg["lights"], lights_schema)
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    env = dict(os.environ, SOURCE_DATE_EPOCH="1700000000")
    subprocess.run([a.vrgarment, "record", "--task", "folding", "--category", "Skirt", "--seed", "2",
                    "--vertices", "300", "--out", a.work], check=True, env=env,
                   stdout=subprocess.DEVNULL)
    rec = os.path.join(a.work, "folding_Skirt_000002.vrgrec")
    store_path = os.path.join(a.work, "store.zarr")
    out = subprocess.run([a.vrgarment, "render", rec, "--out", store_path, "--fps", "2",
                          "--points", "20000", "--json"], check=True, capture_output=True,
                         text=True).stdout
    report = json.loads(out.splitlines()[0])
    root = zarr.open_group(store_path, mode="r")
    g = root["folding_Skirt_000002"]
    attrs = dict(g.attrs)
    assert attrs["schema"] == "vrg.render/1" and attrs["complete"], attrs.get("schema")
    F, V, H, W = g["depth"].shape
    assert F == report["frames"] and V == 4 and (H, W) == (480, 640), g["depth"].shape
    assert g["rgb"].dtype == np.uint8 and g["rgb"].shape == (F, V, H, W, 3)
    assert g["nocs"].dtype == np.float16 and g["mask"].dtype == np.uint8
    assert g["depth"].chunks == (1, 1, H, W) and g["rgb"].chunks == (1, 1, H, W, 3)
    K = g["cameras/K"][:]
    T = g["cameras/cam_from_world"][:]
    info = json.loads(subprocess.run([a.vrgarment, "recording", "info", rec, "--json"], check=True,
                                     capture_output=True).stdout)
    dump = [json.loads(l) for l in subprocess.run(
        [a.vrgarment, "recording", "dump", rec], check=True, capture_output=True,
        text=True).stdout.splitlines()]
    src = attrs["source_frame_indices"]
    assert list(g["frame_index"][:]) == src
    for k in range(F):
        depth, mask, nocs = g["depth"][k], g["mask"][k], g["nocs"][k].astype(np.float32)
        assert mask.max() <= 4
        assert np.array_equal(depth > 0, mask > 0), "depth > 0 exactly where something was hit"
        garment = mask == 1
        assert garment.sum() > 1000, garment.sum()
        assert np.isfinite(nocs[garment]).all() and np.isnan(nocs[~garment]).all()
        assert nocs[garment].min() >= 0 and nocs[garment].max() <= 1
        n = int(g["point_cloud/count"][k])
        counts = g["point_cloud/view_counts"][k]
        assert n == counts.sum() and n <= 20000
        pts = g["point_cloud/points"][k][:n].astype(np.float64)
        cls = g["point_cloud/cls"][k][:n]
        view = g["point_cloud/view"][k][:n]
        pc_nocs = g["point_cloud/nocs"][k][:n]
        assert set(np.unique(cls)) <= {0, 3, 4}, np.unique(cls)
        # Re-project every point into its view: lands on a pixel centre with that depth.
        for v in range(V):
            sel = view == v
            assert sel.sum() == counts[v]
            if not sel.any():
                continue  # this view saw no garment point that the subsample kept
            p = pts[sel]
            cam = (T[v, :3, :3] @ p.T).T + T[v, :3, 3]
            uv = (K[v] @ cam.T).T
            u, vv = uv[:, 0] / uv[:, 2], uv[:, 1] / uv[:, 2]
            assert np.abs(u - np.round(u)).max() < 2e-3 and np.abs(vv - np.round(vv)).max() < 2e-3
            ui, vi = np.round(u).astype(int), np.round(vv).astype(int)
            assert np.abs(depth[v][vi, ui] - cam[:, 2]).max() < 1e-4
            assert np.array_equal(mask[v][vi, ui][cls[sel] == 0], np.ones((cls[sel] == 0).sum()))
            # The cloud's float16 NOCS are numpy's rounding of the pixels' NOCS.
            g0 = cls[sel] == 0
            assert np.array_equal(pc_nocs[sel][g0], g["nocs"][k][v][vi[g0], ui[g0]])
        # GT copied from the recording.
        frame = dump[src[k]]
        verts = np.asarray(frame["vertices"], np.float32).reshape(-1, 3)
        assert np.array_equal(g["mesh/verts"][k], verts)
        right = g["grip_vertex_id"][k][1]
        ids = list(right[right >= 0]) or [-1]
        assert ids == frame["right_grip_vertex_id"], (ids, frame["right_grip_vertex_id"])
    assert g["mesh/faces"].shape[0] > 0 and g["mesh/nocs"].shape == (info["vertices"], 3)
    zarr.consolidate_metadata(zarr.DirectoryStore(store_path))  # zarr-python accepts the layout
    # Another codec: zarr-python reads the same arrays back, bit for bit.
    zstd_path = os.path.join(a.work, "store_zstd.zarr")
    subprocess.run([a.vrgarment, "render", rec, "--out", zstd_path, "--fps", "2", "--points",
                    "20000", "--compression", "zstd:3"], check=True, capture_output=True)
    z = zarr.open_group(zstd_path, mode="r")["folding_Skirt_000002"]
    assert z["depth"].compressor.cname == "zstd" and z["depth"].compressor.clevel == 3
    for name in ["rgb", "depth", "mask", "nocs", "point_cloud/points", "point_cloud/nocs"]:
        assert np.array_equal(z[name][:], g[name][:], equal_nan=name.endswith("nocs")), name
    # A depth sensor and per-video materials: `depth` stays exact, `depth_noisy` is the sensor's,
    # the cloud comes from it, and the drawn values are in the attributes.
    lights = json.loads(subprocess.run([a.vrgarment, "render", "--print-config"], check=True,
                                       capture_output=True).stdout)["lights"]
    lights["randomization"].update({"seed": 5, "garment_color_jitter": 0.2})
    lights_path = os.path.join(a.work, "lights.json")
    json.dump(lights, open(lights_path, "w"))
    noisy_path = os.path.join(a.work, "store_noisy.zarr")
    subprocess.run([a.vrgarment, "render", rec, "--out", noisy_path, "--fps", "2", "--points",
                    "20000", "--depth-noise", "kinect", "--lights", lights_path], check=True,
                   capture_output=True)
    q = zarr.open_group(noisy_path, mode="r")["folding_Skirt_000002"]
    assert q.attrs["settings"]["depth_noise"] == {"model": "kinect", "seed": 0}
    drawn = q.attrs["drawn"]["materials"]["garment_front"]
    assert max(abs(d - b) for d, b in zip(drawn, lights["materials"]["garment_front"])) <= 0.2
    assert drawn != lights["materials"]["garment_front"], drawn
    assert np.array_equal(q["depth"][:], g["depth"][:])
    clean, sensor = q["depth"][:], q["depth_noisy"][:]
    hit = clean > 0
    assert not (sensor[~hit] > 0).any(), "no return where nothing was hit"
    both = hit & (sensor > 0)
    diff = np.abs(sensor[both] - clean[both])
    assert 0.9 < both.sum() / hit.sum() < 1.0, both.sum() / hit.sum()  # edges drop
    assert 0.002 < np.median(diff) < 0.02, np.median(diff)
    Kq, Tq = q["cameras/K"][:], q["cameras/cam_from_world"][:]
    for k in [0, q["depth"].shape[0] - 1]:
        n = int(q["point_cloud/count"][k])
        pts = q["point_cloud/points"][k][:n].astype(np.float64)
        view = q["point_cloud/view"][k][:n]
        for v in range(V):
            p = pts[view == v]
            cam = (Tq[v, :3, :3] @ p.T).T + Tq[v, :3, 3]
            uv = (Kq[v] @ cam.T).T
            ui = np.round(uv[:, 0] / uv[:, 2]).astype(int)
            vi = np.round(uv[:, 1] / uv[:, 2]).astype(int)
            assert np.abs(sensor[k, v][vi, ui] - cam[:, 2]).max() < 1e-4, "cloud from depth_noisy"
    bad = subprocess.run([a.vrgarment, "render", rec, "--out", zstd_path, "--compression",
                          "brotli"], capture_output=True, text=True)
    assert bad.returncode != 0 and "lz4, lz4hc, zlib, zstd" in bad.stderr, bad.stderr
    print(f"ok: {store_path}: {F} frames x {V} views, {n} points in the last frame")


if __name__ == "__main__":
    try:
        main()
    except AssertionError as e:
        print(f"check_render_store: FAILED: {e}", file=sys.stderr)
        raise
