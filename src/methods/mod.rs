//! Wire-network generation methods: `edges` (Yeh et al. 2022) and `patches` (Coons-patch
//! manifold fitting, 2025).

pub mod edges;
pub mod patches;
