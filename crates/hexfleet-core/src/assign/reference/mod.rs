//! Straightforward versions of the paper's assigners: the oracles that the
//! near-linear [`super::cluster`] and [`super::coalition`] are tested against
//! (same inputs, same assignment, same counters).

pub mod cluster;
pub mod coalition;
