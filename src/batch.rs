//! `trisect cast SCENE --rays FILE`: many rays, one line of output per ray, in input order.
//!
//! The whole rays file is parsed (in parallel) before anything is cast, so a malformed line
//! is reported with its number and nothing is printed half.

use std::io::Write;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::fmt::unsign_zero;
use crate::geom::Ray;
use crate::geom::Rules;
use crate::scene::{Hit, World};

/// Output formats of a batch cast.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BatchFormat {
    /// One JSON object per line.
    Jsonl,
    /// A header line, then one CSV row per ray.
    Csv,
    /// Totals and timings only.
    Summary,
}

/// Parses a rays file: one ray per line, six numbers `ox oy oz dx dy dz` separated by spaces
/// and/or commas; `#` comments and blank lines are skipped. `name` is used in messages.
pub fn parse_rays(text: &str, name: &str) -> Result<Vec<Ray>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text); // a UTF-8 byte order mark
    let mut rays = Vec::new();
    parse_into(text, name, 0, &mut rays)?;
    Ok(rays)
}

/// [`parse_rays`] on a stream, read in blocks of a few MiB cut at line ends, so that the
/// text is never held whole (a million rays are 70 MB of text and 48 MB of rays).
pub fn read_rays(mut input: impl std::io::Read, name: &str) -> Result<Vec<Ray>> {
    const BLOCK: usize = 8 << 20;
    let newlines = |b: &[u8]| b.iter().filter(|&&c| c == b'\n').count();
    let mut rays = Vec::new();
    let mut buf: Vec<u8> = Vec::new();
    let mut lines_before = 0;
    let mut eof = false;
    while !eof {
        let mut filled = buf.len();
        buf.resize(filled + BLOCK, 0);
        while filled < buf.len() {
            match input.read(&mut buf[filled..]) {
                Ok(0) => {
                    eof = true;
                    break;
                }
                Ok(n) => filled += n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => {
                    return Err(Error::BadInput {
                        location: name.into(),
                        message: format!("cannot read: {e}"),
                    });
                }
            }
        }
        buf.truncate(filled);
        if lines_before == 0 && buf.starts_with(b"\xEF\xBB\xBF") {
            buf.drain(..3); // a UTF-8 byte order mark (a Windows editor's)
        }
        // Whole lines only, until the end; a line longer than a block waits for more.
        let cut = if eof {
            buf.len()
        } else {
            match buf.iter().rposition(|&b| b == b'\n') {
                Some(k) => k + 1,
                None if buf.len() > 1 << 20 => {
                    return Err(Error::BadInput {
                        location: format!("{name}:{}", lines_before + 1),
                        message: "a line longer than 1 MiB: not a rays file".into(),
                    });
                }
                None => continue,
            }
        };
        let text = std::str::from_utf8(&buf[..cut]).map_err(|e| Error::BadInput {
            location: format!("{name}:{}", lines_before + newlines(&buf[..e.valid_up_to()]) + 1),
            message: "not valid UTF-8".into(),
        })?;
        lines_before += parse_into(text, name, lines_before, &mut rays)?;
        buf.drain(..cut);
    }
    Ok(rays)
}

/// A parsed piece: its rays and its number of lines, or its bad line (counted within the
/// piece) and why.
type Piece = std::result::Result<(Vec<Ray>, usize), (usize, String)>;

/// Parses `text` (whose first line is line `lines_before + 1` of `name`) onto `rays`;
/// returns the number of lines read.
fn parse_into(text: &str, name: &str, lines_before: usize, rays: &mut Vec<Ray>) -> Result<usize> {
    // Pieces of about 256 KiB that end at line ends, parsed in parallel; each counts its
    // lines, so a bad line's number is the sum over the pieces before it.
    let chunks = line_chunks(text, 256 << 10);
    let parsed: Vec<Piece> = chunks
        .par_iter()
        .map(|chunk| {
            let mut rays = Vec::with_capacity(chunk.len() / 48);
            let mut lines = 0;
            // Most files have no comments: one fast search spares every line its own.
            let comments = chunk.contains('#');
            for (i, line) in chunk.lines().enumerate() {
                match parse_line(line, comments) {
                    Ok(Some(r)) => rays.push(r),
                    Ok(None) => {}
                    Err(m) => return Err((i, m)),
                }
                lines = i + 1;
            }
            Ok((rays, lines))
        })
        .collect();
    let more: usize = parsed.iter().map(|p| p.as_ref().map_or(0, |(r, _)| r.len())).sum();
    let limit = max_rays();
    if rays.len() + more > limit || rays.try_reserve(more).is_err() {
        return Err(Error::BadInput {
            location: format!("{name}:{}", lines_before + 1),
            message: format!(
                "more than {limit} rays ({} MiB as rays): more than the memory available allows; cast them in parts",
                (limit * std::mem::size_of::<Ray>()) >> 20
            ),
        });
    }
    let mut line = lines_before;
    for p in parsed {
        match p {
            Ok((part, lines)) => {
                rays.extend(part);
                line += lines;
            }
            Err((i, message)) => {
                return Err(Error::BadInput { location: format!("{name}:{}", line + i + 1), message });
            }
        }
    }
    Ok(line - lines_before)
}

/// The most rays a batch holds: those that half the memory available can keep (at least a
/// million where the figure is unknown).
fn max_rays() -> usize {
    let per = std::mem::size_of::<Ray>() + std::mem::size_of::<Option<Hit>>();
    match crate::scene::budget::available_memory() {
        Some(avail) => ((avail / 2) as usize / per).max(1 << 20),
        None => 1 << 26,
    }
}

/// `text` cut into pieces of at least `size` bytes, each but the last ending just after a
/// `\n` (so no line, and no `\r\n`, is split).
fn line_chunks(text: &str, size: usize) -> Vec<&str> {
    let mut out = Vec::with_capacity(text.len() / size + 1);
    let mut rest = text;
    while rest.len() > size {
        match rest.as_bytes()[size..].iter().position(|&b| b == b'\n') {
            Some(k) => {
                let (head, tail) = rest.split_at(size + k + 1);
                out.push(head);
                rest = tail;
            }
            None => break,
        }
    }
    if !rest.is_empty() {
        out.push(rest);
    }
    out
}

/// One line: a ray, `None` for a blank or comment line, or why it is not one (`comments`:
/// whether the line may hold a `#`). An ASCII line (every rays file we have seen) is read
/// byte by byte, each number by `fast_float2` (correctly rounded, as `str::parse`), which
/// also says where the number ends; any other line goes through the same rules with `char`s
/// and `str::parse`.
fn parse_line(line: &str, comments: bool) -> std::result::Result<Option<Ray>, String> {
    if !line.is_ascii() {
        return parse_line_chars(line);
    }
    let b = line.as_bytes();
    let end = if comments { b.iter().position(|&c| c == b'#').unwrap_or(b.len()) } else { b.len() };
    // ',' and the ASCII characters `char::is_whitespace` accepts (tab to carriage return, space).
    let sep = |c: u8| c == b',' || c == b' ' || (b'\t'..=b'\r').contains(&c);
    let mut v = [0.0f64; 6];
    let mut n = 0;
    let mut i = 0;
    loop {
        while i < end && sep(b[i]) {
            i += 1;
        }
        if i == end {
            break;
        }
        if n == 6 {
            return Err(more_than_six(line[..end].trim()));
        }
        match fast_float2::parse_partial::<f64, _>(&b[i..end]) {
            Ok((x, len)) if len > 0 && (i + len == end || sep(b[i + len])) => {
                v[n] = x;
                n += 1;
                i += len;
            }
            _ => {
                let start = i;
                while i < end && !sep(b[i]) {
                    i += 1;
                }
                return Err(format!("'{}' is not a number", clip(&line[start..i])));
            }
        }
    }
    if n == 0 && line[..end].trim().is_empty() {
        return Ok(None);
    }
    ray_of(&v, n)
}

/// [`parse_line`] for a line with non-ASCII text: separators are ',' and every Unicode
/// whitespace character.
fn parse_line_chars(line: &str) -> std::result::Result<Option<Ray>, String> {
    let body = match line.find('#') {
        Some(k) => &line[..k],
        None => line,
    };
    let body = body.trim();
    if body.is_empty() {
        return Ok(None);
    }
    let mut v = [0.0f64; 6];
    let mut n = 0;
    for field in body.split(|c: char| c == ',' || c.is_whitespace()).filter(|f| !f.is_empty()) {
        if n == 6 {
            return Err(more_than_six(body));
        }
        v[n] = field.parse::<f64>().map_err(|_| format!("'{}' is not a number", clip(field)))?;
        n += 1;
    }
    ray_of(&v, n)
}

/// The ray of a line's `n` numbers `v`, or why not.
fn ray_of(v: &[f64; 6], n: usize) -> std::result::Result<Option<Ray>, String> {
    if n != 6 {
        return Err(format!("expected 6 numbers (ox oy oz dx dy dz), found {n}"));
    }
    Ray::new([v[0], v[1], v[2]].into(), [v[3], v[4], v[5]].into()).map(Some).map_err(|e| e.to_string())
}

/// The message for a line (`body`, its comment cut off and trimmed) with a seventh number.
fn more_than_six(body: &str) -> String {
    format!("expected 6 numbers (ox oy oz dx dy dz), found more: '{}'", clip(body))
}

fn clip(s: &str) -> String {
    crate::safe::safe_max(s, 40).to_string()
}

/// Timings of one batch run.
#[derive(Debug, Clone, Copy, Default)]
pub struct Timings {
    /// Reading the rays file.
    pub read: Duration,
    /// Loading the scene.
    pub load: Duration,
    /// Building the BVH.
    pub build: Duration,
    /// Casting.
    pub cast: Duration,
}

/// Casts all rays and writes the results.
pub fn write_results(
    out: &mut dyn Write,
    world: &World,
    rays: &[Ray],
    rules: Rules,
    format: BatchFormat,
    mut timings: Timings,
) -> Result<()> {
    let memory = crate::scene::bvh::memory_usage();
    let start = Instant::now();
    let cpu0 = cpu_time();
    let scene = world.scene();
    let hits = world.cast_many(rays, rules);
    timings.cast = start.elapsed();
    let cast_cpu = cpu_time().saturating_sub(cpu0);
    let io = |e| Error::io("stdout", e);
    match format {
        BatchFormat::Summary => {
            let n_hits = hits.iter().flatten().count();
            let sum_t: f64 = hits.iter().flatten().map(|h| h.t).sum();
            let ms = |d: Duration| d.as_secs_f64() * 1e3;
            let rate = rays.len() as f64 / timings.cast.as_secs_f64().max(1e-9) / 1e6;
            writeln!(out, "rays      {}", rays.len()).map_err(io)?;
            writeln!(out, "hits      {n_hits}").map_err(io)?;
            writeln!(out, "sum_t     {}", zmij::Buffer::new().format(unsign_zero(sum_t))).map_err(io)?;
            writeln!(out, "triangles {}", scene.len()).map_err(io)?;
            writeln!(out, "read_ms   {:.1}", ms(timings.read)).map_err(io)?;
            writeln!(out, "load_ms   {:.1}", ms(timings.load)).map_err(io)?;
            writeln!(out, "build_ms  {:.1}", ms(timings.build)).map_err(io)?;
            writeln!(
                out,
                "cast_ms   {:.1}  ({rate:.2} Mrays/s, {} threads)",
                ms(timings.cast),
                rayon::current_num_threads()
            )
            .map_err(io)?;
            writeln!(out, "cast_cpu_ms {:.1}  (all threads)", ms(cast_cpu)).map_err(io)?;
            if let Some((rss, peak)) = memory {
                let per = |b: u64| b as f64 / scene.len().max(1) as f64;
                writeln!(
                    out,
                    "memory    {} MiB resident after opening ({:.0} B/triangle), {} MiB peak ({:.0} B/triangle)",
                    rss >> 20,
                    per(rss),
                    peak >> 20,
                    per(peak)
                )
                .map_err(io)?;
            }
        }
        BatchFormat::Jsonl | BatchFormat::Csv => {
            if format == BatchFormat::Csv {
                writeln!(out, "ray,hit,triangle,t,beta,gamma,px,py,pz").map_err(io)?;
            }
            // Format in parallel chunks, a batch of them at a time (so the text in memory stays
            // bounded and its buffers are reused), and write them in order.
            const CHUNK: usize = 8192;
            const BATCH: usize = 16 * CHUNK;
            let mut bufs: Vec<String> = Vec::new();
            for (b, (hs, rs)) in hits.chunks(BATCH).zip(rays.chunks(BATCH)).enumerate() {
                bufs.resize_with(hs.len().div_ceil(CHUNK), String::new);
                bufs.par_iter_mut().zip(hs.par_chunks(CHUNK).zip(rs.par_chunks(CHUNK))).enumerate().for_each(
                    |(c, (s, (hs, rs)))| {
                        s.clear();
                        for (k, (h, r)) in hs.iter().zip(rs).enumerate() {
                            match format {
                                BatchFormat::Csv => csv_line(s, b * BATCH + c * CHUNK + k, h, r),
                                _ => json_line(s, h, r),
                            }
                        }
                    },
                );
                for s in &bufs {
                    out.write_all(s.as_bytes()).map_err(io)?;
                }
            }
        }
    }
    out.flush().map_err(io)
}

/// CPU time used by the process so far (all threads), for the summary: unlike wall time it
/// is not inflated when the machine is busy.
fn cpu_time() -> Duration {
    // SAFETY: getrusage writes into the zeroed struct we pass and has no other effect.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return Duration::ZERO;
    }
    let tv =
        |t: libc::timeval| Duration::from_secs(t.tv_sec as u64) + Duration::from_micros(t.tv_usec as u64);
    tv(u.ru_utime) + tv(u.ru_stime)
}

fn num(s: &mut String, x: f64) {
    let mut b = zmij::Buffer::new();
    s.push_str(b.format(unsign_zero(x)));
}

fn json_line(s: &mut String, h: &Option<Hit>, r: &Ray) {
    // Each line is a JSON document of its own, so each says its version.
    const _: () = assert!(crate::fmt::JSON_VERSION == 1, "the JSONL lines below spell version 1");
    match h {
        None => s.push_str(
            "{\"version\":1,\"hit\":false,\"triangle\":null,\"t\":null,\"beta\":null,\"gamma\":null,\"point\":null}\n",
        ),
        Some(h) => {
            let p = r.at(h.t);
            s.push_str("{\"version\":1,\"hit\":true,\"triangle\":");
            s.push_str(itoa(h.triangle).as_str());
            for (key, v) in [("t", h.t), ("beta", h.beta), ("gamma", h.gamma)] {
                s.push_str(",\"");
                s.push_str(key);
                s.push_str("\":");
                num(s, v);
            }
            s.push_str(",\"point\":[");
            num(s, p.x);
            s.push(',');
            num(s, p.y);
            s.push(',');
            num(s, p.z);
            s.push_str("]}\n");
        }
    }
}

fn csv_line(s: &mut String, i: usize, h: &Option<Hit>, r: &Ray) {
    s.push_str(itoa(i).as_str());
    match h {
        None => s.push_str(",0,,,,,,,\n"),
        Some(h) => {
            let p = r.at(h.t);
            s.push_str(",1,");
            s.push_str(itoa(h.triangle).as_str());
            for v in [h.t, h.beta, h.gamma, p.x, p.y, p.z] {
                s.push(',');
                num(s, v);
            }
            s.push('\n');
        }
    }
}

fn itoa(n: usize) -> String {
    n.to_string()
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;

    #[test]
    fn lines_parse_with_commas_spaces_and_comments() {
        let rays = parse_rays("# header\n0 0 5 0 0 -1\n\n1,2,3, 4,5,6 # note\n", "r.txt").unwrap();
        assert_eq!(rays.len(), 2);
        assert_eq!(rays[1].origin, glam::DVec3::new(1.0, 2.0, 3.0));
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(4000))]
        /// The byte-level split of an ASCII line gives what the `char` rules give: the same
        /// ray, or the same message, for lines of numbers, separators (every ASCII control
        /// character among them), comments and junk.
        #[test]
        fn ascii_lines_split_as_the_char_rules_do(
            parts in proptest::collection::vec(proptest::prop_oneof![
                Just("1".to_string()),
                Just("-2.5e-3".to_string()),
                Just("0".to_string()),
                Just("x".to_string()),
                Just("inf".to_string()),
                Just("inFinity".to_string()),
                Just("NaN".to_string()),
                Just("+".to_string()),
                Just("-".to_string()),
                Just("e".to_string()),
                Just("E5".to_string()),
                Just(".".to_string()),
                Just("9".to_string()),
                Just("_".to_string()),
                Just("#".to_string()),
                Just(",".to_string()),
                (0u8..0x20).prop_map(|c| (c as char).to_string()),
                Just(" ".to_string()),
            ], 0..24),
        ) {
            let line: String = parts.concat();
            proptest::prop_assert_eq!(parse_line(&line, true), parse_line_chars(&line), "{:?}", line);
            if !line.contains('#') {
                proptest::prop_assert_eq!(parse_line(&line, false), parse_line_chars(&line), "{:?}", line);
            }
        }
    }

    #[test]
    fn bad_lines_name_their_number() {
        let e = parse_rays("0 0 5 0 0 -1\n0 0 5 0 0\n", "r.txt").unwrap_err().to_string();
        assert_eq!(e, "r.txt:2: expected 6 numbers (ox oy oz dx dy dz), found 5");
        let e = parse_rays("0 0 5 0 0 x\n", "r.txt").unwrap_err().to_string();
        assert!(e.starts_with("r.txt:1: 'x' is not a number"), "{e}");
        let e = parse_rays("0 0 5 0 0 0\n", "r.txt").unwrap_err().to_string();
        assert!(e.contains("direction (0, 0, 0) is zero"), "{e}");
        let e = parse_rays("0 0 5 0 0 nan\n", "r.txt").unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
    }

    /// A file of many pieces: every ray in order, CRLF and comment lines across piece
    /// boundaries, and a bad line far in named by its number (the first bad one wins).
    #[test]
    fn long_files_parse_in_pieces_with_the_right_line_numbers() {
        let mut text = String::new();
        for i in 0..100_000 {
            match i % 7 {
                0 => text.push_str("# a comment line\r\n"),
                1 => text.push('\n'),
                _ => text.push_str(&format!("{i} 0.5 -2 0 0 1\r\n")),
            }
        }
        assert!(text.len() > 4 * (256 << 10), "several pieces");
        let rays = parse_rays(&text, "big.txt").unwrap();
        let expected: Vec<f64> = (0..100_000).filter(|i| i % 7 >= 2).map(|i| i as f64).collect();
        assert_eq!(rays.iter().map(|r| r.origin.x).collect::<Vec<_>>(), expected);
        let mut bad = text.clone();
        bad.push_str("1 2 3\n0 0 0 0 0 0\n");
        let e = parse_rays(&bad, "big.txt").unwrap_err().to_string();
        assert!(e.starts_with("big.txt:100001: expected 6 numbers"), "{e}");
        let e = parse_rays(&format!("{text}{text}x\n"), "big.txt").unwrap_err().to_string();
        assert!(e.starts_with("big.txt:200001: 'x' is not a number"), "{e}");
        // Streamed in blocks, with a reader that returns a few bytes at a time: the same.
        struct Trickle<'a>(&'a [u8]);
        impl std::io::Read for Trickle<'_> {
            fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
                let n = out.len().min(self.0.len()).min(70_001);
                out[..n].copy_from_slice(&self.0[..n]);
                self.0 = &self.0[n..];
                Ok(n)
            }
        }
        let big = text.repeat(12);
        assert!(big.len() > 2 * (8 << 20), "several blocks");
        let streamed = read_rays(Trickle(big.as_bytes()), "big.txt").unwrap();
        assert_eq!(streamed.len(), 12 * expected.len());
        assert_eq!(streamed[..expected.len()], rays[..]);
        let e = read_rays(Trickle(format!("{big}x\n").as_bytes()), "big.txt").unwrap_err().to_string();
        assert!(e.starts_with("big.txt:1200001: 'x' is not a number"), "{e}");
        let mut not_utf8 = big.as_bytes()[..(8 << 20) + 100].to_vec();
        not_utf8.extend_from_slice(b"1 2 \xff\n");
        let e = read_rays(Trickle(&not_utf8), "big.txt").unwrap_err().to_string();
        let line = not_utf8.iter().filter(|&&c| c == b'\n').count();
        assert_eq!(e, format!("big.txt:{line}: not valid UTF-8"));
        for size in [1, 3, 17, 1000] {
            let chunks = line_chunks(&text[..5000], size);
            assert_eq!(chunks.concat(), &text[..5000]);
            assert!(chunks[..chunks.len() - 1].iter().all(|c| c.ends_with('\n')));
        }
    }
}
