//! Work counted before it is done (SPEC §7): what a file implies — world triangles and
//! vertices over every instance, primitive instances, bytes to decode, morph-target work —
//! is computed from its JSON alone and checked against a budget before any large
//! allocation, so that a 659 KB file cannot ask for 6.7 GB or an hour.
//!
//! The budget: at most [`DEFAULT_MAX_TRIANGLES`] world triangles (or `--max-triangles N`),
//! and — unless `--max-triangles` is given, which says the user expects a large scene — a
//! load that needs at most [`MEMORY_PER_BYTE`] bytes of memory per byte of the file's data
//! plus [`MEMORY_FLOOR`], and morph work of at most [`MORPH_PER_BYTE`] vertex updates per
//! byte plus [`MORPH_FLOOR`]. The counts are upper bounds of what the load can make: an
//! accessor's count is taken as declared but never more than its bufferView's declared
//! bytes can hold (the load checks those bytes later), and an accessor without a bufferView
//! at most what the loader allows it.

use gltf::json::Root;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;

/// The most world triangles a scene may have unless `--max-triangles` says otherwise.
pub const DEFAULT_MAX_TRIANGLES: u64 = 20_000_000;

/// Bytes of memory a load may use per byte of the file's data (the file and the buffers it
/// reads), beyond [`MEMORY_FLOOR`].
pub const MEMORY_PER_BYTE: u64 = 64;

/// Memory any load may use, however small the file.
pub const MEMORY_FLOOR: u64 = 16 << 20;

/// Morph-target vertex updates per byte of data, beyond [`MORPH_FLOOR`].
pub const MORPH_PER_BYTE: u64 = 8;

/// Morph-target vertex updates any file may ask for.
pub const MORPH_FLOOR: u64 = 1 << 26;

/// The most elements an accessor without a bufferView (all zeros by the glTF spec) may have:
/// 1024 per sparse element it carries, and at least this many.
pub const DATALESS_MIN: u64 = 1 << 20;

/// Peak heap per world triangle while the BVH is built, beyond the load (measured on the
/// 1.3M-triangle icosphere: about 250 B; rounded up).
pub const BUILD_BYTES_PER_TRIANGLE: u64 = 300;

/// What a file implies, counted from its JSON.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Work {
    /// World triangles, over every instance.
    pub triangles: u64,
    /// World vertices (each instance has its own).
    pub vertices: u64,
    /// Primitive instances (a node's use of a mesh primitive).
    pub instances: u64,
    /// Bytes decoded from compressed views (EXT_meshopt_compression).
    pub decoded: u64,
    /// Morph-target vertex updates (vertices × targets with a non-zero weight, per instance).
    pub morph: u64,
    /// Vertices of the largest skinned primitive (its per-vertex matrices are temporary).
    pub skinned_max: u64,
    /// Indices of the largest strip or fan (expanded through a temporary list).
    pub indices_max: u64,
}

impl Work {
    /// The heap the load needs at most, in bytes: the world arrays, the instance records, the
    /// decoded views and the largest temporaries.
    pub fn load_bytes(&self) -> u64 {
        self.triangles
            .saturating_mul(12)
            .saturating_add(self.vertices.saturating_mul(24))
            .saturating_add(self.instances.saturating_mul(96))
            .saturating_add(self.decoded)
            .saturating_add(self.skinned_max.saturating_mul(176))
            .saturating_add(self.indices_max.saturating_mul(4))
    }

    /// The heap of the load and the BVH build together, at most.
    pub fn open_bytes(&self) -> u64 {
        self.load_bytes().saturating_add(self.triangles.saturating_mul(BUILD_BYTES_PER_TRIANGLE))
    }
}

/// The limits a load runs under.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// The most world triangles.
    pub max_triangles: u64,
    /// The user set `max_triangles` (so the bounds derived from the file's size are lifted).
    pub explicit: bool,
}

impl Limits {
    /// The limits for `--max-triangles` (or its absence).
    pub fn new(max_triangles: Option<u64>) -> Limits {
        Limits {
            max_triangles: max_triangles.unwrap_or(DEFAULT_MAX_TRIANGLES),
            explicit: max_triangles.is_some(),
        }
    }
}

impl Default for Limits {
    fn default() -> Limits {
        Limits::new(None)
    }
}

/// The memory a file of `data` bytes may make the load use.
pub fn memory_budget(data: u64) -> u64 {
    data.saturating_mul(MEMORY_PER_BYTE).saturating_add(MEMORY_FLOOR)
}

/// Checks `work` against the limits; `data` is the file's bytes and the buffers it reads,
/// `biggest` names what contributes most (for the message), `available` the memory the
/// system has (if known).
pub fn check(
    work: &Work,
    data: u64,
    limits: Limits,
    biggest: &str,
    available: Option<u64>,
) -> Result<(), String> {
    let n = |v: u64| group(v);
    check_ceiling(work, limits, biggest)?;
    if !limits.explicit {
        let budget = memory_budget(data);
        if work.load_bytes() > budget {
            let decoded = if work.decoded > 0 {
                format!(", and {} bytes decoded from compressed views,", n(work.decoded))
            } else {
                String::new()
            };
            return Err(format!(
                "the scene expands to {} world triangles and {} world vertices ({biggest}){decoded} from {} bytes of data: \
                 its load would need {} MiB, more than the {} MiB such a file may use ({MEMORY_PER_BYTE} B per byte of data + 16 MiB); \
                 pass --max-triangles {} to open it anyway",
                n(work.triangles),
                n(work.vertices),
                n(data),
                work.load_bytes() >> 20,
                budget >> 20,
                work.triangles.max(1)
            ));
        }
        let morph = data.saturating_mul(MORPH_PER_BYTE).saturating_add(MORPH_FLOOR);
        if work.morph > morph {
            return Err(format!(
                "morph targets ask for {} vertex updates across instances from {} bytes of data, more than the {} such a file may: \
                 pass --max-triangles {} to open it anyway",
                n(work.morph),
                n(data),
                n(morph),
                work.triangles.max(1)
            ));
        }
    }
    if let Some(avail) = available
        && work.open_bytes() > avail
    {
        return Err(format!(
            "the scene has {} world triangles and {} world vertices and needs about {} MiB to open, more than the {} MiB available",
            n(work.triangles),
            n(work.vertices),
            work.open_bytes() >> 20,
            avail >> 20
        ));
    }
    Ok(())
}

/// Checks the triangle ceiling alone: what needs no data, before any buffer is read.
pub fn check_ceiling(work: &Work, limits: Limits, biggest: &str) -> Result<(), String> {
    if work.triangles > limits.max_triangles {
        let how = if limits.explicit { "--max-triangles" } else { "the default --max-triangles" };
        return Err(format!(
            "the scene expands to {} world triangles ({biggest}), more than {how} of {}: pass --max-triangles {} to open it",
            group(work.triangles),
            group(limits.max_triangles),
            work.triangles
        ));
    }
    let instances_max = limits.max_triangles.saturating_mul(4).saturating_add(1 << 20);
    if work.instances > instances_max {
        return Err(format!(
            "the scene has {} primitive instances ({biggest}), more than {} (four per triangle that --max-triangles allows, and a million)",
            group(work.instances),
            group(instances_max)
        ));
    }
    Ok(())
}

/// The memory the system has available now (Linux: MemAvailable), if known.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The most elements accessor `index` can yield, from the JSON: its count, but no more than
/// its bufferView's declared bytes hold (decoded size for a compressed view), or, without a
/// bufferView, than the loader allows. 0 for an accessor that does not exist or has no valid
/// type (the load reports it).
pub fn elements(root: &Root, index: usize) -> u64 {
    let Some(acc) = root.accessors.get(index) else { return 0 };
    let count = acc.count.0;
    if !sparse_consistent(root, acc) {
        return 0; // the load refuses it, naming the sparse view
    }
    let Some(view) = acc.buffer_view else {
        return count.min(dataless_cap(root, acc));
    };
    let Some(view) = root.buffer_views.get(view.value()) else { return 0 };
    let (Checked::Valid(c), Checked::Valid(t)) = (&acc.component_type, &acc.type_) else { return 0 };
    let elem = element_bytes(c.0, *t);
    let len = match super::accessor::meshopt_extension(view) {
        Some(ext) => {
            let f = |k: &str| ext.get(k).and_then(|v| v.as_u64()).unwrap_or(0);
            f("count").saturating_mul(f("byteStride"))
        }
        None => view.byte_length.0,
    };
    let stride = view.byte_stride.map(|s| s.0 as u64).unwrap_or(elem).max(1);
    let offset = acc.byte_offset.map(|o| o.0).unwrap_or(0);
    match len.checked_sub(offset).and_then(|l| l.checked_sub(elem)) {
        Some(rest) => count.min(rest / stride + 1),
        None => 0,
    }
}

/// The most elements an accessor without a bufferView may have: 1024 per sparse element
/// (counted no higher than the sparse index view's declared bytes hold), at least
/// [`DATALESS_MIN`].
pub fn dataless_cap(root: &Root, acc: &gltf::json::Accessor) -> u64 {
    let sparse = acc.sparse.as_ref().map_or(0, |s| s.count.0.min(sparse_held(root, s)));
    sparse.saturating_mul(1024).max(DATALESS_MIN)
}

/// Whether an accessor's sparse count fits the bytes its index view declares (if it has a
/// sparse part at all).
pub fn sparse_consistent(root: &Root, acc: &gltf::json::Accessor) -> bool {
    acc.sparse.as_ref().is_none_or(|s| s.count.0 <= sparse_held(root, s))
}

/// How many sparse indices the index view's declared bytes hold.
fn sparse_held(root: &Root, s: &gltf::json::accessor::sparse::Sparse) -> u64 {
    let isize = match s.indices.component_type {
        Checked::Valid(c) => match c.0 {
            ComponentType::U8 => 1,
            ComponentType::U16 => 2,
            _ => 4,
        },
        Checked::Invalid => 4,
    };
    root.buffer_views
        .get(s.indices.buffer_view.value())
        .map_or(0, |v| v.byte_length.0.saturating_sub(s.indices.byte_offset.0) / isize)
}

/// The decoded size of a compressed view (0 for a plain one).
pub fn decoded_bytes(view: &gltf::json::buffer::View) -> u64 {
    match super::accessor::meshopt_extension(view) {
        Some(ext) => {
            let f = |k: &str| ext.get(k).and_then(|v| v.as_u64()).unwrap_or(0);
            f("count").saturating_mul(f("byteStride"))
        }
        None => 0,
    }
}

fn element_bytes(c: ComponentType, t: Type) -> u64 {
    let size: usize = match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    };
    let (dims, columns) = match t {
        Type::Scalar => (1, 1),
        Type::Vec2 => (2, 1),
        Type::Vec3 => (3, 1),
        Type::Vec4 => (4, 1),
        Type::Mat2 => (4, 2),
        Type::Mat3 => (9, 3),
        Type::Mat4 => (16, 4),
    };
    if columns > 1 {
        (columns * ((dims / columns) * size).div_ceil(4) * 4) as u64
    } else {
        (dims * size) as u64
    }
}

/// `1,048,576`.
pub fn group(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets_scale_with_the_data_unless_lifted() {
        let w =
            Work { triangles: 100_000_000, vertices: 300_000_000, instances: 10_000, ..Default::default() };
        let e = check(&w, 659_000, Limits::default(), "meshes[0] on 10,000 nodes", None).unwrap_err();
        assert!(e.contains("more than the default --max-triangles of 20,000,000"), "{e}");
        let e = check(&w, 659_000, Limits::new(Some(50_000_000)), "x", None).unwrap_err();
        assert!(e.contains("pass --max-triangles 100000000"), "{e}");
        let small = Work { triangles: 3_000_000, vertices: 9_000_000, ..Default::default() };
        let e = check(&small, 659_000, Limits::default(), "meshes[0] on 300 nodes", None).unwrap_err();
        assert!(e.contains("from 659,000 bytes of data") && e.contains("meshes[0] on 300 nodes"), "{e}");
        assert!(check(&small, 659_000, Limits::new(Some(3_000_000)), "x", None).is_ok());
        assert!(check(&small, 50_000_000, Limits::default(), "x", None).is_ok());
        let e = check(&small, 50_000_000, Limits::default(), "x", Some(1 << 20)).unwrap_err();
        assert!(e.contains("available"), "{e}");
        let morph = Work { morph: 2_000_000_000, ..Default::default() };
        assert!(
            check(&morph, 1_200_000, Limits::default(), "x", None).unwrap_err().contains("morph targets")
        );
    }
}
