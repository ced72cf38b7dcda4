//! AFL++ entry point: runs one of `crossing_fuzz::TARGETS`, named by the
//! environment variable `CROSSING_FUZZ_TARGET`, in AFL's persistent mode.
//! A panic (a violated property) is a crash for AFL. Built and run by
//! `scripts/fuzz-afl.sh`; the targets themselves live in `crossing-fuzz`
//! so that the property runs in CI and this coverage-guided run exercise
//! the same code.

fn main() {
    let name = std::env::var("CROSSING_FUZZ_TARGET").unwrap_or_default();
    let Some(&(_, target)) = crossing_fuzz::TARGETS.iter().find(|(n, _)| *n == name) else {
        let names: Vec<&str> = crossing_fuzz::TARGETS.iter().map(|(n, _)| *n).collect();
        eprintln!(
            "set CROSSING_FUZZ_TARGET to one of {names:?} (got {name:?})"
        );
        std::process::exit(2);
    };
    afl::fuzz!(|data: &[u8]| {
        target(data);
    });
}
