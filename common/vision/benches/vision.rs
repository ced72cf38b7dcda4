//! Frames per second of the detectors at 1280x720 on one OpenCV thread:
//! the classical marker detector on a rendered frame, and the YOLO path
//! (letterbox, dnn forward, decode, NMS) on the generated YOLOv8-layout
//! ONNX fixture (a trivial graph: this measures the pipeline around the
//! network, not a real network's inference); and at 640x360 the camera
//! node's decode and detection, with the detector's colour test both ways.
//! Criterion reports time per frame; frames/s = 1 / that.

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
    robots_stream(c);
}

/// The camera node's two stages at the robots' own stream (640x360): the
/// decode into a reused image, the marker detector, and the detector's
/// colour test as OpenCV's HSV threshold and as the table lookup it uses.
fn robots_stream(c: &mut Criterion) {
    use crossing_vision::colour_table::{threshold_hsv, ColourTable, HsvRange, HsvScratch};
    let cfg = RenderConfig {
        camera: CameraModel::from_hfov(640, 360, 120.0, 0.5),
        ..RenderConfig::default()
    };
    let frame = Renderer::new(cfg)
        .expect("renderer")
        .render(&CarPose::ahead(2.5))
        .expect("frame");
    let jpeg = encode_jpeg(&frame).expect("encode");
    let mut g = c.benchmark_group("vision_640x360_1thread");
    g.throughput(Throughput::Elements(1));
    let (mut decoder, mut image) = (
        JpegDecoder::new().expect("decoder"),
        opencv::core::Mat::default(),
    );
    g.bench_function("jpeg_decode_into", |b| {
        b.iter(|| {
            decode_jpeg_into(&mut decoder, &jpeg, Reduction::Full, &mut image).expect("decode")
        })
    });
    let mut marker = MarkerDetector::new(MarkerConfig::default()).expect("marker");
    g.bench_function("marker_detect", |b| {
        b.iter(|| marker.detect(&frame).expect("detect"))
    });
    let m = MarkerConfig::default();
    let range = HsvRange {
        low: m.hsv_low,
        high: m.hsv_high,
    };
    let (mut scratch, mut mask) = (HsvScratch::default(), opencv::core::Mat::default());
    g.bench_function("colour_mask_opencv_hsv", |b| {
        b.iter(|| threshold_hsv(range, &frame, &mut scratch, &mut mask).expect("threshold"))
    });
    let table = ColourTable::new(range).expect("table");
    g.bench_function("colour_mask_table", |b| {
        b.iter(|| table.mask(&frame, &mut mask).expect("mask"))
    });
    g.finish();
}

criterion_group!(benches, detectors);
criterion_main!(benches);
