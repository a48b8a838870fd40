#!/usr/bin/python3
"""The viewer (`vrgarment view`, GLFW) under Xvfb, Debian's virtual X server with Mesa's software
GL: a scripted screenshot through rig camera K equals the OSMesa render of the same frame
(`render --backend gl --format files`); the interactive loop runs and quits; without a display the
error names DISPLAY and points to the offscreen backend. Exits non-zero on a mismatch."""
import argparse
import json
import os
import shutil
import subprocess
import sys

import cv2
import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vrgarment", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    vrg = a.vrgarment
    subprocess.run([vrg, "record", "--task", "folding", "--category", "Skirt", "--seed", "1",
                    "--vertices", "400", "--out", a.work], check=True, capture_output=True)
    rec = os.path.join(a.work, "folding_Skirt_000001.vrgrec")
    files = os.path.join(a.work, "files")
    subprocess.run([vrg, "render", rec, "--backend", "gl", "--format", "files", "--fps", "2",
                    "--out", files], check=True, capture_output=True)
    frame_dir = os.path.join(files, "folding_Skirt_000001", "000003")
    source = json.load(open(os.path.join(frame_dir, "meta.json")))["source_frame_index"]
    shot = os.path.join(a.work, "shot.png")
    r = subprocess.run(["xvfb-run", "-a", vrg, "view", rec, "--screenshot-at", str(source),
                        "--camera", "1", "--out", shot], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    got = cv2.imread(shot, cv2.IMREAD_UNCHANGED)
    want = cv2.imread(os.path.join(frame_dir, "cam1", "rgb.png"), cv2.IMREAD_UNCHANGED)
    assert got is not None and got.shape == want.shape, (None if got is None else got.shape)
    mse = np.mean((got.astype(np.float64) - want) ** 2)
    psnr = 99 if mse == 0 else 10 * np.log10(255 ** 2 / mse)
    assert psnr >= 40, psnr
    assert (want != want[0, 0]).any(), "the render shows something"
    # What the window shows: the rig's frusta (yellow) and the heads-up text over the render.
    shown = os.path.join(a.work, "shown.png")
    r = subprocess.run(["xvfb-run", "-a", vrg, "view", rec, "--screenshot-at", str(source),
                        "--orbit", "30,60,4", "--with-overlays", "--out", shown],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    img = cv2.imread(shown, cv2.IMREAD_UNCHANGED)
    yellow = (img[..., 0] == 40) & (img[..., 1] == 210) & (img[..., 2] == 250)  # BGR
    white = (img[:30] == 255).all(axis=2)
    assert yellow.sum() > 200 and white.sum() > 100, (yellow.sum(), white.sum())
    r = subprocess.run(["xvfb-run", "-a", vrg, "view", rec, "--loop-frames", "30"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    r = subprocess.run([vrg, "view", rec], capture_output=True, text=True, env=env)
    assert r.returncode == 1 and "DISPLAY" in r.stderr and "render --backend gl" in r.stderr, \
        r.stderr
    print("viewer: frame %d through cam1 matches the OSMesa render (PSNR %.1f dB); the loop ran"
          % (source, psnr))


if __name__ == "__main__":
    sys.exit(main())
