//! The metrics, one [`crate::fold::Fold`] per family, fed by the replay
//! ([`crate::stream::Replay`]) in sequence order.

pub mod counts;
pub mod diameters;
pub mod node_class;
pub mod offline;
pub mod phases;
pub mod rate_of_change;
pub mod solutions;
pub mod visibility;
