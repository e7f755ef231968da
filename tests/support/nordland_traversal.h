#pragma once
// The repository's Nordland thumbnails (data/nordland-64x32) as a robot sees them: PNG files,
// and traversal folders (data/route/traversal_folder.h) over them, the frame index as the
// easting (northing 0, projection none). For the localisation tests.

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "seqmatchnet/common/matrix.h"
#include "seqmatchnet/data/io/matrix_io.h"
#include "seqmatchnet/data/io/npy.h"
#include "tests/support/test_support.h"

namespace seqmatchnet {
namespace test {

// {summer,winter}_pixels.npy (uint8 [1800, 32, 64]), positions and names: in every clone.
inline std::filesystem::path nordland_folder() {
  return std::filesystem::path(SEQMATCHNET_SOURCE_DIR) / "data" / "nordland-64x32";
}

// Frames [begin, end) of `season` (summer, winter) as <folder>/<i>.png, i the frame index padded
// to 4 digits so that name order is frame order.
inline void write_nordland_pngs(const std::string& season, int begin, int end, const std::filesystem::path& folder) {
  const ImageStack stack = read_npy_image_stack((nordland_folder() / (season + "_pixels.npy")).string());
  const size_t frame = static_cast<size_t>(stack.height * stack.width);
  std::filesystem::create_directories(folder);
  char name[32];
  for (int i = begin; i < end; ++i) {
    cv::Mat image(static_cast<int>(stack.height), static_cast<int>(stack.width), CV_8UC1,
                  const_cast<uint8_t*>(stack.pixels.data() + size_t(i) * frame));
    std::snprintf(name, sizeof(name), "%04d.png", i);
    if (!cv::imwrite((folder / name).string(), image)) throw std::runtime_error("cannot write a test PNG");
  }
}

// A traversal folder `dir` over frames [begin, end) of `season`: the PNGs in dir/../<images>
// (written here), images.txt relative to dir, positions (i, 0), one sequence.
inline void write_nordland_traversal(const std::string& season, int begin, int end, const std::filesystem::path& dir,
                                     const std::string& images) {
  const std::filesystem::path pngs = dir.parent_path() / images;
  write_nordland_pngs(season, begin, end, pngs);
  std::filesystem::create_directories(dir);
  std::ofstream list(dir / "images.txt");
  Matrix<double> positions(end - begin, 2);
  Matrix<int64_t> bounds(end - begin, 2);
  char name[32];
  for (int i = begin; i < end; ++i) {
    std::snprintf(name, sizeof(name), "%04d.png", i);
    list << "../" << images << "/" << name << "\n";
    positions(i - begin, 0) = i;
    bounds(i - begin, 0) = 0;
    bounds(i - begin, 1) = end - begin;
  }
  list.close();
  write_matrix((dir / "positions.npy").string(), positions);
  write_matrix((dir / "seq_bounds.npy").string(), bounds);
  std::ofstream((dir / "traversal.yaml").string()) << "name: " << season << "\nframes: " << end - begin
                                                    << "\nprojection: none\nzone: 0\nhemisphere: none\n";
}

}  // namespace test
}  // namespace seqmatchnet
