//! `viewer.html`: the kit as one self-contained interactive page (no network, no library):
//! orbit and zoom the sculpture, one colour per wire, click a wire for its bend table, and a
//! slider that plays its bending sequence on the simulator's formed wire.
//!
//! The page is an HTML shell, the kit as a JSON object (`KIT`) and the script `viewer.js`
//! (inlined). The formed wire of each step is a prefix of the simulator's final formed wire: the
//! simulator walks the wire in its own frame (the die moves along it), so what is formed never
//! moves in that frame, and after step k the wire is formed up to the die's developed position
//! then, `die_s[k]`.

use crate::bend::WirePlan;
use crate::geom::round_to;
use crate::sheet::colour;
use serde::Serialize;

/// One wire as the simulator formed it.
#[derive(Debug, Clone, Default)]
pub struct FormedWire {
    /// The formed centre line in the wire's own frame, mm.
    pub points_mm: Vec<[f64; 3]>,
    /// The developed position of each point, mm from the first-fed end.
    pub s_mm: Vec<f64>,
    /// Per step, the die's developed position once the step is done, mm.
    pub die_s_mm: Vec<f64>,
}

#[derive(Serialize)]
struct KitData<'a> {
    title: &'a str,
    wires: Vec<WireData>,
}

#[derive(Serialize)]
struct WireData {
    name: String,
    colour: String,
    bends: usize,
    cut_mm: f64,
    /// The target polyline in the model's frame, mm.
    target: Vec<[f64; 3]>,
    /// Per step: feed mm, roll °, bend °, commanded °.
    steps: Vec<[f64; 4]>,
    formed: Vec<[f64; 3]>,
    formed_s: Vec<f64>,
    die_s: Vec<f64>,
}

/// A point to 0.01 mm: the page's numbers, short and deterministic.
fn rounded_point(p: &[f64; 3]) -> [f64; 3] {
    [round_to(p[0], 2), round_to(p[1], 2), round_to(p[2], 2)]
}

/// The page for the wires of a plan (numbered from 1, as the sheets and programs number them)
/// and their formed wires.
pub fn viewer_html(title: &str, wires: &[WirePlan], formed: &[FormedWire]) -> String {
    let data = KitData {
        title,
        wires: wires
            .iter()
            .zip(formed)
            .enumerate()
            .map(|(i, (w, f))| wire_data(i, w, f))
            .collect(),
    };
    let json = serde_json::to_string(&data).expect("kit data serialises");
    // `</` cannot end the script element early when written as `<\/`.
    let json = json.replace("</", "<\\/");
    let title = escape(title);
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{title} — wireart kit</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <header><h1>{title}</h1><p id=\"info\"></p></header>\n<main>\n\
         <canvas id=\"scene\" width=\"600\" height=\"560\"></canvas>\n<section>\n\
         <canvas id=\"formed\" width=\"420\" height=\"300\"></canvas>\n\
         <div><button id=\"play\">play</button> <input id=\"step\" type=\"range\" min=\"1\" \
         max=\"1\" value=\"1\" disabled> <span id=\"stepinfo\"></span></div>\n\
         <table id=\"bends\"></table>\n</section>\n</main>\n\
         <footer>drag to turn, wheel to zoom, click a wire</footer>\n\
         <script>const KIT = {json};</script>\n<script>{SCRIPT}</script>\n</body>\n</html>\n"
    )
}

fn wire_data(i: usize, w: &WirePlan, f: &FormedWire) -> WireData {
    WireData {
        name: format!("wire {}", i + 1),
        colour: colour(i),
        bends: w.bend_count(),
        cut_mm: round_to(w.cut_length_mm, 2),
        target: w.target_mm.iter().map(rounded_point).collect(),
        steps: w
            .steps
            .iter()
            .map(|s| {
                [
                    round_to(s.feed_mm, 2),
                    round_to(s.rotate_deg, 2),
                    round_to(s.bend_deg, 2),
                    round_to(s.commanded_bend_deg, 2),
                ]
            })
            .collect(),
        formed: f.points_mm.iter().map(rounded_point).collect(),
        formed_s: f.s_mm.iter().map(|&s| round_to(s, 2)).collect(),
        die_s: f.die_s_mm.iter().map(|&s| round_to(s, 2)).collect(),
    }
}

/// Text for HTML: `&`, `<`, `>` and `"` escaped.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const STYLE: &str = "body{font:14px sans-serif;margin:12px;color:#222}main{display:flex;gap:16px;\
flex-wrap:wrap}canvas{border:1px solid #ccc;background:#fff}#scene{cursor:grab}table{border-collapse:\
collapse;margin-top:8px}td,th{padding:2px 8px;text-align:right;border-bottom:1px solid #eee}\
tr.step{cursor:pointer}tr.now{background:#ffe9a8}h1{font-size:18px;margin:0}footer{color:#777;\
margin-top:8px}";

const SCRIPT: &str = include_str!("viewer.js");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::Step;

    #[test]
    fn the_page_is_self_contained_and_holds_every_wire() {
        let w = WirePlan::with_steps(vec![
            Step::uncompensated(10.0, 0.0, 90.0),
            Step::uncompensated(10.0, 0.0, 0.0),
        ]);
        let f = FormedWire {
            points_mm: vec![[0.0; 3], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0]],
            s_mm: vec![0.0, 10.0, 20.0],
            die_s_mm: vec![10.0, 20.0],
        };
        let html = viewer_html("cube </script> <3", &[w.clone(), w], &[f.clone(), f]);
        assert!(!html.contains("http://") && !html.contains("https://"));
        assert!(!html.contains("<script src"));
        // The title is escaped and a name cannot close the script element.
        assert!(html.contains("<h1>cube &lt;/script&gt; &lt;3</h1>"));
        assert_eq!(html.matches("</script>").count(), 2);
        let start = html.find("const KIT = ").unwrap() + "const KIT = ".len();
        let end = html[start..].find(";</script>").unwrap() + start;
        let kit: serde_json::Value = serde_json::from_str(&html[start..end]).unwrap();
        assert_eq!(kit["wires"].as_array().unwrap().len(), 2);
        assert_eq!(kit["wires"][1]["name"], "wire 2");
        assert_eq!(kit["title"], "cube </script> <3");
        assert_eq!(kit["wires"][0]["steps"][0][2], 90.0);
    }
}
