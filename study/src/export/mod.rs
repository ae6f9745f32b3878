//! Runs written in other tools' formats: OMPL's benchmark log ([`ompl_benchmark`]), which
//! `ompl_benchmark_statistics.py` turns into the database Planner Arena reads, and a Foxglove
//! view ([`foxglove`]).

pub mod foxglove;
pub mod ompl_benchmark;
