"""Loads a seqmatchnet image-model export in Python (Debian's python3-torch), as a robot would, and
writes what it computes so that the C++ test can compare (tests/cli/cli_image_model_test.cc).

Usage: check_image_export.py EXPORT PIXELS.npy OUT_DIR
  OUT_DIR/embed_pixels.npy   export.embed_pixels(pixels)              [N, D] float32
  OUT_DIR/forward.npy        export.forward(images) of the same frames as describe feeds them
  OUT_DIR/match.npy          export.match(d, d) of embed_pixels' descriptors
Exits 1 with a message when verify() fails or an attribute is missing.
"""
import sys

import numpy as np
import torch


def main() -> None:
    export, pixels_file, out = sys.argv[1:4]
    m = torch.jit.load(export)
    if not m.verify():
        sys.exit(f"{export}: verify() is False")
    for attr in ("kind", "seq_len", "out_dim", "image_height", "image_width", "input_mean", "input_std"):
        if not hasattr(m, attr):
            sys.exit(f"{export}: no attribute {attr}")
    pixels = torch.from_numpy(np.load(pixels_file))
    if pixels.dim() == 3:
        pixels = pixels.unsqueeze(-1)
    with torch.no_grad():
        d = m.embed_pixels(pixels)
        rgb = pixels.float().permute(0, 3, 1, 2) / 255.0
        if rgb.shape[1] == 1:
            rgb = rgb.expand(-1, 3, -1, -1)
        mean = torch.tensor(m.input_mean).view(1, 3, 1, 1)
        std = torch.tensor(m.input_std).view(1, 3, 1, 1)
        f = m.forward((rgb - mean) / std)
        match = m.match(d, d)
    np.save(f"{out}/embed_pixels.npy", d.numpy().astype(np.float32))
    np.save(f"{out}/forward.npy", f.numpy().astype(np.float32))
    np.save(f"{out}/match.npy", match.numpy().astype(np.float32))


if __name__ == "__main__":
    main()
