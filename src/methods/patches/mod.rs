//! Method `patches`: view-independent wire art by Coons-patch manifold fitting (2025).

pub mod coons;
pub mod energy;
pub mod optim;
pub mod saliency;
pub mod template;
pub mod trim;
