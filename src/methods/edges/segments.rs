//! Edge segments (Yeh et al. 2022, §4 end): the retained edges after region merging, joined into
//! chains. A chain ends at a junction (a vertex where the retained edges do not continue as one
//! line: degree ≠ 2) or at a critical point; a closed chain without either starts and ends at
//! its lowest-numbered vertex. The chains are the curves of the wire network.

use super::topo::EdgeTopo;

/// One chain of retained edges, as mesh vertex indices from one node to another.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Segment {
    /// Vertices in order; the first and last are nodes (equal for a closed chain).
    pub vertices: Vec<usize>,
}

/// Split the retained edges into segments. `node_flag` marks vertices that must be nodes
/// (critical points). Segments are ordered by their first node, then first edge.
pub fn segments(topo: &EdgeTopo, retained: &[bool], node_flag: &[bool]) -> Vec<Segment> {
    let nv = topo.vertex_component.len();
    let degree: Vec<usize> = (0..nv)
        .map(|v| {
            topo.vertex_edges(v)
                .iter()
                .filter(|&&e| retained[e as usize])
                .count()
        })
        .collect();
    let is_node = |v: usize| degree[v] > 0 && (degree[v] != 2 || node_flag[v]);
    let mut used = vec![false; topo.edges.len()];
    let mut out = Vec::new();
    let walk = |start: usize, first: usize, used: &mut Vec<bool>, stop: &dyn Fn(usize) -> bool| {
        let mut verts = vec![start];
        let (mut v, mut e) = (start, first);
        loop {
            used[e] = true;
            v = topo.other(e, v);
            verts.push(v);
            if stop(v) || v == start {
                break;
            }
            match topo
                .vertex_edges(v)
                .iter()
                .map(|&x| x as usize)
                .find(|&x| retained[x] && !used[x])
            {
                Some(x) => e = x,
                None => break,
            }
        }
        Segment { vertices: verts }
    };
    for v in 0..nv {
        if !is_node(v) {
            continue;
        }
        let mut es: Vec<usize> = topo.vertex_edges(v).iter().map(|&e| e as usize).collect();
        es.sort_unstable();
        for e in es {
            if retained[e] && !used[e] {
                out.push(walk(v, e, &mut used, &is_node));
            }
        }
    }
    // Closed chains with no node.
    for v in 0..nv {
        let mut es: Vec<usize> = topo.vertex_edges(v).iter().map(|&e| e as usize).collect();
        es.sort_unstable();
        for e in es {
            if retained[e] && !used[e] {
                out.push(walk(v, e, &mut used, &|_| false));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::edges::testmesh;

    #[test]
    fn grid_border_is_one_loop_or_split_at_nodes() {
        let m = testmesh::grid(3);
        let topo = EdgeTopo::new(&m).unwrap();
        let retained: Vec<bool> = (0..topo.edges.len())
            .map(|e| topo.is_boundary_edge(e))
            .collect();
        let none = vec![false; m.vertices.len()];
        let s = segments(&topo, &retained, &none);
        assert_eq!(s.len(), 1);
        assert_eq!(s[0].vertices.len(), 13);
        assert_eq!(s[0].vertices[0], s[0].vertices[12]);
        assert_eq!(s[0].vertices[0], 0);
        let mut two = none.clone();
        two[0] = true;
        two[15] = true;
        let s = segments(&topo, &retained, &two);
        assert_eq!(s.len(), 2);
        assert!(s.iter().all(|c| c.vertices.len() == 7));
    }
}
