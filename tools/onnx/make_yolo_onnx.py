#!/usr/bin/env python3
"""Write tiny ONNX "YOLO" graphs in the two output layouts the vision module
decodes, plus one file with a layout it must reject.

These are test fixtures, not detectors: each graph takes the usual
1x3x640x640 input and outputs a fixed tensor holding a few known boxes
(the input only passes through a global average pool multiplied by zero
weights, so OpenCV really runs the graph). No weights are downloaded.

    pip install onnx        # the only dependency
    python3 tools/onnx/make_yolo_onnx.py --out DIR

Files written to DIR:
  yolov5_layout.onnx  output [1, 100, 85]  (80 COCO classes, objectness)
  yolov8_layout.onnx  output [1, 5, 100]   (one class: robomaster)
  bad_layout.onnx     output [1, 3, 1, 1]  (not a detection head)

Boxes are (cx, cy, w, h) in input pixels. Both detector files contain:
  A: (320, 400, 100, 80) confidence 0.72, class 3 (v5) / 0 (v8)  <- the answer
  B: (322, 402, 100, 80) confidence 0.56, same class   (NMS removes it)
  C: (500, 160,  60, 40) confidence 0.81, same class   (above the ROI row)
and the v5 file also
  D: (100, 500,  50, 40) confidence 0.81, class 0 person (class filter)
Exit status 3 when the onnx package is missing.
"""

import argparse
import os
import sys

try:
    import onnx
    from onnx import TensorProto, helper, numpy_helper
    import numpy as np
except ImportError as e:  # pragma: no cover
    sys.stderr.write(f"make_yolo_onnx.py needs the onnx package (pip install onnx): {e}\n")
    sys.exit(3)

N = 100  # candidate boxes


def v5_tensor():
    t = np.zeros((N, 85), dtype=np.float32)
    # cx, cy, w, h, objectness, 80 class scores
    t[0, :5] = [320, 400, 100, 80, 0.9]
    t[0, 5 + 3] = 0.8  # 0.72
    t[1, :5] = [322, 402, 100, 80, 0.8]
    t[1, 5 + 3] = 0.7  # 0.56
    t[2, :5] = [500, 160, 60, 40, 0.9]
    t[2, 5 + 3] = 0.9  # 0.81
    t[3, :5] = [100, 500, 50, 40, 0.9]
    t[3, 5 + 0] = 0.9  # person 0.81
    return t.reshape(1, N, 85)


def v8_tensor():
    t = np.zeros((5, N), dtype=np.float32)
    # rows: cx, cy, w, h, robomaster score
    t[:, 0] = [320, 400, 100, 80, 0.72]
    t[:, 1] = [322, 402, 100, 80, 0.56]
    t[:, 2] = [500, 160, 60, 40, 0.81]
    return t.reshape(1, 5, N)


def fixed_output_graph(name, out):
    """images -> GlobalAveragePool -> Flatten -> MatMul(zero weights) -> Add(out) -> Reshape."""
    k = int(np.prod(out.shape))
    inits = [
        numpy_helper.from_array(np.zeros((3, k), dtype=np.float32), "W"),
        numpy_helper.from_array(out.reshape(1, k).astype(np.float32), "B"),
        numpy_helper.from_array(np.array(out.shape, dtype=np.int64), "shape"),
    ]
    nodes = [
        helper.make_node("GlobalAveragePool", ["images"], ["pooled"]),
        helper.make_node("Flatten", ["pooled"], ["flat"], axis=1),
        helper.make_node("MatMul", ["flat", "W"], ["prod"]),
        helper.make_node("Add", ["prod", "B"], ["dense"]),
        helper.make_node("Reshape", ["dense", "shape"], ["output0"]),
    ]
    graph = helper.make_graph(
        nodes,
        name,
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 640, 640])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, list(out.shape))],
        inits,
    )
    return graph


def bad_graph():
    nodes = [helper.make_node("GlobalAveragePool", ["images"], ["output0"])]
    return helper.make_graph(
        nodes,
        "bad_layout",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 640, 640])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, 3, 1, 1])],
    )


def save(graph, path):
    model = helper.make_model(graph, producer_name="crossing-tools", opset_imports=[helper.make_opsetid("", 12)])
    model.ir_version = 7  # old enough for OpenCV 4.6's importer
    onnx.checker.check_model(model)
    onnx.save(model, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="directory to write the .onnx files into")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    save(fixed_output_graph("yolov5_layout", v5_tensor()), os.path.join(args.out, "yolov5_layout.onnx"))
    save(fixed_output_graph("yolov8_layout", v8_tensor()), os.path.join(args.out, "yolov8_layout.onnx"))
    save(bad_graph(), os.path.join(args.out, "bad_layout.onnx"))
    print(f"wrote yolov5_layout.onnx, yolov8_layout.onnx, bad_layout.onnx to {args.out}")


if __name__ == "__main__":
    main()
