//! JPEG decoding for the camera node: libjpeg-turbo's TurboJPEG API, into a
//! reused OpenCV image, at the JPEG's own DCT scaling (1/2, 1/4, 1/8).
//!
//! The pixels are those OpenCV's `imdecode` gives (same libjpeg-turbo, same
//! accurate integer DCT and fancy upsampling, BGR out; a test compares them
//! frame by frame), but without linking OpenCV's image codecs, whose
//! dependencies (GDAL, GDCM, poppler, …) were most of a camera node's
//! memory. EXIF orientation is not applied: a frame is as the sensor
//! captured it. A JPEG the decoder warns about (truncated, corrupt data) is
//! refused rather than decoded in part, since the missing part could hide
//! a car and make the frame a false clear road.
//!
//! Not here: encoding, and every other image format (see
//! [`crate::frame_source`]).

use std::ffi::{c_char, c_int, c_uchar, c_ulong, c_void, CStr};

use anyhow::{bail, Context, Result};
use opencv::core::{Mat, CV_8UC3};
use opencv::prelude::*;
use serde::{Deserialize, Serialize};

/// The smallest box (decoded pixels wide) a detector is trusted to find: a
/// frame is never decoded so small that the smallest trusted box of the
/// frame would be narrower ([`Reduction::keeping_box`]). The marker
/// detector finds boxes down to about 5 decoded pixels (its 30-pixel area
/// floor); 8 leaves a margin.
pub const MIN_DECODED_BOX_PX: f64 = 8.0;

/// How much smaller than the JPEG an image is decoded: the decoder's own
/// DCT scaling, far cheaper than decoding in full and resizing. Ordered
/// from `Full` to `Eighth`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, Serialize, Deserialize)]
pub enum Reduction {
    /// Every pixel.
    #[default]
    Full,
    /// Half the width and height.
    Half,
    /// A quarter.
    Quarter,
    /// An eighth.
    Eighth,
}

impl Reduction {
    /// Full-frame pixels per decoded pixel (1, 2, 4 or 8).
    pub fn factor(self) -> u32 {
        match self {
            Reduction::Full => 1,
            Reduction::Half => 2,
            Reduction::Quarter => 4,
            Reduction::Eighth => 8,
        }
    }

    /// The largest reduction that leaves a `width`-pixel frame at least
    /// `min_width` pixels wide (`Full` when the frame is not wider).
    pub fn keeping_width(width: u32, min_width: u32) -> Reduction {
        [Reduction::Eighth, Reduction::Quarter, Reduction::Half]
            .into_iter()
            .find(|r| width / r.factor() >= min_width.max(1))
            .unwrap_or(Reduction::Full)
    }

    /// The largest reduction that leaves a `box_px`-wide box of the frame
    /// at least `floor_px` wide once decoded (`Full` when none does).
    pub fn keeping_box(box_px: f64, floor_px: f64) -> Reduction {
        [Reduction::Eighth, Reduction::Quarter, Reduction::Half]
            .into_iter()
            .find(|r| box_px / f64::from(r.factor()) >= floor_px)
            .unwrap_or(Reduction::Full)
    }

    /// A `len`-pixel side decoded at this reduction (rounded up, as
    /// libjpeg's scaling does).
    pub fn scaled(self, len: u32) -> u32 {
        len.div_ceil(self.factor())
    }
}

type TjHandle = *mut c_void;

/// `TJPF_BGR` of turbojpeg.h: 3 bytes a pixel, blue first (OpenCV's order).
const TJPF_BGR: c_int = 1;
/// `TJFLAG_STOPONWARNING`: a warning ends the decoding as an error.
const TJFLAG_STOPONWARNING: c_int = 8192;

#[link(name = "turbojpeg")]
extern "C" {
    fn tjInitDecompress() -> TjHandle;
    fn tjDecompressHeader3(
        handle: TjHandle,
        jpeg: *const c_uchar,
        size: c_ulong,
        width: *mut c_int,
        height: *mut c_int,
        subsamp: *mut c_int,
        colorspace: *mut c_int,
    ) -> c_int;
    fn tjDecompress2(
        handle: TjHandle,
        jpeg: *const c_uchar,
        size: c_ulong,
        dst: *mut c_uchar,
        width: c_int,
        pitch: c_int,
        height: c_int,
        pixel_format: c_int,
        flags: c_int,
    ) -> c_int;
    fn tjGetErrorStr2(handle: TjHandle) -> *mut c_char;
    fn tjDestroy(handle: TjHandle) -> c_int;
}

/// A TurboJPEG decompressor, kept for the life of a frame source so that a
/// frame costs no allocation once the image size is steady.
pub struct JpegDecoder {
    handle: TjHandle,
}

// SAFETY: a TurboJPEG handle holds no thread-local state; it may move
// between threads as long as one thread uses it at a time, which `&mut
// self` on every use guarantees.
unsafe impl Send for JpegDecoder {}

impl JpegDecoder {
    /// A new decompressor.
    pub fn new() -> Result<Self> {
        // SAFETY: no arguments; a null return is checked.
        let handle = unsafe { tjInitDecompress() };
        if handle.is_null() {
            bail!("libjpeg-turbo could not create a decompressor");
        }
        Ok(JpegDecoder { handle })
    }

    /// Decodes `jpeg` into `dst` (8-bit BGR), reduced by `reduction`; a
    /// `dst` of the right size is reused. Returns the JPEG's own width and
    /// height. Check the header's limits before
    /// ([`crossing_wire::jpeg::check_jpeg`]): this decodes whatever size
    /// the JPEG says.
    pub fn decode_into(
        &mut self,
        jpeg: &[u8],
        reduction: Reduction,
        dst: &mut Mat,
    ) -> Result<(u32, u32)> {
        let (w, h) = self.header(jpeg)?;
        let (dw, dh) = (reduction.scaled(w), reduction.scaled(h));
        let (rows, cols) = (to_int(dh)?, to_int(dw)?);
        // SAFETY: `create_rows_cols` leaves the pixels uninitialised; every
        // one is written by the decoder below before `dst` is read, and on
        // failure `dst` is returned as an error, never as an image.
        unsafe { dst.create_rows_cols(rows, cols, CV_8UC3) }.context("sizing the frame image")?;
        let pixels = dst
            .data_bytes_mut()
            .context("the frame image is not continuous")?;
        // SAFETY: `pixels` holds rows * cols * 3 bytes, the pitch given;
        // `jpeg` is read within its length.
        let rc = unsafe {
            tjDecompress2(
                self.handle,
                jpeg.as_ptr(),
                jpeg.len() as c_ulong,
                pixels.as_mut_ptr(),
                cols,
                cols * 3,
                rows,
                TJPF_BGR,
                TJFLAG_STOPONWARNING,
            )
        };
        if rc != 0 {
            bail!("JPEG of {} bytes not decoded: {}", jpeg.len(), self.error());
        }
        Ok((w, h))
    }

    fn header(&mut self, jpeg: &[u8]) -> Result<(u32, u32)> {
        let (mut w, mut h, mut subsamp, mut colorspace) = (0, 0, 0, 0);
        // SAFETY: `jpeg` is read within its length; the four outputs are
        // valid for writes.
        let rc = unsafe {
            tjDecompressHeader3(
                self.handle,
                jpeg.as_ptr(),
                jpeg.len() as c_ulong,
                &mut w,
                &mut h,
                &mut subsamp,
                &mut colorspace,
            )
        };
        if rc != 0 || w <= 0 || h <= 0 {
            bail!(
                "JPEG header of {} bytes unreadable: {}",
                jpeg.len(),
                self.error()
            );
        }
        Ok((w as u32, h as u32))
    }

    fn error(&self) -> String {
        // SAFETY: the handle is live; the string is TurboJPEG's own,
        // null-terminated, valid until the next call on this handle.
        let s = unsafe { tjGetErrorStr2(self.handle) };
        if s.is_null() {
            return "unknown error".into();
        }
        // SAFETY: non-null, null-terminated (above).
        unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
    }
}

impl Drop for JpegDecoder {
    fn drop(&mut self) {
        // SAFETY: the handle came from `tjInitDecompress` and is destroyed
        // once.
        unsafe { tjDestroy(self.handle) };
    }
}

fn to_int(n: u32) -> Result<c_int> {
    c_int::try_from(n).context("JPEG dimension out of range")
}

/// Decode JPEG bytes into an 8-bit BGR image. Only JPEG, and only within
/// the frame limits: the header is checked before the decoder sees the
/// bytes ([`crossing_wire::jpeg::check_jpeg`]), so another format or a
/// decompression bomb is refused without decoding.
pub fn decode_jpeg(bytes: &[u8]) -> Result<Mat> {
    let mut m = Mat::default();
    decode_jpeg_into(&mut JpegDecoder::new()?, bytes, Reduction::Full, &mut m)?;
    Ok(m)
}

/// [`decode_jpeg`] with `decoder` into `dst`, reduced by `reduction`: a
/// `dst` of the right size is reused (no allocation), and the bytes are
/// read in place (no copy). Returns the JPEG's own width and height.
pub fn decode_jpeg_into(
    decoder: &mut JpegDecoder,
    bytes: &[u8],
    reduction: Reduction,
    dst: &mut Mat,
) -> Result<(u32, u32)> {
    if bytes.is_empty() {
        bail!("cannot decode an empty JPEG payload");
    }
    let size = crossing_wire::jpeg::check_jpeg(bytes).map_err(|e| {
        anyhow::anyhow!(
            "frame of {} bytes refused before decoding: {e}",
            bytes.len()
        )
    })?;
    let own = decoder.decode_into(bytes, reduction, dst)?;
    if own != (size.width, size.height) {
        bail!(
            "JPEG header says {}x{}, the decoder read {}x{}",
            size.width,
            size.height,
            own.0,
            own.1
        );
    }
    Ok(own)
}
