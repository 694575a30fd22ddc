//! Method `edges`: wire art from mesh edges (Yeh, Le, Hou, Lee, "Wire art from mesh edges",
//! 2022).
//!
//! Pipeline of [`generate`]:
//! 1. **Preprocessing** ([`prep`], `mesh::decimate`, `mesh::remesh`): repair the input (drop
//!    degenerate triangles, orient, split pinch vertices; refuse non-manifold edges), decimate
//!    large inputs by quadric error metrics, then remesh isotropically (Botsch & Kobbelt 2004)
//!    to about `triangles` triangles, keeping sharp features and boundaries, projecting onto the
//!    input. The remeshed vertices lie on the input surface, so the network is in the input's
//!    coordinates.
//! 2. **Critical points** ([`critical`], Zhou & Huang 2004) of the geodesic distance from a root.
//!    Critical points on a crease or a flat face are not tips and are dropped ([`crease`]).
//! 3. **Greedy region merging** ([`merge`], Eq. 1 and the four constraints), never across a
//!    crease (an edge whose dihedral angle exceeds `crease_angle_deg`, kept like a user edge);
//!    by default to [`DEFAULT_REGIONS`] regions and then on while merges are flat
//!    ([`merge::Stop::Flat`]), so a CAD part's flat faces are not cut.
//! 4. **Edge segments** ([`segments`]): retained edges as chains between junctions and critical
//!    points — the curves of the wire network.
//! 5. **Wire composition counts**: the Euler lower bound per component, recorded in the meta.
//! 6. **Smoothing** (`smooth`, Eq. 11–12) of every curve with its end nodes fixed.
//! 7. **User edges** ([`keep`]): polylines snapped to mesh edges that merging never removes.

// Index loops read more clearly than iterator chains in this numeric code.
#![allow(clippy::needless_range_loop)]

pub mod crease;
pub mod critical;
pub mod keep;
pub mod merge;
pub mod prep;
pub mod segments;
pub(crate) mod smooth;
#[cfg(test)]
pub(crate) mod testmesh;
pub mod topo;

use crate::geom::Point3;
use crate::mesh::decimate::decimate;
use crate::mesh::needle::needle;
use crate::mesh::remesh::{self, RemeshOptions, SurfaceIndex};
use crate::mesh::Mesh;
use crate::network::{Curve, WireNetwork};
use crate::progress::Progress;
use critical::CriticalKind;
use serde_json::json;
use std::time::Instant;

/// Errors of method `edges`: what is wrong with which input, and what to do.
#[derive(Debug, thiserror::Error)]
pub enum EdgesError {
    /// Nothing left to work on.
    #[error("{name}: the mesh has no usable triangles (none, or all degenerate)")]
    Empty {
        /// The input's name.
        name: String,
    },
    /// An edge remeshing cannot bring to its target length ([`crate::mesh::needle`]).
    #[error(
        "{name}: an edge {length:.4e} units long, from ({from}) to ({to}), is too long to remesh to edges of {target:.4e} (--triangles {triangles}): the model is a needle or has a stray vertex far from the rest; remove it, or run with --no-remesh"
    )]
    Needle {
        /// The input's name.
        name: String,
        /// The edge's ends, as `x, y, z`.
        from: String,
        /// The far end.
        to: String,
        /// Its length, model units.
        length: f64,
        /// The remesher's target edge length.
        target: f64,
        /// The target triangle count.
        triangles: usize,
    },
    /// A triangle index is out of range.
    #[error("{name}: a triangle refers to vertex {vertex} but the mesh has {vertices} vertices")]
    BadIndex {
        /// The input's name.
        name: String,
        /// The offending index.
        vertex: usize,
        /// Number of vertices.
        vertices: usize,
    },
    /// An edge with more than two triangles.
    #[error(
        "{name}: non-manifold edge between vertices {} and {} ({triangles} triangles share it); \
         repair the mesh (e.g. MeshLab: Cleaning > Repair non Manifold Edges) and try again",
        a + 1,
        b + 1
    )]
    NonManifoldEdge {
        /// The input's name.
        name: String,
        /// First vertex (0-based).
        a: usize,
        /// Second vertex (0-based).
        b: usize,
        /// Triangles on the edge.
        triangles: usize,
    },
    /// A component that cannot be oriented.
    #[error(
        "{name}: the surface is not orientable (triangle {} cannot be wound consistently with \
         its neighbours); method edges needs an orientable surface",
        triangle + 1
    )]
    NonOrientable {
        /// The input's name.
        name: String,
        /// A triangle where the conflict shows (0-based).
        triangle: usize,
    },
    /// A keep-edges point is far from the mesh.
    #[error(
        "{name}: polyline {polyline} point {point} is {distance:.4} from the nearest mesh vertex, \
         beyond the snapping tolerance {tolerance:.4}: the keep-edges file does not touch the \
         mesh (is it in the model's coordinates?)"
    )]
    KeepEdgesOffMesh {
        /// The keep-edges file.
        name: String,
        /// Polyline number (1-based).
        polyline: usize,
        /// Point number (1-based).
        point: usize,
        /// Its distance to the nearest vertex.
        distance: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// A keep-edges polyline spans two mesh components.
    #[error(
        "{name}: polyline {polyline} jumps between separate parts of the mesh after point \
         {point}; split it into one polyline per part"
    )]
    KeepEdgesDisconnected {
        /// The keep-edges file.
        name: String,
        /// Polyline number (1-based).
        polyline: usize,
        /// Point number (1-based) before the jump.
        point: usize,
    },
    /// An option out of range.
    #[error("invalid option --{option}: {msg}")]
    InvalidOption {
        /// The option.
        option: &'static str,
        /// What is wrong.
        msg: String,
    },
}

/// Options of method `edges`.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgesOptions {
    /// Stop merging at this many regions (0: only when no pair may merge); `None`: at
    /// [`DEFAULT_REGIONS`] and then on while merges are flat (see [`merge::Stop::Flat`]).
    pub regions: Option<usize>,
    /// Dihedral angle (degrees) above which an edge of the working mesh is a crease: merging
    /// never crosses it, so it is a curve of the network (180: no creases).
    pub crease_angle_deg: f64,
    /// Target triangle count of the remeshed model.
    pub triangles: usize,
    /// Remesh (and decimate large inputs) first.
    pub remesh: bool,
    /// Remeshing iterations.
    pub remesh_iterations: usize,
    /// Dihedral angle (degrees) above which an edge is a sharp feature kept by remeshing.
    pub feature_angle_deg: f64,
    /// Persistence threshold of critical points, as a fraction of the function's range.
    pub persistence: f64,
    /// α of Eq. (11).
    pub alpha: f64,
    /// Smoothing iterations t (0: no smoothing).
    pub smooth_iterations: usize,
    /// Relative-change tolerance s of the smoothing loop.
    pub smooth_tolerance: f64,
    /// Project smoothed curves back onto the input surface.
    pub project_smoothed: bool,
    /// User polylines to keep, in model coordinates.
    pub keep_edges: Vec<Vec<Point3>>,
    /// Name of the keep-edges file, for messages.
    pub keep_edges_name: String,
    /// Name of the model, for messages.
    pub model_name: String,
}

impl Default for EdgesOptions {
    fn default() -> Self {
        EdgesOptions {
            regions: None,
            crease_angle_deg: 30.0,
            triangles: 5000,
            remesh: true,
            remesh_iterations: 5,
            feature_angle_deg: 40.0,
            persistence: 0.05,
            alpha: 1.0,
            smooth_iterations: 3,
            smooth_tolerance: 0.5,
            project_smoothed: false,
            keep_edges: Vec::new(),
            keep_edges_name: String::new(),
            model_name: "model".into(),
        }
    }
}

/// The region count of the default stop rule: the paper's figures show some tens of regions,
/// and on curved surfaces fewer regions lose silhouette (measured in the README).
pub const DEFAULT_REGIONS: usize = 40;

/// The Eq. (1) cost of a flat merge, 2·sin(θ/2) for θ = [`crease::FLAT_DEG`]: the distance
/// between two unit normals that far apart.
pub fn flat_cost() -> f64 {
    2.0 * (crease::FLAT_DEG.to_radians() / 2.0).sin()
}

/// Figures of one run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EdgesStats {
    /// Triangles of the input.
    pub input_triangles: usize,
    /// What input repair changed.
    pub repair: prep::RepairReport,
    /// Triangles after decimation (equal to the input when not decimated).
    pub decimated_triangles: usize,
    /// Triangles of the mesh the method ran on.
    pub remeshed_triangles: usize,
    /// Largest sampled distance from the remeshed surface to the input (model units).
    pub distance_max: f64,
    /// Mean sampled distance from the remeshed surface to the input.
    pub distance_mean: f64,
    /// Bounding-box diagonal of the input.
    pub diagonal: f64,
    /// Mesh components.
    pub components: usize,
    /// Critical points before the persistence filter.
    pub critical_raw: usize,
    /// Kept maxima, minima, saddles.
    pub critical: [usize; 3],
    /// Kept critical points dropped as not tips (on a crease or a flat face).
    pub not_tips: usize,
    /// Crease edges of the working mesh.
    pub crease_edges: usize,
    /// Regions after merging.
    pub regions: usize,
    /// Merge evaluations refused by constraints 1–4 and for an empty boundary.
    pub refused: [usize; 5],
    /// Curves of the network.
    pub segments: usize,
    /// Nodes of the network.
    pub nodes: usize,
    /// Wires by the Euler bound (per component max(1, odd nodes / 2)).
    pub wires_euler: usize,
    /// Edges kept for the user.
    pub user_edges: usize,
    /// Largest distance from a smoothed curve point to the input surface.
    pub smoothed_distance_max: f64,
    /// Seconds per stage, in order.
    pub times: Vec<(&'static str, f64)>,
}

/// A generated network with its figures.
#[derive(Debug, Clone)]
pub struct EdgesResult {
    /// The wire network in the input's coordinates.
    pub network: WireNetwork,
    /// Figures of the run.
    pub stats: EdgesStats,
}

fn check_options(o: &EdgesOptions) -> Result<(), EdgesError> {
    let bad = |option, msg: &str| {
        Err(EdgesError::InvalidOption {
            option,
            msg: msg.into(),
        })
    };
    if o.remesh && !(100..=2_000_000).contains(&o.triangles) {
        return bad("triangles", "use a target between 100 and 2000000");
    }
    if !(o.alpha.is_finite() && o.alpha > 0.0) {
        return bad("alpha", "must be a positive number");
    }
    if !(0.0..=1.0).contains(&o.persistence) {
        return bad("persistence", "must be a fraction between 0 and 1");
    }
    if !(0.0..180.0).contains(&o.feature_angle_deg) {
        return bad("feature-angle", "must be between 0 and 180 degrees");
    }
    if !(o.crease_angle_deg > 0.0 && o.crease_angle_deg <= 180.0) {
        return bad(
            "crease-angle",
            "must be above 0 and at most 180 degrees (180: no creases)",
        );
    }
    Ok(())
}

/// Run method `edges` on `mesh` (see the module docs).
pub fn generate(
    mesh: &Mesh,
    opts: &EdgesOptions,
    progress: &dyn Progress,
) -> Result<EdgesResult, EdgesError> {
    check_options(opts)?;
    let mut stats = EdgesStats {
        input_triangles: mesh.triangles.len(),
        ..Default::default()
    };
    let mut watch = Stopwatch {
        clock: Instant::now(),
    };
    // Step 1: repair, decimate, remesh.
    let (index, work) = prepare_surface(mesh, opts, progress, &mut stats, &mut watch)?;
    let topo = topo::EdgeTopo::new(&work).map_err(|e| EdgesError::NonManifoldEdge {
        name: opts.model_name.clone(),
        a: e.edge[0],
        b: e.edge[1],
        triangles: e.triangles,
    })?;
    stats.components = topo.components;
    // Step 2: critical points, without those that are not tips; the creases.
    let cp = critical::critical_points(&work, &topo, opts.persistence);
    let dihedral = crease::dihedral_angles(&work, &topo);
    let creases = crease::crease_edges(&work, &topo, &dihedral, opts.crease_angle_deg);
    stats.crease_edges = creases.iter().filter(|&&c| c).count();
    let crit = crease::tip_mask(&topo, &cp.mask(work.vertices.len()), &creases, &dihedral);
    stats.not_tips = cp.points.len() - crit.iter().filter(|&&c| c).count();
    stats.critical_raw = cp.raw_count;
    stats.critical = [
        cp.count(CriticalKind::Maximum),
        cp.count(CriticalKind::Minimum),
        cp.count(CriticalKind::Saddle),
    ];
    watch.lap(&mut stats, "critical");
    // Step 7 (needed by 3): user edges.
    let user = user_edges(&work, &topo, opts, stats.diagonal)?;
    stats.user_edges = user.iter().filter(|&&u| u).count();
    // Step 3: region merging, never across a user edge or a crease.
    let kept: Vec<bool> = user.iter().zip(&creases).map(|(&u, &c)| u || c).collect();
    let stop = match opts.regions {
        Some(n) => merge::Stop::Regions(n),
        None => merge::Stop::Flat {
            regions: DEFAULT_REGIONS,
            flat_cost: flat_cost(),
        },
    };
    let regions = merge::merge_regions(&work, &topo, &crit, &kept, stop, progress);
    stats.regions = regions.count;
    stats.refused = regions.refused;
    watch.lap(&mut stats, "merge");
    // Step 4: segments -> network.
    let segs = segments::segments(&topo, &regions.retained, &crit);
    let mut net = segments_network(&segs, &work);
    watch.lap(&mut stats, "segments");
    // Step 6: smoothing with the nodes fixed.
    if opts.smooth_iterations > 0 {
        smooth_curves(&mut net, opts, &index, &mut stats);
        watch.lap(&mut stats, "smooth");
    }
    // Step 5: composition counts.
    stats.segments = net.curves.len();
    stats.nodes = net.nodes.len();
    stats.wires_euler = net.euler_bounds().iter().sum();
    write_meta(&mut net.meta, &stats, opts);
    Ok(EdgesResult {
        network: net,
        stats,
    })
}

/// Wall-clock time of each stage, into [`EdgesStats::times`].
struct Stopwatch {
    clock: Instant,
}

impl Stopwatch {
    /// Record the time since the last lap as stage `name`.
    fn lap(&mut self, stats: &mut EdgesStats, name: &'static str) {
        stats.times.push((name, self.clock.elapsed().as_secs_f64()));
        self.clock = Instant::now();
    }
}

/// Step 1: repair, then (with `remesh`) decimate and remesh onto the repaired input. Returns
/// the repaired input's surface index and the working mesh.
fn prepare_surface(
    mesh: &Mesh,
    opts: &EdgesOptions,
    progress: &dyn Progress,
    stats: &mut EdgesStats,
    watch: &mut Stopwatch,
) -> Result<(SurfaceIndex, Mesh), EdgesError> {
    let (clean, rep) = prep::repair(mesh, &opts.model_name)?;
    stats.repair = rep;
    stats.diagonal = clean.bbox().map_or(0.0, |b| b.diagonal());
    let index = SurfaceIndex::with_features(&clean, opts.feature_angle_deg);
    watch.lap(stats, "repair");
    let mut work = clean.clone();
    stats.decimated_triangles = work.triangles.len();
    if opts.remesh {
        if work.triangles.len() > opts.triangles * 3 / 2 {
            work = decimate(&work, opts.triangles, progress);
            stats.decimated_triangles = work.triangles.len();
            watch.lap(stats, "decimate");
        }
        if let Some(n) = needle(&work, clean.area(), opts.triangles) {
            return Err(EdgesError::Needle {
                name: opts.model_name.clone(),
                from: point_text(&n.from),
                to: point_text(&n.to),
                length: n.length,
                target: n.target,
                triangles: opts.triangles,
            });
        }
        let ro = RemeshOptions {
            target_triangles: opts.triangles,
            iterations: opts.remesh_iterations,
            feature_angle_deg: opts.feature_angle_deg,
        };
        work = remesh::remesh(&work, &clean, &index, &ro, progress);
        work = prep::repair(&work, &opts.model_name)?.0;
        let (dmax, dmean) = remesh::distance_to(&work, &index);
        stats.distance_max = dmax;
        stats.distance_mean = dmean;
        watch.lap(stats, "remesh");
    }
    stats.remeshed_triangles = work.triangles.len();
    Ok((index, work))
}

/// `p` as `x, y, z`, each in its shortest form.
fn point_text(p: &Point3) -> String {
    let c = crate::geom::compact;
    format!("{}, {}, {}", c(p.x), c(p.y), c(p.z))
}

/// Step 7: the user's keep-edges snapped onto `work`'s edges, within twice the mean edge
/// length (at least 1% of the model's `diagonal`); a flag per edge.
fn user_edges(
    work: &Mesh,
    topo: &topo::EdgeTopo,
    opts: &EdgesOptions,
    diagonal: f64,
) -> Result<Vec<bool>, EdgesError> {
    if opts.keep_edges.is_empty() {
        return Ok(vec![false; topo.edges.len()]);
    }
    let mean_edge = topo
        .edges
        .iter()
        .map(|&[a, b]| (work.vertices[a as usize] - work.vertices[b as usize]).norm())
        .sum::<f64>()
        / topo.edges.len().max(1) as f64;
    let tol = (2.0 * mean_edge).max(0.01 * diagonal);
    keep::snap_keep_edges(work, topo, &opts.keep_edges, tol, &opts.keep_edges_name)
}

/// Step 4: the network of the edge segments: a node at each segment end (in order of first
/// use), a curve per segment.
fn segments_network(segs: &[segments::Segment], work: &Mesh) -> WireNetwork {
    let mut node_of = vec![usize::MAX; work.vertices.len()];
    let mut net = WireNetwork::new();
    for s in segs {
        let ends = [s.vertices[0], *s.vertices.last().unwrap_or(&s.vertices[0])];
        let [a, b] = ends.map(|v| {
            if node_of[v] == usize::MAX {
                node_of[v] = net.nodes.len();
                net.nodes.push(work.vertices[v]);
            }
            node_of[v]
        });
        net.curves.push(Curve {
            a,
            b,
            points: s.vertices.iter().map(|&v| work.vertices[v]).collect(),
        });
    }
    net
}

/// Step 6: smooth every curve with its end nodes fixed, optionally projecting the inner
/// points back onto the input; records the largest distance from the input.
fn smooth_curves(
    net: &mut WireNetwork,
    opts: &EdgesOptions,
    index: &SurfaceIndex,
    stats: &mut EdgesStats,
) {
    let params = smooth::SmoothParams {
        alpha: opts.alpha,
        tolerance: opts.smooth_tolerance,
        iterations: opts.smooth_iterations,
    };
    for c in &mut net.curves {
        let m = c.points.len();
        if m < 3 {
            continue;
        }
        let mut fixed = vec![false; m];
        fixed[0] = true;
        fixed[m - 1] = true;
        let (mut pts, _) = smooth::smooth_polyline(&c.points, &fixed, &params);
        if opts.project_smoothed {
            for p in pts.iter_mut().take(m - 1).skip(1) {
                *p = index.closest(p).0;
            }
        }
        for p in &pts {
            stats.smoothed_distance_max = stats.smoothed_distance_max.max(index.closest(p).1);
        }
        c.points = pts;
    }
}

/// The network's metadata: method, counts and options.
fn write_meta(
    m: &mut serde_json::Map<String, serde_json::Value>,
    stats: &EdgesStats,
    opts: &EdgesOptions,
) {
    m.insert("method".into(), json!("edges"));
    m.insert("input_triangles".into(), json!(stats.input_triangles));
    m.insert("remeshed_triangles".into(), json!(stats.remeshed_triangles));
    m.insert("components".into(), json!(stats.components));
    m.insert(
        "critical_points".into(),
        json!({"maxima": stats.critical[0], "minima": stats.critical[1], "saddles": stats.critical[2]}),
    );
    m.insert("regions".into(), json!(stats.regions));
    m.insert("segments".into(), json!(stats.segments));
    m.insert("wires_euler".into(), json!(stats.wires_euler));
    m.insert(
        "options".into(),
        json!({
            "regions": opts.regions.map_or(json!("auto"), |n| json!(n)),
            "crease_angle_deg": opts.crease_angle_deg, "crease_edges": stats.crease_edges,
            "triangles": opts.triangles, "remesh": opts.remesh,
            "persistence": opts.persistence, "alpha": opts.alpha,
            "smooth_iterations": opts.smooth_iterations, "feature_angle_deg": opts.feature_angle_deg,
            "user_edges": stats.user_edges,
        }),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::NoProgress;

    /// Distance from `p` to the segment from `a` to `b`.
    fn to_segment(p: &Point3, a: &Point3, b: &Point3) -> f64 {
        let ab = b - a;
        let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
        (p - (a + ab * t)).norm()
    }

    #[test]
    fn house_creases_are_its_wires_with_the_defaults() {
        let mesh = testmesh::house(4);
        let opts = EdgesOptions {
            triangles: 1500,
            ..Default::default()
        };
        let r = generate(&mesh, &opts, &NoProgress).unwrap();
        // 7 faces, 15 creases between 10 corners: one straight curve per crease.
        assert_eq!(r.stats.regions, 7);
        assert_eq!(r.network.nodes.len(), 10);
        assert_eq!(r.network.curves.len(), 15);
        let mut lengths = Vec::new();
        for c in &r.network.curves {
            let (a, b) = (c.points[0], *c.points.last().unwrap());
            for p in &c.points {
                assert!(to_segment(p, &a, &b) < 1e-6, "{p} off {a} -> {b}");
            }
            lengths.push((a - b).norm());
        }
        // Four rakes √(1 + 0.25); ridge, eaves, wall corners and bottom edges 2.
        lengths.sort_by(f64::total_cmp);
        let want = [[1.25f64.sqrt(); 4].as_slice(), &[2.0; 11]].concat();
        assert_eq!(lengths.len(), want.len());
        for (got, want) in lengths.iter().zip(&want) {
            assert!((got - want).abs() < 1e-6, "{lengths:?}");
        }
        // Turning creases off and asking for 40 regions cuts the faces again.
        let off = EdgesOptions {
            crease_angle_deg: 180.0,
            regions: Some(40),
            ..opts
        };
        let r = generate(&mesh, &off, &NoProgress).unwrap();
        assert_eq!(r.stats.regions, 40);
        assert!(r.network.curves.len() > 15);
    }
}
