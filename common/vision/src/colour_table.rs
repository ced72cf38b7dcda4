//! The marker's colour test as a table over every BGR colour: OpenCV's HSV
//! threshold ([`threshold_hsv`]) run once on all 2^24 colours when the
//! detector is made, so a frame's mask is one lookup per pixel instead of a
//! colour conversion and a range test over the frame.
//!
//! The table is built from the threshold itself, so its mask is the
//! threshold's, pixel for pixel (`tests/vision_colour_table.rs` compares
//! the two on every colour, on rendered frames and on noise). Per blue and
//! green it holds the reds in the range as one run (256 KiB in all, which
//! stays in the second-level cache), or, for a pair whose reds are not one
//! run, their bits (no range tried has such a pair).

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

/// Entries of the summary: one per blue and green.
const RUNS: usize = 1 << 16;

/// A summary entry whose reds are not one run; the low bits index
/// [`ColourTable`]'s `split` rows.
const SPLIT: u32 = 1 << 31;

/// Per blue and green, the reds in the range: the run `[start, start +
/// len)` (`start` in bits 0-7, `len`, 0 to 256, from bit 8), or [`SPLIT`]
/// and the index of their bits in `split`.
pub struct ColourTable {
    runs: Box<[u32; RUNS]>,
    split: Vec<[u64; 4]>,
}

/// The summary entry of one blue and green from its 256 reds' mask bytes
/// (non-zero: inside); a row that is not one run goes to `split`.
fn summarise(reds: &[u8], split: &mut Vec<[u64; 4]>) -> u32 {
    let inside = |r: usize| reds[r] != 0;
    let count = (0..256).filter(|&r| inside(r)).count();
    let Some(first) = (0..256).find(|&r| inside(r)) else {
        return 0;
    };
    if (first..first + count).all(|r| r < 256 && inside(r)) {
        return first as u32 | ((count as u32) << 8);
    }
    let mut bits = [0u64; 4];
    for r in (0..256).filter(|&r| inside(r)) {
        bits[r / 64] |= 1 << (r % 64);
    }
    split.push(bits);
    SPLIT | (split.len() - 1) as u32
}

impl ColourTable {
    /// The table of `range`, from [`threshold_hsv`] on one 256x256 image of
    /// colours per blue value (green by row, red by column).
    pub fn new(range: HsvRange) -> Result<Self> {
        let mut runs: Box<[u32; RUNS]> = vec![0u32; RUNS]
            .into_boxed_slice()
            .try_into()
            .map_err(|_| anyhow::anyhow!("colour table size"))?;
        let mut split = Vec::new();
        let mut colours = Mat::new_rows_cols_with_default(256, 256, CV_8UC3, Scalar::all(0.0))?;
        let (mut scratch, mut mask) = (HsvScratch::default(), Mat::default());
        for (b, entries) in runs.chunks_exact_mut(256).enumerate() {
            let px = colours.data_bytes_mut().context("colour image")?;
            for (i, p) in px.chunks_exact_mut(3).enumerate() {
                p.copy_from_slice(&[b as u8, (i >> 8) as u8, i as u8]);
            }
            threshold_hsv(range, &colours, &mut scratch, &mut mask)?;
            let rows = mask.data_bytes().context("colour mask")?.chunks_exact(256);
            for (entry, reds) in entries.iter_mut().zip(rows) {
                *entry = summarise(reds, &mut split);
            }
        }
        Ok(ColourTable { runs, split })
    }

    /// How many blue-and-green pairs have reds that are not one run.
    pub fn split_rows(&self) -> usize {
        self.split.len()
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
                let bits = &self.split[(e & !SPLIT) as usize];
                (bits[usize::from(r >> 6)] >> (r & 63)) & 1 == 1
            };
            *m = if inside { 255 } else { 0 };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reds(inside: impl IntoIterator<Item = usize>) -> Vec<u8> {
        let mut row = vec![0u8; 256];
        for r in inside {
            row[r] = 255;
        }
        row
    }

    #[test]
    fn a_row_of_reds_is_one_run_or_split() {
        let mut split = Vec::new();
        assert_eq!(summarise(&reds([]), &mut split), 0);
        assert_eq!(summarise(&reds(0..256), &mut split), 256 << 8);
        assert_eq!(summarise(&reds(60..70), &mut split), 60 | (10 << 8));
        assert_eq!(summarise(&reds([255]), &mut split), 255 | (1 << 8));
        assert!(split.is_empty());
        assert_eq!(summarise(&reds([3, 5]), &mut split), SPLIT);
        assert_eq!(
            summarise(&reds((0..10).chain(250..256)), &mut split),
            SPLIT | 1
        );
        assert_eq!(split[0], [(1 << 3) | (1 << 5), 0, 0, 0]);
    }

    /// A split row is answered by its bits, a run by the summary.
    #[test]
    fn split_rows_are_read_from_their_bits() {
        let (b, g) = (7u8, 9u8);
        let mut runs: Box<[u32; RUNS]> = vec![0u32; RUNS].into_boxed_slice().try_into().unwrap();
        let mut split = Vec::new();
        let at = |b: u8, g: u8| (usize::from(b) << 8) | usize::from(g);
        runs[at(b, g)] = summarise(&reds([3, 5, 200]), &mut split);
        runs[at(b, 10)] = summarise(&reds(100..120), &mut split);
        let table = ColourTable { runs, split };
        assert_eq!(table.split_rows(), 1);
        let mut frame = Mat::new_rows_cols_with_default(2, 256, CV_8UC3, Scalar::all(0.0)).unwrap();
        for (k, p) in frame
            .data_bytes_mut()
            .unwrap()
            .chunks_exact_mut(3)
            .enumerate()
        {
            p.copy_from_slice(&[b, if k < 256 { g } else { 10 }, (k % 256) as u8]);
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
