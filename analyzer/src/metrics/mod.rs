//! The metrics, each a fold fed by the replay ([`crate::replay`]) in sequence order.

pub mod diameters;
pub mod node_class;
pub mod offline;
pub mod rate_of_change;
pub mod visibility;
