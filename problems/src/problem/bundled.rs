//! The problems shipped in `problems/`, embedded in the binary so that bundled names work from
//! any folder.

use super::{Problem, ProblemFiles};
use crate::error::Result;

macro_rules! bundle {
    ($($name:literal),* $(,)?) => {
        &[$(($name, include_str!(concat!("../../", $name, ".toml")))),*]
    };
}

static BUNDLED: &[(&str, &str)] = bundle!(
    "planar-point",
    "planar-box",
    "rigid-windows",
    "rigid-maze",
    "rigid-maze-rod",
    "rigid-hook",
    "rigid-walls",
    "serial-hook-5",
    "serial-spring-98",
);

/// Names of the bundled problems.
pub fn bundled_names() -> Vec<&'static str> {
    BUNDLED.iter().map(|(n, _)| *n).collect()
}

/// A bundled problem by name, `None` if there is none by that name.
pub fn bundled(name: &str) -> Option<Result<Problem>> {
    let (n, text) = BUNDLED.iter().find(|(n, _)| *n == name)?;
    let main = format!("{n}.toml");
    let files = ProblemFiles {
        main: main.clone(),
        files: [(main, text.as_bytes().to_vec())].into(),
    };
    Some(Problem::from_files(&files))
}
