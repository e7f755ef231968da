#pragma once
// TorchScript source of the exports' trailing-window methods: the paper's test-time mode, in
// which a robot's frames arrive one at a time and each is matched at once with the frames before
// it (a centred window, match(), would need frames from the future). Included by the three
// export files only (inline constants: no translation unit of their own); the methods are
// documented for users in docs/formats.md#trailing-windows-on-a-robot.
//
// Frame models (the transform, export.cc; image models, export_image.cc): the numbers of
// match/online_localizer.h, bit for bit, by the same operations in the same order:
//   match_online(reference: [N, out_dim], window: [w, out_dim]) -> [N] float
//       forward()'s outputs of the map and of the query's last w frames (oldest first,
//       1 <= w <= seq_len: fewer while the first frames arrive). Score e is the mean distance of
//       the window to the map frames ending at e, 1/w sum_l ||q_{t-l} - r_{e-l}||; the map is one
//       sequence and the velocity 1. Frames whose window would start before the map's first
//       frame take the score of the first window that fits; all are +inf when N < w.
//   match_online_bounded(reference, window, reference_bounds: [N, 2] int64, velocities: List[float])
//       the same with the map's sequence bounds [start, end) per frame (a window never crosses
//       one: the nearest window that fits in e's sequence, +inf where the sequence is shorter than
//       the window's span) and velocities (map frames per query frame, finite, > 0; the minimum
//       over them, frame t of the window pairing with e - round(v (w-1)) + round(v t)).
//   frame_distances(reference: [N, out_dim], frame: [out_dim]) -> [N] float
//       one frame's distances to the map, sqrt(max(2 - 2 r.q, 0)): one product per arriving frame
//   match_online_distances(distances: [w, N], reference_bounds, velocities) -> [N] float
//       match_online_bounded from the window's frame_distances rows (oldest first), so that a
//       robot keeping the last seq_len rows pays one product per frame, as OnlineLocalizer does
//   whole_map_bounds(n) -> [n, 2] int64   [0, n) for every frame: a map of one sequence
//
// Window models (smoothing, delta, seqnet; export_sequence.cc) describe a window of seq_len
// frames by one vector, so their trailing equivalent compares the query's last seq_len frames
// with the map's windows of seq_len frames ending at each map frame:
//   describe_trailing(frames: [N, in_dim], frame_bounds: [N, 2] int64) -> [N, out_dim] float
//       row e: forward() of the map frames e - seq_len + 1 .. e, or of the first seq_len frames
//       of e's sequence where e is nearer its start; zeros where the sequence is shorter than seq_len
//   match_online(reference: [N, out_dim], window: [w, in_dim]) -> [N] float
//       reference: describe_trailing of the map (as one sequence); window: the query's last w
//       frames, oldest first, 1 <= w <= seq_len. ||r_e - forward(window)||, as sqrt(max(2 - 2 r.q,
//       0)) of the unit descriptors (the descriptor retriever's distance); +inf everywhere while
//       w < seq_len (the query has no window yet: no future frames to shift it onto) and at
//       frames without a window
//   match_online_bounded(reference, window, reference_bounds: [N, 2] int64)   the same, the map
//       described with these bounds: +inf at frames whose sequence is shorter than seq_len
//   whole_map_bounds(n), as above
//
// Every method checks its arguments' shapes and raises with a message naming the method. Types by
// c10::ScalarType number (6 float32, 4 int64): TorchScript compiled from C++ has no torch.float32.

namespace seqmatchnet {

// Shared by both families.
inline constexpr const char* kOnlineCommonSource = R"JIT(
def whole_map_bounds(self, n: int) -> Tensor:
    return torch.tensor([0, n]).repeat([n, 1])

def unit_distances(self, reference: Tensor, frame: Tensor) -> Tensor:
    return torch.sqrt(torch.clamp_min(2.0 - 2.0 * torch.mv(reference, frame), 0.0))

def check_bounds(self, method: str, reference_bounds: Tensor, n: int):
    assert reference_bounds.dim() == 2 and reference_bounds.size(0) == n and reference_bounds.size(1) == 2, method + ": reference_bounds: expected [N, 2] int64 [start, end) of each map frame's sequence, one row per map frame"

def check_window(self, method: str, reference: Tensor, window: Tensor, dim: int):
    # dim: the D the window's rows must have; -1 for the reference's own.
    assert reference.dim() == 2, method + ": reference: expected [N, D] map descriptors"
    if dim < 0:
        dim = reference.size(1)
    assert window.dim() == 2 and window.size(1) == dim, method + ": window: expected [w, " + str(dim) + "] query frames, oldest first"
    assert window.size(0) >= 1 and window.size(0) <= self.seq_len, method + ": window: expected 1 to seq_len frames (the last ones, oldest first)"
)JIT";

// Frame models: OnlineLocalizer's arithmetic (match/online_localizer.cc).
inline constexpr const char* kOnlineFrameSource = R"JIT(
def frame_distances(self, reference: Tensor, frame: Tensor) -> Tensor:
    assert reference.dim() == 2 and frame.dim() == 1 and frame.size(0) == reference.size(1), "frame_distances: expected reference [N, D] and frame [D] (forward's outputs)"
    return self.unit_distances(reference, frame)

def slope_offsets(self, velocity: float, w: int) -> List[int]:
    # round(v t) for t = 0 .. w - 1, half away from zero (std::llround), v t >= 0.
    offsets: List[int] = []
    for t in range(w):
        x = velocity * float(t)
        r = int(x)
        if x - float(r) >= 0.5:
            r = r + 1
        offsets.append(r)
    return offsets

def match_online_distances(self, distances: Tensor, reference_bounds: Tensor, velocities: List[float]) -> Tensor:
    assert distances.dim() == 2 and distances.size(0) >= 1 and distances.size(0) <= self.seq_len, "match_online_distances: distances: expected [w, N] frame_distances rows, oldest first, 1 <= w <= seq_len"
    w = distances.size(0)
    n = distances.size(1)
    self.check_bounds("match_online_distances", reference_bounds, n)
    assert len(velocities) > 0, "match_online_distances: velocities: expected at least one"
    for v in velocities:
        assert v > 0.0 and v < float("inf"), "match_online_distances: velocities: expected finite values > 0 (map frames per query frame)"
    bounds = reference_bounds.to(distances.device, 4)
    frame = torch.arange(n, device=distances.device)
    start = bounds.select(1, 0)
    end = bounds.select(1, 1)
    best = torch.empty([0])
    for i, v in enumerate(velocities):
        offsets = self.slope_offsets(v, w)
        back = offsets[w - 1]
        # Query frame t - l (l frames before the newest) pairs with map frame e - shift: each
        # older row is added shifted right by its shift, newest first as the localiser sums.
        total = distances[w - 1].clone()
        for l in range(1, w):
            shift = back - offsets[w - 1 - l]
            if shift < n:
                total[shift:].add_(distances[w - 1 - l][:n - shift])
        total.div_(float(w))
        # The window ending at e fits when e - back >= start; otherwise the first end that fits in
        # the same sequence, which must still lie before the sequence's end.
        first_fit = start + back
        source = torch.clamp_max(torch.maximum(frame, first_fit), n - 1)
        scores = total.index_select(0, source).masked_fill_(first_fit >= end, float("inf"))
        best = scores if i == 0 else torch.minimum(best, scores)
    return best

def match_online_bounded(self, reference: Tensor, window: Tensor, reference_bounds: Tensor, velocities: List[float]) -> Tensor:
    self.check_window("match_online", reference, window, -1)
    rows: List[Tensor] = []
    for t in range(window.size(0)):
        rows.append(self.unit_distances(reference, window[t]))
    return self.match_online_distances(torch.stack(rows), reference_bounds, velocities)

def match_online(self, reference: Tensor, window: Tensor) -> Tensor:
    return self.match_online_bounded(reference, window, self.whole_map_bounds(reference.size(0)), [1.0])
)JIT";

// Window models: the map's trailing windows described once, the query's window per frame.
inline constexpr const char* kOnlineWindowSource = R"JIT(
def trailing_firsts(self, bounds: Tensor) -> Tensor:
    # First frame of the window whose descriptor frame e takes; -1 where none fits.
    b = bounds.to(4)
    start = b.select(1, 0)
    firsts = torch.maximum(torch.arange(b.size(0), device=b.device) - (self.seq_len - 1), start)
    return firsts.masked_fill(start + self.seq_len > b.select(1, 1), -1)

def describe_trailing(self, frames: Tensor, frame_bounds: Tensor) -> Tensor:
    assert frames.dim() == 2 and frames.size(1) == self.in_dim, "describe_trailing: frames: expected [N, in_dim] frame descriptors"
    n = frames.size(0)
    self.check_bounds("describe_trailing", frame_bounds, n)
    firsts = self.trailing_firsts(frame_bounds).to(frames.device)
    steps = torch.arange(self.seq_len, device=frames.device)
    parts: List[Tensor] = []
    chunk = 4096
    for s in range(0, n, chunk):
        rows = firsts[s:min(s + chunk, n)].clamp_min(0).unsqueeze(1) + steps
        windows = frames.index_select(0, rows.flatten()).view([rows.size(0), self.seq_len, self.in_dim])
        parts.append(self.forward(windows))
    if len(parts) == 0:
        return torch.zeros([0, self.out_dim], dtype=frames.dtype, device=frames.device)
    return torch.cat(parts, 0).masked_fill_((firsts < 0).unsqueeze(1), 0.0)

def match_online_bounded(self, reference: Tensor, window: Tensor, reference_bounds: Tensor) -> Tensor:
    self.check_window("match_online", reference, window, self.in_dim)
    assert reference.size(1) == self.out_dim, "match_online: reference: expected [N, out_dim] (describe_trailing's rows)"
    n = reference.size(0)
    self.check_bounds("match_online", reference_bounds, n)
    if window.size(0) < self.seq_len:
        return torch.full([n], float("inf"), dtype=reference.dtype, device=reference.device)
    query = self.forward(window.unsqueeze(0))[0]
    no_window = self.trailing_firsts(reference_bounds).to(reference.device) < 0
    return self.unit_distances(reference, query).masked_fill_(no_window, float("inf"))

def match_online(self, reference: Tensor, window: Tensor) -> Tensor:
    return self.match_online_bounded(reference, window, self.whole_map_bounds(reference.size(0)))
)JIT";

}  // namespace seqmatchnet
