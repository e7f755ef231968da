"""Loads a seqmatchnet sequence-descriptor export (Smoothing, Delta, SeqNet) in Python and checks
it against the C++ model's outputs and against the authors' definitions.

usage: check_sequence_export.py MODEL.pt WINDOWS.npy L EXPECTED.npy KIND SEQ_LEN
WINDOWS.npy holds [B * L, D] (B windows of L frames, row-major), EXPECTED.npy the C++ forward
[B, out_dim]. Exit 0 when forward() reproduces it, the attributes say KIND and SEQ_LEN, verify()
holds and, for seqnet, state_dict() has the keys and shapes of the release's nn.Conv1d and
loading it into one (conv, mean over time, L2, as oravus/seqNet) gives the same descriptors;
1 otherwise.
"""
import sys

import numpy as np
import torch
import torch.nn.functional as F


def main() -> int:
    path, windows_path, length, expected_path, kind, seq_len = sys.argv[1:7]
    model = torch.jit.load(path)
    flat = torch.from_numpy(np.load(windows_path).astype(np.float32))
    windows = flat.view(-1, int(length), flat.shape[1])
    expected = torch.from_numpy(np.load(expected_path).astype(np.float32))
    ok = True
    with torch.no_grad():
        got = model(windows)
    if got.shape != expected.shape or not torch.allclose(got, expected, atol=1e-5):
        print(f"forward differs from C++: max |diff| {float((got - expected).abs().max()) if got.shape == expected.shape else got.shape}")
        ok = False
    if model.kind != kind or model.seq_len != int(seq_len):
        print(f"attributes: kind {model.kind!r}, seq_len {model.seq_len}; expected {kind!r}, {seq_len}")
        ok = False
    if not model.verify():
        print("verify() is False on the intact export")
        ok = False
    if kind == "seqnet":
        state = model.state_dict()
        out_dim, in_dim, w = state["conv.weight"].shape
        if sorted(state.keys()) != ["conv.bias", "conv.weight"] or tuple(state["conv.bias"].shape) != (out_dim,):
            print(f"state_dict keys {sorted(state.keys())} are not the release's Conv1d's")
            ok = False
        conv = torch.nn.Conv1d(in_dim, out_dim, kernel_size=w)  # as seqNet.seqNet builds it
        conv.load_state_dict(state_dict={k[len("conv."):]: v for k, v in state.items()})
        with torch.no_grad():
            release = F.normalize(torch.mean(conv(windows.permute(0, 2, 1)), -1), p=2, dim=1)
        if not torch.allclose(release, expected, atol=1e-5):
            print("the release's Conv1d with the exported weights gives other descriptors")
            ok = False
        with torch.no_grad():
            model.conv.weight[0, 0, 0] += 1.0
        if model.verify():
            print("verify() is still True after a weight changed")
            ok = False
    if kind == "delta":
        weight = np.ones(int(length), np.float32) / (int(length) / 2.0)  # seqNet.Delta's weights
        weight[: int(length) // 2] *= -1
        release = F.normalize(torch.matmul(windows.permute(0, 2, 1), torch.from_numpy(weight)), p=2, dim=1)
        if not torch.allclose(release, expected, atol=1e-5):
            print("the release's Delta gives other descriptors")
            ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
