// seqmatchnet describe --images DIR|LIST.txt|VIDEO | --pixels FILE.npy --out FILE [--method patchnorm|model] [--model M.pt]
//                      [--size WxH] [--patch P] [--mean R G B] [--std R G B] [--batch B]
//                      [--every-nth K] [--precision fp32|bf16|auto] [--device D] [--threads N]
//
// A user's camera frames to descriptor files that every other command reads
// (model/image_descriptors.h).

#include <filesystem>
#include <iostream>
#include <optional>

#include <fmt/format.h>

#include "apps/choice_option.h"
#include "apps/commands.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/data/io/hdf5_file.h"
#include "seqmatchnet/model/image_descriptors.h"
#include "seqmatchnet/runtime/device.h"

namespace seqmatchnet::cli {

namespace {

struct DescribeArgs {
  std::string images;
  std::string pixels;  // instead of images: a uint8 .npy stack of frames
  std::string out;
  std::string size;
  std::string device = "cpu";
  int64_t threads = 0;
  DescribeOptions options;
};

// Refused before any image is decoded: an output that no writer takes, or in a missing folder.
void check_output(const std::string& out) {
  const std::optional<Hdf5Spec> h5 = parse_hdf5_spec(out);
  const std::filesystem::path file(h5 ? h5->file : out);
  if (!h5 && file.extension() != ".npy")
    throw UserError("--out: " + out + ": expected a .npy file or file.h5:/dataset for the descriptors");
  const std::filesystem::path folder = file.parent_path();
  if (!folder.empty() && !std::filesystem::is_directory(folder))
    throw UserError("--out: " + out + ": the folder " + folder.string() + " does not exist");
}

int run_describe(DescribeArgs a) {
  if (!a.size.empty()) a.options.size = parse_image_size(a.size, "--size");
  if (!a.options.model.empty()) a.options.method = DescribeMethod::kModel;
  a.options.check("describe");
  check_output(a.out);
  const torch::Device device = resolve_device(a.device);
  configure_threads(a.threads);
  if (a.images.empty() == a.pixels.empty()) {
    throw UserError("--images / --pixels: expected one of them (images: a folder, a .txt list or a video; pixels: a "
                    "uint8 .npy [N, H, W] or [N, H, W, 3])");
  }
  const ImageDescriptors d = a.pixels.empty() ? describe_images(a.images, a.options, device, a.threads)
                                              : describe_pixels(a.pixels, a.options, device);
  write_image_descriptors(a.out, d);
  std::cout << fmt::format("{} images -> {} [{}, {}] float32{}, names in {}{} ({:.1f} s, {:.1f} images/s)\n",
                           d.frames.size(), a.out, d.descriptors.size(0), d.descriptors.size(1),
                           a.options.method == DescribeMethod::kModel ? " (model in " + choice_name(d.precision) + ")" : "",
                           names_file_for(a.out),
                           d.kind == ImageSourceKind::kVideo ? ", frame numbers and seconds in " + frames_file_for(a.out) : "",
                           d.seconds, static_cast<double>(d.frames.size()) / std::max(d.seconds, 1e-9))
            << std::flush;
  return 0;
}

}  // namespace

void add_describe_command(CLI::App& root, Action* selected) {
  auto a = std::make_shared<DescribeArgs>();
  CLI::App* cmd = root.add_subcommand(
      "describe", "Turn images (a folder, a .txt list or a video) into a descriptor file: the built-in patch-normalised "
                  "descriptor or any TorchScript image model");
  cmd->add_option("--images", a->images,
                  "A folder (its image files in natural name order: frame2.png before frame10.png), a .txt list (one "
                  "path per line, relative to the list's folder) or a video file");
  cmd->add_option("--pixels", a->pixels,
                  "Instead of --images: the frames as a uint8 .npy [N, H, W] (grey) or [N, H, W, 3] (RGB), as "
                  "data.*.pixels takes them (e.g. data/nordland-64x32/summer_pixels.npy)");
  cmd->add_option("--out", a->out, "Descriptor file: .npy or file.h5:/dataset (names go to <out>_names.txt)")->required();
  add_choice_option(cmd, "--method", a->options.method, "patchnorm (built in) or model (--model)");
  cmd->add_option("--model", a->options.model,
                  "TorchScript image model: [B, 3, H, W] RGB in [0, 1], normalised by --mean/--std, to [B, D]");
  cmd->add_option("--size", a->size, "Resize every image to WIDTHxHEIGHT (patchnorm default 64x32; a model: as they are)");
  cmd->add_option("--patch", a->options.patch, "patchnorm: patch side in pixels (default 8)");
  cmd->add_option("--mean", a->options.mean, "model: RGB mean (default ImageNet 0.485 0.456 0.406)")->expected(3);
  cmd->add_option("--std", a->options.std, "model: RGB std (default ImageNet 0.229 0.224 0.225)")->expected(3);
  cmd->add_option("--batch", a->options.batch, "model: images per forward pass (default 32)");
  cmd->add_option("--every-nth", a->options.every_nth, "Keep every n-th frame (default 1: all)");
  add_choice_option(cmd, "--precision", a->options.precision,
                    "model: fp32, or bf16 through LibTorch's autocast; auto (default): bf16 where the CPU has bf16 "
                    "instructions (avx512_bf16, amx_bf16) or on CUDA");
  cmd->add_option("--device", a->device, "cpu or cuda (the model's device)");
  cmd->add_option("--threads", a->threads, "Decoding and LibTorch threads (0 = every core)")->check(CLI::NonNegativeNumber);
  cmd->callback([a, selected] { *selected = [a] { return run_describe(*a); }; });
}

}  // namespace seqmatchnet::cli
