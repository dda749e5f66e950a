//! Figures: every figure is drawn once by code generic over the plotters
//! backend and written both as PNG (for reading) and SVG (for papers).
//!
//! Text uses the DejaVu Sans font shipped in `assets/fonts` (licence beside
//! it) through plotters' `ab_glyph` backend, so nothing depends on system
//! fonts or fontconfig.

pub mod bifurcation;
pub mod chart;
pub mod fit;
pub mod map;
pub mod nyquist;
pub mod trajectory;

use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

pub use chart::{Band, Bands, Chart, Series, SeriesStyle, Stacked};

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Font family name every figure uses.
pub const FONT_FAMILY: &str = "sans-serif";

/// Registers the shipped font with plotters (idempotent).
pub fn register_font() {
    REGISTER.call_once(|| {
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            if plotters::style::register_font(FONT_FAMILY, style, FONT).is_err() {
                // Only fails on a malformed font; the embedded one is tested.
                eprintln!("warning: the embedded font could not be registered");
            }
        }
    });
}

/// Something that draws itself on any plotters backend.
pub trait Figure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>;
}

/// Maps a plotters drawing error (generic over the backend) to anyhow.
pub fn drawing_error<E: std::fmt::Debug>(error: E) -> anyhow::Error {
    anyhow!("drawing failed: {error:?}")
}

/// Writes `dir/stem.png` and `dir/stem.svg`; returns both paths.
pub fn save(
    figure: &impl Figure,
    dir: &Path,
    stem: &str,
    size: (u32, u32),
) -> Result<Vec<PathBuf>> {
    save_dpi(figure, dir, stem, size, BASE_DPI)
}

/// The resolution at which a figure's size is given, dots per inch.
pub const BASE_DPI: u32 = 96;

thread_local! {
    /// The scale of the figure being drawn: fonts, margins and line widths
    /// of a PNG drawn at `dpi` are `dpi / 96` times those at 96 dpi.
    static SCALE: std::cell::Cell<f64> = const { std::cell::Cell::new(1.0) };
}

/// A size in pixels at 96 dpi, scaled to the figure being drawn.
pub fn px(size: u32) -> u32 {
    SCALE.with(|s| (size as f64 * s.get()).round().max(1.0) as u32)
}

/// The SVG's fonts: the shipped DejaVu Sans where installed, else the
/// common sans-serif fonts every system has, so its text renders (with
/// close metrics) without DejaVu.
const SVG_FONT_STACK: &str = "font-family=\"DejaVu Sans, Verdana, Arial, Helvetica, sans-serif\"";

/// [`save`] with the PNG at `dpi` (its pixel size and everything drawn in
/// it scaled by dpi/96; the SVG is resolution-free and drawn at 96).
pub fn save_dpi(
    figure: &impl Figure,
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    dpi: u32,
) -> Result<Vec<PathBuf>> {
    register_font();
    std::fs::create_dir_all(dir).map_err(|e| anyhow!("cannot create {}: {e}", dir.display()))?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    let scale = f64::from(dpi.clamp(24, 1200)) / f64::from(BASE_DPI);
    {
        let scaled = (
            (f64::from(size.0) * scale).round() as u32,
            (f64::from(size.1) * scale).round() as u32,
        );
        SCALE.with(|s| s.set(scale));
        let area = BitMapBackend::new(&png, scaled).into_drawing_area();
        let drawn = area
            .fill(&WHITE)
            .map_err(drawing_error)
            .and_then(|()| figure.draw(&area));
        SCALE.with(|s| s.set(1.0));
        drawn?;
        area.present()
            .map_err(|e| anyhow!("cannot write {}: {e:?}", png.display()))?;
    }
    {
        let area = SVGBackend::new(&svg, size).into_drawing_area();
        area.fill(&WHITE).map_err(drawing_error)?;
        figure.draw(&area)?;
        area.present()
            .map_err(|e| anyhow!("cannot write {}: {e:?}", svg.display()))?;
    }
    let text = std::fs::read_to_string(&svg)
        .map_err(|e| anyhow!("cannot read back {}: {e}", svg.display()))?;
    let text = text.replace(&format!("font-family=\"{FONT_FAMILY}\""), SVG_FONT_STACK);
    std::fs::write(&svg, text).map_err(|e| anyhow!("cannot write {}: {e}", svg.display()))?;
    Ok(vec![png, svg])
}

/// An axis label in words with its unit for a key of the vocabulary
/// ("post-yield viscosity η (Pa·s)", not `fluid.viscosity_pa_s`).
pub fn axis_label(key: &mrlc_core::preset::Key) -> String {
    use mrlc_core::preset::{Key, Tied};
    let unit = key.unit();
    let words = match key {
        Key::Kp => "proportional gain kp".to_string(),
        Key::Kd => "derivative gain kd".to_string(),
        Key::Tied(Tied::TimeConstantS) => "magnetic time constant τ_T, k_T held".to_string(),
        Key::Tied(Tied::LambdaPerS) => "field decay rate λ of both clutches".to_string(),
        Key::Tied(Tied::CPerMS) => "coil gain c of both clutches".to_string(),
        Key::Value(info) => {
            // Without a closing note such as "(absent: continuous)".
            let meaning = match info.meaning.rsplit_once(" (") {
                Some((words, _)) if info.meaning.ends_with(')') => words,
                _ => info.meaning,
            };
            // "η, post-yield viscosity" reads "post-yield viscosity η".
            match meaning.split_once(", ") {
                Some((symbol, rest)) if symbol.chars().count() <= 6 => format!("{rest} {symbol}"),
                _ => meaning.to_string(),
            }
        }
    };
    if unit.is_empty() {
        words
    } else {
        format!("{words} ({unit})")
    }
}

/// A qualitative palette that stays distinguishable in greyscale print.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
];

#[cfg(test)]
mod tests {
    use super::axis_label;

    #[test]
    fn axis_labels_read_as_words_with_the_unit() {
        let label = |key: &str| axis_label(&key.parse().unwrap());
        assert_eq!(label("kp"), "proportional gain kp (A/rad)");
        assert_eq!(
            label("fluid.viscosity_pa_s"),
            "post-yield viscosity η (Pa·s)"
        );
        // The vocabulary's closing note is not part of the axis.
        assert_eq!(
            label("controller.sample_period_s"),
            "the controller's sample period Ts (s)"
        );
        assert_eq!(
            label("magnetic.time_constant_s"),
            "magnetic time constant τ_T, k_T held (s)"
        );
    }
}
