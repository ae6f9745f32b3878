//! Each message type's JSON validates against its schema file, and the two name the same fields.

use planscope_schemas::*;
use serde_json::{json, Value};
use std::collections::BTreeMap;

mod examples;

use examples::examples;

fn validator(topic: &str) -> jsonschema::Validator {
    let schema = schema_for(topic).expect("topic has a schema");
    let value: Value = serde_json::from_str(schema.text).expect("schema is JSON");
    jsonschema::draft202012::new(&value).expect("schema compiles")
}

#[test]
fn every_example_validates_against_its_schema() {
    for (topic, value) in examples() {
        let errors: Vec<String> = validator(topic)
            .iter_errors(&value)
            .map(|e| e.to_string())
            .collect();
        assert!(errors.is_empty(), "{topic}: {errors:?} for {value}");
    }
}

#[test]
fn every_topic_has_an_example() {
    let ex = examples();
    for s in MESSAGE_SCHEMAS {
        assert!(
            ex.iter().any(|(t, _)| *t == s.topic),
            "no example for {}",
            s.topic
        );
    }
}

/// Field names of an object schema and its nested objects, as dotted paths.
fn schema_fields(schema: &Value, prefix: &str, out: &mut Vec<String>) {
    if let Some(props) = schema.get("properties").and_then(Value::as_object) {
        for (k, v) in props {
            let path = format!("{prefix}{k}");
            out.push(path.clone());
            schema_fields(v, &format!("{path}."), out);
        }
    }
}

fn value_fields(value: &Value, prefix: &str, out: &mut Vec<String>, open: &[&str]) {
    if let Some(obj) = value.as_object() {
        for (k, v) in obj {
            let path = format!("{prefix}{k}");
            out.push(path.clone());
            if !open.contains(&path.as_str()) {
                value_fields(v, &format!("{path}."), out, open);
            }
        }
    }
}

#[test]
fn schemas_and_types_name_the_same_fields() {
    // Over all examples of a topic, so that an optional object (null in one example) is seen
    // with its fields in another.
    let mut by_topic: BTreeMap<&str, Vec<String>> = BTreeMap::new();
    for (topic, value) in examples() {
        // Parameter maps are free-form by design.
        value_fields(
            &value,
            "",
            by_topic.entry(topic).or_default(),
            &["planner.params"],
        );
    }
    for (topic, mut b) in by_topic {
        let schema: Value = serde_json::from_str(schema_for(topic).unwrap().text).unwrap();
        let mut a = Vec::new();
        schema_fields(&schema, "", &mut a);
        a.sort();
        b.sort();
        b.dedup();
        assert_eq!(a, b, "{topic}: schema fields vs serialized fields");
    }
}

/// The schema closed to its own fields: every property required, no other allowed. Writers are
/// held to it; readers use the open schema, which lets newer minor versions add fields.
fn closed(v: &Value) -> Value {
    let mut v = v.clone();
    fn walk(v: &mut Value) {
        if let Some(obj) = v.as_object_mut() {
            if let Some(props) = obj.get("properties").and_then(Value::as_object) {
                // Writers write every field: the required ones and the nullable ones (serde
                // writes `None` as null). A field that is neither (added by a minor version with
                // a default) is written only when it differs from its default, so that older
                // runs' logs stay byte for byte what they were.
                let required: Vec<&Value> = obj
                    .get("required")
                    .and_then(Value::as_array)
                    .map(|r| r.iter().collect())
                    .unwrap_or_default();
                let nullable = |p: &Value| {
                    let null =
                        |t: &Value| t == "null" || t.get("type").is_some_and(|x| x == "null");
                    p.get("type")
                        .and_then(Value::as_array)
                        .is_some_and(|ts| ts.iter().any(null))
                        || ["anyOf", "oneOf"].iter().any(|k| {
                            p.get(*k)
                                .and_then(Value::as_array)
                                .is_some_and(|alts| alts.iter().any(null))
                        })
                };
                let names: Vec<Value> = props
                    .iter()
                    .filter(|(k, p)| required.contains(&&json!(k)) || nullable(p))
                    .map(|(k, _)| json!(k))
                    .collect();
                obj.insert("required".into(), Value::Array(names));
                obj.insert("additionalProperties".into(), json!(false));
            }
            for (k, child) in obj.iter_mut() {
                if k != "additionalProperties" {
                    walk(child);
                }
            }
        } else if let Some(items) = v.as_array_mut() {
            items.iter_mut().for_each(walk);
        }
    }
    walk(&mut v);
    v
}

fn strict_validator(topic: &str) -> jsonschema::Validator {
    let schema = schema_for(topic).expect("topic has a schema");
    let value: Value = serde_json::from_str(schema.text).expect("schema is JSON");
    jsonschema::draft202012::new(&closed(&value)).expect("closed schema compiles")
}

#[test]
fn schema_files_are_what_the_types_generate() {
    let bless = std::env::var_os("PLANSCOPE_BLESS").is_some();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas");
    for s in MESSAGE_SCHEMAS {
        let name = s.name.trim_start_matches("planscope.");
        let generated = generate(name).expect("every message type generates a schema");
        let text = serde_json::to_string_pretty(&generated).unwrap() + "\n";
        if bless {
            std::fs::write(dir.join(s.file), &text).unwrap();
        } else {
            assert_eq!(
                s.text, text,
                "schemas/schemas/{} is not what {name} generates: rerun with PLANSCOPE_BLESS=1",
                s.file
            );
        }
    }
}

#[test]
fn proto_descriptor_is_what_the_proto_file_compiles_to() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas");
    let fds = protox::Compiler::new([&dir])
        .unwrap()
        .include_source_info(false)
        .include_imports(true)
        .open_file("planscope.proto")
        .unwrap()
        .file_descriptor_set();
    let bytes = prost::Message::encode_to_vec(&fds);
    if std::env::var_os("PLANSCOPE_BLESS").is_some() {
        std::fs::write(dir.join("planscope.binpb"), &bytes).unwrap();
    } else {
        assert!(
            PROTO_DESCRIPTOR == bytes.as_slice(),
            "schemas/schemas/planscope.binpb is not what planscope.proto compiles to: rerun with PLANSCOPE_BLESS=1"
        );
    }
    // Every protobuf topic's message is in it under its schema name.
    let pool = prost_reflect::DescriptorPool::decode(PROTO_DESCRIPTOR).unwrap();
    for s in MESSAGE_SCHEMAS
        .iter()
        .filter(|s| s.encoding == Encoding::Protobuf)
    {
        let m = pool
            .get_message_by_name(s.name)
            .unwrap_or_else(|| panic!("{} missing", s.name));
        // Its fields are the JSON Schema's, by name.
        let json: Value = serde_json::from_str(s.text).unwrap();
        let mut want: Vec<String> = json["properties"]
            .as_object()
            .unwrap()
            .keys()
            .cloned()
            .collect();
        let mut got: Vec<String> = m.fields().map(|f| f.name().to_string()).collect();
        want.sort();
        got.sort();
        assert_eq!(got, want, "{}: proto and JSON Schema fields differ", s.name);
    }
}

#[test]
fn contract_file_is_what_the_crate_generates() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("contract.json");
    let text = serde_json::to_string_pretty(&planscope_schemas::contract_json()).unwrap() + "\n";
    if std::env::var_os("PLANSCOPE_BLESS").is_some() {
        std::fs::write(&path, &text).unwrap();
    }
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    assert_eq!(
        on_disk, text,
        "schemas/contract.json is not what contract_json() generates: rerun with PLANSCOPE_BLESS=1"
    );
    let v: Value = serde_json::from_str(&on_disk).unwrap();
    assert_eq!(v["topics"].as_array().unwrap().len(), MESSAGE_SCHEMAS.len());
}

#[test]
fn every_field_has_a_description() {
    fn walk(v: &Value, at: &str) {
        if let Some(props) = v.get("properties").and_then(Value::as_object) {
            for (k, p) in props {
                assert!(
                    p.get("description").is_some(),
                    "{at}.{k} has no description"
                );
                walk(p, &format!("{at}.{k}"));
            }
        }
    }
    for s in MESSAGE_SCHEMAS {
        walk(&serde_json::from_str(s.text).unwrap(), s.name);
    }
}

#[test]
fn writers_write_every_field_and_no_other() {
    for (topic, value) in examples() {
        let errors: Vec<String> = strict_validator(topic)
            .iter_errors(&value)
            .map(|e| e.to_string())
            .collect();
        assert!(errors.is_empty(), "{topic}: {errors:?} for {value}");
    }
}

#[test]
fn readers_accept_fields_of_newer_minor_versions() {
    for (topic, mut value) in examples() {
        value["added_in_a_later_minor"] = json!({"any": [1, 2]});
        assert!(validator(topic).is_valid(&value), "{topic}: open schema");
        assert!(!strict_validator(topic).is_valid(&value), "{topic}: closed");
        let bytes = serde_json::to_vec(&value).unwrap();
        match topic {
            topics::RUN_START => {
                serde_json::from_slice::<RunStart>(&bytes).unwrap();
            }
            topics::RUN_END => {
                serde_json::from_slice::<RunEnd>(&bytes).unwrap();
            }
            _ => {
                Event::from_json(topic, &bytes).unwrap().unwrap();
            }
        }
    }
}

#[test]
fn schemas_reject_wrong_messages() {
    let v = strict_validator(topics::SAMPLES);
    let good = examples()
        .into_iter()
        .find(|(t, _)| *t == topics::SAMPLES)
        .unwrap()
        .1;
    let mut missing = good.clone();
    missing.as_object_mut().unwrap().remove("valid");
    assert!(!v.is_valid(&missing));
    let mut extra = good.clone();
    extra["colour"] = json!("red");
    assert!(!v.is_valid(&extra));
    let mut negative = good;
    negative["checks"] = json!(-1);
    assert!(!v.is_valid(&negative));
}

#[test]
fn every_schema_file_has_a_type_and_a_topic() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut known: Vec<String> = MESSAGE_SCHEMAS.iter().map(|s| s.file.to_string()).collect();
    known.extend(["planscope.binpb".to_string(), "planscope.proto".to_string()]);
    known.sort();
    assert_eq!(files, known);
    for s in MESSAGE_SCHEMAS {
        let v: Value = serde_json::from_str(s.text).unwrap();
        assert_eq!(v["title"], json!(s.name));
        assert_eq!(
            v["$schema"],
            json!("https://json-schema.org/draft/2020-12/schema")
        );
    }
}

#[test]
fn events_round_trip_through_json() {
    for (topic, value) in examples() {
        let bytes = serde_json::to_vec(&value).unwrap();
        if let Some(parsed) = Event::from_json(topic, &bytes) {
            let event = parsed.unwrap();
            assert_eq!(event.topic(), topic);
            let mut out = Vec::new();
            event.write_json(&mut out).unwrap();
            assert_eq!(serde_json::from_slice::<Value>(&out).unwrap(), value);
        }
    }
}

#[test]
fn major_version_parses() {
    assert_eq!(major_version(SCHEMA_VERSION), Some(SCHEMA_MAJOR));
    assert_eq!(major_version("2.0.1"), Some(2));
    assert_eq!(major_version("x"), None);
}

/// splitmix64: a fixed stream of test bits, no RNG dependency needed.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[test]
fn configurations_survive_the_log_bit_for_bit() {
    // serde_json's default float parser is off by an ulp on values like the first one (a
    // rigid-maze sample's y); the analyzer must read back exactly what the planner recorded.
    let mut values = vec![
        -13.847337605317199,
        0.1 + 0.2,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
    ];
    for i in 0..20_000u64 {
        let bits = mix(i);
        // Half of them uniform in a planner's typical range, half any finite double.
        let v = if i % 2 == 0 {
            (bits >> 11) as f64 / (1u64 << 53) as f64 * 40.0 - 20.0
        } else {
            f64::from_bits(bits)
        };
        if v.is_finite() {
            values.push(v);
        }
    }
    for chunk in values.chunks(7) {
        let sample = Event::Sample(Sample {
            id: 1,
            iteration: 1,
            config: chunk.to_vec(),
            valid: true,
            purpose: "node".into(),
            checks: 1,
        });
        let mut out = Vec::new();
        sample.write_json(&mut out).unwrap();
        let back = Event::from_json(topics::SAMPLES, &out).unwrap().unwrap();
        let Event::Sample(back) = back else {
            panic!("not a sample")
        };
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&back.config),
            bits(chunk),
            "{}",
            String::from_utf8_lossy(&out)
        );
    }
}

#[test]
fn shipped_builds_parse_floats_exactly() {
    // The test above runs with jsonschema's features, which include float_roundtrip; this one
    // checks that the binary users build gets it without any dev-dependency.
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = std::process::Command::new(cargo)
        .current_dir(root)
        .args([
            "tree",
            "--frozen",
            "-p",
            "planscope",
            "-e",
            "normal,features",
        ])
        .args(["-i", "serde_json"])
        .output()
        .expect("cargo runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("serde_json feature \"float_roundtrip\""),
        "serde_json without float_roundtrip in normal builds:\n{text}"
    );
}

#[test]
fn a_stop_reason_of_a_newer_minor_version_reads_as_other() {
    use planscope_schemas::StopReason;
    let r: StopReason = serde_json::from_str("\"exhausted\"").unwrap();
    assert_eq!(r, StopReason::Other);
    let r: StopReason = serde_json::from_str("\"planner\"").unwrap();
    assert_eq!(r, StopReason::Planner);
}
