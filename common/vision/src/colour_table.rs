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
//! run, their bits (no range tried has such a pair). Where the processor
//! has AVX2, eight pixels are looked up at once (one gather of their
//! runs); elsewhere, and for a pair that is not one run, one at a time.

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
        let done = self.mask_vectors(src, dst);
        self.mask_pixels(&src[3 * done..], &mut dst[done..]);
        Ok(())
    }

    /// The mask of the leading pixels of `src` (BGR) eight at a time where
    /// the processor has AVX2; how many pixels of `dst` it wrote.
    fn mask_vectors(&self, src: &[u8], dst: &mut [u8]) -> usize {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 is present (checked above).
            return unsafe { self.mask_avx2(src, dst) };
        }
        let _ = (src, dst);
        0
    }

    /// The mask of every pixel of `src` (BGR) into `dst`, one at a time.
    fn mask_pixels(&self, src: &[u8], dst: &mut [u8]) {
        let (pixels, _) = src.as_chunks::<3>();
        for (&[b, g, r], m) in pixels.iter().zip(dst.iter_mut()) {
            *m = if self.holds(b, g, r) { 255 } else { 0 };
        }
    }

    /// Whether the range holds the colour.
    fn holds(&self, b: u8, g: u8, r: u8) -> bool {
        let e = self.runs[(usize::from(b) << 8) | usize::from(g)];
        if e & SPLIT == 0 {
            u32::from(r).wrapping_sub(e & 0xff) < e >> 8
        } else {
            let bits = &self.split[(e & !SPLIT) as usize];
            (bits[usize::from(r >> 6)] >> (r & 63)) & 1 == 1
        }
    }

    /// [`Self::mask_vectors`] with AVX2: per eight pixels, one gather of
    /// their blue-and-green runs and the test of their reds against them;
    /// eight pixels one of which is in a split pair are done one at a time.
    /// Stops while 28 bytes are left, so that no load reads past `src`.
    ///
    /// # Safety
    /// The processor must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn mask_avx2(&self, src: &[u8], dst: &mut [u8]) -> usize {
        use std::arch::x86_64::*;
        // Per 128-bit lane of four pixels: the run's index (green, then
        // blue, as a little-endian u32) and the red, one u32 a pixel.
        let index = _mm256_broadcastsi128_si256(_mm_setr_epi8(
            1, 0, -1, -1, 4, 3, -1, -1, 7, 6, -1, -1, 10, 9, -1, -1,
        ));
        let red = _mm256_broadcastsi128_si256(_mm_setr_epi8(
            2, -1, -1, -1, 5, -1, -1, -1, 8, -1, -1, -1, 11, -1, -1, -1,
        ));
        let low_byte = _mm256_set1_epi32(0xff);
        let len_bits = _mm256_set1_epi32(0x1ff);
        let minus_one = _mm256_set1_epi32(-1);
        let pixels = dst.len().min(src.len() / 3);
        let mut p = 0;
        while p + 8 <= pixels && 3 * p + 28 <= src.len() {
            let at = src.as_ptr().add(3 * p);
            let lo = _mm_loadu_si128(at.cast());
            let hi = _mm_loadu_si128(at.add(12).cast());
            let bgr = _mm256_inserti128_si256::<1>(_mm256_castsi128_si256(lo), hi);
            let runs = _mm256_i32gather_epi32::<4>(
                self.runs.as_ptr().cast(),
                _mm256_shuffle_epi8(bgr, index),
            );
            if _mm256_movemask_ps(_mm256_castsi256_ps(runs)) != 0 {
                self.mask_pixels(&src[3 * p..3 * (p + 8)], &mut dst[p..p + 8]);
                p += 8;
                continue;
            }
            let from_start = _mm256_sub_epi32(
                _mm256_shuffle_epi8(bgr, red),
                _mm256_and_si256(runs, low_byte),
            );
            let len = _mm256_and_si256(_mm256_srli_epi32::<8>(runs), len_bits);
            let inside = _mm256_and_si256(
                _mm256_cmpgt_epi32(from_start, minus_one),
                _mm256_cmpgt_epi32(len, from_start),
            );
            let words = _mm256_packs_epi32(inside, inside);
            let bytes = _mm256_packs_epi16(words, words);
            let out = dst.as_mut_ptr().add(p);
            out.cast::<i32>()
                .write_unaligned(_mm256_extract_epi32::<0>(bytes));
            out.add(4)
                .cast::<i32>()
                .write_unaligned(_mm256_extract_epi32::<4>(bytes));
            p += 8;
        }
        p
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
        assert!(m.iter().all(|&v| v == 0 || v == 255));
    }

    /// The lookup eight pixels at a time gives the one-at-a-time mask on
    /// every colour, from five offsets into them (so that eight-pixel
    /// groups start at other colours and the tails left to the one-at-a-
    /// time loop differ), with split pairs among them, and on frames too
    /// short for one group.
    #[test]
    fn eight_at_a_time_is_one_at_a_time() {
        let mut split = Vec::new();
        let mut runs: Box<[u32; RUNS]> = vec![0u32; RUNS].into_boxed_slice().try_into().unwrap();
        for (i, e) in runs.iter_mut().enumerate() {
            let (start, len) = (i % 251, (i * 7) % 257);
            *e = if i % 97 == 0 {
                summarise(&reds([i % 256, (i + 9) % 256]), &mut split)
            } else {
                (start | (len.min(256) << 8)) as u32
            };
        }
        let table = ColourTable { runs, split };
        let colours: Vec<u8> = (0..1u32 << 24)
            .flat_map(|c| [(c >> 16) as u8, (c >> 8) as u8, c as u8])
            .collect();
        for skip in [0usize, 1, 5, 7, 9] {
            let src = &colours[3 * skip..];
            let mut fast = vec![7u8; src.len() / 3];
            let mut slow = vec![7u8; src.len() / 3];
            let done = table.mask_vectors(src, &mut fast);
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                assert!(
                    done + 16 > fast.len(),
                    "skip {skip}: {done} pixels vectorised"
                );
            }
            table.mask_pixels(&src[3 * done..], &mut fast[done..]);
            table.mask_pixels(src, &mut slow);
            assert!(fast == slow, "skip {skip}: the two lookups differ");
            assert!(slow.contains(&255) && slow.contains(&0));
        }
        for len in 0..12 {
            let src = &colours[3 * 5000..3 * (5000 + len)];
            let (mut fast, mut slow) = (vec![7u8; len], vec![7u8; len]);
            let done = table.mask_vectors(src, &mut fast);
            table.mask_pixels(&src[3 * done..], &mut fast[done..]);
            table.mask_pixels(src, &mut slow);
            assert_eq!(fast, slow, "{len} pixels");
        }
    }
}
