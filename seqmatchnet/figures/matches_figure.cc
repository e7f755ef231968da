#include "seqmatchnet/figures/matches_figure.h"

#include <algorithm>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/windows.h"
#include "seqmatchnet/eval/evaluate.h"
#include "seqmatchnet/eval/precision_recall.h"

namespace seqmatchnet {

namespace {

std::vector<MatchPick> picks(const Retrieval& top, const SplitData& split, double radius) {
  const torch::Tensor confidence = match_confidence(top.indices, top.distances, split.reference.positions, radius);
  const torch::Tensor idx = top.indices.to(torch::kCPU);
  const torch::Tensor dist = top.distances.to(torch::kCPU, torch::kFloat64);
  const torch::Tensor ref = split.reference.positions.to(torch::kCPU, torch::kFloat64);
  const torch::Tensor qry = split.query.positions.to(torch::kCPU, torch::kFloat64);
  std::vector<MatchPick> out(static_cast<size_t>(idx.size(0)));
  for (int64_t j = 0; j < idx.size(0); ++j) {
    MatchPick& p = out[static_cast<size_t>(j)];
    p.reference = idx[j][0].item<int64_t>();
    if (p.reference < 0) continue;
    p.distance = dist[j][0].item<double>();
    p.confidence = confidence[j].item<double>();
    p.correct = (ref[p.reference] - qry[j]).norm().item<double>() <= radius;
  }
  return out;
}

}  // namespace

std::vector<MatchExample> match_examples(FrameEncoder model, const SplitData& split, const MatchExamplesOptions& o,
                                         const torch::Device& device) {
  if (o.examples < 1) throw UserError("--examples: expected at least 1 query frame, got " + std::to_string(o.examples));
  const EmbeddedTraversal reference = embed_traversal(model, split.reference, device);
  const EmbeddedTraversal query = embed_traversal(model, split.query, device);
  const int64_t k = std::min<int64_t>(kConfidenceRanks, split.reference.size());
  RetrieverOptions single;
  single.seq_len = 1;
  single.aggregation = o.aggregation;
  RetrieverOptions sequence = single;
  sequence.seq_len = o.seq_len;
  const std::vector<MatchPick> by_frame = picks(make_retriever(single)->retrieve(reference, query, k), split, o.radius);
  const std::vector<MatchPick> by_sequence = picks(make_retriever(sequence)->retrieve(reference, query, k), split, o.radius);
  // Queries with a whole window, evenly spaced.
  const torch::Tensor starts = window_starts(split.query.seq_bounds, o.seq_len).to(torch::kCPU);
  std::vector<int64_t> candidates;
  for (int64_t j = 0; j < starts.size(0); ++j)
    if (starts[j].item<int64_t>() >= 0 && by_sequence[static_cast<size_t>(j)].reference >= 0) candidates.push_back(j);
  if (candidates.empty()) throw UserError("the split has no query frame with a whole window of " + std::to_string(o.seq_len) + " frames");
  const int64_t n = std::min<int64_t>(o.examples, static_cast<int64_t>(candidates.size()));
  const torch::Tensor ref = split.reference.positions.to(torch::kCPU, torch::kFloat64);
  const torch::Tensor qry = split.query.positions.to(torch::kCPU, torch::kFloat64);
  std::vector<MatchExample> out;
  for (int64_t e = 0; e < n; ++e) {
    const int64_t j = candidates[static_cast<size_t>((2 * e + 1) * static_cast<int64_t>(candidates.size()) / (2 * n))];
    MatchExample ex;
    ex.query = j;
    ex.single = by_frame[static_cast<size_t>(j)];
    ex.sequence = by_sequence[static_cast<size_t>(j)];
    ex.truth = (ref - qry[j]).norm(2, -1).argmin().item<int64_t>();
    out.push_back(ex);
  }
  return out;
}

namespace {

const cv::Scalar kGreen(60, 160, 40), kRed(40, 40, 210), kGrey(150, 150, 150), kInk(30, 30, 30), kPaper(255, 255, 255);
constexpr int kThumbHeight = 120, kBorder = 5, kGap = 14, kTextLine = 18, kHeader = 76, kLeft = 110;
constexpr double kFontScale = 0.45;

cv::Mat as_bgr8(const cv::Mat& image) {
  cv::Mat out = image;
  if (out.depth() == CV_16U) out.convertTo(out, CV_8U, 1.0 / 257.0);
  if (out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
  return out;
}

cv::Mat thumbnail(const cv::Mat& image, int width) {
  cv::Mat out;
  const bool enlarging = image.rows < kThumbHeight;
  cv::resize(as_bgr8(image), out, cv::Size(width, kThumbHeight), 0, 0, enlarging ? cv::INTER_NEAREST : cv::INTER_AREA);
  return out;
}

void text(cv::Mat& canvas, const std::string& s, int x, int y, const cv::Scalar& colour = kInk, double scale = kFontScale,
          int thickness = 1) {
  cv::putText(canvas, s, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

}  // namespace

void write_matches_figure(const std::string& path, const std::vector<MatchExample>& examples,
                          const SplitFrameImage& image_of, const SplitFrameName& name_of, int64_t seq_len,
                          const std::string& title) {
  if (examples.empty()) throw UserError(path + ": no example to draw");
  const cv::Mat first = image_of(false, examples.front().query);
  const int width = std::max(1, first.cols * kThumbHeight / std::max(1, first.rows));
  const int cell = width + 2 * kBorder, row_height = kThumbHeight + 2 * kBorder + 2 * kTextLine + kGap;
  const int columns = 4;
  cv::Mat canvas(kHeader + static_cast<int>(examples.size()) * row_height + kGap,
                 kLeft + columns * (cell + kGap) + kGap, CV_8UC3, kPaper);
  text(canvas, title, kGap, 22, kInk, 0.6, 1);
  text(canvas, "green: within the localisation radius of the query, red: not; d: distance; conf: best distance over a "
               "rival place's (0 sure, 1 ambiguous)", kGap, 42, cv::Scalar(90, 90, 90), 0.42, 1);
  const std::string heads[] = {"query", "single frame (L = 1)", fmt::format("sequence (L = {})", seq_len), "ground truth"};
  for (int c = 0; c < columns; ++c) text(canvas, heads[c], kLeft + c * (cell + kGap), kHeader - 12, kInk, 0.5, 1);
  for (size_t r = 0; r < examples.size(); ++r) {
    const MatchExample& ex = examples[r];
    const int y = kHeader + static_cast<int>(r) * row_height;
    text(canvas, "query", kGap, y + kBorder + kThumbHeight / 2 - 8);
    text(canvas, name_of(false, ex.query), kGap, y + kBorder + kThumbHeight / 2 + 10);
    struct Cell {
      bool reference;
      int64_t index;
      cv::Scalar frame;
      std::string line1, line2;
    };
    const auto pick_cell = [&](const MatchPick& p) {
      return Cell{true, p.reference, p.correct ? kGreen : kRed,
                  fmt::format("{} {}", p.reference >= 0 ? name_of(true, p.reference) : "none", p.correct ? "correct" : "wrong"),
                  fmt::format("d {:.3f}  conf {:.2f}", p.distance, p.confidence)};
    };
    const Cell cells[] = {{false, ex.query, kGrey, "", ""}, pick_cell(ex.single), pick_cell(ex.sequence),
                          {true, ex.truth, kGrey, name_of(true, ex.truth), "nearest reference"}};
    for (int c = 0; c < columns; ++c) {
      const Cell& k = cells[c];
      const int x = kLeft + c * (cell + kGap);
      cv::rectangle(canvas, cv::Rect(x, y, cell, kThumbHeight + 2 * kBorder), k.frame, cv::FILLED);
      if (k.index >= 0) thumbnail(image_of(k.reference, k.index), width).copyTo(canvas(cv::Rect(x + kBorder, y + kBorder, width, kThumbHeight)));
      text(canvas, k.line1, x, y + kThumbHeight + 2 * kBorder + kTextLine - 4, c == 1 || c == 2 ? k.frame : kInk);
      text(canvas, k.line2, x, y + kThumbHeight + 2 * kBorder + 2 * kTextLine - 6);
    }
  }
  std::vector<uchar> png;
  if (!cv::imencode(".png", canvas, png)) throw UserError(path + ": cannot encode the figure as PNG");
  write_bytes_file(path, png.data(), png.size());
}

}  // namespace seqmatchnet
