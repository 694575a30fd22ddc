//! PDF sheets: every SVG page of a plan in one document (`sheets.pdf`), each PDF page exactly
//! its paper's size, so printing at "actual size" puts one millimetre of the drawing on one
//! millimetre of paper (PDF user space is 1/72 inch: 1 mm = 72 / 25.4 = 2.8346 pt; A4 is
//! 595.28 × 841.89 pt, Letter 612 × 792 pt).
//!
//! Each page is converted by svg2pdf (vector paths and embedded text, from the same usvg tree
//! the PNG renderer reads) into a form XObject of one point square, which the page draws
//! scaled to its MediaBox: the SVG's `viewBox` in mm maps onto the page's width and height in
//! points, so its 50 mm check bar is 141.73 pt long on the page.

use super::SheetError;
use pdf_writer::{Content, Finish, Name, Pdf, Rect, Ref};
use std::collections::HashMap;

/// Points per millimetre (1 pt = 1/72 in, 1 in = 25.4 mm).
pub const PT_PER_MM: f64 = 72.0 / 25.4;

/// Points per CSS pixel: usvg measures a tree in 96 dpi pixels (`width="210mm"` is 793.7 px).
const PT_PER_PX: f32 = 72.0 / 96.0;

/// One PDF document of `pages` (SVG text, in order); `compress` deflates the content streams
/// (off only for tests that read them).
pub fn to_pdf<'a>(
    pages: impl IntoIterator<Item = &'a str>,
    compress: bool,
) -> Result<Vec<u8>, SheetError> {
    let bad = |msg: String| SheetError::Pdf { msg };
    let mut alloc = Ref::new(1);
    let catalog = alloc.bump();
    let tree_id = alloc.bump();
    let mut pdf = Pdf::new();
    let mut kids = Vec::new();
    let options = super::png::usvg_options();
    for svg in pages {
        // 1. The page as a usvg tree, and its size in points.
        let tree = svg2pdf::usvg::Tree::from_str(svg, &options).map_err(|e| bad(e.to_string()))?;
        let (w, h) = (
            tree.size().width() * PT_PER_PX,
            tree.size().height() * PT_PER_PX,
        );
        // 2. The drawing as a form XObject, its objects renumbered into this document.
        // Text stays text, in the one compiled-in face (bold is that face outlined): svg2pdf
        // writes a page's fonts in a hash map's order, so one font is what keeps the bytes the
        // same from run to run; glyph outlines instead made a cube kit's PDF 11.7 MB.
        let conv = svg2pdf::ConversionOptions {
            compress,
            embed_text: true,
            ..Default::default()
        };
        let (chunk, root) = svg2pdf::to_chunk(&tree, conv).map_err(|e| bad(e.to_string()))?;
        let mut map = HashMap::new();
        let chunk = chunk.renumber(|old| *map.entry(old).or_insert_with(|| alloc.bump()));
        let xobject = map[&root];
        // 3. The page: MediaBox of the paper, the XObject scaled onto it.
        let (page_id, content_id) = (alloc.bump(), alloc.bump());
        let name = Name(b"S1");
        let mut page = pdf.page(page_id);
        page.media_box(Rect::new(0.0, 0.0, w, h));
        page.parent(tree_id);
        page.contents(content_id);
        page.resources().x_objects().pair(name, xobject);
        page.finish();
        let mut content = Content::new();
        content.save_state();
        content.transform([w, 0.0, 0.0, h, 0.0, 0.0]);
        content.x_object(name);
        content.restore_state();
        pdf.stream(content_id, &content.finish());
        pdf.extend(&chunk);
        kids.push(page_id);
    }
    pdf.catalog(catalog).pages(tree_id);
    let count = kids.len() as i32;
    pdf.pages(tree_id).kids(kids).count(count);
    Ok(pdf.finish())
}
