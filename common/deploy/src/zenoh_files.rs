//! One Zenoh configuration file (JSON5) per identity of a deployment:
//! mutual TLS with the deployment's CA, the shared access-control block
//! ([`crate::acl`]), the project's session defaults and receive limit
//! ([`crossing_net::session::DEFAULT_SETTINGS`]), and a per-key payload
//! limit on the small-message keys.
//!
//! The same files serve `tls/` and `quic/` endpoints: Zenoh's QUIC link
//! reads its certificates from the same `transport/link/tls` section.
//! Endpoints can be written into a file (`--listen NAME=ENDPOINT`) or given
//! on each binary's command line (`--listen`/`--connect` override the file).

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use crossing_wire::keys::Keys;
use serde_json::{json, Value};

use crate::acl::{access_control, Identity};

/// What to write.
#[derive(Debug, Clone)]
pub struct ZenohFiles {
    /// The deployment's key prefix.
    pub prefix: String,
    /// Directory with `ca.pem` and `<name>.pem`/`<name>.key`.
    pub certs: PathBuf,
    /// The identities (each gets `<out>/<name>.json5`).
    pub ids: Vec<Identity>,
    /// Endpoints each identity listens on (`(name, endpoint)`).
    pub listen: Vec<(String, String)>,
    /// Endpoints each identity connects to.
    pub connect: Vec<(String, String)>,
    /// Leave access control out (for measuring its cost; never deploy so).
    pub no_acl: bool,
}

fn abs(p: &Path) -> Result<String> {
    let a = std::fs::canonicalize(p).with_context(|| format!("{} is missing", p.display()))?;
    a.to_str()
        .map(str::to_owned)
        .ok_or_else(|| anyhow!("{} is not UTF-8", a.display()))
}

/// The configuration of identity `id`, as a JSON value.
pub fn config_for(f: &ZenohFiles, id: &Identity) -> Result<Value> {
    let ca = abs(&f.certs.join("ca.pem"))?;
    let cert = abs(&f.certs.join(format!("{}.pem", id.name)))?;
    let key = abs(&f.certs.join(format!("{}.key", id.name)))?;
    let eps = |v: &[(String, String)]| -> Vec<String> {
        v.iter()
            .filter(|(n, _)| *n == id.name)
            .map(|(_, e)| e.clone())
            .collect()
    };
    let mut c = json!({
        "mode": "peer",
        "listen": {"endpoints": eps(&f.listen)},
        "connect": {"endpoints": eps(&f.connect)},
        "scouting": {"multicast": {"enabled": false}},
        "transport": {"link": {"tls": {
            "root_ca_certificate": ca,
            "listen_private_key": key,
            "listen_certificate": cert,
            "connect_private_key": key,
            "connect_certificate": cert,
            "enable_mtls": true,
            "verify_name_on_connect": true,
            "close_link_on_expiration": true,
        }}},
    });
    for (path, v) in crossing_net::session::DEFAULT_SETTINGS {
        let v: Value = zenoh_value(v)?;
        set_path(&mut c, path, v);
    }
    let k = Keys::new(&f.prefix);
    let small = [
        k.rsu_ranges(),
        k.rsu_estimate(),
        k.wheelchair_camera_estimate(),
        k.drone_camera_input(),
        k.drone_estimate(),
        k.decision(),
        k.belief(),
        k.truth(),
    ];
    c["low_pass_filter"] = json!([{
        "id": "small-messages",
        "flows": ["ingress"],
        "messages": ["put"],
        "key_exprs": small,
        "size_limit": crossing_wire::wire::MAX_MESSAGE_BYTES,
    }, {
        "id": "frames",
        "flows": ["ingress"],
        "messages": ["put"],
        "key_exprs": [
            k.wheelchair_camera_frame(),
            k.drone_camera_frame(),
            k.wheelchair_camera_preview(),
            k.drone_camera_preview(),
        ],
        "size_limit": crossing_wire::wire::MAX_FRAME_BYTES + 1024,
    }]);
    if !f.no_acl {
        c["access_control"] = access_control(&f.prefix, &f.ids, id.role);
    }
    Ok(c)
}

/// The project's defaults are JSON5 snippets; the ones used are plain JSON
/// except for unquoted object keys, which this quotes.
fn zenoh_value(v: &str) -> Result<Value> {
    if let Ok(x) = serde_json::from_str(v) {
        return Ok(x);
    }
    let quoted = v
        .replace("{ ", "{ \"")
        .replace(", ", ", \"")
        .replace(": ", "\": ");
    serde_json::from_str(&quoted).map_err(|e| anyhow!("default {v}: {e}"))
}

fn set_path(root: &mut Value, path: &str, v: Value) {
    let mut cur = root;
    let parts: Vec<&str> = path.split('/').collect();
    for p in &parts[..parts.len() - 1] {
        if !cur.get(*p).is_some_and(Value::is_object) {
            cur[*p] = json!({});
        }
        cur = &mut cur[*p];
    }
    cur[parts[parts.len() - 1]] = v;
}

/// Writes `<out>/<name>.json5` for every identity, each checked by parsing
/// it as Zenoh would. Returns the paths.
pub fn write(f: &ZenohFiles, out: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut written = Vec::new();
    for id in &f.ids {
        let c = config_for(f, id)?;
        let text = format!(
            "// Zenoh configuration of `{}` ({:?}) for prefix `{}`.\n\
             // Written by crossing-deploy zenoh-config; see docs/security.md.\n{}\n",
            id.name,
            id.role,
            f.prefix,
            serde_json::to_string_pretty(&c)?
        );
        let p = out.join(format!("{}.json5", id.name));
        std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
        zenoh::Config::from_file(&p)
            .map_err(|e| anyhow!("Zenoh refuses the generated {}: {e}", p.display()))?;
        written.push(p);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certs::{issue, CertRequest};

    #[test]
    fn written_files_are_accepted_by_zenoh_and_hold_tls_acl_and_limits() {
        let dir = std::env::temp_dir().join(format!("crossing-deploy-zf-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let names = ["wheelchair", "drone", "operator"];
        issue(
            &dir.join("certs"),
            &CertRequest {
                names: names.iter().map(|s| s.to_string()).collect(),
                sans: vec!["127.0.0.1".into()],
                days: 1,
                new_ca: false,
                ca_name: "t".into(),
            },
        )
        .unwrap();
        let f = ZenohFiles {
            prefix: "site".into(),
            certs: dir.join("certs"),
            ids: names.iter().map(|n| Identity::parse(n).unwrap()).collect(),
            listen: vec![("wheelchair".into(), "tls/127.0.0.1:7447".into())],
            connect: vec![],
            no_acl: false,
        };
        let files = write(&f, &dir.join("zenoh")).unwrap();
        assert_eq!(files.len(), 3);
        let c = zenoh::Config::from_file(&files[0]).unwrap();
        assert_eq!(
            c.get_json("transport/link/tls/enable_mtls").unwrap(),
            "true"
        );
        assert_eq!(
            c.get_json("access_control/default_permission").unwrap(),
            "\"deny\""
        );
        assert_eq!(
            c.get_json("transport/link/rx/max_message_size").unwrap(),
            crossing_net::session::MAX_ZENOH_MESSAGE_BYTES.to_string()
        );
        assert_eq!(c.get_json("transport/link/tx/lease").unwrap(), "2000");
        assert!(c
            .get_json("listen/endpoints")
            .unwrap()
            .contains("tls/127.0.0.1:7447"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
