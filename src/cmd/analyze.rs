//! `planscope analyze`.

use clap::ValueEnum;
use indicatif::ProgressBar;
use planscope_analyzer::replay::{analyze_traced, analyze_with, Progress};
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
    #[command(flatten)]
    pub cfg: super::common::ConfigArgs,
    /// Output folder for bins.csv, nodes.csv and summary.json (one subfolder per log when several).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Summary format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Also draw the figures (node types, diameters, Delta, components, visibility regions,
    /// coverage, V_g histogram, roadmap projection) into OUT/plots.
    #[arg(long)]
    pub plots: bool,
    #[command(flatten)]
    pub plot: super::common::PlotArgs,
    /// Print each analysis' time and the process' peak memory (Linux) on stderr.
    #[arg(long)]
    pub stats: bool,
}

/// Peak resident memory of this process in kB, from /proc (None elsewhere).
fn peak_rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// A byte-based progress bar on stderr for logs over 8 MB on a terminal; off one, a line every
/// few seconds for any log.
struct Bar(Option<ProgressBar>);

impl Progress for Bar {
    fn update(&mut self, read: u64, len: u64) {
        if let Some(b) = &self.0 {
            b.set_length(len);
            b.set_position(read);
        }
    }

    fn warn(&mut self, message: &str) {
        match &self.0 {
            Some(b) => b.suspend(|| eprintln!("warning: {message}")),
            None => eprintln!("warning: {message}"),
        }
    }
}

fn bar(log: &std::path::Path) -> Bar {
    let big = std::fs::metadata(log)
        .map(|m| m.len() > 8 << 20)
        .unwrap_or(false);
    // On a terminal a bar for a small log would only flicker; off one, lines come only after
    // the first 10 s, so a long analysis of any log says how far it is.
    if !big && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        return Bar(None);
    }
    let b = super::common::bar(
        Some(0),
        "{msg} [{bar:30}] {bytes}/{total_bytes} ({eta})",
        "analyze {msg}: {bytes} of {total_bytes} read after {elapsed}",
    );
    b.set_message(log.display().to_string());
    Bar(Some(b))
}

pub fn run(a: Args) -> anyhow::Result<()> {
    if a.plots && a.out.is_none() {
        anyhow::bail!("--plots needs --out DIR for the figures");
    }
    let plot_opts = a.plot.options()?;
    let cfg = a.cfg.load()?;
    let many = a.logs.len() > 1;
    // One subfolder per log when several: two logs of one name would write the same folder.
    let dir_of = |log: &std::path::Path, out: &std::path::Path| {
        if many {
            out.join(
                log.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "log".into()),
            )
        } else {
            out.to_path_buf()
        }
    };
    if let Some(out) = &a.out {
        let mut seen = std::collections::BTreeMap::new();
        for log in &a.logs {
            if let Some(first) = seen.insert(dir_of(log, out), log) {
                anyhow::bail!(
                    "{} and {} would both write {}: analyze logs of one name into separate --out folders",
                    first.display(),
                    log.display(),
                    dir_of(log, out).display()
                );
            }
        }
    }
    if a.plots {
        // A bad --dofs is said before any work and any file.
        for log in &a.logs {
            planscope_study::plots::check_dofs(log, &plot_opts)?;
        }
    }
    let mut failed = 0;
    let mut printed = 0;
    for log in &a.logs {
        let mut progress = bar(log);
        let started = std::time::Instant::now();
        // The figures draw the roadmap from the replay's trace, not from a second reading.
        let result = if a.plots {
            analyze_traced(log, &cfg, &mut progress)
        } else {
            analyze_with(log, &cfg, &mut progress)
        };
        if a.stats {
            eprintln!(
                "stats: {}: {:.3} s, peak memory {} kB",
                log.display(),
                started.elapsed().as_secs_f64(),
                peak_rss_kb()
                    .map(|k| k.to_string())
                    .unwrap_or_else(|| "unknown".into())
            );
        }
        if let Some(b) = progress.0 {
            b.finish_and_clear();
        }
        let report = match result {
            Ok(r) => r,
            // With several logs, one bad log does not stop the others.
            Err(e) if many => {
                eprintln!("error: {e}");
                failed += 1;
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        match a.format {
            Format::Table => out!("{}", report.summary_text()),
            // Several logs: one JSON document, an array of their summaries.
            Format::Json if many => {
                out!(
                    "{}{}",
                    if printed == 0 { "[\n" } else { ",\n" },
                    report.summary_json()
                )
            }
            Format::Json => out!("{}", report.summary_json()),
        }
        printed += 1;
        if let Some(out) = &a.out {
            let dir = dir_of(log, out);
            // Held while the files are written: a second analysis into the same folder is
            // refused instead of leaving a mix of both runs' files.
            let _lock = planscope_recorder::problems::files::DirLock::take(&dir)
                .map_err(|e| anyhow::anyhow!("--out {}: {e}", dir.display()))?;
            report.write(&dir)?;
            if a.plots {
                let n = planscope_study::plots::report(&dir.join("plots"), &report, &plot_opts)?;
                eprintln!("wrote {n} plots to {}", dir.join("plots").display());
            }
            eprintln!("wrote {}", dir.display());
        }
    }
    if many && a.format == Format::Json {
        out!("{}", if printed == 0 { "[]" } else { "\n]" });
    }
    if failed > 0 {
        anyhow::bail!("{failed} of {} logs could not be analyzed", a.logs.len());
    }
    Ok(())
}
