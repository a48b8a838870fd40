"""A pure-numpy reader for `.vrgrec` recordings (format 1, schemas/RECORDING.md).

    from vrgarment import open_recording
    rec = open_recording("recordings/folding_Tshirt_000000.vrgrec")
    rec.header["task"], rec.frames.positions.shape   # 'folding', (F, N, 3) float32, metres, y-up
    rec.frames.time_ns, rec.frames.grip_vertex_ids   # (F,) int64; (F, 2, 8) int32, -1 padded
    rec.events                                       # [{'frame': k, 'time_ns': .., 'type': ..}, ..]

Every record's CRC-32 is checked. A file that was not closed cleanly (a killed recorder) is read
up to its last intact record, and `rec.complete` is False; a damaged record raises RecordingError
naming the file and byte offset, unless `skip_damaged=True`, which resynchronises on the next
valid record as `vrgarment recording recover` does. Needs Python 3.8+ and numpy.
"""
import json
import struct
import zlib
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

MAGIC = b"VRGREC\r\n"
END_MAGIC = b"VRGEND\0\0"
SYNC = 0x52475256
HEADER, INPUT, FRAME, FOOTER = 1, 2, 3, 4
MAX_PAYLOAD = 256 << 20
JOINTS = 26
HAND_BYTES = 1 + 8 + 28 + JOINTS * 33

# One packed hand (schemas/RECORDING.md, "Packed hand").
HAND_DTYPE = np.dtype([
    ("flags", "u1"), ("time_ns", "<i8"), ("world_from_wrist", "<f4", (7,)),
    ("joints", [("pose", "<f4", (7,)), ("radius", "<f4"), ("flags", "u1")], (JOINTS,))])
assert HAND_DTYPE.itemsize == HAND_BYTES


class RecordingError(ValueError):
    """A file that is not a readable recording: names the file and the byte offset."""


@dataclass
class Frames:
    """Every frame record, as arrays over frames F (N vertices)."""
    time_ns: np.ndarray        # (F,) int64, monotonic
    index: np.ndarray          # (F,) uint32, 0, 1, 2, ... (recovered files may have gaps)
    substep: np.ndarray        # (F,) int64
    positions: np.ndarray      # (F, N, 3) float32, world metres, y-up
    hands: np.ndarray          # (F, 2) HAND_DTYPE: left, right
    headset_valid: np.ndarray  # (F,) bool
    world_from_head: np.ndarray  # (F, 7) float32: tx ty tz qw qx qy qz
    grip_vertex_ids: np.ndarray  # (F, 2, 8) int32, closest first, -1 padded (all -1: free)
    offsets: np.ndarray        # (F,) uint64, file offset of each frame record

    def __len__(self):
        return len(self.time_ns)


@dataclass
class Inputs:
    """Every input record: the hands fed to the simulator from `substep` on."""
    substep: np.ndarray  # (I,) int64
    time_ns: np.ndarray  # (I,) int64
    hands: np.ndarray    # (I, 2) HAND_DTYPE


@dataclass
class Recording:
    path: str
    header: dict
    frames: Frames
    inputs: Inputs
    events: List[dict]      # each event with the index of the frame it came with ('frame')
    footer: Optional[dict]  # None when the file was not closed cleanly
    complete: bool
    damaged: List[dict] = field(default_factory=list)  # {'offset', 'reason'} when skipped

    def garment_array(self, name, dtype="<f4", width=3):
        """A garment array of the header ('rest_positions', 'nocs', 'faces', ...) as numpy."""
        a = np.asarray(self.header["garment"][name], dtype)
        return a.reshape(-1, width) if width > 1 else a


def _read_records(path, data, skip_damaged, damaged):
    off, end = 16, len(data)
    trailer = end >= 32 and data[end - 8:] == END_MAGIC
    if trailer:
        end -= 16
    while off + 16 <= end:
        sync, rtype, length, crc = struct.unpack_from("<IIII", data, off)
        reason = None
        if sync != SYNC:
            reason = "bad sync word"
        elif rtype not in (HEADER, INPUT, FRAME, FOOTER):
            reason = "unknown record type %d" % rtype
        elif length > MAX_PAYLOAD or off + 16 + length > end:
            reason = "payload length %d runs past the end" % length
        elif zlib.crc32(data[off + 4:off + 12] + data[off + 16:off + 16 + length]) != crc:
            reason = "checksum mismatch"
        if reason is None:
            yield off, rtype, data[off + 16:off + 16 + length]
            off += 16 + length
            continue
        if (off + 16 + length > end and sync == SYNC and not trailer
                and data.find(struct.pack("<I", SYNC), off + 16, end) < 0):
            return  # the last record, cut off: the intact ones before it are the recording
        if not skip_damaged:
            raise RecordingError("%s: byte %d: %s" % (path, off, reason))
        damaged.append({"offset": off, "reason": reason})
        nxt = data.find(struct.pack("<I", SYNC), off + 1, end)
        if nxt < 0:
            return
        off = nxt


def _json(path, off, payload):
    try:
        return json.loads(payload.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as e:
        raise RecordingError("%s: byte %d: not valid JSON: %s" % (path, off, e))


def _frame(path, off, p, n):
    t, index, substep, count = struct.unpack_from("<qIqI", p, 0)
    if count != n:
        raise RecordingError("%s: byte %d: frame has %d vertices, the header's garment %d"
                             % (path, off, count, n))
    o = 24
    pos = np.frombuffer(p, "<f4", 3 * n, o).reshape(n, 3)
    o += 12 * n
    hands = np.frombuffer(p, HAND_DTYPE, 2, o)
    o += 2 * HAND_BYTES
    headset_valid = p[o] == 1
    head = np.frombuffer(p, "<f4", 7, o + 1)
    o += 29
    grips = np.full((2, 8), -1, np.int32)
    for h in range(2):
        k = p[o]
        if k > 8:
            raise RecordingError("%s: byte %d: %d grasped ids (at most 8)" % (path, off, k))
        grips[h, :k] = struct.unpack_from("<%di" % k, p, o + 1)
        o += 1 + 4 * k
    (elen,) = struct.unpack_from("<I", p, o)
    events = _json(path, off, p[o + 4:o + 4 + elen])
    if o + 4 + elen != len(p):
        raise RecordingError("%s: byte %d: frame record has %d extra bytes"
                             % (path, off, len(p) - o - 4 - elen))
    return (t, index, substep, pos, hands, headset_valid, head, grips, off), events


def open_recording(path, skip_damaged=False):
    """Reads the whole recording at `path` into arrays (see the module's docstring)."""
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 16 or data[:8] != MAGIC:
        raise RecordingError("%s: byte 0: not a VR-Garment recording (no VRGREC magic)" % path)
    version, flags = struct.unpack_from("<II", data, 8)
    if version != 1:
        raise RecordingError("%s: byte 8: format version %d, this reader knows 1" % (path, version))
    damaged = []
    header, footer, rows, events, inputs = None, None, [], [], []
    for off, rtype, p in _read_records(path, data, skip_damaged, damaged):
        if header is None:
            if rtype != HEADER:
                raise RecordingError("%s: byte %d: the first record is not the header" % (path, off))
            header = _json(path, off, p)
            n = len(header["garment"]["rest_positions"]) // 3
        elif rtype == FRAME:
            row, ev = _frame(path, off, p, n)
            for e in ev:
                events.append(dict(e, frame=len(rows)))
            rows.append(row)
        elif rtype == INPUT:
            substep, t = struct.unpack_from("<qq", p, 0)
            inputs.append((substep, t, np.frombuffer(p, HAND_DTYPE, 2, 16)))
        elif rtype == FOOTER:
            footer = _json(path, off, p)
    if header is None:
        raise RecordingError("%s: byte 16: no intact header record" % path)
    cols = list(zip(*rows)) if rows else [[]] * 9
    frames = Frames(
        time_ns=np.asarray(cols[0], np.int64), index=np.asarray(cols[1], np.uint32),
        substep=np.asarray(cols[2], np.int64),
        positions=np.stack(cols[3]) if rows else np.zeros((0, n, 3), np.float32),
        hands=np.stack(cols[4]) if rows else np.zeros((0, 2), HAND_DTYPE),
        headset_valid=np.asarray(cols[5], bool),
        world_from_head=np.stack(cols[6]) if rows else np.zeros((0, 7), np.float32),
        grip_vertex_ids=np.stack(cols[7]) if rows else np.zeros((0, 2, 8), np.int32),
        offsets=np.asarray(cols[8], np.uint64))
    ins = Inputs(substep=np.asarray([i[0] for i in inputs], np.int64),
                 time_ns=np.asarray([i[1] for i in inputs], np.int64),
                 hands=np.stack([i[2] for i in inputs]) if inputs else np.zeros((0, 2), HAND_DTYPE))
    complete = footer is not None and data[-8:] == END_MAGIC
    return Recording(path=path, header=header, frames=frames, inputs=ins, events=events,
                     footer=footer, complete=complete, damaged=damaged)
