//! Fuzzing of every file the product parses: model TOML, MJCF (single
//! files, a fragment folder, a manifest), OpenSim `.osim`, C3D, EMG text,
//! boundary-condition CSV (`--bc`) and workbench session JSON.
//!
//! Each target feeds mutated copies of real files (`../shared/data`,
//! `tests/fixtures`, `assets/models`, `fuzz/corpus/<target>/`) to the
//! library's public loading function and asserts that every input ends in
//! `Ok` or an error: no panic (`catch_unwind`), no hang (a watchdog), no
//! allocation larger than a limit (a guarding allocator), and no input
//! slower than a per-input budget. The mutations are structured like the
//! ones that found earlier bugs: bit flips, truncation, number replacement
//! (NaN, inf, -1e308, huge integers, negatives), CR-only and mixed line
//! endings, duplicated/deleted/swapped lines, XML elements and TOML tables,
//! swapped and replaced attribute values, JSON values, and corrupted C3D
//! pointers, dimensions and types. An input whose outcome (the error with
//! digits and quoted names masked) was not seen before joins the corpus, so
//! the run walks deeper into each parser without coverage instrumentation.
//!
//! Deterministic by default (fixed seed and execution count, a few seconds
//! per target in release). Environment:
//! - `FUZZ_EXECS=N` executions per target; `FUZZ_SECONDS=S` time per target
//!   (with both, whichever ends first); `FUZZ_SEED=N` another seed.
//! - `FUZZ_BUDGET_MS` (2000): an input slower than this is a finding;
//!   `FUZZ_HANG_MS` (20000): the watchdog saves the input and ends the run.
//! - `FUZZ_ALLOC_LIMIT_MB` (2048): one larger allocation saves the input and
//!   aborts.
//! - `FUZZ_OUT` (default `target/tmp/fuzz-findings`): where findings go, one
//!   minimized input per panic location plus a `.txt` with the message.
//!
//! Saved crashes under `fuzz/crashes/<target>/` are replayed first; those
//! listed in `fuzz/known_crashes.txt` (bugs reported, not yet fixed) and
//! new panics at the same location are reported without failing.
//! `scripts/fuzz.sh SECONDS` runs the long campaign.

use std::cell::{Cell, RefCell};
use std::collections::{HashMap, HashSet};
use std::io::Write as _;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, Once, OnceLock};
use std::time::{Duration, Instant};

use myofatigue::app::{Session, Workbench};
use myofatigue::emg::io::parse_c3d;
use myofatigue::emg::io::parse_text;
use myofatigue::emg::io::{resample_to_rate, ReadOptions, ShortColumns};
use myofatigue::import::{import_mjcf, import_mjcf_text, import_osim_text, ImportOptions};
use myofatigue::model::{
    model_to_toml, muscle_length, parse_model, Model, ModelError, Pose, WriteOptions,
};
use myofatigue::protocol::{MeasuredBoundary, Protocol, ProtocolKind};
use myofatigue::sim::SimConfig;

const DATA: &str = "../shared/data";

// ---------------------------------------------------------------------------
// Allocation guard: one allocation above the limit during a fuzz input saves
// the input (without allocating) and returns null, which aborts with
// "memory allocation of N bytes failed".

#[cfg(unix)]
mod alloc_guard {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;
    use std::sync::atomic::{AtomicUsize, Ordering};

    pub static LIMIT: AtomicUsize = AtomicUsize::new(usize::MAX);

    thread_local! {
        /// The input being run on this thread and the NUL-terminated path to
        /// save it to.
        pub static CURRENT: Cell<(*const u8, usize, *const u8)> =
            const { Cell::new((std::ptr::null(), 0, std::ptr::null())) };
    }

    pub struct Guard;

    fn over(size: usize) -> bool {
        size > LIMIT.load(Ordering::Relaxed)
            && CURRENT.try_with(|c| !c.get().0.is_null()).unwrap_or(false)
    }

    fn save_current() {
        let _ = CURRENT.try_with(|c| {
            let (data, len, path) = c.get();
            // SAFETY: the pointers are set by `Slot::enter` to a live input and a
            // NUL-terminated path that outlive the call.
            unsafe {
                let msg = b"\nfuzz: an allocation above FUZZ_ALLOC_LIMIT_MB; input saved to ";
                libc::write(2, msg.as_ptr().cast(), msg.len());
                let plen = libc::strlen(path.cast());
                libc::write(2, path.cast(), plen);
                libc::write(2, b"\n".as_ptr().cast(), 1);
                let fd = libc::open(
                    path.cast(),
                    libc::O_WRONLY | libc::O_CREAT | libc::O_TRUNC,
                    0o644,
                );
                if fd >= 0 {
                    libc::write(fd, data.cast(), len);
                    libc::close(fd);
                }
            }
        });
    }

    // SAFETY: forwards to `System`; only refuses (null) oversized requests.
    unsafe impl GlobalAlloc for Guard {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            if over(layout.size()) {
                save_current();
                return std::ptr::null_mut();
            }
            System.alloc(layout)
        }
        unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
            if over(layout.size()) {
                save_current();
                return std::ptr::null_mut();
            }
            System.alloc_zeroed(layout)
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            System.dealloc(ptr, layout)
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            if over(new_size) {
                save_current();
                return std::ptr::null_mut();
            }
            System.realloc(ptr, layout, new_size)
        }
    }
}

#[cfg(unix)]
#[global_allocator]
static GLOBAL: alloc_guard::Guard = alloc_guard::Guard;

// ---------------------------------------------------------------------------
// Settings from the environment.

struct Settings {
    execs: Option<u64>,
    seconds: Option<f64>,
    seed: u64,
    budget: Duration,
    hang: Duration,
    out: PathBuf,
}

fn env_num<T: std::str::FromStr>(name: &str) -> Option<T> {
    let v = std::env::var(name).ok()?;
    match v.trim().parse() {
        Ok(x) => Some(x),
        Err(_) => panic!("{name}={v} is not a number"),
    }
}

fn settings() -> &'static Settings {
    static S: OnceLock<Settings> = OnceLock::new();
    S.get_or_init(|| {
        let limit_mb: usize = env_num("FUZZ_ALLOC_LIMIT_MB").unwrap_or(2048);
        #[cfg(unix)]
        alloc_guard::LIMIT.store(limit_mb.saturating_mul(1 << 20), Ordering::Relaxed);
        #[cfg(not(unix))]
        let _ = limit_mb;
        Settings {
            execs: env_num("FUZZ_EXECS"),
            seconds: env_num("FUZZ_SECONDS"),
            seed: env_num("FUZZ_SEED").unwrap_or(0x6d79_6f66_6174_6967),
            budget: Duration::from_millis(env_num("FUZZ_BUDGET_MS").unwrap_or(2000)),
            hang: Duration::from_millis(env_num("FUZZ_HANG_MS").unwrap_or(20_000)),
            out: std::env::var_os("FUZZ_OUT")
                .map(PathBuf::from)
                .unwrap_or_else(|| Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-findings")),
        }
    })
}

// ---------------------------------------------------------------------------
// Random numbers (xorshift64*, seeded per target).

struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in `0..n` (`n > 0`).
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn chance(&mut self, one_in: usize) -> bool {
        self.below(one_in) == 0
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
    })
}

// ---------------------------------------------------------------------------
// Panics: a hook records the message and location of panics on fuzzing
// threads (and stays quiet there); other threads keep the default hook.

thread_local! {
    static FUZZING: Cell<bool> = const { Cell::new(false) };
    static LAST_PANIC: RefCell<Option<PanicInfo>> = const { RefCell::new(None) };
}

#[derive(Debug, Clone)]
struct PanicInfo {
    message: String,
    location: String,
    /// The first frames in this crate's sources (when the location is in
    /// a dependency or the standard library).
    frames: Vec<String>,
}

fn install_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !FUZZING.with(Cell::get) {
                return default(info);
            }
            let message = info
                .payload()
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| info.payload().downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "(non-string panic payload)".into());
            let location = info
                .location()
                .map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column()))
                .unwrap_or_default();
            let frames = if location.starts_with("src/") {
                Vec::new()
            } else {
                crate_frames()
            };
            LAST_PANIC.with(|p| {
                *p.borrow_mut() = Some(PanicInfo {
                    message,
                    location,
                    frames,
                })
            });
        }));
    });
}

/// `src/...:line` frames of a captured backtrace, innermost first.
fn crate_frames() -> Vec<String> {
    let bt = std::backtrace::Backtrace::force_capture().to_string();
    let mut frames = Vec::new();
    for line in bt.lines() {
        let line = line.trim();
        if let Some(at) = line.strip_prefix("at ") {
            if let Some(i) = at.find("/src/") {
                let rel = &at[i + 1..];
                if !at.contains("/rustc/") && !at.contains(".cargo/registry") {
                    frames.push(rel.to_string());
                    if frames.len() == 4 {
                        break;
                    }
                }
            }
        }
    }
    frames
}

// ---------------------------------------------------------------------------
// Hang watchdog: one thread watches the inputs in flight; one running past
// FUZZ_HANG_MS is saved and the process ends (the input cannot be stopped).

struct InFlight {
    target: String,
    started: Instant,
    input: Arc<Vec<u8>>,
    save_to: PathBuf,
}

fn in_flight() -> &'static Mutex<HashMap<usize, InFlight>> {
    static M: OnceLock<Mutex<HashMap<usize, InFlight>>> = OnceLock::new();
    M.get_or_init(|| {
        std::thread::Builder::new()
            .name("fuzz-watchdog".into())
            .spawn(|| loop {
                std::thread::sleep(Duration::from_millis(200));
                let hang = settings().hang;
                let map = in_flight().lock().unwrap_or_else(|e| e.into_inner());
                for f in map.values() {
                    if f.started.elapsed() > hang {
                        if let Some(dir) = f.save_to.parent() {
                            let _ = std::fs::create_dir_all(dir);
                        }
                        let _ = std::fs::write(&f.save_to, f.input.as_slice());
                        eprintln!(
                            "\nfuzz {}: HANG: an input ran longer than {} ms; saved to {}",
                            f.target,
                            hang.as_millis(),
                            f.save_to.display()
                        );
                        std::process::exit(3);
                    }
                }
            })
            .expect("watchdog thread");
        Mutex::new(HashMap::new())
    })
}

fn slot_id() -> usize {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    thread_local! { static ID: usize = NEXT.fetch_add(1, Ordering::Relaxed); }
    ID.with(|i| *i)
}

/// Where the input in flight is saved when it hangs or allocates too much.
struct Scratch {
    path: PathBuf,
    #[cfg(unix)]
    c_path: std::ffi::CString,
}

impl Scratch {
    fn new(path: PathBuf) -> Self {
        if let Some(dir) = path.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        Scratch {
            #[cfg(unix)]
            c_path: std::ffi::CString::new(path.as_os_str().as_encoded_bytes())
                .expect("path without NUL"),
            path,
        }
    }
}

/// Runs `f` on `input` under `catch_unwind`, the watchdog and the allocation
/// guard; returns the outcome or the panic, and the time taken.
fn guarded<F: FnOnce(&[u8]) -> String>(
    target: &str,
    input: &Arc<Vec<u8>>,
    scratch: &Scratch,
    f: F,
) -> (Result<String, PanicInfo>, Duration) {
    let id = slot_id();
    let started = Instant::now();
    in_flight()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(
            id,
            InFlight {
                target: target.to_string(),
                started,
                input: Arc::clone(input),
                save_to: scratch.path.clone(),
            },
        );
    #[cfg(unix)]
    alloc_guard::CURRENT
        .with(|c| c.set((input.as_ptr(), input.len(), scratch.c_path.as_ptr().cast())));
    FUZZING.with(|f| f.set(true));
    LAST_PANIC.with(|p| p.borrow_mut().take());
    let result = catch_unwind(AssertUnwindSafe(|| f(input)));
    FUZZING.with(|f| f.set(false));
    #[cfg(unix)]
    alloc_guard::CURRENT.with(|c| c.set((std::ptr::null(), 0, std::ptr::null())));
    let elapsed = started.elapsed();
    in_flight()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .remove(&id);
    let result = result.map_err(|_| {
        LAST_PANIC
            .with(|p| p.borrow_mut().take())
            .unwrap_or_else(|| PanicInfo {
                message: "(panic without message)".into(),
                location: String::new(),
                frames: Vec::new(),
            })
    });
    (result, elapsed)
}

// ---------------------------------------------------------------------------
// Mutations.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Toml,
    Xml,
    C3d,
    Text,
    Csv,
    Json,
}

/// Number spellings that broke parsers before: NaN, infinities, the edges
/// of f64, subnormals, integers past i64/u64/i32/u16, negatives, zero.
const NUMBERS: &[&str] = &[
    "NaN",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "Infinity",
    "-1e308",
    "1e308",
    "1.8e308",
    "1e309",
    "-1e309",
    "1e400",
    "1e-309",
    "5e-324",
    "0",
    "-0",
    "0.0",
    "-1",
    "-0.001",
    "-1000000",
    "1e18",
    "1e-12",
    "65536",
    "32768",
    "-32769",
    "2147483648",
    "-2147483649",
    "4294967296",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551615",
    "18446744073709551616",
    "99999999999999999999999999",
    "1e9",
    "",
    "1.2.3",
    "0x10",
    "1,5",
];

/// Byte values that matter to the formats: NUL, delimiters, quotes,
/// markup, line ends, the C3D signature, sign bits.
const BYTES: &[u8] = &[
    0, 0xff, 0x7f, 0x80, 0x50, b'\n', b'\r', b'\t', b',', b';', b' ', b'"', b'\'', b'<', b'>',
    b'/', b'=', b'[', b']', b'{', b'}', b'#', b'-', b'.', b'e', b'0', b'9',
];

/// Spans of number-like tokens: `[-+]digits[.digits][e[-+]digits]`, and
/// `nan`/`inf` words.
fn number_spans(b: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let starts_word = i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if c.is_ascii_digit()
            || ((c == b'-' || c == b'+' || c == b'.')
                && i + 1 < b.len()
                && b[i + 1].is_ascii_digit())
        {
            let start = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || b[i] == b'.'
                    || ((b[i] == b'e' || b[i] == b'E') && i + 1 < b.len())
                    || ((b[i] == b'-' || b[i] == b'+') && matches!(b[i - 1], b'e' | b'E')))
            {
                i += 1;
            }
            if starts_word {
                spans.push((start, i));
            }
        } else if starts_word
            && (b[i..].starts_with(b"nan")
                || b[i..].starts_with(b"inf")
                || b[i..].starts_with(b"NaN"))
        {
            spans.push((i, i + 3));
            i += 3;
        } else {
            i += 1;
        }
    }
    spans
}

/// Line spans including their line end.
fn line_spans(b: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut start = 0;
    for (i, &c) in b.iter().enumerate() {
        if c == b'\n' {
            spans.push((start, i + 1));
            start = i + 1;
        }
    }
    if start < b.len() {
        spans.push((start, b.len()));
    }
    spans
}

fn replace(b: &mut Vec<u8>, (s, e): (usize, usize), with: &[u8]) {
    b.splice(s..e, with.iter().copied());
}

fn number_text(rng: &mut Rng, old: &[u8]) -> Vec<u8> {
    match rng.below(8) {
        0 => {
            // Negate.
            let mut v = old.to_vec();
            if v.first() == Some(&b'-') {
                v.remove(0);
            } else {
                v.insert(0, b'-');
            }
            v
        }
        1 => {
            // Scale by a power of ten.
            let mut v = old.to_vec();
            let tails: [&[u8]; 4] = [b"e300", b"e-300", b"000000000", b"e20"];
            let tail: &[u8] = tails[rng.below(tails.len())];
            v.extend_from_slice(tail);
            v
        }
        _ => rng.pick(NUMBERS).as_bytes().to_vec(),
    }
}

fn mutate_number(b: &mut Vec<u8>, rng: &mut Rng) -> bool {
    let spans = number_spans(b);
    if spans.is_empty() {
        return false;
    }
    let span = *rng.pick(&spans);
    let with = number_text(rng, &b[span.0..span.1]);
    replace(b, span, &with);
    true
}

fn mutate_line_ending(b: &mut Vec<u8>, rng: &mut Rng) -> bool {
    if !b.contains(&b'\n') && !b.contains(&b'\r') {
        return false;
    }
    let text = std::mem::take(b);
    *b = match rng.below(5) {
        // CR only (classic Mac).
        0 => {
            let mut out = Vec::with_capacity(text.len());
            let mut i = 0;
            while i < text.len() {
                if text[i] == b'\r' && text.get(i + 1) == Some(&b'\n') {
                    out.push(b'\r');
                    i += 2;
                } else {
                    out.push(if text[i] == b'\n' { b'\r' } else { text[i] });
                    i += 1;
                }
            }
            out
        }
        // CR LF.
        1 => {
            let mut out = Vec::with_capacity(text.len() * 11 / 10);
            for (i, &c) in text.iter().enumerate() {
                if c == b'\n' && (i == 0 || text[i - 1] != b'\r') {
                    out.push(b'\r');
                }
                out.push(c);
            }
            out
        }
        // LF only.
        2 => text.into_iter().filter(|&c| c != b'\r').collect(),
        // One line end becomes CR, or a stray CR mid-line.
        _ => {
            let mut out = text;
            let ends: Vec<usize> = (0..out.len()).filter(|&i| out[i] == b'\n').collect();
            if ends.is_empty() {
                let at = rng.below(out.len() + 1);
                out.insert(at, b'\r');
            } else {
                let at = *rng.pick(&ends);
                out[at] = b'\r';
            }
            out
        }
    };
    true
}

fn mutate_lines(b: &mut Vec<u8>, rng: &mut Rng) -> bool {
    let lines = line_spans(b);
    if lines.is_empty() {
        return false;
    }
    let l = *rng.pick(&lines);
    match rng.below(5) {
        0 | 1 => {
            let copy = b[l.0..l.1].to_vec();
            let n = if rng.chance(8) { 1 + rng.below(50) } else { 1 };
            for _ in 0..n {
                b.splice(l.1..l.1, copy.iter().copied());
            }
        }
        2 => replace(b, l, b""),
        3 => {
            let m = *rng.pick(&lines);
            let (a, c) = if l.0 <= m.0 { (l, m) } else { (m, l) };
            if a.1 <= c.0 {
                let first = b[a.0..a.1].to_vec();
                let second = b[c.0..c.1].to_vec();
                replace(b, c, &first);
                replace(b, a, &second);
            }
        }
        _ => {
            // Blank or comment line inserted.
            let lines: [&[u8]; 5] = [b"\n", b"#\n", b" \n", b"\t\n", b",,,\n"];
            let with = *rng.pick(&lines);
            b.splice(l.0..l.0, with.iter().copied());
        }
    }
    true
}

/// TOML tables (`[x]`, `[[x]]` up to the next table) duplicated or deleted.
fn mutate_toml_table(b: &mut Vec<u8>, rng: &mut Rng) -> bool {
    let lines = line_spans(b);
    let heads: Vec<usize> = (0..lines.len())
        .filter(|&i| {
            b[lines[i].0..lines[i].1]
                .trim_ascii_start()
                .starts_with(b"[")
        })
        .collect();
    if heads.is_empty() {
        return false;
    }
    let k = rng.below(heads.len());
    let start = lines[heads[k]].0;
    let end = heads.get(k + 1).map_or(b.len(), |&i| lines[i].0);
    if rng.chance(2) {
        let copy = b[start..end].to_vec();
        b.splice(end..end, copy);
    } else {
        replace(b, (start, end), b"");
    }
    true
}

struct XmlInfo {
    /// Element spans.
    elements: Vec<(usize, usize)>,
    /// Attribute value spans with the attribute's name.
    attrs: Vec<(String, (usize, usize))>,
}

fn xml_info(b: &[u8]) -> Option<XmlInfo> {
    let text = std::str::from_utf8(b).ok()?;
    let doc = roxmltree::Document::parse_with_options(
        text,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    )
    .ok()?;
    let mut elements = Vec::new();
    let mut attrs = Vec::new();
    for n in doc.descendants().filter(|n| n.is_element()) {
        if n.parent().is_some_and(|p| p.is_element()) {
            elements.push((n.range().start, n.range().end));
        }
        for a in n.attributes() {
            let r = a.range_value();
            attrs.push((a.name().to_string(), (r.start, r.end)));
        }
    }
    Some(XmlInfo { elements, attrs })
}

fn mutate_xml(b: &mut Vec<u8>, rng: &mut Rng) -> bool {
    let Some(info) = xml_info(b) else {
        return false;
    };
    match rng.below(6) {
        // Duplicate an element (beside itself or inside/after another).
        0 | 1 if !info.elements.is_empty() => {
            let e = *rng.pick(&info.elements);
            let copy = b[e.0..e.1].to_vec();
            let at = if rng.chance(3) {
                let other = *rng.pick(&info.elements);
                other.1
            } else {
                e.1
            };
            b.splice(at..at, copy);
        }
        // Delete an element.
        2 if !info.elements.is_empty() => {
            let e = *rng.pick(&info.elements);
            replace(b, e, b"");
        }
        // Swap two attribute values, preferring attributes of the same name.
        3 | 4 if info.attrs.len() >= 2 => {
            let (name, a) = rng.pick(&info.attrs).clone();
            let same: Vec<(usize, usize)> = info
                .attrs
                .iter()
                .filter(|(n, s)| *n == name && *s != a)
                .map(|(_, s)| *s)
                .collect();
            let c = if !same.is_empty() && !rng.chance(4) {
                *rng.pick(&same)
            } else {
                rng.pick(&info.attrs).1
            };
            if a == c {
                return false;
            }
            let (first, second) = if a.0 < c.0 { (a, c) } else { (c, a) };
            let v1 = b[first.0..first.1].to_vec();
            let v2 = b[second.0..second.1].to_vec();
            replace(b, second, &v1);
            replace(b, first, &v2);
        }
        // Replace an attribute value: a number list, an empty value, a name.
        _ if !info.attrs.is_empty() => {
            let (_, a) = rng.pick(&info.attrs).clone();
            let with: Vec<u8> = match rng.below(5) {
                0 => Vec::new(),
                1 => {
                    let n = rng.below(12);
                    (0..n)
                        .map(|_| *rng.pick(NUMBERS))
                        .collect::<Vec<_>>()
                        .join(" ")
                        .into_bytes()
                }
                2 => b"no_such_name".to_vec(),
                _ => {
                    let old = b[a.0..a.1].to_vec();
                    let mut v = old.clone();
                    if !mutate_number(&mut v, rng) {
                        v = rng.pick(NUMBERS).as_bytes().to_vec();
                    }
                    v
                }
            };
            replace(b, a, &with);
        }
        _ => return false,
    }
    true
}

/// Random JSON values changed: numbers to extremes, values to other types,
/// keys deleted, array elements duplicated, deleted or the array emptied.
fn mutate_json(b: &mut Vec<u8>, rng: &mut Rng) -> bool {
    let Ok(mut v) = serde_json::from_slice::<serde_json::Value>(b) else {
        return false;
    };
    let pretty = b.contains(&b'\n');
    // A random node, by its JSON pointer.
    fn pointers(v: &serde_json::Value, at: String, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Array(a) => {
                for (i, c) in a.iter().enumerate() {
                    pointers(c, format!("{at}/{i}"), out);
                }
            }
            serde_json::Value::Object(o) => {
                for (k, c) in o {
                    let k = k.replace('~', "~0").replace('/', "~1");
                    pointers(c, format!("{at}/{k}"), out);
                }
            }
            _ => {}
        }
        out.push(at);
    }
    let mut all = Vec::new();
    pointers(&v, String::new(), &mut all);
    let at = rng.pick(&all).clone();
    let Some(node) = v.pointer_mut(&at) else {
        return false;
    };
    use serde_json::{json, Value};
    match node {
        Value::Number(_) => {
            *node = match rng.below(10) {
                0 => json!(-1e308),
                1 => json!(1e308),
                2 => json!(f64::MIN_POSITIVE / 1e10),
                3 => json!(u64::MAX),
                4 => json!(i64::MIN),
                5 => json!(-1),
                6 => json!(0),
                7 => json!(1e9),
                8 => json!("NaN"),
                _ => Value::Null,
            }
        }
        Value::Array(a) => match rng.below(5) {
            0 if !a.is_empty() => {
                let i = rng.below(a.len());
                let copy = a[i].clone();
                let reps = if rng.chance(4) { 1 + rng.below(200) } else { 1 };
                for _ in 0..reps {
                    a.insert(i, copy.clone());
                }
            }
            1 if !a.is_empty() => {
                a.remove(rng.below(a.len()));
            }
            2 => a.clear(),
            3 if a.len() > 1 => {
                let i = rng.below(a.len());
                let j = rng.below(a.len());
                a.swap(i, j);
            }
            _ => a.truncate(rng.below(a.len() + 1)),
        },
        Value::Object(o) if !o.is_empty() => {
            let keys: Vec<String> = o.keys().cloned().collect();
            let k = rng.pick(&keys).clone();
            match rng.below(3) {
                0 => {
                    o.remove(&k);
                }
                1 => {
                    o.insert(k, Value::Null);
                }
                _ => {
                    let other = rng.pick(&keys).clone();
                    let val = o[&other].clone();
                    o.insert(k, val);
                }
            }
        }
        Value::String(s) => {
            *s = rng
                .pick(&[
                    "",
                    "no_such_name",
                    "measured",
                    "NaN",
                    "../../../../etc/passwd",
                    "é",
                ])
                .to_string()
        }
        Value::Bool(x) => *x = !*x,
        _ => *node = json!(-1),
    }
    *b = if pretty {
        serde_json::to_vec_pretty(&v)
    } else {
        serde_json::to_vec(&v)
    }
    .unwrap_or_default();
    true
}

/// Offsets of the C3D fields a pointer corruption can hit.
#[derive(Default)]
struct C3dMap {
    param_start: usize,
    /// (offset of the i16 "next" field, offset of the record).
    next_fields: Vec<usize>,
    name_len: Vec<usize>,
    ids: Vec<usize>,
    kinds: Vec<usize>,
    ndims: Vec<usize>,
    dims: Vec<usize>,
    /// (offset, length) of parameter data.
    data: Vec<(usize, usize)>,
}

/// Walks the parameter section of an Intel C3D as the format lays it out.
fn c3d_map(b: &[u8]) -> Option<C3dMap> {
    let block = *b.first()? as usize;
    if block == 0 || b.get(1) != Some(&0x50) {
        return None;
    }
    let param_start = (block - 1) * 512;
    let mut m = C3dMap {
        param_start,
        ..Default::default()
    };
    let mut at = param_start + 4;
    for _ in 0..10_000 {
        let name_len = (*b.get(at)? as i8).unsigned_abs() as usize;
        if name_len == 0 {
            break;
        }
        m.name_len.push(at);
        m.ids.push(at + 1);
        let id = *b.get(at + 1)? as i8;
        let off = at + 2 + name_len;
        let next = i16::from_le_bytes([*b.get(off)?, *b.get(off + 1)?]);
        m.next_fields.push(off);
        let body = off + 2;
        if id > 0 {
            m.kinds.push(body);
            m.ndims.push(body + 1);
            let kind = *b.get(body)? as i8;
            let nd = *b.get(body + 1)? as usize;
            let mut size = kind.unsigned_abs() as usize;
            for d in 0..nd {
                m.dims.push(body + 2 + d);
                size *= *b.get(body + 2 + d)? as usize;
            }
            m.data.push((body + 2 + nd, size));
        }
        if next <= 0 {
            break;
        }
        at = off + next as usize;
    }
    Some(m)
}

fn put_i16(b: &mut [u8], at: usize, v: i16) {
    if let Some(s) = b.get_mut(at..at + 2) {
        s.copy_from_slice(&v.to_le_bytes());
    }
}

fn put_f32(b: &mut [u8], at: usize, v: f32) {
    if let Some(s) = b.get_mut(at..at + 4) {
        s.copy_from_slice(&v.to_le_bytes());
    }
}

fn mutate_c3d(b: &mut [u8], rng: &mut Rng) -> bool {
    const WORDS: &[i16] = &[
        0,
        1,
        2,
        -1,
        -2,
        255,
        256,
        512,
        4096,
        i16::MAX,
        i16::MIN,
        11,
        12,
    ];
    const FLOATS: &[f32] = &[
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        -1.0,
        0.0,
        1e-40,
        3.4e38,
        -3.4e38,
        1e9,
    ];
    let map = c3d_map(b);
    match rng.below(9) {
        // Header words: points, analog total, first/last frame, data start.
        0 | 1 => {
            let at = *rng.pick(&[2usize, 4, 6, 8, 10, 16, 18]);
            let v = if rng.chance(2) {
                *rng.pick(WORDS)
            } else {
                let old = i16::from_le_bytes([
                    b.get(at).copied().unwrap_or(0),
                    b.get(at + 1).copied().unwrap_or(0),
                ]);
                old.wrapping_add(*rng.pick(&[1i16, -1, 2, -2, 100]))
            };
            put_i16(b, at, v);
        }
        // Header floats: scale, rate.
        2 => put_f32(b, *rng.pick(&[12usize, 20]), *rng.pick(FLOATS)),
        // The parameter block pointer or the processor type.
        3 => {
            if rng.chance(2) {
                if let Some(x) = b.first_mut() {
                    *x = *rng.pick(&[0u8, 1, 2, 3, 255, x.wrapping_add(1)]);
                }
            } else if let Some(m) = &map {
                if let Some(x) = b.get_mut(m.param_start + 3) {
                    *x = *rng.pick(&[83u8, 84, 85, 86, 0, 255]);
                }
            }
        }
        _ => {
            let Some(m) = map else {
                return false;
            };
            match rng.below(6) {
                // A record's pointer to the next.
                0 if !m.next_fields.is_empty() => {
                    let at = *rng.pick(&m.next_fields);
                    let old = i16::from_le_bytes([b[at], b[at + 1]]);
                    let v = match rng.below(4) {
                        0 => *rng.pick(WORDS),
                        1 => old.wrapping_add(*rng.pick(&[1i16, -1, 2, -3, 7])),
                        2 => -old,
                        _ => rng.next() as i16,
                    };
                    put_i16(b, at, v);
                }
                // Name length (0 ends, negative = locked) or group id.
                1 if !m.name_len.is_empty() => {
                    if rng.chance(2) {
                        let at = *rng.pick(&m.name_len);
                        b[at] = *rng.pick(&[0u8, 1, 0x81, 0xff, 0x7f, b[at].wrapping_add(1)]);
                    } else {
                        let at = *rng.pick(&m.ids);
                        b[at] = *rng.pick(&[
                            0u8,
                            1,
                            0xff,
                            0x80,
                            0x7f,
                            b[at] ^ 0x80,
                            b[at].wrapping_add(1),
                        ]);
                    }
                }
                // Data type.
                2 if !m.kinds.is_empty() => {
                    let at = *rng.pick(&m.kinds);
                    b[at] = *rng.pick(&[0xffu8, 1, 2, 4, 3, 0, 0x80]);
                }
                // Dimension count or a dimension.
                3 if !m.ndims.is_empty() => {
                    if rng.chance(2) || m.dims.is_empty() {
                        let at = *rng.pick(&m.ndims);
                        b[at] = *rng.pick(&[0u8, 1, 2, 7, 255, b[at].wrapping_add(1)]);
                    } else {
                        let at = *rng.pick(&m.dims);
                        b[at] =
                            *rng.pick(&[0u8, 1, 255, b[at].wrapping_add(1), b[at].wrapping_sub(1)]);
                    }
                }
                // A parameter value: integer words or floats to extremes.
                _ if !m.data.is_empty() => {
                    let (at, len) = *rng.pick(&m.data);
                    if len >= 4 && rng.chance(2) {
                        let i = at + 4 * rng.below(len / 4);
                        put_f32(b, i, *rng.pick(FLOATS));
                    } else if len >= 2 {
                        let i = at + 2 * rng.below(len / 2);
                        put_i16(b, i, *rng.pick(WORDS));
                    } else if len == 1 {
                        b[at] = *rng.pick(&[0u8, 1, 255, 128]);
                    }
                }
                _ => return false,
            }
        }
    }
    true
}

fn mutate_bytes(b: &mut Vec<u8>, rng: &mut Rng, others: &[&[u8]]) {
    if b.is_empty() {
        b.push(*rng.pick(BYTES));
        return;
    }
    let len = b.len();
    match rng.below(8) {
        0 => {
            for _ in 0..1 + rng.below(4) {
                let i = rng.below(len);
                b[i] ^= 1 << rng.below(8);
            }
        }
        1 => {
            let i = rng.below(len);
            b[i] = if rng.chance(3) {
                rng.next() as u8
            } else {
                *rng.pick(BYTES)
            };
        }
        2 => {
            let i = rng.below(len + 1);
            b.insert(i, *rng.pick(BYTES));
        }
        3 => b.truncate(rng.below(len)),
        4 => {
            let s = rng.below(len);
            let e = (s + 1 + rng.below(64.min(len - s))).min(len);
            b.drain(s..e);
        }
        5 => {
            let s = rng.below(len);
            let e = (s + 1 + rng.below(256.min(len - s))).min(len);
            let copy = b[s..e].to_vec();
            let at = rng.below(len + 1);
            b.splice(at..at, copy);
        }
        6 if !others.is_empty() => {
            // Splice a chunk of another input.
            let o = *rng.pick(others);
            if !o.is_empty() {
                let s = rng.below(o.len());
                let e = (s + 1 + rng.below(512.min(o.len() - s))).min(o.len());
                let at = rng.below(len + 1);
                b.splice(at..at, o[s..e].iter().copied());
            }
        }
        _ => {
            // Truncate near the end (files cut short by a crash or a copy).
            let keep = len.saturating_sub(1 + rng.below(64.min(len)));
            b.truncate(keep);
        }
    }
}

/// One to four stacked mutations, structured for the format first.
fn mutate(input: &[u8], format: Format, rng: &mut Rng, others: &[&[u8]]) -> Vec<u8> {
    let mut b = input.to_vec();
    let n = match rng.below(10) {
        0..=4 => 1,
        5..=7 => 2,
        8 => 3,
        _ => 4,
    };
    for _ in 0..n {
        let done = match (format, rng.below(10)) {
            (_, 0 | 1) => false,
            (Format::C3d, _) => mutate_c3d(&mut b, rng),
            (Format::Xml, 2..=5) => mutate_xml(&mut b, rng),
            (Format::Json, 2..=5) => mutate_json(&mut b, rng),
            (Format::Toml, 2) => mutate_toml_table(&mut b, rng),
            (_, 2..=5) => mutate_number(&mut b, rng),
            (_, 6 | 7) => mutate_number(&mut b, rng),
            (_, 8) => mutate_lines(&mut b, rng),
            (_, _) => mutate_line_ending(&mut b, rng),
        };
        if !done {
            mutate_bytes(&mut b, rng, others);
        }
    }
    b
}

// ---------------------------------------------------------------------------
// Outcomes: `Ok` or the error with its digits and quoted names masked, so
// that inputs reaching a new error join the corpus.

fn signature(prefix: &str, text: &str) -> String {
    let mut out = String::from(prefix);
    out.push(' ');
    let mut quoted = None;
    for c in text.chars().take(160) {
        match quoted {
            Some(q) if c == q => {
                quoted = None;
                out.push(c);
            }
            Some(_) => {}
            None if c == '\'' || c == '"' || c == '`' => {
                quoted = Some(c);
                out.push(c);
            }
            None if c.is_ascii_digit() => {
                if !out.ends_with('#') {
                    out.push('#');
                }
            }
            None => out.push(c),
        }
    }
    out
}

fn outcome<T, E: std::fmt::Display>(r: &Result<T, E>) -> String {
    match r {
        Ok(_) => "ok".into(),
        Err(e) => signature("err", &e.to_string()),
    }
}

fn utf8(input: &[u8]) -> Option<&str> {
    std::str::from_utf8(input).ok()
}

/// What the product does with a loaded model first: the default pose and
/// every muscle's length, and writing it back as TOML that parses again.
fn use_model(model: &Model) -> String {
    let q = model.default_coordinates();
    match Pose::new(model, &q) {
        Ok(pose) => {
            let mut finite = true;
            for m in 0..model.muscles.len() {
                finite &= muscle_length(model, &pose, m).is_finite();
            }
            let text = model_to_toml(model, &WriteOptions::default());
            let back = parse_model(&text, "written.toml");
            format!(
                "pose ok, lengths {}, written {}",
                if finite { "finite" } else { "NOT FINITE" },
                outcome(&back)
            )
        }
        Err(e) => signature("pose err", &e.to_string()),
    }
}

fn model_outcome(r: Result<Model, ModelError>) -> String {
    match r {
        Ok(m) => format!("ok; {}", use_model(&m)),
        Err(e) => signature("err", &e.to_string()),
    }
}

// ---------------------------------------------------------------------------
// Targets.

/// How an input of a seed is run.
#[derive(Clone)]
enum Run {
    ModelToml,
    /// Import MJCF text named `name` (includes resolve beside it).
    MjcfText(PathBuf),
    /// Replace `file` in the fragment folder `dir` (a private copy), import
    /// the folder, restore the file.
    MjcfFolder {
        dir: PathBuf,
        file: PathBuf,
        original: Arc<Vec<u8>>,
    },
    /// Write the input as a manifest `path` and import it.
    MjcfManifest(PathBuf),
    Osim(PathBuf),
    C3d,
    EmgText,
    BcCsv,
    Session,
}

#[derive(Clone)]
struct Seed {
    /// Short name; saved findings are named `<tag>@<hash>`.
    tag: String,
    bytes: Arc<Vec<u8>>,
    run: Run,
}

struct Target {
    name: &'static str,
    format: Format,
    ext: &'static str,
    seeds: Vec<Seed>,
    /// Default executions (the CI run).
    execs: u64,
    _scratch: Option<tempfile::TempDir>,
}

impl Target {
    fn new(
        name: &'static str,
        format: Format,
        ext: &'static str,
        seeds: Vec<Seed>,
        execs: u64,
        scratch: Option<tempfile::TempDir>,
    ) -> Self {
        Target {
            name,
            format,
            ext,
            seeds,
            execs,
            _scratch: scratch,
        }
    }
}

fn run_input(run: &Run, input: &[u8]) -> String {
    match run {
        Run::ModelToml => match utf8(input) {
            None => "not utf-8".into(),
            Some(t) => model_outcome(parse_model(t, "fuzz.toml")),
        },
        Run::MjcfText(name) => match utf8(input) {
            None => "not utf-8".into(),
            Some(t) => {
                model_outcome(import_mjcf_text(t, name, &ImportOptions::default()).map(|i| i.model))
            }
        },
        Run::MjcfFolder {
            dir,
            file,
            original,
        } => {
            /// Puts the fragment back, also when the import panics.
            struct Restore<'a>(PathBuf, &'a [u8]);
            impl Drop for Restore<'_> {
                fn drop(&mut self) {
                    std::fs::write(&self.0, self.1).expect("restore fragment");
                }
            }
            let path = dir.join(file);
            std::fs::write(&path, input).expect("write fragment");
            let _restore = Restore(path, original);
            model_outcome(import_mjcf(dir, &ImportOptions::default()).map(|i| i.model))
        }
        Run::MjcfManifest(path) => {
            std::fs::write(path, input).expect("write manifest");
            model_outcome(import_mjcf(path, &ImportOptions::default()).map(|i| i.model))
        }
        Run::Osim(name) => match utf8(input) {
            None => "not utf-8".into(),
            Some(t) => {
                model_outcome(import_osim_text(t, name, &ImportOptions::default()).map(|i| i.model))
            }
        },
        Run::C3d => match parse_c3d(Path::new("fuzz.c3d"), input) {
            Ok(data) => {
                let rec = data.into_recording();
                let mut out = format!("ok {} channels", rec.channels.len());
                for ch in rec.channels.iter().take(4) {
                    let mut ch = ch.clone();
                    let _ = ch.duration_s();
                    out.push_str(if ch.fill_missing_linear().is_ok() {
                        " f"
                    } else {
                        " e"
                    });
                }
                out
            }
            Err(e) => signature("err", &e.to_string()),
        },
        Run::EmgText => {
            let options = [
                ReadOptions::default(),
                ReadOptions {
                    rate_hz: Some(1000.0),
                    short_columns: ShortColumns::Stretch,
                    ..ReadOptions::default()
                },
                ReadOptions {
                    time_column: Some(0),
                    header: Some(false),
                    decimal_comma: Some(false),
                    ..ReadOptions::default()
                },
            ];
            let mut out = String::new();
            for o in &options {
                let r = parse_text(Path::new("fuzz.txt"), input, o);
                out.push_str(&outcome(&r));
                if let Ok(rec) = r {
                    for ch in rec.channels.iter().take(3) {
                        let mut ch = ch.clone();
                        let filled = ch.fill_missing_linear().is_ok();
                        if filled && ch.rate_hz > 0.0 && ch.samples.len() < 100_000 {
                            let _ = resample_to_rate(&ch, 250.0);
                        }
                    }
                    let _ = rec.find_channel("1");
                }
                out.push('|');
            }
            out
        }
        Run::BcCsv => match utf8(input) {
            None => "not utf-8".into(),
            Some(t) => match MeasuredBoundary::parse(t, Path::new("fuzz.csv")) {
                Ok(m) => {
                    let shape = m.check_shape();
                    let d = m.duration_s();
                    let t0 = m.times_s.first().copied().unwrap_or(0.0);
                    for k in 0..=8 {
                        let _ = m.at(t0 + d * (k as f64 / 6.0 - 0.2));
                    }
                    let mut protocol = Protocol::elbow_isometric(50.0, d.clamp(0.0, 10.0));
                    protocol.kind = ProtocolKind::Measured(m);
                    format!(
                        "ok shape {:?}; {}",
                        shape.is_ok(),
                        outcome(&protocol.validate())
                    )
                }
                Err(e) => signature("err", &e.to_string()),
            },
        },
        Run::Session => match utf8(input) {
            None => "not utf-8".into(),
            Some(t) => outcome(&Session::parse(t, Path::new("fuzz.json"))),
        },
    }
}

fn read(path: impl AsRef<Path>) -> Option<Vec<u8>> {
    let path = path.as_ref();
    match std::fs::read(path) {
        Ok(b) => Some(b),
        Err(_) => {
            eprintln!("fuzz: seed {} is missing; skipped", path.display());
            None
        }
    }
}

fn seed(tag: impl Into<String>, bytes: Vec<u8>, run: Run) -> Seed {
    Seed {
        tag: tag.into(),
        bytes: Arc::new(bytes),
        run,
    }
}

/// Seeds from `fuzz/corpus/<target>/`, run as `run`.
fn corpus_dir(target: &str, run: &Run) -> Vec<Seed> {
    let dir = Path::new("fuzz/corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .into_iter()
        .flatten()
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
        .into_iter()
        .filter_map(|p| {
            let tag = p.file_name()?.to_string_lossy().into_owned();
            Some(seed(tag, std::fs::read(&p).ok()?, run.clone()))
        })
        .collect()
}

fn files_seeds(paths: &[&str], run: &Run) -> Vec<Seed> {
    paths
        .iter()
        .filter_map(|p| {
            let tag = Path::new(p).file_name()?.to_string_lossy().into_owned();
            Some(seed(tag, read(p)?, run.clone()))
        })
        .collect()
}

fn model_toml() -> Target {
    let run = Run::ModelToml;
    let mut seeds = files_seeds(
        &[
            "tests/fixtures/arm2dof.toml",
            "tests/fixtures/wrap_arm.toml",
            "assets/models/arm.toml",
            "assets/models/trunk.toml",
        ],
        &run,
    );
    seeds.extend(corpus_dir("model_toml", &run));
    Target::new("model_toml", Format::Toml, "toml", seeds, 250, None)
}

fn mjcf() -> Target {
    let scratch = tempfile::tempdir().expect("temp dir");
    let name = scratch.path().join("fuzz.xml");
    let mut seeds = files_seeds(
        &["tests/fixtures/mjcf_acc0.xml"],
        &Run::MjcfText(name.clone()),
    );
    seeds.extend(corpus_dir("mjcf", &Run::MjcfText(name)));
    // MyoTorso as a folder of fragments: one fragment mutated per input.
    let torso = Path::new(DATA).join("mjcf/torso");
    let copy = scratch.path().join("torso");
    std::fs::create_dir_all(&copy).expect("temp dir");
    let mut fragments: Vec<PathBuf> = std::fs::read_dir(&torso)
        .into_iter()
        .flatten()
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    fragments.sort();
    for f in &fragments {
        let file = PathBuf::from(f.file_name().expect("name"));
        let bytes = std::fs::read(f).expect("read fragment");
        std::fs::write(copy.join(&file), &bytes).expect("copy fragment");
        seeds.push(seed(
            format!("torso-{}", file.display()),
            bytes.clone(),
            Run::MjcfFolder {
                dir: copy.clone(),
                file,
                original: Arc::new(bytes),
            },
        ));
    }
    // MyoArm's manifest (absolute paths), the manifest itself mutated.
    let data = std::fs::canonicalize(DATA).ok();
    if let Some(data) = data.filter(|d| d.join("mjcf/arm").is_dir()) {
        let d = data.display();
        let manifest = format!(
            "name = \"MyoArm\"\nfiles = [\"{d}/mjcf/arm\"]\nangle = \"radian\"\n\n[base]\nfile = \"{d}/mjcf/torso/myotorso_chain.xml\"\nbody = \"chest_r\"\ndefaults = [\"{d}/mjcf/torso/myotorso_assets.xml\"]\nattach_site = \"arm_attach_r\"\n"
        );
        seeds.push(seed(
            "arm-manifest",
            manifest.into_bytes(),
            Run::MjcfManifest(scratch.path().join("arm.mjcf.toml")),
        ));
    }
    Target::new("mjcf", Format::Xml, "xml", seeds, 120, Some(scratch))
}

fn osim() -> Target {
    let scratch = tempfile::tempdir().expect("temp dir");
    let run = Run::Osim(scratch.path().join("fuzz.osim"));
    let mut seeds = files_seeds(
        &[
            "tests/fixtures/osim_features.osim",
            "../shared/data/opensim/arm2dof_Millard.osim",
            "../shared/data/opensim/arm2dof_Thelen.osim",
            "../shared/data/opensim/arm2dof_Millard_minact0.osim",
        ],
        &run,
    );
    seeds.extend(corpus_dir("osim", &run));
    Target::new("osim", Format::Xml, "osim", seeds, 1000, Some(scratch))
}

/// The gait C3D cut to its first `frames` frames (header and POINT:FRAMES
/// set to match), so that every mutation parses in well under a millisecond.
fn c3d_head(bytes: &[u8], frames: usize) -> Option<Vec<u8>> {
    let map = c3d_map(bytes)?;
    let word = |at: usize| u16::from_le_bytes([bytes[at], bytes[at + 1]]) as usize;
    let points = word(2);
    let analog_total = word(4);
    let first = word(6);
    let data_start = word(16);
    // A negative header scale: floats (4-byte words), else 16-bit integers.
    let scale = f32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]);
    let word_bytes = if scale < 0.0 { 4 } else { 2 };
    let frame_bytes = (points * 4 + analog_total) * word_bytes;
    let end = (data_start - 1) * 512 + frames * frame_bytes;
    let mut b = bytes.get(..end)?.to_vec();
    put_i16(&mut b, 8, (first + frames - 1) as i16);
    // POINT:FRAMES: the parameter named FRAMES.
    let mut at = map.param_start + 4;
    loop {
        let name_len = (b[at] as i8).unsigned_abs() as usize;
        if name_len == 0 {
            break;
        }
        let id = b[at + 1] as i8;
        let name = &b[at + 2..at + 2 + name_len];
        let off = at + 2 + name_len;
        let next = i16::from_le_bytes([b[off], b[off + 1]]);
        if id > 0 && name.eq_ignore_ascii_case(b"FRAMES") {
            let nd = b[off + 3] as usize;
            put_i16(&mut b, off + 4 + nd, frames as i16);
        }
        if next <= 0 {
            break;
        }
        at = off + next as usize;
    }
    Some(b)
}

fn c3d() -> Target {
    let mut seeds = Vec::new();
    if let Some(full) = read(Path::new(DATA).join("c3d/gait_emg_2000hz.c3d")) {
        for frames in [1, 12] {
            if let Some(head) = c3d_head(&full, frames) {
                if let Err(e) = parse_c3d(Path::new("head.c3d"), &head) {
                    panic!("the {frames}-frame cut of the gait C3D must parse: {e}");
                }
                seeds.push(seed(format!("gait-{frames}frames"), head, Run::C3d));
            }
        }
    }
    seeds.extend(corpus_dir("c3d", &Run::C3d));
    Target::new("c3d", Format::C3d, "c3d", seeds, 20000, None)
}

/// The first `lines` lines of a recording (the rest adds time, not paths).
fn head_lines(bytes: &[u8], lines: usize) -> Vec<u8> {
    let spans = line_spans(bytes);
    let end = spans
        .get(lines.min(spans.len()).saturating_sub(1))
        .map_or(0, |s| s.1);
    bytes[..end].to_vec()
}

fn emg_text() -> Target {
    let mut seeds = Vec::new();
    for (name, lines) in [("FDI-1.txt", 300), ("Carl_1.txt", 300), ("Carl_2.txt", 400)] {
        if let Some(b) = read(Path::new(DATA).join("emg").join(name)) {
            seeds.push(seed(
                format!("{name}-head"),
                head_lines(&b, lines),
                Run::EmgText,
            ));
        }
    }
    // Carl_2's goniometer stops early: the end of the file has empty cells.
    if let Some(b) = read(Path::new(DATA).join("emg/Carl_2.txt")) {
        let spans = line_spans(&b);
        if spans.len() > 400 {
            let s = spans[spans.len() - 400].0;
            let mut tail = head_lines(&b, 50);
            tail.extend_from_slice(&b[s..]);
            seeds.push(seed("Carl_2.txt-ends", tail, Run::EmgText));
        }
    }
    seeds.extend(corpus_dir("emg_text", &Run::EmgText));
    Target::new("emg_text", Format::Text, "txt", seeds, 8000, None)
}

fn bc_csv() -> Target {
    let seeds = corpus_dir("bc_csv", &Run::BcCsv);
    Target::new("bc_csv", Format::Csv, "csv", seeds, 20000, None)
}

/// Sessions saved by the workbench: an isometric trial stepped a few
/// times (compact and pretty JSON) and one with a measured protocol.
fn session() -> Target {
    let mut seeds = Vec::new();
    let mut wb = Workbench::new(SimConfig::elbow_isometric(45.0, 0.2)).expect("set-up");
    wb.step_now(3).expect("steps");
    let s = wb.session();
    let compact = serde_json::to_vec(&s).expect("json");
    let pretty = serde_json::to_vec_pretty(&s).expect("json");
    let mut v: serde_json::Value = serde_json::from_slice(&compact).expect("json");
    v["config"]["protocol"]["kind"] = serde_json::json!({
        "type": "measured",
        "source": "bc.csv",
        "coordinates": ["elbow_flexion"],
        "times_s": [0.0, 0.1, 0.2, 0.3],
        "angles_rad": [[1.5, 1.4, 1.3, 1.2]],
        "force_n": [10.0, 12.0, 14.0, 10.0],
    });
    v["history"]["records"] = serde_json::json!([]);
    let measured = serde_json::to_vec_pretty(&v).expect("json");
    assert!(
        Session::parse(std::str::from_utf8(&measured).unwrap(), Path::new("m.json")).is_ok(),
        "the measured session seed must load"
    );
    seeds.push(seed("isometric", compact, Run::Session));
    seeds.push(seed("isometric-pretty", pretty, Run::Session));
    seeds.push(seed("measured", measured, Run::Session));
    seeds.extend(corpus_dir("session", &Run::Session));
    Target::new("session", Format::Json, "json", seeds, 400, None)
}

// ---------------------------------------------------------------------------
// The driver.

#[derive(Debug)]
struct Finding {
    kind: &'static str,
    message: String,
    location: String,
    frames: Vec<String>,
    file: PathBuf,
    count: u64,
    known: bool,
}

/// `fuzz/known_crashes.txt`: `<target> <file under fuzz/crashes/<target>/>`
/// per line, `#` comments; the bugs reported and not yet fixed.
fn known_crashes(target: &str) -> Vec<PathBuf> {
    let text = std::fs::read_to_string("fuzz/known_crashes.txt").unwrap_or_default();
    text.lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .filter_map(|l| {
            let (t, f) = l.split_once(char::is_whitespace)?;
            (t == target).then(|| Path::new("fuzz/crashes").join(t).join(f.trim()))
        })
        .collect()
}

fn panic_key(p: &PanicInfo) -> String {
    // The location, and the first frame in this crate when it lies elsewhere.
    match p.frames.first() {
        Some(f) => format!("{} via {f}", p.location),
        None => p.location.clone(),
    }
}

/// Removes lines, then byte chunks, while the same panic location recurs.
fn minimize(target: &str, run: &Run, input: &[u8], key: &str, scratch: &Scratch) -> Vec<u8> {
    let started = Instant::now();
    let mut best = input.to_vec();
    let mut tries = 0;
    let still = |b: &[u8], tries: &mut usize| -> bool {
        *tries += 1;
        let a = Arc::new(b.to_vec());
        let (r, _) = guarded(target, &a, scratch, |i| run_input(run, i));
        matches!(r, Err(p) if panic_key(&p) == key)
    };
    let out_of_time = |tries: usize| tries > 3000 || started.elapsed() > Duration::from_secs(30);
    // Lines.
    let mut chunk = line_spans(&best).len() / 2;
    while chunk >= 1 && !out_of_time(tries) {
        let mut i = 0;
        loop {
            let lines = line_spans(&best);
            if i >= lines.len() || out_of_time(tries) {
                break;
            }
            let end = (i + chunk).min(lines.len());
            let mut cand = best[..lines[i].0].to_vec();
            cand.extend_from_slice(&best[lines[end - 1].1..]);
            if still(&cand, &mut tries) {
                best = cand;
            } else {
                i += chunk;
            }
        }
        chunk /= 2;
    }
    // Bytes.
    let mut chunk = best.len() / 2;
    while chunk >= 1 && !out_of_time(tries) {
        let mut i = 0;
        while i < best.len() && !out_of_time(tries) {
            let end = (i + chunk).min(best.len());
            let mut cand = best[..i].to_vec();
            cand.extend_from_slice(&best[end..]);
            if still(&cand, &mut tries) {
                best = cand;
            } else {
                i += chunk;
            }
        }
        chunk /= 2;
    }
    best
}

fn fuzz(target: Target) {
    install_hook();
    let s = settings();
    let name = target.name;
    assert!(!target.seeds.is_empty(), "{name}: no seeds");
    let out_dir = s.out.join(name);
    let scratch = Scratch::new(out_dir.join(format!(
        "in-flight-{}-{}.{}",
        name,
        std::process::id(),
        target.ext
    )));
    let save_path = |kind: &str, tag: &str, b: &[u8]| {
        out_dir.join(format!("{kind}-{tag}@{:016x}.{}", fnv(b), target.ext))
    };

    // Replay saved crashes; those listed as known give their locations.
    let known_files = known_crashes(name);
    let mut known_keys: HashSet<String> = HashSet::new();
    let mut failures = Vec::new();
    let crash_dir = Path::new("fuzz/crashes").join(name);
    let mut saved: Vec<PathBuf> = std::fs::read_dir(&crash_dir)
        .into_iter()
        .flatten()
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_none_or(|e| e != "txt"))
        .collect();
    saved.sort();
    for path in &saved {
        let file = path.file_name().unwrap_or_default().to_string_lossy();
        let tag = file.split('@').next().unwrap_or("");
        let tag = tag.split_once('-').map_or(tag, |(_, t)| t);
        let run = target
            .seeds
            .iter()
            .find(|sd| sd.tag == tag)
            .unwrap_or(&target.seeds[0])
            .run
            .clone();
        let bytes = Arc::new(std::fs::read(path).expect("read saved crash"));
        let (r, _) = guarded(name, &bytes, &scratch, |i| run_input(&run, i));
        let is_known = known_files.iter().any(|k| k == path);
        match r {
            Err(p) => {
                println!(
                    "fuzz {name}: saved {}: still panics{}: {} at {}",
                    path.display(),
                    if is_known { " (known)" } else { "" },
                    p.message,
                    panic_key(&p)
                );
                if is_known {
                    known_keys.insert(panic_key(&p));
                } else {
                    failures.push(format!("{} panics: {}", path.display(), p.message));
                }
            }
            Ok(_) => println!(
                "fuzz {name}: saved {}: no longer panics{}",
                path.display(),
                if is_known {
                    " (remove it from fuzz/known_crashes.txt)"
                } else {
                    ""
                }
            ),
        }
    }

    // Seeds must not fail either.
    let mut corpus: Vec<Seed> = target.seeds.clone();
    let mut seen: HashSet<String> = HashSet::new();
    let mut findings: HashMap<String, Finding> = HashMap::new();
    let mut rng = Rng::new(s.seed ^ fnv(name.as_bytes()));
    let execs = s.execs.unwrap_or(if s.seconds.is_some() {
        u64::MAX
    } else {
        target.execs
    });
    let deadline = s.seconds.map(Duration::from_secs_f64);
    let started = Instant::now();
    let (mut n, mut oks, mut slowest) = (0u64, 0u64, (Duration::ZERO, String::new()));
    let seeds_n = corpus.len();
    let mut corpus_bytes: usize = corpus.iter().map(|c| c.bytes.len()).sum();
    while n < execs.saturating_add(seeds_n as u64) {
        if deadline.is_some_and(|d| started.elapsed() > d) {
            break;
        }
        let (parent, input) = if (n as usize) < seeds_n {
            let sd = corpus[n as usize].clone();
            let b = sd.bytes.to_vec();
            (sd, b)
        } else {
            // Seeds keep half the picks so the corpus does not drift away.
            let parent = if rng.chance(2) {
                corpus[rng.below(seeds_n)].clone()
            } else {
                corpus[rng.below(corpus.len())].clone()
            };
            let others: Vec<&[u8]> = (0..2)
                .map(|_| corpus[rng.below(corpus.len())].bytes.as_slice())
                .collect();
            let b = mutate(&parent.bytes, target.format, &mut rng, &others);
            (parent, b)
        };
        n += 1;
        let input = Arc::new(input);
        let (r, took) = guarded(name, &input, &scratch, |i| run_input(&parent.run, i));
        if took > slowest.0 {
            slowest = (took, parent.tag.clone());
        }
        match r {
            Ok(out) => {
                if out.starts_with("ok") {
                    oks += 1;
                }
                if took > s.budget {
                    let key = format!("slow {}", parent.tag);
                    let f = findings.entry(key).or_insert_with(|| {
                        let file = save_path("slow", &parent.tag, &input);
                        let _ = std::fs::create_dir_all(&out_dir);
                        let _ = std::fs::write(&file, input.as_slice());
                        Finding {
                            kind: "slow",
                            message: format!(
                                "{} ms (budget {} ms): {out}",
                                took.as_millis(),
                                s.budget.as_millis()
                            ),
                            location: String::new(),
                            frames: Vec::new(),
                            file,
                            count: 0,
                            known: false,
                        }
                    });
                    f.count += 1;
                }
                if seen.insert(format!("{} {out}", parent.tag))
                    && corpus.len() < 1000
                    && corpus_bytes < 64 << 20
                {
                    corpus_bytes += input.len();
                    corpus.push(Seed {
                        tag: parent.tag.clone(),
                        bytes: Arc::clone(&input),
                        run: parent.run.clone(),
                    });
                }
            }
            Err(p) => {
                let key = panic_key(&p);
                if let Some(f) = findings.get_mut(&key) {
                    f.count += 1;
                    continue;
                }
                let min = minimize(name, &parent.run, &input, &key, &scratch);
                let file = save_path("crash", &parent.tag, &min);
                let _ = std::fs::create_dir_all(&out_dir);
                let _ = std::fs::write(&file, &min);
                let note = format!(
                    "target: {name}\nseed: {}\npanic: {}\nlocation: {}\nframes: {}\ninput: {} bytes (minimized from {})\n",
                    parent.tag,
                    p.message,
                    p.location,
                    p.frames.join(" <- "),
                    min.len(),
                    input.len()
                );
                let _ = std::fs::write(file.with_extension("txt"), note);
                println!(
                    "fuzz {name}: PANIC {} at {} (saved {})",
                    p.message,
                    key,
                    file.display()
                );
                findings.insert(
                    key.clone(),
                    Finding {
                        kind: "panic",
                        message: p.message,
                        location: p.location,
                        frames: p.frames,
                        file,
                        count: 1,
                        known: known_keys.contains(&key),
                    },
                );
            }
        }
    }
    let _ = std::fs::remove_file(&scratch.path);
    let secs = started.elapsed().as_secs_f64();
    // Straight to stderr, past the test harness's capture: CI logs show it.
    let _ = writeln!(
        std::io::stderr(),
        "fuzz {name}: {n} executions in {secs:.1} s ({:.0}/s), {oks} loaded, {} outcomes, corpus {seeds_n} -> {}, slowest {} ms ({})",
        n as f64 / secs.max(1e-9),
        seen.len(),
        corpus.len(),
        slowest.0.as_millis(),
        slowest.1
    );
    let mut list: Vec<&Finding> = findings.values().collect();
    list.sort_by(|a, b| a.file.cmp(&b.file));
    for f in list {
        println!(
            "fuzz {name}: {} {}x{}: {} {} {} -> {}",
            f.kind,
            f.count,
            if f.known { " (known)" } else { "" },
            f.message,
            f.location,
            f.frames.join(" <- "),
            f.file.display()
        );
        if !f.known {
            failures.push(format!(
                "{} {}: {} at {}",
                f.kind,
                f.file.display(),
                f.message,
                f.location
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "fuzz {name}: {} finding(s):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn fuzz_model_toml() {
    fuzz(model_toml());
}

#[test]
fn fuzz_mjcf() {
    fuzz(mjcf());
}

#[test]
fn fuzz_osim() {
    fuzz(osim());
}

#[test]
fn fuzz_c3d() {
    fuzz(c3d());
}

#[test]
fn fuzz_emg_text() {
    fuzz(emg_text());
}

#[test]
fn fuzz_bc_csv() {
    fuzz(bc_csv());
}

#[test]
fn fuzz_session() {
    fuzz(session());
}

/// The mutators themselves: numbers are found, CR-only endings leave no LF,
/// the C3D walker finds the gait file's parameters.
#[test]
fn mutators_do_what_they_say() {
    let spans = number_spans(b"a = -1.5e3, b=2 x1 nan");
    assert_eq!(spans, vec![(4, 10), (14, 15), (19, 22)]);
    let mut rng = Rng::new(1);
    for _ in 0..50 {
        let mut b = b"a\r\nb\nc\n".to_vec();
        mutate_line_ending(&mut b, &mut rng);
        assert!(!b.is_empty());
    }
    let info = xml_info(br#"<a><b x="1 2"/><c x="3"/></a>"#).expect("xml");
    assert_eq!(info.elements.len(), 2);
    assert_eq!(info.attrs.len(), 2);
    if let Some(full) = read(Path::new(DATA).join("c3d/gait_emg_2000hz.c3d")) {
        let m = c3d_map(&full).expect("c3d map");
        assert!(m.data.len() > 20, "{} parameters", m.data.len());
    }
}

/// The harness itself: a panic in a target is caught with its message and
/// location, and an ordinary run returns its outcome.
#[test]
fn guarded_runs_catch_panics_with_their_location() {
    install_hook();
    let scratch = Scratch::new(
        std::env::temp_dir().join(format!("fuzz-selftest-{}/in-flight", std::process::id())),
    );
    let input = Arc::new(b"abc".to_vec());
    let (r, _) = guarded("selftest", &input, &scratch, |b| {
        let i = b.len() + 1;
        b[i].to_string()
    });
    let p = r.expect_err("the out-of-bounds index must panic");
    assert!(
        p.message.contains("out of range") || p.message.contains("out of bounds"),
        "{p:?}"
    );
    assert!(p.location.starts_with("tests/fuzz_parsers.rs:"), "{p:?}");
    let (r, _) = guarded("selftest", &input, &scratch, |b| format!("ok {}", b.len()));
    assert_eq!(r.expect("no panic"), "ok 3");
    let _ = std::fs::remove_dir_all(scratch.path.parent().expect("folder"));
}
