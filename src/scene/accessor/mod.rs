//! Reading accessors: buffer views (plain, strided or meshopt-compressed: `views`),
//! component types (float and normalised or plain integers, as KHR_mesh_quantization allows)
//! and sparse substitution. Every offset and length is checked before it is used; nothing is
//! allocated from a count in the file until the data behind it has been found to be there.

mod views;

use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;
use gltf::json::{self, Root};

pub use views::{ViewData, Views, meshopt_extension, plain_view_bytes, view_buffers};

/// The layout of one accessor, checked.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Elements.
    pub count: usize,
    /// Component type.
    pub component: ComponentType,
    /// Components per element (1 for SCALAR … 16 for MAT4).
    pub dims: usize,
    /// Integer components map to [0, 1] or [−1, 1].
    pub normalized: bool,
    /// Matrix columns (1 for scalars and vectors).
    pub columns: usize,
}

impl Layout {
    /// Rows per column (the vector length for vectors).
    pub fn rows(&self) -> usize {
        self.dims / self.columns
    }

    /// A short name of the component type, e.g. `f32`, `u16_norm`.
    pub fn type_name(&self) -> String {
        component_name(self.component, self.normalized)
    }
}

/// `f32`, `u8`, `i16_norm`, …
pub fn component_name(c: ComponentType, normalized: bool) -> String {
    let base = match c {
        ComponentType::I8 => "i8",
        ComponentType::U8 => "u8",
        ComponentType::I16 => "i16",
        ComponentType::U16 => "u16",
        ComponentType::U32 => "u32",
        ComponentType::F32 => "f32",
    };
    if normalized && c != ComponentType::F32 { format!("{base}_norm") } else { base.to_string() }
}

fn comp_size(c: ComponentType) -> usize {
    match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

/// (components, matrix columns) of an accessor type.
fn shape_of(t: Type) -> (usize, usize) {
    match t {
        Type::Scalar => (1, 1),
        Type::Vec2 => (2, 1),
        Type::Vec3 => (3, 1),
        Type::Vec4 => (4, 1),
        Type::Mat2 => (4, 2),
        Type::Mat3 => (9, 3),
        Type::Mat4 => (16, 4),
    }
}

/// The layout of accessor `index`, or why it is unusable.
pub fn layout(root: &Root, index: usize) -> Result<Layout, String> {
    let path = format!("accessors[{index}]");
    let acc = root.accessors.get(index).ok_or_else(|| format!("{path} does not exist"))?;
    let component = match acc.component_type {
        Checked::Valid(c) => c.0,
        Checked::Invalid => return Err(format!("{path}: componentType is not a valid glTF component type")),
    };
    let (dims, columns) = match acc.type_ {
        Checked::Valid(t) => shape_of(t),
        Checked::Invalid => return Err(format!("{path}: type is not a valid accessor type")),
    };
    let count =
        usize::try_from(acc.count.0).map_err(|_| format!("{path}: count {} is too large", acc.count.0))?;
    Ok(Layout { count, component, dims, normalized: acc.normalized, columns })
}

/// Byte size of one element, including the column padding glTF requires for 1- and 2-byte
/// matrices (each column starts on a 4-byte boundary).
fn element_size(l: &Layout) -> usize {
    let cs = comp_size(l.component);
    if l.columns > 1 { l.columns * (l.rows() * cs).div_ceil(4) * 4 } else { l.dims * cs }
}

/// Decodes component `k` of an element as f64 (normalised integers mapped as glTF says).
#[inline]
fn decode(c: ComponentType, normalized: bool, b: &[u8]) -> f64 {
    match c {
        ComponentType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        ComponentType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        ComponentType::I8 => {
            let v = b[0] as i8 as f64;
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        ComponentType::U8 => {
            let v = b[0] as f64;
            if normalized { v / 255.0 } else { v }
        }
        ComponentType::I16 => {
            let v = i16::from_le_bytes([b[0], b[1]]) as f64;
            if normalized { (v / 32767.0).max(-1.0) } else { v }
        }
        ComponentType::U16 => {
            let v = u16::from_le_bytes([b[0], b[1]]) as f64;
            if normalized { v / 65535.0 } else { v }
        }
    }
}

/// Offsets of the components within one element (handles matrix column padding).
fn component_offsets(l: &Layout) -> Vec<usize> {
    let cs = comp_size(l.component);
    let rows = l.rows();
    let col_stride = if l.columns > 1 { (rows * cs).div_ceil(4) * 4 } else { rows * cs };
    (0..l.columns).flat_map(|c| (0..rows).map(move |r| c * col_stride + r * cs)).collect()
}

/// Checks that an accessor's data (dense and sparse) is all there, without reading it.
pub fn check_extent(root: &Root, views: &Views, index: usize) -> Result<Layout, String> {
    let l = layout(root, index)?;
    let path = format!("accessors[{index}]");
    let acc = &root.accessors[index];
    dense_source(views, acc, &l, &path)?;
    sparse_overrides(root, views, acc, &l, &path)?;
    Ok(l)
}

/// Calls `f(element, components)` for every element in order, components decoded to f64.
/// Sparse substitution is applied. `what` names the accessor's role for messages.
pub fn read_f64(
    root: &Root,
    views: &Views,
    index: usize,
    what: &str,
    f: impl FnMut(usize, &[f64]),
) -> Result<Layout, String> {
    read_f64_prefix(root, views, index, what, usize::MAX, f)
}

/// [`read_f64`] for the first `limit` elements only (all of them if there are fewer).
pub fn read_f64_prefix(
    root: &Root,
    views: &Views,
    index: usize,
    what: &str,
    limit: usize,
    mut f: impl FnMut(usize, &[f64]),
) -> Result<Layout, String> {
    let l = layout(root, index)?;
    let path = format!("accessors[{index}] ({what})");
    let acc = &root.accessors[index];
    let offs = component_offsets(&l);
    let mut comps = vec![0.0f64; l.dims];
    let dense = dense_source(views, acc, &l, &path)?;
    let sparse = sparse_overrides(root, views, acc, &l, &path)?;
    let mut next_sparse = 0usize;
    for i in 0..l.count.min(limit) {
        let source: Option<&[u8]> = match sparse.get(next_sparse) {
            Some((si, bytes)) if *si == i => {
                next_sparse += 1;
                // Duplicate sparse indices: the last one wins.
                let mut last = *bytes;
                while let Some((sj, b)) = sparse.get(next_sparse)
                    && *sj == i
                {
                    last = b;
                    next_sparse += 1;
                }
                Some(last)
            }
            _ => dense.as_ref().map(|(bytes, stride)| &bytes[i * stride..]),
        };
        match source {
            Some(bytes) => {
                for (c, off) in comps.iter_mut().zip(&offs) {
                    *c = decode(l.component, l.normalized, &bytes[*off..]);
                }
            }
            None => comps.iter_mut().for_each(|c| *c = 0.0),
        }
        f(i, &comps);
    }
    Ok(l)
}

/// The dense part of an accessor: bytes starting at its first element, and the stride.
/// `None` for an accessor without a bufferView, which glTF 2.0 defines as all zeros (before
/// any sparse substitution).
fn dense_source<'v>(
    views: &'v Views,
    acc: &json::Accessor,
    l: &Layout,
    path: &str,
) -> Result<Option<(&'v [u8], usize)>, String> {
    let Some(view_index) = acc.buffer_view else { return Ok(None) };
    let view = views.get(view_index.value(), path)?;
    let elem = element_size(l);
    let stride = view.stride().unwrap_or(elem);
    if stride < elem {
        return Err(format!("{path}: byteStride {stride} is smaller than an element ({elem} bytes)"));
    }
    let offset = acc.byte_offset.map(|o| o.0).unwrap_or(0);
    let bytes = view.bytes();
    if l.count > 0 {
        let need = (l.count as u64 - 1)
            .checked_mul(stride as u64)
            .and_then(|n| n.checked_add(elem as u64))
            .and_then(|n| n.checked_add(offset));
        match need {
            Some(n) if n <= bytes.len() as u64 => {}
            _ => {
                return Err(format!(
                    "{path}: {} elements of {elem} bytes (stride {stride}) from byte {offset} need more than the view's {} bytes",
                    l.count,
                    bytes.len()
                ));
            }
        }
    }
    Ok(Some((&bytes[offset.min(bytes.len() as u64) as usize..], stride)))
}

/// The sparse substitutions, sorted by element index (stable, so duplicates keep file order).
fn sparse_overrides<'v>(
    root: &Root,
    views: &'v Views,
    acc: &json::Accessor,
    l: &Layout,
    path: &str,
) -> Result<Vec<(usize, &'v [u8])>, String> {
    let Some(sparse) = &acc.sparse else { return Ok(Vec::new()) };
    let _ = root;
    let n = usize::try_from(sparse.count.0).map_err(|_| format!("{path}: sparse.count is too large"))?;
    if n > l.count {
        return Err(format!("{path}: sparse.count {n} exceeds the accessor's count {}", l.count));
    }
    let ic = match sparse.indices.component_type {
        Checked::Valid(c) => c.0,
        Checked::Invalid => return Err(format!("{path}: sparse.indices.componentType is invalid")),
    };
    let isize_ = comp_size(ic);
    if ic == ComponentType::F32 || ic == ComponentType::I8 || ic == ComponentType::I16 {
        return Err(format!("{path}: sparse.indices.componentType must be unsigned"));
    }
    let iview = views.get(sparse.indices.buffer_view.value(), path)?.bytes();
    let ioff = sparse.indices.byte_offset.0;
    let vview = views.get(sparse.values.buffer_view.value(), path)?.bytes();
    let voff = sparse.values.byte_offset.0;
    let elem = element_size(l);
    // n comes from the file: its byte sizes may not fit in u64.
    let ilen = (n as u64).checked_mul(isize_ as u64);
    let ibytes = ilen.and_then(|len| checked_sub_slice(iview, ioff, len)).ok_or_else(|| {
        format!(
            "{path}: sparse.indices need {n} × {isize_} bytes from byte {ioff}, the view has {}",
            iview.len()
        )
    })?;
    let vlen = (n as u64).checked_mul(elem as u64);
    let vbytes = vlen.and_then(|len| checked_sub_slice(vview, voff, len)).ok_or_else(|| {
        format!(
            "{path}: sparse.values need {n} × {elem} bytes from byte {voff}, the view has {}",
            vview.len()
        )
    })?;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let b = &ibytes[k * isize_..];
        let idx = match ic {
            ComponentType::U8 => b[0] as usize,
            ComponentType::U16 => u16::from_le_bytes([b[0], b[1]]) as usize,
            _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize,
        };
        if idx >= l.count {
            return Err(format!("{path}: sparse index {idx} out of range for {} elements", l.count));
        }
        out.push((idx, &vbytes[k * elem..(k + 1) * elem]));
    }
    out.sort_by_key(|(i, _)| *i);
    Ok(out)
}

fn checked_sub_slice(bytes: &[u8], offset: u64, len: u64) -> Option<&[u8]> {
    let end = offset.checked_add(len)?;
    if end > bytes.len() as u64 {
        return None;
    }
    Some(&bytes[offset as usize..end as usize])
}

/// Reads a VEC3 accessor into `out` as f64 points. Plain f32 data (the common case) takes a
/// fast path, converted in parallel when large; everything else goes through [`read_f64`].
pub fn read_vec3(
    root: &Root,
    views: &Views,
    index: usize,
    what: &str,
    out: &mut Vec<glam::DVec3>,
) -> Result<Layout, String> {
    let l = layout(root, index)?;
    let acc = &root.accessors[index];
    let path = format!("accessors[{index}] ({what})");
    if l.dims != 3 {
        return Err(format!("{path}: has {} components, not 3", l.dims));
    }
    out.try_reserve(l.count).map_err(|_| format!("{path}: cannot allocate {} points", l.count))?;
    let plain = l.component == ComponentType::F32 && acc.sparse.is_none() && l.columns == 1;
    if let (true, Some((bytes, stride))) = (plain, dense_source(views, acc, &l, &path)?) {
        let get = |i: usize| {
            let b = &bytes[i * stride..i * stride + 12];
            let f = |k: usize| f32::from_le_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]) as f64;
            glam::DVec3::new(f(0), f(4), f(8))
        };
        if l.count > 1 << 16 {
            use rayon::prelude::*;
            // Written in place by every core (no zero fill first).
            out.par_extend((0..l.count).into_par_iter().with_min_len(1 << 14).map(get));
        } else {
            out.extend((0..l.count).map(get));
        }
        return Ok(l);
    }
    read_f64(root, views, index, what, |_, c| out.push(glam::DVec3::new(c[0], c[1], c[2])))
}

/// Reads the indices of a TRIANGLES primitive straight into triangles offset by `base`,
/// checking each index against `vertex_count`. Returns the layout and the number of
/// trailing indices that form no triangle.
pub fn read_triangles(
    root: &Root,
    views: &Views,
    index: usize,
    what: &str,
    vertex_count: usize,
    base: u32,
    out: &mut Vec<[u32; 3]>,
) -> Result<(Layout, usize), String> {
    let l = layout(root, index)?;
    let acc = &root.accessors[index];
    let tight = l.dims == 1
        && acc.sparse.is_none()
        && matches!(l.component, ComponentType::U8 | ComponentType::U16 | ComponentType::U32);
    let dense =
        if tight { dense_source(views, acc, &l, &format!("{what} (accessors[{index}])"))? } else { None };
    let Some((bytes, _)) = dense.filter(|(_, s)| *s == comp_size(l.component)) else {
        let mut flat = Vec::new();
        let l = read_indices(root, views, index, what, vertex_count, &mut flat)?;
        out.extend(flat.chunks_exact(3).map(|t| [base + t[0], base + t[1], base + t[2]]));
        return Ok((l, flat.len() % 3));
    };
    let n = l.count / 3;
    out.try_reserve(n).map_err(|_| format!("{what}: cannot allocate {n} triangles"))?;
    let start = out.len();
    // One tight loop per index width: read three indices, keep the running maximum.
    // A large accessor is read by every core, and its maximum taken in a second pass.
    fn fill<const W: usize>(
        bytes: &[u8],
        n: usize,
        out: &mut Vec<[u32; 3]>,
        read: impl Fn(&[u8]) -> u32 + Sync,
    ) -> u32 {
        use rayon::prelude::*;
        let triangle = |c: &[u8]| [read(&c[..W]), read(&c[W..2 * W]), read(&c[2 * W..])];
        let bytes = &bytes[..n * 3 * W];
        if n > 1 << 16 {
            let start = out.len();
            out.par_extend(bytes.par_chunks_exact(3 * W).with_min_len(1 << 14).map(triangle));
            return out[start..]
                .par_iter()
                .with_min_len(1 << 14)
                .map(|t| t[0].max(t[1]).max(t[2]))
                .max()
                .unwrap_or(0);
        }
        let mut max = 0u32;
        out.extend(bytes.chunks_exact(3 * W).map(|c| {
            let t = triangle(c);
            max = max.max(t[0].max(t[1]).max(t[2]));
            t
        }));
        max
    }
    let max = match l.component {
        ComponentType::U8 => fill::<1>(bytes, n, out, |b| b[0] as u32),
        ComponentType::U16 => fill::<2>(bytes, n, out, |b| u16::from_le_bytes([b[0], b[1]]) as u32),
        _ => fill::<4>(bytes, n, out, |b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
    };
    // With no whole triangle read, `max` is 0 whatever the vertex count (zero included).
    if n > 0 && max as usize >= vertex_count {
        let flat = out[start..].iter().flatten().copied();
        let (pos, bad) =
            flat.enumerate().find(|(_, v)| *v as usize >= vertex_count).expect("the maximum is out of range");
        out.truncate(start);
        return Err(format!(
            "{what}: index {bad} (at position {pos}) out of range for {vertex_count} vertices"
        ));
    }
    if base != 0 {
        for t in &mut out[start..] {
            *t = [t[0] + base, t[1] + base, t[2] + base];
        }
    }
    Ok((l, l.count % 3))
}

/// Reads an index accessor (SCALAR of u8/u16/u32) into `out`, checking every index against
/// `vertex_count`. A fast path handles the common tightly-packed, non-sparse case.
pub fn read_indices(
    root: &Root,
    views: &Views,
    index: usize,
    what: &str,
    vertex_count: usize,
    out: &mut Vec<u32>,
) -> Result<Layout, String> {
    let l = layout(root, index)?;
    let path = what.to_string();
    if l.dims != 1 || !matches!(l.component, ComponentType::U8 | ComponentType::U16 | ComponentType::U32) {
        return Err(format!(
            "{path}: accessors[{index}] is {} with {} components; indices must be scalar u8, u16 or u32",
            l.type_name(),
            l.dims
        ));
    }
    let acc = &root.accessors[index];
    let out_start = out.len();
    out.try_reserve(l.count).map_err(|_| format!("{path}: cannot allocate {} indices", l.count))?;
    if acc.sparse.is_none() {
        let dense = dense_source(views, acc, &l, &format!("{path} (accessors[{index}])"))?;
        if dense.is_none() {
            out.extend(std::iter::repeat_n(0, l.count)); // no bufferView: all zeros
        }
        if let Some((bytes, stride)) = dense {
            let cs = comp_size(l.component);
            match (l.component, stride == cs) {
                (ComponentType::U32, true) => out.extend(
                    bytes[..l.count * 4]
                        .chunks_exact(4)
                        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                ),
                (ComponentType::U16, true) => out.extend(
                    bytes[..l.count * 2].chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]]) as u32),
                ),
                (ComponentType::U8, true) => out.extend(bytes[..l.count].iter().map(|b| *b as u32)),
                _ => {
                    for i in 0..l.count {
                        let b = &bytes[i * stride..];
                        out.push(match l.component {
                            ComponentType::U8 => b[0] as u32,
                            ComponentType::U16 => u16::from_le_bytes([b[0], b[1]]) as u32,
                            _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                        });
                    }
                }
            }
        }
    } else {
        read_f64(root, views, index, what, |_, c| out.push(c[0] as u32))?;
    }
    // One pass to validate; the maximum is cheap to find and gives the clearest message.
    let written = &out[out_start..];
    if let Some((pos, bad)) = written.iter().enumerate().find(|(_, v)| **v as usize >= vertex_count) {
        let bad = *bad;
        return Err(format!(
            "{path}: index {bad} (at position {pos}) out of range for {vertex_count} vertices"
        ));
    }
    Ok(l)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalised_integers_decode_as_gltf_says() {
        assert_eq!(decode(ComponentType::I8, true, &[0x81]), -1.0); // -127
        assert_eq!(decode(ComponentType::I8, true, &[0x80]), -1.0); // -128 clamps
        assert_eq!(decode(ComponentType::U8, true, &[255]), 1.0);
        assert_eq!(decode(ComponentType::I16, true, &32767i16.to_le_bytes()), 1.0);
        assert_eq!(decode(ComponentType::U16, false, &300u16.to_le_bytes()), 300.0);
        assert_eq!(decode(ComponentType::F32, false, &1.5f32.to_le_bytes()), 1.5);
    }

    #[test]
    fn matrix_columns_are_padded_for_small_components() {
        let l = Layout { count: 1, component: ComponentType::U8, dims: 9, normalized: false, columns: 3 };
        assert_eq!(element_size(&l), 12);
        assert_eq!(component_offsets(&l), vec![0, 1, 2, 4, 5, 6, 8, 9, 10]);
        let l = Layout { count: 1, component: ComponentType::F32, dims: 16, normalized: false, columns: 4 };
        assert_eq!(element_size(&l), 64);
        assert_eq!(component_offsets(&l)[15], 60);
        let l = Layout { count: 1, component: ComponentType::I16, dims: 3, normalized: true, columns: 1 };
        assert_eq!(element_size(&l), 6);
        let l = Layout { count: 1, component: ComponentType::U8, dims: 4, normalized: false, columns: 1 };
        assert_eq!(element_size(&l), 4);
        let l = Layout { count: 1, component: ComponentType::U8, dims: 4, normalized: false, columns: 2 };
        assert_eq!(element_size(&l), 8);
    }
}
