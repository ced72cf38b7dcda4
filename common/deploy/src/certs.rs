//! A deployment's certificate authority and its leaf certificates (rcgen).
//!
//! Files in the output directory: `ca.pem` (the CA certificate every host
//! trusts), `ca.key` (the CA's private key: keep it off the robots),
//! `<name>.pem` and `<name>.key` per identity. The certificate's common
//! name is the identity: Zenoh's access control matches it
//! (`cert_common_names`). Every leaf is valid for both TLS client and
//! server use, as a Zenoh peer both listens and connects.

use std::path::Path;

use anyhow::{bail, Context, Result};
use rcgen::{
    BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair,
    KeyUsagePurpose,
};
use time::{Duration, OffsetDateTime};

/// What to issue.
#[derive(Debug, Clone)]
pub struct CertRequest {
    /// Identities (certificate common names), e.g. `wheelchair`, `drone`.
    pub names: Vec<String>,
    /// Subject alternative names added to every certificate besides its own
    /// name (host names or IP addresses its peers connect to; a peer with
    /// `verify_name_on_connect` checks the endpoint's host against these).
    pub sans: Vec<String>,
    /// Validity of leaf certificates, in days from now.
    pub days: i64,
    /// Make a new CA even if `ca.pem`/`ca.key` exist (otherwise they are
    /// reused, which is how leaves are rotated).
    pub new_ca: bool,
    /// The CA's common name.
    pub ca_name: String,
}

/// A valid identity: a non-empty DNS-label-like name (it becomes a file
/// name, a common name and a key-expression chunk).
pub fn check_name(n: &str) -> Result<()> {
    let ok = !n.is_empty()
        && n.len() <= 63
        && n.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if !ok {
        bail!("identity `{n}`: use 1-63 characters among a-z, A-Z, 0-9, '-' and '_'");
    }
    Ok(())
}

fn write_private(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o600))
            .with_context(|| format!("restricting {}", path.display()))?;
    }
    Ok(())
}

fn ca_params(name: &str, days: i64) -> Result<CertificateParams> {
    let mut p = CertificateParams::new(Vec::<String>::new())?;
    p.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
    p.distinguished_name.push(DnType::CommonName, name);
    p.key_usages = vec![
        KeyUsagePurpose::DigitalSignature,
        KeyUsagePurpose::KeyCertSign,
        KeyUsagePurpose::CrlSign,
    ];
    let now = OffsetDateTime::now_utc();
    p.not_before = now - Duration::hours(1);
    p.not_after = now + Duration::days(days);
    Ok(p)
}

/// Loads the CA in `dir`, or makes one (also when `new_ca`).
fn ca(dir: &Path, req: &CertRequest) -> Result<Issuer<'static, KeyPair>> {
    let (cert_path, key_path) = (dir.join("ca.pem"), dir.join("ca.key"));
    if !req.new_ca && cert_path.exists() && key_path.exists() {
        let key = KeyPair::from_pem(&std::fs::read_to_string(&key_path)?)
            .with_context(|| format!("reading {}", key_path.display()))?;
        let pem = std::fs::read_to_string(&cert_path)?;
        return Issuer::from_ca_cert_pem(&pem, key)
            .with_context(|| format!("reading {}", cert_path.display()));
    }
    // A CA outlives its leaves: ten times their validity.
    let params = ca_params(&req.ca_name, req.days.saturating_mul(10))?;
    let key = KeyPair::generate()?;
    let cert = params.self_signed(&key)?;
    std::fs::write(&cert_path, cert.pem())?;
    write_private(&key_path, &key.serialize_pem())?;
    Ok(Issuer::new(params, key))
}

/// Issues the certificates of `req` into `dir` (created if needed).
/// Returns the files written.
pub fn issue(dir: &Path, req: &CertRequest) -> Result<Vec<String>> {
    if req.names.is_empty() {
        bail!("--names: at least one identity");
    }
    if req.days <= 0 {
        bail!("--days must be positive");
    }
    for n in &req.names {
        check_name(n)?;
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let issuer = ca(dir, req)?;
    let mut written = vec!["ca.pem".to_string(), "ca.key".to_string()];
    for name in &req.names {
        let mut sans = vec![name.clone()];
        sans.extend(req.sans.iter().cloned());
        let mut p = CertificateParams::new(sans)
            .with_context(|| format!("subject alternative names of {name}"))?;
        p.distinguished_name.push(DnType::CommonName, name.as_str());
        p.use_authority_key_identifier_extension = true;
        p.key_usages = vec![
            KeyUsagePurpose::DigitalSignature,
            KeyUsagePurpose::KeyEncipherment,
        ];
        p.extended_key_usages = vec![
            ExtendedKeyUsagePurpose::ServerAuth,
            ExtendedKeyUsagePurpose::ClientAuth,
        ];
        let now = OffsetDateTime::now_utc();
        p.not_before = now - Duration::hours(1);
        p.not_after = now + Duration::days(req.days);
        let key = KeyPair::generate()?;
        let cert = p.signed_by(&key, &issuer)?;
        std::fs::write(dir.join(format!("{name}.pem")), cert.pem())?;
        write_private(&dir.join(format!("{name}.key")), &key.serialize_pem())?;
        written.push(format!("{name}.pem"));
        written.push(format!("{name}.key"));
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(names: &[&str]) -> CertRequest {
        CertRequest {
            names: names.iter().map(|s| s.to_string()).collect(),
            sans: vec!["127.0.0.1".into(), "localhost".into()],
            days: 30,
            new_ca: false,
            ca_name: "test CA".into(),
        }
    }

    #[test]
    fn issues_a_ca_and_leaves_and_reuses_the_ca_for_rotation() {
        let dir =
            std::env::temp_dir().join(format!("crossing-deploy-certs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        issue(&dir, &req(&["wheelchair", "drone"])).unwrap();
        let ca1 = std::fs::read_to_string(dir.join("ca.pem")).unwrap();
        let leaf1 = std::fs::read_to_string(dir.join("drone.pem")).unwrap();
        assert!(ca1.contains("BEGIN CERTIFICATE"));
        assert!(std::fs::read_to_string(dir.join("drone.key"))
            .unwrap()
            .contains("PRIVATE KEY"));
        issue(&dir, &req(&["drone"])).unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("ca.pem")).unwrap(), ca1);
        assert_ne!(
            std::fs::read_to_string(dir.join("drone.pem")).unwrap(),
            leaf1
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn refuses_names_that_cannot_be_identities() {
        for bad in ["", "a/b", "drone*", "x y", "é"] {
            assert!(check_name(bad).is_err(), "{bad:?}");
        }
        assert!(check_name("rsu-driver_2").is_ok());
    }
}
