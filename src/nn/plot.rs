//! Loss curves as PNG: log-scale loss against step, one polyline per series, drawn with the
//! `image` crate without text (axes carry tick marks at powers of ten; the numbers live in
//! the CSV written beside the plot). The speed/accuracy plot is `cli::trade::plot`.

use image::{Rgb, RgbImage};
use std::path::Path;

const W: u32 = 640;
const H: u32 = 360;
const M: u32 = 30;

fn line(img: &mut RgbImage, (x0, y0): (f32, f32), (x1, y1): (f32, f32), c: Rgb<u8>) {
    let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
    for i in 0..=n {
        let t = i as f32 / n as f32;
        let (x, y) = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
        if x >= 0.0 && y >= 0.0 && (x as u32) < W && (y as u32) < H {
            img.put_pixel(x as u32, y as u32, c);
        }
    }
}

/// Draw `series` (name, colour, (step, loss) points) into a PNG at `path` (atomic write).
/// (name, RGB, points) of one curve.
pub type Series<'a> = (&'a str, [u8; 3], &'a [(f64, f64)]);

pub fn loss_png(path: &Path, series: &[Series]) -> std::io::Result<()> {
    let mut img = RgbImage::from_pixel(W, H, Rgb([255, 255, 255]));
    let pts = series.iter().flat_map(|s| s.2.iter()).filter(|p| p.1 > 0.0 && p.1.is_finite());
    let (mut x_max, mut lo, mut hi) = (1.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in pts {
        x_max = x_max.max(x);
        lo = lo.min(y.log10());
        hi = hi.max(y.log10());
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    let (lo, hi) = (lo.floor(), hi.ceil().max(lo.floor() + 1.0));
    let px = |x: f64| M as f32 + (x / x_max) as f32 * (W - 2 * M) as f32;
    let py = |y: f64| (H - M) as f32 - ((y.log10() - lo) / (hi - lo)) as f32 * (H - 2 * M) as f32;
    let grey = Rgb([160, 160, 160]);
    line(&mut img, (M as f32, (H - M) as f32), ((W - M) as f32, (H - M) as f32), grey);
    line(&mut img, (M as f32, M as f32), (M as f32, (H - M) as f32), grey);
    let mut d = lo;
    while d <= hi {
        let y = py(10f64.powf(d));
        line(&mut img, (M as f32 - 6.0, y), ((W - M) as f32, y), Rgb([225, 225, 225]));
        d += 1.0;
    }
    for (_, c, p) in series {
        let p: Vec<_> = p.iter().filter(|p| p.1 > 0.0 && p.1.is_finite()).collect();
        for w in p.windows(2) {
            line(&mut img, (px(w[0].0), py(w[0].1)), (px(w[1].0), py(w[1].1)), Rgb(*c));
        }
    }
    let mut bytes = Vec::new();
    image::DynamicImage::ImageRgb8(img)
        .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(std::io::Error::other)?;
    crate::encode::write_atomic(path, &bytes)
}
