//! Frames per second of the detectors at 1280x720 on one OpenCV thread:
//! the classical marker detector on a rendered frame, and the YOLO path
//! (letterbox, dnn forward, decode, NMS) on the generated YOLOv8-layout
//! ONNX fixture (a trivial graph: this measures the pipeline around the
//! network, not a real network's inference). Criterion reports time per
//! frame; frames/s = 1 / that.

use std::path::Path;
use std::process::Command;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use crossing_vision::*;

fn detectors(c: &mut Criterion) {
    opencv::core::set_num_threads(1).expect("set_num_threads");
    let mut r = Renderer::new(RenderConfig::default()).expect("renderer");
    let frame = r.render(&CarPose::ahead(2.5)).expect("frame");

    let mut g = c.benchmark_group("vision_1280x720_1thread");
    g.throughput(Throughput::Elements(1));
    let mut marker = MarkerDetector::new(MarkerConfig::default()).expect("marker");
    g.bench_function("marker_detect", |b| {
        b.iter(|| marker.detect(&frame).expect("detect"))
    });
    let jpeg = encode_jpeg(&frame).expect("encode");
    g.bench_function("jpeg_decode", |b| {
        b.iter(|| decode_jpeg(&jpeg).expect("decode"))
    });

    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/onnx/make_yolo_onnx.py");
    let dir = std::env::temp_dir().join(format!("vision-bench-onnx-{}", std::process::id()));
    let ok = Command::new("python3")
        .arg(&script)
        .arg("--out")
        .arg(&dir)
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if ok {
        let mut yolo =
            YoloDetector::new(YoloConfig::new(dir.join("yolov8_layout.onnx"))).expect("yolo");
        g.bench_function("yolo_fixture_detect", |b| {
            b.iter(|| yolo.detect(&frame).expect("detect"))
        });
    } else {
        eprintln!("SKIPPED yolo bench: could not generate the ONNX fixture (pip install onnx)");
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, detectors);
criterion_main!(benches);
