//! The mutation fuzz loop behind every parser's fuzz test, on the stable toolchain and without a
//! fuzzing engine: seeded mutations of a valid input, each case run under `catch_unwind` and
//! timed, and a watchdog that aborts the process when one case hangs.
//!
//! Each crate's fuzz test includes this file with `#[path = "../../../tests/fuzz/mod.rs"]`, so
//! one copy serves them all. The generator is SplitMix64 (Steele, Lea & Flood 2014), written
//! here because `deploy` has no random-number dependency and the loop must be the same
//! everywhere.
//!
//! Environment:
//! - `FORESIGHT_FUZZ_CASES`: number of cases (default: each test's own, a few thousand); the
//!   long runs recorded in BENCHMARKS.md set it to 1,000,000;
//! - `FORESIGHT_FUZZ_SEED`: another seed (default 1);
//! - `FORESIGHT_FUZZ_CASE`: run only this case index, to replay a reported failure.
//!
//! Case k draws its mutations from its own stream (seed, k), so a reported case index is
//! enough to replay it.

#![allow(dead_code)]

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A case slower than this counts as a hang (the parsers take microseconds).
pub const HANG: Duration = Duration::from_secs(1);
/// A case running this long is stopped by aborting the process, naming the case.
pub const ABORT_AFTER: Duration = Duration::from_secs(60);

/// SplitMix64: a tiny, fast, well-mixed 64-bit generator, deterministic for a seed.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut x = self.0;
        x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        x ^ (x >> 31)
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// True with probability p.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Number of cases: `FORESIGHT_FUZZ_CASES`, else `default`.
pub fn cases(default: usize) -> usize {
    std::env::var("FORESIGHT_FUZZ_CASES")
        .ok()
        .and_then(|s| s.replace('_', "").parse().ok())
        .unwrap_or(default)
}

fn env_u64(name: &str) -> Option<u64> {
    std::env::var(name).ok().and_then(|s| s.parse().ok())
}

/// Integers that often sit on a parser's edges, as little-endian u64.
const EDGE_U64: [u64; 10] = [
    0,
    1,
    7,
    8,
    0x7f,
    0xffff_ffff,
    1 << 32,
    i64::MAX as u64,
    1 << 63,
    u64::MAX,
];

/// Texts that often sit on a text parser's edges: special floats, huge and tiny numbers,
/// separators, brackets, quotes, multi-byte characters and control characters.
pub const EDGE_TOKENS: [&str; 40] = [
    "nan",
    "NaN",
    "inf",
    "-inf",
    "infinity",
    "1e308",
    "-1e308",
    "1e309",
    "1e-320",
    "0",
    "-0",
    "-1",
    "4294967296",
    "18446744073709551616",
    "99999999999999999999999999999999999999",
    "0.0000000000000000000000000000001",
    "1e1000000",
    "0x10",
    "+1",
    "1_000",
    "",
    " ",
    ",",
    ",,",
    "\n",
    "\r\n",
    "\t",
    "\"",
    "'",
    "=",
    "#",
    "[",
    "]",
    "{",
    "}",
    "[[x]]",
    "true",
    "é",
    "\u{0}",
    "\u{feff}",
];

/// 1 to 4 byte-level mutations: bit flips, random and edge bytes, an edge u64 written over 8
/// bytes, truncation, deleted, duplicated and inserted ranges. The result stays under
/// `max_len` bytes.
pub fn mutate_bytes(rng: &mut Rng, input: &[u8], max_len: usize) -> Vec<u8> {
    let mut b = input.to_vec();
    for _ in 0..1 + rng.below(4) {
        if b.is_empty() {
            b.push(rng.next_u64() as u8);
            continue;
        }
        let i = rng.below(b.len());
        match rng.below(8) {
            0 => b[i] ^= 1 << rng.below(8),
            1 => b[i] = rng.next_u64() as u8,
            2 => b[i] = *rng.pick(&[0u8, 0xff, 0x7f, 0x80, b'-', b'e', b'.']),
            3 => {
                let v = rng.pick(&EDGE_U64).to_le_bytes();
                for (k, x) in v.iter().enumerate() {
                    if let Some(slot) = b.get_mut(i + k) {
                        *slot = *x;
                    }
                }
            }
            4 => b.truncate(i),
            5 => {
                let end = (i + 1 + rng.below(64)).min(b.len());
                b.drain(i..end);
            }
            6 => {
                let end = (i + 1 + rng.below(256)).min(b.len());
                let copy = b[i..end].to_vec();
                let at = rng.below(b.len() + 1);
                b.splice(at..at, copy);
            }
            _ => {
                let n = 1 + rng.below(16);
                let noise: Vec<u8> = (0..n).map(|_| rng.next_u64() as u8).collect();
                b.splice(i..i, noise);
            }
        }
    }
    b.truncate(max_len);
    b
}

/// Byte offsets where `text` may be cut: char boundaries.
fn boundary(text: &str, rng: &mut Rng) -> usize {
    let mut i = rng.below(text.len() + 1);
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Spans of `text` between separators (`,`, `=`, whitespace, quotes, brackets, `:`, `\`).
fn tokens(text: &str) -> Vec<(usize, usize)> {
    let sep = |c: char| {
        c.is_whitespace() || matches!(c, ',' | '=' | '"' | '\\' | '[' | ']' | '{' | '}' | ':')
    };
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in text.char_indices() {
        match (sep(c), start) {
            (true, Some(s)) => {
                out.push((s, i));
                start = None;
            }
            (false, None) => start = Some(i),
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, text.len()));
    }
    out
}

/// 1 to 4 text-level mutations: a token replaced by an edge token, one of `extra` or a random
/// number; a token or line deleted, duplicated or moved; an edge token inserted; a digit
/// changed; the text truncated; or (rarely) a byte mutation read back lossily. The result
/// stays under `max_len` bytes.
pub fn mutate_text(rng: &mut Rng, input: &str, extra: &[&str], max_len: usize) -> String {
    let mut s = input.to_string();
    for _ in 0..1 + rng.below(4) {
        let toks = tokens(&s);
        match rng.below(10) {
            0..=2 if !toks.is_empty() => {
                let (a, b) = *rng.pick(&toks);
                let with = match rng.below(4) {
                    0 if !extra.is_empty() => rng.pick(extra).to_string(),
                    1 => format!("{}", rng.range(-1e6, 1e6)),
                    2 => format!("{:e}", f64::from_bits(rng.next_u64())),
                    _ => rng.pick(&EDGE_TOKENS).to_string(),
                };
                s.replace_range(a..b, &with);
            }
            3 if !toks.is_empty() => {
                let (a, b) = *rng.pick(&toks);
                s.replace_range(a..b, "");
            }
            4 => {
                let at = boundary(&s, rng);
                let what = if !extra.is_empty() && rng.chance(0.5) {
                    rng.pick(extra)
                } else {
                    rng.pick(&EDGE_TOKENS)
                };
                s.insert_str(at, what);
            }
            5 => {
                let mut lines: Vec<String> = s.split('\n').map(str::to_string).collect();
                let i = rng.below(lines.len());
                match rng.below(4) {
                    0 => {
                        lines.remove(i);
                    }
                    1 => {
                        let most = if rng.chance(0.1) { 200 } else { 3 };
                        let copies = 1 + rng.below(most);
                        for _ in 0..copies {
                            lines.insert(i, lines[i].clone());
                        }
                    }
                    2 => {
                        let j = rng.below(lines.len());
                        lines.swap(i, j);
                    }
                    _ => lines.insert(i, String::new()),
                }
                s = lines.join("\n");
            }
            6 => {
                let digits: Vec<usize> = s
                    .char_indices()
                    .filter(|(_, c)| c.is_ascii_digit())
                    .map(|(i, _)| i)
                    .collect();
                if !digits.is_empty() {
                    let i = *rng.pick(&digits);
                    let d = (b'0' + rng.below(10) as u8) as char;
                    s.replace_range(i..i + 1, &d.to_string());
                }
            }
            7 => {
                let at = boundary(&s, rng);
                s.truncate(at);
            }
            8 if !toks.is_empty() => {
                let (a, b) = *rng.pick(&toks);
                let copy = s[a..b].to_string();
                let at = boundary(&s, rng);
                s.insert_str(at, &copy);
            }
            _ => {
                let b = mutate_bytes(rng, s.as_bytes(), max_len);
                s = String::from_utf8_lossy(&b).into_owned();
            }
        }
        if s.len() > max_len {
            let mut at = max_len;
            while !s.is_char_boundary(at) {
                at -= 1;
            }
            s.truncate(at);
        }
    }
    s
}

/// A mutation of a safetensors file: half the time byte-level anywhere, half the time
/// text-level inside the JSON header (where Foresight's metadata is), with the 8-byte length
/// prefix rewritten to fit (or, sometimes, left stale).
pub fn mutate_safetensors(rng: &mut Rng, input: &[u8], extra: &[&str]) -> Vec<u8> {
    let max_len = 2 * input.len() + 64;
    let Some(n) = input
        .get(..8)
        .map(|h| u64::from_le_bytes(h.try_into().expect("8 bytes")) as usize)
        .filter(|&n| n <= input.len() - 8)
    else {
        return mutate_bytes(rng, input, max_len);
    };
    if rng.chance(0.5) {
        return mutate_bytes(rng, input, max_len);
    }
    let header = String::from_utf8_lossy(&input[8..8 + n]).into_owned();
    let header = mutate_text(rng, &header, extra, 4 * n + 64);
    let len = if rng.chance(0.9) { header.len() } else { n };
    let mut out = Vec::with_capacity(8 + header.len() + input.len() - 8 - n);
    out.extend_from_slice(&(len as u64).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(&input[8 + n..]);
    if rng.chance(0.1) {
        let at = rng.below(out.len() + 1);
        out.truncate(at);
    }
    out
}

/// What one fuzz run found.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub name: String,
    pub cases: usize,
    /// Cases the parser accepted (the rest it refused with a typed error).
    pub accepted: usize,
    pub panics: usize,
    /// Cases slower than [`HANG`].
    pub hangs: usize,
    /// The first [`MAX_NAMED`] panicking or hanging cases, for `FORESIGHT_FUZZ_CASE`.
    pub bad: Vec<usize>,
    pub slowest: Duration,
    pub elapsed: Duration,
}

/// How many bad cases a summary names.
pub const MAX_NAMED: usize = 10;

impl Summary {
    fn name_bad(&mut self, k: usize) {
        if self.bad.len() < MAX_NAMED && !self.bad.contains(&k) {
            self.bad.push(k);
        }
    }
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "fuzz {}: {} cases, {} accepted, {} panics, {} hangs (> {:?}), slowest case {:.2} ms, \
             {:.1} s ({:.0} cases/s){}",
            self.name,
            self.cases,
            self.accepted,
            self.panics,
            self.hangs,
            HANG,
            1e3 * self.slowest.as_secs_f64(),
            self.elapsed.as_secs_f64(),
            self.cases as f64 / self.elapsed.as_secs_f64().max(1e-9),
            if self.bad.is_empty() {
                String::new()
            } else {
                format!(
                    "; replay with FORESIGHT_FUZZ_CASE=k for k in {:?}",
                    self.bad
                )
            }
        )
    }
}

/// Run `check` on `cases(default_cases)` inputs made by `mutate` from the valid `seed_input`
/// (one input or several to choose from).
///
/// `check` returns whether the parser accepted the input (it should assert whatever an
/// accepted result must satisfy); a panic inside it is caught, counted and its case named,
/// and the loop goes on. A case running longer than [`ABORT_AFTER`] aborts the process with
/// its index. The summary is printed to stderr and returned; the caller asserts on it.
pub fn run<S: ?Sized, I>(
    name: &str,
    default_cases: usize,
    seed_input: &S,
    mutate: impl Fn(&mut Rng, &S) -> I,
    check: impl Fn(&I) -> bool,
) -> Summary {
    let seed = env_u64("FORESIGHT_FUZZ_SEED").unwrap_or(1);
    let only = env_u64("FORESIGHT_FUZZ_CASE").map(|k| k as usize);
    let n = if only.is_some() {
        1
    } else {
        cases(default_cases)
    };
    let start = Instant::now();
    // Watchdog: the current case and when it started (ms since `start`).
    let current = Arc::new(AtomicU64::new(0));
    let began_ms = Arc::new(AtomicU64::new(0));
    let done = Arc::new(AtomicBool::new(false));
    let watchdog = {
        let (current, began_ms, done) = (current.clone(), began_ms.clone(), done.clone());
        let name = name.to_string();
        std::thread::spawn(move || {
            while !done.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(100));
                let now = start.elapsed().as_millis() as u64;
                let since = now.saturating_sub(began_ms.load(Ordering::Relaxed));
                if !done.load(Ordering::Relaxed) && since > ABORT_AFTER.as_millis() as u64 {
                    eprintln!(
                        "fuzz {name}: case {} has run for {since} ms: a hang; replay with \
                         FORESIGHT_FUZZ_CASE={}",
                        current.load(Ordering::Relaxed),
                        current.load(Ordering::Relaxed)
                    );
                    std::process::abort();
                }
            }
        })
    };
    let mut s = Summary {
        name: name.to_string(),
        cases: n,
        accepted: 0,
        panics: 0,
        hangs: 0,
        bad: Vec::new(),
        slowest: Duration::ZERO,
        elapsed: Duration::ZERO,
    };
    for i in 0..n {
        let k = only.unwrap_or(i);
        let mut rng = Rng::new(seed ^ (k as u64).wrapping_mul(0xd134_2543_de82_ef95));
        let input = mutate(&mut rng, seed_input);
        current.store(k as u64, Ordering::Relaxed);
        began_ms.store(start.elapsed().as_millis() as u64, Ordering::Relaxed);
        let t = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| check(&input)));
        let took = t.elapsed();
        s.slowest = s.slowest.max(took);
        if took > HANG {
            s.hangs += 1;
            s.name_bad(k);
        }
        match outcome {
            Ok(true) => s.accepted += 1,
            Ok(false) => {}
            Err(_) => {
                s.panics += 1;
                s.name_bad(k);
            }
        }
    }
    done.store(true, Ordering::Relaxed);
    let _ = watchdog.join();
    s.elapsed = start.elapsed();
    eprintln!("{s}");
    s
}

/// The assertions every fuzz test makes on its summary: no panic, no hang, and some inputs
/// refused (a fuzzer whose every mutation is accepted is not reaching the parser's checks).
pub fn assert_clean(s: &Summary) {
    assert_eq!(s.panics, 0, "{s}");
    assert_eq!(s.hangs, 0, "{s}");
    assert!(s.cases == 1 || s.accepted < s.cases, "{s}");
}
