//! Buffer views: the bytes behind each view the plan needs, plain, strided or decoded from
//! meshopt compression (bounded by the view's declared size and a ratio to its input).

use gltf::json::{self, Root};

use crate::scene::source::BufferData;

/// The bytes behind one buffer view, and their stride.
pub enum ViewData<'a> {
    /// A slice of a buffer.
    Slice { bytes: &'a [u8], stride: Option<usize> },
    /// Decoded EXT_meshopt_compression data (tightly strided by the extension's byteStride).
    Decoded { bytes: Vec<u8>, stride: usize },
}

impl ViewData<'_> {
    pub(super) fn bytes(&self) -> &[u8] {
        match self {
            ViewData::Slice { bytes, .. } => bytes,
            ViewData::Decoded { bytes, .. } => bytes,
        }
    }

    pub(super) fn stride(&self) -> Option<usize> {
        match self {
            ViewData::Slice { stride, .. } => *stride,
            ViewData::Decoded { stride, .. } => Some(*stride),
        }
    }
}

/// The resolved buffer views of an asset (only those something needs; the others are `None`).
pub struct Views<'a> {
    /// Indexed like `root.buffer_views`.
    pub views: Vec<Option<ViewData<'a>>>,
}

/// The meshopt decoder refuses inputs claiming more than this expansion ratio, so that a
/// few compressed bytes cannot demand gigabytes.
const MESHOPT_MAX_RATIO: u64 = 256;

impl<'a> Views<'a> {
    /// Resolves the views in `needed` against the loaded buffers.
    pub fn resolve(
        root: &Root,
        buffers: &'a [Option<BufferData<'a>>],
        needed: &[bool],
    ) -> Result<Views<'a>, String> {
        let mut views = Vec::with_capacity(root.buffer_views.len());
        for (i, view) in root.buffer_views.iter().enumerate() {
            if !needed.get(i).copied().unwrap_or(false) {
                views.push(None);
                continue;
            }
            views.push(Some(resolve_view(root, buffers, i, view)?));
        }
        Ok(Views { views })
    }

    /// The bytes of view `index`, if it was resolved.
    pub fn view_bytes(&self, index: usize) -> Option<&[u8]> {
        self.views.get(index).and_then(|v| v.as_ref()).map(|v| v.bytes())
    }

    pub(super) fn get(&self, index: usize, path: &str) -> Result<&ViewData<'a>, String> {
        self.views
            .get(index)
            .and_then(|v| v.as_ref())
            .ok_or_else(|| format!("{path}: bufferView {index} does not exist"))
    }
}

/// The buffer a view reads from, honouring EXT_meshopt_compression (whose own `buffer` is
/// the compressed source, while the view's `buffer` is a fallback that may hold no data).
pub fn meshopt_extension(view: &json::buffer::View) -> Option<&serde_json::Map<String, serde_json::Value>> {
    let others = &view.extensions.as_ref()?.others;
    others
        .get("EXT_meshopt_compression")
        .or_else(|| others.get("KHR_meshopt_compression"))
        .and_then(|v| v.as_object())
}

/// The buffers a view needs loaded: its meshopt source if compressed, else its own buffer.
pub fn view_buffers(view: &json::buffer::View) -> Vec<usize> {
    let mut out = vec![view.buffer.value()];
    if let Some(ext) = meshopt_extension(view)
        && let Some(b) = ext.get("buffer").and_then(|v| v.as_u64())
    {
        out = vec![b as usize];
    }
    out
}

fn buffer_bytes<'a>(
    buffers: &'a [Option<BufferData<'a>>],
    index: usize,
    path: &str,
) -> Result<&'a [u8], String> {
    match buffers.get(index) {
        None => Err(format!("{path}: buffer {index} does not exist")),
        Some(None) => Err(format!("{path}: buffer {index} was not loaded")),
        Some(Some(data)) => data.bytes().map_err(|why| format!("{path}: {why}")),
    }
}

fn slice_range(
    len: usize,
    offset: u64,
    length: u64,
    path: &str,
    what: &str,
) -> Result<std::ops::Range<usize>, String> {
    let end = offset.checked_add(length).filter(|e| *e <= len as u64).ok_or_else(|| {
        format!(
            "{path}: {what} bytes {offset}..{} exceed the buffer's {len} bytes",
            offset.saturating_add(length)
        )
    })?;
    Ok(offset as usize..end as usize)
}

/// The bytes a view's own buffer holds for it (its byte offset and length; no stride, no
/// compression), for `path` in messages.
fn plain_bytes<'a>(
    buffers: &'a [Option<BufferData<'a>>],
    view: &json::buffer::View,
    path: &str,
) -> Result<&'a [u8], String> {
    let bytes = buffer_bytes(buffers, view.buffer.value(), path)?;
    let offset = view.byte_offset.map(|o| o.0).unwrap_or(0);
    Ok(&bytes[slice_range(bytes.len(), offset, view.byte_length.0, path, "view")?])
}

/// The plain bytes of view `index` (a Draco stream's), read as [`Views::resolve`] reads an
/// uncompressed view.
pub fn plain_view_bytes<'a>(
    root: &Root,
    buffers: &'a [Option<BufferData<'a>>],
    index: usize,
) -> Result<&'a [u8], String> {
    let path = format!("bufferViews[{index}]");
    let view = root.buffer_views.get(index).ok_or_else(|| format!("{path} does not exist"))?;
    plain_bytes(buffers, view, &path)
}

fn resolve_view<'a>(
    root: &Root,
    buffers: &'a [Option<BufferData<'a>>],
    index: usize,
    view: &json::buffer::View,
) -> Result<ViewData<'a>, String> {
    let path = format!("bufferViews[{index}]");
    if let Some(ext) = meshopt_extension(view) {
        return decode_meshopt(buffers, &path, ext);
    }
    let _ = root;
    let bytes = plain_bytes(buffers, view, &path)?;
    let stride = view.byte_stride.map(|s| s.0);
    if let Some(s) = stride
        && !(4..=252).contains(&s)
    {
        return Err(format!("{path}: byteStride {s} is outside 4..=252"));
    }
    Ok(ViewData::Slice { bytes, stride })
}

fn decode_meshopt<'a>(
    buffers: &'a [Option<BufferData<'a>>],
    path: &str,
    ext: &serde_json::Map<String, serde_json::Value>,
) -> Result<ViewData<'a>, String> {
    let path = format!("{path}.extensions.EXT_meshopt_compression");
    let field = |name: &str| ext.get(name).and_then(|v| v.as_u64());
    let buffer = field("buffer").ok_or_else(|| format!("{path}: no 'buffer'"))?;
    let offset = field("byteOffset").unwrap_or(0);
    let length = field("byteLength").ok_or_else(|| format!("{path}: no 'byteLength'"))?;
    let stride = field("byteStride").ok_or_else(|| format!("{path}: no 'byteStride'"))?;
    let count = field("count").ok_or_else(|| format!("{path}: no 'count'"))?;
    let mode = ext.get("mode").and_then(|v| v.as_str()).unwrap_or("");
    let filter = ext.get("filter").and_then(|v| v.as_str()).unwrap_or("NONE");
    let src_all = buffer_bytes(buffers, buffer as usize, &path)?;
    let src = &src_all[slice_range(src_all.len(), offset, length, &path, "compressed")?];
    if stride == 0 || stride > 256 {
        return Err(format!("{path}: byteStride {stride} is not supported"));
    }
    let out_len = count
        .checked_mul(stride)
        .filter(|n| *n <= (src.len() as u64).saturating_mul(MESHOPT_MAX_RATIO).saturating_add(1 << 16))
        .ok_or_else(|| {
            format!(
                "{path}: {count} × {stride} decoded bytes from {} compressed bytes is implausible: refused",
                src.len()
            )
        })?;
    let (count, stride) = (count as usize, stride as usize);
    let mut out = vec![0u8; out_len as usize];
    // SAFETY: `out` holds exactly count × stride bytes, the sizes passed; `src` is a valid
    // slice. The decoders are documented as safe for untrusted input.
    let rc = unsafe {
        match mode {
            "ATTRIBUTES" => {
                if stride % 4 != 0 {
                    return Err(format!("{path}: ATTRIBUTES byteStride {stride} is not a multiple of 4"));
                }
                meshopt::ffi::meshopt_decodeVertexBuffer(
                    out.as_mut_ptr().cast(),
                    count,
                    stride,
                    src.as_ptr(),
                    src.len(),
                )
            }
            "TRIANGLES" | "INDICES" => {
                if stride != 2 && stride != 4 {
                    return Err(format!("{path}: {mode} byteStride must be 2 or 4, not {stride}"));
                }
                if mode == "TRIANGLES" {
                    if count % 3 != 0 {
                        return Err(format!("{path}: TRIANGLES count {count} is not a multiple of 3"));
                    }
                    meshopt::ffi::meshopt_decodeIndexBuffer(
                        out.as_mut_ptr().cast(),
                        count,
                        stride,
                        src.as_ptr(),
                        src.len(),
                    )
                } else {
                    meshopt::ffi::meshopt_decodeIndexSequence(
                        out.as_mut_ptr().cast(),
                        count,
                        stride,
                        src.as_ptr(),
                        src.len(),
                    )
                }
            }
            other => return Err(format!("{path}: unknown mode '{other}'")),
        }
    };
    if rc != 0 {
        return Err(format!("{path}: meshopt data is corrupt (decoder error {rc})"));
    }
    if mode == "ATTRIBUTES" {
        // SAFETY: the filters read and write `count` elements of `stride` bytes in `out`.
        unsafe {
            match filter {
                "NONE" => {}
                "OCTAHEDRAL" if stride == 4 || stride == 8 => {
                    meshopt::ffi::meshopt_decodeFilterOct(out.as_mut_ptr().cast(), count, stride)
                }
                "QUATERNION" if stride == 8 => {
                    meshopt::ffi::meshopt_decodeFilterQuat(out.as_mut_ptr().cast(), count, stride)
                }
                "EXPONENTIAL" if stride % 4 == 0 => {
                    meshopt::ffi::meshopt_decodeFilterExp(out.as_mut_ptr().cast(), count, stride)
                }
                "COLOR" if stride == 4 || stride == 8 => {
                    meshopt::ffi::meshopt_decodeFilterColor(out.as_mut_ptr().cast(), count, stride)
                }
                other => return Err(format!("{path}: filter '{other}' does not fit byteStride {stride}")),
            }
        }
    }
    Ok(ViewData::Decoded { bytes: out, stride })
}
