//! Mesh loading: Wavefront OBJ (parsed by `tobj`) and STL (binary and ASCII), then cleaning.
//!
//! Sources followed:
//! * Wavefront OBJ, "Object Files (.obj)", Advanced Visualizer manual, appendix B1:
//!   `v x y z [w]` vertices, `f v1[/vt1[/vn1]] v2 ...` faces with 1-based indices, a negative
//!   index `-k` meaning the k-th most recent vertex (`n_so_far + 1 - k` in 1-based terms).
//! * 3D Systems, "StereoLithography Interface Specification" (1988), STL: binary = an 80-byte
//!   header, a little-endian `u32` triangle count `n`, then `n` records of 50 bytes (normal and
//!   three corners as `f32` little-endian, a `u16` attribute), so a valid file has exactly
//!   `84 + 50 n` bytes; ASCII = `solid` / `facet normal` / `outer loop` / 3 × `vertex x y z` /
//!   `endloop` / `endfacet` / `endsolid`.
//!
//! Steps:
//! 1. Read the bytes; choose the format from the file name's extension.
//! 2. OBJ: one pre-scan of the text keeps only `v` and `f` lines (so `o`/`g`/`usemtl` do not
//!    split the mesh into models, and `l` polylines, which tobj would read as faces, are left
//!    out), counts what it saw and checks every face index against the vertex count, so an
//!    out-of-range index is reported with its line number. tobj then parses positions and
//!    triangulates polygons (a fan from the first corner). When tobj fails, a second scan finds
//!    the offending line. tobj numbers vertices in order of first use; they are put back in
//!    file order (checked against the pre-scan's own fan triangulation, corner by corner).
//! 3. STL: binary when the size is exactly `84 + 50 n`; ASCII when the text starts with `solid`
//!    and has a `facet`. Triangle corners are welded by exact position (`-0.0` equals `0.0`).
//! 4. Validate: every used coordinate finite.
//! 5. Clean: drop degenerate triangles (a repeated index, or zero area, i.e. the cross product
//!    `(b - a) × (c - a)` is exactly the zero vector), drop repeated triangles (same three
//!    vertices in any order; the first one is kept), then drop vertices no triangle uses.
//!    Each is counted in [`Loaded`].

use super::Mesh;
use crate::geom::{is_finite, Point3};
use std::collections::HashMap;
use std::path::Path;

/// Errors loading a mesh. Every message starts with the file name.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file does not exist.
    #[error("{file}: no such file; check the path")]
    NotFound {
        /// The file.
        file: String,
    },
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The extension is not one we read.
    #[error("{file}: unknown mesh format `{ext}`; use an .obj or .stl file")]
    UnknownFormat {
        /// The file.
        file: String,
        /// The extension found (empty when there is none).
        ext: String,
    },
    /// The file holds no geometry at all.
    #[error("{file}: empty mesh: {what}")]
    Empty {
        /// The file.
        file: String,
        /// What was (not) found.
        what: String,
    },
    /// The file is readable but is not a triangle mesh.
    #[error("{file}: not a mesh: {why}")]
    NotAMesh {
        /// The file.
        file: String,
        /// Why, and what to do.
        why: String,
    },
    /// A line of a text file is malformed.
    #[error("{file}:{line}: {msg}")]
    Parse {
        /// The file.
        file: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        msg: String,
    },
    /// A face refers to a vertex that does not exist.
    #[error(
        "{file}:{line}: face index {index} is out of range: the file has {count} vertices \
         (OBJ indices run from 1 to the vertex count, or -1 back)"
    )]
    IndexOutOfRange {
        /// The file.
        file: String,
        /// 1-based line number of the face.
        line: usize,
        /// The index as written.
        index: i64,
        /// Number of vertices available to that face.
        count: usize,
    },
    /// A coordinate on a text line is NaN or infinite.
    #[error("{file}:{line}: coordinate is not finite (NaN or infinity); fix or remove the vertex")]
    NonFiniteLine {
        /// The file.
        file: String,
        /// 1-based line number.
        line: usize,
    },
    /// A corner of a binary STL triangle is NaN or infinite.
    #[error("{file}: triangle {triangle} (0-based) has a coordinate that is not finite (NaN or infinity)")]
    NonFiniteTriangle {
        /// The file.
        file: String,
        /// 0-based triangle index.
        triangle: usize,
    },
    /// A binary STL's size does not match its triangle count.
    #[error(
        "{file}: truncated binary STL or wrong triangle count: the header says {count} triangles \
         ({expected} bytes) but the file has {actual} bytes"
    )]
    StlSize {
        /// The file.
        file: String,
        /// Triangle count from the header.
        count: u32,
        /// Bytes that count needs.
        expected: u64,
        /// Bytes in the file.
        actual: u64,
    },
    /// tobj rejected the file and the diagnostic scan found no single bad line.
    #[error("{file}: malformed OBJ: {msg}")]
    Obj {
        /// The file.
        file: String,
        /// tobj's error.
        msg: String,
    },
}

/// The mesh file formats we read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ.
    Obj,
    /// STL, binary or ASCII (detected from the content).
    Stl,
}

impl MeshFormat {
    /// The format named by a file's extension (case-insensitive), if any.
    pub fn from_path(path: &Path) -> Option<MeshFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Some(MeshFormat::Obj),
            "stl" => Some(MeshFormat::Stl),
            _ => None,
        }
    }

    /// Lower-case name, as `info` prints it.
    pub fn name(self) -> &'static str {
        match self {
            MeshFormat::Obj => "obj",
            MeshFormat::Stl => "stl",
        }
    }
}

/// A loaded and cleaned mesh, with counts of what cleaning removed.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    /// The cleaned mesh: no degenerate or repeated triangles, every vertex used. Vertices keep
    /// the file's order (OBJ: `v` lines; STL: first appearance) with unused ones left out, so
    /// for a clean OBJ vertex `i` is the file's vertex `i + 1`.
    pub mesh: Mesh,
    /// The file's format.
    pub format: MeshFormat,
    /// Triangles read (after triangulating polygons), before cleaning.
    pub triangles_read: usize,
    /// Triangles dropped for a repeated index or zero area.
    pub degenerate_dropped: usize,
    /// Triangles dropped because an earlier one has the same three vertices.
    pub duplicate_faces_dropped: usize,
    /// Vertices in the file that no kept triangle uses (dropped).
    pub unreferenced_vertices: usize,
    /// STL only: triangle corners merged into an earlier vertex at the same position.
    pub welded_corners: usize,
}

/// Load a mesh file (`.obj` or `.stl`, by extension).
pub fn load(path: &Path) -> Result<Loaded, MeshError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            MeshError::NotFound { file: file.clone() }
        } else {
            MeshError::Io {
                file: file.clone(),
                source,
            }
        }
    })?;
    let format = MeshFormat::from_path(path).ok_or_else(|| MeshError::UnknownFormat {
        file: file.clone(),
        ext: path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default(),
    })?;
    load_bytes(&bytes, &file, format)
}

/// Load a mesh from bytes; `name` stands for the file in error messages.
pub fn load_bytes(bytes: &[u8], name: &str, format: MeshFormat) -> Result<Loaded, MeshError> {
    let raw = match format {
        MeshFormat::Obj => parse_obj(bytes, name)?,
        MeshFormat::Stl => parse_stl(bytes, name)?,
    };
    let triangles_read = raw.triangles.len();
    let cleaned = clean(raw.vertices, raw.triangles);
    if cleaned.mesh.triangles.is_empty() {
        return Err(MeshError::NotAMesh {
            file: name.to_string(),
            why: format!(
                "all {triangles_read} faces are degenerate (repeated vertex or zero area)"
            ),
        });
    }
    Ok(Loaded {
        mesh: cleaned.mesh,
        format,
        triangles_read,
        degenerate_dropped: cleaned.degenerate,
        duplicate_faces_dropped: cleaned.duplicates,
        unreferenced_vertices: cleaned.unreferenced,
        welded_corners: raw.welded,
    })
}

/// Parsed but not yet cleaned geometry.
struct Raw {
    vertices: Vec<Point3>,
    triangles: Vec<[usize; 3]>,
    /// STL corners welded onto an earlier vertex.
    welded: usize,
}

// ---------------------------------------------------------------------------------------------
// OBJ
// ---------------------------------------------------------------------------------------------

/// What the pre-scan of an OBJ file found.
struct ObjScan {
    /// The `v` and `f` lines only, in order, for tobj.
    filtered: String,
    /// Number of `v` lines.
    vertices: usize,
    /// Number of `f` lines.
    faces: usize,
    /// Number of `l` lines.
    polylines: usize,
    /// First line with a keyword that is not OBJ geometry, and the keyword.
    first_unknown: Option<(usize, String)>,
    /// Corners of the fan-triangulated faces as 0-based file vertex indices, 3 a triangle.
    corners: Vec<usize>,
}

/// Keywords of OBJ lines that carry no triangle geometry; the pre-scan skips them.
const OBJ_SKIPPED: &[&str] = &[
    "vt",
    "vn",
    "vp",
    "p",
    "o",
    "g",
    "s",
    "mg",
    "usemtl",
    "mtllib",
    "usemap",
    "maplib",
    "cstype",
    "deg",
    "bmat",
    "step",
    "curv",
    "curv2",
    "surf",
    "parm",
    "trim",
    "hole",
    "scrv",
    "sp",
    "end",
    "con",
    "lod",
    "bevel",
    "c_interp",
    "d_interp",
    "shadow_obj",
    "trace_obj",
    "ctech",
    "stech",
];

/// The pre-scan (step 2): filter, count, and check face indices with their lines.
fn scan_obj(text: &str, name: &str) -> Result<ObjScan, MeshError> {
    let mut scan = ObjScan {
        filtered: String::with_capacity(text.len()),
        vertices: 0,
        faces: 0,
        polylines: 0,
        first_unknown: None,
        corners: Vec::new(),
    };
    let mut face: Vec<usize> = Vec::new();
    // Faces with a positive index beyond the vertices seen so far (a forward reference, legal
    // in tobj); checked against the final count at the end: (line, largest index).
    let mut forward: Vec<(usize, i64)> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let lineno = i + 1;
        // A `#` starts a comment, also after data.
        let line = line.split('#').next().unwrap_or("");
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        match key {
            "v" => {
                scan.vertices += 1;
                scan.filtered.push_str(line);
                scan.filtered.push('\n');
            }
            "f" => {
                scan.faces += 1;
                let mut largest = 0i64;
                face.clear();
                for w in words {
                    let v = w.split('/').next().unwrap_or("");
                    let index: i64 = v.parse().map_err(|_| MeshError::Parse {
                        file: name.to_string(),
                        line: lineno,
                        msg: format!("bad face vertex `{w}`: expected an integer index"),
                    })?;
                    let out_of_range = |count: usize| MeshError::IndexOutOfRange {
                        file: name.to_string(),
                        line: lineno,
                        index,
                        count,
                    };
                    if index == 0 {
                        return Err(out_of_range(scan.vertices));
                    }
                    // Relative index -k names vertex n_so_far + 1 - k (1-based).
                    if index < 0 && index.unsigned_abs() as usize > scan.vertices {
                        return Err(out_of_range(scan.vertices));
                    }
                    largest = largest.max(index);
                    face.push(if index > 0 {
                        index as usize - 1
                    } else {
                        scan.vertices - index.unsigned_abs() as usize
                    });
                }
                let corners = face.len();
                if corners < 3 {
                    return Err(MeshError::Parse {
                        file: name.to_string(),
                        line: lineno,
                        msg: format!(
                            "a face needs at least 3 vertices, this one has {corners} \
                             (truncated file?)"
                        ),
                    });
                }
                if largest > scan.vertices as i64 {
                    forward.push((lineno, largest));
                }
                // Fan from the first corner, as tobj triangulates.
                for k in 1..corners - 1 {
                    scan.corners.extend([face[0], face[k], face[k + 1]]);
                }
                scan.filtered.push_str(line);
                scan.filtered.push('\n');
            }
            "l" => scan.polylines += 1,
            k if OBJ_SKIPPED.contains(&k) => {}
            k => {
                if scan.first_unknown.is_none() {
                    scan.first_unknown = Some((lineno, k.chars().take(20).collect()));
                }
            }
        }
    }
    if let Some(&(line, index)) = forward.iter().find(|(_, ix)| *ix > scan.vertices as i64) {
        return Err(MeshError::IndexOutOfRange {
            file: name.to_string(),
            line,
            index,
            count: scan.vertices,
        });
    }
    Ok(scan)
}

/// Find the first `v` line that does not parse as 3 (or 4, or 6) numbers, or whose
/// coordinates are not finite; used to locate what tobj or the finiteness check rejected.
fn find_bad_obj_vertex(text: &str, name: &str) -> Option<MeshError> {
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("");
        let mut words = line.split_whitespace();
        if words.next() != Some("v") {
            continue;
        }
        let nums: Result<Vec<f64>, _> = words.map(str::parse::<f64>).collect();
        let bad = |msg: &str| MeshError::Parse {
            file: name.to_string(),
            line: i + 1,
            msg: msg.to_string(),
        };
        match nums {
            Err(_) => return Some(bad("vertex coordinates are not all numbers")),
            Ok(n) if !matches!(n.len(), 3 | 4 | 6) => {
                return Some(bad(&format!(
                    "a vertex needs x y z (optionally w, or r g b), found {} numbers \
                     (truncated file?)",
                    n.len()
                )))
            }
            Ok(n) if n.len() == 4 && n[3] == 0.0 => {
                return Some(bad("vertex weight w is 0"));
            }
            Ok(n) => {
                let w = if n.len() == 4 { n[3] } else { 1.0 };
                if n[..3].iter().any(|x| !(x / w).is_finite()) {
                    return Some(MeshError::NonFiniteLine {
                        file: name.to_string(),
                        line: i + 1,
                    });
                }
            }
        }
    }
    None
}

/// Parse an OBJ file (steps 2 and 4).
fn parse_obj(bytes: &[u8], name: &str) -> Result<Raw, MeshError> {
    // Invalid UTF-8 (say, Latin-1 in a comment) only matters on `v`/`f` lines, which are
    // ASCII; binary data ends up as a file with no `v` or `f` lines.
    let text = String::from_utf8_lossy(bytes);
    let text = text.as_ref();
    let scan = scan_obj(text, name)?;
    if scan.faces == 0 {
        let (what, empty) = if scan.polylines > 0 {
            (
                format!(
                    "no faces, only {} `l` polylines (a wire network? read it with `wireart paths`)",
                    scan.polylines
                ),
                false,
            )
        } else if scan.vertices > 0 {
            (
                format!("{} vertices but no faces (a point cloud?)", scan.vertices),
                false,
            )
        } else if let Some((line, key)) = &scan.first_unknown {
            let hint = if key == "solid" {
                " (an STL file? give it the .stl extension)"
            } else {
                ""
            };
            (
                format!("no `v` or `f` lines; line {line} starts with `{key}`{hint}"),
                false,
            )
        } else {
            ("no vertices or faces".to_string(), true)
        };
        return Err(if empty {
            MeshError::Empty {
                file: name.to_string(),
                what,
            }
        } else {
            MeshError::NotAMesh {
                file: name.to_string(),
                why: what,
            }
        });
    }
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _) = tobj::load_obj_buf(&mut scan.filtered.as_bytes(), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| {
        find_bad_obj_vertex(text, name).unwrap_or_else(|| MeshError::Obj {
            file: name.to_string(),
            msg: e.to_string(),
        })
    })?;
    // The filtered text has no `o`/`g`/`usemtl` lines, so there is one model; merge any others.
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for m in &models {
        let base = positions.len();
        positions.extend(
            m.mesh
                .positions
                .chunks_exact(3)
                .map(|p| Point3::new(p[0], p[1], p[2])),
        );
        indices.extend(m.mesh.indices.iter().map(|&i| base + i as usize));
    }
    if !positions.iter().all(is_finite) {
        return Err(
            find_bad_obj_vertex(text, name).unwrap_or_else(|| MeshError::NotAMesh {
                file: name.to_string(),
                why: "a vertex coordinate is not finite".to_string(),
            }),
        );
    }
    // tobj renumbers vertices in order of first use. Put them back at their file indices,
    // after checking that tobj's triangles are the pre-scan's up to a consistent renaming.
    let file_index = file_indices(&indices, &scan.corners, positions.len(), scan.vertices)
        .ok_or_else(|| MeshError::Obj {
            file: name.to_string(),
            msg: "tobj's faces disagree with the file's face lines".to_string(),
        })?;
    // Vertices no face uses keep a placeholder; cleaning drops and counts them.
    let mut vertices = vec![Point3::origin(); scan.vertices];
    for (k, p) in positions.into_iter().enumerate() {
        vertices[file_index[k]] = p;
    }
    let triangles = scan
        .corners
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    Ok(Raw {
        vertices,
        triangles,
        welded: 0,
    })
}

/// For each tobj vertex, its file vertex index: `None` unless tobj's corner list maps onto the
/// pre-scan's by one consistent renaming.
fn file_indices(
    tobj: &[usize],
    scanned: &[usize],
    n_tobj: usize,
    n_file: usize,
) -> Option<Vec<usize>> {
    if tobj.len() != scanned.len() {
        return None;
    }
    let mut of = vec![usize::MAX; n_tobj];
    let mut taken = vec![false; n_file];
    for (&k, &f) in tobj.iter().zip(scanned) {
        if *of.get(k)? == usize::MAX {
            if std::mem::replace(taken.get_mut(f)?, true) {
                return None;
            }
            of[k] = f;
        } else if of[k] != f {
            return None;
        }
    }
    of.iter().all(|&f| f != usize::MAX).then_some(of)
}

// ---------------------------------------------------------------------------------------------
// STL
// ---------------------------------------------------------------------------------------------

/// Parse an STL file, binary or ASCII by content (step 3).
fn parse_stl(bytes: &[u8], name: &str) -> Result<Raw, MeshError> {
    let empty = |what: &str| MeshError::Empty {
        file: name.to_string(),
        what: what.to_string(),
    };
    if bytes.is_empty() {
        return Err(empty("the file has 0 bytes"));
    }
    let len = bytes.len() as u64;
    let count = if bytes.len() >= 84 {
        Some(u32::from_le_bytes([
            bytes[80], bytes[81], bytes[82], bytes[83],
        ]))
    } else {
        None
    };
    // Binary: exactly 84 + 50 n bytes.
    if let Some(n) = count {
        if 84 + 50 * n as u64 == len {
            if n == 0 {
                return Err(empty("binary STL with 0 triangles"));
            }
            return parse_stl_binary(bytes, n as usize, name);
        }
    }
    // ASCII: text starting with `solid` that has facets.
    let head = bytes.trim_ascii_start();
    if head.len() >= 5 && head[..5].eq_ignore_ascii_case(b"solid") {
        // Text has no NUL bytes; a binary header padded with zeros does.
        let text = std::str::from_utf8(bytes)
            .ok()
            .filter(|t| !t.contains('\0'));
        if let Some(text) = text {
            if text.contains("facet") {
                return parse_stl_ascii(text, name);
            }
            if text.contains("endsolid") || count.is_none() {
                return Err(empty("ASCII STL with no facets"));
            }
        }
    }
    match count {
        None => Err(MeshError::NotAMesh {
            file: name.to_string(),
            why: format!(
                "{len} bytes is shorter than a binary STL header (84 bytes) and it is not \
                 ASCII STL (truncated file?)"
            ),
        }),
        Some(n) => Err(MeshError::StlSize {
            file: name.to_string(),
            count: n,
            expected: 84 + 50 * n as u64,
            actual: len,
        }),
    }
}

/// Weld corners by exact position: the first corner at a position makes the vertex.
struct Welder {
    map: HashMap<[u64; 3], usize>,
    vertices: Vec<Point3>,
    welded: usize,
}

impl Welder {
    fn new(capacity: usize) -> Welder {
        Welder {
            map: HashMap::with_capacity(capacity),
            vertices: Vec::with_capacity(capacity),
            welded: 0,
        }
    }

    fn index(&mut self, p: Point3) -> usize {
        // `+ 0.0` turns -0.0 into 0.0 so both weld together.
        let key = [
            (p.x + 0.0).to_bits(),
            (p.y + 0.0).to_bits(),
            (p.z + 0.0).to_bits(),
        ];
        let next = self.vertices.len();
        let i = *self.map.entry(key).or_insert(next);
        if i == next {
            self.vertices.push(p);
        } else {
            self.welded += 1;
        }
        i
    }

    fn finish(self, triangles: Vec<[usize; 3]>) -> Raw {
        Raw {
            vertices: self.vertices,
            triangles,
            welded: self.welded,
        }
    }
}

/// Binary STL: `n` records of 50 bytes after the 84-byte header.
fn parse_stl_binary(bytes: &[u8], n: usize, name: &str) -> Result<Raw, MeshError> {
    let mut welder = Welder::new(n / 2 + 3);
    let mut triangles = Vec::with_capacity(n);
    let f32_at =
        |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    for t in 0..n {
        // Skip the 12-byte facet normal; read three corners of three f32 each.
        let base = 84 + 50 * t + 12;
        let mut tri = [0usize; 3];
        for (k, slot) in tri.iter_mut().enumerate() {
            let o = base + 12 * k;
            let p = Point3::new(f32_at(o) as f64, f32_at(o + 4) as f64, f32_at(o + 8) as f64);
            if !is_finite(&p) {
                return Err(MeshError::NonFiniteTriangle {
                    file: name.to_string(),
                    triangle: t,
                });
            }
            *slot = welder.index(p);
        }
        triangles.push(tri);
    }
    Ok(welder.finish(triangles))
}

/// ASCII STL, line by line; facets with more than 3 vertices are fanned.
fn parse_stl_ascii(text: &str, name: &str) -> Result<Raw, MeshError> {
    let err = |line: usize, msg: String| MeshError::Parse {
        file: name.to_string(),
        line,
        msg,
    };
    let mut welder = Welder::new(1024);
    let mut triangles = Vec::new();
    // The open facet: its first line and its corners.
    let mut facet: Option<(usize, Vec<usize>)> = None;
    for (i, line) in text.lines().enumerate() {
        let lineno = i + 1;
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        match key.to_ascii_lowercase().as_str() {
            "solid" | "endsolid" | "outer" | "endloop" => {}
            "facet" => {
                if let Some((start, _)) = &facet {
                    return Err(err(
                        lineno,
                        format!(
                            "new facet before the facet of line {start} ended (missing `endfacet`)"
                        ),
                    ));
                }
                facet = Some((lineno, Vec::with_capacity(3)));
            }
            "vertex" => {
                let Some((_, corners)) = facet.as_mut() else {
                    return Err(err(lineno, "`vertex` outside a facet".to_string()));
                };
                let nums: Vec<f64> = words
                    .map(str::parse::<f64>)
                    .collect::<Result<_, _>>()
                    .map_err(|_| err(lineno, "vertex coordinates are not all numbers".into()))?;
                if nums.len() != 3 {
                    return Err(err(
                        lineno,
                        format!(
                            "a vertex needs x y z, found {} numbers (truncated file?)",
                            nums.len()
                        ),
                    ));
                }
                let p = Point3::new(nums[0], nums[1], nums[2]);
                if !is_finite(&p) {
                    return Err(MeshError::NonFiniteLine {
                        file: name.to_string(),
                        line: lineno,
                    });
                }
                corners.push(welder.index(p));
            }
            "endfacet" => {
                let Some((start, corners)) = facet.take() else {
                    return Err(err(lineno, "`endfacet` without `facet`".to_string()));
                };
                if corners.len() < 3 {
                    return Err(err(
                        start,
                        format!("facet has {} vertices, needs 3", corners.len()),
                    ));
                }
                for k in 1..corners.len() - 1 {
                    triangles.push([corners[0], corners[k], corners[k + 1]]);
                }
            }
            other => {
                return Err(err(
                    lineno,
                    format!(
                        "unexpected `{}` in ASCII STL",
                        other.chars().take(20).collect::<String>()
                    ),
                ))
            }
        }
    }
    if let Some((start, _)) = facet {
        return Err(err(
            start,
            "facet is not closed by `endfacet` (truncated file?)".to_string(),
        ));
    }
    if triangles.is_empty() {
        return Err(MeshError::Empty {
            file: name.to_string(),
            what: "ASCII STL with no facets".to_string(),
        });
    }
    Ok(welder.finish(triangles))
}

// ---------------------------------------------------------------------------------------------
// Cleaning
// ---------------------------------------------------------------------------------------------

/// Result of [`clean`].
struct Cleaned {
    mesh: Mesh,
    degenerate: usize,
    duplicates: usize,
    unreferenced: usize,
}

/// Step 5: drop degenerate and repeated triangles, then unused vertices (order kept).
fn clean(vertices: Vec<Point3>, triangles: Vec<[usize; 3]>) -> Cleaned {
    // Degenerate: a repeated index, or (b - a) × (c - a) exactly zero.
    let mut degenerate = 0;
    let mut kept: Vec<[usize; 3]> = Vec::with_capacity(triangles.len());
    for t in triangles {
        let [a, b, c] = t;
        let zero = a == b
            || b == c
            || a == c
            || (vertices[b] - vertices[a])
                .cross(&(vertices[c] - vertices[a]))
                .iter()
                .all(|x| *x == 0.0);
        if zero {
            degenerate += 1;
        } else {
            kept.push(t);
        }
    }
    // Repeated: sort (sorted triple, position) pairs; every later triangle of a run goes.
    let mut keys: Vec<([usize; 3], usize)> = kept
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let mut s = *t;
            s.sort_unstable();
            (s, i)
        })
        .collect();
    keys.sort_unstable();
    let mut drop = vec![false; kept.len()];
    let mut duplicates = 0;
    for w in keys.windows(2) {
        if w[0].0 == w[1].0 {
            drop[w[1].1] = true;
            duplicates += 1;
        }
    }
    let kept: Vec<[usize; 3]> = kept
        .into_iter()
        .zip(drop)
        .filter(|(_, d)| !d)
        .map(|(t, _)| t)
        .collect();
    // Unused vertices: renumber the used ones in their original order.
    let mut remap = vec![usize::MAX; vertices.len()];
    for t in &kept {
        for &v in t {
            remap[v] = 0;
        }
    }
    let mut new_vertices = Vec::with_capacity(vertices.len());
    for (v, r) in remap.iter_mut().enumerate() {
        if *r == 0 {
            *r = new_vertices.len();
            new_vertices.push(vertices[v]);
        }
    }
    let unreferenced = vertices.len() - new_vertices.len();
    let triangles = kept
        .into_iter()
        .map(|[a, b, c]| [remap[a], remap[b], remap[c]])
        .collect();
    Cleaned {
        mesh: Mesh {
            vertices: new_vertices,
            triangles,
        },
        degenerate,
        duplicates,
        unreferenced,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obj(text: &str) -> Result<Loaded, MeshError> {
        load_bytes(text.as_bytes(), "t.obj", MeshFormat::Obj)
    }

    const TET: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";

    #[test]
    fn obj_tetrahedron() {
        let l = obj(TET).unwrap();
        assert_eq!(l.mesh.vertices.len(), 4);
        assert_eq!(l.mesh.triangles.len(), 4);
        // Vertices keep the file's order and triangles its indices (0-based).
        assert_eq!(l.mesh.triangles[0], [0, 2, 1]);
        assert_eq!(l.mesh.vertices[1], Point3::new(1.0, 0.0, 0.0));
        assert_eq!(l.mesh.vertices[3], Point3::new(0.0, 0.0, 1.0));
        assert_eq!(
            (
                l.degenerate_dropped,
                l.duplicate_faces_dropped,
                l.unreferenced_vertices
            ),
            (0, 0, 0)
        );
    }

    #[test]
    fn file_indices_need_one_consistent_renaming() {
        // tobj corners [0 1 2 0 2 3] against file corners [5 7 6 5 6 4].
        assert_eq!(
            file_indices(&[0, 1, 2, 0, 2, 3], &[5, 7, 6, 5, 6, 4], 4, 8),
            Some(vec![5, 7, 6, 4])
        );
        // One tobj vertex mapped to two file vertices, or two onto one: rejected.
        assert_eq!(file_indices(&[0, 1, 2, 0], &[5, 7, 6, 4], 3, 8), None);
        assert_eq!(file_indices(&[0, 1, 2, 3], &[5, 7, 6, 5], 4, 8), None);
        assert_eq!(file_indices(&[0, 1, 2], &[5, 7], 3, 8), None);
    }

    #[test]
    fn obj_latin1_comment_and_stl_hint() {
        // 0xe9 is Latin-1 "é", invalid as UTF-8.
        let mut bytes = b"# caf\xe9 model\n".to_vec();
        assert!(std::str::from_utf8(&bytes).is_err());
        bytes.extend(TET.as_bytes());
        let l = load_bytes(&bytes, "l.obj", MeshFormat::Obj).unwrap();
        assert_eq!(l.mesh.triangles.len(), 4);
        let e = obj("solid x\nfacet normal 0 0 1\n").unwrap_err();
        assert!(e.to_string().contains(".stl"), "{e}");
    }

    #[test]
    fn obj_groups_merge_and_share_vertices() {
        let text = "v 0 0 0\nv 1 0 0 # x\nv 0 1 0\nv 0 0 1\ng a\nf 1 3 2#c\nf 1 2 4\ng b\nusemtl x\nf 2 3 4\no c\nf -2 -4 -1\n";
        let l = obj(text).unwrap();
        assert_eq!(
            l.mesh.vertices.len(),
            4,
            "groups must not duplicate vertices"
        );
        assert_eq!(l.mesh.triangles.len(), 4);
    }

    #[test]
    fn obj_quads_and_polygons_triangulated() {
        let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nv 1.5 2 0\nf 1 2 3 4\nf 2/1/1 5/2/2 6/3/3 7 3\n";
        let l = obj(text).unwrap();
        assert_eq!(l.mesh.triangles.len(), 2 + 3);
        assert!((l.mesh.area() - (1.0 + 1.0 + 0.5 * 1.0 * 1.0)).abs() < 1e-12);
    }

    #[test]
    fn obj_degenerate_duplicate_unreferenced() {
        let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 5 5 5\nf 1 2 3\nf 1 1 2\nf 1 2 4\nf 3 2 1\nf 2 3 1\n";
        let l = obj(text).unwrap();
        // f 1 1 2 repeats an index; f 1 2 4 is collinear (zero area); f 3 2 1 and f 2 3 1 repeat f 1 2 3.
        assert_eq!(l.degenerate_dropped, 2);
        assert_eq!(l.duplicate_faces_dropped, 2);
        assert_eq!(l.mesh.triangles, vec![[0, 1, 2]]);
        // v 4 (only in the collinear face) and v 5 (never used) are dropped.
        assert_eq!(l.unreferenced_vertices, 2);
        assert_eq!(l.triangles_read, 5);
    }

    #[test]
    fn obj_errors_name_file_and_line() {
        let e = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 7\n").unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::IndexOutOfRange {
                    line: 5,
                    index: 7,
                    count: 3,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().starts_with("t.obj:5:"), "{e}");
        let e = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n").unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::IndexOutOfRange {
                    line: 4,
                    index: -4,
                    ..
                }
            ),
            "{e}"
        );
        let e = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n").unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::IndexOutOfRange {
                    line: 4,
                    index: 0,
                    ..
                }
            ),
            "{e}"
        );
        let e = obj("v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n").unwrap_err();
        assert!(matches!(e, MeshError::NonFiniteLine { line: 2, .. }), "{e}");
        let e = obj("v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n").unwrap_err();
        assert!(matches!(e, MeshError::NonFiniteLine { line: 3, .. }), "{e}");
        // Truncated in a vertex line and in a face line.
        let e = obj("v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1").unwrap_err();
        assert!(matches!(e, MeshError::Parse { line: 4, .. }), "{e}");
        let e = obj(&format!("{TET}f 1 2")).unwrap_err();
        assert!(matches!(e, MeshError::Parse { line: 9, .. }), "{e}");
        let e = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n").unwrap_err();
        assert!(matches!(e, MeshError::Parse { line: 4, .. }), "{e}");
    }

    #[test]
    fn obj_not_a_mesh() {
        let e = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n").unwrap_err();
        assert!(
            matches!(e, MeshError::NotAMesh { .. }) && e.to_string().contains("`l`"),
            "{e}"
        );
        let e = obj("Hello, this is a\nplain text file.\n").unwrap_err();
        assert!(
            matches!(e, MeshError::NotAMesh { .. }) && e.to_string().contains("line 1"),
            "{e}"
        );
        let e = obj("").unwrap_err();
        assert!(matches!(e, MeshError::Empty { .. }), "{e}");
        let e = obj("# only a comment\n\n").unwrap_err();
        assert!(matches!(e, MeshError::Empty { .. }), "{e}");
        let e = obj("v 0 0 0\nv 1 0 0\n").unwrap_err();
        assert!(e.to_string().contains("point cloud"), "{e}");
        let e = load_bytes(&[0xff, 0xfe, 0, 1], "b.obj", MeshFormat::Obj).unwrap_err();
        assert!(matches!(e, MeshError::NotAMesh { .. }), "{e}");
        let e = obj("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").unwrap_err();
        assert!(e.to_string().contains("degenerate"), "{e}");
    }

    /// A binary STL of the given triangles.
    fn stl_binary(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b[..5].copy_from_slice(b"solid");
        b.extend((tris.len() as u32).to_le_bytes());
        for t in tris {
            b.extend([0u8; 12]);
            for p in t {
                for x in p {
                    b.extend(x.to_le_bytes());
                }
            }
            b.extend([0u8; 2]);
        }
        b
    }

    const TET_TRIS: [[[f32; 3]; 3]; 4] = [
        [[0., 0., 0.], [0., 1., 0.], [1., 0., 0.]],
        [[0., 0., 0.], [1., 0., 0.], [0., 0., 1.]],
        [[1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
        [[0., 1., 0.], [0., 0., 0.], [0., 0., 1.]],
    ];

    #[test]
    fn stl_binary_welds() {
        let mut tris = TET_TRIS;
        tris[0][0] = [-0.0, 0.0, -0.0]; // -0.0 welds with 0.0
        let l = load_bytes(&stl_binary(&tris), "t.stl", MeshFormat::Stl).unwrap();
        assert_eq!(l.mesh.vertices.len(), 4);
        assert_eq!(l.mesh.triangles.len(), 4);
        assert_eq!(l.welded_corners, 12 - 4);
        assert_eq!(l.format, MeshFormat::Stl);
    }

    #[test]
    fn stl_binary_errors() {
        let mut b = stl_binary(&TET_TRIS);
        b.truncate(b.len() - 7);
        let e = load_bytes(&b, "t.stl", MeshFormat::Stl).unwrap_err();
        assert!(
            matches!(
                e,
                MeshError::StlSize {
                    count: 4,
                    expected: 284,
                    actual: 277,
                    ..
                }
            ),
            "{e}"
        );
        let mut b = stl_binary(&TET_TRIS);
        b[80] = 9; // wrong count
        let e = load_bytes(&b, "t.stl", MeshFormat::Stl).unwrap_err();
        assert!(matches!(e, MeshError::StlSize { count: 9, .. }), "{e}");
        let e = load_bytes(&stl_binary(&TET_TRIS)[..50], "t.stl", MeshFormat::Stl).unwrap_err();
        assert!(matches!(e, MeshError::NotAMesh { .. }), "{e}");
        let mut tris = TET_TRIS;
        tris[2][1][1] = f32::NAN;
        let e = load_bytes(&stl_binary(&tris), "t.stl", MeshFormat::Stl).unwrap_err();
        assert!(
            matches!(e, MeshError::NonFiniteTriangle { triangle: 2, .. }),
            "{e}"
        );
        let e = load_bytes(&stl_binary(&[]), "t.stl", MeshFormat::Stl).unwrap_err();
        assert!(matches!(e, MeshError::Empty { .. }), "{e}");
        let e = load_bytes(b"", "t.stl", MeshFormat::Stl).unwrap_err();
        assert!(matches!(e, MeshError::Empty { .. }), "{e}");
    }

    fn stl_ascii(tris: &[[[f32; 3]; 3]]) -> String {
        let mut s = String::from("solid test\n");
        for t in tris {
            s.push_str("  facet normal 0 0 0\n    outer loop\n");
            for p in t {
                s.push_str(&format!("      vertex {} {} {}\n", p[0], p[1], p[2]));
            }
            s.push_str("    endloop\n  endfacet\n");
        }
        s.push_str("endsolid test\n");
        s
    }

    #[test]
    fn stl_ascii_reads_and_reports_lines() {
        let text = stl_ascii(&TET_TRIS);
        let l = load_bytes(text.as_bytes(), "a.stl", MeshFormat::Stl).unwrap();
        assert_eq!((l.mesh.vertices.len(), l.mesh.triangles.len()), (4, 4));
        let b = load_bytes(&stl_binary(&TET_TRIS), "b.stl", MeshFormat::Stl).unwrap();
        assert_eq!(l.mesh, b.mesh, "ASCII and binary give the same mesh");
        // Truncated inside the second facet (which starts on line 9).
        let cut: String = text.lines().take(11).collect::<Vec<_>>().join("\n");
        let e = load_bytes(cut.as_bytes(), "a.stl", MeshFormat::Stl).unwrap_err();
        assert!(matches!(e, MeshError::Parse { line: 9, .. }), "{e}");
        let bad = text.replacen("vertex 1 0 0", "vertex 1 nan 0", 1);
        let e = load_bytes(bad.as_bytes(), "a.stl", MeshFormat::Stl).unwrap_err();
        assert!(matches!(e, MeshError::NonFiniteLine { line: 6, .. }), "{e}");
        let e = load_bytes(b"solid x\nendsolid x\n", "a.stl", MeshFormat::Stl).unwrap_err();
        assert!(matches!(e, MeshError::Empty { .. }), "{e}");
    }

    #[test]
    fn every_truncation_is_an_error_or_a_mesh_never_a_panic() {
        let mut quads = String::from(TET);
        quads.push_str("v 0 0 2\nf 1 2 5 4\n");
        let ascii = stl_ascii(&TET_TRIS);
        let binary = stl_binary(&TET_TRIS);
        for cut in 0..=quads.len() {
            if let Ok(l) = obj(&quads[..cut]) {
                assert!(!l.mesh.triangles.is_empty());
                assert!(l
                    .mesh
                    .triangles
                    .iter()
                    .flatten()
                    .all(|&v| v < l.mesh.vertices.len()));
            }
        }
        for cut in 0..=ascii.len() {
            let r = load_bytes(&ascii.as_bytes()[..cut], "a.stl", MeshFormat::Stl);
            if let Ok(l) = r {
                assert!(l.mesh.triangles.len() <= 4);
            }
        }
        for cut in 0..binary.len() {
            // Every cut of a binary STL breaks the size rule.
            assert!(load_bytes(&binary[..cut], "b.stl", MeshFormat::Stl).is_err());
        }
        // Byte noise from a fixed generator.
        let mut x: u64 = 0x9e3779b97f4a7c15;
        for len in 0..300 {
            let noise: Vec<u8> = (0..len)
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    (x >> 56) as u8
                })
                .collect();
            let _ = load_bytes(&noise, "n.obj", MeshFormat::Obj);
            let _ = load_bytes(&noise, "n.stl", MeshFormat::Stl);
        }
    }

    #[test]
    fn missing_file_and_unknown_extension() {
        let dir = tempfile::tempdir().unwrap();
        let e = load(&dir.path().join("nope.obj")).unwrap_err();
        assert!(
            matches!(e, MeshError::NotFound { .. }) && e.to_string().contains("nope.obj"),
            "{e}"
        );
        let p = dir.path().join("m.ply");
        std::fs::write(&p, "ply\n").unwrap();
        let e = load(&p).unwrap_err();
        assert!(
            matches!(e, MeshError::UnknownFormat { .. }) && e.to_string().contains("ply"),
            "{e}"
        );
    }
}
