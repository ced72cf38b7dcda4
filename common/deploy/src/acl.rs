//! Who may do what on a deployment's keys: roles, and the Zenoh access
//! control block that enforces them, deny by default.
//!
//! Zenoh applies a session's block to what the session *receives* from a
//! remote (ingress), keyed on the remote's certificate common name. So the
//! wheelchair itself refuses a put on the drone's key from anything but
//! the drone's certificate, whether the message comes peer to peer or
//! through a router. Reading (subscribing, querying) is allowed to every
//! identity of the deployment; writing (put, liveliness tokens, queryables
//! and their replies) only on the identity's own keys, except in an
//! observer's session, which accepts every key under the prefix from the
//! router ([`Role::relays_all_to`]): the block differs per session. Egress
//! is open towards identities of the deployment (they passed mutual TLS);
//! nothing is allowed for a remote without a known common name.

use anyhow::{bail, Result};
use crossing_wire::keys::Keys;
use serde_json::{json, Value};

/// What an identity is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The wheelchair agent: decisions, its belief, its liveliness, its status.
    Wheelchair,
    /// The drone agent: its estimates, its liveliness, its status.
    Drone,
    /// The roadside unit's driver: RSU ranges and range estimates.
    RsuDriver,
    /// The wheelchair's camera node (frames, camera estimates, previews).
    WheelchairCamera,
    /// The drone's camera node (frames, camera-derived distances, previews).
    DroneCamera,
    /// The ground-truth tracker (recorded for scoring, never decided on).
    Tracker,
    /// `sim-bridge` replay/simulate: every sensor driver at once. For
    /// tests and demonstrations, never on a real crossing.
    SimBridge,
    /// An operator station: may subscribe and query, never put.
    Operator,
    /// The operator station's Zenoh router (`sim-bridge router`): it relays
    /// to observers every key under the prefix (decisions, estimates,
    /// truth, frames, liveliness, status replies), so observers' sessions
    /// accept all of those from it. In the robots' sessions it may write
    /// only what the wheelchair writes (its decisions, its liveliness,
    /// status replies), no sensor key and no drone key: a compromised
    /// router can mislead observers, never the decider.
    Router,
}

impl Role {
    /// Every role, for help texts.
    pub const ALL: [(&'static str, Role); 9] = [
        ("wheelchair", Role::Wheelchair),
        ("drone", Role::Drone),
        ("rsu-driver", Role::RsuDriver),
        ("wheelchair-camera", Role::WheelchairCamera),
        ("drone-camera", Role::DroneCamera),
        ("tracker", Role::Tracker),
        ("sim-bridge", Role::SimBridge),
        ("operator", Role::Operator),
        ("router", Role::Router),
    ];

    /// The role called `s`.
    pub fn parse(s: &str) -> Result<Role> {
        match Self::ALL.iter().find(|(n, _)| *n == s) {
            Some((_, r)) => Ok(*r),
            None => {
                let names: Vec<&str> = Self::ALL.iter().map(|(n, _)| *n).collect();
                bail!("unknown role `{s}` (roles: {})", names.join(", "))
            }
        }
    }

    /// The role an identity has when none is given: its name, or
    /// `operator` for names starting with `operator`.
    pub fn of_name(name: &str) -> Result<Role> {
        if name.starts_with("operator") {
            return Ok(Role::Operator);
        }
        Role::parse(name).map_err(|_| {
            anyhow::anyhow!("no role for `{name}`: name it after a role or write `{name}=ROLE`")
        })
    }

    /// Keys this role may put on.
    pub fn puts(self, k: &Keys) -> Vec<String> {
        let rsu = [k.rsu_ranges(), k.rsu_estimate()];
        let wcam = [
            k.wheelchair_camera_estimate(),
            k.wheelchair_camera_frame(),
            k.wheelchair_camera_preview(),
        ];
        let dcam = [
            k.drone_camera_input(),
            k.drone_camera_frame(),
            k.drone_camera_preview(),
        ];
        match self {
            Role::Wheelchair | Role::Router => vec![k.decision(), k.belief()],
            Role::Drone => vec![k.drone_estimate()],
            Role::RsuDriver => rsu.to_vec(),
            Role::WheelchairCamera => wcam.to_vec(),
            Role::DroneCamera => dcam.to_vec(),
            Role::Tracker => vec![k.truth()],
            Role::SimBridge => rsu
                .into_iter()
                .chain(wcam)
                .chain(dcam)
                .chain([k.truth()])
                .collect(),
            Role::Operator => vec![],
        }
    }

    /// Liveliness tokens this role may declare.
    pub fn tokens(self, k: &Keys) -> Vec<String> {
        match self {
            Role::Wheelchair | Role::Router => vec![format!("{}/**", k.wheelchair_alive())],
            Role::Drone => vec![format!("{}/**", k.drone_alive())],
            _ => vec![],
        }
    }

    /// Whether a session of role `local` accepts a remote of this role
    /// writing every key under the prefix: only an observer, from the
    /// router (it relays every channel to the operator's clients). An
    /// observer decides nothing; every session that decides (a robot's)
    /// holds the router to [`Role::puts`] and [`Role::tokens`].
    pub fn relays_all_to(self, local: Role) -> bool {
        self == Role::Router && local == Role::Operator
    }
}

/// One identity of the deployment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    /// Certificate common name (also the status key's agent id).
    pub name: String,
    /// What it may do.
    pub role: Role,
}

impl Identity {
    /// Parses `name` or `name=role`.
    pub fn parse(s: &str) -> Result<Identity> {
        let (name, role) = match s.split_once('=') {
            Some((n, r)) => (n, Role::parse(r)?),
            None => (s, Role::of_name(s)?),
        };
        crate::certs::check_name(name)?;
        Ok(Identity {
            name: name.to_owned(),
            role,
        })
    }
}

const READ: [&str; 4] = [
    "declare_subscriber",
    "query",
    "declare_liveliness_subscriber",
    "liveliness_query",
];
const ALL_MESSAGES: [&str; 9] = [
    "put",
    "delete",
    "declare_subscriber",
    "query",
    "declare_queryable",
    "reply",
    "liveliness_token",
    "declare_liveliness_subscriber",
    "liveliness_query",
];

/// The `access_control` block of a session of role `local` in a
/// deployment with these identities: what it accepts from each remote.
pub fn access_control(prefix: &str, ids: &[Identity], local: Role) -> Value {
    let k = Keys::new(prefix);
    let all = format!("{}/**", prefix.trim_end_matches('/'));
    let mut rules = vec![
        json!({"id": "read", "messages": READ, "flows": ["ingress"],
               "permission": "allow", "key_exprs": [all]}),
        json!({"id": "send", "messages": ALL_MESSAGES, "flows": ["egress"],
               "permission": "allow", "key_exprs": [all]}),
    ];
    let mut subjects = Vec::new();
    let mut policies = Vec::new();
    for id in ids {
        let n = &id.name;
        let mut own = vec!["read".to_string(), "send".to_string()];
        let relay = id.role.relays_all_to(local);
        let puts = if relay {
            vec![all.clone()]
        } else {
            id.role.puts(&k)
        };
        if !puts.is_empty() {
            rules.push(json!({"id": format!("{n}-put"), "messages": ["put"],
                "flows": ["ingress"], "permission": "allow", "key_exprs": puts}));
            own.push(format!("{n}-put"));
        }
        let tokens = if relay {
            vec![all.clone()]
        } else {
            id.role.tokens(&k)
        };
        if !tokens.is_empty() {
            // Replies too: a liveliness query (a subscriber's history) is
            // answered with the tokens.
            rules.push(
                json!({"id": format!("{n}-alive"), "messages": ["liveliness_token", "reply"],
                "flows": ["ingress"], "permission": "allow", "key_exprs": tokens}),
            );
            own.push(format!("{n}-alive"));
        }
        if id.role != Role::Operator {
            // A router relays every agent's status queryable and replies.
            let status = match id.role {
                Role::Router => k.status("*"),
                _ => k.status(n),
            };
            rules.push(json!({"id": format!("{n}-status"),
                "messages": ["declare_queryable", "reply"], "flows": ["ingress"],
                "permission": "allow", "key_exprs": [status]}));
            own.push(format!("{n}-status"));
        }
        if id.role == Role::Drone {
            // The clock exchange (issue 12): the drone answers the
            // wheelchair's clock queries (querying is reading: allowed).
            rules.push(json!({"id": format!("{n}-clock"),
                "messages": ["declare_queryable", "reply"], "flows": ["ingress"],
                "permission": "allow", "key_exprs": [k.drone_clock()]}));
            own.push(format!("{n}-clock"));
        }
        subjects.push(json!({"id": n, "cert_common_names": [n]}));
        policies.push(json!({"id": n, "rules": own, "subjects": [n]}));
    }
    json!({
        "enabled": true,
        "default_permission": "deny",
        "rules": rules,
        "subjects": subjects,
        "policies": policies,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identities_take_their_role_from_their_name_or_an_explicit_one() {
        assert_eq!(Identity::parse("drone").unwrap().role, Role::Drone);
        assert_eq!(Identity::parse("operator-7").unwrap().role, Role::Operator);
        assert_eq!(
            Identity::parse("rsu2=rsu-driver").unwrap().role,
            Role::RsuDriver
        );
        assert!(Identity::parse("mallory").is_err());
        assert!(Identity::parse("x=king").is_err());
    }

    #[test]
    fn an_operator_may_put_nothing_and_the_drone_only_its_estimates() {
        let k = Keys::new("site");
        assert!(Role::Operator.puts(&k).is_empty());
        assert_eq!(
            Role::Drone.puts(&k),
            vec!["site/drone/estimate".to_string()]
        );
        assert!(!Role::Drone.puts(&k).contains(&k.rsu_estimate()));
        assert!(!Role::SimBridge.puts(&k).contains(&k.drone_estimate()));
        assert!(!Role::SimBridge.puts(&k).contains(&k.decision()));
        // The router relays the wheelchair's outputs, never a sensor's or the drone's.
        assert_eq!(Role::Router.puts(&k), vec![k.decision(), k.belief()]);
        assert_eq!(Identity::parse("router").unwrap().role, Role::Router);
    }

    /// The key expressions that `local`'s session lets the router write
    /// with `message`.
    fn router_may(local: Role, message: &str) -> Vec<String> {
        let ids: Vec<Identity> = ["wheelchair", "drone", "router", "operator", "sim-bridge"]
            .iter()
            .map(|n| Identity::parse(n).unwrap())
            .collect();
        let acl = access_control("site", &ids, local);
        let policy = acl["policies"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["id"] == "router")
            .unwrap();
        let mut keys = Vec::new();
        for id in policy["rules"].as_array().unwrap() {
            let rule = acl["rules"]
                .as_array()
                .unwrap()
                .iter()
                .find(|r| r["id"] == *id)
                .unwrap();
            let ingress = rule["flows"]
                .as_array()
                .unwrap()
                .contains(&json!("ingress"));
            let has = rule["messages"]
                .as_array()
                .unwrap()
                .contains(&json!(message));
            if ingress && has {
                keys.extend(
                    rule["key_exprs"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|k| k.as_str().unwrap().to_owned()),
                );
            }
        }
        keys
    }

    #[test]
    fn a_compromised_router_can_mislead_observers_never_the_decider() {
        let k = Keys::new("site");
        // The robots' sessions: from the router only the wheelchair's own
        // outputs, no sensor key, no drone key.
        for robot in [Role::Wheelchair, Role::Drone] {
            assert_eq!(
                router_may(robot, "put"),
                vec![k.decision(), k.belief()],
                "{robot:?}"
            );
            assert_eq!(
                router_may(robot, "liveliness_token"),
                vec![format!("{}/**", k.wheelchair_alive())],
                "{robot:?}"
            );
        }
        // An observer's session: every key under the prefix, so the view
        // gets the estimates, truth and frames through the router.
        assert_eq!(
            router_may(Role::Operator, "put"),
            vec!["site/**".to_string()]
        );
        assert!(router_may(Role::Operator, "liveliness_token").contains(&"site/**".to_string()));
        // Reading stays allowed to every identity; nothing else widens.
        assert!(!Role::Wheelchair.relays_all_to(Role::Router));
        assert!(!Role::Operator.relays_all_to(Role::Router));
    }
}
