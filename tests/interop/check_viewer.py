#!/usr/bin/python3
"""The viewer (`vrgarment view`, GLFW) under Xvfb, Debian's virtual X server with Mesa's software
GL: a scripted screenshot through rig camera K equals the OSMesa render of the same frame
(`render --backend gl --format files`); a render store plays, as stored and re-rendered (read back
with zarr-python); the scrub bar shows and seeks under xdotool's clicks; the interactive loop runs
and quits; without a display the error names DISPLAY and points to the offscreen backend. Exits
non-zero on a mismatch."""
import argparse
import glob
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
    check_render_store(vrg, rec, a.work)
    frames = check_scrub_bar(vrg, rec, a.work)
    print("viewer: frame %d through cam1 matches the OSMesa render (PSNR %.1f dB); the loop ran; "
          "the scrub bar shows and seeks (%d frames)" % (source, psnr, frames))


def psnr_db(got, want):
    mse = np.mean((got.astype(np.float64) - want) ** 2)
    return 99 if mse == 0 else 10 * np.log10(255 ** 2 / mse)


def check_render_store(vrg, rec, work):
    """A render store's group (rendered by the GL backend): through rig camera 1, --stored shows the
    stored RGB bit for bit and the re-render matches it, also without the recording (the store's
    mesh, panels inferred). A store of two groups asks for one by name."""
    import zarr
    store = os.path.join(work, "store.zarr")
    subprocess.run([vrg, "render", rec, "--backend", "gl", "--fps", "2", "--out", store],
                   check=True, capture_output=True)
    group = os.path.basename(rec)[:-len(".vrgrec")]
    want = np.asarray(zarr.open(store, "r")[group]["rgb"][4, 1])
    for target, extra, away, bound in [(store, ["--stored"], False, 99),
                                       (store + "/" + group, [], False, 40),
                                       (store, [], True, 40)]:
        shot = os.path.join(work, "store_shot.png")
        if away:
            os.rename(rec, rec + ".away")
        r = subprocess.run(["xvfb-run", "-a", vrg, "view", target, "--screenshot-at", "4",
                            "--camera", "1", "--out", shot] + extra, capture_output=True,
                           text=True)
        if away:
            os.rename(rec + ".away", rec)
        assert r.returncode == 0, r.stdout + r.stderr
        assert away == ("panels inferred" in r.stderr), r.stderr
        got = cv2.cvtColor(cv2.imread(shot, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
        assert got.shape == want.shape and psnr_db(got, want) >= bound, \
            (target, extra, got.shape, psnr_db(got, want))
    subprocess.run([vrg, "record", "--task", "folding", "--category", "Skirt", "--seed", "2",
                    "--vertices", "400", "--out", work], check=True, capture_output=True)
    subprocess.run([vrg, "render", os.path.join(work, "folding_Skirt_000002.vrgrec"), "--fps", "2",
                    "--out", store], check=True, capture_output=True)
    r = subprocess.run(["xvfb-run", "-a", vrg, "view", store, "--screenshot-at", "0", "--out",
                        os.path.join(work, "x.png")], capture_output=True, text=True)
    assert r.returncode == 1 and "2 render groups" in r.stderr and group in r.stderr and \
        "folding_Skirt_000002" in r.stderr, r.stderr


# Typed and clicked at by xdotool, through the X server as a person's input: pause, click 75 %
# along the bar, screenshot (P names the file by frame), drag from 10 % to 50 %, screenshot, quit.
DRIVE = r"""
set -e
"$1" view "$2" --loop-frames 1000000 > viewer.log 2>&1 &
pid=$!
w=$(xdotool search --sync --onlyvisible --name "$3" | head -1)
xdotool windowfocus --sync "$w"
xdotool key space
sleep 0.5
xdotool mousemove --window "$w" "$4" "$6" click 1
sleep 0.5
xdotool key p
sleep 1
xdotool mousemove --window "$w" "$5" "$6" mousedown 1
sleep 0.3
xdotool mousemove --window "$w" "$((($4 + $5) / 2))" "$6"
sleep 0.3
xdotool mousemove --window "$w" "$7" "$6"
sleep 0.3
xdotool mouseup 1
sleep 0.5
xdotool key p
sleep 1
xdotool key q
wait $pid
"""


def check_scrub_bar(vrg, rec, work):
    """The bar in a screenshot with overlays: played up to the frame's column. Then seeking by
    mouse. The viewer's window is 960 x 720 and its free camera renders at that size; the bar spans
    columns 8-951 of rows 702-711."""
    info = json.loads(subprocess.run([vrg, "recording", "info", rec, "--json"], check=True,
                                     capture_output=True, text=True).stdout)
    frames = info["frames"]
    column = lambda f: 8 + round(f / (frames - 1) * 943)
    shot = os.path.join(work, "bar.png")
    frame = frames // 3
    r = subprocess.run(["xvfb-run", "-a", vrg, "view", rec, "--screenshot-at", str(frame),
                        "--with-overlays", "--out", shot], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    row = cv2.imread(shot, cv2.IMREAD_UNCHANGED)[716 - 8 - 2]  # a row inside the bar (BGR)
    played = np.where((row == 200).all(axis=1))[0]
    assert abs(played.max() + 1 - (column(frame) - 1)) <= 1 and played.min() == 8, \
        (played.min(), played.max(), column(frame))
    for f in glob.glob(os.path.join(work, "view_*.png")):
        os.remove(f)
    episode = os.path.basename(rec)[:-len(".vrgrec")]
    at = lambda fraction: str(round(8 + fraction * 943))
    r = subprocess.run(["timeout", "120", "xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "bash",
                        "-c", DRIVE, "drive", vrg, rec, episode, at(0.75), at(0.1), "707",
                        at(0.5)], capture_output=True, text=True, cwd=work)
    assert r.returncode == 0, r.stdout + r.stderr + open(os.path.join(work, "viewer.log")).read()
    shots = sorted(int(f.rsplit("_", 1)[1][:-4]) for f in glob.glob(os.path.join(work, "view_*.png")))
    want = sorted({round(0.75 * (frames - 1)), round(0.5 * (frames - 1))})
    assert all(abs(s - w) <= 1 for s, w in zip(shots, want)) and len(shots) == 2, (shots, want)
    return frames


if __name__ == "__main__":
    sys.exit(main())
