//! Vision: camera frames to distance estimates with OpenCV (frame sources, detectors, triangle-similarity distance, renderer).
