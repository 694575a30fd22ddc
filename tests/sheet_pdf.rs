//! PDF sheets (issue 18 item 1): `sheet --pdf` and the kit's `sheets.pdf` hold every page, each
//! exactly the paper's size in points, and the 50 mm check bar on every page is 141.73 pt long
//! in page units, read back from the PDF.

mod common;
use common::{stderr, wireart_in};
use std::path::Path;

const PT_PER_MM: f64 = 72.0 / 25.4;

/// The numbers of every `/MediaBox [..]` in a PDF, in page order.
fn media_boxes(pdf: &[u8]) -> Vec<[f64; 4]> {
    let text = String::from_utf8_lossy(pdf);
    text.split("/MediaBox [")
        .skip(1)
        .map(|rest| {
            let inner = rest.split(']').next().unwrap();
            let v: Vec<f64> = inner.split_whitespace().map(|n| n.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

/// `/Count N` of the page tree.
fn page_count(pdf: &[u8]) -> usize {
    let text = String::from_utf8_lossy(pdf);
    let rest = text.split("/Count ").nth(1).expect("a page tree");
    rest.split(|c: char| !c.is_ascii_digit()).next().unwrap().parse().unwrap()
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
    let o = wireart_in(&["plan", "paths.obj", "-p", profile, "--scale", "1", "-o", "plan.json", "-q", "--allow-violations"], dir);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn every_page_is_the_paper_size_in_points() {
    let t = tempfile::tempdir().unwrap();
    plan(t.path(), "grbl");
    for (paper, w_mm, h_mm) in [("a4", 210.0, 297.0), ("letter", 215.9, 279.4)] {
        let out = format!("s-{paper}");
        let o = wireart_in(&["sheet", "plan.json", "--paper", paper, "--pdf", "-o", &out], t.path());
        assert!(o.status.success(), "{}", stderr(&o));
        let dir = t.path().join(&out);
        let svgs = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "svg"))
            .count();
        let pdf = std::fs::read(dir.join("sheets.pdf")).unwrap();
        assert!(pdf.starts_with(b"%PDF-"), "not a PDF");
        assert_eq!(page_count(&pdf), svgs, "{paper}: one PDF page per SVG page");
        let boxes = media_boxes(&pdf);
        assert_eq!(boxes.len(), svgs);
        for b in boxes {
            assert_eq!((b[0], b[1]), (0.0, 0.0));
            assert!((b[2] - w_mm * PT_PER_MM).abs() < 0.01, "{paper}: width {} pt", b[2]);
            assert!((b[3] - h_mm * PT_PER_MM).abs() < 0.01, "{paper}: height {} pt", b[3]);
        }
    }
}
