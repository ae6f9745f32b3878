//! `planscope check`: validity of states and of the motions between them.

use anyhow::{bail, Context};
use clap::ValueEnum;
use planscope_recorder::Problem;
use std::path::PathBuf;

#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum Format {
    Text,
    Csv,
}

#[derive(clap::Args)]
pub struct Args {
    /// Bundled problem name or problem file (.toml or .cfg).
    #[arg(long)]
    pub problem: String,
    /// States, one a line (OMPL `.path` layout accepted).
    #[arg(long)]
    pub states: PathBuf,
    /// Also check the straight motion between consecutive states.
    #[arg(long)]
    pub segments: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let p = Problem::open(&a.problem)?;
    let text = planscope_problems::files::read_text(&a.states)
        .with_context(|| format!("{}", a.states.display()))?;
    let mut states = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let q: Vec<f64> = l
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|s| !s.is_empty())
            .map(|s| s.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                anyhow::anyhow!(
                    "{}: line {}: not a list of numbers",
                    a.states.display(),
                    i + 1
                )
            })?;
        if q.len() != p.cspace.coords() {
            bail!(
                "{}: line {}: {} numbers, but {} has {} coordinates ({})",
                a.states.display(),
                i + 1,
                q.len(),
                p.name,
                p.cspace.coords(),
                p.cspace.coord_names().join(" ")
            );
        }
        states.push(q);
    }
    let mut bad = 0;
    if a.format == Format::Csv {
        outln!(
            "{}",
            if a.segments {
                "index,valid,segment_valid"
            } else {
                "index,valid"
            }
        );
    }
    for (i, q) in states.iter().enumerate() {
        let v = p.is_valid(q);
        let seg = (a.segments && i + 1 < states.len()).then(|| p.motion(q, &states[i + 1]).success);
        bad += (!v) as usize + (seg == Some(false)) as usize;
        match a.format {
            Format::Csv => match (a.segments, seg) {
                (true, Some(s)) => outln!("{i},{v},{s}"),
                (true, None) => outln!("{i},{v},"),
                _ => outln!("{i},{v}"),
            },
            Format::Text => {
                let s = match seg {
                    Some(true) => "  motion to next: valid",
                    Some(false) => "  motion to next: INVALID",
                    None => "",
                };
                outln!("state {i}: {}{s}", if v { "valid" } else { "INVALID" });
            }
        }
    }
    if bad > 0 {
        eprintln!("{bad} invalid state(s) or motion(s)");
        std::process::exit(1);
    }
    Ok(())
}
