//! The camera node's JPEG decoder (libjpeg-turbo's TurboJPEG) against
//! OpenCV's own `imdecode` on rendered frames: the same pixels at every
//! reduction, the same answer on grey and odd-sized JPEGs, and refusals
//! where a frame is damaged.

use crossing_core::TimeNs;
use crossing_vision::*;
use opencv::core::{Mat, Vector};
use opencv::imgcodecs;
use opencv::prelude::*;

fn opencv_decode(jpeg: &[u8], reduction: Reduction) -> Mat {
    let flag = match reduction {
        Reduction::Full => imgcodecs::IMREAD_COLOR,
        Reduction::Half => imgcodecs::IMREAD_REDUCED_COLOR_2,
        Reduction::Quarter => imgcodecs::IMREAD_REDUCED_COLOR_4,
        Reduction::Eighth => imgcodecs::IMREAD_REDUCED_COLOR_8,
    };
    imgcodecs::imdecode(&Vector::<u8>::from_slice(jpeg), flag).unwrap()
}

fn ours(jpeg: &[u8], reduction: Reduction) -> Mat {
    let mut dst = Mat::default();
    decode_jpeg_into(&mut JpegDecoder::new().unwrap(), jpeg, reduction, &mut dst).unwrap();
    dst
}

fn assert_same_pixels(a: &Mat, b: &Mat, what: &str) {
    assert_eq!(
        (a.rows(), a.cols(), a.typ()),
        (b.rows(), b.cols(), b.typ()),
        "{what}: sizes"
    );
    let (pa, pb) = (a.data_bytes().unwrap(), b.data_bytes().unwrap());
    let differ = pa.iter().zip(pb).filter(|(x, y)| x != y).count();
    assert_eq!(differ, 0, "{what}: {differ} of {} bytes differ", pa.len());
}

fn rendered_jpegs(width: u32, height: u32) -> Vec<Vec<u8>> {
    let cfg = RenderConfig {
        camera: CameraModel::from_hfov(width, height, 120.0, 0.5),
        ..RenderConfig::default()
    };
    let mut r = Renderer::new(cfg).unwrap();
    [0.8, 2.0, 4.5]
        .iter()
        .map(|d| encode_jpeg(&r.render(&CarPose::ahead(*d)).unwrap()).unwrap())
        .collect()
}

/// Every reduction of rendered 1280x720 and 640x360 frames decodes to
/// exactly OpenCV's pixels: the node's estimates are those an `imdecode`
/// node would publish.
#[test]
fn the_decoder_gives_opencvs_pixels_at_every_reduction() {
    let reductions = [
        Reduction::Full,
        Reduction::Half,
        Reduction::Quarter,
        Reduction::Eighth,
    ];
    for (w, h) in [(1280, 720), (640, 360)] {
        for (i, jpeg) in rendered_jpegs(w, h).iter().enumerate() {
            for r in reductions {
                let (a, b) = (ours(jpeg, r), opencv_decode(jpeg, r));
                assert_same_pixels(&a, &b, &format!("{w}x{h} frame {i} {r:?}"));
                assert_eq!(a.cols() as u32, r.scaled(w));
            }
        }
    }
}

/// A grey JPEG comes out as BGR like OpenCV's, and a side that does not
/// divide by the reduction is rounded up like OpenCV's.
#[test]
fn a_grey_and_an_odd_sized_jpeg_decode_like_opencv() {
    let frame = {
        let mut r = Renderer::new(RenderConfig::default()).unwrap();
        r.render(&CarPose::ahead(1.5)).unwrap()
    };
    let mut grey = Mat::default();
    opencv::imgproc::cvt_color_def(&frame, &mut grey, opencv::imgproc::COLOR_BGR2GRAY).unwrap();
    let grey_jpeg = encode_jpeg(&grey).unwrap();
    assert_same_pixels(
        &ours(&grey_jpeg, Reduction::Full),
        &opencv_decode(&grey_jpeg, Reduction::Full),
        "grey",
    );
    let odd = Mat::roi(&frame, opencv::core::Rect::new(0, 0, 333, 187))
        .unwrap()
        .try_clone()
        .unwrap();
    let odd_jpeg = encode_jpeg(&odd).unwrap();
    for r in [Reduction::Half, Reduction::Eighth] {
        assert_same_pixels(
            &ours(&odd_jpeg, r),
            &opencv_decode(&odd_jpeg, r),
            &format!("333x187 {r:?}"),
        );
    }
}

/// A truncated JPEG (its header whole) is refused, not decoded in part:
/// the missing rows could hide a car. A source counts it as an error and
/// decodes the next frame into the same image.
#[test]
fn a_truncated_jpeg_is_refused_and_the_next_frame_decodes() {
    let jpeg = rendered_jpegs(640, 360).remove(0);
    let cut = jpeg[..jpeg.len() / 2].to_vec();
    let mut dst = Mat::default();
    let e = decode_jpeg_into(
        &mut JpegDecoder::new().unwrap(),
        &cut,
        Reduction::Full,
        &mut dst,
    )
    .unwrap_err();
    println!("truncated: {e:#}");
    let frames = [cut, jpeg.clone()].map(|j| EncodedFrame {
        capture_time: TimeNs(1),
        jpeg: j,
    });
    let mut src = EncodedFrameSource::from_frames(frames);
    assert!(src.next_frame().is_err(), "the truncated frame is an error");
    let FrameResult::Frame(f) = src.next_frame().unwrap() else {
        panic!("the whole frame decodes");
    };
    assert_same_pixels(&f.image, &opencv_decode(&jpeg, Reduction::Full), "after");
}

/// A live feed reuses its buffers: each decoded frame's JPEG buffer comes
/// back to the feed (a refused frame's too), so once it runs the feed
/// fills the same allocation instead of making one per frame.
#[test]
fn a_decoded_frames_buffer_comes_back_to_the_feed() {
    let jpeg = rendered_jpegs(640, 360).remove(0);
    let (feed, mut src) = EncodedFrameSource::bounded(2, std::time::Duration::from_secs(5));
    let mut buf = feed.buffer();
    assert_eq!(buf.capacity(), 0, "none has come back yet: a new buffer");
    for (i, bytes) in [&jpeg[..], &jpeg[..jpeg.len() / 2], &jpeg[..]]
        .iter()
        .enumerate()
    {
        buf.extend_from_slice(bytes);
        let at = buf.as_ptr();
        feed.try_send(EncodedFrame {
            capture_time: TimeNs(i as i64),
            jpeg: buf,
        })
        .unwrap();
        assert_eq!(
            src.next_frame().is_ok(),
            i != 1,
            "frame {i}: only the cut one fails"
        );
        buf = feed.buffer();
        assert!(buf.is_empty(), "a buffer comes back empty");
        assert_eq!(buf.as_ptr(), at, "frame {i}'s buffer came back");
    }
}
