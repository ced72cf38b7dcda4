#!/usr/bin/env bash
# Installs the system packages the build and the tests need (Debian 12;
# cmake builds Cyclone DDS inside zenoh-plugin-ros2dds's cyclors).
# Idempotent; skips apt when everything is already there.
set -euo pipefail
pkgs=(libopencv-dev libturbojpeg0-dev clang libclang-dev cmake pkg-config nftables iproute2 iptables fonts-dejavu-core python3-pip systemd zstd)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
# The YOLO tests build their ONNX files with the `onnx` package (PyPI).
if ! python3 -c "import onnx, numpy" 2>/dev/null; then
  python3 -m pip install -q onnx numpy 2>/dev/null \
    || python3 -m pip install -q --break-system-packages onnx numpy \
    || echo "setup: pip install onnx failed; the ONNX tests will say so"
fi
# The ROS 2 tests: rosbags (CDR, rosbag2 MCAP/sqlite3 writer, type hashes),
# mcap (reads the MCAP the project writes), eclipse-zenoh (the robot stand-in).
if ! python3 -c "import rosbags, mcap, zenoh" 2>/dev/null; then
  python3 -m pip install -q rosbags mcap eclipse-zenoh 2>/dev/null \
    || python3 -m pip install -q --break-system-packages rosbags mcap eclipse-zenoh \
    || echo "setup: pip install rosbags mcap eclipse-zenoh failed; the ROS 2 tests will say so"
fi
# The bag reader tests (tests/tests/bags.rs): zstandard and lz4, the
# compressors of the mcap package's writer and of rosbags' compressed bags.
if ! python3 -c "import zstandard, lz4" 2>/dev/null; then
  python3 -m pip install -q zstandard lz4 2>/dev/null \
    || python3 -m pip install -q --break-system-packages zstandard lz4 \
    || echo "setup: pip install zstandard lz4 failed; the bag tests will say so"
fi
# The live view's MCAP check (tools/view/mcap_check.py): mcap reads the file,
# protobuf decodes the foxglove.* messages, jsonschema checks the JSON ones.
if ! python3 -c "import mcap, google.protobuf, jsonschema" 2>/dev/null; then
  python3 -m pip install -q mcap protobuf jsonschema 2>/dev/null \
    || python3 -m pip install -q --break-system-packages mcap protobuf jsonschema \
    || echo "setup: pip install mcap protobuf jsonschema failed; the live view's MCAP test will say so"
fi
# The DDS bridge test (tests/tests/dds_bridge.rs): the robot's DDS
# participants, Cyclone DDS 11.0.1 as inside zenoh-plugin-ros2dds (cyclors 0.4.0).
if ! python3 -c "import cyclonedds" 2>/dev/null; then
  python3 -m pip install -q cyclonedds==11.0.1 2>/dev/null \
    || python3 -m pip install -q --break-system-packages cyclonedds==11.0.1 \
    || echo "setup: pip install cyclonedds failed; the DDS bridge test will say so"
fi
command -v cargo >/dev/null || { echo "setup: cargo not found: install Rust (rustup) first" >&2; exit 1; }
