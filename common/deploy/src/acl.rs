//! Who may do what on a deployment's keys: roles, and the Zenoh access
//! control block that enforces them, deny by default.
//!
//! Every session of the deployment gets the same block, and Zenoh applies
//! it to what each session *receives* from a remote (ingress), keyed on the
//! remote's certificate common name. So the wheelchair itself refuses a put
//! on the drone's key from anything but the drone's certificate, whether
//! the message comes peer to peer or through a router. Reading
//! (subscribing, querying) is allowed to every identity of the deployment;
//! writing (put, liveliness tokens, queryables and their replies) only on
//! the identity's own keys. Egress is open towards identities of the
//! deployment (they passed mutual TLS); nothing is allowed for a remote
//! without a known common name.

use anyhow::{bail, Result};
use crossing_wire::keys::Keys;
use serde_json::{json, Value};

/// What an identity is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The wheelchair agent: decisions, its liveliness, its status.
    Wheelchair,
    /// The drone agent: its estimates, its liveliness, its status.
    Drone,
    /// The roadside unit's driver: RSU ranges and range estimates.
    RsuDriver,
    /// The wheelchair's camera node (frames and camera estimates).
    WheelchairCamera,
    /// The drone's camera node (frames and camera-derived distances).
    DroneCamera,
    /// The ground-truth tracker (recorded for scoring, never decided on).
    Tracker,
    /// `sim-bridge` replay/simulate: every sensor driver at once. For
    /// tests and demonstrations, never on a real crossing.
    SimBridge,
    /// An operator station: may subscribe and query, never put.
    Operator,
    /// The operator station's Zenoh router (`sim-bridge router`): it relays
    /// to observers what the wheelchair writes (decisions, its liveliness,
    /// every agent's status replies), so observers' sessions must accept
    /// those from it. It may write no sensor key and no drone key, so the
    /// robots refuse anything else coming through it: a compromised router
    /// can mislead observers, never the decider.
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
        let wcam = [k.wheelchair_camera_estimate(), k.wheelchair_camera_frame()];
        let dcam = [k.drone_camera_input(), k.drone_camera_frame()];
        match self {
            Role::Wheelchair | Role::Router => vec![k.decision()],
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

/// The `access_control` block for a deployment with these identities.
pub fn access_control(prefix: &str, ids: &[Identity]) -> Value {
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
        let puts = id.role.puts(&k);
        if !puts.is_empty() {
            rules.push(json!({"id": format!("{n}-put"), "messages": ["put"],
                "flows": ["ingress"], "permission": "allow", "key_exprs": puts}));
            own.push(format!("{n}-put"));
        }
        let tokens = id.role.tokens(&k);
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
        assert_eq!(Role::Router.puts(&k), vec![k.decision()]);
        assert_eq!(Identity::parse("router").unwrap().role, Role::Router);
    }
}
