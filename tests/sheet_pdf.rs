//! PDF sheets (issue 18 item 1): `sheet --pdf` and the kit's `sheets.pdf` hold every page, each
//! exactly the paper's size in points, and the 50 mm check bar on every page is 141.73 pt long
//! in page units, read back from the PDF.

mod common;
use common::{make_small_cube_kit, pdf, stderr, wireart_in};
use std::path::Path;

const PT_PER_MM: f64 = 72.0 / 25.4;

/// Read a PDF and check every page against the paper `w_mm` × `h_mm`: MediaBox exactly the
/// paper in points, and a painted bar 50 mm (141.73 pt) long and at most 2 mm high on the page.
/// Returns the page count.
fn check_pages(pdf: &[u8], what: &str, w_mm: f64, h_mm: f64) -> usize {
    assert!(pdf.starts_with(b"%PDF-"), "{what}: not a PDF");
    let pages = pdf::read(pdf);
    for (k, p) in pages.iter().enumerate() {
        let b = p.media_box;
        assert_eq!((b[0], b[1]), (0.0, 0.0), "{what} page {}", k + 1);
        assert!(
            (b[2] - w_mm * PT_PER_MM).abs() < 0.01,
            "{what} page {}: width {} pt",
            k + 1,
            b[2]
        );
        assert!(
            (b[3] - h_mm * PT_PER_MM).abs() < 0.01,
            "{what} page {}: height {} pt",
            k + 1,
            b[3]
        );
        let bar = 50.0 * PT_PER_MM;
        let bars: Vec<_> = p
            .paths
            .iter()
            .filter(|q| ((q[2] - q[0]) - bar).abs() < 0.02 && q[3] - q[1] <= 2.0 * PT_PER_MM + 0.01)
            .collect();
        assert!(
            !bars.is_empty(),
            "{what} page {}: no 50 mm (141.73 pt) bar among {} paths",
            k + 1,
            p.paths.len()
        );
        // Text stays text in the one compiled-in font (glyph outlines made a cube kit's PDF
        // 11.7 MB); every page has at least its check bar's caption.
        assert!(p.texts > 0, "{what} page {}: no text, only outlines", k + 1);
        for q in bars {
            assert!(
                q[0] >= 0.0 && q[2] <= b[2] && q[1] >= 0.0 && q[3] <= b[3],
                "{what} page {}: bar off the page {q:?}",
                k + 1
            );
        }
    }
    pages.len()
}

/// The number of `.svg` files in `dir`.
fn svg_count(dir: &Path) -> usize {
    std::fs::read_dir(dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "svg")
        })
        .count()
}

/// A zigzag in the plane (a bend-over drawing larger than the page, so it tiles) and a 3D
/// chair, planned for `profile`.
fn plan(dir: &Path, profile: &str) {
    std::fs::write(
        dir.join("paths.obj"),
        "v 0 0 0\nv 120 0 0\nv 120 90 0\nv 240 90 0\nv 240 180 0\nl 1 2 3 4 5\n\
         v 0 0 10\nv 30 0 10\nv 30 30 10\nv 30 30 40\nl 6 7 8 9\n",
    )
    .unwrap();
    let o = wireart_in(
        &[
            "plan",
            "paths.obj",
            "-p",
            profile,
            "--scale",
            "1",
            "-o",
            "plan.json",
            "-q",
            "--allow-violations",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn every_page_is_the_paper_size_with_a_50_mm_bar() {
    let t = tempfile::tempdir().unwrap();
    plan(t.path(), "grbl");
    for (paper, w_mm, h_mm) in [("a4", 210.0, 297.0), ("letter", 215.9, 279.4)] {
        let out = format!("s-{paper}");
        let o = wireart_in(
            &["sheet", "plan.json", "--paper", paper, "--pdf", "-o", &out],
            t.path(),
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let dir = t.path().join(&out);
        let pdf = std::fs::read(dir.join("sheets.pdf")).unwrap();
        let n = check_pages(&pdf, paper, w_mm, h_mm);
        assert_eq!(n, svg_count(&dir), "{paper}: one PDF page per SVG page");
        assert!(
            n >= 4,
            "{paper}: overview, two wire pages and the bend-over drawing; got {n}"
        );
    }
    // Without --pdf there is no PDF.
    let o = wireart_in(&["sheet", "plan.json", "-o", "plain"], t.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!t.path().join("plain/sheets.pdf").exists());
}

#[test]
fn kits_carry_sheets_pdf_on_their_paper() {
    let t = tempfile::tempdir().unwrap();
    let o = make_small_cube_kit(t.path(), &["--paper", "letter"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let kit = t.path().join("kit");
    let pdf = std::fs::read(kit.join("sheets.pdf")).expect("the kit has sheets.pdf");
    let n = check_pages(&pdf, "kit", 215.9, 279.4);
    assert_eq!(n, svg_count(&kit.join("sheets")), "one PDF page per sheet");
    let o = wireart_in(&["make", "x.obj", "--paper", "a5", "-o", "k2"], t.path());
    assert_eq!(
        o.status.code(),
        Some(2),
        "an unknown paper is a usage error: {}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("a4 or letter"), "{}", stderr(&o));
}
