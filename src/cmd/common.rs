//! Flags and helpers shared by subcommands: the analysis configuration and plot flags of
//! `analyze` and `compare`, the worker count and the counted progress bar of `sweep` and
//! `compare`.

use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle, TermLike};
use planscope_analyzer::config::Config;
use planscope_study::plots::{ColorBy, Format, Options};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::{Duration, Instant};

#[derive(Clone, Copy, ValueEnum)]
pub enum PlotFormat {
    Png,
    Svg,
    Both,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Colour {
    /// Node class (cc-create, cc-merge, cc-expand, cc-oversample).
    Class,
    /// Visibility group (low, mid, high).
    Region,
}

#[derive(clap::Args)]
pub struct PlotArgs {
    /// Plot file format.
    #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
    pub plot_format: PlotFormat,
    /// Node counts on a log scale.
    #[arg(long)]
    pub log_x: bool,
    /// Two coordinates (0-based indices) for the roadmap projection, e.g. `--dofs 0,1`
    /// (default: the two workspace axes the obstacles hide least).
    #[arg(long, value_name = "I,J", value_delimiter = ',')]
    pub dofs: Vec<usize>,
    /// What colours the roadmap projection's nodes.
    #[arg(long, value_enum, default_value_t = Colour::Class)]
    pub color_by: Colour,
    /// Figure size in pixels, e.g. `--plot-size 1600x1000`.
    #[arg(long, value_name = "WxH", default_value = "1000x600")]
    pub plot_size: String,
    /// Tick-label text size in pixels (titles and axis names scale with it).
    #[arg(long, value_name = "PX", default_value_t = 14)]
    pub font_size: u32,
}

impl PlotArgs {
    pub fn options(&self) -> anyhow::Result<Options> {
        if !self.dofs.is_empty() && self.dofs.len() != 2 {
            anyhow::bail!("--dofs: give two coordinate indices, e.g. --dofs 0,1");
        }
        let size = self
            .plot_size
            .split_once(['x', 'X'])
            .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)))
            .filter(|&(w, h)| (200..=10_000).contains(&w) && (150..=10_000).contains(&h));
        let Some(size) = size else {
            anyhow::bail!(
                "--plot-size {}: give WIDTHxHEIGHT in pixels, each 200 (150 high) to 10000, e.g. 1000x600",
                self.plot_size
            );
        };
        if !(6..=96).contains(&self.font_size) {
            anyhow::bail!("--font-size {}: give 6 to 96 pixels", self.font_size);
        }
        Ok(Options {
            style: planscope_study::plots::Style {
                size,
                font: self.font_size,
            },
            format: match self.plot_format {
                PlotFormat::Png => Format::Png,
                PlotFormat::Svg => Format::Svg,
                PlotFormat::Both => Format::Both,
            },
            log_x: self.log_x,
            dofs: (self.dofs.len() == 2).then(|| [self.dofs[0], self.dofs[1]]),
            color_by: match self.color_by {
                Colour::Class => ColorBy::Class,
                Colour::Region => ColorBy::Region,
            },
        })
    }
}

/// `--config` and `--set`.
#[derive(clap::Args)]
pub struct ConfigArgs {
    /// Analysis config (TOML; see samples/analysis.toml). Defaults apply to keys it omits.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override one config key, e.g. `--set node.expansion_threshold=0.6` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl ConfigArgs {
    pub fn load(&self) -> anyhow::Result<Config> {
        Ok(Config::load(self.config.as_deref(), &self.set)?)
    }
}

/// `--jobs`, or every core.
pub fn jobs(given: Option<usize>) -> usize {
    given
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1)
}

/// A bar counting `len` items on stderr (see [`progress_target`]).
pub fn counted_bar(len: usize, template: &str, plain: &str) -> ProgressBar {
    bar(Some(len as u64), template, plain)
}

/// A progress bar of `len` (or no length) on stderr, drawn with `template` on a terminal and
/// `plain` (no bar, no spinner: words a log file can hold) otherwise.
pub fn bar(len: Option<u64>, template: &str, plain: &str) -> ProgressBar {
    let terminal = std::io::stderr().is_terminal();
    let b = ProgressBar::with_draw_target(len, progress_target());
    if let Ok(s) = ProgressStyle::with_template(if terminal { template } else { plain }) {
        b.set_style(s);
    }
    b
}

/// Where progress bars draw: on a terminal, the terminal; otherwise (a log file, a Slurm job's
/// output) one plain line every [`PROGRESS_EVERY`] (`PLANSCOPE_PROGRESS_EVERY` seconds when
/// set), so long work is never silent and short work prints nothing.
pub fn progress_target() -> ProgressDrawTarget {
    if std::io::stderr().is_terminal() {
        return ProgressDrawTarget::stderr();
    }
    let every = std::env::var("PLANSCOPE_PROGRESS_EVERY")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0 && *s < 1e6)
        .map_or(PROGRESS_EVERY, Duration::from_secs_f64);
    ProgressDrawTarget::term_like(Box::new(Lines {
        every,
        last: Mutex::new(Instant::now()),
    }))
}

/// Time between progress lines when stderr is not a terminal.
pub const PROGRESS_EVERY: Duration = Duration::from_secs(10);

/// A "terminal" that writes a bar's line at most once every `every`, and nothing else.
#[derive(Debug)]
struct Lines {
    every: Duration,
    last: Mutex<Instant>,
}

impl TermLike for Lines {
    fn width(&self) -> u16 {
        80
    }
    fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.write_str(s)
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        let Ok(mut last) = self.last.lock() else {
            return Ok(());
        };
        if !s.trim().is_empty() && last.elapsed() >= self.every {
            *last = Instant::now();
            eprintln!("{}", s.trim_end());
        }
        Ok(())
    }
    fn clear_line(&self) -> std::io::Result<()> {
        Ok(())
    }
    fn flush(&self) -> std::io::Result<()> {
        Ok(())
    }
}

/// A count flag (`--nodes`, `--jobs`, `--query-every`, ...): a whole number of at least 1, or
/// clap's one-line error naming the flag (exit status 2).
pub fn positive<T: std::str::FromStr + PartialOrd + From<u8>>(s: &str) -> Result<T, String> {
    match s.trim().parse::<T>() {
        Ok(n) if n >= T::from(1) => Ok(n),
        Ok(_) => Err(format!("{s}: must be at least 1")),
        Err(_) if s.trim().parse::<i128>().is_ok() => Err(format!("{s}: must be at least 1")),
        Err(_) => Err(format!("{s}: not a whole number")),
    }
}

/// A contract enum as the contract spells it (`nodes`, `wall`, `stage`), not as Rust does.
pub use planscope_study::run_spec::word;

/// Planner parameters as `k=20 attempts=10`: whole numbers without a decimal point.
pub fn params_text(params: &std::collections::BTreeMap<String, serde_json::Value>) -> String {
    params
        .iter()
        .map(|(k, v)| match v.as_f64() {
            Some(x) if x.fract() == 0.0 && x.abs() < 1e15 => format!("{k}={}", x as i64),
            Some(x) => format!("{k}={x}"),
            None => format!("{k}={v}"),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    #[test]
    fn contract_words_and_whole_numbers() {
        assert_eq!(super::word(&planscope_schemas::StopReason::Nodes), "nodes");
        assert_eq!(super::word(&planscope_schemas::Clock::Wall), "wall");
        let p = [
            ("k".to_string(), 20.0.into()),
            ("q".to_string(), 0.25.into()),
        ]
        .into_iter()
        .collect();
        assert_eq!(super::params_text(&p), "k=20 q=0.25");
        assert_eq!(super::positive::<u64>("3"), Ok(3));
        assert!(super::positive::<u64>("0")
            .unwrap_err()
            .contains("at least 1"));
        assert!(super::positive::<usize>("-2").is_err());
    }
}
