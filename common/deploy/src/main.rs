//! `crossing-deploy`: makes a crossing's certificates and Zenoh
//! configuration files. See docs/security.md.

use std::path::PathBuf;

use anyhow::{anyhow, Result};
use clap::{Parser, Subcommand};
use crossing_deploy::acl::Identity;
use crossing_deploy::certs::{issue, CertRequest};
use crossing_deploy::zenoh_files::{write, ZenohFiles};

#[derive(Parser)]
#[command(
    version,
    about = "Certificates and Zenoh configurations for one crossing"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Make (or reuse) the deployment's CA in --out and issue a certificate
    /// per identity: ca.pem, ca.key, NAME.pem, NAME.key.
    Certs {
        /// Output directory (the CA is reused if already there).
        #[arg(long)]
        out: PathBuf,
        /// Comma-separated identities (certificate common names).
        #[arg(long, value_delimiter = ',', required = true)]
        names: Vec<String>,
        /// Host name or IP address added to every certificate (repeatable):
        /// what peers put in the endpoints they connect to.
        #[arg(long)]
        san: Vec<String>,
        /// Validity of the issued certificates in days (the CA's: ten times).
        #[arg(long, default_value_t = 365)]
        days: i64,
        /// Replace the CA (every host then needs its new ca.pem and certificate).
        #[arg(long)]
        new_ca: bool,
        /// The CA's common name.
        #[arg(long, default_value = "crossing deployment CA")]
        ca_name: String,
    },
    /// Write one Zenoh configuration (JSON5) per identity: mutual TLS with
    /// the certificates in --certs, deny-by-default access control, limits.
    ZenohConfig {
        /// Directory made by `certs`.
        #[arg(long)]
        certs: PathBuf,
        /// Output directory for NAME.json5.
        #[arg(long)]
        out: PathBuf,
        /// Key prefix of the deployment.
        #[arg(long, default_value = crossing_wire::keys::DEFAULT_PREFIX)]
        prefix: String,
        /// Comma-separated identities, `NAME` or `NAME=ROLE` (roles:
        /// wheelchair, drone, rsu-driver, wheelchair-camera, drone-camera,
        /// tracker, sim-bridge, operator; names starting with `operator`
        /// are operators).
        #[arg(long, value_delimiter = ',', required = true)]
        names: Vec<String>,
        /// `NAME=ENDPOINT` to write into NAME's listen endpoints (repeatable).
        #[arg(long)]
        listen: Vec<String>,
        /// `NAME=ENDPOINT` to write into NAME's connect endpoints (repeatable).
        #[arg(long)]
        connect: Vec<String>,
        /// Leave access control out (only to measure its cost).
        #[arg(long)]
        no_acl: bool,
    },
}

fn pairs(v: &[String], flag: &str) -> Result<Vec<(String, String)>> {
    v.iter()
        .map(|s| {
            s.split_once('=')
                .map(|(a, b)| (a.to_owned(), b.to_owned()))
                .ok_or_else(|| anyhow!("{flag} {s}: expected NAME=ENDPOINT"))
        })
        .collect()
}

fn main() -> Result<()> {
    match Cli::parse().cmd {
        Cmd::Certs {
            out,
            names,
            san,
            days,
            new_ca,
            ca_name,
        } => {
            let files = issue(
                &out,
                &CertRequest {
                    names,
                    sans: san,
                    days,
                    new_ca,
                    ca_name,
                },
            )?;
            println!(
                "{}",
                serde_json::json!({"event": "certs_written", "dir": out, "files": files})
            );
        }
        Cmd::ZenohConfig {
            certs,
            out,
            prefix,
            names,
            listen,
            connect,
            no_acl,
        } => {
            let ids = names
                .iter()
                .map(|n| Identity::parse(n))
                .collect::<Result<Vec<_>>>()?;
            let f = ZenohFiles {
                prefix,
                certs,
                ids,
                listen: pairs(&listen, "--listen")?,
                connect: pairs(&connect, "--connect")?,
                no_acl,
            };
            let files = write(&f, &out)?;
            println!(
                "{}",
                serde_json::json!({"event": "zenoh_configs_written", "files": files})
            );
        }
    }
    Ok(())
}
