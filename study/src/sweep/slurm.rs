//! A sweep as Slurm jobs: an array job whose tasks each run one shard of the manifest
//! (`planscope sweep --shard` reads the array's variables), then an `afterok` job that runs
//! `planscope compare`, and a script that submits both.

use super::Manifest;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// How the jobs are shaped.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    /// Array tasks (default: one per run, at most 100).
    pub tasks: Option<usize>,
    /// Cores per task (each runs that many runs at a time).
    pub cpus: usize,
    /// Time limit per task, `HH:MM:SS`.
    pub time: String,
    /// Extra `#SBATCH` lines for both jobs (`--partition=short`).
    pub sbatch: Vec<String>,
}

/// The scripts of one sweep.
#[derive(Debug, Clone)]
pub struct SlurmScripts {
    /// Array tasks of the runs' job.
    pub tasks: usize,
    /// `(file name, text)`: `runs.sbatch`, `compare.sbatch`, `submit.sh`.
    pub files: Vec<(&'static str, String)>,
}

/// Shell-quotes `s` for the scripts.
fn quote(s: &Path) -> String {
    format!("'{}'", s.display().to_string().replace('\'', r"'\''"))
}

/// The scripts that run sweep `m` (read from `manifest`) into `out` with the program `exe`;
/// the paths are written as given, so give absolute ones. Refuses an option with a control
/// character: a line break would end the `#SBATCH` line and run the rest as a command.
pub fn scripts(
    m: &Manifest,
    manifest: &Path,
    out: &Path,
    exe: &Path,
    o: &SlurmOptions,
) -> Result<SlurmScripts> {
    for (flag, v) in
        std::iter::once(("--slurm-time", &o.time)).chain(o.sbatch.iter().map(|s| ("--sbatch", s)))
    {
        if v.chars().any(char::is_control) {
            return Err(Error::Usage(format!(
                "{flag} {v:?}: a control character (a line break?) in a Slurm option"
            )));
        }
    }
    let tasks = o
        .tasks
        .unwrap_or(m.runs.len().min(100))
        .clamp(1, m.runs.len().max(1));
    let logs = quote(&out.join("slurm"));
    let (exe, cpus, time) = (quote(exe), o.cpus.max(1), &o.time);
    let extra: String = o.sbatch.iter().map(|s| format!("#SBATCH {s}\n")).collect();
    let name = &m.name;
    let runs = format!(
        "#!/bin/bash\n\
         # Runs of sweep '{name}' ({n} runs in {tasks} array tasks); written by planscope sweep --emit-slurm.\n\
         #SBATCH --job-name={name}-runs\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --time={time}\n\
         #SBATCH --output={logs}/runs-%A_%a.out\n\
         {extra}\
         set -euo pipefail\n\
         # --shard with no value reads SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT.\n\
         exec {exe} sweep {manifest} --out {out} --shard --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\"\n",
        n = m.runs.len(),
        last = tasks - 1,
        manifest = quote(manifest),
        out = quote(out),
    );
    let compare = format!(
        "#!/bin/bash\n\
         # Comparison of sweep '{name}', after every array task succeeded.\n\
         #SBATCH --job-name={name}-compare\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --time={time}\n\
         #SBATCH --output={logs}/compare-%j.out\n\
         {extra}\
         set -euo pipefail\n\
         exec {exe} compare {out} --out {cmp} --plots --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\"\n",
        out = quote(out),
        cmp = quote(&out.join("compare")),
    );
    let submit = format!(
        "#!/bin/bash\n\
         # Submits the runs as an array job, then the comparison once all of them succeeded.\n\
         set -euo pipefail\n\
         cd {logs}\n\
         runs=$(sbatch --parsable runs.sbatch)\n\
         sbatch --dependency=afterok:\"${{runs%%;*}}\" compare.sbatch\n",
    );
    Ok(SlurmScripts {
        tasks,
        files: vec![
            ("runs.sbatch", runs),
            ("compare.sbatch", compare),
            ("submit.sh", submit),
        ],
    })
}

/// Writes the scripts of sweep `m` into `out/slurm` (executable) and its `manifest.json` into
/// `out`, with `out` and `manifest` made absolute; returns the scripts' folder and tasks.
pub fn emit(
    m: &Manifest,
    manifest: &Path,
    out: &Path,
    o: &SlurmOptions,
) -> Result<(PathBuf, usize)> {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let exe = std::env::current_exe().unwrap_or_else(|_| PathBuf::from("planscope"));
    let s = scripts(m, &abs(manifest), &abs(out), &exe, o)?;
    let dir = out.join("slurm");
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    for (name, text) in &s.files {
        let p = dir.join(name);
        planscope_recorder::problems::files::write_atomic(&p, text.as_bytes())
            .map_err(|e| Error::io(&p, e))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755));
        }
    }
    let json = out.join("manifest.json");
    planscope_recorder::problems::files::write_atomic(&json, m.to_json(&abs(out)).as_bytes())
        .map_err(|e| Error::io(&json, e))?;
    Ok((dir, s.tasks))
}
