//! Helpers for the integration tests: locating the recorded run and the
//! built binaries, free loopback ports, child processes that are always
//! killed, and bounded waits.
//!
//! Nothing here imitates the system under test: the tests spawn the real
//! `wheelchair`, `drone` and `sim-bridge` binaries and talk to them only
//! through Zenoh, their files and their exit codes.

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

pub mod netlab;
pub mod rig;

/// The recorded run, by [`crossing_data::dataset::recorded_run_for_tests`]: `None`
/// (with a loud warning) when missing outside CI; a panic in CI.
pub fn dataset_path() -> Option<PathBuf> {
    crossing_data::dataset::recorded_run_for_tests(&workspace())
}

/// Whether `python3` imports every module of `modules` (the Python side
/// of a test: rosbags, mcap, ...). In CI a missing module is a failure;
/// elsewhere the test is reported skipped
/// ([`crossing_data::dataset::report_skip`]) and should return.
pub fn python_ready(modules: &[&str]) -> bool {
    let ok = std::process::Command::new("python3")
        .args(["-c", &format!("import {}", modules.join(", "))])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !ok {
        let need = modules.join(", ");
        assert!(
            std::env::var_os("CI").is_none(),
            "python3 with {need} is required in CI (scripts/setup.sh)"
        );
        crossing_data::dataset::report_skip(&format!(
            "python3 lacks one of {need}; run scripts/setup.sh"
        ));
    }
    ok
}

/// The arguments `v` as owned strings (for [`Proc::start`] and the rig).
pub fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

static SERIAL: Mutex<()> = Mutex::new(());

/// Holds the test binary's one lock: the tests of a binary that start
/// agents, bind ports or use the machine's namespaces run one at a time.
/// A test that panicked while holding it does not poison it for the next.
pub fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|p| p.into_inner())
}

/// Runs a command to completion within `timeout` (killed after it), with
/// its stdout and stderr.
pub fn run_bounded(cmd: &mut std::process::Command, timeout: Duration) -> std::process::Output {
    let mut child = cmd
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    use std::io::Read;
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let to = std::thread::spawn(move || {
        let mut b = Vec::new();
        let _ = out.read_to_end(&mut b);
        b
    });
    let te = std::thread::spawn(move || {
        let mut b = Vec::new();
        let _ = err.read_to_end(&mut b);
        b
    });
    let t0 = Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if t0.elapsed() > timeout {
            let _ = child.kill();
            let st = child.wait().unwrap();
            let e = te.join().unwrap();
            panic!(
                "{cmd:?} did not finish within {timeout:?} ({st}); stderr: {}",
                String::from_utf8_lossy(&e)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    std::process::Output {
        status,
        stdout: to.join().unwrap(),
        stderr: te.join().unwrap(),
    }
}

/// The workspace root.
pub fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A built binary of the workspace, from the same profile as this test.
pub fn bin(name: &str) -> PathBuf {
    // target/<profile>/deps/<test>-<hash>  ->  target/<profile>/<name>
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(Path::parent).expect("target dir");
    let p = dir.join(name);
    assert!(
        p.exists(),
        "{} is missing: build the binaries first (cargo build --release --workspace)",
        p.display()
    );
    p
}

/// A loopback TCP port that was free a moment ago, chosen below the
/// kernel's ephemeral range (32768 and up): a port from that range can be
/// taken meanwhile by any outgoing connection, even by a client's own
/// connection attempt to it (a TCP self-connect), before the test's
/// listener binds it.
pub fn free_port() -> u16 {
    use std::sync::atomic::{AtomicU32, Ordering};
    static NEXT: AtomicU32 = AtomicU32::new(0);
    let seed = std::process::id().wrapping_mul(2_654_435_761) ^ rand_seed();
    for _ in 0..200 {
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let port = 20_000 + (seed.wrapping_add(n.wrapping_mul(7_919)) % 12_000) as u16;
        if TcpListener::bind(("127.0.0.1", port)).is_ok() {
            return port;
        }
    }
    panic!("no free loopback port between 20000 and 32000")
}

fn rand_seed() -> u32 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0)
}

/// A fresh directory under the system temp dir.
pub fn temp_dir(label: &str) -> PathBuf {
    static N: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("crossing-{label}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// A child process that is SIGKILLed when dropped (tests never leak
/// processes): the workspace's one supervisor, [`crossing_proc::Proc`].
pub use crossing_proc::Proc;

/// Polls `f` every 20 ms until it returns true or `timeout` passes.
pub fn wait_until(timeout: Duration, mut f: impl FnMut() -> bool) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < timeout {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    f()
}

/// Sleeps until the wall clock reads `t_ns` (UNIX ns); returns at once if past.
pub fn sleep_until_wall(t_ns: i64) {
    let now = crossing_net::session::wall_now().0;
    if t_ns > now {
        std::thread::sleep(Duration::from_nanos((t_ns - now) as u64));
    }
}

/// The host's wall clock against its monotonic clock, to tell a test that
/// the wall clock was stepped (NTP on a freshly booted machine) while it ran.
///
/// Every agent lives on the wall clock (sample stamps, the tick grid), so a
/// step in the middle of a live run makes that run's decisions differ from
/// another run's for a reason outside the system under test; a slew changes
/// both clocks alike and is not seen here.
#[derive(Debug, Clone, Copy)]
pub struct HostClock {
    wall_minus_mono_ns: i128,
}

impl HostClock {
    /// Reads both clocks now.
    pub fn now() -> HostClock {
        static BASE: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
        let mono = BASE.get_or_init(Instant::now).elapsed().as_nanos() as i128;
        let wall = i128::from(crossing_net::session::wall_now().0);
        HostClock {
            wall_minus_mono_ns: wall - mono,
        }
    }

    /// How far the wall clock was stepped since `self` (ms; positive: forward).
    pub fn step_ms(&self) -> i64 {
        ((HostClock::now().wall_minus_mono_ns - self.wall_minus_mono_ns) / 1_000_000) as i64
    }

    /// Whether the wall clock was stepped by more than 100 ms since `self`.
    pub fn stepped(&self) -> bool {
        self.step_ms().abs() > 100
    }
}

/// Runs the workspace binary `name` with `args` to completion (killed
/// after five minutes) and returns its stdout; a failure to start or a
/// failure status panics with the command line and the binary's stderr.
pub fn run_ok<S: AsRef<std::ffi::OsStr>>(name: &str, args: &[S]) -> Vec<u8> {
    let out = run_bounded(
        std::process::Command::new(bin(name)).args(args),
        Duration::from_secs(300),
    );
    let shown: Vec<String> = args
        .iter()
        .map(|a| a.as_ref().to_string_lossy().into_owned())
        .collect();
    assert!(
        out.status.success(),
        "{name} {shown:?} failed ({}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// A deployment's mutual-TLS files, made as an installer makes them:
/// `crossing-deploy certs` (a CA and one certificate per identity, for
/// `127.0.0.1`, valid two days) into `DIR/certs`, then `crossing-deploy
/// zenoh-config` (one Zenoh file per identity) into `DIR/zenoh`.
#[derive(Debug, Clone)]
pub struct TlsFiles {
    /// `ca.pem`, `<name>.pem`, `<name>.key`.
    pub certs: PathBuf,
    /// `<name>.json5`.
    pub zenoh: PathBuf,
}

impl TlsFiles {
    /// Makes the files of `identities` (`NAME` or `NAME=ROLE`, as
    /// `zenoh-config --names` takes them) for key prefix `prefix`, with a
    /// CA named `ca_name` (crossing-deploy's default when `None`).
    pub fn make(dir: &Path, prefix: &str, identities: &[&str], ca_name: Option<&str>) -> TlsFiles {
        let certs = dir.join("certs");
        let zenoh = dir.join("zenoh");
        let names: Vec<&str> = identities
            .iter()
            .map(|i| i.split_once('=').map_or(*i, |(n, _)| n))
            .collect();
        let mut a: Vec<String> = strings(&["certs", "--out"]);
        a.push(certs.display().to_string());
        a.extend(strings(&[
            "--names",
            &names.join(","),
            "--san",
            "127.0.0.1",
            "--days",
            "2",
        ]));
        if let Some(ca) = ca_name {
            a.extend(strings(&["--ca-name", ca]));
        }
        run_ok("crossing-deploy", &a);
        let mut z: Vec<String> = strings(&["zenoh-config", "--certs"]);
        z.push(certs.display().to_string());
        z.push("--out".into());
        z.push(zenoh.display().to_string());
        z.extend(strings(&[
            "--prefix",
            prefix,
            "--names",
            &identities.join(","),
        ]));
        run_ok("crossing-deploy", &z);
        TlsFiles { certs, zenoh }
    }

    /// The Zenoh file of identity `name`.
    pub fn file(&self, name: &str) -> PathBuf {
        self.zenoh.join(format!("{name}.json5"))
    }
}

/// `wheelchair evaluate --format json` of the dataset `csv`, parsed.
pub fn evaluate_json(csv: &Path) -> serde_json::Value {
    let out = run_ok(
        "wheelchair",
        &[
            "evaluate".as_ref(),
            "--format".as_ref(),
            "json".as_ref(),
            csv.as_os_str(),
        ],
    );
    serde_json::from_slice(&out).expect("wheelchair evaluate prints JSON")
}

/// Runs `wheelchair evaluate CSV --plot DIR` and checks that each of
/// `figures` is a PNG with content (over 10 kB); removes DIR afterwards.
pub fn assert_evaluate_plots(csv: &Path, label: &str, figures: &[&str]) {
    let dir = temp_dir(label);
    run_ok(
        "wheelchair",
        &[
            "evaluate".as_ref(),
            csv.as_os_str(),
            "--plot".as_ref(),
            dir.as_os_str(),
        ],
    );
    for f in figures {
        let bytes = std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{f} is a PNG");
        assert!(
            bytes.len() > 10_000,
            "{f} has content ({} bytes)",
            bytes.len()
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}

/// Plays `camera` (`video:PATH` or `images:DIR`) through `sim-bridge
/// frames` as `robot`'s frames to the node listening on `connect`, to its
/// end (bounded by `timeout`); returns the `frames_end` counts and whether
/// the command succeeded.
pub fn play_frames(
    dir: &Path,
    name: &str,
    robot: &str,
    camera: &str,
    connect: &str,
    prefix: &str,
    timeout: Duration,
) -> (serde_json::Value, bool) {
    let a = strings(&[
        "frames",
        "--robot",
        robot,
        "--camera",
        camera,
        "--connect",
        connect,
        "--prefix",
        prefix,
    ]);
    let mut p = Proc::start(name, &bin("sim-bridge"), &a, dir).expect("starting sim-bridge frames");
    let end = p.wait_json("frames_end", timeout).expect("frames_end");
    let ok = p
        .wait_exit(Duration::from_secs(10))
        .expect("sim-bridge frames exits")
        .success();
    (end["counts"].clone(), ok)
}
