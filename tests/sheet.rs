//! `wireart sheet`: pages are valid SVG in mm, the 1:1 wire has the developed length, junction
//! labels appear on both wires' pages, the bend table matches the plan and continues over
//! pages, no texts overlap, pages render to non-blank PNGs, and one page matches its golden file.

mod common;
#[path = "golden/plans.rs"]
mod plans;

use common::{bin, model};
use std::path::{Path, PathBuf};
use wireart::bend::BendPlan;

/// Write `plan` to a temp dir and run `wireart sheet` on it with `extra` arguments.
fn run_sheet(plan: &BendPlan, extra: &[&str]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("plan.json");
    std::fs::write(&p, serde_json::to_string_pretty(plan).unwrap()).unwrap();
    let out = dir.path().join("sheets");
    let o = bin()
        .arg("sheet")
        .arg(&p)
        .arg("-o")
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "sheet failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    (dir, out)
}

fn pages(dir: &Path) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.file_name().to_string_lossy().ends_with(".svg"))
        })
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read_to_string(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// All texts of a page, in document order: (x, y, size, anchor, content).
fn texts(svg: &str) -> Vec<(f64, f64, f64, String, String)> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            let f = |a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
            (
                f("x"),
                f("y"),
                f("font-size"),
                n.attribute("text-anchor").unwrap_or("start").to_string(),
                n.text().unwrap_or("").trim().to_string(),
            )
        })
        .collect()
}

#[test]
fn every_page_is_valid_svg_in_mm_with_a_viewbox() {
    for (plan, paper, w, h) in [
        (plans::chair(), "a4", "210", "297"),
        (plans::zigzag(), "letter", "215.9", "279.4"),
    ] {
        let (_d, out) = run_sheet(&plan, &["--paper", paper]);
        let ps = pages(&out);
        assert!(ps.iter().any(|(n, _)| n == "00-overview.svg"));
        for i in 1..=plan.wires.len() {
            assert!(ps.iter().any(|(n, _)| *n == format!("wire-{i:02}-1.svg")));
        }
        for (name, svg) in &ps {
            let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("{name}: {e}"));
            let root = doc.root_element();
            assert_eq!(root.tag_name().name(), "svg");
            assert_eq!(
                root.attribute("width"),
                Some(format!("{w}mm").as_str()),
                "{name}"
            );
            assert_eq!(
                root.attribute("height"),
                Some(format!("{h}mm").as_str()),
                "{name}"
            );
            assert_eq!(
                root.attribute("viewBox"),
                Some(format!("0 0 {w} {h}").as_str()),
                "{name}"
            );
        }
    }
}

/// Length of SVG path data made of M, L and A (arcs of at most 90°, no large-arc flag).
fn path_length(d: &str) -> f64 {
    let spaced: String = d
        .chars()
        .flat_map(|c| {
            if matches!(c, 'M' | 'L' | 'A') {
                vec![' ', c, ' ']
            } else {
                vec![c]
            }
        })
        .collect();
    let toks: Vec<String> = spaced.split_whitespace().map(|s| s.to_string()).collect();
    let mut i = 0;
    let mut cur = [0.0f64; 2];
    let mut len = 0.0;
    let num = |s: &String| s.parse::<f64>().unwrap();
    while i < toks.len() {
        match toks[i].as_str() {
            "M" => {
                cur = [num(&toks[i + 1]), num(&toks[i + 2])];
                i += 3;
            }
            "L" => {
                let p = [num(&toks[i + 1]), num(&toks[i + 2])];
                len += (p[0] - cur[0]).hypot(p[1] - cur[1]);
                cur = p;
                i += 3;
            }
            "A" => {
                let r = num(&toks[i + 1]);
                assert_eq!(toks[i + 4], "0", "large-arc flag");
                let p = [num(&toks[i + 6]), num(&toks[i + 7])];
                let chord = (p[0] - cur[0]).hypot(p[1] - cur[1]);
                len += 2.0 * r * (chord / (2.0 * r)).min(1.0).asin();
                cur = p;
                i += 8;
            }
            t => panic!("unexpected token {t}"),
        }
    }
    len
}

#[test]
fn full_size_wire_has_the_developed_length() {
    let plan = plans::zigzag();
    let (_d, out) = run_sheet(&plan, &[]);
    let svg = std::fs::read_to_string(out.join("wire-01-flat-1.svg")).unwrap();
    assert!(svg.contains("FULL SIZE 1:1"));
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let path = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("wire-01-1to1"))
        .expect("the 1:1 wire path");
    let len = path_length(path.attribute("d").unwrap());
    let dev = plan.wires[0].developed_length_mm;
    assert!(
        (len - dev).abs() < 0.1,
        "drawn {len} mm, developed {dev} mm"
    );
    // The 50 mm scale bar is 50 mm wide.
    let bar = doc
        .descendants()
        .find(|n| {
            n.has_tag_name("rect")
                && n.attribute("height") == Some("2")
                && n.attribute("fill") == Some("none")
        })
        .expect("scale bar");
    assert_eq!(bar.attribute("width"), Some("50"));
    // Planar wires get a flat drawing, 3D ones do not.
    let chair = plans::chair();
    let (_d2, out2) = run_sheet(&chair, &[]);
    let ps = pages(&out2);
    let planar: Vec<bool> = chair
        .wires
        .iter()
        .map(|w| wireart::sheet::flat::FlatWire::from_plan(w).is_some())
        .collect();
    assert_eq!(planar, [true, true, false]);
    for (i, p) in planar.iter().enumerate() {
        let has = ps
            .iter()
            .any(|(n, _)| n.starts_with(&format!("wire-{:02}-flat", i + 1)));
        assert_eq!(has, *p, "wire {}", i + 1);
    }
}

#[test]
fn junction_labels_appear_on_both_wires_pages() {
    let plan = plans::chair();
    let (_d, out) = run_sheet(&plan, &[]);
    let labels_on = |wire: usize| -> Vec<String> {
        let svg = std::fs::read_to_string(out.join(format!("wire-{wire:02}-1.svg"))).unwrap();
        texts(&svg).into_iter().map(|t| t.4).collect()
    };
    let jn = wireart::sheet::labels::junctions(&plan);
    assert_eq!(jn.letters.len(), 4, "four shared corners");
    for (w, marks) in jn.per_wire.iter().enumerate() {
        let t = labels_on(w + 1);
        for m in marks {
            // The letter is drawn at the spot in at least one view, and listed with its partner.
            assert!(
                t.contains(&m.label),
                "wire {} lacks label {}",
                w + 1,
                m.label
            );
            for o in &m.with {
                let other = &jn.per_wire[o - 1];
                assert!(other.iter().any(|n| n.label == m.label));
                assert!(labels_on(*o).contains(&m.label));
            }
        }
        let listed = t.iter().any(|s| s.starts_with("Junctions:"));
        assert_eq!(listed, !marks.is_empty());
    }
}

/// Rows of every bend table on a page: (step, feed, rotate, bend, commanded).
fn table_rows(svg: &str) -> Vec<[f64; 5]> {
    let t: Vec<String> = texts(svg).into_iter().map(|t| t.4).collect();
    let mut rows = Vec::new();
    let mut i = 0;
    while i < t.len() {
        if t[i] == "commanded °" {
            i += 1;
            while i + 4 < t.len() && t[i].parse::<f64>().is_ok() {
                let mut r = [0.0; 5];
                for k in 0..5 {
                    r[k] = t[i + k].parse().unwrap();
                }
                rows.push(r);
                i += 5;
            }
        } else {
            i += 1;
        }
    }
    rows
}

fn assert_table_matches(plan: &BendPlan, rows: &[[f64; 5]]) {
    let steps = &plan.wires[0].steps;
    assert_eq!(rows.len(), steps.len());
    for (k, (r, s)) in rows.iter().zip(steps).enumerate() {
        assert_eq!(r[0], (k + 1) as f64);
        for (a, b) in [
            (r[1], s.feed_mm),
            (r[2], s.rotate_deg),
            (r[3], s.bend_deg),
            (r[4], s.commanded_bend_deg),
        ] {
            assert!((a - b).abs() <= 0.0051, "step {}: {a} vs {b}", k + 1);
        }
    }
}

#[test]
fn bend_table_matches_the_plan() {
    let plan = plans::zigzag();
    let (_d, out) = run_sheet(&plan, &[]);
    let svg = std::fs::read_to_string(out.join("wire-01-1.svg")).unwrap();
    assert!(!out.join("wire-01-2.svg").exists());
    assert_table_matches(&plan, &table_rows(&svg));
}

#[test]
fn a_200_bend_table_continues_over_pages() {
    let plan = plans::helix(200);
    assert_eq!(wireart::sheet::bend_count(&plan.wires[0]), 200);
    let (_d, out) = run_sheet(&plan, &[]);
    let ps = pages(&out);
    let wire_pages: Vec<&(String, String)> = ps
        .iter()
        .filter(|(n, _)| {
            n.starts_with("wire-01-") && !n.contains("flat") && !n.contains("template")
        })
        .collect();
    assert!(
        wire_pages.len() >= 2,
        "{:?}",
        ps.iter().map(|p| &p.0).collect::<Vec<_>>()
    );
    let mut rows = Vec::new();
    for (i, (_, svg)) in wire_pages.iter().enumerate() {
        let r = table_rows(svg);
        assert!(!r.is_empty(), "page {} has no rows", i + 1);
        assert!(svg.contains(&format!("page {} of {}", i + 1, wire_pages.len())));
        if i > 0 {
            assert!(svg.contains("Bend table (continued)"));
        }
        rows.extend(r);
    }
    assert_table_matches(&plan, &rows);
}

/// Boxes of the texts of a page, measured with the pages' font metrics.
fn text_boxes(svg: &str) -> Vec<([f64; 4], String)> {
    texts(svg)
        .into_iter()
        .map(|(x, y, s, anchor, t)| {
            let w = t.chars().count() as f64 * 0.602 * s;
            let left = match anchor.as_str() {
                "middle" => x - w / 2.0,
                "end" => x - w,
                _ => x,
            };
            ([left, y - 0.76 * s, left + w, y + 0.24 * s], t)
        })
        .collect()
}

#[test]
fn no_texts_overlap_and_text_is_legible() {
    for plan in [
        plans::chair(),
        plans::zigzag(),
        plans::helix(200),
        plans::long_zigzag(),
    ] {
        let (_d, out) = run_sheet(&plan, &[]);
        for (name, svg) in pages(&out) {
            let b = text_boxes(&svg);
            for (i, (a, ta)) in b.iter().enumerate() {
                assert!(
                    a[0] >= 0.0 && a[2] <= 216.0 && a[1] >= 0.0 && a[3] <= 297.0,
                    "{name}: '{ta}' off the page"
                );
                for (c, tc) in &b[i + 1..] {
                    let overlap = a[0] < c[2] - 1e-6
                        && c[0] < a[2] - 1e-6
                        && a[1] < c[3] - 1e-6
                        && c[1] < a[3] - 1e-6;
                    assert!(!overlap, "{name}: '{ta}' overlaps '{tc}'");
                }
            }
            for (_, s, _, _, t) in texts(&svg).iter().map(|x| (0, x.2, 0, 0, x.4.clone())) {
                assert!(s >= 2.5, "{name}: '{t}' is {s} mm high");
            }
        }
    }
}

#[test]
fn pages_render_to_non_blank_png() {
    let (_d, out) = run_sheet(&plans::chair(), &[]);
    for (name, svg) in pages(&out) {
        let img = wireart::sheet::png::render(&svg, 600).unwrap();
        assert_eq!(img.width, 600);
        let dark = img.dark_pixels(100);
        let frac = dark as f64 / (img.width * img.height) as f64;
        assert!(
            frac > 0.004 && frac < 0.5,
            "{name}: {dark} dark pixels ({frac})"
        );
    }
}

#[test]
fn a_wire_larger_than_the_page_tiles_or_fits() {
    let plan = plans::long_zigzag();
    let (_d, out) = run_sheet(&plan, &[]);
    let flat: Vec<(String, String)> = pages(&out)
        .into_iter()
        .filter(|(n, _)| n.contains("flat"))
        .collect();
    assert!(flat.len() >= 2, "{}", flat.len());
    let dev = plan.wires[0].developed_length_mm;
    for (name, svg) in &flat {
        assert!(svg.contains("FULL SIZE 1:1"), "{name}");
        assert!(
            svg.contains(&format!("of {}", flat.len())),
            "{name}: tile count"
        );
        // Every tile has registration crosses (circles with r=2) and the full 1:1 path.
        assert!(
            svg.matches("r=\"2\"").count() >= 2,
            "{name}: alignment marks"
        );
        let doc = roxmltree::Document::parse(svg).unwrap();
        let d = doc
            .descendants()
            .find(|n| n.attribute("id") == Some("wire-01-1to1"))
            .unwrap()
            .attribute("d")
            .unwrap()
            .to_string();
        assert!((path_length(&d) - dev).abs() < 0.1);
    }
    let (_d2, out2) = run_sheet(&plan, &["--fit"]);
    let flat: Vec<(String, String)> = pages(&out2)
        .into_iter()
        .filter(|(n, _)| n.contains("flat"))
        .collect();
    assert_eq!(flat.len(), 1);
    assert!(flat[0].1.contains("NOT FULL SIZE"));
    // The scale is a ruler-friendly 1:n.
    let at = flat[0].1.find("SCALED 1:").expect("scale printed") + "SCALED 1:".len();
    let n: f64 = flat[0].1[at..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!([2.0, 2.5, 3.0, 4.0, 5.0, 7.5].contains(&n), "1:{n}");
}

#[test]
fn overview_lists_every_wire_and_the_total() {
    let plan = plans::chair();
    let (_d, out) = run_sheet(&plan, &["--wire-diameter", "1.6", "--material", "steel"]);
    let svg = std::fs::read_to_string(out.join("00-overview.svg")).unwrap();
    let t: Vec<String> = texts(&svg).into_iter().map(|t| t.4).collect();
    let total: f64 = plan.wires.iter().map(|w| w.cut_length_mm).sum();
    assert!(
        t.iter().any(|s| *s == format!("{total:.1}")),
        "total {total:.1} in {t:?}"
    );
    for w in &plan.wires {
        assert!(t.iter().any(|s| *s == format!("{:.1}", w.cut_length_mm)));
    }
    assert!(t
        .iter()
        .any(|s| s.contains("wire Ø 1.6 mm") && s.contains("steel")));
    for (i, _) in plan.wires.iter().enumerate() {
        assert!(svg.contains(&wireart::sheet::colour(i)));
    }
}

#[test]
fn zigzag_page_matches_its_golden_file() {
    let (_d, out) = run_sheet(&plans::zigzag(), &[]);
    for name in ["wire-01-1.svg", "wire-01-flat-1.svg"] {
        let got = std::fs::read_to_string(out.join(name)).unwrap();
        common::golden::check(&format!("zigzag-{name}"), &got);
    }
}

#[test]
fn bad_input_and_existing_output_have_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.json");
    let o = bin()
        .arg("sheet")
        .arg(&missing)
        .arg("-o")
        .arg(dir.path().join("s"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("nope.json") && err.lines().count() == 1,
        "{err}"
    );
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, "{\"version\":1,\"profile\":\"x\",\"wires\":[]}").unwrap();
    let o = bin()
        .arg("sheet")
        .arg(&bad)
        .arg("-o")
        .arg(dir.path().join("s"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no wires"));
    assert!(!dir.path().join("s").exists());
    let (_d, out) = run_sheet(&plans::zigzag(), &[]);
    let plan = out.parent().unwrap().join("plan.json");
    let o = bin()
        .arg("sheet")
        .arg(&plan)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(4));
    let o = bin()
        .arg("sheet")
        .arg(&plan)
        .arg("-o")
        .arg(&out)
        .arg("--force")
        .output()
        .unwrap();
    assert!(o.status.success());
}

/// Writes the test plans to $WIREART_PLANS_OUT for looking at their sheets by hand.
#[test]
#[ignore]
fn write_plans_for_inspection() {
    let dir = PathBuf::from(std::env::var("WIREART_PLANS_OUT").expect("WIREART_PLANS_OUT"));
    for (name, plan) in [
        ("zigzag", plans::zigzag()),
        ("chair", plans::chair()),
        ("helix", plans::helix(200)),
        ("long", plans::long_zigzag()),
    ] {
        std::fs::write(
            dir.join(format!("{name}.json")),
            serde_json::to_string_pretty(&plan).unwrap(),
        )
        .unwrap();
    }
    // Optionally a plan from real paths (100 mm per model unit, corners as bends).
    if let Ok(paths) = std::env::var("WIREART_PATHS_IN") {
        let text = std::fs::read_to_string(&paths).unwrap();
        let ps = wireart::paths::PathSet::from_json_str(&text, &paths).unwrap();
        let plan = plans::of_paths(&ps);
        std::fs::write(
            dir.join("paths-plan.json"),
            serde_json::to_string_pretty(&plan).unwrap(),
        )
        .unwrap();
    }
}

/// The example cube through `generate` and `paths`, then a plan of its paths (100 mm per unit,
/// corners as bends, built by the test helper until `wireart plan` lands): every page renders
/// to a non-blank PNG, texts do not overlap, and every junction is lettered on both wires.
#[test]
fn example_cube_sheets_render_and_label_junctions() {
    let dir = tempfile::tempdir().unwrap();
    let model = model("cube.obj");
    let net = dir.path().join("net.json");
    let paths = dir.path().join("paths.json");
    let o = bin()
        .args(["-q", "generate"])
        .arg(&model)
        .arg("-o")
        .arg(&net)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = bin()
        .args(["-q", "paths"])
        .arg(&net)
        .arg("-o")
        .arg(&paths)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&paths).unwrap();
    let ps = wireart::paths::PathSet::from_json_str(&text, "paths.json").unwrap();
    let plan = plans::of_paths(&ps);
    assert!(plan.wires.len() >= 2);
    let (_d, out) = run_sheet(&plan, &["--png"]);
    let jn = wireart::sheet::labels::junctions(&plan);
    assert!(!jn.letters.is_empty());
    let all = pages(&out);
    for (name, svg) in all.iter().filter(|(n, _)| n.ends_with(".svg")) {
        let png = out.join(name.replace(".svg", ".png"));
        let bytes = std::fs::read(&png).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{name}");
        let img = wireart::sheet::png::render(svg, 400).unwrap();
        assert!(img.dark_pixels(100) > 500, "{name} is blank");
        let b = text_boxes(svg);
        for (i, (a, ta)) in b.iter().enumerate() {
            for (c, tc) in &b[i + 1..] {
                let overlap = a[0] < c[2] - 1e-6
                    && c[0] < a[2] - 1e-6
                    && a[1] < c[3] - 1e-6
                    && c[1] < a[3] - 1e-6;
                assert!(!overlap, "{name}: '{ta}' overlaps '{tc}'");
            }
        }
    }
    for (w, marks) in jn.per_wire.iter().enumerate() {
        let svg = std::fs::read_to_string(out.join(format!("wire-{:02}-1.svg", w + 1))).unwrap();
        // Every text split into words: the letters drawn in the views and those listed.
        let words: std::collections::BTreeSet<String> = texts(&svg)
            .into_iter()
            .flat_map(|t| {
                t.4.split(|c: char| !c.is_ascii_alphanumeric())
                    .map(str::to_string)
                    .collect::<Vec<_>>()
            })
            .collect();
        for m in marks {
            assert!(words.contains(&m.label), "wire {} lacks {}", w + 1, m.label);
        }
    }
}
