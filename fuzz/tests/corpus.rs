//! The fuzz targets on stable Rust: every seed of the corpus (`corpus/<target>/`, plus the
//! repository's own logs, problems and configs), every saved regression input
//! (`regressions/<target>/`), and seeded mutations of the seeds, each under a time limit.
//! A panic or a slow input fails the test and is saved under `target/fuzz-failures/` to be
//! added to `regressions/`. `PLANSCOPE_FUZZ_MUTATIONS` sets the mutations per seed.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn files_in(dir: &Path, ext: &[&str]) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    v.retain(|p| {
        p.is_file()
            && (ext.is_empty()
                || p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| ext.contains(&e)))
    });
    v.sort();
    v
}

/// The seeds of `target`: its corpus folder and the repository's files of that kind.
fn seeds(target: &str) -> Vec<PathBuf> {
    let repo = root().join("..");
    let mut v = files_in(&root().join("corpus").join(target), &[]);
    match target {
        "log" => {
            for version in ["1.0", "2.0", "2.1", "2.2"] {
                v.extend(files_in(
                    &repo.join("schemas/golden").join(version),
                    &["mcap"],
                ));
            }
        }
        "problem_toml" => v.extend(files_in(&repo.join("problems"), &["toml"])),
        "config" => v.push(repo.join("samples/analysis.toml")),
        _ => {}
    }
    assert!(!v.is_empty(), "no seeds for {target}");
    v
}

/// Mutations per seed, by target (logs cost most per input).
fn mutations(target: &str) -> usize {
    if let Some(n) = std::env::var("PLANSCOPE_FUZZ_MUTATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        return n;
    }
    match target {
        "log" => 150,
        _ => 600,
    }
}

/// Runs `f` on `input`; a panic or an input slower than `limit` is saved and reported.
fn check(target: &str, f: fn(&[u8]), input: &[u8], what: &str, failures: &mut Vec<String>) {
    let limit = Duration::from_secs(10);
    let t = Instant::now();
    let ok = std::panic::catch_unwind(|| f(input)).is_ok();
    let slow = t.elapsed() > limit;
    if ok && !slow {
        return;
    }
    let dir = root().join("../target/fuzz-failures").join(target);
    let _ = std::fs::create_dir_all(&dir);
    let name = format!("{:016x}", fxhash(input));
    let _ = std::fs::write(dir.join(&name), input);
    failures.push(format!(
        "{target}: {what} {} (saved as target/fuzz-failures/{target}/{name})",
        if ok { "took too long" } else { "panicked" }
    ));
}

fn fxhash(b: &[u8]) -> u64 {
    b.iter().fold(0xcbf29ce484222325u64, |h, &x| {
        (h ^ x as u64).wrapping_mul(0x100000001b3)
    })
}

fn run_target(target: &str) {
    let f = planscope_fuzz::target(target).unwrap();
    let mut failures = Vec::new();
    let mut inputs = 0;
    for r in files_in(&root().join("regressions").join(target), &[]) {
        check(
            target,
            f,
            &std::fs::read(&r).unwrap(),
            &r.display().to_string(),
            &mut failures,
        );
        inputs += 1;
    }
    for (k, s) in seeds(target).iter().enumerate() {
        let seed = std::fs::read(s).unwrap();
        check(target, f, &seed, &s.display().to_string(), &mut failures);
        for (i, m) in planscope_fuzz::mutations(&seed, k as u64, mutations(target))
            .iter()
            .enumerate()
        {
            check(
                target,
                f,
                m,
                &format!("mutation {i} of {}", s.display()),
                &mut failures,
            );
        }
        inputs += 1 + mutations(target);
    }
    assert!(
        failures.is_empty(),
        "{} of {inputs} inputs failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    eprintln!("{target}: {inputs} inputs, no panic, none slow");
}

#[test]
fn log() {
    run_target("log");
}

#[test]
fn problem_toml() {
    run_target("problem_toml");
}

#[test]
fn ompl_cfg() {
    run_target("ompl_cfg");
}

#[test]
fn mesh() {
    run_target("mesh");
}

#[test]
fn config() {
    run_target("config");
}
