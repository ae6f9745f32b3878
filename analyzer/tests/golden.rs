//! The golden corpus (`schemas/golden/<version>/`): logs of every contract version, each with
//! the analyses that the planscope of that version wrote. Today's analyzer must read every one
//! and write the same files, so an old version stays readable and its results stay put.
//! Also: a log whose every message carries a field of a newer minor version, and which has a
//! topic this reader does not know, analyzes to the same outputs as the original.

use mcap::records::MessageHeader;
use planscope_analyzer::config::Config;
use planscope_analyzer::replay::analyze;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn golden() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../schemas/golden")
}

/// The output files of an analysis, with the log's path in summary.json reduced to its name
/// (the corpus was written from inside its folder).
fn outputs(dir: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if name == "sets.txt" {
            continue;
        }
        let mut text = std::fs::read_to_string(&p).unwrap();
        if name == "summary.json" {
            text = text
                .lines()
                .map(|l| match l.trim_start().strip_prefix("\"log\": ") {
                    Some(v) => {
                        let v = v.trim_end_matches(',').trim_matches('"');
                        let file = Path::new(v).file_name().unwrap().to_string_lossy();
                        format!("  \"log\": \"{file}\",")
                    }
                    None => l.to_string(),
                })
                .collect::<Vec<_>>()
                .join("\n");
        }
        out.insert(name, text);
    }
    out
}

/// The analysis defaults the corpus was written with (contract 1.0 to 2.1, analyzers before
/// the seed's defaults: hop diameters by bounded sweeps, the stay-below stage rule, p = 0).
/// A case's `sets.txt` applies on top of them; cases named `now-*`, and every case of the 2.2
/// corpus on, use today's defaults.
const CORPUS_DEFAULTS: &[&str] = &[
    "global.diameter=sweep",
    "global.diameter_weight=hops",
    "stages.rule=stay-below",
    "node.expansion_probability=0",
];

/// The default the corpora 2.2 to 3.0 were written with and today's does not keep: diameters
/// weighted by motion length (the text's interpolation steps are the default since).
const LENGTH_DEFAULTS: &[&str] = &["global.diameter_weight=length"];

fn case_sets(case: &Path) -> Vec<String> {
    let named = case.file_name().unwrap().to_string_lossy();
    let version = case
        .parent()
        .and_then(Path::parent)
        .and_then(Path::file_name)
        .map(|v| v.to_string_lossy().to_string());
    let version = version.as_deref().unwrap_or("");
    let pins: &[&str] = if named.starts_with("now-") {
        &[]
    } else if ["1.0", "2.0", "2.1"].contains(&version) {
        CORPUS_DEFAULTS
    } else {
        LENGTH_DEFAULTS
    };
    pins.iter()
        .map(|s| s.to_string())
        .chain(
            std::fs::read_to_string(case.join("sets.txt"))
                .unwrap()
                .lines()
                .map(String::from),
        )
        .collect()
}

/// Whether every column of the CSV `want` is in `got` with the same values, row for row (later
/// analyzers may add columns); the first difference otherwise.
fn csv_contains(got: &str, want: &str) -> Result<(), String> {
    let table = |t: &str| -> Vec<Vec<String>> {
        t.lines()
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    let (g, w) = (table(got), table(want));
    if g.len() != w.len() {
        return Err(format!("{} rows, the corpus has {}", g.len(), w.len()));
    }
    let (Some(gh), Some(wh)) = (g.first(), w.first()) else {
        return Ok(());
    };
    for (wi, name) in wh.iter().enumerate() {
        let gi = gh
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("column {name} missing"))?;
        for (row, (gr, wr)) in g.iter().zip(&w).enumerate().skip(1) {
            if gr.get(gi) != wr.get(wi) {
                return Err(format!(
                    "row {row}, column {name}: {:?} != {:?}",
                    gr.get(gi),
                    wr.get(wi)
                ));
            }
        }
    }
    Ok(())
}

fn analyze_into(log: &Path, sets: &[String], out: &Path) {
    let cfg = Config::load(None, sets).unwrap();
    let report = analyze(log, &cfg).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
    report.write(out).unwrap();
}

#[test]
fn every_version_of_the_corpus_analyzes_as_it_did() {
    let mut checked = Vec::new();
    let mut versions: Vec<PathBuf> = std::fs::read_dir(golden())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    versions.sort();
    for version in versions {
        let mut logs: Vec<PathBuf> = std::fs::read_dir(&version)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
            .collect();
        logs.sort();
        for log in logs {
            let expected = log.with_extension("");
            for case in std::fs::read_dir(&expected).unwrap() {
                let case = case.unwrap().path();
                let sets = case_sets(&case);
                let tmp = tempfile::tempdir().unwrap();
                analyze_into(&log, &sets, tmp.path());
                let (want, got) = (outputs(&case), outputs(tmp.path()));
                // Later analyzers may write more files; every file the corpus has must be there.
                let missing: Vec<&String> = want.keys().filter(|k| !got.contains_key(*k)).collect();
                assert!(missing.is_empty(), "{}: no {missing:?}", case.display());
                for (name, text) in &want {
                    if name == "summary.json" {
                        // Later analyzers may add keys to the summary; every key the corpus
                        // has must keep its value.
                        let (w, g): (serde_json::Value, serde_json::Value) = (
                            serde_json::from_str(text).unwrap(),
                            serde_json::from_str(&got[name]).unwrap(),
                        );
                        if let Err(at) = contains(&g, &w, String::new()) {
                            panic!(
                                "{}/summary.json differs from the corpus at {at}",
                                case.display()
                            );
                        }
                        continue;
                    }
                    if name.ends_with(".csv") {
                        if let Err(at) = csv_contains(&got[name], text) {
                            panic!("{}/{name} differs from the corpus: {at}", case.display());
                        }
                        continue;
                    }
                    assert!(
                        &got[name] == text,
                        "{}/{name} differs from the corpus",
                        case.display()
                    );
                }
                checked.push(case);
            }
        }
    }
    // 1.0, 2.0 and 2.1, two logs each, four configurations.
    assert!(checked.len() >= 12, "only {} golden cases", checked.len());
}

/// Whether `got` has every key of `want` (recursively) with the same value; the path of the
/// first difference otherwise.
fn contains(got: &serde_json::Value, want: &serde_json::Value, at: String) -> Result<(), String> {
    use serde_json::Value;
    match (got, want) {
        (Value::Object(g), Value::Object(w)) => {
            for (k, wv) in w {
                let gv = g.get(k).ok_or_else(|| format!("{at}.{k} (missing)"))?;
                contains(gv, wv, format!("{at}.{k}"))?;
            }
            Ok(())
        }
        _ if got == want => Ok(()),
        _ => Err(format!("{at}: {got} != {want}")),
    }
}

/// Copies `src` with a field of a newer minor version added to every message (JSON or
/// protobuf) and one message on an unknown topic after each `/nodes` message.
fn extended(src: &Path, dst: &Path) {
    let bytes = std::fs::read(src).unwrap();
    let mut w = mcap::WriteOptions::new()
        .profile("planscope")
        .create(std::io::BufWriter::new(std::fs::File::create(dst).unwrap()))
        .unwrap();
    let mut channels = BTreeMap::new();
    let vendor = w
        .add_schema("vendor.Note", "jsonschema", br#"{"type":"object"}"#)
        .and_then(|s| w.add_channel(s, "/vendor/notes", "json", &BTreeMap::new()))
        .unwrap();
    // Attachments and metadata first, where a planscope writer puts them.
    for a in mcap::read::LinearReader::new(&bytes).unwrap() {
        match a.unwrap() {
            mcap::records::Record::Attachment { header, data, .. } => {
                w.attach(&mcap::Attachment {
                    log_time: header.log_time,
                    create_time: header.create_time,
                    name: header.name.clone(),
                    media_type: header.media_type.clone(),
                    data: data.into_owned().into(),
                })
                .unwrap();
            }
            mcap::records::Record::Metadata(m) => w.write_metadata(&m).unwrap(),
            _ => {}
        }
    }
    let mut sequence = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let ch = &m.channel;
        let id = *channels.entry(ch.id).or_insert_with(|| {
            let schema = ch.schema.as_ref().unwrap();
            let s = w
                .add_schema(&schema.name, &schema.encoding, &schema.data)
                .unwrap();
            w.add_channel(s, &ch.topic, &ch.message_encoding, &ch.metadata)
                .unwrap()
        });
        let data = if ch.message_encoding == "protobuf" {
            // Field 15 (a string) and field 16 (a varint): numbers this version does not use.
            let mut d = m.data.to_vec();
            d.extend_from_slice(&[15 << 3 | 2, 3, b'n', b'e', b'w', 0x80, 0x01, 42]);
            d
        } else {
            let mut v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            v["added_in_2_1"] = serde_json::json!({"note": "from a newer writer", "n": [1, 2]});
            serde_json::to_vec(&v).unwrap()
        };
        sequence += 1;
        let header = |channel_id, sequence| MessageHeader {
            channel_id,
            sequence,
            log_time: m.log_time,
            publish_time: m.publish_time,
        };
        w.write_to_known_channel(&header(id, sequence), &data)
            .unwrap();
        if ch.topic == "/nodes" {
            sequence += 1;
            w.write_to_known_channel(&header(vendor, sequence), br#"{"text":"hello"}"#)
                .unwrap();
        }
    }
    w.finish().unwrap();
}

#[test]
fn fields_and_topics_of_newer_minor_versions_change_nothing() {
    for (version, stem) in [
        ("2.0", "rigid-windows-basic-prm"),
        ("2.0", "planar-box-rrt-connect"),
        ("3.0", "rigid-windows-basic-prm"),
        ("3.0", "planar-box-rrt-connect"),
    ] {
        let log = golden().join(version).join(format!("{stem}.mcap"));
        let tmp = tempfile::tempdir().unwrap();
        let ext = tmp.path().join(format!("{stem}.mcap"));
        extended(&log, &ext);
        let sets = vec!["node.expansion_probability=0.5".to_string()];
        let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
        analyze_into(&log, &sets, &a);
        analyze_into(&ext, &sets, &b);
        let (mut want, mut got) = (outputs(&a), outputs(&b));
        let (ws, gs) = (
            want.remove("summary.json").unwrap(),
            got.remove("summary.json").unwrap(),
        );
        assert_eq!(want, got, "{stem}");
        let without_hash = |s: &str| {
            s.lines()
                .filter(|l| !l.contains("\"log_sha256\""))
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert_ne!(ws, gs, "{stem}: the hashes of the two logs must differ");
        assert_eq!(without_hash(&ws), without_hash(&gs), "{stem}");
    }
}

#[test]
fn a_log_in_memory_analyzes_as_its_file_does() {
    let mut logs: Vec<PathBuf> = std::fs::read_dir(golden())
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_dir())
        .flat_map(|v| std::fs::read_dir(v.path()).unwrap().flatten())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    logs.sort();
    assert!(logs.len() >= 10, "{logs:?}");
    for log in logs {
        let config = Config::default();
        let file = analyze(&log, &config).unwrap();
        let bytes = std::fs::read(&log).unwrap();
        let memory =
            planscope_analyzer::replay::analyze_bytes(&log, bytes.clone(), &config, true).unwrap();
        assert_eq!(memory.bins_csv(), file.bins_csv(), "{}", log.display());
        assert_eq!(memory.nodes_csv(), file.nodes_csv(), "{}", log.display());
        assert_eq!(
            memory.regions_csv(),
            file.regions_csv(),
            "{}",
            log.display()
        );
        assert_eq!(
            memory.summary_json(),
            file.summary_json(),
            "{}",
            log.display()
        );
        // A cut copy reads as the cut file does: truncated, up to its last whole chunk.
        let cut = bytes[..bytes.len() * 2 / 3].to_vec();
        let dir = tempfile::tempdir().unwrap();
        let cut_file = dir.path().join("cut.mcap");
        std::fs::write(&cut_file, &cut).unwrap();
        let from_file = analyze(&cut_file, &config).map(|r| r.bins_csv());
        let from_memory = planscope_analyzer::replay::analyze_bytes(&cut_file, cut, &config, true)
            .map(|r| r.bins_csv());
        assert_eq!(
            from_memory.map_err(|e| e.to_string()),
            from_file.map_err(|e| e.to_string()),
            "{}",
            log.display()
        );
    }
}

/// A stage crossing names the node at which its rule fired: the `nodes` of the crossing bin's
/// own row of bins.csv, whose rates of change are below the threshold (first-fall) while the
/// row before is not below it there (it was one bin early: the nodes at the bin's start).
#[test]
fn crossings_report_the_node_their_rule_fired_at() {
    let log = golden().join("2.3/rigid-maze-basic-prm-stop-at.mcap");
    let tmp = tempfile::tempdir().unwrap();
    analyze_into(&log, &[], tmp.path());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("summary.json")).unwrap())
            .unwrap();
    let bins = std::fs::read_to_string(tmp.path().join("bins.csv")).unwrap();
    let mut lines = bins.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (nodes, dmax, dsum) = (
        col("nodes"),
        col("delta_max_diameter"),
        col("delta_sum_diameter"),
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let mut checked = 0;
    for c in summary["stages_first_fall"].as_array().unwrap() {
        let Some(bin) = c["bin"].as_u64() else {
            continue;
        };
        let (b, t) = (bin as usize, c["threshold"].as_f64().unwrap());
        assert_eq!(c["nodes"].as_f64().unwrap(), rows[b][nodes], "{c}");
        assert!(rows[b][dmax] < t && rows[b][dsum] < t, "{c}: {:?}", rows[b]);
        assert!(rows[b][nodes] > rows[b - 1][nodes]);
        checked += 1;
    }
    assert!(checked >= 2, "{summary}");
}
