//! # wireart
//!
//! Turns a 3D model into wire sculptures that a person or a CNC wire bender can make.
//!
//! Data flows one way; each stage is a library function `stage(&Input, &Options) -> Result<Output, Error>`:
//!
//! ```text
//! mesh (OBJ/STL)                      mesh::
//!   -> wire network                   methods::edges (Yeh et al. 2022) | methods::patches
//!   -> paths                          paths::   fewest continuous wires covering the network
//!   -> bend plan                      bend::    straights and bends -> feed/rotate/bend steps
//!   -> machine program                machine:: per profile dialect: G-code-like text
//!   -> file | serial link | simulated machine
//! side outputs: sheet:: (SVG assembly sheets, previews, tube meshes), eval:: (metrics)
//! the whole chain as one call: kit::make
//! ```
//!
//! A module imports only the modules upstream of it (`.ci/imports.py` checks it). The hub
//! types are [`Mesh`], [`WireNetwork`], [`PathSet`], [`BendPlan`] and [`Program`].
//!
//! # The stages, one call each
//!
//! Load a mesh ([`mesh::load()`] reads a file; [`mesh::load_bytes`] reads bytes):
//!
//! ```
//! # const CUBE_OBJ: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/models/cube.obj"));
//! use wireart::mesh::{self, MeshFormat};
//! let mesh = mesh::load_bytes(CUBE_OBJ, "cube.obj", MeshFormat::Obj)?.mesh;
//! assert_eq!(mesh.triangles.len(), 48);
//! # Ok::<(), wireart::mesh::MeshError>(())
//! ```
//!
//! Generate a wire network by method `edges` ([`methods::edges::generate`]):
//!
//! ```
//! # const CUBE_OBJ: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/models/cube.obj"));
//! # let mesh = wireart::mesh::load_bytes(CUBE_OBJ, "cube.obj", wireart::mesh::MeshFormat::Obj)?.mesh;
//! use wireart::methods::edges;
//! use wireart::progress::NoProgress;
//! let network = edges::generate(&mesh, &Default::default(), &NoProgress)?.network;
//! assert!(!network.curves.is_empty());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! or by method `patches` ([`methods::patches::generate`]; about 20 s on one core):
//!
//! ```no_run
//! # let mesh = wireart::mesh::load("cube.obj".as_ref())?.mesh;
//! use wireart::methods::patches;
//! let network = patches::generate(&mesh, &Default::default(), &wireart::progress::NoProgress)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Split it into the fewest continuous wires ([`paths::decompose`]):
//!
//! ```
//! # use wireart::geom::Point3;
//! use wireart::{paths, WireNetwork};
//! // Two squares sharing an edge: two nodes of degree 3, so one open wire covers it all.
//! let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
//! let network = WireNetwork::from_polylines(vec![
//!     vec![p(0.0, 0.0), p(0.0, 1.0)],
//!     vec![p(0.0, 0.0), p(-1.0, 0.0), p(-1.0, 1.0), p(0.0, 1.0)],
//!     vec![p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)],
//! ]);
//! let wires = paths::decompose(&network, &Default::default())?;
//! assert_eq!(wires.paths.len(), 1);
//! # Ok::<(), wireart::paths::PathError>(())
//! ```
//!
//! Plan each wire for a machine ([`bend::plan()`]; the largest side of the model becomes
//! `size_mm`, 150 by default):
//!
//! ```
//! # use wireart::geom::Point3;
//! # let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
//! # let network = wireart::WireNetwork::from_polylines(vec![vec![p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(2.0, 1.0)]]);
//! # let wires = wireart::paths::decompose(&network, &Default::default())?;
//! use wireart::machine::Profile;
//! let profile = Profile::load("grbl")?;
//! let plan = wireart::bend::plan(&wires, &Default::default(), &profile.limits())?;
//! assert_eq!(plan.bend_count(), 2);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Write a wire's program in the profile's dialect ([`machine::emit`]) and run it on the
//! simulated machine ([`machine::simulate_text`]), the oracle for every program:
//!
//! ```
//! # use wireart::geom::Point3;
//! # let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
//! # let network = wireart::WireNetwork::from_polylines(vec![vec![p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(2.0, 1.0)]]);
//! # let wires = wireart::paths::decompose(&network, &Default::default())?;
//! # let profile = wireart::machine::Profile::load("grbl")?;
//! # let plan = wireart::bend::plan(&wires, &Default::default(), &profile.limits())?;
//! use wireart::machine::{compare, emit, simulate_text};
//! let wire = &plan.wires[0];
//! let text = emit(wire, 1, 1, &profile)?.to_text();
//! let formed = simulate_text(&text, &profile, &Default::default())?;
//! assert_eq!(formed.bends.len(), 2);
//! assert!(compare(&formed, wire).deviation_mm <= wire.deviation_mm + 0.05);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Print the assembly sheets ([`sheet::sheets`]: SVG pages in real millimetres):
//!
//! ```
//! # use wireart::geom::Point3;
//! # let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
//! # let network = wireart::WireNetwork::from_polylines(vec![vec![p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(2.0, 1.0)]]);
//! # let wires = wireart::paths::decompose(&network, &Default::default())?;
//! # let profile = wireart::machine::Profile::load("grbl")?;
//! # let plan = wireart::bend::plan(&wires, &Default::default(), &profile.limits())?;
//! let pages = wireart::sheet::sheets(&plan, &Default::default())?;
//! assert!(pages.iter().all(|page| page.svg.starts_with("<svg")));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Or the whole chain, model to kit, in one call ([`kit::make`]; `wireart make` is this call
//! and [`kit::Kit::write`]):
//!
//! ```no_run
//! use wireart::kit::{self, KitOptions, Method};
//! # let mesh = wireart::mesh::load("model.obj".as_ref())?.mesh;
//! let opts = KitOptions {
//!     model_name: "model.obj".into(),
//!     method: Method::Edges(Default::default()),
//!     profile: wireart::machine::Profile::load("grbl")?,
//!     paths: Default::default(),
//!     max_length: None,
//!     plan: Default::default(),
//!     eval: Default::default(),
//!     paper: wireart::sheet::Paper::A4,
//! };
//! let made = kit::make(&mesh, &opts, &wireart::progress::NoProgress)?;
//! made.write(wireart::output::OutputDir::create("kit".as_ref(), false)?)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod bend;
pub mod eval;
pub mod geom;
pub mod kit;
pub mod machine;
pub mod mesh;
pub mod methods;
pub mod network;
pub mod output;
pub mod paths;
pub mod progress;
pub mod raster;
pub mod sheet;

pub use bend::BendPlan;
pub use geom::{Point3, Vec3};
pub use machine::program::Program;
pub use mesh::Mesh;
pub use network::WireNetwork;
pub use paths::PathSet;

/// The README's Rust example, compiled with the doc tests so that it stays true.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
