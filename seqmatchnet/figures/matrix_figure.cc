#include "seqmatchnet/figures/matrix_figure.h"

#include <algorithm>
#include <limits>

#include <fmt/format.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/match/frame_distance.h"
#include "seqmatchnet/match/sequence_distance.h"
#include "seqmatchnet/plot/matrix_image.h"

namespace seqmatchnet {

namespace {

// Sequence distances [N_ref, K] of the query frames [begin, end): +inf in columns without a window.
torch::Tensor sequence_columns(const torch::Tensor& ref, const torch::Tensor& qry, const Traversal& reference,
                               const Traversal& query, int64_t begin, int64_t end, int64_t seq_len) {
  const torch::Tensor starts = window_starts(query.seq_bounds, seq_len).slice(0, begin, end);
  torch::Tensor out = torch::full({reference.size(), end - begin}, std::numeric_limits<float>::infinity(),
                                  ref.options().dtype(torch::kFloat32));
  const torch::Tensor with_window = torch::nonzero(starts >= 0).flatten();
  if (with_window.numel() == 0) return out;
  const torch::Tensor columns = sequence_distance_columns(
      ref, qry, window_starts(reference.seq_bounds, seq_len).to(ref.device()),
      starts.index_select(0, with_window).to(ref.device()), seq_len);
  out.index_copy_(1, with_window.to(ref.device()), columns.to(torch::kFloat32));
  return out;
}

// The panel of `distances` [N_ref, K] (whole reference traversal, the stretch's queries).
MatrixPanelData panel(const torch::Tensor& distances, const torch::Tensor& true_match, int64_t ref_begin,
                      int64_t ref_end) {
  MatrixPanelData p;
  const torch::Tensor d = distances.to(torch::kCPU);
  p.distances = to_float_matrix(d.slice(0, ref_begin, ref_end).contiguous());
  const torch::Tensor top1 = d.argmin(0);
  const torch::Tensor has_window = torch::isfinite(d).any(0);
  const torch::Tensor has_truth = true_match.any(0);
  const torch::Tensor hit = true_match.gather(0, top1.unsqueeze(0)).squeeze(0);
  p.evaluated = (has_window & has_truth).sum().item<int64_t>();
  p.correct = (has_window & has_truth & hit).sum().item<int64_t>();
  const auto rows = top1.accessor<int64_t, 1>();
  const auto windows = has_window.accessor<bool, 1>();
  for (int64_t c = 0; c < rows.size(0); ++c) {
    if (windows[c] && rows[c] >= ref_begin && rows[c] < ref_end) {
      p.retrieved.push_back({static_cast<double>(c), static_cast<double>(rows[c] - ref_begin)});
    }
  }
  return p;
}

}  // namespace

MatrixFigure matrix_figure(FrameEncoder model, const SplitData& split, const MatrixFigureOptions& options,
                           const torch::Device& device) {
  torch::NoGradGuard no_grad;
  const Traversal& reference = split.reference;
  const Traversal& query = split.query;
  const std::string what = choice_name(split.name) + " split";
  if (options.start < 0 || options.start >= query.size()) {
    throw UserError(fmt::format("start query frame {} is outside the {}'s query frames 0..{}", options.start, what,
                                query.size() - 1));
  }
  if (options.frames < 1) throw UserError(fmt::format("frames: expected at least 1, got {}", options.frames));
  MatrixFigure f;
  f.seq_len = options.seq_len;
  f.query_begin = options.start;
  f.query_end = std::min(query.size(), options.start + options.frames);

  // Reference rows: those nearest the stretch's places, plus the margin.
  const torch::Tensor place = torch::cdist(reference.positions, query.positions.slice(0, f.query_begin, f.query_end));
  const torch::Tensor nearest = place.argmin(0);
  f.reference_begin = std::max<int64_t>(0, nearest.min().item<int64_t>() - options.margin);
  f.reference_end = std::min(reference.size(), nearest.max().item<int64_t>() + 1 + options.margin);

  const torch::Tensor true_match = place <= options.eval_radius;  // [N_ref, K]
  const torch::Tensor shown = torch::nonzero(true_match.slice(0, f.reference_begin, f.reference_end));
  const auto cells = shown.accessor<int64_t, 2>();
  for (int64_t i = 0; i < cells.size(0); ++i) {
    f.truth.push_back({static_cast<double>(cells[i][1]), static_cast<double>(cells[i][0])});
  }

  const torch::Tensor ref = embed_traversal_frames(model, reference, device);
  const torch::Tensor qry = embed_traversal_frames(model, query, device);
  f.single = panel(frame_distance_matrix(ref, qry.slice(0, f.query_begin, f.query_end)), true_match,
                   f.reference_begin, f.reference_end);
  f.sequence = panel(sequence_columns(ref, qry, reference, query, f.query_begin, f.query_end, options.seq_len),
                     true_match, f.reference_begin, f.reference_end);
  return f;
}

void write_matrix_figure(const std::string& path, const MatrixFigure& figure, const std::string& title,
                         plot::Size size) {
  const auto options = [&](const MatrixPanelData& p, const std::string& kind) {
    plot::MatrixImageOptions o;
    const double share = p.evaluated > 0 ? 100.0 * static_cast<double>(p.correct) / static_cast<double>(p.evaluated) : 0;
    o.title = fmt::format("{}: top-1 {:.0f}% correct", kind, share);
    const std::string from = figure.query_begin > 0 ? fmt::format(" - {}", figure.query_begin) : "";
    o.x_label = fmt::format("query frame{}{}", from, title.empty() ? "" : " (" + title + ")");
    o.y_label = figure.reference_begin > 0 ? fmt::format("reference frame - {}", figure.reference_begin)
                                           : "reference frame";
    o.markers = {{"ground truth", figure.truth, plot::MarkerStyle::kDot, 0.6, std::nullopt},
                 {"retrieved top-1", p.retrieved, plot::MarkerStyle::kCross, 0.7, std::nullopt}};
    return o;
  };
  plot::write_matrix_panels(path,
                            {{&figure.single.distances, options(figure.single, "single frame (L = 1)")},
                             {&figure.sequence.distances,
                              options(figure.sequence, fmt::format("sequence (L = {})", figure.seq_len))}},
                            size);
}

}  // namespace seqmatchnet
