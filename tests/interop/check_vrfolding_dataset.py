#!/usr/bin/python3
"""The VR-Folding export as GarmentTracking's loader sees it: records and renders small episodes of
two categories, exports them, then opens the dataset with Debian's zarr-python and checks every
array's presence, dtype and shape rule, the attribute rules, key order and video contiguity, the
loader's constraints (>= 8000 garment points, >= 4000 distinct 2.5 mm voxels), the instance volumes
and summaries, and that `vrgarment split` equals GarmentTracking's split computed with numpy.
Exits non-zero on the first mismatch."""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import zarr


def run(*args, **kw):
    return subprocess.run(list(args), check=True, capture_output=True, text=True, **kw).stdout


def piercing_edges(verts, faces):
    """Edges that cross a triangle they share no vertex with: Moller-Trumbore in float64 over every
    edge-triangle pair (an independent check of the exact count; generic positions only)."""
    e = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    e = np.unique(np.sort(e, axis=1), axis=0)
    x = verts.astype(np.float64)
    a, b, c = x[faces[:, 0]], x[faces[:, 1]], x[faces[:, 2]]
    e1, e2 = b - a, c - a
    count = 0
    for lo, hi in e:
        p, d = x[lo], x[hi] - x[lo]
        h = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, h)
        with np.errstate(divide="ignore", invalid="ignore"):
            sv = p - a
            u = np.einsum("ij,ij->i", sv, h) / det
            q = np.cross(sv, e1)
            v = (q @ d) / det
            t = np.einsum("ij,ij->i", e2, q) / det
        hit = (np.abs(det) > 1e-15) & (u > 0) & (v > 0) & (u + v < 1) & (t > 0) & (t < 1)
        hit &= ~np.any(faces == lo, axis=1) & ~np.any(faces == hi, axis=1)
        count += bool(hit.any())
    return count


def check_self_intersection(vrg, ds_path, root):
    """`dataset check --json` counts each video's frames and the last frame's piercing edges as
    an independent float64 test of the same zarr arrays does."""
    report = json.loads(subprocess.run([vrg, "dataset", "check", ds_path, "--json"],
                                       capture_output=True, text=True).stdout)
    for cat in ["Skirt", "Top"]:
        per_video = report["categories"][cat]["self_intersection"]
        keys = list(root[cat]["samples"].group_keys())
        for video, track in per_video.items():
            vkeys = [k for k in keys if k.split("_")[2] == video]
            assert track["frames"] == len(vkeys), (cat, video, track, len(vkeys))
            last = root[cat]["samples"][vkeys[-1]]["mesh"]
            n = piercing_edges(np.asarray(last["cloth_verts"]), np.asarray(last["cloth_faces_tri"]))
            assert track["final_intersecting_edges"] == n, (cat, video, track, n)
            assert track["max_intersecting_edges"] >= n


def check_worn_nocs(vrg, ds_path, root):
    """The NOCS is of the worn shapes, and says so: every category's NOCS spans >= 10 cm in y
    (front to back) and every instance's winding-number volume has voxels inside, as numpy counts
    them and as `dataset check --json` reports them."""
    report = json.loads(run(vrg, "dataset", "check", ds_path, "--json"))
    assert report["warnings"] == [], report["warnings"]
    for cat in ["Skirt", "Top"]:
        g = root[cat]
        assert dict(root.attrs)["nocs_shape"][cat] == "worn" and dict(g.attrs)["nocs_shape"] == "worn"
        lo, hi = g["summary"]["cloth_canonical_aabb_union"][:]
        edge = float((hi - lo).max())
        nocs = np.concatenate([np.asarray(g["samples"][k]["mesh"]["cloth_nocs_verts"])
                               for k in list(g["samples"].group_keys())[::10]])
        depth_m = float(nocs[:, 1].max() - nocs[:, 1].min()) * edge
        assert depth_m >= 0.10, (cat, depth_m)
        rep = report["categories"][cat]
        assert rep["nocs_shape"] == "worn" and abs(rep["nocs_extent"][1] * edge - depth_m) < 0.05, rep
        for inst, inside in rep["volume_inside"].items():
            vol = g["instances"][inst]["volume"]["nocs_winding_number_field"]["128"][:]
            frac = float((vol.astype(np.float32) > 0.5).mean())
            assert frac > 0.01 and abs(frac - inside) < 1e-9, (cat, inst, frac, inside)


def check_mixed_nocs_refused(vrg, store, work):
    """A render group of flat-NOCS (as stores made before worn shapes are) next to worn ones of the
    same category: the export refuses, naming both, and leaves no dataset behind."""
    mixed = os.path.join(work, "mixed.zarr")
    shutil.copytree(store, mixed)
    groups = sorted(g for g in os.listdir(mixed) if g.startswith("folding_Top"))
    attrs_path = os.path.join(mixed, groups[-1], ".zattrs")
    attrs = json.load(open(attrs_path))
    del attrs["nocs_shape"]
    json.dump(attrs, open(attrs_path, "w"))
    out = os.path.join(work, "mixed_dataset.zarr")
    r = subprocess.run([vrg, "export", "vrfolding", mixed, "--out", out], capture_output=True, text=True)
    assert r.returncode != 0 and "Top mixes NOCS definitions" in r.stderr, (r.returncode, r.stderr)
    assert groups[-1] in r.stderr and not os.path.exists(out), r.stderr


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vrgarment", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    vrg = a.vrgarment
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    rec = os.path.join(a.work, "rec")
    for cat, seeds in [("Top", "2"), ("Skirt", "1")]:
        run(vrg, "record", "--task", "folding", "--category", cat, "--seed", seeds, "--instances", "2",
            "--vertices", "300", "--out", rec)
    files = sorted(os.path.join(rec, f) for f in os.listdir(rec) if f.endswith(".vrgrec"))
    store = os.path.join(a.work, "renders.zarr")
    run(vrg, "render", *files, "--out", store, "--fps", "1")
    ds_path = os.path.join(a.work, "dataset.zarr")
    report = json.loads(run(vrg, "export", "vrfolding", store, "--out", ds_path, "--points", "20000", "--json"))
    assert report["frames"] > 20, report
    # Re-running replaces the dataset atomically and gives the same content.
    run(vrg, "export", "vrfolding", store, "--out", ds_path, "--points", "20000")
    assert not [d for d in os.listdir(a.work) if ".tmp-" in d or ".old-" in d], os.listdir(a.work)

    root = zarr.open_group(ds_path, mode="r")
    assert sorted(root.group_keys()) == ["Skirt", "Top"], list(root.group_keys())
    key_re = re.compile(r"^(\d{5})_([A-Za-z]+)_(\d{6})_(\d{6})$")
    for cat in ["Skirt", "Top"]:
        g = root[cat]
        samples = g["samples"]
        keys = list(samples.group_keys())
        assert keys == sorted(keys), "keys sort into the loader's order"
        seen_videos, last_video, last_frame = set(), None, -1
        instances = set()
        for key in keys:
            m = key_re.match(key)
            assert m and m.group(2) == cat, key
            inst, video, frame = m.group(1), m.group(3), int(m.group(4))
            if video != last_video:
                assert video not in seen_videos, f"{key}: video not contiguous"
                seen_videos.add(video)
                last_video, last_frame = video, -1
            assert frame > last_frame, f"{key}: frames out of order"
            last_frame = frame
            instances.add(inst)
            s = samples[key]
            at = dict(s.attrs)
            assert isinstance(at["video_id"], str) and at["video_id"] == video and len(video) == 6, at
            assert int(at["video_id"]) == int(video) and str(int(at["video_id"])).zfill(6) == video
            assert at["instance_id"] == inst and "sample_id" in at and "garment_name" in at and "scale" in at
            pc = s["point_cloud"]
            n = pc["point"].shape[0]
            for name, dt, shape in [("point", np.float16, (n, 3)), ("nocs", np.float16, (n, 3)),
                                    ("rgb", np.uint8, (n, 3)), ("cls", np.uint8, (n,))]:
                assert pc[name].dtype == dt and pc[name].shape == shape, (key, name, pc[name].dtype, pc[name].shape)
            sizes = pc["sizes"][:]
            assert sizes.dtype == np.int64 and sizes.sum() == n, (key, sizes)
            cls = pc["cls"][:]
            pts = pc["point"][:].astype(np.float32)
            garment = pts[cls == 0]
            assert garment.shape[0] >= 8000, (key, garment.shape)
            voxels = np.unique(np.floor(garment / 0.0025).astype(np.int64), axis=0)
            assert voxels.shape[0] >= 4000, (key, voxels.shape)
            nocs = pc["nocs"][:].astype(np.float32)[cls == 0]
            assert np.isfinite(nocs).all() and nocs.min() >= 0 and nocs.max() <= 1
            mesh = s["mesh"]
            nv = mesh["cloth_verts"].shape[0]
            assert mesh["cloth_verts"].dtype == np.float32 and mesh["cloth_verts"].shape == (nv, 3)
            assert mesh["cloth_nocs_verts"].dtype == np.float32 and mesh["cloth_nocs_verts"].shape == (nv, 3)
            faces = mesh["cloth_faces_tri"][:]
            assert faces.dtype == np.int32 and faces.shape[1] == 3 and faces.max() < nv and faces.min() >= 0
            for side in ["left", "right"]:
                ids = s["grip_vertex_id"][f"{side}_grip_vertex_id"][:]
                assert ids.dtype == np.int32 and 1 <= len(ids) <= 8
                assert (len(ids) == 1 and ids[0] == -1) or (ids >= 0).all(), ids
            assert s["hand_pose"]["left_hand_pos"].shape == (26, 3)
        for inst in instances:
            vol = g["instances"][inst]["volume"]["nocs_winding_number_field"]["128"]
            assert vol.shape == (128, 128, 128), vol.shape
            v = vol[::16, ::16, ::16].astype(np.float32)
            assert np.isfinite(v).all() and v.min() > -0.5 and v.max() < 1.5
        for name in ["cloth_canonical_aabb_union", "cloth_aabb_union"]:
            assert g["summary"][name].shape == (2, 3)
        # GarmentTracking's split, computed the way its data module does.
        inst = sorted(set(k.split("_")[0] for k in keys))
        ratios = np.array([8, 1, 1]) / np.sum([8, 1, 1])
        k = (ratios * len(inst)).astype(np.int64)
        k[0] += len(inst) - np.sum(k)
        perm = np.random.RandomState(seed=3).permutation(np.arange(len(inst)))
        want = [sorted(inst[i] for i in perm[:k[0]]), sorted(inst[i] for i in perm[k[0]:k[0] + k[1]]),
                sorted(inst[i] for i in perm[k[0] + k[1]:])]
        split = json.loads(run(vrg, "split", ds_path, "--seed", "3"))["categories"][cat]
        assert [split["train"], split["val"], split["test"]] == want, (split, want)
    # Predictions in GarmentTracking's layout (what their eval_tracking.py reads).
    pred_dir = os.path.join(a.work, "pred")
    run(vrg, "validate", ds_path, "--split", "all", "--predictions-out", pred_dir)
    for cat in ["Skirt", "Top"]:
        assert "zarr_path:" in open(os.path.join(pred_dir, cat, "config.yaml")).read()
        pz = zarr.open_group(os.path.join(pred_dir, cat, "prediction.zarr"), mode="r")
        assert "subset" in dict(pz.attrs)
        keys = list(pz["samples"].group_keys())
        assert keys, cat
        for key in keys[:5]:
            s = pz["samples"][key]
            at = dict(s.attrs)
            for k in ["scale", "sample_id", "garment_name", "batch_idx", "video_id", "video_frame_idx",
                      "interval_id", "interval_frame_idx"]:
                assert k in at, (key, k)
            for name in ["input_prev_nocs", "pred_nocs", "input_points", "gt_nocs"]:
                assert s["point_cloud"][name].shape == (4000, 3) and s["point_cloud"][name].dtype == np.float32
            assert s["point_cloud"]["input_rgb"].dtype == np.uint8
            for name in ["pred_nocs_points", "pred_sim_points", "gt_sim_points", "gt_nocs_points"]:
                assert s["mesh_points"][name].shape == (6000, 3) and s["mesh_points"][name].dtype == np.float32
            assert s["gt_mesh"]["cloth_faces_tri"].dtype == np.int32
    check = run(vrg, "dataset", "check", ds_path)
    assert check.strip().endswith(": ok"), check
    check_self_intersection(vrg, ds_path, root)
    check_worn_nocs(vrg, ds_path, root)
    check_mixed_nocs_refused(vrg, store, a.work)
    print(f"ok: {ds_path}: {report['frames']} frames")


if __name__ == "__main__":
    try:
        main()
    except (AssertionError, subprocess.CalledProcessError) as e:
        print(f"check_vrfolding_dataset: FAILED: {e} {getattr(e, 'stderr', '')}", file=sys.stderr)
        raise
