//! SVG to PNG through resvg (pure Rust), with the one font the pages use compiled in.
//!
//! The font database holds only DejaVu Sans Mono from the `dejavu` crate (no system fonts), so
//! text renders the same on every machine, with or without fonts installed.

use super::SheetError;
use resvg::tiny_skia;
use resvg::usvg;
use std::sync::{Arc, OnceLock};

fn fontdb() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(dejavu::sans_mono::regular().to_vec());
        db.set_monospace_family(super::page::FONT);
        db.set_sans_serif_family(super::page::FONT);
        db.set_serif_family(super::page::FONT);
        Arc::new(db)
    })
    .clone()
}

/// A rendered image: RGBA8 pixels, row by row.
#[derive(Debug, Clone)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Premultiplied RGBA, 4 bytes a pixel.
    pub rgba: Vec<u8>,
    png: Vec<u8>,
}

impl Image {
    /// The PNG file bytes.
    pub fn png(&self) -> &[u8] {
        &self.png
    }

    /// Pixels darker than `threshold` (0–255, mean of R, G, B over an opaque white page).
    pub fn dark_pixels(&self, threshold: u8) -> usize {
        self.rgba
            .chunks_exact(4)
            .filter(|p| {
                // Composite over white: premultiplied c + (255 − a).
                let over = |c: u8| c as u32 + (255 - p[3] as u32);
                (over(p[0]) + over(p[1]) + over(p[2])) / 3 < threshold as u32
            })
            .count()
    }
}

/// The usvg options every page is read with: the compiled-in font only (for PNG and PDF).
pub(crate) fn usvg_options() -> usvg::Options<'static> {
    usvg::Options {
        fontdb: fontdb(),
        font_family: super::page::FONT.to_string(),
        ..Default::default()
    }
}

/// Render SVG text to an image `width_px` wide (the height follows the aspect ratio).
pub fn render(svg: &str, width_px: u32) -> Result<Image, SheetError> {
    let opt = usvg_options();
    let tree =
        usvg::Tree::from_str(svg, &opt).map_err(|e| SheetError::Render { msg: e.to_string() })?;
    let size = tree.size();
    let scale = width_px as f32 / size.width();
    let height_px = (size.height() * scale).round().max(1.0) as u32;
    let mut pixmap =
        tiny_skia::Pixmap::new(width_px.max(1), height_px).ok_or_else(|| SheetError::Render {
            msg: format!("cannot make a {width_px}×{height_px} image"),
        })?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    let png = pixmap
        .encode_png()
        .map_err(|e| SheetError::Render { msg: e.to_string() })?;
    Ok(Image {
        width: pixmap.width(),
        height: pixmap.height(),
        rgba: pixmap.data().to_vec(),
        png,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_renders_without_system_fonts() {
        let with_text = r#"<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="20mm" viewBox="0 0 100 20"><rect width="100" height="20" fill="white"/><text x="5" y="15" font-size="12" font-family="DejaVu Sans Mono">WIRE 42</text></svg>"#;
        let blank = r#"<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="20mm" viewBox="0 0 100 20"><rect width="100" height="20" fill="white"/></svg>"#;
        let a = render(with_text, 400).unwrap();
        let b = render(blank, 400).unwrap();
        assert_eq!((a.width, a.height), (400, 80));
        assert!(a.dark_pixels(128) > 500, "{}", a.dark_pixels(128));
        assert_eq!(b.dark_pixels(128), 0);
        assert!(a.png().starts_with(b"\x89PNG"));
    }

    #[test]
    fn bad_svg_is_an_error() {
        assert!(render("<svg", 100).is_err());
    }
}
