//! The laboratory's network: three namespaces (feed, wheelchair, drone)
//! joined by three veth pairs with their addresses, the drone namespace's
//! nftables table that faults add rules to, `tc` on the drone<->wheelchair
//! link, and cleanup (a [`Lab`]'s Drop, and deletion of stale `cfl-*`
//! namespaces whose owning process is gone).
//!
//! Every address (10.200.{1,2,3}.0/24) exists only on these veth ends and
//! no namespace has a default route: nothing leaves the laboratory.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use anyhow::{bail, Context, Result};

/// Namespace name prefix of this laboratory.
pub const NS_PREFIX: &str = "cfl-";

pub(crate) fn sh(args: &[&str]) -> Result<()> {
    let out = Command::new(args[0])
        .args(&args[1..])
        .stdin(Stdio::null())
        .output()
        .with_context(|| format!("running {}", args.join(" ")))?;
    if !out.status.success() {
        bail!(
            "`{}` failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(())
}

pub(crate) fn sh_stdin(args: &[&str], input: &str) -> Result<()> {
    use std::io::Write;
    let mut c = Command::new(args[0])
        .args(&args[1..])
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .with_context(|| format!("running {}", args.join(" ")))?;
    c.stdin
        .take()
        .context("stdin")?
        .write_all(input.as_bytes())?;
    let out = c.wait_with_output()?;
    if !out.status.success() {
        bail!(
            "`{}` failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    Ok(())
}

/// The network namespaces currently present.
pub fn netns_list() -> Result<Vec<String>> {
    let out = Command::new("ip").args(["netns", "list"]).output()?;
    Ok(String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
        .collect())
}

fn kill_ns_processes(ns: &str) {
    if let Ok(out) = Command::new("ip").args(["netns", "pids", ns]).output() {
        for pid in String::from_utf8_lossy(&out.stdout).split_whitespace() {
            if pid.parse::<u32>().is_ok() {
                // Only processes inside our own namespace: ones we started.
                let _ = Command::new("kill").args(["-KILL", pid]).status();
            }
        }
    }
}

fn delete_ns(ns: &str) {
    kill_ns_processes(ns);
    for _ in 0..20 {
        if Command::new("ip")
            .args(["netns", "del", ns])
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
        {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Deletes `cfl-<pid>-*` namespaces whose owner is gone (all of them with
/// `all`), killing the processes inside first. Returns how many.
pub fn cleanup_stale(all: bool) -> Result<usize> {
    let mut n = 0;
    for ns in netns_list()? {
        let Some(rest) = ns.strip_prefix(NS_PREFIX) else {
            continue;
        };
        let owner: Option<u32> = rest.split('-').next().and_then(|p| p.parse().ok());
        let alive = owner
            .is_some_and(|p| p != std::process::id() && Path::new(&format!("/proc/{p}")).exists());
        if all || !alive {
            delete_ns(&ns);
            n += 1;
        }
    }
    Ok(n)
}

/// Three namespaces: feed `f`, wheelchair `w`, drone `d`.
///
/// | link | f side | w side | d side |
/// |------|--------|--------|--------|
/// Three namespaces: feed `f`, wheelchair `w`, drone `d`.
///
/// | link | f side | w side | d side |
/// |------|--------|--------|--------|
/// | f-w  | 10.200.1.1 (`fw`) | 10.200.1.2 (`wf`) | |
/// | f-d  | 10.200.2.1 (`fd`) | | 10.200.2.2 (`df`) |
/// | w-d  | | 10.200.3.1 (`wd`) | 10.200.3.2 (`dw`) |
pub struct Lab {
    /// Feed namespace.
    pub f: String,
    /// Wheelchair namespace.
    pub w: String,
    /// Drone namespace.
    pub d: String,
}

/// The wheelchair's address on the feed link.
pub const WC_FEED_IP: &str = "10.200.1.2";
/// The drone's address on the feed link.
pub const DRONE_FEED_IP: &str = "10.200.2.2";
/// The wheelchair's address on the drone<->wheelchair link.
pub const WC_LINK_IP: &str = "10.200.3.1";

impl Lab {
    /// Creates the namespaces of run `n` of this process.
    pub fn new(n: usize) -> Result<Lab> {
        let p = std::process::id();
        let lab = Lab {
            f: format!("{NS_PREFIX}{p}-{n}f"),
            w: format!("{NS_PREFIX}{p}-{n}w"),
            d: format!("{NS_PREFIX}{p}-{n}d"),
        };
        for ns in [&lab.f, &lab.w, &lab.d] {
            sh(&["ip", "netns", "add", ns])?;
        }
        // From here on the guard deletes whatever was made.
        for (a, an, aip, b, bn, bip) in [
            (&lab.f, "fw", "10.200.1.1", &lab.w, "wf", WC_FEED_IP),
            (&lab.f, "fd", "10.200.2.1", &lab.d, "df", DRONE_FEED_IP),
            (&lab.w, "wd", WC_LINK_IP, &lab.d, "dw", "10.200.3.2"),
        ] {
            sh(&[
                "ip", "link", "add", "name", an, "netns", a, "type", "veth", "peer", "name", bn,
                "netns", b,
            ])?;
            for (ns, dev, ip) in [(a, an, aip), (b, bn, bip)] {
                sh(&[
                    "ip",
                    "-n",
                    ns,
                    "addr",
                    "add",
                    &format!("{ip}/24"),
                    "dev",
                    dev,
                ])?;
                sh(&["ip", "-n", ns, "link", "set", dev, "up"])?;
            }
        }
        for ns in [&lab.f, &lab.w, &lab.d] {
            sh(&["ip", "-n", ns, "link", "set", "lo", "up"])?;
        }
        // The drone namespace filters the w-d link: input and output hooks.
        sh_stdin(
            &["ip", "netns", "exec", &lab.d, "nft", "-f", "-"],
            "table inet cfl {\n chain in { type filter hook input priority 0; policy accept; }\n \
             chain out { type filter hook output priority 0; policy accept; }\n}\n",
        )?;
        Ok(lab)
    }

    /// Applies an nft script inside the drone namespace.
    pub fn nft(&self, rule: &str) -> Result<()> {
        sh_stdin(&["ip", "netns", "exec", &self.d, "nft", "-f", "-"], rule)
    }

    /// Drops drone->wheelchair (`out`) and/or wheelchair->drone (`inp`) packets,
    /// all of them (`pct` = 100) or a random share.
    pub fn drop(&self, out: bool, inp: bool, pct: u8) -> Result<()> {
        let cond = if pct >= 100 {
            String::new()
        } else {
            format!("numgen random mod 100 < {pct} ")
        };
        let mut r = String::new();
        if out {
            r += &format!("add rule inet cfl out oifname \"dw\" {cond}drop\n");
        }
        if inp {
            r += &format!("add rule inet cfl in iifname \"dw\" {cond}drop\n");
        }
        self.nft(&r)
    }

    /// Removes every drop rule.
    pub fn heal_nft(&self) -> Result<()> {
        self.nft("flush chain inet cfl in\nflush chain inet cfl out\n")
    }

    /// A `rate` token bucket on both ends of the link (`None`: removed).
    pub fn tbf(&self, rate_kbit: Option<u32>) -> Result<()> {
        for (ns, dev) in [(&self.d, "dw"), (&self.w, "wd")] {
            if let Some(kbit) = rate_kbit {
                let rate = format!("{kbit}kbit");
                sh(&[
                    "tc", "-n", ns, "qdisc", "add", "dev", dev, "root", "tbf", "rate", &rate,
                    "burst", "1600", "latency", "200ms",
                ])?;
            } else {
                sh(&["tc", "-n", ns, "qdisc", "del", "dev", dev, "root"])?;
            }
        }
        Ok(())
    }
}

impl Drop for Lab {
    fn drop(&mut self) {
        for ns in [&self.f, &self.w, &self.d] {
            delete_ns(ns);
        }
    }
}
