//! Set-up shared by eval's integration tests: a silent evaluation set-up and thread pools of a
//! chosen size (for the thread-independence checks).

#![allow(dead_code)]

use eval::Setup;
use sim::Profile;

fn quiet(_: &str, _: usize, _: usize) {}

/// An evaluation on `profile` with evaluation seed `seed` and no progress reports.
pub fn setup(profile: &Profile, seed: u64) -> Setup<'_> {
    Setup {
        profile,
        seed,
        progress: &quiet,
    }
}

/// `f` run on a rayon pool of `threads` threads.
pub fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}
