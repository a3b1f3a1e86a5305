//! No allocation driven by a number in the file (SPEC §7): every invalid sample, every
//! fixture, every hostile file of #19 and every corpus model loads (or fails) with a peak
//! heap use below 64 × its data + 2 KiB per object of its JSON + 16 MiB, measured by a
//! counting global allocator, in a process whose address space is capped. A file declaring a
//! byteLength of 1e15 over 44 bytes must not even ask for that much.
//!
//! This binary has a single test so that nothing else allocates while it measures.

#[allow(dead_code, unused_imports)]
#[path = "support/mod.rs"]
mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use trisect::scene::{self, LoadOptions};

/// Counts live bytes and their peak, and remembers the largest single request. Requests of
/// 4 GiB or more are refused (null), so that a regression fails this test instead of the
/// machine.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static LARGEST: AtomicUsize = AtomicUsize::new(0);
const REFUSE: usize = 4 << 30;

impl Counting {
    fn grew(size: usize) {
        let live = LIVE.fetch_add(size, Ordering::Relaxed) + size;
        PEAK.fetch_max(live, Ordering::Relaxed);
    }
}

// SAFETY: every call forwards to the system allocator with the caller's layout; the
// counters are only statistics.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        if layout.size() >= REFUSE {
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded as is.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            Counting::grew(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        if layout.size() >= REFUSE {
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded as is.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            Counting::grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded as is.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        if new_size >= REFUSE {
            return std::ptr::null_mut();
        }
        // SAFETY: forwarded as is.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            Counting::grew(new_size);
        }
        p
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const SLACK: usize = 16 << 20;

/// What one object of the JSON (a node, an accessor, a primitive, …) may cost.
const OBJECT: usize = 2 << 10;

fn model_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            model_files(&p, out);
        } else if matches!(p.extension().and_then(|x| x.to_str()), Some("gltf" | "glb")) {
            out.push(p);
        }
    }
}

/// The data a file may legitimately make the loader hold: the file and the `.bin` files
/// beside it.
fn data_size(path: &Path) -> usize {
    let mut n = std::fs::metadata(path).unwrap().len() as usize;
    for e in std::fs::read_dir(path.parent().unwrap()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) == Some("bin") {
            n += std::fs::metadata(&p).unwrap().len() as usize;
        }
    }
    n
}

/// The objects in the file's JSON arrays (nodes, accessors, materials, …, and the primitives
/// of meshes): each may cost its parsed form and trisect's record of it, about a kilobyte,
/// however few bytes it takes in the file (`{}` is a valid node).
fn json_objects(path: &Path) -> usize {
    let bytes = std::fs::read(path).unwrap();
    let json: &[u8] = if bytes.starts_with(b"glTF") && bytes.len() >= 20 {
        let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        bytes.get(20..20 + len).unwrap_or(&[])
    } else {
        &bytes
    };
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(json) else { return 0 };
    let Some(top) = v.as_object() else { return 0 };
    let mut n = 0;
    for (key, value) in top {
        if let Some(items) = value.as_array() {
            n += items.len();
            if key == "meshes" {
                n += items.iter().filter_map(|m| m["primitives"].as_array()).map(Vec::len).sum::<usize>();
            }
        }
    }
    n
}

/// Loads on a thread; a load that has not finished after 5 s ends the process (its thread
/// would go on allocating and spoil every later measurement).
fn load_or_exit(path: &Path) -> trisect::Result<trisect::scene::Scene> {
    let (tx, rx) = std::sync::mpsc::channel();
    let p = path.to_path_buf();
    std::thread::spawn(move || {
        let _ = tx.send(scene::load_path(&p, &LoadOptions::default()));
    });
    match rx.recv_timeout(std::time::Duration::from_secs(5)) {
        Ok(r) => r,
        Err(e) => {
            // Straight to stderr: the test harness' capture would be lost by the exit.
            use std::io::Write as _;
            let _ =
                writeln!(std::io::stderr(), "{}: the load did not finish ({e:?}); stopping", path.display());
            std::process::exit(101);
        }
    }
}

/// Caps this process's address space, so that an allocation the budget should have refused
/// fails here (as a null from the allocator, an abort of this test) instead of taking the
/// machine's memory.
fn limit_address_space() {
    #[cfg(target_os = "linux")]
    {
        let cap: libc::rlim_t = 16 << 30;
        let lim = libc::rlimit { rlim_cur: cap, rlim_max: cap };
        // SAFETY: setrlimit reads the struct; lowering a soft limit is always allowed.
        unsafe { libc::setrlimit(libc::RLIMIT_AS, &lim) };
    }
}

#[test]
#[cfg_attr(not(corpus), ignore = "needs the sample corpus ../shared/gltf-samples")]
fn loads_allocate_in_proportion_to_the_data() {
    limit_address_space();
    let mut files = Vec::new();
    model_files(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/invalid"), &mut files);
    // The hostile files of #19, written for this run.
    let hostile = common::scratch("alloc-hostile");
    for h in common::hostile::files() {
        let p = hostile.join(h.name);
        std::fs::write(&p, &h.bytes).unwrap();
        files.push(p);
    }
    for depth in [20_000, 100_000] {
        let p = hostile.join(format!("chain{depth}.gltf"));
        std::fs::write(&p, common::hostile::deep_chain(depth)).unwrap();
        files.push(p);
    }
    let fixtures = files.len();
    if let Some(dir) = common::samples_dir() {
        model_files(&dir, &mut files);
    }
    // Warm up whatever the loader initialises once (rayon's pool, std's buffers).
    let _ = scene::load("@assignment", &LoadOptions::default()).unwrap();

    let mut failures = Vec::new();
    let mut report = Vec::new();
    for f in &files {
        let bound = 64 * data_size(f) + OBJECT * json_objects(f) + SLACK;
        let base = LIVE.load(Ordering::Relaxed);
        PEAK.store(base, Ordering::Relaxed);
        LARGEST.store(0, Ordering::Relaxed);
        let result = load_or_exit(f);
        let peak = PEAK.load(Ordering::Relaxed) - base;
        let largest = LARGEST.load(Ordering::Relaxed);
        drop(result);
        report.push((peak, f.display().to_string()));
        if peak > bound || largest > bound {
            failures.push(format!(
                "{}: peak {peak} bytes, largest request {largest} bytes; bound {bound} (64 × {} + 2 KiB × {} objects + 16 MiB)",
                f.display(),
                data_size(f),
                json_objects(f)
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(files.len() > fixtures || fixtures >= 30, "only {} files measured", files.len());
    // Print the heaviest for whoever tunes the loader (`--nocapture`).
    report.sort();
    for (peak, f) in report.iter().rev().take(5) {
        eprintln!("{:>10} bytes peak  {f}", peak);
    }
    let _ = std::fs::remove_dir_all(&hostile);
}
