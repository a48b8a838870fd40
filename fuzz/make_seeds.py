#!/usr/bin/python3
"""Writes the seed corpora of the file-parser fuzz targets (fuzz/corpus/<target>/) from small real
outputs of the current build: a 300-vertex recording (cut short, and recovered), a garment in
every format, the built-in rig and lights, a render store, a VR-Folding dataset and a prediction
zarr made from it, packed as fuzz/fuzz_tree.h describes. Run after a change to a format; the
corpora are kept in the repository. Usage: fuzz/make_seeds.py BUILD_DIR"""
import json, os, shutil, struct, subprocess, sys, tempfile

vrg = os.path.join(sys.argv[1], "apps", "vrgarment")
here = os.path.dirname(os.path.abspath(__file__))
work = tempfile.mkdtemp()


def run(*args):
    subprocess.run([vrg, *args], check=True, capture_output=True)


def corpus(target):
    d = os.path.join(here, "corpus", target)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


def pack(root, prefix="", keep=lambda rel: True, limit=200_000):
    """The files under root as one packed tree, names prefixed; files over `limit` bytes left out."""
    out = b""
    for dirpath, _, names in sorted(os.walk(root)):
        for n in sorted(names):
            path = os.path.join(dirpath, n)
            rel = prefix + os.path.relpath(path, root)
            data = open(path, "rb").read()
            if not keep(rel) or len(data) > limit or len(rel) > 255:
                continue
            out += bytes([len(rel)]) + rel.encode() + struct.pack("<I", len(data)) + data
    return out


# A recording: header and the first records, then recover's complete version of it.
run("record", "--task", "folding", "--category", "Top", "--seed", "2", "--vertices", "300",
    "--out", os.path.join(work, "rec"))
rec = os.path.join(work, "rec", "folding_Top_000002.vrgrec")
blob = open(rec, "rb").read()
d = corpus("fuzz_recording")
open(os.path.join(d, "cut"), "wb").write(blob[:160_000])
open(os.path.join(work, "cut.vrgrec"), "wb").write(blob[:160_000])
run("recording", "recover", os.path.join(work, "cut.vrgrec"), "--out", os.path.join(work, "whole.vrgrec"))
open(os.path.join(d, "recovered"), "wb").write(open(os.path.join(work, "whole.vrgrec"), "rb").read())

# Garments: our .glb, an OBJ of it, and a plain .gltf with an embedded buffer.
run("garment", "make", "-c", "Top", "-s", "1", "-n", "300", "-o", os.path.join(work, "g.glb"))
d = corpus("fuzz_garment")
glb = open(os.path.join(work, "g.glb"), "rb").read()
open(os.path.join(d, "glb"), "wb").write(b"\x01" + glb)
js = json.loads(glb[20:20 + struct.unpack_from("<I", glb, 12)[0]])
obj = "v 0 0 0\nv 0.2 0 0\nv 0.2 0 0.2\nv 0 0 0.2\nf 1 2 3\nf 1 3 4\n"
open(os.path.join(d, "obj"), "wb").write(b"\x00" + obj.encode())
gltf = ('{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],'
        '"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"accessors":[{"bufferView":0,'
        '"componentType":5126,"count":3,"type":"VEC3"}],"bufferViews":[{"buffer":0,"byteLength":36}],'
        '"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,'
        'AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]}')
open(os.path.join(d, "gltf"), "wb").write(b"\x02" + gltf.encode())

# Rig and lights, as --print-config gives them.
cfg = json.loads(subprocess.run([vrg, "render", "--print-config"], check=True,
                                capture_output=True, text=True).stdout)
d = corpus("fuzz_rig_lights")
open(os.path.join(d, "rig"), "wb").write(b"\x01" + json.dumps(cfg["rig"]).encode())
open(os.path.join(d, "lights"), "wb").write(b"\x00" + json.dumps(cfg["lights"]).encode())

# A render store (without the images: the readers under test never open them), the dataset made
# from it (without the 128^3 volume) and a prediction zarr.
store = os.path.join(work, "r.zarr")
run("render", rec, "--out", store, "--fps", "0.5", "--points", "2000")
ds = os.path.join(work, "ds.zarr")
run("export", "vrfolding", store, "--out", ds, "--points", "2000")
subprocess.run([vrg, "validate", ds, "--split", "all", "--predictions-out", os.path.join(work, "pred")],
               capture_output=True)
images = ("rgb/", "depth/", "mask/", "nocs/")
d = corpus("fuzz_datasets")
group = "store/folding_Top_000002/"
open(os.path.join(d, "store"), "wb").write(
    b"\x00" + pack(store, "store/", lambda rel: not any(rel.startswith(group + i) for i in images)))
no_volume = lambda rel: "nocs_winding_number_field" not in rel
sample = sorted(os.listdir(os.path.join(ds, "Top", "samples")))[0]
first = lambda rel: "/samples/" not in rel or "/samples/" + sample in rel
open(os.path.join(d, "dataset"), "wb").write(b"\x01" + pack(ds, "ds/", lambda r: no_volume(r) and first(r)))
# LoadSample reads Top/samples/00000_Top_000000_000000.
open(os.path.join(d, "sample"), "wb").write(b"\x02" + pack(ds, "ds/", lambda r: no_volume(r) and first(r)))
pred = os.path.join(work, "pred", "Top", "prediction.zarr")
if os.path.isdir(pred):
    psample = sorted(os.listdir(os.path.join(pred, "samples")))[0]
    open(os.path.join(d, "prediction"), "wb").write(
        b"\x03" + pack(pred, "pred/", lambda r: "/samples/" not in r or psample in r) +
        pack(ds, "ds/", lambda r: "summary" in r or r.endswith(".zgroup")))

# zarr: one array "a" (the store's faces) and a group's attributes.
d = corpus("fuzz_zarr")
faces = os.path.join(store, "folding_Top_000002", "mesh", "faces")
tree = b""
for n in os.listdir(faces):
    data = open(os.path.join(faces, n), "rb").read()
    name = ("a/" + n).encode()
    tree += bytes([len(name)]) + name + struct.pack("<I", len(data)) + data
attrs = open(os.path.join(store, "folding_Top_000002", ".zattrs"), "rb").read()
tree += bytes([len(b"a/.zattrs")]) + b"a/.zattrs" + struct.pack("<I", len(attrs)) + attrs
open(os.path.join(d, "faces"), "wb").write(tree)
shutil.rmtree(work)
for t in sorted(os.listdir(os.path.join(here, "corpus"))):
    files = os.listdir(os.path.join(here, "corpus", t))
    size = sum(os.path.getsize(os.path.join(here, "corpus", t, f)) for f in files)
    print(f"{t}: {len(files)} seeds, {size} bytes")
