//! The runs a comparison reads: logs found in folders, their sweep labels, and every log
//! analyzed in parallel (failed and partial runs set aside with their reasons).

use crate::error::{Error, Result};
use planscope_analyzer::config::Config;
use planscope_analyzer::replay::{analyze_on, Reading};
use planscope_analyzer::report::{Bin, Summary};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// One analyzed run: its summary and bins (node and region rows are dropped).
#[derive(Debug, Clone)]
pub struct Run {
    /// The log.
    pub log: PathBuf,
    /// Its summary.
    pub summary: Summary,
    /// Its bins.
    pub bins: Vec<Bin>,
    /// Growth sites per tenth of V_g ([0, 0.1), ..., [0.9, 1]) at the end.
    pub vg_histogram: [u64; 10],
    /// The planner's label in the sweep manifest that made the log (`manifest.json` beside
    /// it), if any: runs with different labels are different groups, named by the label.
    pub label: Option<String>,
}

/// The sweep labels of `logs`, read from the `manifest.json` a sweep writes beside its logs
/// (keyed by log path). A folder without one, or a manifest that does not parse, gives none:
/// labels only name groups, so their absence is not an error.
pub fn manifest_labels(logs: &[PathBuf]) -> BTreeMap<PathBuf, String> {
    let mut dirs: BTreeMap<PathBuf, BTreeMap<String, String>> = BTreeMap::new();
    let mut out = BTreeMap::new();
    for log in logs {
        let dir = log.parent().map(PathBuf::from).unwrap_or_default();
        let labels = dirs.entry(dir.clone()).or_insert_with(|| {
            let path = if dir.as_os_str().is_empty() {
                PathBuf::from("manifest.json")
            } else {
                dir.join("manifest.json")
            };
            std::fs::read(path)
                .ok()
                .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
                .and_then(|v| v.get("runs")?.as_array().cloned())
                .unwrap_or_default()
                .iter()
                .filter_map(|r| {
                    Some((
                        r.get("log")?.as_str()?.to_string(),
                        r.get("label")?.as_str()?.to_string(),
                    ))
                })
                .collect()
        });
        let name = log.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        if let Some(l) = labels.get(name) {
            out.insert(log.clone(), l.clone());
        }
    }
    out
}

/// Growth sites per tenth of V_g.
pub fn vg_histogram(nodes: &[planscope_analyzer::report::NodeRow]) -> [u64; 10] {
    let mut h = [0u64; 10];
    for v in nodes.iter().filter_map(|r| r.visibility) {
        h[((v * 10.0) as usize).min(9)] += 1;
    }
    h
}

/// A log left out of the comparison, and why.
#[derive(Debug, Clone, Serialize)]
pub struct Skipped {
    /// The log.
    pub log: String,
    /// Why.
    pub reason: String,
}

/// Expands folders into the `.mcap` files directly inside them (sorted); files stay as given.
pub fn collect_logs(inputs: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let rd = std::fs::read_dir(p).map_err(|e| Error::Io {
                path: p.clone(),
                source: e,
            })?;
            // A `.mcap` entry that is not a readable file (a dangling or looping link) is kept,
            // so the analysis reports it as skipped instead of leaving it out unsaid.
            let mut logs: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.extension().is_some_and(|x| x == "mcap") && !f.is_dir())
                .collect();
            logs.sort();
            out.extend(logs);
        } else if p.exists() || p.symlink_metadata().is_ok() {
            // A link that does not resolve is one bad log among the others (skipped with
            // its reason), not the end of the whole command.
            out.push(p.clone());
        } else {
            return Err(Error::Io {
                path: p.clone(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or folder"),
            });
        }
    }
    // A log named twice (in a folder and on its own) is compared once.
    let mut seen = std::collections::HashSet::new();
    out.retain(|p| seen.insert(p.clone()));
    Ok(out)
}

/// Analyzes every log with `config` on `jobs` threads; `done` is called after each log with
/// the count so far. Logs that fail, and truncated ones, are returned as skipped; the rest in
/// the order given.
pub fn analyze_all(
    logs: &[PathBuf],
    config: &Config,
    jobs: usize,
    done: &(dyn Fn(usize) + Sync),
) -> (Vec<Run>, Vec<Skipped>) {
    let next = AtomicUsize::new(0);
    let count = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<std::result::Result<Run, String>>>> =
        Mutex::new(vec![None; logs.len()]);
    let workers = jobs.clamp(1, logs.len().max(1));
    let labels = manifest_labels(logs);
    // One log per core: each reads its own log inline rather than with a second thread.
    let reading = if workers > 1 {
        Reading::Inline
    } else {
        Reading::Thread
    };
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(log) = logs.get(i) else { break };
                // Only coverage counts of the regions reach the comparison: per-region rows are skipped.
                // A panic is a bug of ours, but it must not take the other logs down with it.
                let analyzed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    analyze_on(log, config, &mut (), reading, false)
                }));
                let r = match analyzed {
                    Err(_) => Err("the analyzer panicked on this log (a bug: please report it)".to_string()),
                    Ok(Ok(rep)) if rep.summary.truncated => Err(
                        "truncated (no footer or /run/end): a partial run is left out of the groups"
                            .to_string(),
                    ),
                    Ok(Ok(rep)) => Ok(Run {
                        log: log.clone(),
                        label: labels.get(log).cloned(),
                        vg_histogram: vg_histogram(&rep.nodes),
                        summary: rep.summary,
                        bins: rep.bins,
                    }),
                    Ok(Err(e)) => Err(e.to_string()),
                };
                if let Ok(mut v) = slots.lock() {
                    v[i] = Some(r);
                }
                done(count.fetch_add(1, Ordering::Relaxed) + 1);
            });
        }
    });
    let mut runs = Vec::new();
    let mut skipped = Vec::new();
    let slots = slots.into_inner().unwrap_or_default();
    for (log, r) in logs.iter().zip(slots) {
        match r {
            Some(Ok(run)) => runs.push(run),
            Some(Err(reason)) => skipped.push(Skipped {
                log: log.display().to_string(),
                reason,
            }),
            None => skipped.push(Skipped {
                log: log.display().to_string(),
                reason: "not analyzed (a worker stopped)".into(),
            }),
        }
    }
    (runs, skipped)
}
