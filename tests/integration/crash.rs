//! Logs that survive: recorders killed with SIGKILL at pseudo-random moments leave logs that
//! read up to their last complete chunk, and the whole records of a chunk the kill cut (checked
//! against the mcap crate's own reader), and
//! cut, padded or damaged files are read or refused with one clear line, never a panic.

use super::{bin, fails, ok, record};
use planscope_analyzer::reader::LogReader;
use std::path::Path;
use std::time::{Duration, Instant};

/// Messages the official mcap reader yields before its first error: every message of every
/// complete chunk, and of a chunk the end of the file cuts, those whose records are whole.
fn mcap_messages(path: &Path) -> u64 {
    let bytes = std::fs::read(path).unwrap();
    let mut n = 0;
    let Ok(stream) = mcap::MessageStream::new(&bytes) else {
        return 0;
    };
    for m in stream {
        if m.is_err() {
            break;
        }
        n += 1;
    }
    n
}

/// Every message our reader yields (`/run/start` included), and the last log time.
fn our_messages(path: &Path) -> (u64, u64, bool) {
    let mut r = LogReader::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut last = 0;
    while let Some(item) = r.next_item().unwrap() {
        if let planscope_analyzer::reader::Item::Event { log_time, .. } = item {
            last = log_time;
        }
    }
    (r.counts().values().sum(), last, r.truncated)
}

/// A small logical-clock log of planar-box, its bytes and its message count.
fn small_log(dir: &Path, nodes: u64) -> (std::path::PathBuf, Vec<u8>, u64) {
    let log = record(
        dir,
        "planar-box",
        "basic-prm",
        nodes,
        &["--clock", "logical"],
    );
    let bytes = std::fs::read(&log).unwrap();
    let n = our_messages(&log).0;
    (log, bytes, n)
}

/// `planscope analyze LOG --out OUT`.
fn analyze_into(log: &Path, out: &Path) -> std::process::Output {
    bin()
        .args(["analyze", log.to_str().unwrap(), "--out"])
        .arg(out)
        .output()
        .unwrap()
}

/// `planscope record` of a Basic-PRM run on rigid-maze too long to end by itself (its seed,
/// output and the rest are the caller's).
fn long_record() -> std::process::Command {
    let mut c = super::maze_prm();
    c.args(["--nodes", "1000000"]);
    c
}

/// Where the summary section starts, from the footer (opcode, length, summary start, summary
/// offset start, CRC, then the end magic).
fn summary_start(bytes: &[u8]) -> usize {
    let footer = bytes.len() - 8 - 29;
    u64::from_le_bytes(bytes[footer + 9..footer + 17].try_into().unwrap()) as usize
}

#[test]
#[cfg_attr(
    not(feature = "replication"),
    ignore = "24 kills and their analyses, over a minute: cargo test --features replication (.ci/run does)"
)]
fn recorders_killed_at_any_moment_leave_readable_logs() {
    let dir = tempfile::tempdir().unwrap();
    // A fixed sequence of delays (an LCG): spread over the first 1.6 s, some in the very first
    // milliseconds, where the process may not have written anything yet.
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut readable = 0;
    let started = Instant::now();
    for i in 0..24 {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let delay = Duration::from_millis((x >> 33) % 1600);
        let path = dir.path().join(format!("killed-{i}.mcap"));
        let t0 = Instant::now();
        let mut child = long_record()
            .args(["--seed", &i.to_string(), "-o"])
            .arg(&path)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(delay);
        child.kill().unwrap();
        let since_spawn = t0.elapsed();
        child.wait().unwrap();
        let len = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        if len == 0 {
            // Killed before the log was created: nothing was recorded, nothing is lost.
            // (A busy CI machine can take a while to start a process.)
            assert!(
                delay < Duration::from_millis(1200),
                "{i}: no log after {delay:?}"
            );
            continue;
        }
        let (ours, last, truncated) = our_messages(&path);
        assert!(truncated, "{i}: a killed log must read as truncated");
        assert_eq!(
            ours,
            mcap_messages(&path),
            "{i}: messages of complete chunks and of a cut one"
        );
        // Chunks are flushed at least once a second under the wall clock; the time since the
        // spawn also holds the process start and the problem load, longer when CI is busy.
        let lost = since_spawn.saturating_sub(Duration::from_nanos(last));
        assert!(
            lost < Duration::from_millis(3000),
            "{i}: {lost:?} of run lost"
        );
        readable += 1;
        // A killed log analyzes.
        let out = dir.path().join(format!("a{i}"));
        ok(&[
            "analyze",
            path.to_str().unwrap(),
            "--set",
            "global.diameter=sweep",
            "--out",
            out.to_str().unwrap(),
        ]);
        // Checked: 24 logs and their analyses would hold hundreds of megabytes at once.
        std::fs::remove_dir_all(&out).unwrap();
        std::fs::remove_file(&path).unwrap();
    }
    assert!(
        readable >= 14,
        "only {readable} of 24 killed runs left a log"
    );
    assert!(started.elapsed() < Duration::from_secs(240));
}

/// Offsets and lengths (opcode and length included) of the top-level chunk records of a
/// complete log's data section.
fn chunks(bytes: &[u8]) -> Vec<(usize, usize)> {
    let (mut at, end, mut out) = (8, summary_start(bytes), Vec::new());
    while at < end {
        let len = 9 + u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        if bytes[at] == 0x06 {
            out.push((at, len));
        }
        at += len;
    }
    out
}

/// A recorder killed while it wrote a chunk leaves the chunk's real lengths and part of its
/// data: every record its data holds whole is read, as many as the mcap crate's reader yields.
#[test]
fn a_chunk_cut_by_the_end_of_the_file_yields_its_whole_records() {
    let dir = tempfile::tempdir().unwrap();
    let (_, bytes, _) = small_log(dir.path(), 1500);
    let chunks = chunks(&bytes);
    assert!(chunks.len() >= 3, "{} chunks", chunks.len());
    // The last chunk but one: a full one, after the one that holds /run/start.
    let (at, len) = chunks[chunks.len() - 2];
    let before_path = dir.path().join("before.mcap");
    std::fs::write(&before_path, &bytes[..at]).unwrap();
    let (before, _, _) = our_messages(&before_path);
    for share in [0.5, 0.9] {
        let cut_at = at + (len as f64 * share) as usize;
        let p = dir.path().join(format!("cut-{share}.mcap"));
        std::fs::write(&p, &bytes[..cut_at]).unwrap();
        let mut r = LogReader::open(&p).unwrap();
        while r.next_item().unwrap().is_some() {}
        let ours: u64 = r.counts().values().sum();
        assert!(r.truncated, "{share}");
        assert_eq!(
            ours,
            mcap_messages(&p),
            "{share}: as the mcap crate reads it"
        );
        assert!(
            ours > before,
            "{share}: {ours} messages, {before} before the cut chunk"
        );
        assert_eq!(r.salvaged, ours - before, "{share}");
        let err =
            String::from_utf8_lossy(&analyze_into(&p, &dir.path().join("o")).stderr).into_owned();
        assert!(
            err.contains(&format!("{} messages of the chunk", r.salvaged)),
            "{err}"
        );
    }
    // A cut chunk whose length is absurd is not allocated: the log ends in front of it.
    let mut bad = bytes[..at + len / 2].to_vec();
    bad[at + 1..at + 9].copy_from_slice(&(1u64 << 40).to_le_bytes());
    let p = dir.path().join("absurd.mcap");
    std::fs::write(&p, &bad).unwrap();
    let (ours, _, truncated) = our_messages(&p);
    assert!(truncated);
    assert_eq!(ours, before);
}

/// A log with its summary cut off and, appended, a chunk whose lengths are still the
/// placeholders an older recorder left while it wrote the chunk in place.
#[test]
fn an_unfinished_chunk_ends_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let (_, bytes, complete) = small_log(dir.path(), 200);
    // The data section without its DataEnd record (opcode, length, CRC).
    let data_end = summary_start(&bytes) - (1 + 8 + 4);
    let mut cut = bytes[..data_end].to_vec();
    cut.push(0x06);
    cut.extend_from_slice(&u64::MAX.to_le_bytes());
    for _ in 0..4 {
        cut.extend_from_slice(&u64::MAX.to_le_bytes());
    }
    cut.extend_from_slice(&4u32.to_le_bytes());
    cut.extend_from_slice(b"zstd");
    cut.extend_from_slice(&[0x28, 0xb5, 0x2f, 0xfd, 1, 2, 3]);
    let p = dir.path().join("placeholder.mcap");
    std::fs::write(&p, &cut).unwrap();
    let (ours, _, truncated) = our_messages(&p);
    assert!(truncated);
    assert_eq!(ours, complete, "every message of the complete chunks");
    let err = String::from_utf8_lossy(&analyze_into(&p, &dir.path().join("o")).stderr).into_owned();
    assert!(err.contains("truncated"), "{err}");
}

#[test]
fn trailing_data_and_a_damaged_summary_only_warn() {
    let dir = tempfile::tempdir().unwrap();
    let (_, bytes, want) = small_log(dir.path(), 100);

    let twice = dir.path().join("twice.mcap");
    std::fs::write(&twice, [bytes.clone(), bytes.clone()].concat()).unwrap();
    let o = analyze_into(&twice, &dir.path().join("t"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("a second log appended"), "{err}");
    assert_eq!(our_messages(&twice).0, want);
    // info shows the same warning (issue 29, case 19).
    let o = super::run(&["info", twice.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && err.contains("a second log appended"),
        "{err}"
    );

    // A flipped byte in the summary's first record length (right after DataEnd).
    let mut bad = bytes.clone();
    bad[summary_start(&bytes) + 8] ^= 0x40;
    let p = dir.path().join("summary.mcap");
    std::fs::write(&p, &bad).unwrap();
    let o = analyze_into(&p, &dir.path().join("s"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("summary section is damaged"), "{err}");
    let (n, _, truncated) = our_messages(&p);
    assert_eq!((n, truncated), (want, false));
}

#[test]
fn lengths_past_the_file_neither_allocate_nor_hang() {
    let dir = tempfile::tempdir().unwrap();
    let (_, bytes, _) = small_log(dir.path(), 100);
    // Record lengths of the first records after the magic: 2^64-1, 2^63, 2^40.
    for (k, len) in [u64::MAX, 1 << 63, 1 << 40].into_iter().enumerate() {
        let mut bad = bytes.clone();
        bad[9..17].copy_from_slice(&len.to_le_bytes());
        let p = dir.path().join(format!("len{k}.mcap"));
        std::fs::write(&p, &bad).unwrap();
        let t = Instant::now();
        let o = analyze_into(&p, &dir.path().join("x"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{len}: {err}");
        assert!(
            !err.contains("panicked") && !err.contains("memory allocation"),
            "{err}"
        );
        assert!(t.elapsed() < Duration::from_secs(10));
    }
}

#[cfg(unix)]
#[test]
fn a_fifo_is_refused_not_waited_on() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.mcap");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        assert!(std::env::var_os("CI").is_none(), "mkfifo is missing");
        return;
    }
    fails(
        &["analyze", fifo.to_str().unwrap()],
        &["not a regular file"],
    );
}

#[cfg(unix)]
#[test]
fn sigterm_and_sighup_finish_the_log() {
    let dir = tempfile::tempdir().unwrap();
    for signal in ["TERM", "HUP", "INT"] {
        let path = dir.path().join(format!("{signal}.mcap"));
        let mut child = long_record()
            .arg("-o")
            .arg(&path)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(700));
        let sent = std::process::Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        // Finished, and the exit says it was interrupted (130, as after Ctrl-C).
        assert_eq!(status.code(), Some(130), "{signal}: {status:?}");
        let r = planscope_analyzer::replay::analyze(&path, &Default::default()).unwrap();
        assert!(!r.summary.truncated, "{signal}: the log was not finished");
        let end = r.summary.run_end.unwrap();
        assert_eq!(
            end.stop_reason,
            planscope_schemas::StopReason::Interrupted,
            "{signal}"
        );
    }
}

/// serial-spring-98 at the finest resolution its longest motion allows (a million steps):
/// one motion check of its 98 links takes seconds, longer than any time limit below.
fn slow_motions(dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/serial-spring-98.toml"),
    )
    .unwrap();
    assert!(text.contains("\nresolution = 2.0\n"));
    let path = dir.join("fine-spring.toml");
    std::fs::write(
        &path,
        text.replace("\nresolution = 2.0\n", "\nresolution = 0.2\n"),
    )
    .unwrap();
    path
}

#[test]
fn time_limits_and_signals_end_a_run_inside_a_motion_check() {
    let dir = tempfile::tempdir().unwrap();
    let problem = slow_motions(dir.path());
    let end_of = |log: &Path| {
        let r = planscope_analyzer::replay::analyze(log, &Default::default()).unwrap();
        assert!(!r.summary.truncated, "{}: not finished", log.display());
        r.summary.run_end.unwrap()
    };
    for planner in ["basic-prm", "rrt-connect"] {
        // Without motions that give up, these runs took 31 s and 4 s (release build).
        let log = dir.path().join(format!("{planner}-time.mcap"));
        let t = Instant::now();
        let o = bin()
            .args(["record", "--problem"])
            .arg(&problem)
            .args(["--planner", planner, "--time", "0.5", "-o"])
            .arg(&log)
            .output()
            .unwrap();
        let took = t.elapsed();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            took < Duration::from_secs(8),
            "{planner}: --time 0.5 took {took:?}"
        );
        let end = end_of(&log);
        assert_eq!(
            end.stop_reason,
            planscope_schemas::StopReason::Time,
            "{planner}"
        );

        let log = dir.path().join(format!("{planner}-term.mcap"));
        let mut child = bin()
            .args(["record", "--problem"])
            .arg(&problem)
            .args(["--planner", planner, "--nodes", "1000", "-o"])
            .arg(&log)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(1500));
        let t = Instant::now();
        assert!(std::process::Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .unwrap()
            .success());
        assert_eq!(child.wait().unwrap().code(), Some(130), "{planner}");
        let took = t.elapsed();
        assert!(
            took < Duration::from_secs(5),
            "{planner}: SIGTERM took {took:?}"
        );
        let end = end_of(&log);
        assert_eq!(end.stop_reason, planscope_schemas::StopReason::Interrupted);
    }
}

/// A small tmpfs at `dir` (root only), or `None`.
#[cfg(target_os = "linux")]
fn small_disk(dir: &Path, size: &str) -> Option<()> {
    let ok = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
        .arg(dir)
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    ok.then_some(())
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_stops_the_run_at_once_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let disk = dir.path().join("disk");
    std::fs::create_dir(&disk).unwrap();
    let started = Instant::now();
    if small_disk(&disk, "2m").is_some() {
        let log = disk.join("full.mcap");
        let o = long_record().arg("-o").arg(&log).output().unwrap();
        let recording = started.elapsed();
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        // What was written before the disk filled reads as a truncated log.
        let r = planscope_analyzer::replay::analyze(&log, &Default::default());
        // An analysis onto the full disk leaves no partial or temporary file.
        let out = disk.join("analysis");
        let a = analyze_into(&log, &out);
        let left: Vec<_> = std::fs::read_dir(&out)
            .map(|d| d.flatten().map(|e| e.file_name()).collect())
            .unwrap_or_default();
        let _ = std::process::Command::new("umount").arg(&disk).status();
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("No space left on device"), "{err}");
        assert!(recording < Duration::from_secs(20), "kept planning");
        let r = r.unwrap();
        assert!(r.summary.truncated && r.summary.nodes > 0);
        assert_eq!(a.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&a.stderr).contains("No space left on device"));
        assert!(left.is_empty(), "left behind: {left:?}");
    } else {
        // No tmpfs to be had (not root): a full disk cannot be made here, and /dev/full, a
        // device, is refused as an output before any work.
        let o = long_record().args(["-o", "/dev/full"]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("not a regular file"), "{err}");
        eprintln!("no tmpfs: the full disk itself was not tested");
    }
}
