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

/// The whole of the file at `path`, like `std::fs::read`. A large regular file is read in
/// as many pieces as there are cores, at once: the copy out of the page cache, and the
/// faulting-in of the buffer's pages, then take a fraction of the time.
pub fn read_whole(path: &Path) -> std::io::Result<Vec<u8>> {
    #[cfg(unix)]
    {
        use std::io::Read;
        use std::os::unix::fs::FileExt;

        use rayon::prelude::*;
        let mut file = std::fs::File::open(path)?;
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
    let tmp = temp_path(path);
    let result = (|| {
        let mut f = std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        if overwrite {
            std::fs::rename(&tmp, path)
        } else {
            let exists = |kind| std::io::Error::new(kind, "the file exists (add ! to overwrite)");
            match std::fs::hard_link(&tmp, path) {
                Ok(()) => std::fs::remove_file(&tmp),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(exists(e.kind())),
                // A file system without hard links (FAT, some network mounts): check, then
                // rename — no longer atomic against a file appearing in between.
                Err(_) if path.symlink_metadata().is_ok() => Err(exists(std::io::ErrorKind::AlreadyExists)),
                Err(_) => std::fs::rename(&tmp, path),
            }
        }
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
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
        let mut rng = crate::generate::SplitMix64::new(7);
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
        let _ = std::fs::remove_dir_all(&dir);
    }
}
