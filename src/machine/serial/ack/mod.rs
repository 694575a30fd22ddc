//! The ack protocol (one line, one `ok`): the reply parser ([`reply`], re-exported here) and the
//! host's streaming loop beside it (`stream.rs`).

pub mod reply;
mod stream;

pub use reply::*;
