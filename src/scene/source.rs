//! The bytes of a glTF asset: the file itself (JSON or GLB container) and the buffers its
//! URIs name, resolved safely.
//!
//! Safety rules: nothing is fetched from the network; `file:` and other schemes are refused;
//! a relative URI must stay inside the asset's folder (no absolute paths, no `..`, no
//! symlink leaving the folder) unless the caller allows outside paths. Sizes declared in the
//! file are checked against the real data before anything is allocated from them.

use std::ops::Range;
use std::path::{Component, Path, PathBuf};

use base64::Engine as _;

/// Where the bytes came from, for messages.
#[derive(Debug, Clone)]
pub struct Origin {
    /// The name shown to the user (the path as given, or `@assignment`).
    pub name: String,
    /// The folder relative URIs resolve against; `None` for built-in scenes.
    pub dir: Option<PathBuf>,
}

/// An asset's bytes: the JSON part and, for a GLB, its BIN chunk.
pub struct Asset {
    /// Provenance.
    pub origin: Origin,
    /// The whole file.
    pub bytes: Vec<u8>,
    /// The JSON text inside `bytes`.
    pub json: Range<usize>,
    /// The GLB BIN chunk inside `bytes`, if any.
    pub bin: Option<Range<usize>>,
}

const GLB_MAGIC: u32 = 0x4654_6C67; // "glTF"
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"

impl Asset {
    /// Wraps a file's bytes, splitting a GLB container into its chunks.
    pub fn from_bytes(origin: Origin, bytes: Vec<u8>) -> Result<Asset, String> {
        if bytes.len() >= 4 && read_u32(&bytes, 0) == Some(GLB_MAGIC) {
            let (json, bin) = split_glb(&bytes)?;
            return Ok(Asset { origin, bytes, json, bin });
        }
        if bytes.iter().all(|b| b.is_ascii_whitespace()) {
            return Err("the file is empty: expected glTF JSON or a GLB container".into());
        }
        let json = 0..bytes.len();
        Ok(Asset { origin, bytes, json, bin: None })
    }

    /// The JSON text.
    pub fn json_bytes(&self) -> &[u8] {
        &self.bytes[self.json.clone()]
    }

    /// The GLB BIN chunk.
    pub fn bin_bytes(&self) -> Option<&[u8]> {
        self.bin.clone().map(|r| &self.bytes[r])
    }
}

fn read_u32(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Splits a GLB into its JSON and BIN chunk ranges, checking every length against the file.
fn split_glb(bytes: &[u8]) -> Result<(Range<usize>, Option<Range<usize>>), String> {
    if bytes.len() < 12 {
        return Err(format!("GLB header is truncated: {} of 12 bytes", bytes.len()));
    }
    let version = read_u32(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(format!("GLB version {version} is not supported (glTF 2.0 needs version 2)"));
    }
    let declared = read_u32(bytes, 8).unwrap_or(0) as usize;
    if declared > bytes.len() {
        return Err(format!(
            "GLB is truncated: the header declares {declared} bytes but the file has {}",
            bytes.len()
        ));
    }
    if declared < 12 {
        return Err(format!("GLB header declares a length of {declared} bytes, less than the header"));
    }
    let end = declared;
    let mut at = 12usize;
    let mut json = None;
    let mut bin = None;
    let mut index = 0;
    while at < end {
        let (Some(len), Some(kind)) = (read_u32(bytes, at), read_u32(bytes, at + 4)) else {
            return Err(format!("GLB chunk {index} header at byte {at} is truncated"));
        };
        let start = at + 8;
        let stop = start.checked_add(len as usize).filter(|s| *s <= end).ok_or_else(|| {
            format!(
                "GLB chunk {index} declares {len} bytes at byte {start} but only {} remain",
                end.saturating_sub(start)
            )
        })?;
        match kind {
            CHUNK_JSON if index == 0 => json = Some(start..stop),
            _ if index == 0 => {
                return Err(format!("GLB chunk 0 must be JSON, found type 0x{kind:08x}"));
            }
            CHUNK_JSON => return Err(format!("GLB chunk {index} is a second JSON chunk")),
            CHUNK_BIN if index == 1 => bin = Some(start..stop),
            CHUNK_BIN => return Err(format!("GLB chunk {index} is a BIN chunk out of place")),
            _ => {} // Unknown chunks are ignored, as the spec says.
        }
        // Chunks are 4-byte aligned; a writer that did not pad is tolerated: the next chunk is
        // read where padding would end it, unless no chunk header is there and one is right
        // at the end of this chunk.
        let aligned = stop.div_ceil(4) * 4;
        let header_at = |k: usize| matches!(read_u32(bytes, k + 4), Some(CHUNK_JSON | CHUNK_BIN));
        at = if aligned != stop && aligned < end && !header_at(aligned) && header_at(stop) {
            stop
        } else {
            aligned
        };
        index += 1;
    }
    let json = json.ok_or("GLB has no JSON chunk")?;
    Ok((json, bin))
}

/// What a buffer's bytes are.
pub enum BufferData<'a> {
    /// Borrowed from the asset (GLB BIN chunk).
    Borrowed(&'a [u8]),
    /// Read or decoded from a URI.
    Owned(Vec<u8>),
    /// The buffer has no data (no URI, or the GLB has no BIN chunk). Allowed for meshopt
    /// fallback buffers; an error if anything reads it.
    Missing(String),
}

impl BufferData<'_> {
    /// The bytes, or why there are none.
    pub fn bytes(&self) -> Result<&[u8], &str> {
        match self {
            BufferData::Borrowed(b) => Ok(b),
            BufferData::Owned(v) => Ok(v),
            BufferData::Missing(why) => Err(why),
        }
    }
}

/// Options that loosen the URI rules.
#[derive(Debug, Clone, Copy, Default)]
pub struct UriPolicy {
    /// Allow relative paths that leave the asset's folder, and absolute paths.
    pub allow_outside: bool,
}

/// Loads buffer `index` with the given URI (or the GLB chunk for buffer 0 without URI).
/// `declared` is the buffer's `byteLength`; the data must hold at least that many bytes.
pub fn load_buffer<'a>(
    asset: &'a Asset,
    index: usize,
    uri: Option<&str>,
    declared: u64,
    policy: UriPolicy,
) -> Result<BufferData<'a>, String> {
    let here = format!("buffers[{index}]");
    let data = match uri {
        None => match (index, asset.bin_bytes()) {
            (0, Some(bin)) => BufferData::Borrowed(bin),
            _ => {
                return Ok(BufferData::Missing(format!(
                    "{here} has no data (no uri{})",
                    if asset.bin.is_some() { "" } else { " and no GLB BIN chunk" }
                )));
            }
        },
        Some(uri) => {
            BufferData::Owned(read_uri(asset, uri, policy, declared).map_err(|e| format!("{here}: {e}"))?)
        }
    };
    let have = data.bytes().map(|b| b.len() as u64).unwrap_or(0);
    if have < declared {
        return Err(format!("{here}: byteLength is {declared} but the data has only {have} bytes"));
    }
    Ok(data)
}

/// Reads the bytes a URI names: a base64 `data:` URI or a file next to the asset. Of a file,
/// at most `limit` bytes are read (the buffer's `byteLength`: a 44-byte buffer naming a 2 GB
/// file reads 44 bytes), and only a regular file is read at all (a FIFO would block, a
/// device never end).
pub fn read_uri(asset: &Asset, uri: &str, policy: UriPolicy, limit: u64) -> Result<Vec<u8>, String> {
    if let Some(rest) = strip_prefix_ignore_case(uri, "data:") {
        return decode_data_uri(rest);
    }
    if let Some(scheme) = uri_scheme(uri) {
        return Err(match scheme.to_ascii_lowercase().as_str() {
            "http" | "https" => {
                format!("uri '{}' is a web address: trisect never fetches from the network", short(uri))
            }
            "file" => {
                format!("uri '{}' is a file: URI: refused (use a path relative to the asset)", short(uri))
            }
            other => format!("uri '{}' has scheme '{other}:' which trisect does not read", short(uri)),
        });
    }
    let path = resolve_relative(asset, uri, policy)?;
    let fail = |e: std::io::Error| format!("cannot read '{}': {e}", path.display());
    let file = crate::fsx::open_regular(&path).map_err(fail)?;
    let len = file.metadata().map_err(fail)?.len().min(limit);
    let mut bytes = Vec::new();
    bytes
        .try_reserve_exact(len as usize)
        .map_err(|_| format!("cannot allocate {len} bytes for '{}'", path.display()))?;
    use std::io::Read as _;
    file.take(limit).read_to_end(&mut bytes).map_err(fail)?;
    Ok(bytes)
}

fn strip_prefix_ignore_case<'a>(s: &'a str, prefix: &str) -> Option<&'a str> {
    let head = s.get(..prefix.len())?;
    head.eq_ignore_ascii_case(prefix).then(|| &s[prefix.len()..])
}

/// The scheme of an absolute URI (`http` in `http://…`); a Windows drive letter (`C:`) is
/// a path, not a scheme.
fn uri_scheme(uri: &str) -> Option<&str> {
    let colon = uri.find(':')?;
    let scheme = &uri[..colon];
    let valid = scheme.len() > 1
        && scheme.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && scheme.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'));
    valid.then_some(scheme)
}

fn short(uri: &str) -> String {
    if uri.chars().count() > 60 {
        format!("{}…", uri.chars().take(60).collect::<String>())
    } else {
        uri.to_string()
    }
}

fn decode_data_uri(rest: &str) -> Result<Vec<u8>, String> {
    let comma = rest.find(',').ok_or("data: URI has no ',' before its payload")?;
    let (meta, payload) = (&rest[..comma], &rest[comma + 1..]);
    if !meta.split(';').any(|p| p.eq_ignore_ascii_case("base64")) {
        // Percent-encoded payloads are legal but never used for binary buffers.
        let decoded: Vec<u8> = percent_encoding::percent_decode_str(payload).collect();
        return Ok(decoded);
    }
    let engine = base64::engine::general_purpose::STANDARD_PAD_INDIFFERENT;
    let payload = payload.trim_end();
    engine.decode(payload).map_err(|e| format!("data: URI is not valid base64 ({e})"))
}

/// Resolves a relative URI against the asset's folder, enforcing the folder rule.
fn resolve_relative(asset: &Asset, uri: &str, policy: UriPolicy) -> Result<PathBuf, String> {
    let dir = asset
        .origin
        .dir
        .as_deref()
        .ok_or_else(|| format!("uri '{}' cannot be resolved: the scene has no folder", short(uri)))?;
    let decoded = percent_encoding::percent_decode_str(uri)
        .decode_utf8()
        .map_err(|_| format!("uri '{}' is not valid UTF-8 after percent-decoding", short(uri)))?;
    let rel = Path::new(decoded.as_ref());
    if decoded.contains('\0') {
        return Err("uri contains a NUL byte".into());
    }
    let escapes = rel.is_absolute()
        || decoded.starts_with('/')
        || decoded.starts_with('\\')
        || decoded.get(1..2) == Some(":")
        || rel
            .components()
            .any(|c| matches!(c, Component::ParentDir | Component::RootDir | Component::Prefix(_)));
    if escapes && !policy.allow_outside {
        return Err(format!(
            "uri '{}' points outside the asset's folder: refused (pass --allow-outside-uris to allow it)",
            short(uri)
        ));
    }
    let path = dir.join(rel);
    if !policy.allow_outside {
        // A symlink inside the folder may still lead outside it.
        let real_dir = dir.canonicalize().map_err(|e| format!("cannot resolve '{}': {e}", dir.display()))?;
        let real = path.canonicalize().map_err(|e| format!("cannot read '{}': {e}", path.display()))?;
        if !real.starts_with(&real_dir) {
            return Err(format!(
                "uri '{}' resolves to '{}', outside the asset's folder: refused (pass --allow-outside-uris to allow it)",
                short(uri),
                real.display()
            ));
        }
        return Ok(real);
    }
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn glb(chunks: &[(u32, &[u8])], declared_extra: i64) -> Vec<u8> {
        let mut body = Vec::new();
        for (kind, data) in chunks {
            body.extend_from_slice(&(data.len() as u32).to_le_bytes());
            body.extend_from_slice(&kind.to_le_bytes());
            body.extend_from_slice(data);
            while body.len() % 4 != 0 {
                body.push(0);
            }
        }
        let total = (12 + body.len()) as i64 + declared_extra;
        let mut out = Vec::new();
        out.extend_from_slice(&GLB_MAGIC.to_le_bytes());
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&body);
        out
    }

    fn origin() -> Origin {
        Origin { name: "t.glb".into(), dir: None }
    }

    #[test]
    fn glb_chunks_are_found() {
        let bytes = glb(&[(CHUNK_JSON, b"{}  "), (CHUNK_BIN, &[1, 2, 3, 4])], 0);
        let a = Asset::from_bytes(origin(), bytes).unwrap();
        assert_eq!(a.json_bytes(), b"{}  ");
        assert_eq!(a.bin_bytes(), Some(&[1u8, 2, 3, 4][..]));
    }

    #[test]
    fn glb_lies_are_errors() {
        let e = Asset::from_bytes(origin(), glb(&[(CHUNK_JSON, b"{}  ")], 100)).err().unwrap();
        assert!(e.contains("truncated"), "{e}");
        let mut bytes = glb(&[(CHUNK_JSON, b"{}  ")], 0);
        bytes[12..16].copy_from_slice(&1000u32.to_le_bytes());
        let e = Asset::from_bytes(origin(), bytes).err().unwrap();
        assert!(e.contains("declares 1000 bytes"), "{e}");
        let e = Asset::from_bytes(origin(), glb(&[(CHUNK_BIN, b"abcd")], 0)).err().unwrap();
        assert!(e.contains("must be JSON"), "{e}");
        let e = Asset::from_bytes(origin(), b"glTF\x02\0\0\0".to_vec()).err().unwrap();
        assert!(e.contains("truncated"), "{e}");
    }

    #[test]
    fn schemes_are_refused() {
        let a = Asset::from_bytes(origin(), b"{}".to_vec()).unwrap();
        let p = UriPolicy::default();
        assert!(read_uri(&a, "https://example.com/x.bin", p, 99).unwrap_err().contains("never fetches"));
        assert!(read_uri(&a, "file:///etc/passwd", p, 99).unwrap_err().contains("file: URI"));
        assert_eq!(read_uri(&a, "data:application/octet-stream;base64,AAEC", p, 99).unwrap(), vec![0, 1, 2]);
        assert_eq!(uri_scheme("C:/x.bin"), None);
    }

    #[test]
    fn paths_must_stay_in_the_folder() {
        let dir = std::env::temp_dir().join(format!("trisect-uri-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(dir.join("sub/in side.bin"), [7u8]).unwrap();
        let a = Asset {
            origin: Origin { name: "x.gltf".into(), dir: Some(dir.join("sub")) },
            bytes: b"{}".to_vec(),
            json: 0..2,
            bin: None,
        };
        let p = UriPolicy::default();
        assert_eq!(read_uri(&a, "in%20side.bin", p, 99).unwrap(), vec![7]);
        // A file is read only up to the buffer's byteLength, however large it is.
        let big = std::fs::File::create(dir.join("sub/big.bin")).unwrap();
        big.set_len(1 << 40).unwrap();
        assert_eq!(read_uri(&a, "big.bin", p, 5).unwrap(), vec![0; 5]);
        assert!(read_uri(&a, "../sub/in%20side.bin", p, 99).unwrap_err().contains("outside"));
        assert!(read_uri(&a, "/etc/passwd", p, 99).unwrap_err().contains("outside"));
        assert_eq!(
            read_uri(&a, "../sub/in%20side.bin", UriPolicy { allow_outside: true }, 99).unwrap(),
            vec![7]
        );
        #[cfg(unix)]
        {
            std::fs::write(dir.join("secret.bin"), [9u8]).unwrap();
            let link = dir.join("sub/link.bin");
            let _ = std::fs::remove_file(&link);
            std::os::unix::fs::symlink(dir.join("secret.bin"), &link).unwrap();
            assert!(read_uri(&a, "link.bin", p, 99).unwrap_err().contains("outside the asset's folder"));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
