//! Bounded recordings through the real binaries: a wheelchair with a tiny
//! `segment_bytes` writes many segments that read back as one recording
//! equal to the live decisions; and a wheelchair whose disk fills keeps
//! deciding, counts what it could not write, and resumes recording when
//! space returns.

use std::path::{Path, PathBuf};
use std::time::Duration;

use crossing_data::segments::list_segments;
use crossing_tests::rig::{Recording, Rig};
use crossing_tests::{bin, serial, strings, temp_dir, wait_until, Proc};

/// `sim-bridge simulate --publish` of a short scenario into the rig (bounded).
fn simulate(rig: &Rig, seconds: f64) -> Proc {
    let mut a = strings(&[
        "simulate",
        "--scenario",
        "passing",
        "--seed",
        "3",
        "--publish",
    ]);
    a.extend(strings(&[
        "--connect",
        &rig.ep.wheelchair,
        "--connect",
        &rig.ep.drone,
        "--prefix",
        &rig.ep.prefix,
        "--lead-ms",
        "500",
        "--duration",
    ]));
    a.push(seconds.to_string());
    Proc::start("simulate", &bin("sim-bridge"), &a, &rig.dir).unwrap()
}

#[test]
fn tiny_segments_read_back_as_one_recording() {
    let _g = serial();
    let cfg = temp_dir("seg-cfg").join("wheelchair.toml");
    std::fs::write(
        &cfg,
        "[record]\nsegment_bytes = 4000\nretention_bytes = 1073741824\ncompress = true\n",
    )
    .unwrap();
    let mut rig = Rig::start("segments", &["--config", cfg.to_str().unwrap()]).unwrap();
    let mut sim = simulate(&rig, 4.0);
    let st = sim.wait_exit(Duration::from_secs(30)).unwrap();
    assert!(st.success(), "simulate failed: {st}");
    let rec = rig.finish().unwrap();
    let dir = rig.record_dir();
    for stream in ["inputs", "decisions"] {
        let segs = list_segments(&dir.join(stream)).unwrap();
        assert!(segs.len() >= 5, "{stream}: only {} segments", segs.len());
        assert!(
            segs.iter().all(|s| s.compressed),
            "{stream}: closed segments are compressed: {segs:?}"
        );
    }
    rec.assert_every_tick();
    assert_eq!(rec.status["record_dropped"], 0, "{}", rec.status);
    assert_eq!(rec.status["record_errors"], 0, "{}", rec.status);
    // Offline replay of the rotated input recording equals the live decisions.
    let report = rec.offline(Some(&cfg));
    let c = &report["comparison"];
    assert_eq!(c["mismatches"], 0, "live and offline differ: {report}");
    assert_eq!(c["compared"], c["recorded_ticks"], "{report}");
    assert_eq!(report["truncated"], serde_json::json!([]), "{report}");
}

/// A small tmpfs, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, size: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(dir).unwrap();
        let ok = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| Tmpfs(dir.to_owned()))
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount").arg(&self.0).status();
    }
}

fn is_root() -> bool {
    std::process::Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// Fills the filesystem of `dir` with one file, to the last byte it takes.
fn fill(path: &Path) {
    use std::io::Write;
    let mut f = std::fs::File::create(path).unwrap();
    let block = vec![0x55u8; 4096];
    while f.write_all(&block).is_ok() {}
    let _ = f.flush();
}

fn status(dir: &Path) -> Option<serde_json::Value> {
    serde_json::from_slice(&std::fs::read(dir.join("status.json")).ok()?).ok()
}

#[test]
fn disk_full_keeps_deciding_counts_and_resumes() {
    let _g = serial();
    if !is_root() {
        assert!(
            std::env::var_os("CI").is_none(),
            "disk-full test needs root (tmpfs mount) in CI"
        );
        eprintln!(
            "SKIPPED disk_full_keeps_deciding_counts_and_resumes: not root (needs a tmpfs mount)"
        );
        return;
    }
    let work = temp_dir("diskfull");
    let mnt = work.join("disk");
    let Some(_fs) = Tmpfs::mount(&mnt, "2m") else {
        assert!(
            std::env::var_os("CI").is_none(),
            "mount -t tmpfs failed in CI"
        );
        eprintln!("SKIPPED disk_full_keeps_deciding_counts_and_resumes: mount -t tmpfs failed");
        return;
    };
    let record = mnt.join("wheelchair");
    std::fs::create_dir_all(&record).unwrap();
    let filler = mnt.join("filler");
    fill(&filler);
    let cfg = work.join("wheelchair.toml");
    // Small segments: the fresh segment after the disk returns is closed
    // and compressed within the test.
    std::fs::write(
        &cfg,
        "[record]\nsegment_bytes = 20000\nretention_bytes = 1000000\n",
    )
    .unwrap();

    let mut rig = Rig::start("diskfull", &[]).unwrap();
    // The rig's wheelchair records on the normal disk; this one on the full tmpfs.
    rig.wheelchair.kill();
    let wa = strings(&[
        "run",
        "--listen",
        &rig.ep.wheelchair,
        "--prefix",
        &rig.ep.prefix,
        "--config",
        cfg.to_str().unwrap(),
        "--record",
        record.to_str().unwrap(),
    ]);
    rig.wheelchair = Proc::start("wheelchair-full", &bin("wheelchair"), &wa, &rig.dir).unwrap();
    // A listener that sees every published decision, recorded off the tmpfs.
    let listened = rig.dir.join("listened");
    let mut ra = strings(&[
        "record",
        "--connect",
        &rig.ep.wheelchair,
        "--prefix",
        &rig.ep.prefix,
    ]);
    ra.extend(strings(&[
        "--duration",
        "9",
        "--out",
        listened.to_str().unwrap(),
    ]));
    let mut listener = Proc::start("listener", &bin("sim-bridge"), &ra, &rig.dir).unwrap();
    let mut sim = simulate(&rig, 7.0);

    // Full disk: recording fails and is counted; status.json cannot be
    // written either, so wait on the time the wheelchair has been up.
    std::thread::sleep(Duration::from_secs(3));
    assert!(rig.wheelchair.alive(), "wheelchair died on a full disk");
    std::fs::remove_file(&filler).unwrap();
    let resumed = wait_until(Duration::from_secs(5), || {
        status(&record).is_some_and(|s| s["record_errors"].as_u64().unwrap_or(0) > 0)
    });
    assert!(
        resumed,
        "no status.json with record_errors after space returned"
    );
    let space_back_ns = crossing_net::session::wall_now().0;
    let st = sim.wait_exit(Duration::from_secs(30)).unwrap();
    assert!(st.success(), "simulate failed: {st}");
    let st = listener.wait_exit(Duration::from_secs(30)).unwrap();
    assert!(st.success(), "sim-bridge record failed: {st}");
    rig.drone.stop(Duration::from_secs(10)).ok();
    rig.wheelchair.stop(Duration::from_secs(10)).unwrap();

    let rec = Recording::read(&record).unwrap();
    let status = &rec.status;
    assert!(status["record_errors"].as_u64().unwrap() > 0, "{status}");
    assert!(status["record_dropped"].as_u64().unwrap() > 0, "{status}");
    // Decisions went on every tick while the disk was full.
    let heard: Vec<crossing_core::policy::Decision> =
        crossing_data::segments::read_recording(&listened.join("decisions.jsonl"))
            .unwrap()
            .events;
    assert!(heard.len() > 500, "only {} decisions heard", heard.len());
    // Every tick heard, but for the rare decision the loaded loopback drops
    // (the decision publisher's congestion control is Drop, by design).
    let span = heard.last().unwrap().tick.0 - heard[0].tick.0 + 1;
    let missing = span - heard.len() as i64;
    assert!(
        missing * 20 <= span,
        "{missing} of {span} published decisions not heard"
    );
    assert_eq!(status["publish_errors"], 0, "{status}");
    // The recording resumed: contiguous decisions after space came back,
    // up to the end.
    let after: Vec<_> = rec
        .decisions
        .iter()
        .filter(|d| d.time.0 > space_back_ns + 1_500_000_000)
        .collect();
    assert!(
        after.len() > 100,
        "only {} decisions recorded after space returned",
        after.len()
    );
    for w in after.windows(2) {
        assert_eq!(
            w[1].tick.0,
            w[0].tick.0 + 1,
            "recording has a gap after resuming"
        );
    }
    // And the full period is missing from it (the drops are real): the
    // listener heard clearly more decisions than the full disk kept.
    assert!(
        rec.decisions.len() + 50 < heard.len(),
        "recorded {} of {} heard decisions although the disk was full",
        rec.decisions.len(),
        heard.len()
    );
}
