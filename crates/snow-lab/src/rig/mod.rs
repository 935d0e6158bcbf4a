//! Rigs: the experiments a sample is put through.

pub mod compression;
pub mod dead_load;
pub mod settling;
