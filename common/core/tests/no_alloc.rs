//! The decider's event path allocates nothing once the caller's sink has
//! capacity: a counting global allocator watches this thread.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use crossing_core::danger::Kinematics;
use crossing_core::policy::{Decider, Decision, Measurement, PolicyConfig};
use crossing_core::{Meters, MetersPerSecond, MetersPerSecond2, Source, TimeNs};

struct Counting;

// Both per thread: tests run in parallel, and each counts only its own.
thread_local! {
    static WATCHING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    if WATCHING.with(Cell::get) {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn counted(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    WATCHING.with(|w| w.set(true));
    f();
    WATCHING.with(|w| w.set(false));
    ALLOCATIONS.with(Cell::get) - before
}

/// Every source every 10 ms, raw RSU (the wheelchair's estimator runs) and
/// cameras with rates; the car approaches and recedes; the clock every ms;
/// a refusal now and then; a liveliness flap.
fn events(d: &mut Decider, out: &mut Vec<Decision>, from_ms: i64, to_ms: i64) {
    for t in from_ms..to_ms {
        let now = TimeNs(t * 1_000_000);
        d.on_clock(now, out);
        if t % 10 == 0 {
            let dist = 1.0 + (t % 4000) as f64 * 1e-3;
            for s in Source::ALL {
                let m = Measurement {
                    source: s,
                    epoch: 1,
                    seq: t as u64,
                    time: TimeNs(now.0 - 500_000),
                    distance: Meters(if t % 770 == 0 { 400.0 } else { dist }),
                    kinematics: (s != Source::Range).then_some(Kinematics {
                        distance: Meters(dist),
                        speed: MetersPerSecond(0.6),
                        acceleration: MetersPerSecond2(0.1),
                    }),
                    observed: crossing_core::measurement::Observed::Car,
                };
                let _ = d.on_measurement(&m, now, out);
            }
        }
        if t % 1500 == 0 {
            d.on_drone_liveliness(t % 3000 != 0, now, out);
        }
        out.clear();
    }
}

#[test]
fn no_allocation_per_event_after_warm_up() {
    let mut d = Decider::new(PolicyConfig::default());
    let mut out: Vec<Decision> = Vec::with_capacity(1024);
    events(&mut d, &mut out, 0, 2000);
    let n = counted(|| events(&mut d, &mut out, 2000, 12_000));
    assert_eq!(n, 0, "allocations on the event path");
    assert!(d.counters().decisions > 900);
    // A clock fault (grid restart) allocates nothing either.
    let n = counted(|| {
        d.on_clock(TimeNs(5_000_000_000), &mut out);
        d.on_clock(TimeNs(500_000_000_000), &mut out);
    });
    assert_eq!(n, 0);
    // The counter works: a fresh Vec is seen.
    let n = counted(|| {
        let v: Vec<u8> = Vec::with_capacity(8);
        std::hint::black_box(v);
    });
    assert_eq!(n, 1);
}

/// The tracking fusion too: its filter is boxed, and the per-tick copy
/// reuses the box. (A clock fault rebuilds the state and may allocate the
/// two filters anew: a rare event, not the event path.)
#[test]
fn no_allocation_per_event_with_the_tracking_fusion() {
    let cfg = PolicyConfig {
        fusion: crossing_core::fusion::FusionMethod::Tracking,
        ..PolicyConfig::default()
    };
    let mut d = Decider::new(cfg);
    let mut out: Vec<Decision> = Vec::with_capacity(1024);
    events(&mut d, &mut out, 0, 2000);
    let n = counted(|| events(&mut d, &mut out, 2000, 12_000));
    assert_eq!(n, 0, "allocations on the tracking event path");
    assert!(d.counters().decisions > 900);
    assert!(d.tracker().is_some_and(|t| t.has_track()));
}
