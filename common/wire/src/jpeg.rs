//! The JPEG header check of a camera frame: its format and dimensions,
//! read from the frame header (SOF marker) before any image decoder sees
//! the bytes. A few hundred bytes can declare a 65535 x 65535 image (a
//! decompression bomb: 12 GiB once decoded); such a frame, and anything
//! that is not a baseline or progressive JPEG, is refused here.

/// Widest frame accepted, in pixels.
pub const MAX_FRAME_WIDTH: u32 = 1920;
/// Tallest frame accepted, in pixels.
pub const MAX_FRAME_HEIGHT: u32 = 1080;

/// A frame's dimensions in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JpegSize {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// Why a frame's bytes were refused before decoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum JpegHeaderError {
    /// No JPEG start-of-image marker: another format, or garbage.
    #[error("not a JPEG (no start-of-image marker)")]
    NotJpeg,
    /// The bytes end inside the headers.
    #[error("JPEG headers truncated")]
    Truncated,
    /// Scan data or the end came before any frame header, or a segment
    /// is malformed.
    #[error("JPEG without a readable frame header")]
    NoFrameHeader,
    /// Arithmetic-coded, lossless or hierarchical JPEG: not what a camera
    /// of the project sends.
    #[error("unsupported JPEG process (marker {0:#04x})")]
    Unsupported(u8),
    /// Zero width or height (height 0 means "defined later", refused too).
    #[error("JPEG of zero width or height")]
    ZeroSize,
    /// Larger than [`MAX_FRAME_WIDTH`] x [`MAX_FRAME_HEIGHT`].
    #[error("JPEG of {0} x {1} pixels is larger than allowed")]
    TooLarge(u32, u32),
}

/// Reads the dimensions of the JPEG in `bytes` from its frame header and
/// checks them against the limits. Never reads past `bytes`, never
/// allocates, and stops at the first frame header (so at most one pass
/// over the header segments).
pub fn check_jpeg(bytes: &[u8]) -> Result<JpegSize, JpegHeaderError> {
    if bytes.len() < 2 || bytes[0] != 0xFF || bytes[1] != 0xD8 {
        return Err(JpegHeaderError::NotJpeg);
    }
    let mut i = 2usize;
    loop {
        // Markers are 0xFF, any number of 0xFF fill bytes, then the code.
        if *bytes.get(i).ok_or(JpegHeaderError::Truncated)? != 0xFF {
            return Err(JpegHeaderError::NoFrameHeader);
        }
        while bytes.get(i) == Some(&0xFF) {
            i += 1;
        }
        let m = *bytes.get(i).ok_or(JpegHeaderError::Truncated)?;
        i += 1;
        match m {
            // Start of scan, end of image, or a second start of image.
            0xD8..=0xDA => return Err(JpegHeaderError::NoFrameHeader),
            // Stand-alone markers (restart, TEM): no length.
            0xD0..=0xD7 | 0x01 => continue,
            _ => {}
        }
        let len_bytes = bytes.get(i..i + 2).ok_or(JpegHeaderError::Truncated)?;
        let len = u16::from_be_bytes([len_bytes[0], len_bytes[1]]) as usize;
        if len < 2 {
            return Err(JpegHeaderError::NoFrameHeader);
        }
        match m {
            // Baseline, extended sequential, progressive (Huffman).
            0xC0..=0xC2 => {
                let h = bytes.get(i + 2..i + 7).ok_or(JpegHeaderError::Truncated)?;
                let height = u16::from_be_bytes([h[1], h[2]]) as u32;
                let width = u16::from_be_bytes([h[3], h[4]]) as u32;
                if width == 0 || height == 0 {
                    return Err(JpegHeaderError::ZeroSize);
                }
                if width > MAX_FRAME_WIDTH || height > MAX_FRAME_HEIGHT {
                    return Err(JpegHeaderError::TooLarge(width, height));
                }
                return Ok(JpegSize { width, height });
            }
            0xC3 | 0xC5..=0xC7 | 0xC9..=0xCB | 0xCD..=0xCF => {
                return Err(JpegHeaderError::Unsupported(m))
            }
            _ => i += len,
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A minimal header: SOI, an APP0 segment, SOF0 with `w` x `h`, SOS.
    pub(crate) fn header(sof: u8, w: u16, h: u16) -> Vec<u8> {
        let mut v = vec![0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x04, b'J', b'F'];
        v.extend_from_slice(&[0xFF, sof, 0x00, 0x0B, 8]);
        v.extend_from_slice(&h.to_be_bytes());
        v.extend_from_slice(&w.to_be_bytes());
        v.extend_from_slice(&[1, 1, 0x11, 0]);
        v.extend_from_slice(&[0xFF, 0xDA, 0x00, 0x02]);
        v
    }

    #[test]
    fn reads_dimensions_and_refuses_bombs_and_other_formats() {
        assert_eq!(
            check_jpeg(&header(0xC0, 1280, 720)),
            Ok(JpegSize {
                width: 1280,
                height: 720
            })
        );
        assert!(check_jpeg(&header(0xC2, 640, 480)).is_ok(), "progressive");
        assert_eq!(
            check_jpeg(&header(0xC0, 65535, 65535)),
            Err(JpegHeaderError::TooLarge(65535, 65535))
        );
        assert_eq!(
            check_jpeg(&header(0xC0, 0, 720)),
            Err(JpegHeaderError::ZeroSize)
        );
        assert_eq!(
            check_jpeg(&header(0xC9, 64, 64)),
            Err(JpegHeaderError::Unsupported(0xC9))
        );
        assert_eq!(
            check_jpeg(b"\x89PNG\r\n\x1a\n"),
            Err(JpegHeaderError::NotJpeg)
        );
        assert_eq!(check_jpeg(&[]), Err(JpegHeaderError::NotJpeg));
        let h = header(0xC0, 1280, 720);
        for n in 2..16 {
            assert!(check_jpeg(&h[..n]).is_err(), "truncated at {n}");
        }
        // Scan data before any frame header.
        assert_eq!(
            check_jpeg(&[0xFF, 0xD8, 0xFF, 0xDA, 0, 2]),
            Err(JpegHeaderError::NoFrameHeader)
        );
    }
}
