//! Files: reading a large one on every core, and writing safely: every file trisect writes
//! goes to a temporary file in the same folder and is then renamed into place, so a crash
//! never leaves half a file; an existing file is replaced only when asked.

use std::io::Write;
use std::mem::MaybeUninit;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

fn temp_path(target: &Path) -> PathBuf {
    let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    dir.join(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// Opens `path` for reading if it is a regular file, and refuses anything else with
/// `InvalidInput` (a FIFO would block the read, a device such as /dev/zero never end it).
/// The file is opened without blocking and then checked, so that a FIFO put in its place
/// between a check and the open cannot block either.
pub fn open_regular(path: &Path) -> std::io::Result<std::fs::File> {
    let mut opts = std::fs::OpenOptions::new();
    opts.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        opts.custom_flags(libc::O_NONBLOCK);
    }
    let file = opts.open(path)?;
    if !file.metadata()?.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file (a device, FIFO or socket): refused",
        ));
    }
    Ok(file)
}

/// At most the first `n` bytes of the regular file at `path` (all of it when shorter);
/// `None` when it is not a regular file that can be read ([`open_regular`]: never blocks).
pub fn read_head(path: &Path, n: usize) -> Option<Vec<u8>> {
    use std::io::Read as _;
    let mut head = Vec::with_capacity(n.min(1 << 20));
    open_regular(path).ok()?.take(n as u64).read_to_end(&mut head).ok()?;
    Some(head)
}

/// The whole of the file at `path`, like `std::fs::read`. A large regular file is read in
/// as many pieces as there are cores, at once: the copy out of the page cache, and the
/// faulting-in of the buffer's pages, then take a fraction of the time.
pub fn read_whole(path: &Path) -> std::io::Result<Vec<u8>> {
    #[cfg(unix)]
    {
        use std::io::Read;
        use std::os::unix::fs::FileExt;

        use rayon::prelude::*;
        let mut file = open_regular(path)?;
        let meta = file.metadata()?;
        let len = usize::try_from(meta.len()).unwrap_or(usize::MAX);
        if !meta.is_file() || len < 8 << 20 || len == usize::MAX {
            let mut bytes = Vec::new();
            file.read_to_end(&mut bytes)?;
            return Ok(bytes);
        }
        let mut bytes: Vec<u8> = Vec::new();
        bytes.try_reserve_exact(len).map_err(|e| std::io::Error::new(std::io::ErrorKind::OutOfMemory, e))?;
        let piece = len.div_ceil(rayon::current_num_threads().clamp(1, 16));
        // Each core zeroes its piece (faulting its pages in) and reads into it.
        bytes.spare_capacity_mut()[..len].par_chunks_mut(piece).for_each(|c| c.fill(MaybeUninit::new(0)));
        // SAFETY: the `len` bytes of spare capacity were all initialised just above.
        unsafe { bytes.set_len(len) };
        bytes
            .par_chunks_mut(piece)
            .enumerate()
            .try_for_each(|(k, chunk)| file.read_exact_at(chunk, (k * piece) as u64))?;
        // Whatever the file gained since its size was taken, as `fs::read` would.
        std::io::Seek::seek(&mut file, std::io::SeekFrom::Start(len as u64))?;
        file.read_to_end(&mut bytes)?;
        Ok(bytes)
    }
    #[cfg(not(unix))]
    std::fs::read(path)
}

/// Writes `bytes` to `path` atomically. With `overwrite` false an existing file is left alone
/// and the call fails with `AlreadyExists` (checked atomically: the new file is linked into
/// place, which fails if the name exists).
pub fn write_atomic(path: &Path, bytes: &[u8], overwrite: bool) -> std::io::Result<()> {
    write_parts(path, &[bytes], overwrite).map(|_| ())
}

/// [`write_atomic`] of `parts` one after the other; returns the bytes written.
///
/// Only a regular file (or nothing) is ever replaced: a device, FIFO, socket, folder or
/// symlink at `path` is an `InvalidInput` error (as root, `--update /dev/full` once replaced
/// the device node). The temporary file `.NAME.tmp-PID-N` is removed on failure, and by
/// [`remove_temps`] when SIGINT, SIGTERM or SIGHUP ends the process meanwhile; the folder is
/// synced after the rename, so the new name survives a crash.
pub fn write_parts(path: &Path, parts: &[&[u8]], overwrite: bool) -> std::io::Result<u64> {
    if let Ok(meta) = path.symlink_metadata()
        && !meta.is_file()
    {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file: refusing to replace it",
        ));
    }
    let tmp = temp_path(path);
    let _guard = TempGuard::register(&tmp);
    let result = (|| {
        let f = std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        let mut w = std::io::BufWriter::new(f);
        let mut written = 0u64;
        for part in parts {
            w.write_all(part)?;
            written += part.len() as u64;
        }
        let f = w.into_inner().map_err(std::io::IntoInnerError::into_error)?;
        f.sync_all()?;
        drop(f);
        if overwrite {
            std::fs::rename(&tmp, path)?;
        } else {
            let exists = |kind| std::io::Error::new(kind, "the file exists (add ! to overwrite)");
            match std::fs::hard_link(&tmp, path) {
                Ok(()) => std::fs::remove_file(&tmp)?,
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => return Err(exists(e.kind())),
                // A file system without hard links (FAT, some network mounts): check, then
                // rename — no longer atomic against a file appearing in between.
                Err(_) if path.symlink_metadata().is_ok() => {
                    return Err(exists(std::io::ErrorKind::AlreadyExists));
                }
                Err(_) => std::fs::rename(&tmp, path)?,
            }
        }
        sync_parent(path);
        Ok(written)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Syncs the folder holding `path` (best effort: some file systems cannot).
fn sync_parent(path: &Path) {
    #[cfg(unix)]
    {
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
    }
}

/// Whether a file name is one of [`write_parts`]'s temporary files (`.NAME.tmp-PID-N`):
/// debris of a run that was killed, which no folder walk should take for a real file.
pub fn is_temp_name(name: &std::ffi::OsStr) -> bool {
    let name = name.to_string_lossy();
    name.starts_with('.') && name.contains(".tmp-")
}

/// What else to do when a signal ends the process while a file is written (the viewer
/// restores the terminal).
static ON_SIGNAL: std::sync::OnceLock<fn()> = std::sync::OnceLock::new();

/// Sets what the signal watcher of [`write_parts`] does before the process exits (once).
pub fn on_signal(f: fn()) {
    let _ = ON_SIGNAL.set(f);
}

/// Temporary files being written, removed by [`remove_temps`] when a signal ends the process.
static TEMPS: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Removes the temporary files being written (called when a signal ends the process).
pub fn remove_temps() {
    if let Ok(mut temps) = TEMPS.lock() {
        for t in temps.drain(..) {
            let _ = std::fs::remove_file(t);
        }
    }
}

/// A temporary file on the list [`remove_temps`] clears; taken off it when dropped. The first
/// one starts a thread that waits for SIGINT, SIGTERM and SIGHUP, removes the list's files,
/// runs the [`on_signal`] hook (the viewer's terminal restore) and exits as the signal would.
struct TempGuard(PathBuf);

impl TempGuard {
    fn register(tmp: &Path) -> TempGuard {
        static WATCH: std::sync::Once = std::sync::Once::new();
        WATCH.call_once(|| {
            use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
            if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGTERM, SIGINT, SIGHUP]) {
                let _ = std::thread::Builder::new().name("temp-files".into()).spawn(move || {
                    if let Some(sig) = signals.forever().next() {
                        remove_temps();
                        if let Some(f) = ON_SIGNAL.get() {
                            f();
                        }
                        std::process::exit(128 + sig);
                    }
                });
            }
        });
        if let Ok(mut temps) = TEMPS.lock() {
            temps.push(tmp.to_path_buf());
        }
        TempGuard(tmp.to_path_buf())
    }
}

impl Drop for TempGuard {
    fn drop(&mut self) {
        if let Ok(mut temps) = TEMPS.lock() {
            temps.retain(|t| t != &self.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Large files (read in pieces on every core) and small ones come back byte for byte,
    /// sizes that do not divide evenly among the pieces included; a missing file is an error.
    #[test]
    fn read_whole_gives_the_bytes_of_the_file() {
        let dir = std::env::temp_dir().join(format!("trisect-fsx-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut rng = crate::rng::SplitMix64::new(7);
        for len in [0usize, 5, (8 << 20) - 1, (9 << 20) + 7] {
            let bytes: Vec<u8> = (0..len).map(|_| rng.next_u64() as u8).collect();
            let p = dir.join(format!("f{len}"));
            std::fs::write(&p, &bytes).unwrap();
            assert!(read_whole(&p).unwrap() == bytes, "{len} bytes");
            std::fs::remove_file(&p).unwrap();
        }
        assert!(read_whole(&dir.join("missing")).is_err());
        let _ = std::fs::remove_dir(&dir);
    }

    #[test]
    fn refuses_to_clobber_and_leaves_no_temp_files() {
        let dir = std::env::temp_dir().join(format!("trisect-fsx-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("out.md");
        let _ = std::fs::remove_file(&p);
        write_atomic(&p, b"one", false).unwrap();
        let e = write_atomic(&p, b"two", false).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::AlreadyExists);
        assert_eq!(std::fs::read(&p).unwrap(), b"one");
        write_atomic(&p, b"three", true).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"three");
        let leftovers: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
        // Nothing but a regular file is replaced: not a folder, not a symlink.
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        assert_eq!(
            write_atomic(&dir.join("sub"), b"x", true).unwrap_err().kind(),
            std::io::ErrorKind::InvalidInput
        );
        #[cfg(unix)]
        {
            let link = dir.join("link");
            std::os::unix::fs::symlink(&p, &link).unwrap();
            assert_eq!(write_atomic(&link, b"x", true).unwrap_err().kind(), std::io::ErrorKind::InvalidInput);
            assert_eq!(std::fs::read(&p).unwrap(), b"three");
        }
        assert!(
            is_temp_name(std::ffi::OsStr::new(".out.md.tmp-12-0"))
                && !is_temp_name(std::ffi::OsStr::new("out.md"))
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
