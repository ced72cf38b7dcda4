//! Rendered frames through the classical detector: distances, video and JPEG
//! round trips, frame sources, the pipeline, and the filter robustness table.

use std::path::PathBuf;
use std::time::Duration;

use crossing_core::{Meters, TimeNs};
use crossing_vision::frame_source::ImageDirSource;
use crossing_vision::render::ROBOMASTER_SIZE_M;
use crossing_vision::*;
use opencv::prelude::*;

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vision-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// 0.7 m to 5.0 m every 0.1 m.
fn sweep() -> Vec<f64> {
    (7..=50).map(|i| f64::from(i) / 10.0).collect()
}

#[test]
fn renderer_focal_length_follows_the_field_of_view() {
    let cam = CameraModel::default();
    assert!((cam.fx - 640.0 / 60f64.to_radians().tan()).abs() < 1e-9);
    assert!((cam.fx - 369.5).abs() < 0.1, "{}", cam.fx);
    let p = cam.distance_params();
    assert_eq!(p.object_width_m, ROBOMASTER_SIZE_M.1);
    assert_eq!(p.focal_px, cam.fx);
}

#[test]
fn marker_distance_within_5_percent_from_0_7_to_5_m() {
    let mut r = Renderer::new(RenderConfig::default()).unwrap();
    let params = r.distance_params();
    let mut det = MarkerDetector::new(MarkerConfig::default()).unwrap();
    let mut worst = (0.0, 0.0);
    for d in sweep() {
        let frame = r.render(&CarPose::ahead(d)).unwrap();
        let expected_w = params.expected_width_px(Meters(d)).unwrap();
        assert!(expected_w > 12.0, "sweep must stay above 12 px");
        let dets = det.detect(&frame).unwrap();
        assert_eq!(dets.len(), 1, "car not detected at {d} m");
        let est = params.distance(dets[0].bbox.w).unwrap().0;
        let rel = (est - d).abs() / d;
        if rel > worst.1 {
            worst = (d, rel);
        }
        assert!(
            rel < 0.05,
            "at {d} m: box {:?} (expected width {expected_w:.2} px) gives {est:.3} m ({:.1} %)",
            dets[0].bbox,
            rel * 100.0
        );
        assert!(dets[0].confidence > 0.5, "{:?}", dets[0]);
    }
    println!(
        "worst relative error {:.2} % at {} m",
        worst.1 * 100.0,
        worst.0
    );
}

#[test]
fn marker_distance_with_lateral_offset() {
    let mut r = Renderer::new(RenderConfig::default()).unwrap();
    let params = r.distance_params();
    let mut det = MarkerDetector::new(MarkerConfig::default()).unwrap();
    for (d, lat) in [(1.0, 0.6), (2.0, -0.9), (3.5, 1.2)] {
        let frame = r
            .render(&CarPose {
                distance: Meters(d),
                lateral_m: lat,
            })
            .unwrap();
        let dets = det.detect(&frame).unwrap();
        assert_eq!(dets.len(), 1, "not detected at {d} m, {lat} m aside");
        let est = params.distance(dets[0].bbox.w).unwrap().0;
        assert!((est - d).abs() / d < 0.05, "{d} m, {lat} m aside: {est}");
        // The box is where the projection puts the car's centre.
        let cam = r.config().camera;
        let (u, _) = cam.project(lat, 0.0, d).unwrap();
        let cx = dets[0].bbox.x + dets[0].bbox.w / 2.0;
        assert!((cx - u).abs() < 1.0, "centre {cx} vs {u}");
    }
}

#[test]
fn no_car_no_detection() {
    let r = Renderer::new(RenderConfig::default()).unwrap();
    // Far outside the field of view.
    let frame = r
        .render_clean(&CarPose {
            distance: Meters(2.0),
            lateral_m: 50.0,
        })
        .unwrap();
    let mut det = MarkerDetector::new(MarkerConfig::default()).unwrap();
    assert!(det.detect(&frame).unwrap().is_empty());
    // Bad input is an error, not a panic.
    assert!(det.detect(&opencv::core::Mat::default()).is_err());
    assert!(r.render_clean(&CarPose::ahead(-1.0)).is_err());
    assert!(r.render_clean(&CarPose::ahead(f64::NAN)).is_err());
}

#[test]
fn focal_fit_on_rendered_widths_recovers_the_renderer_focal_length() {
    let mut r = Renderer::new(RenderConfig::default()).unwrap();
    let mut det = MarkerDetector::new(MarkerConfig::default()).unwrap();
    let pairs: Vec<(f64, f64)> = sweep()
        .into_iter()
        .step_by(4)
        .map(|d| {
            let f = r.render(&CarPose::ahead(d)).unwrap();
            (det.detect(&f).unwrap()[0].bbox.w, d)
        })
        .collect();
    let fit = fit_focal_length(&pairs, 0.24).unwrap();
    let fx = r.config().camera.fx;
    println!("fit {fit:?} vs fx {fx}");
    assert!((fit.focal_px - fx).abs() / fx < 0.01, "{fit:?} vs {fx}");
    assert!(fit.rms_residual_m < 0.05);
}

/// Render the sweep, write it to a video and to in-memory JPEGs, and run
/// both through the pipeline.
#[test]
fn video_file_and_in_memory_jpeg_give_the_same_estimates() {
    let dir = tmp_dir("video");
    let mut r = Renderer::new(RenderConfig::default()).unwrap();
    let params = r.distance_params();
    let distances = sweep();
    let cam = r.config().camera;
    let mut sink = VideoSink::create(dir.join("sweep.mp4"), cam.width, cam.height, 30.0).unwrap();
    println!(
        "video format: {:?} at {}",
        sink.format(),
        sink.path().display()
    );
    assert_eq!(
        sink.format(),
        VideoFormat::Mp4v,
        "this OpenCV build should write MP4 (mp4v)"
    );
    let mut encoded = Vec::new();
    let start = TimeNs(1_000_000_000);
    for (i, d) in distances.iter().enumerate() {
        let f = r.render(&CarPose::ahead(*d)).unwrap();
        sink.write(&f).unwrap();
        let t = TimeNs(start.0 + (i as f64 * 1e9 / 30.0).round() as i64);
        encoded.push(EncodedFrame::encode(&f, t).unwrap());
    }
    let path = sink.finish().unwrap();

    let marker =
        || -> Box<dyn Detector> { Box::new(MarkerDetector::new(MarkerConfig::default()).unwrap()) };
    let run = |mut p: VisionPipeline| -> Vec<Estimate> {
        let mut out = Vec::new();
        loop {
            match p.next_estimate().unwrap() {
                Step::Estimate(e) => out.push(e),
                Step::End => break,
                Step::Stalled { .. } => panic!("file sources never stall"),
            }
        }
        out
    };
    let video = run(VisionPipeline::new(
        Box::new(frame_source::VideoFileSource::open(&path, start, 30.0).unwrap()),
        marker(),
        params,
    ));
    let jpeg = run(VisionPipeline::new(
        Box::new(EncodedFrameSource::from_frames(encoded)),
        marker(),
        params,
    ));
    assert_eq!(video.len(), distances.len());
    assert_eq!(jpeg.len(), distances.len());
    let mut worst = 0.0f64;
    let mut sum_rel = 0.0;
    for ((v, j), d) in video.iter().zip(&jpeg).zip(&distances) {
        // Same stamps: the file's are index / fps from the same start.
        assert!(
            (v.capture_time.0 - j.capture_time.0).abs() <= 1,
            "{v:?} {j:?}"
        );
        let (dv, dj) = (v.distance.unwrap().0, j.distance.unwrap().0);
        let (wv, wj) = (v.detection.unwrap().bbox.w, j.detection.unwrap().bbox.w);
        // Both codecs store colour at half resolution (4:2:0) in 8x8-sample
        // blocks, and the marker is found by its colour: each edge of the
        // colour profile can move by up to about half a chroma sample, i.e.
        // one image pixel, depending on where it falls on the block grid.
        // So the widths may differ by up to 2 px (one per edge), which at the
        // far end (18 px) is 11 %, while on average they agree far better.
        assert!(
            (wv - wj).abs() <= 2.0,
            "at {d} m: video {wv:.2} px vs jpeg {wj:.2} px"
        );
        let rel = (dv - dj).abs() / dj;
        worst = worst.max(rel);
        sum_rel += rel;
        assert!((dv - d).abs() / d < 0.05, "video at {d} m: {dv}");
        assert!((dj - d).abs() / d < 0.05, "jpeg at {d} m: {dj}");
        assert!(v.timings.total >= v.timings.detect);
    }
    let mean_rel = sum_rel / distances.len() as f64;
    println!(
        "video vs jpeg: mean difference {:.2} %, worst {:.2} %",
        mean_rel * 100.0,
        worst * 100.0
    );
    assert!(mean_rel < 0.01, "mean video/jpeg difference {mean_rel}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn image_directory_is_read_in_name_order_with_stamps() {
    let dir = tmp_dir("images");
    let r = Renderer::new(RenderConfig::default()).unwrap();
    let ds = [3.0, 1.0, 2.0];
    for (i, d) in ds.iter().enumerate() {
        let f = r.render_clean(&CarPose::ahead(*d)).unwrap();
        let p = dir.join(format!("frame_{i:03}.png"));
        opencv::imgcodecs::imwrite(p.to_str().unwrap(), &f, &opencv::core::Vector::new()).unwrap();
    }
    std::fs::write(dir.join("notes.txt"), "not an image").unwrap();
    let src = ImageDirSource::open(&dir, TimeNs(0), 10.0).unwrap();
    assert_eq!(src.remaining(), 3);
    let mut p = VisionPipeline::new(
        Box::new(src),
        Box::new(MarkerDetector::new(MarkerConfig::default()).unwrap()),
        r.distance_params(),
    );
    for (i, d) in ds.iter().enumerate() {
        let Step::Estimate(e) = p.next_estimate().unwrap() else {
            panic!("expected a frame")
        };
        assert_eq!(e.capture_time, TimeNs(i as i64 * 100_000_000));
        assert!((e.distance.unwrap().0 - d).abs() / d < 0.05);
    }
    assert_eq!(p.next_estimate().unwrap(), Step::End);
    // A broken image in the directory is an error naming the file.
    std::fs::write(dir.join("frame_999.jpg"), b"garbage").unwrap();
    let mut src = ImageDirSource::open(&dir, TimeNs(0), 10.0).unwrap();
    for _ in 0..3 {
        assert!(matches!(src.next_frame().unwrap(), FrameResult::Frame(_)));
    }
    let e = src.next_frame().unwrap_err();
    assert!(format!("{e:#}").contains("frame_999.jpg"), "{e:#}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn channel_source_stalls_then_ends() {
    let (tx, mut src) = EncodedFrameSource::channel(Duration::from_millis(20));
    assert!(matches!(
        src.next_frame().unwrap(),
        FrameResult::Stalled { waited } if waited >= Duration::from_millis(15)
    ));
    let r = Renderer::new(RenderConfig::default()).unwrap();
    let f = r.render_clean(&CarPose::ahead(2.0)).unwrap();
    tx.send(EncodedFrame::encode(&f, TimeNs(42)).unwrap())
        .unwrap();
    match src.next_frame().unwrap() {
        FrameResult::Frame(fr) => {
            assert_eq!(fr.capture_time, TimeNs(42));
            assert_eq!((fr.image.cols(), fr.image.rows()), (1280, 720));
        }
        other => panic!("{other:?}"),
    }
    tx.send(EncodedFrame {
        capture_time: TimeNs(43),
        jpeg: vec![1, 2, 3],
    })
    .unwrap();
    assert!(
        src.next_frame().is_err(),
        "garbage payload must be an error"
    );
    drop(tx);
    assert!(matches!(src.next_frame().unwrap(), FrameResult::End));
    assert!(decode_jpeg(&[]).is_err());
    assert!(encode_jpeg(&opencv::core::Mat::default()).is_err());
}

#[test]
fn missing_files_are_clear_errors() {
    let e = frame_source::VideoFileSource::open("/nonexistent/x.mp4", TimeNs(0), 30.0)
        .err()
        .unwrap();
    assert!(format!("{e:#}").contains("does not exist"));
    assert!(ImageDirSource::open("/nonexistent-dir", TimeNs(0), 30.0).is_err());
    let cfg: VisionConfig = toml::from_str(
        "[source]\nkind = \"video\"\npath = \"/nonexistent/x.mp4\"\n[distance]\nfocal_px = 369.5\n",
    )
    .unwrap();
    assert_eq!(cfg.distance.focal_px, 369.5);
    assert_eq!(cfg.distance.object_width_m, 0.24);
    assert!(VisionPipeline::from_config(&cfg, TimeNs(0)).is_err());
}

#[test]
fn robustness_table_under_filters() {
    let distances: Vec<f64> = (7..=50).step_by(3).map(|i| f64::from(i) / 10.0).collect();
    let cfg = RenderConfig::default();
    let params = cfg.camera.distance_params();
    let mut det = MarkerDetector::new(MarkerConfig::default()).unwrap();
    let rows = robustness_table(cfg, &mut det, params, &distances, &Filter::all()).unwrap();
    println!("{}", robustness_markdown(&rows));
    assert_eq!(rows.len(), 13);
    let none = &rows[0];
    assert_eq!(none.filter, Filter::NONE);
    assert_eq!(none.detected, none.frames, "unfiltered frames all detected");
    assert!(none.max_rel_error < 0.05, "{none:?}");
    for r in &rows {
        // Degradation may cost detections, but never a silently wrong distance.
        assert_eq!(
            r.gross_errors,
            0,
            "{} reported a distance off by > 50 %",
            r.filter.name()
        );
        // Light fog, rain and brightness must not break the detector.
        if r.filter.level == 1 && r.filter.kind != FilterKind::Darkness {
            assert!(r.detection_rate() >= 0.9, "{r:?}");
        }
    }
}

/// A 1280x720 JPEG decoded at half size (`with_reduction(Some(640), ..)`): the
/// detector sees 640x360 pixels, the box comes back in the frame's own
/// pixels, and the distance stays within 3 % of the full decode's at every
/// distance; a frame no wider than the minimum is decoded whole.
#[test]
fn a_reduced_decode_keeps_boxes_in_frame_pixels_and_distances_close() {
    let mut r = Renderer::new(RenderConfig::default()).unwrap();
    let params = r.config().camera.distance_params();
    let distances = [0.8, 1.5, 2.5, 3.5, 4.5];
    let encoded: Vec<EncodedFrame> = distances
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let f = r.render(&CarPose::ahead(*d)).unwrap();
            EncodedFrame::encode(&f, TimeNs(i as i64)).unwrap()
        })
        .collect();
    let mut full_src = EncodedFrameSource::from_frames(encoded.clone());
    let mut half_src =
        EncodedFrameSource::from_frames(encoded).with_reduction(Some(640), Reduction::Eighth);
    let mut marker = MarkerDetector::new(MarkerConfig::default()).unwrap();
    for d in distances {
        let (FrameResult::Frame(full), FrameResult::Frame(half)) = (
            full_src.next_frame().unwrap(),
            half_src.next_frame().unwrap(),
        ) else {
            panic!("both sources have a frame at {d} m");
        };
        assert_eq!((full.image.cols(), full.reduction), (1280, Reduction::Full));
        assert_eq!((half.image.cols(), half.image.rows()), (640, 360));
        assert_eq!(half.reduction, Reduction::Half);
        let ef = estimate_frame(&mut marker, &params, &full).unwrap();
        let eh = estimate_frame(&mut marker, &params, &half).unwrap();
        let (bf, bh) = (ef.detection.unwrap().bbox, eh.detection.unwrap().bbox);
        assert!(
            (bf.x - bh.x).abs() <= 3.0 && (bf.w - bh.w).abs() <= 3.0,
            "{d} m: {bf:?} {bh:?}"
        );
        let (df, dh) = (ef.distance.unwrap().0, eh.distance.unwrap().0);
        assert!(
            (dh / df - 1.0).abs() < 0.03,
            "{d} m: full {df} m, half {dh} m"
        );
        half_src.recycle(half.image);
    }
    assert_eq!(Reduction::keeping_width(640, 640), Reduction::Full);
    assert_eq!(Reduction::keeping_width(1280, 640), Reduction::Half);
    assert_eq!(Reduction::keeping_width(2560, 640), Reduction::Quarter);
    assert_eq!(Reduction::keeping_width(1280, 641), Reduction::Full);
}

/// However small `detect_width` asks, a frame is never decoded so small
/// that the smallest trusted box would fall below the detector's floor: a
/// car just inside the clear range of a 640x360 camera (a 17 px box,
/// `min_box_px` 16) is still found with `detect_width = 80`, which alone
/// would decode at an eighth (a 2 px box) and call the road clear.
#[test]
fn a_small_detect_width_never_hides_a_car_inside_the_clear_range() {
    use crossing_vision::camera::{open_zenoh_camera, CameraSettings};
    let camera = CameraModel::from_hfov(640, 360, 120.0, 0.5);
    let settings = CameraSettings {
        detect_width: Some(80),
        distance: Some(camera.distance_params()),
        ..CameraSettings::default()
    };
    assert_eq!(settings.min_box_px, 16.0);
    let source = crossing_core::Source::WheelchairCamera;
    assert_eq!(settings.max_reduction(source), Reduction::Half);
    // Trusting only 32 px boxes halves the clear range: a quarter is fine.
    let wide = CameraSettings {
        min_box_px: 32.0,
        ..settings.clone()
    };
    assert_eq!(wide.max_reduction(source), Reduction::Quarter);
    let mut r = Renderer::new(RenderConfig {
        camera,
        ..RenderConfig::default()
    })
    .unwrap();
    let (mut pipeline, tx) = open_zenoh_camera(&settings, source).unwrap();
    let d = 2.6;
    let frame = r.render(&CarPose::ahead(d)).unwrap();
    tx.try_send(EncodedFrame::encode(&frame, TimeNs(1)).unwrap())
        .unwrap();
    drop(tx);
    let Step::Estimate(e) = pipeline.next_estimate().unwrap() else {
        panic!("the frame gives an estimate");
    };
    let det = e.detection.expect("the car 2.6 m away is found");
    let got = e.distance.unwrap().0;
    println!("detect_width 80: box {:.1} px, {got:.3} m", det.bbox.w);
    assert!((got / d - 1.0).abs() < 0.05, "{got} m for {d} m");
    assert_eq!(Reduction::keeping_box(16.0, 8.0), Reduction::Half);
    assert_eq!(Reduction::keeping_box(32.0, 8.0), Reduction::Quarter);
    assert_eq!(Reduction::keeping_box(7.0, 8.0), Reduction::Full);
}
