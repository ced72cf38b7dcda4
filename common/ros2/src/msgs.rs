//! The ROS 2 message types this project reads and writes, with their CDR
//! layouts, DDS type names and RIHS01 type hashes.
//!
//! Where each hash comes from (REP-2016 hashes, as `rosidl` generates
//! them; the unit tests check every constant against the independent
//! computation of the `rosbags` Python package, `Typestore.hash_rihs01`,
//! in tests/tests/ros2.rs, and against these published values):
//! - `std_msgs/msg/String`: rmw_zenoh `docs/design.md`, key examples
//!   (`0/chatter/std_msgs::msg::dds_::String_/RIHS01_df668c74...`).
//! - `std_msgs/msg/Bool`: a public rmw_zenoh client's test of a Jazzy
//!   liveliness token (`.../std_msgs::msg::dds_::Bool_/RIHS01_feb91e99...`).
//! - `sensor_msgs/msg/Range` (Jazzy, with `variance`): a public rmw_zenoh
//!   device's log `.../sensor_msgs::msg::dds_::Range_/RIHS01_b42b6256...`
//!   (prefix published; full value from rosbags).
//! - `geometry_msgs/msg/PoseStamped`: a public rmw_zenoh tool's README,
//!   `RIHS01_10f3786d7d40fd2b...` (prefix published; full value from rosbags).
//! - `sensor_msgs/msg/Range` (Humble layout, no `variance`),
//!   `sensor_msgs/msg/Image`, `sensor_msgs/msg/CompressedImage`: no
//!   published key found; the values are rosbags' computation from the
//!   message definitions. Humble never wrote hashes (rmw_zenoh on Humble
//!   sends `TypeHashNotSupported`), so the Humble Range hash only matters
//!   for tools that compute it. Any accepted hash can be extended in the
//!   bridge's configuration (`extra_type_hashes`), in case a distribution
//!   changes a definition.

use crate::cdr::{CdrError, Reader, Writer};

/// A ROS 2 message type with its CDR codec.
pub trait RosMessage: Sized {
    /// ROS type name, e.g. `sensor_msgs/msg/Range`.
    const ROS_TYPE: &'static str;
    /// Type hashes of this type's accepted definitions; the first is the one written.
    const TYPE_HASHES: &'static [&'static str];
    /// Writes the fields (no header).
    fn write(&self, w: &mut Writer);
    /// Reads the fields (no header); the caller checks the end.
    fn read(r: &mut Reader) -> Result<Self, CdrError>;

    /// The DDS type name, e.g. `sensor_msgs::msg::dds_::Range_`.
    fn dds_type() -> String {
        dds_type_name(Self::ROS_TYPE)
    }
    /// The CDR bytes, encapsulation header included.
    fn encode(&self) -> Vec<u8> {
        let mut w = Writer::new();
        self.write(&mut w);
        w.finish()
    }
    /// Reads CDR bytes (header included), refusing trailing bytes.
    fn decode(bytes: &[u8]) -> Result<Self, CdrError> {
        let mut r = Reader::new(bytes)?;
        let m = Self::read(&mut r)?;
        r.finish()?;
        Ok(m)
    }
}

/// `pkg/msg/Type` -> `pkg::msg::dds_::Type_` (the name rmw_zenoh puts in keys).
pub fn dds_type_name(ros_type: &str) -> String {
    let parts: Vec<&str> = ros_type.split('/').collect();
    match parts.as_slice() {
        [pkg, kind, name] => format!("{pkg}::{kind}::dds_::{name}_"),
        _ => ros_type.replace('/', "::"),
    }
}

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds within the second.
    pub nanosec: u32,
}

impl Time {
    /// From ns since the epoch (clamped to the i32 seconds range).
    pub fn from_ns(ns: i64) -> Time {
        let sec = ns.div_euclid(1_000_000_000);
        Time {
            sec: sec.clamp(i32::MIN as i64, i32::MAX as i64) as i32,
            nanosec: ns.rem_euclid(1_000_000_000) as u32,
        }
    }
    /// As ns since the epoch.
    pub fn as_ns(&self) -> i64 {
        self.sec as i64 * 1_000_000_000 + self.nanosec as i64
    }
}

impl RosMessage for Time {
    const ROS_TYPE: &'static str = "builtin_interfaces/msg/Time";
    const TYPE_HASHES: &'static [&'static str] =
        &["RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197"];
    fn write(&self, w: &mut Writer) {
        w.i32(self.sec).u32(self.nanosec);
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        let sec = r.i32()?;
        let nanosec = r.u32()?;
        if nanosec >= 1_000_000_000 {
            return Err(CdrError::BadLength);
        }
        Ok(Time { sec, nanosec })
    }
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Header {
    /// Stamp.
    pub stamp: Time,
    /// Frame id.
    pub frame_id: String,
}

impl RosMessage for Header {
    const ROS_TYPE: &'static str = "std_msgs/msg/Header";
    const TYPE_HASHES: &'static [&'static str] =
        &["RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01"];
    fn write(&self, w: &mut Writer) {
        self.stamp.write(w);
        w.string(&self.frame_id);
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        Ok(Header {
            stamp: Time::read(r)?,
            frame_id: r.string()?,
        })
    }
}

/// `sensor_msgs/msg/Range`, in either layout: `variance` is `None` for the
/// Humble layout (no such field) and `Some` for Iron and later.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Range {
    /// Header.
    pub header: Header,
    /// 0 ultrasound, 1 infrared.
    pub radiation_type: u8,
    /// Field of view (rad).
    pub field_of_view: f32,
    /// Minimum range (m).
    pub min_range: f32,
    /// Maximum range (m).
    pub max_range: f32,
    /// The range (m); +-Inf for out of range, NaN for invalid (REP-117).
    pub range: f32,
    /// Variance (m^2), Iron and later only.
    pub variance: Option<f32>,
}

impl RosMessage for Range {
    const ROS_TYPE: &'static str = "sensor_msgs/msg/Range";
    const TYPE_HASHES: &'static [&'static str] = &[
        // Jazzy/Iron/Rolling, with `variance`.
        "RIHS01_b42b62562e93cbfe9d42b82fe5994dfa3d63d7d5c90a317981703f7388adff3a",
        // Humble definition (no `variance`).
        "RIHS01_9430b1915b94d4268ff903679e8ecd09b6a67d331bd028738ec1eeb592891ebd",
    ];
    fn write(&self, w: &mut Writer) {
        self.header.write(w);
        w.u8(self.radiation_type)
            .f32(self.field_of_view)
            .f32(self.min_range)
            .f32(self.max_range)
            .f32(self.range);
        if let Some(v) = self.variance {
            w.f32(v);
        }
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        let header = Header::read(r)?;
        let radiation_type = r.u8()?;
        let field_of_view = r.f32()?;
        let min_range = r.f32()?;
        let max_range = r.f32()?;
        let range = r.f32()?;
        // The body ends 4-aligned after `range`: 4 more bytes can only be `variance`.
        let variance = if r.remaining() >= 4 {
            Some(r.f32()?)
        } else {
            None
        };
        Ok(Range {
            header,
            radiation_type,
            field_of_view,
            min_range,
            max_range,
            range,
            variance,
        })
    }
}

/// `sensor_msgs/msg/Image`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Image {
    /// Header.
    pub header: Header,
    /// Rows.
    pub height: u32,
    /// Columns.
    pub width: u32,
    /// Pixel encoding (`bgr8`, `rgb8`, `mono8`, ...).
    pub encoding: String,
    /// Byte order of multi-byte pixels.
    pub is_bigendian: u8,
    /// Bytes per row.
    pub step: u32,
    /// Pixels.
    pub data: Vec<u8>,
}

impl RosMessage for Image {
    const ROS_TYPE: &'static str = "sensor_msgs/msg/Image";
    const TYPE_HASHES: &'static [&'static str] =
        &["RIHS01_d31d41a9a4c4bc8eae9be757b0beed306564f7526c88ea6a4588fb9582527d47"];
    fn write(&self, w: &mut Writer) {
        self.header.write(w);
        w.u32(self.height)
            .u32(self.width)
            .string(&self.encoding)
            .u8(self.is_bigendian)
            .u32(self.step)
            .bytes(&self.data);
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        Ok(Image {
            header: Header::read(r)?,
            height: r.u32()?,
            width: r.u32()?,
            encoding: r.string()?,
            is_bigendian: r.u8()?,
            step: r.u32()?,
            data: r.bytes()?,
        })
    }
}

/// `sensor_msgs/msg/CompressedImage`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CompressedImage {
    /// Header.
    pub header: Header,
    /// `jpeg`, `png`, or image_transport's `bgr8; jpeg compressed bgr8`.
    pub format: String,
    /// The encoded image.
    pub data: Vec<u8>,
}

impl RosMessage for CompressedImage {
    const ROS_TYPE: &'static str = "sensor_msgs/msg/CompressedImage";
    const TYPE_HASHES: &'static [&'static str] =
        &["RIHS01_15640771531571185e2efc8a100baf923961a4d15d5569652e6cb6691e8e371a"];
    fn write(&self, w: &mut Writer) {
        self.header.write(w);
        w.string(&self.format).bytes(&self.data);
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        Ok(CompressedImage {
            header: Header::read(r)?,
            format: r.string()?,
            data: r.bytes()?,
        })
    }
}

/// `geometry_msgs/msg/PoseStamped` (position in m, orientation quaternion).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PoseStamped {
    /// Header.
    pub header: Header,
    /// Position x, y, z (m).
    pub position: [f64; 3],
    /// Orientation x, y, z, w.
    pub orientation: [f64; 4],
}

impl RosMessage for PoseStamped {
    const ROS_TYPE: &'static str = "geometry_msgs/msg/PoseStamped";
    const TYPE_HASHES: &'static [&'static str] =
        &["RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8"];
    fn write(&self, w: &mut Writer) {
        self.header.write(w);
        for v in self.position.iter().chain(&self.orientation) {
            w.f64(*v);
        }
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        let header = Header::read(r)?;
        let mut p = [0.0; 3];
        let mut q = [0.0; 4];
        for v in p.iter_mut().chain(q.iter_mut()) {
            *v = r.f64()?;
        }
        Ok(PoseStamped {
            header,
            position: p,
            orientation: q,
        })
    }
}

/// `std_msgs/msg/Bool`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Bool {
    /// The value.
    pub data: bool,
}

impl RosMessage for Bool {
    const ROS_TYPE: &'static str = "std_msgs/msg/Bool";
    const TYPE_HASHES: &'static [&'static str] =
        &["RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9"];
    fn write(&self, w: &mut Writer) {
        w.bool(self.data);
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        Ok(Bool { data: r.bool()? })
    }
}

/// `std_msgs/msg/String`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}

impl RosMessage for StringMsg {
    const ROS_TYPE: &'static str = "std_msgs/msg/String";
    const TYPE_HASHES: &'static [&'static str] =
        &["RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"];
    fn write(&self, w: &mut Writer) {
        w.string(&self.data);
    }
    fn read(r: &mut Reader) -> Result<Self, CdrError> {
        Ok(StringMsg { data: r.string()? })
    }
}

/// The type hash of `ros_type` this project writes, if it is one of its types.
pub fn type_hash(ros_type: &str) -> Option<&'static str> {
    accepted_hashes(ros_type).and_then(|h| h.first().copied())
}

/// Every accepted type hash of `ros_type`, if it is one of this project's types.
pub fn accepted_hashes(ros_type: &str) -> Option<&'static [&'static str]> {
    Some(match ros_type {
        Time::ROS_TYPE => Time::TYPE_HASHES,
        Header::ROS_TYPE => Header::TYPE_HASHES,
        Range::ROS_TYPE => Range::TYPE_HASHES,
        Image::ROS_TYPE => Image::TYPE_HASHES,
        CompressedImage::ROS_TYPE => CompressedImage::TYPE_HASHES,
        PoseStamped::ROS_TYPE => PoseStamped::TYPE_HASHES,
        Bool::ROS_TYPE => Bool::TYPE_HASHES,
        StringMsg::ROS_TYPE => StringMsg::TYPE_HASHES,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header() -> Header {
        Header {
            stamp: Time {
                sec: 12,
                nanosec: 345,
            },
            frame_id: "rm_w/tof_0".into(),
        }
    }

    #[test]
    fn every_type_round_trips() {
        for variance in [None, Some(0.01)] {
            let r = Range {
                header: header(),
                radiation_type: 1,
                field_of_view: 0.1,
                min_range: 0.1,
                max_range: 10.0,
                range: 1.25,
                variance,
            };
            assert_eq!(Range::decode(&r.encode()), Ok(r));
        }
        let i = Image {
            header: header(),
            height: 2,
            width: 3,
            encoding: "bgr8".into(),
            is_bigendian: 0,
            step: 9,
            data: (0..18).collect(),
        };
        assert_eq!(Image::decode(&i.encode()), Ok(i));
        let c = CompressedImage {
            header: header(),
            format: "jpeg".into(),
            data: vec![0xff, 0xd8, 1, 2],
        };
        assert_eq!(CompressedImage::decode(&c.encode()), Ok(c));
        let p = PoseStamped {
            header: header(),
            position: [1.0, 2.0, 3.0],
            orientation: [0.0, 0.0, 0.0, 1.0],
        };
        assert_eq!(PoseStamped::decode(&p.encode()), Ok(p));
        assert_eq!(
            Bool::decode(&Bool { data: true }.encode()),
            Ok(Bool { data: true })
        );
        let s = StringMsg {
            data: "WAIT".into(),
        };
        assert_eq!(StringMsg::decode(&s.encode()), Ok(s));
    }

    #[test]
    fn string_bytes_are_the_documented_ones() {
        // rmw_zenoh: `00 01 00 00`, u32 length with the NUL, bytes, NUL.
        let b = StringMsg { data: "hi".into() }.encode();
        assert_eq!(b, [0, 1, 0, 0, 3, 0, 0, 0, b'h', b'i', 0]);
    }

    #[test]
    fn names_and_hashes() {
        assert_eq!(Range::dds_type(), "sensor_msgs::msg::dds_::Range_");
        assert_eq!(
            type_hash("std_msgs/msg/String"),
            Some("RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18")
        );
        for t in [
            "builtin_interfaces/msg/Time",
            "std_msgs/msg/Header",
            "sensor_msgs/msg/Range",
            "sensor_msgs/msg/Image",
            "sensor_msgs/msg/CompressedImage",
            "geometry_msgs/msg/PoseStamped",
            "std_msgs/msg/Bool",
            "std_msgs/msg/String",
        ] {
            for h in accepted_hashes(t).unwrap() {
                assert!(h.starts_with("RIHS01_") && h.len() == 7 + 64, "{t}: {h}");
                assert!(h[7..].bytes().all(|c| c.is_ascii_hexdigit()));
            }
        }
        // Prefixes published in public rmw_zenoh keys (see the module docs).
        assert!(Range::TYPE_HASHES[0].starts_with("RIHS01_b42b6256"));
        assert!(PoseStamped::TYPE_HASHES[0].starts_with("RIHS01_10f3786d7d40fd2b"));
    }

    #[test]
    fn garbage_is_an_error_never_a_panic() {
        let good = Range {
            header: header(),
            range: 1.0,
            variance: Some(0.0),
            ..Default::default()
        }
        .encode();
        for n in 0..good.len() {
            let _ = Range::decode(&good[..n]);
            let _ = Image::decode(&good[..n]);
            let _ = PoseStamped::decode(&good[..n]);
        }
        let mut seed = 0x1234_5678u32;
        for len in 0..200 {
            let v: Vec<u8> = (0..len)
                .map(|_| {
                    seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                    (seed >> 16) as u8
                })
                .collect();
            let _ = Range::decode(&v);
            let _ = Image::decode(&v);
            let _ = CompressedImage::decode(&v);
            let _ = StringMsg::decode(&v);
        }
        let mut long = good.clone();
        long.extend_from_slice(&[1, 2, 3, 4, 5]);
        assert!(Range::decode(&long).is_err());
    }
}
