#pragma once
// Traversals given as images (data.reference.images, data.query.images): their descriptors are
// computed by data.describe once and kept in data.describe.cache, one file per key, so that
// train, eval and figures of one experiment, and later experiments on the same images, describe
// them once. The key is the SHA-256 of the frames' names and contents (file hashes cached by
// size and modification time, provenance/file_hasher.h), the model file's contents, and the
// describe options that change descriptors (a model's precision among them); the file is
// <cache>/<images' folder name>-<key>.npy with its _names.txt beside it (and _frames.csv for a
// video).

#include <string>

#include <torch/torch.h>

#include "seqmatchnet/data/dataset.h"

namespace seqmatchnet {

// The key of `images` described with `options` on `device` (64 hex digits; a model's precision
// as resolved there, so that bf16 and fp32 descriptors are kept apart). UserError for a bad source.
std::string image_descriptor_key(const std::string& images, const DescribeOptions& options, const torch::Device& device);

// The cached descriptor file of `images`, computed now when absent. Logs which.
std::string cached_image_descriptors(const std::string& images, const DescribeOptions& options,
                                     const torch::Device& device);

// The cached 8-bit frames of `images` ([N, H, W, C] uint8 .npy, C = `channels`, at
// data.describe.size or the images' own), decoded now when absent: <cache>/<name>-<key>-pixels.npy.
std::string cached_image_pixels(const std::string& images, const DescribeOptions& options, int64_t channels);

// `data` with every traversal folder (data.*.traversal) resolved to its images, positions and
// sequence bounds, the descriptors of every traversal given as images set to its cached file, and
// with pixel_channels > 0 (an image model reads them) its pixels too.
DataOptions resolve_image_sources(const DataOptions& data, const torch::Device& device, int64_t pixel_channels = 0);

// load_dataset of resolve_image_sources: what every experiment command loads its data with.
// pixel_channels: pixel_channels_for(options.model) (model/image_encoders.h).
Dataset load_experiment_dataset(const DataOptions& data, const torch::Device& device, int64_t pixel_channels = 0);

}  // namespace seqmatchnet
