//! planscope's studies: many runs planned from a manifest ([`sweep`]), their logs analyzed and
//! aggregated by group into the dissertation's tables ([`compare`]), figures ([`plots`]), and
//! other tools' formats ([`export`]).
//!
//! This is the only crate that compiles plotters and the font; the analyzer stays a small
//! reader and a set of folds.

#![deny(missing_docs)]

pub mod compare;
pub mod error;
pub mod export;
pub mod plots;
pub mod run_spec;
pub mod shapes;
pub mod sweep;

pub use error::{Error, Result};
