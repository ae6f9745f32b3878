//! `planscope analyze`.

use anyhow::bail;
use clap::ValueEnum;
use planscope_analyzer::replay::{analyze, Config};
use std::path::PathBuf;

#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub enum Format {
    Table,
    Json,
}

#[derive(clap::Args)]
pub struct Args {
    /// Logs to analyze.
    #[arg(required = true)]
    pub logs: Vec<PathBuf>,
    /// Analysis setting override, `key=value` (so far: bin_size).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Output folder for bins.csv and summary.json (one subfolder per log when several).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Summary format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

pub fn config(set: &[String]) -> anyhow::Result<Config> {
    let mut c = Config::default();
    for s in set {
        let Some((k, v)) = s.split_once('=') else {
            bail!("--set '{s}': expected key=value")
        };
        match k.trim() {
            "bin_size" => {
                c.bin_size = v
                    .trim()
                    .parse()
                    .map_err(|_| anyhow::anyhow!("--set bin_size={v}: not a whole number"))?;
                if c.bin_size == 0 {
                    bail!("--set bin_size=0: must be at least 1");
                }
            }
            other => bail!("--set {other}: unknown analysis setting (known: bin_size)"),
        }
    }
    Ok(c)
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let cfg = config(&a.set)?;
    let many = a.logs.len() > 1;
    for log in &a.logs {
        let report = analyze(log, &cfg)?;
        match a.format {
            Format::Table => print!("{}", report.summary_text()),
            Format::Json => println!("{}", serde_json::to_string_pretty(&report)?),
        }
        if let Some(out) = &a.out {
            let dir = if many {
                out.join(
                    log.file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_else(|| "log".into()),
                )
            } else {
                out.clone()
            };
            report.write(&dir)?;
            eprintln!("wrote {}", dir.display());
        }
    }
    Ok(())
}
