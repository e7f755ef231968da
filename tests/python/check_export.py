"""Loads a seqmatchnet TorchScript export in Python and checks it against C++ outputs.

usage: check_export.py MODEL.pt INPUT_REF.npy INPUT_QUERY.npy EXPECTED_EMBED.npy EXPECTED_MATCH.npy SEQ_LEN
Exit 0 when forward() and match() reproduce the C++ results, 1 otherwise.
"""
import sys

import numpy as np
import torch


def main() -> int:
    model_path, ref_path, query_path, embed_path, match_path, seq_len = sys.argv[1:7]
    model = torch.jit.load(model_path)
    ref = torch.from_numpy(np.load(ref_path))
    query = torch.from_numpy(np.load(query_path))
    embed = model(ref).numpy()
    match = model.match(ref, query).numpy()
    ok = True
    if int(model.seq_len) != int(seq_len):
        print(f"seq_len {model.seq_len} != {seq_len}")
        ok = False
    if not np.allclose(embed, np.load(embed_path), atol=1e-5):
        print("forward() differs from C++")
        ok = False
    if not np.allclose(match, np.load(match_path), atol=1e-5):
        print("match() differs from C++")
        ok = False
    batched = model(ref.view(2, -1, ref.shape[1])).numpy()
    if not np.allclose(batched.reshape(embed.shape), embed, atol=1e-5):
        print("forward() on [..., D] differs")
        ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
