#!/usr/bin/env python3
"""Compares the particle state of two sphdrop checkpoints (checkpoint.bin), ignoring the
configuration text stored in them: step, time, E0 and every array (x, v, U, m, id, acc, dU/dt,
and h in version 2 files).

  compare_states.py A/checkpoint.bin B/checkpoint.bin   -> prints 'identical' or the largest
                                                          relative difference per array
Exit status 0 when bit-identical, 1 otherwise."""
import array
import struct
import sys


def read(path):
    data = open(path, "rb").read()
    if data[:12] != b"SPHDROPCKPT\0":
        sys.exit(f"{path}: not a sphdrop checkpoint")
    off = 12
    version, dim, n, step = struct.unpack_from("<IiQq", data, off)
    off += 4 + 4 + 8 + 8
    time, e0 = struct.unpack_from("<dd", data, off)
    off += 16
    (length,) = struct.unpack_from("<Q", data, off)
    off += 8 + length
    arrays = {}
    layout = [("x", n * dim, "<f8"), ("v", n * dim, "<f8"), ("U", n, "<f8"), ("m", n, "<f8"),
              ("id", n, "<i8"), ("acc", n * dim, "<f8"), ("dUdt", n, "<f8")]
    if version >= 2:
        layout.append(("h", n, "<f8"))
    for name, count, dtype in layout:
        values = array.array("q" if dtype == "<i8" else "d")
        values.frombytes(data[off:off + 8 * count])
        arrays[name] = values
        off += 8 * count
    arrays["step"] = array.array("q", [step])
    arrays["time"] = array.array("d", [time])
    arrays["E0"] = array.array("d", [e0])
    return arrays


def main():
    a, b = read(sys.argv[1]), read(sys.argv[2])
    same = True
    report = []
    for key in [k for k in a if k in b]:  # h only when both files hold it
        x, y = a[key], b[key]
        if len(x) != len(y):
            report.append(f"{key}: lengths differ")
            same = False
            continue
        if x.tobytes() == y.tobytes():
            continue
        same = False
        scale = max(max(abs(v) for v in x), 1e-300)
        diff = max(abs(u - v) for u, v in zip(x, y))
        report.append(f"{key}: max |diff| / max |value| = {diff / scale:.3e}")
    print("identical" if same else "; ".join(report))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
