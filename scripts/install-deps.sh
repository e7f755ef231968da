#!/usr/bin/env bash
# Installs the system packages seqmatchnet needs (Debian 12), only those that are missing.
set -euo pipefail

packages=(
  g++ cmake ninja-build pkg-config
  libtorch-dev libopenblas0          # LibTorch 1.13 (CPU); OpenBLAS: the reference BLAS is ~50x slower
  libdnnl-dev                        # oneDNN's headers (LibTorch links its library): bf16 products with float32 results
  libgloo-dev libgoogle-glog-dev     # c10d's Gloo headers (data-parallel training); glog, c10's logger
  libeigen3-dev libhdf5-dev libyaml-cpp-dev libspdlog-dev libfmt-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev
  libmatio-dev                       # the authors' .db struct files (MATLAB 5 MAT-files)
  libplplot-dev plplot-driver-cairo  # figures (PNG and SVG through the cairo driver)
  libfaiss-dev                       # shortlist mode: top-K candidates from single-frame descriptors
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev  # images and videos in
  libssl-dev                         # libcrypto's SHA-256: checkpoint checksums, input file hashes
  libgeographiclib-dev libpugixml-dev libexiv2-dev  # routes from a camera log: lat/lon to UTM, GPX, EXIF GPS
  librosbag-storage-dev libsensor-msgs-dev libroscpp-core-dev  # routes from a ROS 1 bag: image and NavSatFix topics
  libroscpp-dev libgeometry-msgs-dev python3-gencpp ros-std-msgs  # the ROS 1 node (seqmatchnet ros) and its message
  ros-core                           # roscore, rostopic and rosbag play: the ROS node's tests against a real master
  zlib1g-dev                         # CRC-32 of the zip entries of checkpoints and exports
  python3-torch python3-numpy        # only for the test that loads an export with torch.jit.load
  python3-scipy                      # only for the test that reads a written .db file with scipy.io.loadmat
  python3-rosbag python3-sensor-msgs # only for scripts/nordland-to-bag.py (the camera-log walkthrough's bag)
  chromium                           # only for the test that renders report.html in a real browser
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "Installing: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
