//! `viewer.html` in a real headless browser: a kit's page loads with no script error, draws
//! every wire, and opening a wire at a step shows its bend table and the formed wire so far.
//!
//! The browser is Chromium (`WIREART_CHROMIUM`, else `/usr/bin/chromium` if installed). Without
//! one the browser half is skipped with a note, unless `WIREART_CHROMIUM` is set (CI sets it),
//! in which case a missing browser fails the test.

mod common;
use common::{read_json, stderr};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The browser to use, or why there is none.
fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("WIREART_CHROMIUM") {
        let p = PathBuf::from(p);
        assert!(
            p.is_file(),
            "WIREART_CHROMIUM={} is not a file",
            p.display()
        );
        return Some(p);
    }
    let p = PathBuf::from("/usr/bin/chromium");
    p.is_file().then_some(p)
}

/// The page's DOM after its scripts ran, and the browser's log.
fn dump_dom(browser: &Path, page: &Path, fragment: &str, profile: &Path) -> (String, String) {
    let url = format!("file://{}{fragment}", page.display());
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .expect("run chromium");
    assert!(out.status.success(), "chromium: {}", stderr(&out));
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr(&out),
    )
}

/// The value of `data-NAME` on the body element of `dom`.
fn body_data(dom: &str, name: &str) -> Option<String> {
    let start = dom.find("<body")?;
    let tag = &dom[start..start + dom[start..].find('>')?];
    let key = format!("data-{name}=\"");
    let at = tag.find(&key)? + key.len();
    Some(tag[at..at + tag[at..].find('"')?].to_string())
}

#[test]
fn the_kit_viewer_loads_draws_every_wire_and_plays_a_wire() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::make_small_cube_kit(dir.path(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let kit = dir.path().join("kit");
    let page = kit.join("viewer.html");
    let html = std::fs::read_to_string(&page).unwrap();
    // Self-contained: nothing is fetched.
    for needle in ["http://", "https://", "<script src", "<link"] {
        assert!(!html.contains(needle), "viewer.html holds {needle}");
    }
    let wires = read_json(&kit.join("report.json"))["wires"]
        .as_u64()
        .unwrap() as usize;
    assert!(wires >= 2, "{wires}");
    let plan = wireart::bend::BendPlan::read(&kit.join("plan.json")).unwrap();

    let Some(browser) = chromium() else {
        eprintln!("viewer: no Chromium (apt-get install chromium); the browser half is skipped");
        return;
    };
    let (dom, log) = dump_dom(&browser, &page, "", &dir.path().join("chromium-1"));
    assert_eq!(body_data(&dom, "ready").as_deref(), Some("1"), "{log}");
    assert_eq!(body_data(&dom, "errors").as_deref(), Some("0"), "{log}");
    assert!(!log.contains("Uncaught"), "{log}");
    assert_eq!(body_data(&dom, "wires"), Some(wires.to_string()));
    assert_eq!(body_data(&dom, "drawn"), Some(wires.to_string()));

    // Wire 2 opened at step 2: its table (a header and a row per step), the step marked, and
    // the formed wire so far: more than a point, fewer than the whole formed wire.
    let w = &plan.wires[1];
    let (dom, log) = dump_dom(
        &browser,
        &page,
        "#wire=2&step=2",
        &dir.path().join("chromium-2"),
    );
    assert_eq!(body_data(&dom, "errors").as_deref(), Some("0"), "{log}");
    assert_eq!(body_data(&dom, "selected").as_deref(), Some("2"));
    assert_eq!(body_data(&dom, "step").as_deref(), Some("2"));
    assert_eq!(
        dom.matches("<tr class=\"step").count(),
        w.steps.len(),
        "{dom}"
    );
    assert!(dom.contains("class=\"step now\""), "{dom}");
    let partial: usize = body_data(&dom, "formed-points").unwrap().parse().unwrap();
    let (dom_end, _) = dump_dom(
        &browser,
        &page,
        &format!("#wire=2&step={}", w.steps.len()),
        &dir.path().join("chromium-3"),
    );
    let whole: usize = body_data(&dom_end, "formed-points")
        .unwrap()
        .parse()
        .unwrap();
    assert!(partial >= 2 && partial < whole, "{partial} of {whole}");
}
