//! The liveliness tokens of zenoh-plugin-ros2dds (zenoh-bridge-ros2dds),
//! with which a bridge announces the routes it serves to the other bridges:
//! a robot's bridge creates a DDS writer for a topic only when some Zenoh
//! peer announces a publisher of it, and a DDS reader when one announces a
//! subscription. Written as `zenoh-plugin-ros2dds/src/liveliness_mgt.rs`
//! (tag `1.10.0` of eclipse-zenoh/zenoh-plugin-ros2dds) writes them:
//!
//! `@/<zenoh_id>/@ros2_lv/MP|MS/<zenoh key>/<ROS type>/<qos>`, with every
//! `/` inside the key and the type written `§`, and the QoS field
//! `<keyless>:<reliability>:<durability>:<history kind>,<depth>[:<user data>]`
//! (`qos_to_key_expr`: keyless topics write nothing before the first `:`;
//! the kinds are cyclors' enum values; a bridge of Iron or later appends
//! the writer's USER_DATA, `typehash=RIHS01_...;`).

/// What the plugin writes for a `/` inside a token field.
pub const SLASH_REPLACEMENT: &str = "§";

/// cyclors `dds_reliability_kind_t::DDS_RELIABILITY_RELIABLE`.
const RELIABLE: u8 = 1;
/// cyclors `dds_durability_kind_t::DDS_DURABILITY_VOLATILE`.
const VOLATILE: u8 = 0;
/// cyclors `dds_history_kind_t::DDS_HISTORY_KEEP_LAST`.
const KEEP_LAST: u8 = 0;

/// Which side of a route a token announces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// A publisher (`MP`): the robot's bridge writes its samples to DDS.
    Publisher,
    /// A subscription (`MS`): the robot's bridge reads the topic from DDS.
    Subscription,
}

/// The QoS field of a keyless, reliable, volatile, keep-last-`depth` topic,
/// with `type_hash` as USER_DATA when given (Iron and later).
pub fn qos_field(depth: u32, type_hash: Option<&str>) -> String {
    let mut q = format!(":{RELIABLE}:{VOLATILE}:{KEEP_LAST},{depth}");
    if let Some(h) = type_hash {
        q.push_str(&format!(":typehash={h};"));
    }
    q
}

/// The token of a route: `zenoh_id` as Zenoh prints it, `zenoh_key` the
/// topic's key (`rm_w/crossing/safe_to_cross`), `ros_type` as
/// `std_msgs/msg/Bool`.
pub fn route_token(
    route: Route,
    zenoh_id: &str,
    zenoh_key: &str,
    ros_type: &str,
    qos: &str,
) -> String {
    let k = match route {
        Route::Publisher => "MP",
        Route::Subscription => "MS",
    };
    format!(
        "@/{zenoh_id}/@ros2_lv/{k}/{}/{}/{qos}",
        zenoh_key.replace('/', SLASH_REPLACEMENT),
        ros_type.replace('/', SLASH_REPLACEMENT)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shapes `liveliness_mgt.rs` at tag 1.10.0 declares
    /// (`ke_liveliness_pub: "@/${zenoh_id:*}/@ros2_lv/MP/${ke:*}/${typ:*}/${qos_ke:*}"`)
    /// and its `test_qos_key_expr` (`":::"` default, `":1::"` reliable,
    /// `":::0,3"` keep last 3).
    #[test]
    fn tokens_have_the_plugins_shape() {
        let t = route_token(
            Route::Publisher,
            "aac3178e146ba6f1fc6e6a4085e77f21",
            "rm_w/crossing/safe_to_cross",
            "std_msgs/msg/Bool",
            &qos_field(10, None),
        );
        assert_eq!(
            t,
            "@/aac3178e146ba6f1fc6e6a4085e77f21/@ros2_lv/MP/rm_w§crossing§safe_to_cross/std_msgs§msg§Bool/:1:0:0,10"
        );
        let parts: Vec<&str> = t.split('/').collect();
        assert_eq!(parts.len(), 7, "each field is one chunk: {t}");
        assert_eq!((parts[0], parts[2], parts[3]), ("@", "@ros2_lv", "MP"));
        let qos: Vec<&str> = parts[6].split(':').collect();
        assert_eq!(
            qos.len(),
            4,
            "at least 4 elements between ':' (key_expr_to_qos)"
        );
        assert_eq!(qos[0], "", "keyless");
        let s = route_token(
            Route::Subscription,
            "z",
            "rm_w/range_0",
            "sensor_msgs/msg/Range",
            &qos_field(10, Some("RIHS01_ab")),
        );
        assert_eq!(
            s,
            "@/z/@ros2_lv/MS/rm_w§range_0/sensor_msgs§msg§Range/:1:0:0,10:typehash=RIHS01_ab;"
        );
    }
}
