//! Thread set-up for training: an explicit rayon pool for the parallel work (plant runs, models
//! trained side by side), and candle's matrix products kept on one thread.
//!
//! candle sizes its matmul parallelism from the `RAYON_NUM_THREADS` environment variable and
//! offers no other setting. On these small tensors one thread is fastest, and parallelism comes
//! from training models side by side instead. [`configure`] therefore builds the global rayon
//! pool first, with the threads asked for, and only then sets the variable to 1, so that it
//! affects candle alone. Results do not depend on either count (tested).

/// Builds the global rayon pool with `threads` workers (default: every core, or a
/// `RAYON_NUM_THREADS` the user set) and keeps candle's matmul on one thread. Call it once,
/// before any other thread exists; returns the pool size.
pub fn configure(threads: Option<usize>) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads
        .filter(|&n| n > 0)
        .or_else(|| {
            std::env::var("RAYON_NUM_THREADS")
                .ok()
                .and_then(|s| s.parse().ok())
                .filter(|&n: &usize| n > 0)
        })
        .unwrap_or(cores);
    // An error only means the pool already exists, which is fine.
    let _ = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global();
    std::env::set_var("RAYON_NUM_THREADS", "1");
    rayon::current_num_threads()
}
