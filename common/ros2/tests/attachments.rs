//! rmw_zenoh attachments and Humble keys as upstream writes them, decoded
//! by `crossing_ros2::rmw_zenoh`.
//!
//! Upstream has no test with attachment bytes, so each fixture is built by
//! following upstream's serialiser line by line:
//! `AttachmentData::serialize_to_zbytes` in
//! `rmw_zenoh_cpp/src/detail/attachment_helpers.cpp` (ros2-gbp/rmw_zenoh-release,
//! tags named below), through zenoh-cpp's `zenoh::ext::Serializer`
//! (`include/zenoh/api/ext/serialization.hxx`, tag 1.2.1: `int64_t` via
//! `ze_serializer_serialize_int64`, `std::string` via
//! `ze_serializer_serialize_substr`, `std::array<T, N>` via
//! `ze_serializer_serialize_sequence_length` then each element) down to
//! zenoh-ext's `ZSerializer` (`zenoh-ext/src/serialization.rs`: integers
//! `to_le_bytes`, a string or a sequence `VarInt` = LEB128 length first).

use crossing_ros2::rmw_zenoh::{
    parse_data_key, Attachment, EntityKind, NodeId, HASH_NOT_SUPPORTED,
};
use crossing_ros2::Refusal;

/// The values every fixture carries.
const SEQ: i64 = 42;
const TIME_NS: i64 = 1_700_000_000_123_456_789; // 0x1797_9cfe_3d85_cd15
const GID: [u8; 16] = [
    0x01, 0x23, 0x45, 0x67, 0x89, 0xab, 0xcd, 0xef, 0xfe, 0xdc, 0xba, 0x98, 0x76, 0x54, 0x32, 0x10,
];

fn expected() -> Attachment {
    Attachment {
        seq: SEQ,
        time_ns: TIME_NS,
        gid: GID,
    }
}

/// Jazzy `upstream/0.2.4` (and Humble `upstream/0.1.2`, Kilted/Rolling
/// `upstream/0.6.0`, every later tag):
/// `serialize(sequence_number_)`, `serialize(source_timestamp_)`,
/// `serialize(source_gid_)` with `source_gid_` a
/// `std::array<uint8_t, RMW_GID_STORAGE_SIZE>` (16 since Iron; Humble
/// hard-codes `std::array<uint8_t, 16>`).
#[rustfmt::skip]
const CURRENT: [u8; 33] = [
    // int64_t sequence_number_ = 42, little endian
    0x2a, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    // int64_t source_timestamp_, little endian
    0x15, 0xcd, 0x85, 0x3d, 0xfe, 0x9c, 0x97, 0x17,
    // std::array<uint8_t, 16>: sequence length 16 (LEB128), then the 16 bytes
    0x10,
    0x01, 0x23, 0x45, 0x67, 0x89, 0xab, 0xcd, 0xef, 0xfe, 0xdc, 0xba, 0x98, 0x76, 0x54, 0x32, 0x10,
];

/// Jazzy `upstream/0.2.3` (0.2.0 to 0.2.3) and Humble `upstream/0.1.1`
/// (0.1.0 to 0.1.1): `serialize(std::string("sequence_number"))`,
/// `serialize(sequence_number_)`, `serialize(std::string("source_timestamp"))`,
/// `serialize(source_timestamp_)`, `serialize(std::string("source_gid"))`,
/// `serialize(source_gid_)`.
#[rustfmt::skip]
const KEYED: [u8; 77] = [
    // std::string "sequence_number": length 15 (LEB128), then its bytes
    0x0f, b's', b'e', b'q', b'u', b'e', b'n', b'c', b'e', b'_', b'n', b'u', b'm', b'b', b'e', b'r',
    // int64_t sequence_number_ = 42
    0x2a, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    // std::string "source_timestamp": length 16
    0x10, b's', b'o', b'u', b'r', b'c', b'e', b'_', b't', b'i', b'm', b'e', b's', b't', b'a', b'm', b'p',
    // int64_t source_timestamp_
    0x15, 0xcd, 0x85, 0x3d, 0xfe, 0x9c, 0x97, 0x17,
    // std::string "source_gid": length 10
    0x0a, b's', b'o', b'u', b'r', b'c', b'e', b'_', b'g', b'i', b'd',
    // std::array<uint8_t, 16>: length 16, then the 16 bytes
    0x10,
    0x01, 0x23, 0x45, 0x67, 0x89, 0xab, 0xcd, 0xef, 0xfe, 0xdc, 0xba, 0x98, 0x76, 0x54, 0x32, 0x10,
];

#[test]
fn the_timestamp_bytes_are_the_value() {
    assert_eq!(TIME_NS.to_le_bytes(), CURRENT[8..16]);
}

#[test]
fn the_current_layout_decodes() {
    assert_eq!(Attachment::decode(&CURRENT), Ok(expected()));
}

#[test]
fn the_string_keyed_layout_decodes() {
    assert_eq!(Attachment::decode(&KEYED), Ok(expected()));
}

#[test]
fn the_encoder_writes_the_current_layout() {
    assert_eq!(expected().encode(), CURRENT);
}

#[test]
fn trailing_bytes_are_ignored_as_upstream_ignores_them() {
    for base in [&CURRENT[..], &KEYED[..]] {
        let mut longer = base.to_vec();
        longer.extend_from_slice(&[0xa5; 8]);
        assert_eq!(
            Attachment::decode(&longer),
            Ok(expected()),
            "{} bytes",
            longer.len()
        );
    }
}

#[test]
fn truncated_attachments_are_refused() {
    for base in [&CURRENT[..], &KEYED[..]] {
        for n in 0..base.len() {
            assert_eq!(
                Attachment::decode(&base[..n]),
                Err(Refusal::MalformedAttachment),
                "first {n} of {} bytes",
                base.len()
            );
        }
    }
}

#[test]
fn a_wrong_key_or_gid_length_is_refused() {
    // The second key misspelt: upstream 0.2.3 throws "source_timestamp is not found".
    let mut bad_key = KEYED;
    bad_key[25] = b'S';
    assert_eq!(
        Attachment::decode(&bad_key),
        Err(Refusal::MalformedAttachment)
    );
    // A 24-byte GID (Humble's RMW_GID_STORAGE_SIZE) is not what upstream
    // writes; its std::array<uint8_t, 16> deserialiser refuses the length.
    for (b, at) in [(&CURRENT[..], 16), (&KEYED[..], 60)] {
        let mut long_gid = b.to_vec();
        long_gid[at] = 24;
        long_gid.extend_from_slice(&[0; 8]);
        assert_eq!(
            Attachment::decode(&long_gid),
            Err(Refusal::MalformedAttachment)
        );
    }
}

/// Humble's data key: `TopicInfo::TopicInfo` (`liveliness_utils.cpp`,
/// `upstream/0.1.1`) writes `<domain>/<name without outer '/'>/<type>/<type_hash>`
/// and every Humble entity passes `type_hash_c_str = "TypeHashNotSupported"`
/// (`rmw_publisher_data.cpp`, `rmw_subscription_data.cpp`, `upstream/0.1.1`
/// to `upstream/0.1.9`); `docs/design.md` (`upstream/0.1.9`) gives the key as
/// `<domain_id>/<fully_qualified_name>/<type_name>/TypeHashNotSupported`.
#[test]
fn a_humble_data_key_parses() {
    assert_eq!(HASH_NOT_SUPPORTED, "TypeHashNotSupported");
    let k = parse_data_key("0/chatter/std_msgs::msg::dds_::String_/TypeHashNotSupported").unwrap();
    assert_eq!(
        (k.domain, k.topic, k.dds_type, k.type_hash),
        (
            0,
            "chatter",
            "std_msgs::msg::dds_::String_",
            HASH_NOT_SUPPORTED
        )
    );
    let k = parse_data_key("0/rm_w/range_0/sensor_msgs::msg::dds_::Range_/TypeHashNotSupported")
        .unwrap();
    assert_eq!((k.topic, k.type_hash), ("rm_w/range_0", HASH_NOT_SUPPORTED));
}

/// Humble's token (`docs/design.md`, `upstream/0.1.9`):
/// `@ros2_lv/<domain_id>/<session_id>/<node_id>/<entity_id>/<entity_kind>/<mangled_enclave>/<mangled_namespace>/<node_name>/<mangled_qualified_name>/<type_name>/TypeHashNotSupported/<qos>`.
#[test]
fn a_humble_token_carries_the_constant_where_the_hash_goes() {
    let node = NodeId {
        domain: 0,
        zid: "aac3178e146ba6f1fc6e6a4085e77f21".into(),
        node_id: 0,
        namespace: String::new(),
        name: "listener".into(),
    };
    let t = node.entity_token(
        EntityKind::Subscription,
        10,
        "/chatter",
        "std_msgs::msg::dds_::String_",
        HASH_NOT_SUPPORTED,
    );
    let fields: Vec<&str> = t.split('/').collect();
    assert_eq!(fields.len(), 13, "{t}");
    assert_eq!(
        &fields[9..12],
        [
            "%chatter",
            "std_msgs::msg::dds_::String_",
            "TypeHashNotSupported"
        ]
    );
}
