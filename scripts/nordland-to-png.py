#!/usr/bin/python3
"""Writes the repository's Nordland thumbnails (data/nordland-64x32) as image folders, the way a camera log would hold them.

data/nordland-64x32 ships its frames as pixel arrays ({summer,winter}_pixels.npy,
uint8 [1800, 32, 64]); a user holds folders of images. This writes OUT/summer/ and OUT/winter/
(frame index as the file name: 0.png ... 1799.png, 8-bit grey PNG) and OUT/positions.npy (the
frame index, float64 [1800, 1], the same for both seasons), so that the images tour in
docs/images.md runs on real frames. Needs Debian's python3-numpy only (PNG is written with zlib).

Usage: scripts/nordland-to-png.py [--data data/nordland-64x32] [--out runs/nordland-images]
"""
import argparse
import os
import struct
import sys
import zlib

import numpy as np


def png_bytes(grey: np.ndarray) -> bytes:
    """An 8-bit greyscale PNG of a [H, W] uint8 array."""
    height, width = grey.shape

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    rows = b"".join(b"\x00" + grey[y].tobytes() for y in range(height))  # filter type 0 per row
    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)        # 8-bit, greyscale
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default="data/nordland-64x32")
    parser.add_argument("--out", default="runs/nordland-images")
    args = parser.parse_args()
    for season in ("summer", "winter"):
        source = os.path.join(args.data, f"{season}_pixels.npy")
        if not os.path.exists(source):
            print(f"scripts/nordland-to-png.py: {source}: not found (the Nordland frames, data/nordland-64x32 in the repository)", file=sys.stderr)
            return 2
        pixels = np.load(source)
        folder = os.path.join(args.out, season)
        os.makedirs(folder, exist_ok=True)
        for i, frame in enumerate(pixels):
            path = os.path.join(folder, f"{i}.png")
            with open(path + ".tmp", "wb") as f:
                f.write(png_bytes(np.ascontiguousarray(frame, dtype=np.uint8)))
            os.replace(path + ".tmp", path)
        print(f"{folder}: {len(pixels)} frames")
    np.save(os.path.join(args.out, "positions.npy"), np.arange(len(pixels), dtype=np.float64).reshape(-1, 1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
