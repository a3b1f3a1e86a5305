//! PNG and JPEG images into [`Texture`]s: the header is read first and its size checked
//! against [`MAX_DECODED_PIXELS`] and the file's memory allowance before any pixel is
//! allocated; the image is then box-filtered down to at most [`MAX_TEXTURE_SIDE`] on its
//! longer side, with half-size levels to 1×1.

use std::io::Cursor;

use crate::scene::appearance::{MAX_DECODED_PIXELS, MAX_TEXTURE_SIDE, Texture};

/// Decodes `bytes` (PNG or JPEG, told by their first bytes), allocating at most `budget`
/// bytes for the full-size pixels.
pub(super) fn decode(bytes: &[u8], budget: u64) -> Result<Texture, String> {
    let (w, h, rgba) = if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        png(bytes, budget)?
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        jpeg(bytes, budget)?
    } else {
        return Err("not a PNG or JPEG image (trisect decodes those two)".into());
    };
    Ok(shrink(w, h, &rgba))
}

/// Checks a header's size: positive, at most [`MAX_DECODED_PIXELS`], and its RGBA pixels
/// within `budget`.
fn check_size(w: usize, h: usize, budget: u64) -> Result<(), String> {
    let pixels = (w as u64).saturating_mul(h as u64);
    if pixels == 0 {
        return Err(format!("is {w}×{h} pixels"));
    }
    if pixels > MAX_DECODED_PIXELS || pixels.saturating_mul(4) > budget {
        return Err(format!(
            "is {w}×{h} pixels: decoding it would need {} MiB, more than the {} MiB allowed",
            (pixels * 4) >> 20,
            budget.min(MAX_DECODED_PIXELS * 4) >> 20
        ));
    }
    Ok(())
}

fn png(bytes: &[u8], budget: u64) -> Result<(usize, usize, Vec<[u8; 4]>), String> {
    let limits = png::Limits { bytes: budget.min(usize::MAX as u64) as usize };
    let mut decoder = png::Decoder::new_with_limits(Cursor::new(bytes), limits);
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| format!("PNG: {e}"))?;
    let (w, h) = {
        let info = reader.info();
        (info.width as usize, info.height as usize)
    };
    check_size(w, h, budget)?;
    let size = reader.output_buffer_size().ok_or("PNG: too large")?;
    let mut buf = vec![0u8; size];
    let out = reader.next_frame(&mut buf).map_err(|e| format!("PNG: {e}"))?;
    let data = &buf[..out.buffer_size()];
    let px = match out.color_type {
        png::ColorType::Rgba => data.chunks_exact(4).map(|p| [p[0], p[1], p[2], p[3]]).collect(),
        png::ColorType::Rgb => data.chunks_exact(3).map(|p| [p[0], p[1], p[2], 255]).collect(),
        png::ColorType::GrayscaleAlpha => data.chunks_exact(2).map(|p| [p[0], p[0], p[0], p[1]]).collect(),
        png::ColorType::Grayscale => data.iter().map(|g| [*g, *g, *g, 255]).collect(),
        png::ColorType::Indexed => return Err("PNG: palette not expanded".into()),
    };
    Ok((out.width as usize, out.height as usize, px))
}

fn jpeg(bytes: &[u8], budget: u64) -> Result<(usize, usize, Vec<[u8; 4]>), String> {
    use zune_jpeg::zune_core::bytestream::ZCursor;
    use zune_jpeg::zune_core::colorspace::ColorSpace;
    use zune_jpeg::zune_core::options::DecoderOptions;
    let side = (MAX_DECODED_PIXELS as f64).sqrt() as usize;
    let options = DecoderOptions::default()
        .set_max_width(side * 4)
        .set_max_height(side * 4)
        .jpeg_set_out_colorspace(ColorSpace::RGB);
    let mut d = zune_jpeg::JpegDecoder::new_with_options(ZCursor::new(bytes), options);
    d.decode_headers().map_err(|e| format!("JPEG: {e:?}"))?;
    let (w, h) = d.dimensions().ok_or("JPEG: no size in its header")?;
    check_size(w, h, budget)?;
    let data = d.decode().map_err(|e| format!("JPEG: {e:?}"))?;
    if data.len() < w * h * 3 {
        return Err("JPEG: fewer pixels than its header says".into());
    }
    Ok((w, h, data.chunks_exact(3).take(w * h).map(|p| [p[0], p[1], p[2], 255]).collect()))
}

/// The image box-filtered (in sRGB values, as a terminal's few pixels allow) to at most
/// [`MAX_TEXTURE_SIDE`], then halved level by level down to 1×1.
fn shrink(w: usize, h: usize, px: &[[u8; 4]]) -> Texture {
    let longest = w.max(h);
    let (tw, th) = if longest > MAX_TEXTURE_SIDE {
        let k = MAX_TEXTURE_SIDE as f64 / longest as f64;
        (((w as f64 * k).round() as usize).max(1), ((h as f64 * k).round() as usize).max(1))
    } else {
        (w, h)
    };
    let mut levels = vec![(tw, th, resample(w, h, px, tw, th))];
    while let Some((lw, lh, lp)) = levels.last()
        && (*lw > 1 || *lh > 1)
    {
        let (nw, nh) = ((lw / 2).max(1), (lh / 2).max(1));
        let next = resample(*lw, *lh, lp, nw, nh);
        levels.push((nw, nh, next));
    }
    Texture { levels, source_size: (w, h) }
}

/// Box filter from `w × h` to `tw × th` (each target pixel the mean of the source pixels
/// whose centres fall in it; at least the nearest one).
fn resample(w: usize, h: usize, px: &[[u8; 4]], tw: usize, th: usize) -> Vec<[u8; 4]> {
    if (tw, th) == (w, h) {
        return px.to_vec();
    }
    let span = |t: usize, of: usize, src: usize| {
        let lo = t * src / of;
        let hi = ((t + 1) * src / of).max(lo + 1).min(src);
        lo..hi
    };
    let mut out = Vec::with_capacity(tw * th);
    for ty in 0..th {
        let ys = span(ty, th, h);
        for tx in 0..tw {
            let xs = span(tx, tw, w);
            let mut sum = [0u64; 4];
            let mut n = 0u64;
            for y in ys.clone() {
                for p in &px[y * w + xs.start..y * w + xs.end] {
                    for k in 0..4 {
                        sum[k] += p[k] as u64;
                    }
                    n += 1;
                }
            }
            out.push(sum.map(|s| ((s + n / 2) / n) as u8));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shrinking_keeps_the_mean_and_stops_at_one_pixel() {
        let px: Vec<[u8; 4]> =
            (0..512 * 4).map(|i| if i % 2 == 0 { [0, 0, 0, 255] } else { [200, 100, 50, 255] }).collect();
        let t = shrink(512, 4, &px);
        assert_eq!((t.levels[0].0, t.levels[0].1), (256, 2));
        assert_eq!(t.levels[0].2[0], [100, 50, 25, 255]);
        assert_eq!(t.levels.last().map(|l| (l.0, l.1)), Some((1, 1)));
        assert_eq!(t.source_size, (512, 4));
    }

    #[test]
    fn headers_that_ask_for_too_much_are_refused_before_decoding() {
        assert!(check_size(100_000, 100_000, u64::MAX).is_err());
        assert!(check_size(4096, 4096, 1 << 20).is_err());
        assert!(check_size(0, 10, u64::MAX).is_err());
        assert!(check_size(1024, 1024, 64 << 20).is_ok());
        assert!(decode(b"GIF89a", u64::MAX).is_err());
        assert!(decode(b"\x89PNG\r\n\x1a\n\0\0", u64::MAX).is_err());
        assert!(decode(&[0xFF, 0xD8, 0xFF, 0xE0, 0, 0], u64::MAX).is_err());
    }
}
