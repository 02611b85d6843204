//! Plots. Loss curves as PNG: log-scale loss against step, one polyline per series, drawn
//! with the `image` crate without text (axes carry tick marks at powers of ten; the numbers
//! live in the CSV written beside the plot). The speed/accuracy trade plot (`trade_plot`)
//! is drawn with plotters as SVG and PNG, with labels in a system TrueType font.

use super::NnError;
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

/// Where `trade_plot` looks for a TrueType font (plotters' ab_glyph text needs one); the
/// `RELIT_FONT` environment variable overrides.
const FONTS: [&str; 2] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

fn register_font() -> Result<(), NnError> {
    use std::sync::OnceLock;
    // Registered once per process; a failure is remembered as its message.
    static DONE: OnceLock<Option<String>> = OnceLock::new();
    let failed = DONE.get_or_init(|| {
        let candidates: Vec<String> = std::env::var("RELIT_FONT").into_iter().chain(FONTS.map(String::from)).collect();
        let Some(path) = candidates.iter().find(|p| Path::new(p).is_file()) else {
            return Some(format!("no TrueType font at {candidates:?} (set RELIT_FONT)"));
        };
        let bytes: &'static [u8] = match std::fs::read(path) {
            Ok(b) => Box::leak(b.into_boxed_slice()),
            Err(e) => return Some(format!("{path}: {e}")),
        };
        plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes)
            .err()
            .map(|_| format!("{path}: not a usable font"))
    });
    failed.clone().map_or(Ok(()), |m| Err(NnError::Plot(m)))
}

/// The speed/accuracy trade: latency (log axis) against MSE vs ground truth, one series per
/// knob, the Pareto front as a line; `trade.svg` and `trade.png` in `dir` (atomic writes).
pub fn trade_plot(points: &[crate::trade::Point], dir: &Path) -> Result<(), NnError> {
    register_font()?;
    let mut svg = String::new();
    draw_trade(plotters::backend::SVGBackend::with_string(&mut svg, (900, 560)), points)?;
    let svg_path = dir.join("trade.svg");
    crate::encode::write_atomic(&svg_path, svg.as_bytes()).map_err(NnError::io(&svg_path))?;
    let (w, h) = (1200u32, 750u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    draw_trade(plotters::backend::BitMapBackend::with_buffer(&mut buf, (w, h)), points)?;
    let img = RgbImage::from_raw(w, h, buf).ok_or_else(|| NnError::Plot("plot buffer size".into()))?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| NnError::Plot(e.to_string()))?;
    let png_path = dir.join("trade.png");
    crate::encode::write_atomic(&png_path, &png).map_err(NnError::io(&png_path))
}

fn draw_trade<DB: plotters::prelude::DrawingBackend>(backend: DB, points: &[crate::trade::Point]) -> Result<(), NnError>
where
    DB::ErrorType: 'static,
{
    use plotters::prelude::*;
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| NnError::Plot(e.to_string());
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let pts: Vec<&crate::trade::Point> =
        points.iter().filter(|p| p.latency_ms_median > 0.0 && p.mse_gt.is_finite() && p.mse_gt > 0.0).collect();
    if pts.is_empty() {
        return Err(NnError::Plot("no finite points".into()));
    }
    let (lo_x, hi_x) =
        pts.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p.latency_ms_median), b.max(p.latency_ms_median)));
    let hi_y = pts.iter().fold(0.0f64, |a, p| a.max(p.mse_gt * 1e3));
    let mut chart = ChartBuilder::on(&root)
        .caption("relit: latency against error (lower left is better)", ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d((lo_x * 0.7..hi_x * 1.4).log_scale(), 0.0..hi_y * 1.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("frame latency, median ms (log)")
        .y_desc("MSE × 10³ against ground truth")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    let mut knobs: Vec<&str> = pts.iter().map(|p| p.knob.as_str()).collect();
    knobs.dedup();
    knobs.sort();
    knobs.dedup();
    for (i, k) in knobs.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        let series: Vec<(f64, f64)> =
            pts.iter().filter(|p| p.knob == *k).map(|p| (p.latency_ms_median, p.mse_gt * 1e3)).collect();
        chart
            .draw_series(series.iter().map(|&(x, y)| Circle::new((x, y), 5, colour.filled())))
            .map_err(err)?
            .label(*k)
            .legend(move |(x, y)| Circle::new((x, y), 5, colour.filled()));
    }
    let mut front: Vec<(f64, f64)> =
        pts.iter().filter(|p| p.pareto).map(|p| (p.latency_ms_median, p.mse_gt * 1e3)).collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(LineSeries::new(front, BLACK.stroke_width(2)))
        .map_err(err)?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x - 8, y), (x + 8, y)], BLACK.stroke_width(2)));
    for p in pts.iter().filter(|p| p.pareto || p.knob == "preset") {
        chart
            .draw_series(std::iter::once(Text::new(
                p.setting.clone(),
                (p.latency_ms_median * 1.04, p.mse_gt * 1e3),
                ("sans-serif", 12),
            )))
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}
