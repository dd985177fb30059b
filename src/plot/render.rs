//! PNG and SVG rendering and atomic saving.

use super::*;
use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};

/// Renders a figure as SVG text.
///
/// # Errors
/// As [`draw_figure`].
pub fn render_svg(fig: &Figure) -> Result<(String, Vec<PanelSummary>)> {
    let mut text = String::new();
    let summary = {
        let root =
            SVGBackend::with_string(&mut text, (fig.width_px, fig.height_px)).into_drawing_area();
        draw_figure(&root, fig)?
    };
    Ok((text, summary))
}

/// Renders a figure as PNG bytes (8-bit RGB).
///
/// # Errors
/// As [`draw_figure`]; [`Error::Plot`] when encoding fails.
pub fn render_png(fig: &Figure) -> Result<(Vec<u8>, Vec<PanelSummary>)> {
    let (w, h) = (fig.width_px, fig.height_px);
    let mut pixels = vec![255u8; w as usize * h as usize * 3];
    let summary = {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        draw_figure(&root, fig)?
    };
    let mut png = Vec::new();
    use image::ImageEncoder;
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&pixels, w, h, image::ColorType::Rgb8)
        .map_err(|e| Error::Plot(format!("PNG encoding: {e}")))?;
    Ok((png, summary))
}

/// Writes a figure to `path`: PNG for `.png`, SVG for `.svg` (case-insensitive), atomically
/// (a temporary file in the same directory, renamed).
///
/// # Errors
/// [`Error::InvalidParameter`] naming `output` for another extension; as [`render_png`] /
/// [`render_svg`]; [`Error::Io`] when the file cannot be written.
pub fn save(fig: &Figure, path: &Path) -> Result<Vec<PanelSummary>> {
    save_checked(fig, path, |_| Ok(()))
}

/// As [`save`], with `check` run on what was drawn before anything is written (a chart that
/// fails it leaves `path` untouched).
///
/// # Errors
/// As [`save`], and whatever `check` returns.
pub fn save_checked(
    fig: &Figure,
    path: &Path,
    check: impl FnOnce(&[PanelSummary]) -> Result<()>,
) -> Result<Vec<PanelSummary>> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let (bytes, summary) = match ext.as_deref() {
        Some("png") => render_png(fig)?,
        Some("svg") => {
            let (t, s) = render_svg(fig)?;
            (t.into_bytes(), s)
        }
        _ => {
            return Err(Error::invalid(
                "output",
                format!(
                    "{}: the chart format is chosen by the extension: .png or .svg",
                    path.display()
                ),
            ))
        }
    };
    check(&summary)?;
    crate::output::write_atomic(path, &bytes)?;
    Ok(summary)
}
