#include "seqmatchnet/data/images/frame_pipeline.h"

#include <algorithm>
#include <string>

#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

FramePipeline::FramePipeline(const ImageSource& source, const FramePipelineOptions& options, RowFunction row)
    : source_(source), options_(options), row_(std::move(row)) {
  if (options_.batch < 1) throw UserError("batch: expected >= 1 frames, found " + std::to_string(options_.batch));
  options_.queue_batches = std::max<int64_t>(1, options_.queue_batches);
  if (source_.kind == ImageSourceKind::kVideo) {
    video_ = std::make_unique<VideoFrames>(source_.path, source_.every_nth);
    const int64_t announced = video_->announced_frames();
    expected_frames_ = announced > 0 ? (announced + source_.every_nth - 1) / source_.every_nth : 0;
    threads_.emplace_back([this] { decode_video(); });
    return;
  }
  expected_frames_ = static_cast<int64_t>(source_.frames.size());
  batches_ = (expected_frames_ + options_.batch - 1) / options_.batch;
  int threads = options_.threads > 0 ? options_.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = static_cast<int>(std::clamp<int64_t>(threads, 1, std::max<int64_t>(1, batches_)));
  for (int t = 0; t < threads; ++t) threads_.emplace_back([this] { decode_files(); });
}

FramePipeline::~FramePipeline() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  for (std::thread& t : threads_) t.join();
}

FrameBatch FramePipeline::prepare(int64_t first, std::vector<DecodedFrame>& decoded) const {
  FrameBatch batch;
  batch.first = first;
  for (DecodedFrame& d : decoded) {
    std::vector<float> row = row_(d.image);
    if (batch.frames.empty()) {
      batch.row_size = static_cast<int64_t>(row.size());
      batch.width = d.image.cols;
      batch.height = d.image.rows;
    } else if (static_cast<int64_t>(row.size()) != batch.row_size ||
               (options_.same_size && (d.image.cols != batch.width || d.image.rows != batch.height))) {
      throw UserError(d.ref.name + ": " + std::to_string(d.image.cols) + "x" + std::to_string(d.image.rows) +
                      " pixels, expected " + std::to_string(batch.width) + "x" + std::to_string(batch.height) +
                      " like " + batch.frames.front().name + " (give a size to resize every image)");
    }
    batch.values.insert(batch.values.end(), row.begin(), row.end());
    batch.frames.push_back(std::move(d.ref));
    d.image.release();
  }
  return batch;
}

void FramePipeline::decode_files() {
  for (;;) {
    int64_t b;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return stopping_ || error_ || next_to_decode_ < next_to_give_ + options_.queue_batches; });
      if (stopping_ || error_ || next_to_decode_ >= batches_) return;
      b = next_to_decode_++;
    }
    try {
      const int64_t first = b * options_.batch;
      const int64_t end = std::min(first + options_.batch, expected_frames_);
      std::vector<DecodedFrame> decoded;
      for (int64_t i = first; i < end; ++i) {
        const FrameRef& ref = source_.frames[static_cast<size_t>(i)];
        decoded.push_back({decode_image(ref.file), ref});
      }
      FrameBatch batch = prepare(first, decoded);
      std::lock_guard<std::mutex> lock(mutex_);
      ready_[b] = std::move(batch);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
    changed_.notify_all();
  }
}

void FramePipeline::decode_video() {
  int64_t pushed = 0, first = 0;
  try {
    for (bool more = true; more;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [&] { return stopping_ || pushed < next_to_give_ + options_.queue_batches; });
        if (stopping_) return;
      }
      std::vector<DecodedFrame> decoded;
      DecodedFrame frame;
      while (static_cast<int64_t>(decoded.size()) < options_.batch && (more = video_->next(frame))) {
        decoded.push_back(std::move(frame));
        frame = DecodedFrame{};
      }
      if (decoded.empty()) break;
      FrameBatch batch = prepare(first, decoded);
      first += static_cast<int64_t>(batch.frames.size());
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ready_[pushed++] = std::move(batch);
      }
      changed_.notify_all();
    }
    if (first == 0) throw UserError(source_.path + ": the video has no frame OpenCV can decode");
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    video_batches_ = pushed;
  }
  changed_.notify_all();
}

void FramePipeline::check_row_size(const FrameBatch& batch) {
  if (batch.frames.empty()) return;
  if (first_row_size_ < 0) {
    first_row_size_ = batch.row_size;
    first_frame_ = batch.frames.front();
    first_width_ = batch.width;
    first_height_ = batch.height;
    return;
  }
  if (batch.row_size != first_row_size_ ||
      (options_.same_size && (batch.width != first_width_ || batch.height != first_height_)))
    throw UserError(batch.frames.front().name + ": " + std::to_string(batch.width) + "x" + std::to_string(batch.height) +
                    " pixels, expected " + std::to_string(first_width_) + "x" + std::to_string(first_height_) +
                    " like " + first_frame_.name + " (give a size to resize every image)");
}

bool FramePipeline::next(FrameBatch& batch) {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    // A decoding error is thrown as soon as it is known, even when earlier batches are ready:
    // the caller writes nothing either way, and the message names the file to fix.
    if (error_) std::rethrow_exception(error_);
    const auto it = ready_.find(next_to_give_);
    if (it != ready_.end()) {
      batch = std::move(it->second);
      ready_.erase(it);
      ++next_to_give_;
      lock.unlock();
      changed_.notify_all();
      check_row_size(batch);
      return true;
    }
    if (!video_ && next_to_give_ >= batches_) return false;
    if (video_ && video_batches_ >= 0 && next_to_give_ >= video_batches_) return false;
    changed_.wait(lock);
  }
}

}  // namespace seqmatchnet
