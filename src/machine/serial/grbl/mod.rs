//! GRBL 1.1: the reply parser and character counting ([`reply`], re-exported here) and the
//! host's streaming loop beside it (`stream.rs`).

pub mod reply;
mod stream;

pub use reply::*;
