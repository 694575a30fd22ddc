//! The network's JSON form (DESIGN.md "Wire network JSON"):
//! `{"version":1, "nodes":[[x,y,z],...], "curves":[{"a":i,"b":j,"points":[[x,y,z],...]}], "meta":{...}}`.

use super::{Curve, NetworkError, WireNetwork};
use crate::geom::Point3;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonCurve {
    a: usize,
    b: usize,
    points: Vec<[f64; 3]>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JsonNetwork {
    version: u32,
    nodes: Vec<[f64; 3]>,
    curves: Vec<JsonCurve>,
    #[serde(default)]
    meta: serde_json::Map<String, serde_json::Value>,
}

fn arr(p: &Point3) -> [f64; 3] {
    [p.x, p.y, p.z]
}

impl WireNetwork {
    /// The network as JSON text (stable format, see the module docs).
    pub fn to_json_string(&self) -> String {
        let j = JsonNetwork {
            version: 1,
            nodes: self.nodes.iter().map(arr).collect(),
            curves: self
                .curves
                .iter()
                .map(|c| JsonCurve {
                    a: c.a,
                    b: c.b,
                    points: c.points.iter().map(arr).collect(),
                })
                .collect(),
            meta: self.meta.clone(),
        };
        let mut s = serde_json::to_string_pretty(&j).expect("network serialises");
        s.push('\n');
        s
    }

    /// Parse the JSON form; `source_name` names the input in errors.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<WireNetwork, NetworkError> {
        let j: JsonNetwork = serde_json::from_str(text).map_err(|e| NetworkError::Json {
            path: PathBuf::from(source_name),
            msg: e.to_string(),
        })?;
        if j.version != 1 {
            return Err(NetworkError::Json {
                path: PathBuf::from(source_name),
                msg: format!("version {} is not supported (expected 1)", j.version),
            });
        }
        let p = |a: [f64; 3]| Point3::new(a[0], a[1], a[2]);
        let net = WireNetwork {
            nodes: j.nodes.into_iter().map(p).collect(),
            curves: j
                .curves
                .into_iter()
                .map(|c| Curve {
                    a: c.a,
                    b: c.b,
                    points: c.points.into_iter().map(p).collect(),
                })
                .collect(),
            meta: j.meta,
        };
        net.validate(source_name)?;
        Ok(net)
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::p;
    use super::*;

    #[test]
    fn json_round_trip_and_validation() {
        let mut net = WireNetwork::from_polylines(vec![
            vec![p(0., 0., 0.), p(1., 0., 0.)],
            vec![p(1., 0., 0.), p(1., 1., 0.), p(0., 0., 0.)],
        ]);
        net.meta.insert("method".into(), "test".into());
        let text = net.to_json_string();
        let back = WireNetwork::from_json_str(&text, "n.json").unwrap();
        assert_eq!(back, net);
        let bad = text.replace("\"a\": 0", "\"a\": 9");
        let e = WireNetwork::from_json_str(&bad, "n.json").unwrap_err();
        assert!(e.to_string().contains("refers to node 9"), "{e}");
        let e = WireNetwork::from_json_str("{\"version\":2,\"nodes\":[],\"curves\":[]}", "n.json")
            .unwrap_err();
        assert!(e.to_string().contains("version 2"), "{e}");
    }
}
