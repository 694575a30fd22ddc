//! `wireart make`: every output exists, parses and agrees with the others; runs are
//! deterministic; bad inputs leave nothing behind.

mod common;
use common::{model, read_json, wireart_in};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;
use wireart::bend::{frame, BendPlan};
use wireart::geom::point_segment_distance;
use wireart::machine::profile::Profile;
use wireart::machine::sim::{simulate_text, SimOptions};
use wireart::{Point3, WireNetwork};

/// Small stage settings so the debug-build test stays quick; the pipeline is the same.
const FAST_EDGES: &[&str] = &["--triangles", "1500", "--regions", "16"];
const FAST_PATCHES: &[&str] = &["--iterations", "40", "--points", "1024", "--curves", "30"];

fn make(dir: &Path, out: &str, extra: &[&str]) -> Output {
    let mut args = vec!["make", "-q", "-o", out];
    args.extend_from_slice(extra);
    wireart_in(&args, dir)
}

/// Largest distance from any point of `a` to the polyline `b`.
fn one_sided(a: &[Point3], b: &[Point3]) -> f64 {
    a.iter()
        .map(|p| {
            b.windows(2)
                .map(|w| point_segment_distance(p, &w[0], &w[1]))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// Every file of a kit exists, parses, and the files agree with each other.
fn check_kit(kit: &Path, profile_name: &str) {
    let report = read_json(&kit.join("report.json"));
    for f in report["files"].as_array().expect("files list") {
        let f = f.as_str().unwrap();
        assert!(kit.join(f).is_file(), "missing {f}");
    }
    let net = WireNetwork::read(&kit.join("network.json")).expect("network.json parses");
    let net_obj = WireNetwork::read(&kit.join("network.obj")).expect("network.obj parses");
    assert_eq!(net.curves.len(), net_obj.curves.len());
    assert_eq!(report["network"]["curves"], net.curves.len());
    let paths = wireart::PathSet::read(&kit.join("paths.obj")).expect("paths.obj parses");
    let plan = BendPlan::read(&kit.join("plan.json")).expect("plan.json parses");
    assert_eq!(plan.profile, profile_name);
    let n = plan.wires.len();
    assert!(n >= paths.paths.len(), "a path becomes one or more wires");
    assert_eq!(report["wires"], n);
    assert!(n >= report["wires_lower_bound"].as_u64().unwrap() as usize);

    // Report numbers match the plan.
    let bends: usize = plan
        .wires
        .iter()
        .map(|w| w.steps.iter().filter(|s| s.bend_deg != 0.0).count())
        .sum();
    assert_eq!(report["bends"], bends);
    let developed: f64 = plan.wires.iter().map(|w| w.developed_length_mm).sum();
    assert!((report["developed_length_mm"].as_f64().unwrap() - developed).abs() < 0.01);

    // One program per wire; each simulates to its plan. The simulator's formed wire and the
    // planner's ideal bent wire (`bend::frame::form`) both start in the machine frame, so they
    // are compared without any alignment.
    let profile = Profile::load(profile_name).unwrap();
    let sim = read_json(&kit.join("simulation.json"));
    let sims = sim["wires"].as_array().unwrap();
    assert_eq!(sims.len(), n);
    for (i, w) in plan.wires.iter().enumerate() {
        let name = format!("wire-{:02}.gcode", i + 1);
        let text = std::fs::read_to_string(kit.join(&name)).expect(&name);
        assert!(
            text.contains(&format!("{} of {n}", i + 1)),
            "{name} names its wire"
        );
        let report = simulate_text(&text, &profile, &SimOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let formed: Vec<Point3> = report
            .formed_mm
            .iter()
            .map(|p| Point3::new(p[0], p[1], p[2]))
            .collect();
        let ideal = frame::form(&w.steps, w.bend_radius_mm, 16);
        let gap = one_sided(&formed, &ideal).max(one_sided(&ideal, &formed));
        assert!(gap < 0.05, "{name}: formed wire {gap:.4} mm from the plan");
        let planned: Vec<f64> = w
            .steps
            .iter()
            .filter(|s| s.bend_deg != 0.0)
            .map(|s| s.bend_deg)
            .collect();
        assert_eq!(report.bends.len(), planned.len(), "{name}: bend count");
        for (b, t) in report.bends.iter().zip(&planned) {
            assert!(
                (b.formed_deg.abs() - t.abs()).abs() < 0.1,
                "{name}: bend formed {} for {t}",
                b.formed_deg
            );
        }
        assert_eq!(sims[i]["program"], name.as_str());
        assert_eq!(
            sims[i]["bends"].as_array().unwrap().len(),
            report.bends.len()
        );
    }

    // Junction fit: every joint of every wire has a gap in simulation.json, and report.json's
    // median and worst are theirs.
    let mut gaps: Vec<f64> = Vec::new();
    for (i, w) in plan.wires.iter().enumerate() {
        let g = sims[i]["comparison"]["junction_gaps"].as_array().unwrap();
        assert_eq!(g.len(), w.joints.len(), "wire {}", i + 1);
        gaps.extend(g.iter().map(|x| x["gap_mm"].as_f64().unwrap()));
        assert!(w.joints.iter().all(|j| j.wire_s_mm.is_some()));
    }
    gaps.sort_by(f64::total_cmp);
    let j = &report["junctions"];
    assert_eq!(j["joints"], gaps.len());
    let (median, worst) = (
        j["median_gap_mm"].as_f64().unwrap(),
        j["worst_gap_mm"].as_f64().unwrap(),
    );
    assert!(median <= worst, "median {median} worst {worst}");
    if let Some(&last) = gaps.last() {
        assert!((worst - last).abs() < 1e-3, "{worst} vs {last}");
        let n = gaps.len();
        let mid = if n % 2 == 1 {
            gaps[n / 2]
        } else {
            0.5 * (gaps[n / 2 - 1] + gaps[n / 2])
        };
        assert!((median - mid).abs() < 1e-3, "{median} vs {mid}");
    }
    assert_eq!(sim["junctions"], report["junctions"]);

    // The sheets list the same wires: one page (or more) per wire, plus the overview.
    let mut pages: BTreeMap<usize, usize> = BTreeMap::new();
    let mut overview = String::new();
    for e in std::fs::read_dir(kit.join("sheets")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if let Some(rest) = name.strip_prefix("wire-") {
            let k: usize = rest[..2].parse().unwrap();
            *pages.entry(k).or_default() += 1;
        } else if name.starts_with("00-overview") {
            overview += &std::fs::read_to_string(kit.join("sheets").join(&name)).unwrap();
        }
    }
    assert_eq!(
        pages.keys().copied().collect::<Vec<_>>(),
        (1..=n).collect::<Vec<_>>()
    );
    assert!(!overview.is_empty(), "an overview page");
    let png = std::fs::read(kit.join("preview.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let iou = report["eval"]["iou_mean"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&iou) && iou > 0.3, "IoU {iou}");
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

#[test]
fn edges_kit_for_every_profile() {
    let t = tmp();
    for profile in ["grbl", "marlin"] {
        let mut extra = vec!["--profile", profile];
        extra.extend_from_slice(FAST_EDGES);
        let out = make(t.path(), profile, &extra);
        assert!(
            out.status.success(),
            "{profile}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        check_kit(&t.path().join(profile), profile);
    }
    // A planar bender that cannot roll the wire (not even by hand): a 3D model's wires are
    // refused, with the way out named, and nothing is written.
    let flat_only = common::flat_only_profile(t.path());
    let mut extra = vec!["--profile", flat_only.to_str().unwrap()];
    extra.extend_from_slice(FAST_EDGES);
    let out = make(t.path(), "planar", &extra);
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("not planar") && err.contains("--allow-violations"),
        "{err}"
    );
    assert!(!t.path().join("planar").exists());
    // On a flat model the planar bender makes the kit.
    let mut obj = String::from("# flat 6 x 4 grid\n");
    for j in 0..5 {
        for i in 0..7 {
            obj += &format!("v {i} {j} 0\n");
        }
    }
    for j in 0..4 {
        for i in 0..6 {
            let v = j * 7 + i + 1;
            obj += &format!("f {} {} {}\nf {} {} {}\n", v, v + 1, v + 8, v, v + 8, v + 7);
        }
    }
    std::fs::write(t.path().join("flat.obj"), obj).unwrap();
    let out = make(
        t.path(),
        "flat",
        &["flat.obj", "--profile", "planar", "--triangles", "500"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    check_kit(&t.path().join("flat"), "planar");
}

#[test]
fn patches_kit() {
    let t = tmp();
    let mut extra = vec!["--method", "patches"];
    extra.extend_from_slice(FAST_PATCHES);
    let out = make(t.path(), "kit", &extra);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    check_kit(&t.path().join("kit"), "grbl");
    let report = read_json(&t.path().join("kit/report.json"));
    assert_eq!(report["method"], "patches");
}

fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut m = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                m.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    m
}

#[test]
fn twice_gives_identical_files_and_refuses_to_overwrite() {
    let t = tmp();
    let model = model("cube.obj");
    let model = model.to_str().unwrap();
    let mut extra = vec![model];
    extra.extend_from_slice(FAST_EDGES);
    assert!(make(t.path(), "a", &extra).status.success());
    assert!(make(t.path(), "b", &extra).status.success());
    let (a, b) = (tree(&t.path().join("a")), tree(&t.path().join("b")));
    assert!(a.len() > 10);
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (k, v) in &a {
        assert!(v == &b[k], "{} differs between runs", k.display());
    }
    // An existing kit is kept unless --force.
    let out = make(t.path(), "a", &extra);
    assert_eq!(out.status.code(), Some(4));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(tree(&t.path().join("a")), a);
    extra.push("--force");
    assert!(make(t.path(), "a", &extra).status.success());
    assert_eq!(tree(&t.path().join("a")), a);
}

/// No directory entries other than `keep` are left in `dir`.
fn only(dir: &Path, keep: &[&str]) {
    let left: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !keep.contains(&n.as_str()))
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn bad_inputs_give_one_line_and_leave_nothing() {
    let t = tmp();
    let cases: [(&[&str], i32, &str); 3] = [
        (&["no-such-model.obj"], 1, "no-such-model.obj"),
        (&["--profile", "no-such-bender"], 1, "no-such-bender"),
        (&["--size", "0"], 2, "--size"),
    ];
    for (extra, code, needle) in cases {
        let out = make(t.path(), "kit", extra);
        assert_eq!(out.status.code(), Some(code), "{extra:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{err}");
        only(t.path(), &[]);
    }
    // An output directory that cannot be created: its parent is a file.
    std::fs::write(t.path().join("file"), "x").unwrap();
    let out = make(t.path(), "file/kit", FAST_EDGES);
    assert_eq!(
        out.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    only(t.path(), &["file"]);
    // A broken model: the temporary directory is removed again.
    std::fs::write(t.path().join("broken.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    let out = make(t.path(), "kit", &["broken.obj"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("broken.obj"));
    only(t.path(), &["file", "broken.obj"]);
}
