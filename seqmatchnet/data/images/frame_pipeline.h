#pragma once
// Decoding that keeps up with the model: a pool of threads decodes the frames of an image
// source and turns each into its row of floats (frame_features.h), batch by batch, into a
// bounded queue that the caller empties in order. While the caller runs a model on batch b, the
// pool decodes b + 1, b + 2, ... up to `queue_batches` ahead, then waits: memory stays bounded
// and the model, not the decoder, sets the pace. A video is decoded by one thread (a video
// stream is sequential), its rows still computed ahead of the model.
//
//   FramePipeline pipeline(source, options, [&](const cv::Mat& image) { return patchnorm_descriptor(image, g); });
//   FrameBatch batch;
//   while (pipeline.next(batch)) consume(batch.values, batch.frames.size(), batch.row_size);

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "seqmatchnet/data/images/image_source.h"

namespace seqmatchnet {

struct FramePipelineOptions {
  int64_t batch = 32;         // frames per batch
  int threads = 0;            // decoding threads; 0 = the machine's cores (a video always uses one)
  int64_t queue_batches = 4;  // batches decoded ahead of the caller, at most
  // Every image must have the first one's width and height (an image model without a size to
  // resize to); otherwise only the rows' lengths must agree.
  bool same_size = false;
};

struct FrameBatch {
  int64_t first = 0;                // the index of its first frame in the source
  std::vector<FrameRef> frames;
  std::vector<float> values;        // frames.size() rows of row_size, in frame order
  int64_t row_size = 0;
  int width = 0, height = 0;        // the first frame's decoded size (every frame's, with same_size)
};

class FramePipeline {
 public:
  // `row` turns a decoded image into its row; it runs on the pool's threads, concurrently.
  using RowFunction = std::function<std::vector<float>(const cv::Mat& image)>;

  // Starts decoding at once. The source's frames (or its video) are read in order.
  FramePipeline(const ImageSource& source, const FramePipelineOptions& options, RowFunction row);
  ~FramePipeline();  // stops and joins the threads (a batch being decoded is finished first)
  FramePipeline(const FramePipeline&) = delete;
  FramePipeline& operator=(const FramePipeline&) = delete;

  // The next batch in order; false after the last. Rethrows the first error of a decoding thread
  // (a UserError naming the file). Rows of another length than the first frame's (images of
  // different sizes where the row depends on the size) are a UserError naming both frames.
  bool next(FrameBatch& batch);

  // Frames the source holds: exact for folders and lists, the container's estimate for a video
  // (0 when unknown).
  int64_t expected_frames() const { return expected_frames_; }

 private:
  void decode_files();
  void decode_video();
  FrameBatch prepare(int64_t first, std::vector<DecodedFrame>& decoded) const;
  void check_row_size(const FrameBatch& batch);

  ImageSource source_;
  FramePipelineOptions options_;
  RowFunction row_;
  std::unique_ptr<VideoFrames> video_;
  int64_t expected_frames_ = 0;
  int64_t batches_ = 0;  // files: ceil(frames / batch); video: unknown (-1)

  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<int64_t, FrameBatch> ready_;  // decoded batches by number, waiting for the caller
  int64_t next_to_decode_ = 0;
  int64_t next_to_give_ = 0;
  int64_t video_batches_ = -1;  // set once the video ended: how many batches it gave
  bool stopping_ = false;
  std::exception_ptr error_;
  FrameRef first_frame_;
  int64_t first_row_size_ = -1;
  int first_width_ = 0, first_height_ = 0;
  std::vector<std::thread> threads_;
};

}  // namespace seqmatchnet
