//! How rmw_zenoh puts ROS 2 on Zenoh (ros2/rmw_zenoh `docs/design.md`):
//! data key expressions, the attachment every sample carries, and the
//! liveliness tokens of the ROS graph (what `ros2 topic list` reads).
//!
//! Data key: `<domain>/<fully qualified name without outer '/'>/<DDS type>/<type hash>`;
//! Humble writes the constant `TypeHashNotSupported` as the hash
//! (`rmw_zenoh_cpp/src/detail/rmw_publisher_data.cpp`, tag `upstream/0.1.1`
//! of ros2-gbp/rmw_zenoh-release, and every Humble release since).
//!
//! Attachment, as rmw_zenoh_cpp's `AttachmentData::serialize_to_zbytes`
//! (`rmw_zenoh_cpp/src/detail/attachment_helpers.cpp`) writes it with
//! zenoh-cpp's `zenoh::ext::Serializer` (tags of ros2-gbp/rmw_zenoh-release; integers 8 bytes little endian, a
//! string or a `std::array` a LEB128 length then its bytes):
//!
//! | layout | bytes | written by |
//! |---|---|---|
//! | current: i64 sequence number, i64 source timestamp (ns since the UNIX epoch), `0x10`, 16-byte GID | 33 | Jazzy 0.2.4 and later (`upstream/0.2.4`), Humble 0.1.2 and later (`upstream/0.1.2`), Kilted and Rolling 0.6.0 and later (`upstream/0.6.0`) |
//! | string-keyed: `0x0f "sequence_number"` i64, `0x10 "source_timestamp"` i64, `0x0a "source_gid"` `0x10` GID | 77 | Jazzy 0.2.0 to 0.2.3 (`upstream/0.2.3`), Humble 0.1.0 to 0.1.1 (`upstream/0.1.1`), Rolling 0.3.0 to 0.5.0 |
//!
//! Both are read; bytes after the GID are ignored, as upstream's
//! `zenoh::ext::Deserializer` reads the three fields and never checks
//! that the input is exhausted. Only the current layout is written.
//!
//! Tokens: `@ros2_lv/<domain>/<zid>/<nid>/<nid>/NN/<enclave>/<ns>/<node>`
//! for a node and `@ros2_lv/<domain>/<zid>/<nid>/<eid>/MP|MS/<enclave>/<ns>/<node>/<topic>/<type>/<hash>/<qos>`
//! for a publisher or subscription, with `/` inside a field written `%`
//! and an empty field written `%`.

use crate::Refusal;

/// The ROS 2 distribution of an rmw_zenoh peer, as far as keys and tokens
/// differ: Humble writes `TypeHashNotSupported` where Jazzy (and every
/// later distribution) writes the type's RIHS01 hash.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Distro {
    /// Recognised from the peer's own liveliness tokens ([`recognise_distro`]).
    #[default]
    Auto,
    /// ROS 2 Humble: no type hashes.
    Humble,
    /// ROS 2 Jazzy and later: RIHS01 type hashes.
    Jazzy,
}

impl Distro {
    /// The type-hash field this distribution writes for `ros_type` (one of
    /// this project's types); `None` for [`Distro::Auto`] or an unknown type.
    pub fn hash_field(self, ros_type: &str) -> Option<&'static str> {
        match self {
            Distro::Auto => None,
            Distro::Humble => Some(HASH_NOT_SUPPORTED),
            Distro::Jazzy => crate::msgs::type_hash(ros_type),
        }
    }
    /// The distribution a type-hash field was written by, if it says.
    pub fn of_hash_field(hash: &str) -> Option<Distro> {
        if hash == HASH_NOT_SUPPORTED {
            Some(Distro::Humble)
        } else if hash.starts_with("RIHS01_") {
            Some(Distro::Jazzy)
        } else {
            None
        }
    }
}

/// The parts of a publisher's or subscription's liveliness token.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EntityToken<'a> {
    /// Zenoh session id of the entity's process.
    pub zid: &'a str,
    /// `MP` or `MS` (publisher or subscription).
    pub kind: &'a str,
    /// Namespace field (`%rm_w`, `%` for none).
    pub namespace: &'a str,
    /// Topic field, `/` written `%` (`%rm_w%range_0`).
    pub topic: &'a str,
    /// Type-hash field.
    pub type_hash: &'a str,
}

/// Splits a publisher's or subscription's token (`@ros2_lv/<domain>/<zid>/
/// <nid>/<eid>/MP|MS/<enclave>/<ns>/<node>/<topic>/<type>/<hash>/<qos>`);
/// `None` for any other token or another domain.
pub fn parse_entity_token(token: &str, domain: u32) -> Option<EntityToken<'_>> {
    let f: Vec<&str> = token.split('/').collect();
    if f.len() != 13 || f[0] != LIVELINESS_PREFIX || f[1] != domain.to_string() {
        return None;
    }
    if f[5] != "MP" && f[5] != "MS" {
        return None;
    }
    Some(EntityToken {
        zid: f[2],
        kind: f[5],
        namespace: f[7],
        topic: f[9],
        type_hash: f[11],
    })
}

/// The distribution of a robot recognised from one of its tokens: a
/// publisher or subscription of another session (`own_zid` excluded) in the
/// robot's namespace (`/rm_w`) or on one of `topics` (fully qualified).
pub fn recognise_distro(
    token: &str,
    domain: u32,
    own_zid: &str,
    namespace: &str,
    topics: &[String],
) -> Option<Distro> {
    let t = parse_entity_token(token, domain)?;
    if t.zid == own_zid {
        return None;
    }
    let ours =
        t.namespace == namespace_field(namespace) || topics.iter().any(|q| mangle(q) == t.topic);
    if !ours {
        return None;
    }
    Distro::of_hash_field(t.type_hash)
}

/// The hermetic prefix of rmw_zenoh's liveliness tokens.
pub const LIVELINESS_PREFIX: &str = "@ros2_lv";

/// The QoS field of a default publisher or subscription (reliable,
/// volatile, keep last 10), as the design document's `listener` example shows.
pub const DEFAULT_QOS: &str = "::,10:,:,:,,";

/// The type-hash field a ROS 2 Humble node writes (Humble has no type hashes).
pub const HASH_NOT_SUPPORTED: &str = "TypeHashNotSupported";

/// Length of the current attachment: 8 + 8 + 1 + 16.
pub const ATTACHMENT_LEN: usize = 33;

/// Length of the string-keyed attachment of Jazzy up to 0.2.3 and Humble
/// up to 0.1.1: (1 + 15 + 8) + (1 + 16 + 8) + (1 + 10 + 1 + 16).
pub const KEYED_ATTACHMENT_LEN: usize = 77;

/// Fully qualified topic name: `topic` if absolute, else under `namespace`.
pub fn qualified_name(namespace: &str, topic: &str) -> String {
    if topic.starts_with('/') {
        return topic.to_owned();
    }
    let ns = namespace.trim_matches('/');
    if ns.is_empty() {
        format!("/{topic}")
    } else {
        format!("/{ns}/{topic}")
    }
}

/// The data key of a topic (`fq_topic` with or without its leading '/').
pub fn topic_key(domain: u32, fq_topic: &str, dds_type: &str, type_hash: &str) -> String {
    format!(
        "{domain}/{}/{dds_type}/{type_hash}",
        fq_topic.trim_matches('/')
    )
}

/// The key to subscribe to a topic of `dds_type` under any type hash (the
/// hash is checked on each sample, so that a wrong one is counted, not unseen).
pub fn topic_key_any_hash(domain: u32, fq_topic: &str, dds_type: &str) -> String {
    topic_key(domain, fq_topic, dds_type, "*")
}

/// The parts of a data key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DataKey<'a> {
    /// ROS domain.
    pub domain: u32,
    /// Topic without the leading '/'.
    pub topic: &'a str,
    /// DDS type name.
    pub dds_type: &'a str,
    /// Type hash field.
    pub type_hash: &'a str,
}

/// Splits a data key; `None` if it does not have the rmw_zenoh shape.
pub fn parse_data_key(key: &str) -> Option<DataKey<'_>> {
    let (domain, rest) = key.split_once('/')?;
    let (rest, type_hash) = rest.rsplit_once('/')?;
    let (topic, dds_type) = rest.rsplit_once('/')?;
    if topic.is_empty() || !dds_type.contains("::") {
        return None;
    }
    Some(DataKey {
        domain: domain.parse().ok()?,
        topic,
        dds_type,
        type_hash,
    })
}

/// The attachment of one rmw_zenoh sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Attachment {
    /// Publisher's sequence number.
    pub seq: i64,
    /// Source timestamp (ns since the UNIX epoch).
    pub time_ns: i64,
    /// Publisher GID.
    pub gid: [u8; 16],
}

impl Attachment {
    /// The 33 bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut v = Vec::with_capacity(ATTACHMENT_LEN);
        v.extend_from_slice(&self.seq.to_le_bytes());
        v.extend_from_slice(&self.time_ns.to_le_bytes());
        v.push(16);
        v.extend_from_slice(&self.gid);
        v
    }
    /// Reads either layout (see the module doc), ignoring bytes after the
    /// GID; anything else is [`Refusal::MalformedAttachment`].
    pub fn decode(b: &[u8]) -> Result<Attachment, Refusal> {
        let mut r = Reader(b);
        // A current attachment starts so only if its sequence number is
        // above 7e18, which a counter from 1 never reaches.
        if b.starts_with(b"\x0fsequence_number") {
            r.key("sequence_number")?;
            let seq = r.i64()?;
            r.key("source_timestamp")?;
            let time_ns = r.i64()?;
            r.key("source_gid")?;
            let gid = r.gid()?;
            return Ok(Attachment { seq, time_ns, gid });
        }
        let seq = r.i64()?;
        let time_ns = r.i64()?;
        let gid = r.gid()?;
        Ok(Attachment { seq, time_ns, gid })
    }
}

/// Reads zenoh-ext serialised fields from the front of a byte slice.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], Refusal> {
        if self.0.len() < n {
            return Err(Refusal::MalformedAttachment);
        }
        let (head, rest) = self.0.split_at(n);
        self.0 = rest;
        Ok(head)
    }
    /// An i64, 8 bytes little endian.
    fn i64(&mut self) -> Result<i64, Refusal> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(i64::from_le_bytes(a))
    }
    /// A `std::array<uint8_t, 16>`: its length (LEB128, one byte `0x10`), then 16 bytes.
    fn gid(&mut self) -> Result<[u8; 16], Refusal> {
        if self.take(1)? != [16] {
            return Err(Refusal::MalformedAttachment);
        }
        let mut gid = [0u8; 16];
        gid.copy_from_slice(self.take(16)?);
        Ok(gid)
    }
    /// A string equal to `name` (each key is shorter than 128 bytes, so its
    /// LEB128 length is one byte).
    fn key(&mut self, name: &str) -> Result<(), Refusal> {
        if self.take(1)? != [name.len() as u8] || self.take(name.len())? != name.as_bytes() {
            return Err(Refusal::MalformedAttachment);
        }
        Ok(())
    }
}

/// A name with each `/` written `%`; the empty name is `%`.
pub fn mangle(name: &str) -> String {
    if name.is_empty() {
        "%".into()
    } else {
        name.replace('/', "%")
    }
}

/// The namespace field of a token (`/rm_w` -> `%rm_w`, none -> `%`).
fn namespace_field(namespace: &str) -> String {
    let ns = namespace.trim_end_matches('/');
    if ns.is_empty() || ns == "/" {
        "%".into()
    } else if ns.starts_with('/') {
        mangle(ns)
    } else {
        mangle(&format!("/{ns}"))
    }
}

/// One ROS node of this process on the graph.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeId {
    /// ROS domain.
    pub domain: u32,
    /// Zenoh session id (hex, as Zenoh prints it).
    pub zid: String,
    /// Node id within the session.
    pub node_id: u32,
    /// Namespace (`/rm_w`, or empty).
    pub namespace: String,
    /// Node name.
    pub name: String,
}

/// Kinds of graph entity this project declares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EntityKind {
    /// A message publisher.
    Publisher,
    /// A message subscription.
    Subscription,
}

impl NodeId {
    /// The node's token.
    pub fn node_token(&self) -> String {
        format!(
            "{LIVELINESS_PREFIX}/{}/{}/{}/{}/NN/%/{}/{}",
            self.domain,
            self.zid,
            self.node_id,
            self.node_id,
            namespace_field(&self.namespace),
            self.name
        )
    }
    /// A publisher's or subscription's token.
    pub fn entity_token(
        &self,
        kind: EntityKind,
        entity_id: u32,
        fq_topic: &str,
        dds_type: &str,
        type_hash: &str,
    ) -> String {
        let k = match kind {
            EntityKind::Publisher => "MP",
            EntityKind::Subscription => "MS",
        };
        format!(
            "{LIVELINESS_PREFIX}/{}/{}/{}/{entity_id}/{k}/%/{}/{}/{}/{dds_type}/{type_hash}/{DEFAULT_QOS}",
            self.domain,
            self.zid,
            self.node_id,
            namespace_field(&self.namespace),
            self.name,
            mangle(fq_topic),
        )
    }
}

/// A 16-byte GID derived from an entity's token (rmw_zenoh hashes the
/// entity's identity too; any stable, distinct value serves).
pub fn gid_for(token: &str) -> [u8; 16] {
    // Two FNV-1a 64 passes with different bases.
    let fnv = |basis: u64| {
        token.bytes().fold(basis, |h, b| {
            (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let mut g = [0u8; 16];
    g[..8].copy_from_slice(&fnv(0xcbf2_9ce4_8422_2325).to_le_bytes());
    g[8..].copy_from_slice(&fnv(0x6c62_272e_07bb_0142).to_le_bytes());
    g
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msgs::{RosMessage, StringMsg};

    #[test]
    fn keys_as_in_the_design_document() {
        let h = StringMsg::TYPE_HASHES[0];
        assert_eq!(
            topic_key(0, "/chatter", &StringMsg::dds_type(), h),
            "0/chatter/std_msgs::msg::dds_::String_/RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
        );
        assert_eq!(
            topic_key(
                0,
                &qualified_name("robot1", "chatter"),
                &StringMsg::dds_type(),
                h
            ),
            format!("0/robot1/chatter/std_msgs::msg::dds_::String_/{h}")
        );
        let k = parse_data_key("0/rm_w/range_0/sensor_msgs::msg::dds_::Range_/RIHS01_x").unwrap();
        assert_eq!(k.topic, "rm_w/range_0");
        assert_eq!(k.type_hash, "RIHS01_x");
        assert!(parse_data_key("crossing/wheelchair/decision").is_none());
    }

    #[test]
    fn tokens_as_in_the_design_document() {
        let listener = NodeId {
            domain: 2,
            zid: "aac3178e146ba6f1fc6e6a4085e77f21".into(),
            node_id: 0,
            namespace: String::new(),
            name: "listener".into(),
        };
        assert_eq!(
            listener.node_token(),
            "@ros2_lv/2/aac3178e146ba6f1fc6e6a4085e77f21/0/0/NN/%/%/listener"
        );
        assert_eq!(
            listener.entity_token(
                EntityKind::Subscription,
                10,
                "/chatter",
                &StringMsg::dds_type(),
                StringMsg::TYPE_HASHES[0]
            ),
            "@ros2_lv/2/aac3178e146ba6f1fc6e6a4085e77f21/0/10/MS/%/%/listener/%chatter/std_msgs::msg::dds_::String_/RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18/::,10:,:,:,,"
        );
        let ns = NodeId {
            namespace: "/rm_w".into(),
            ..listener
        };
        assert!(ns.node_token().ends_with("/NN/%/%rm_w/listener"));
    }

    #[test]
    fn attachment_is_33_bytes_both_ways() {
        let a = Attachment {
            seq: 7,
            time_ns: 1_700_000_000_123_456_789,
            gid: gid_for("x"),
        };
        let b = a.encode();
        assert_eq!(b.len(), 33);
        assert_eq!(b[16], 0x10);
        assert_eq!(&b[..8], &7i64.to_le_bytes());
        assert_eq!(Attachment::decode(&b), Ok(a));
        assert_eq!(
            Attachment::decode(&b[..32]),
            Err(Refusal::MalformedAttachment)
        );
        let mut bad = b.clone();
        bad[16] = 15;
        assert_eq!(Attachment::decode(&bad), Err(Refusal::MalformedAttachment));
        assert_ne!(gid_for("a"), gid_for("b"));
    }

    #[test]
    fn the_distro_is_recognised_from_the_robots_own_tokens() {
        // A Humble robomaster_ros publisher (rmw_zenoh_cpp
        // `src/detail/rmw_publisher_data.cpp` at `upstream/0.1.9`: the hash
        // field is the constant `TypeHashNotSupported`).
        let humble = "@ros2_lv/0/aac3178e146ba6f1fc6e6a4085e77f21/0/11/MP/%/%rm_w/rm_w/%rm_w%range_0/sensor_msgs::msg::dds_::Range_/TypeHashNotSupported/::,10:,:,:,,";
        let jazzy = humble.replace(
            "TypeHashNotSupported",
            "RIHS01_b42b62562e93cbfe9d42b82fe5994dfa3d63d7d5c90a317981703f7388adff3a",
        );
        let topics = ["/optitrack/rm_c".to_string()];
        let r = |t: &str, zid: &str| recognise_distro(t, 0, zid, "rm_w", &topics);
        assert_eq!(r(humble, "ours"), Some(Distro::Humble));
        assert_eq!(r(&jazzy, "ours"), Some(Distro::Jazzy));
        // Our own tokens, another robot's namespace, another domain, a node token: not the robot.
        assert_eq!(r(humble, "aac3178e146ba6f1fc6e6a4085e77f21"), None);
        assert_eq!(
            r(&humble.replace("/%rm_w/rm_w/", "/%rm_d/rm_d/"), "ours"),
            None
        );
        assert_eq!(recognise_distro(humble, 1, "ours", "rm_w", &topics), None);
        assert_eq!(r("@ros2_lv/0/aac3/0/0/NN/%/%rm_w/robomaster", "ours"), None);
        // A tracker node outside the namespace, on a configured topic.
        let tracker = "@ros2_lv/0/bb/0/3/MP/%/%/optitrack/%optitrack%rm_c/geometry_msgs::msg::dds_::PoseStamped_/TypeHashNotSupported/::,10:,:,:,,";
        assert_eq!(r(tracker, "ours"), Some(Distro::Humble));
        assert_eq!(
            Distro::Humble.hash_field("std_msgs/msg/Bool"),
            Some(HASH_NOT_SUPPORTED)
        );
        assert_eq!(
            Distro::Jazzy.hash_field("std_msgs/msg/Bool"),
            Some("RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9")
        );
        assert_eq!(Distro::Auto.hash_field("std_msgs/msg/Bool"), None);
    }
}
