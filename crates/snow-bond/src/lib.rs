//! # snow-bond
//!
//! Ice bonds between grains: beam bonds, Glen creep, sintering, rupture and
//! formation. This crate is a placeholder that keeps the workspace layout
//! whole; the bond laws arrive with the ice-bonds work.
