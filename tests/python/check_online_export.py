"""A robot's loop in Python over a seqmatchnet export's trailing-window method.

usage: check_online_export.py MODEL.pt REFERENCE.npy QUERY.npy REFERENCE_BOUNDS.npy QUERY_BOUNDS.npy
                              VELOCITIES EXPECTED_INDICES.npy EXPECTED_DISTANCES.npy
The map and the drive go through the export's forward(); then the drive's frames one at a time,
each scored by match_online_bounded with the window of the last seq_len frames (restarted at each
query sequence bound), VELOCITIES comma-separated. Exit 0 when every frame's best map frame and
distance (topk, as the C++ localiser ranks) equal EXPECTED_* ([M, 1] each); 1 otherwise.
"""
import sys

import numpy as np
import torch


def main() -> int:
    model_path, ref_path, query_path, ref_bounds_path, query_bounds_path, velocities = sys.argv[1:7]
    expected_indices = np.load(sys.argv[7])[:, 0]
    expected_distances = np.load(sys.argv[8])[:, 0]
    model = torch.jit.load(model_path)
    if not model.verify():
        print(f"{model_path}: verify() is False")
        return 1
    velocities = [float(v) for v in velocities.split(",")]
    with torch.no_grad():
        reference = model(torch.from_numpy(np.load(ref_path)))
        query = model(torch.from_numpy(np.load(query_path)))
        reference_bounds = torch.from_numpy(np.load(ref_bounds_path))
        query_bounds = np.load(query_bounds_path)
        window_start = 0
        wrong = []
        for t in range(len(query)):
            if t > 0 and query_bounds[t, 0] == t:
                window_start = t
            window = query[max(window_start, t - model.seq_len + 1):t + 1]
            scores = model.match_online_bounded(reference, window, reference_bounds, velocities)
            distance, index = torch.topk(scores, 1, largest=False)
            if int(index) != expected_indices[t] or float(distance) != float(expected_distances[t]):
                wrong.append(f"frame {t}: {int(index)} at {float(distance)!r}, "
                             f"expected {expected_indices[t]} at {float(expected_distances[t])!r}")
    if wrong:
        print(f"{len(wrong)} of {len(query)} frames differ from the C++ localiser; first: {wrong[0]}")
        return 1
    print(f"{len(query)} frames: every best match and distance equal the C++ localiser's")
    return 0


if __name__ == "__main__":
    sys.exit(main())
