#!/usr/bin/env python3
"""Textual checks of packaging/udev/*.rules (Debian 12's udev has no `udevadm verify`): every
device is matched on both nodes (usb for libusb, hidraw for hidapi), IDs are lower-case hex, the
seat file grants uaccess and is numbered below 73, the plugdev file grants 0660 to plugdev for
every device the recorder opens (the headsets' mainboards and IMUs included: xr-hardware only
tags them for the seat user), and nothing is world-writable."""
import glob
import os
import re
import sys

LINE = re.compile(r'^(SUBSYSTEM=="usb"|KERNEL=="hidraw\*"), ATTRS\{idVendor\}=="([0-9a-f]{4})", '
                  r'ATTRS\{idProduct\}=="([0-9a-f]{4})", (TAG\+="uaccess"|GROUP="plugdev", '
                  r'MODE="0660")$')


def main():
    root = sys.argv[1]
    files = sorted(glob.glob(os.path.join(root, "packaging/udev/*.rules")))
    assert len(files) == 2, files
    for f in files:
        name = os.path.basename(f)
        assert int(name.split("-")[0]) < 73, f"{name}: must sort before 73-seat-late.rules"
        nodes = {}
        for n, line in enumerate(open(f), 1):
            line = line.rstrip("\n")
            if not line or line.startswith("#"):
                continue
            assert "0666" not in line, f"{name}:{n}: world-writable"
            m = LINE.match(line)
            assert m, f"{name}:{n}: unexpected rule: {line}"
            want = 'TAG+="uaccess"' if "plugdev" not in name else 'GROUP="plugdev", MODE="0660"'
            assert m.group(4) == want, f"{name}:{n}: expected {want}"
            nodes.setdefault((m.group(2), m.group(3)), set()).add(m.group(1))
        assert nodes, f"{name}: no rules"
        if "plugdev" in name:
            # Over SSH nothing else grants access: every device the recorder opens must be here.
            for ids in [("0bb4", "2c87"), ("0bb4", "0309"), ("28de", "2000"), ("28de", "2300"),
                        ("28de", "2101")]:
                assert ids in nodes, f"{name}: {ids[0]}:{ids[1]} (a headset or its IMU) missing"
        for ids, kinds in nodes.items():
            assert len(kinds) == 2, f"{name}: {ids[0]}:{ids[1]} must match both usb and hidraw"
    print("udev rules: ok")


if __name__ == "__main__":
    main()
