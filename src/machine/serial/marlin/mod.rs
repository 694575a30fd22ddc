//! Marlin 2.x: the framing and reply parser ([`reply`], re-exported here) and the host's
//! streaming loop beside it (`stream.rs`).

pub mod reply;
mod stream;

pub use reply::*;
