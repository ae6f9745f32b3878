//! `planscope sweep`: every run of a manifest, in parallel, resumable, shardable for Slurm.

use anyhow::{bail, Context};
use indicatif::ProgressBar;
use planscope_study::sweep::{parse_shard, slurm, stale, Manifest, RunDone, SweepRun};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(clap::Args)]
pub struct Args {
    /// Sweep manifest (TOML; see samples/sweeps/).
    pub manifest: PathBuf,
    /// Folder for the logs and manifest.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Runs at a time (default: the number of cores).
    #[arg(long, allow_negative_numbers = true, value_parser = super::common::positive::<usize>)]
    pub jobs: Option<usize>,
    /// Run only shard I of N (0-based), e.g. `--shard 3/16`; with no value, read
    /// SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT.
    #[arg(long, value_name = "I/N", num_args = 0..=1, default_missing_value = "slurm")]
    pub shard: Option<String>,
    /// Write Slurm scripts into OUT/slurm (an array job for the runs, then an `afterok` job that
    /// runs `planscope compare`) instead of running anything.
    #[arg(long)]
    pub emit_slurm: bool,
    /// Array tasks of the Slurm job (default: one per run, at most 100).
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = super::common::positive::<usize>)]
    pub slurm_tasks: Option<usize>,
    /// Cores per array task (each runs that many runs at a time).
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub slurm_cpus: usize,
    /// Time limit per array task.
    #[arg(long, value_name = "HH:MM:SS", default_value = "04:00:00")]
    pub slurm_time: String,
    /// Extra `#SBATCH` line for both jobs, e.g. `--partition=short` (repeatable).
    #[arg(long, value_name = "OPTION", allow_hyphen_values = true)]
    pub sbatch: Vec<String>,
    /// List the runs (with shard and state) and exit.
    #[arg(long)]
    pub dry_run: bool,
}

fn shard_of(arg: Option<&str>) -> anyhow::Result<(usize, usize)> {
    match arg {
        None => Ok((0, 1)),
        Some("slurm") => {
            let var = |k: &str| -> anyhow::Result<usize> {
                let v = std::env::var(k)
                    .with_context(|| format!("--shard without I/N reads {k}, which is not set"))?;
                v.trim()
                    .parse()
                    .with_context(|| format!("{k}={v}: not a whole number"))
            };
            let id = var("SLURM_ARRAY_TASK_ID")?;
            let count = var("SLURM_ARRAY_TASK_COUNT")?;
            // Arrays may start at 1 (`--array=1-N`): count from the array's first index.
            let min = std::env::var("SLURM_ARRAY_TASK_MIN")
                .ok()
                .and_then(|v| v.trim().parse().ok())
                .unwrap_or(0);
            Ok(parse_shard(&format!("{}/{count}", id.saturating_sub(min)))?)
        }
        Some(s) => Ok(parse_shard(s)?),
    }
}

/// Writes `text` to `path` through a temporary file, so readers never see half a file.
fn write_atomic(path: &Path, text: &str) -> anyhow::Result<()> {
    planscope_problems::files::write_atomic(path, text.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let m = Manifest::load(&a.manifest)?;
    if !a.dry_run {
        std::fs::create_dir_all(&a.out)
            .with_context(|| format!("creating output folder {}", a.out.display()))?;
    }
    if a.emit_slurm {
        return emit_slurm(&a, &m);
    }
    let (shard, shards) = shard_of(a.shard.as_deref())?;
    let mine: Vec<&SweepRun> = m.shard(shard, shards).collect();
    let mut done = Vec::new();
    let mut todo = Vec::new();
    let mut stale_logs = Vec::new();
    for &r in &mine {
        let log = a.out.join(r.log_name());
        match log.exists().then(|| stale(&m, r, &log)) {
            Some(None) => done.push(r),
            Some(Some(why)) => {
                stale_logs.push((r, log, why));
                todo.push(r);
            }
            None => todo.push(r),
        }
    }
    if a.dry_run {
        for r in &mine {
            let state = match stale_logs.iter().find(|s| s.0 == *r) {
                Some((_, _, why)) => format!("stale: {why}; to run again"),
                None if done.contains(r) => "done".into(),
                None => "to run".into(),
            };
            outln!("{:>5} {} seed {} ({state})", r.index, r.id, r.seed);
        }
        return Ok(());
    }
    write_atomic(&a.out.join("manifest.json"), &m.to_json(&a.out))?;
    for (r, log, why) in &stale_logs {
        let kept = log.with_extension("mcap.stale");
        std::fs::rename(log, &kept).with_context(|| format!("moving {} aside", log.display()))?;
        eprintln!("{}: {why}; kept as {} and run again", r.id, kept.display());
    }
    let jobs = super::common::jobs(a.jobs);
    eprintln!(
        "sweep {}: {} runs{}, {} already complete, {} to run, {} at a time",
        m.name,
        mine.len(),
        if shards > 1 {
            format!(" in shard {shard}/{shards} (of {})", m.runs.len())
        } else {
            String::new()
        },
        done.len(),
        todo.len(),
        jobs
    );
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let todo: Vec<SweepRun> = todo.into_iter().cloned().collect();
    let (finished, failures) = execute(&m, &todo, &a.out, jobs, &interrupt, true);
    if interrupt.load(Ordering::Relaxed) {
        bail!(
            "interrupted: {} of {} runs finished with a complete log; run the same command again to resume",
            finished,
            todo.len()
        );
    }
    if !failures.is_empty() {
        bail!(
            "{} of {} runs failed:\n  {}",
            failures.len(),
            todo.len(),
            failures.join("\n  ")
        );
    }
    eprintln!(
        "sweep {}: wrote {} logs and manifest.json to {}",
        m.name,
        todo.len(),
        a.out.display()
    );
    Ok(())
}

/// Runs `todo` on `jobs` threads until done or interrupted; returns the runs finished and the
/// failures. `verbose` prints a line per run (and a progress bar on a terminal).
pub fn execute(
    m: &Manifest,
    todo: &[SweepRun],
    out: &Path,
    jobs: usize,
    interrupt: &Arc<AtomicBool>,
    verbose: bool,
) -> (usize, Vec<String>) {
    let bar = if verbose {
        super::common::counted_bar(
            todo.len(),
            "{pos}/{len} runs [{wide_bar}] {elapsed} (eta {eta}) {msg}",
            "sweep: {pos} of {len} runs done after {elapsed}",
        )
    } else {
        ProgressBar::hidden()
    };
    let show = |d: RunDone<'_>| {
        if !verbose {
            return;
        }
        let line = match d.outcome {
            Ok(nodes) => format!(
                "[{}/{}] {}: {nodes} nodes, {:.1} s",
                d.finished,
                d.total,
                d.run.id,
                d.elapsed.as_secs_f64()
            ),
            Err(e) => format!("[{}/{}] {}: failed: {e}", d.finished, d.total, d.run.id),
        };
        // Off a terminal the bar draws a line only every few seconds: each run gets its own.
        if bar.is_hidden() || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            eprintln!("{line}");
        } else {
            bar.println(line);
            bar.inc(1);
        }
    };
    let done = planscope_study::sweep::execute(m, todo, out, jobs, interrupt, &show);
    bar.finish_and_clear();
    done
}

fn emit_slurm(a: &Args, m: &Manifest) -> anyhow::Result<()> {
    let options = slurm::SlurmOptions {
        tasks: a.slurm_tasks,
        cpus: a.slurm_cpus,
        time: a.slurm_time.clone(),
        sbatch: a.sbatch.clone(),
    };
    let (dir, tasks) = slurm::emit(m, &a.manifest, &a.out, &options)?;
    eprintln!(
        "wrote {0}/runs.sbatch ({1} runs in {tasks} array tasks), {0}/compare.sbatch and {0}/submit.sh; \
         submit with: bash {0}/submit.sh",
        dir.display(),
        m.runs.len()
    );
    Ok(())
}
