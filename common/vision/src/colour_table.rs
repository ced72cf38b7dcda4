//! The marker's colour test as a table over every BGR colour: OpenCV's HSV
//! threshold ([`threshold_hsv`]) run once on all 2^24 colours when the
//! detector is made, so a frame's mask is one lookup per pixel instead of a
//! colour conversion and a range test over the frame.
//!
//! The table is built from the threshold itself, so its mask is the
//! threshold's, pixel for pixel (`tests/vision_colour_table.rs` compares
//! the two on every colour, on rendered frames and on noise). It takes
//! 2 MiB, one bit per colour, read only where a summary cannot answer: per
//! blue and green, the reds in the range as one run (256 KiB, which stays
//! in the second-level cache), or a mark that they are not one run.

use anyhow::{bail, Context, Result};
use opencv::core::{self, Mat, Scalar, CV_8UC1, CV_8UC3};
use opencv::imgproc;
use opencv::prelude::*;

/// Bounds on OpenCV's HSV scale (H 0..180, S and V 0..255); the hue range
/// wraps around 180 when `low[0] > high[0]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HsvRange {
    /// Lower bounds, inclusive.
    pub low: [u8; 3],
    /// Upper bounds, inclusive.
    pub high: [u8; 3],
}

/// Scratch images of [`threshold_hsv`].
#[derive(Default)]
pub struct HsvScratch {
    hsv: Mat,
    wrap: Mat,
    tmp: Mat,
}

/// OpenCV's threshold: `bgr` (8UC3) to HSV, then 255 in `mask` where the
/// pixel is in `range` (the two hue ranges OR-ed when it wraps), else 0.
pub fn threshold_hsv(range: HsvRange, bgr: &Mat, s: &mut HsvScratch, mask: &mut Mat) -> Result<()> {
    imgproc::cvt_color(bgr, &mut s.hsv, imgproc::COLOR_BGR2HSV, 0)?;
    let [l0, l1, l2] = range.low.map(f64::from);
    let [h0, h1, h2] = range.high.map(f64::from);
    let bounds = |h_lo: f64, h_hi: f64| {
        (
            Scalar::new(h_lo, l1, l2, 0.0),
            Scalar::new(h_hi, h1, h2, 0.0),
        )
    };
    if l0 <= h0 {
        let (lo, hi) = bounds(l0, h0);
        core::in_range(&s.hsv, &lo, &hi, mask)?;
    } else {
        let (lo, hi) = bounds(l0, 180.0);
        core::in_range(&s.hsv, &lo, &hi, &mut s.wrap)?;
        let (lo, hi) = bounds(0.0, h0);
        core::in_range(&s.hsv, &lo, &hi, &mut s.tmp)?;
        core::bitwise_or(&s.wrap, &s.tmp, mask, &core::no_array())?;
    }
    Ok(())
}

/// Words of the table: 2^24 bits.
const WORDS: usize = (1 << 24) / 64;

/// Entries of the summary: one per blue and green.
const RUNS: usize = 1 << 16;

/// A summary entry whose reds are not one run: the bit table answers.
const SPLIT: u32 = 1 << 31;

/// One bit per BGR colour: in the range or not; and per blue and green the
/// reds in the range as the run `[start, start + len)`, `start` in bits
/// 0-7 and `len` (0 to 256) from bit 8, or [`SPLIT`].
pub struct ColourTable {
    bits: Box<[u64; WORDS]>,
    runs: Box<[u32; RUNS]>,
}

/// The table index of a colour: blue, green, red, 8 bits each.
fn index(b: u8, g: u8, r: u8) -> usize {
    (usize::from(b) << 16) | (usize::from(g) << 8) | usize::from(r)
}

/// A zeroed fixed-size table on the heap.
fn zeroed<T: Copy + Default, const N: usize>() -> Result<Box<[T; N]>> {
    vec![T::default(); N]
        .into_boxed_slice()
        .try_into()
        .map_err(|_| anyhow::anyhow!("colour table size"))
}

/// The summary entry of one blue and green: its 256 reds' bits as one run,
/// or [`SPLIT`].
fn run(row: &[u64]) -> u32 {
    let set: u32 = row.iter().map(|w| w.count_ones()).sum();
    let Some(first) = (0..256).find(|r| (row[r / 64] >> (r % 64)) & 1 == 1) else {
        return 0;
    };
    let contiguous =
        (first..first + set as usize).all(|r| r < 256 && (row[r / 64] >> (r % 64)) & 1 == 1);
    if contiguous {
        first as u32 | (set << 8)
    } else {
        SPLIT
    }
}

fn bit<const N: usize>(words: &[u64; N], i: usize) -> bool {
    (words[i >> 6] >> (i & 63)) & 1 == 1
}

impl ColourTable {
    /// The table of `range`, from [`threshold_hsv`] on one 256x256 image of
    /// colours per blue value (green by row, red by column).
    pub fn new(range: HsvRange) -> Result<Self> {
        let mut bits: Box<[u64; WORDS]> = zeroed()?;
        let mut colours = Mat::new_rows_cols_with_default(256, 256, CV_8UC3, Scalar::all(0.0))?;
        let (mut scratch, mut mask) = (HsvScratch::default(), Mat::default());
        for b in 0..=255u8 {
            let px = colours.data_bytes_mut().context("colour image")?;
            for (i, p) in px.chunks_exact_mut(3).enumerate() {
                p.copy_from_slice(&[b, (i >> 8) as u8, i as u8]);
            }
            threshold_hsv(range, &colours, &mut scratch, &mut mask)?;
            let base = index(b, 0, 0);
            for (i, m) in mask.data_bytes().context("colour mask")?.iter().enumerate() {
                if *m != 0 {
                    bits[(base + i) >> 6] |= 1 << ((base + i) & 63);
                }
            }
        }
        let mut runs: Box<[u32; RUNS]> = zeroed()?;
        for (entry, row) in runs.iter_mut().zip(bits.chunks_exact(4)) {
            *entry = run(row);
        }
        Ok(ColourTable { bits, runs })
    }

    /// How many blue-and-green pairs the bit table answers (their reds are
    /// not one run).
    pub fn split_rows(&self) -> usize {
        self.runs.iter().filter(|e| **e & SPLIT != 0).count()
    }

    /// 255 in `mask` (made 8UC1, the frame's size) where `frame`'s pixel
    /// (8UC3 BGR, continuous) is in the range, else 0.
    pub fn mask(&self, frame: &Mat, mask: &mut Mat) -> Result<()> {
        if frame.typ() != CV_8UC3 || !frame.is_continuous() {
            bail!("the colour table reads continuous 8-bit BGR frames");
        }
        // SAFETY: every byte of `mask` is written below before it is read.
        unsafe { mask.create_rows_cols(frame.rows(), frame.cols(), CV_8UC1) }
            .context("sizing the mask")?;
        let src = frame.data_bytes().context("frame pixels")?;
        let dst = mask.data_bytes_mut().context("mask pixels")?;
        let (pixels, _) = src.as_chunks::<3>();
        for (&[b, g, r], m) in pixels.iter().zip(dst.iter_mut()) {
            let e = self.runs[(usize::from(b) << 8) | usize::from(g)];
            let inside = if e & SPLIT == 0 {
                u32::from(r).wrapping_sub(e & 0xff) < e >> 8
            } else {
                bit(&self.bits, index(b, g, r))
            };
            *m = if inside { 255 } else { 0 };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(reds: impl IntoIterator<Item = usize>) -> [u64; 4] {
        let mut w = [0u64; 4];
        for r in reds {
            w[r / 64] |= 1 << (r % 64);
        }
        w
    }

    #[test]
    fn a_row_of_reds_is_one_run_or_split() {
        assert_eq!(run(&row([])), 0);
        assert_eq!(run(&row(0..256)), 256 << 8);
        assert_eq!(run(&row(60..70)), 60 | (10 << 8));
        assert_eq!(run(&row([255])), 255 | (1 << 8));
        assert_eq!(run(&row([3, 5])), SPLIT);
        assert_eq!(run(&row((0..10).chain(250..256))), SPLIT);
    }

    /// A split row is answered by the bit table, a run by the summary.
    #[test]
    fn split_rows_are_read_from_the_bits() {
        let mut bits: Box<[u64; WORDS]> = zeroed().unwrap();
        let (b, g) = (7u8, 9u8);
        let i = index(b, g, 0) / 64;
        bits[i..i + 4].copy_from_slice(&row([3, 5, 200]));
        let j = index(b, 10, 0) / 64;
        bits[j..j + 4].copy_from_slice(&row(100..120));
        let mut runs: Box<[u32; RUNS]> = zeroed().unwrap();
        for (entry, row) in runs.iter_mut().zip(bits.chunks_exact(4)) {
            *entry = run(row);
        }
        let table = ColourTable { bits, runs };
        assert_eq!(table.split_rows(), 1);
        let reds: Vec<u8> = (0..=255).collect();
        let mut frame = Mat::new_rows_cols_with_default(2, 256, CV_8UC3, Scalar::all(0.0)).unwrap();
        for (k, p) in frame
            .data_bytes_mut()
            .unwrap()
            .chunks_exact_mut(3)
            .enumerate()
        {
            p.copy_from_slice(&[b, if k < 256 { g } else { 10 }, reds[k % 256]]);
        }
        let mut mask = Mat::default();
        table.mask(&frame, &mut mask).unwrap();
        let m = mask.data_bytes().unwrap();
        let inside: Vec<usize> = (0..512).filter(|k| m[*k] == 255).collect();
        let want: Vec<usize> = [3, 5, 200]
            .into_iter()
            .chain((100..120).map(|r| 256 + r))
            .collect();
        assert_eq!(inside, want);
    }
}
