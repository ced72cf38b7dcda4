//! The marker's colour table gives OpenCV's HSV threshold mask, pixel for
//! pixel: on every one of the 2^24 colours (laid out 4099 pixels to a row,
//! so OpenCV's vector loops meet them at every position and in their
//! row-end tails), on rendered frames and on noise, for the default range,
//! a wrapping hue range and a narrow one.

use crossing_vision::colour_table::{threshold_hsv, ColourTable, HsvRange, HsvScratch};
use crossing_vision::*;
use opencv::core::{Mat, Scalar, CV_8UC3};
use opencv::prelude::*;

const RANGES: [HsvRange; 3] = [
    HsvRange {
        low: [135, 90, 50],
        high: [165, 255, 255],
    },
    HsvRange {
        low: [170, 60, 40],
        high: [8, 255, 230],
    },
    HsvRange {
        low: [60, 200, 200],
        high: [60, 201, 255],
    },
];

fn opencv_mask(range: HsvRange, frame: &Mat) -> Mat {
    let mut mask = Mat::default();
    threshold_hsv(range, frame, &mut HsvScratch::default(), &mut mask).unwrap();
    mask
}

fn table_mask(table: &ColourTable, frame: &Mat) -> Mat {
    let mut mask = Mat::default();
    table.mask(frame, &mut mask).unwrap();
    mask
}

fn assert_same(a: &Mat, b: &Mat, what: &str) {
    assert_eq!((a.rows(), a.cols()), (b.rows(), b.cols()), "{what}: size");
    let (pa, pb) = (a.data_bytes().unwrap(), b.data_bytes().unwrap());
    let differ = pa.iter().zip(pb).filter(|(x, y)| x != y).count();
    assert_eq!(differ, 0, "{what}: {differ} of {} pixels differ", pa.len());
    assert!(pa.iter().all(|v| *v == 0 || *v == 255), "{what}: 0 or 255");
}

fn image(rows: i32, cols: i32, mut fill: impl FnMut(usize) -> [u8; 3]) -> Mat {
    let mut m = Mat::new_rows_cols_with_default(rows, cols, CV_8UC3, Scalar::all(0.0)).unwrap();
    for (i, p) in m.data_bytes_mut().unwrap().chunks_exact_mut(3).enumerate() {
        p.copy_from_slice(&fill(i));
    }
    m
}

#[test]
fn every_colour_is_judged_as_opencv_judges_it() {
    let cols = 4099;
    let rows = (1 << 24) / cols + 1;
    let all = image(rows, cols, |i| {
        let c = i % (1 << 24);
        [(c >> 16) as u8, (c >> 8) as u8, c as u8]
    });
    for range in RANGES {
        let table = ColourTable::new(range).unwrap();
        let want = opencv_mask(range, &all);
        let inside = want
            .data_bytes()
            .unwrap()
            .iter()
            .filter(|v| **v != 0)
            .count();
        println!(
            "{range:?}: {inside} colours inside, {} rows split",
            table.split_rows()
        );
        assert!(inside > 0, "{range:?}: some colours are inside");
        assert_same(&table_mask(&table, &all), &want, &format!("{range:?}"));
    }
}

#[test]
fn rendered_frames_and_noise_give_opencvs_mask() {
    let mut frames = Vec::new();
    for (w, h) in [(640, 360), (1280, 720), (333, 217)] {
        let cfg = RenderConfig {
            camera: CameraModel::from_hfov(w, h, 120.0, 0.5),
            ..RenderConfig::default()
        };
        let mut r = Renderer::new(cfg).unwrap();
        for d in [0.8, 2.5, 6.0] {
            frames.push(r.render(&CarPose::ahead(d)).unwrap());
        }
    }
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    frames.push(image(217, 333, |_| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        [seed as u8, (seed >> 8) as u8, (seed >> 16) as u8]
    }));
    for range in RANGES {
        let table = ColourTable::new(range).unwrap();
        for (i, f) in frames.iter().enumerate() {
            assert_same(
                &table_mask(&table, f),
                &opencv_mask(range, f),
                &format!("{range:?} frame {i}"),
            );
        }
    }
    // The default marker range finds the rendered car.
    let table = ColourTable::new(RANGES[0]).unwrap();
    let m = table_mask(&table, &frames[1]);
    assert!(m.data_bytes().unwrap().contains(&255));
}
