#pragma once
// Images to descriptors: the work of `seqmatchnet describe` and of an experiment whose traversal
// is given as images (data.reference.images). A pool decodes the frames and computes what does
// not need the model (frame_pipeline.h) while this thread runs the model on the batch before:
// on a CPU `describe --model` runs at the model's speed, not the decoder's.
//
//   DescribeOptions o;                       // patchnorm, 64 x 32, patches of 8 (data/images/describe_options.h)
//   const ImageDescriptors d = describe_images("drive1/", o, torch::kCPU, 0);
//   write_image_descriptors("drive1.npy", d);  // + drive1_names.txt (+ drive1_frames.csv for a video)

#include <string>
#include <vector>

#include <torch/torch.h>

#include "seqmatchnet/data/images/describe_options.h"
#include "seqmatchnet/data/io/npy.h"
#include "seqmatchnet/data/images/image_source.h"
#include "seqmatchnet/runtime/precision_choice.h"

namespace seqmatchnet {

struct ImageDescriptors {
  torch::Tensor descriptors;       // [N, D] float32, CPU, row i of frames[i]
  std::vector<FrameRef> frames;    // in source order
  ImageSourceKind kind = ImageSourceKind::kFolder;
  double seconds = 0;              // wall time of decoding and describing
  Precision precision = Precision::kFp32;  // the model's, resolved (patchnorm: fp32)
};

// Describes every kept frame of `images` (a folder, a .txt list or a video; image_source.h).
// A model runs in options.precision, resolved for `device` (runtime/precision.h).
// `threads`: decoding threads and LibTorch's (0 = every core). Shows progress (a bar with
// images/s on a terminal, log lines otherwise) and logs the rate at the end. Throws UserError
// for a bad source, an unreadable image (naming it), images of different sizes for a model
// without `size`, or a model whose output is not [B, D] (naming the model); nothing is written.
ImageDescriptors describe_images(const std::string& images, const DescribeOptions& options, const torch::Device& device,
                                 int64_t threads);

// Describes the frames of a uint8 pixel stack (a `.npy` [N, H, W] grey or [N, H, W, 3] RGB, as
// data.*.pixels takes; data/io/npy.h) exactly as describe_images would the same frames as image
// files: patchnorm at options.size (its default 64 x 32: the stack's own frames when they have
// that size), or the model. every_nth keeps every n-th frame; names are "<file>#<row>". One
// UserError naming the file for a stack of another dtype or shape.
ImageDescriptors describe_pixels(const std::string& pixels, const DescribeOptions& options, const torch::Device& device);

// The decoding threads describe_images uses for `threads` (0 = every core): all of them for
// patchnorm (decoding is the whole work), a quarter (at least one) beside a model.
int decoding_threads(DescribeMethod method, int64_t threads);

// The frames of `images` as 8-bit pixels for an image model (frame_features.h's thumbnail_pixels):
// grey (channels 1) or RGB (3), resized to options.size, or each image's own size when it is
// empty (then every image must have one size: UserError naming the first that differs);
// options.every_nth as describe_images. Decoded on every core, with progress.
ImageStack decode_image_pixels(const std::string& images, const DescribeOptions& options, int64_t channels);

// Where the frame names go beside a descriptor output "x.npy" or "x.h5:/desc": x_names.txt (one
// name per line, row order), and for a video x_frames.csv ("frame,seconds").
std::string names_file_for(const std::string& descriptor_spec);
std::string frames_file_for(const std::string& descriptor_spec);

// Writes the descriptors to `spec` (.npy or file.h5:/dataset, atomically), then the names file
// and, for a video, the frames file.
void write_image_descriptors(const std::string& spec, const ImageDescriptors& d);

}  // namespace seqmatchnet
