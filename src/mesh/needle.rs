//! Meshes that isotropic remeshing ([`crate::mesh::remesh`]) cannot bring to its target edge
//! length within its bound: a needle, or a stray vertex far from the rest of the model.
//!
//! The remesher aims at edges of length L = √(4·A / (√3·N)) (A: the input's area, N: the target
//! triangle count; equilateral triangles of side L tile A) and splits every edge longer than
//! h = 4/3·L at its midpoint, stopping at 8·N vertices. An edge of length ℓ needs about ℓ/h − 1
//! splits. Past ℓ/h = N/8, one edge alone puts an eighth of the model's vertex count on one
//! line, and the three or more edges of a stray vertex crowd thousands of slivers along it: the
//! remesh stops at its bound, and the later stages then take minutes on that (a cube with one
//! vertex moved to x = 10⁴ took 70 s in `generate`, a 2-core machine shared with builds). For a
//! bar of length ℓ and square section w, A ≈ 4ℓw, so h ≈ 4·√(ℓw/N) and ℓ/h ≈ ¼·√(ℓN/w): the
//! rule refuses aspect ratios ℓ/w past N/4 (1,250 at the default N = 5000; more triangles raise
//! it), beyond anything bent from wire, and accepts e.g. a bar a thousand times longer than wide.

use crate::geom::Point3;
use crate::mesh::Mesh;

/// An edge too long for remeshing to reach its target (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Needle {
    /// The edge's ends, in model units.
    pub from: Point3,
    /// The far end.
    pub to: Point3,
    /// Its length.
    pub length: f64,
    /// The remesher's target edge length L.
    pub target: f64,
}

/// The target edge length L = √(4·A / (√3·N)) for `triangles` = N triangles tiling `area`.
pub fn target_edge(area: f64, triangles: usize) -> f64 {
    let n = triangles.max(4) as f64;
    (4.0 * area / (3f64.sqrt() * n)).sqrt()
}

/// The longest edge of `work` if remeshing it to `triangles` triangles on a surface of
/// `area` cannot reach the target: longer than N/8 split lengths (N/8 · 4/3·L).
pub fn needle(work: &Mesh, area: f64, triangles: usize) -> Option<Needle> {
    let target = target_edge(area, triangles);
    let limit = triangles.max(4) as f64 / 8.0 * (4.0 / 3.0) * target;
    let longest = work
        .triangles
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .map(|(a, b)| (work.vertices[a], work.vertices[b]))
        .map(|(p, q)| (p, q, (q - p).norm()))
        .max_by(|x, y| x.2.total_cmp(&y.2))?;
    // A NaN target (no area) is the remesher's own case: it returns the mesh as it is.
    (target > 0.0 && longest.2 > limit).then_some(Needle {
        from: longest.0,
        to: longest.1,
        length: longest.2,
        target,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube with one corner moved to x = `far`.
    fn stray_cube(far: f64) -> Mesh {
        let mut m = Mesh::cuboid([-1.0; 3], [1.0; 3]);
        m.vertices[0].x = far;
        m
    }

    #[test]
    fn a_stray_vertex_far_out_is_a_needle_and_a_long_cylinder_is_not() {
        let far = stray_cube(1e9);
        let n = needle(&far, far.area(), 5000).expect("a needle");
        assert!(n.length > 1e8 && n.target > 0.0, "{n:?}");
        assert!(n.from.x == 1e9 || n.to.x == 1e9, "{n:?}");
        assert!(needle(&stray_cube(1.0), 24.0, 5000).is_none());
        // A box 1000 long and 1 wide: long, not a needle.
        let bar = Mesh::cuboid([0.0, 0.0, 0.0], [1000.0, 1.0, 1.0]);
        assert!(needle(&bar, bar.area(), 5000).is_none());
        // A box 10^4 long and 1 wide is one (aspect past N/4), and a cube with a corner at 10^4.
        let pin = Mesh::cuboid([0.0, 0.0, 0.0], [1e4, 1.0, 1.0]);
        assert!(needle(&stray_cube(1e4), stray_cube(1e4).area(), 5000).is_some());
        assert!(needle(&pin, pin.area(), 5000).is_some());
    }
}
