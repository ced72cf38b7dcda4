//! Reads a rosbag2 recording through `crossing_ros2::bag::open` and prints
//! one JSON line: messages per recorded type, data bytes, the reading time
//! and this process's peak RSS (`VmHWM`). tests/tests/bags.rs runs it as
//! the child whose memory it bounds.
//!
//! Usage: `bag_read BAG`

use std::collections::BTreeMap;
use std::time::Instant;

fn peak_rss_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()
}

fn main() {
    let Some(path) = std::env::args_os().nth(1) else {
        eprintln!("usage: bag_read BAG");
        std::process::exit(2);
    };
    let t0 = Instant::now();
    let mut by_type: BTreeMap<String, u64> = BTreeMap::new();
    let (mut messages, mut bytes, mut unordered, mut last) = (0u64, 0u64, 0u64, i64::MIN);
    let mut reader = match crossing_ros2::bag::open(std::path::Path::new(&path)) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    while let Some(m) = reader.next() {
        let m = match m {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(1);
            }
        };
        messages += 1;
        bytes += m.data.len() as u64;
        unordered += u64::from(m.time_ns < last);
        last = m.time_ns;
        *by_type.entry(m.ros_type).or_default() += 1;
        reader.recycle(m.data);
    }
    let read_s = t0.elapsed().as_secs_f64();
    let c = reader.counters();
    println!(
        "{}",
        serde_json::json!({
            "messages": messages, "by_type": by_type, "data_bytes": bytes,
            "unordered": unordered, "not_cdr": c.not_cdr, "read_s": read_s,
            "vm_hwm_kb": peak_rss_kb(),
        })
    );
}
