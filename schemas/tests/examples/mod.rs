//! One message of every kind, filled in field by field: the contract tests' fixtures.

use planscope_schemas::*;
use serde_json::{json, Value};
use std::collections::BTreeMap;

pub fn run_start() -> RunStart {
    RunStart {
        schema_version: SCHEMA_VERSION.into(),
        planner: PlannerInfo {
            name: "basic-prm".into(),
            params: BTreeMap::from([("k".to_string(), json!(20))]),
            expansion_step: None,
        },
        problem: ProblemInfo {
            name: "planar".into(),
            sha256: "ab".repeat(32),
            attachment: "problem/planar.toml".into(),
            dof: 2,
            dof_names: vec!["x".into(), "y".into()],
            bounds: vec![[0.0, 1.0], [-1.0, 1.0]],
            weights: vec![1.0, 1.0],
        },
        seed: u64::MAX,
        local_planner: LocalPlannerInfo {
            name: "straight-line".into(),
            resolution: 0.01,
        },
        distance: DistanceInfo {
            metric: "scaled-euclidean".into(),
            translation_weight: 0.5,
            rotation_weight: 0.5,
        },
        software: Software {
            name: "planscope".into(),
            version: "0.1.0".into(),
        },
        clock: Clock::Logical,
        started_at: None,
        goal_region: None,
        switch: None,
    }
}

pub fn examples() -> Vec<(&'static str, Value)> {
    let mut wall = run_start();
    wall.clock = Clock::Wall;
    wall.started_at = Some("2026-01-01T00:00:00Z".into());
    wall.planner.expansion_step = Some(0.05);
    wall.goal_region = Some(GoalRegion {
        center: vec![0.5, 0.5],
        radius: 0.1,
    });
    let mut switched = run_start();
    switched.planner.name = "basic-prm>obprm".into();
    switched.switch = Some(Switch {
        at: "learning-decay".into(),
        phases: vec![
            run_start().planner,
            PlannerInfo {
                name: "obprm".into(),
                params: BTreeMap::from([("d".to_string(), json!(0.5))]),
                expansion_step: None,
            },
        ],
    });
    let v = |x: &dyn erased::Ser| x.value();
    vec![
        (topics::RUN_START, v(&run_start())),
        (topics::RUN_START, v(&wall)),
        (topics::RUN_START, v(&switched)),
        (
            topics::SAMPLES,
            v(&Sample {
                id: 3,
                iteration: 1,
                config: vec![0.5, -0.25],
                valid: true,
                purpose: "node".into(),
                checks: 1,
            }),
        ),
        (
            topics::SAMPLES,
            v(&Sample {
                id: 4,
                iteration: 1,
                config: vec![],
                valid: false,
                purpose: "gauss-pair".into(),
                checks: 1,
            }),
        ),
        (
            topics::NODES,
            v(&NodeAdded {
                node: 0,
                sample: Some(3),
                iteration: 1,
                config: vec![0.5, -0.25],
                tree: None,
                parent: None,
            }),
        ),
        (
            topics::NODES,
            v(&NodeAdded {
                node: 1,
                sample: None,
                iteration: 2,
                config: vec![0.5, 0.0],
                tree: Some(1),
                parent: Some(0),
            }),
        ),
        (
            topics::EDGES,
            v(&EdgeAttempt {
                from: 0,
                to: Some(1),
                target: None,
                success: false,
                added: false,
                checks: 7,
                length: 0.25,
                iteration: 2,
                purpose: "connect".into(),
                unchecked: false,
            }),
        ),
        (
            topics::EDGES,
            v(&EdgeAttempt {
                from: 1,
                to: Some(0),
                target: None,
                success: true,
                added: true,
                checks: 0,
                length: 0.25,
                iteration: 2,
                purpose: "connect".into(),
                unchecked: true,
            }),
        ),
        (
            topics::EDGES_CHECKED,
            v(&EdgeChecked {
                from: 1,
                to: 0,
                valid: false,
                checks: 4,
                iteration: 3,
                purpose: "path".into(),
            }),
        ),
        (
            topics::NODES_REMOVED,
            v(&NodeRemoved {
                node: 1,
                checks: 1,
                iteration: 3,
                purpose: "invalid".into(),
            }),
        ),
        (
            topics::EDGES,
            v(&EdgeAttempt {
                from: 0,
                to: None,
                target: Some(vec![1.0, 2.0]),
                success: true,
                added: true,
                checks: 2,
                length: 1.0,
                iteration: 2,
                purpose: "extend".into(),
                unchecked: false,
            }),
        ),
        (
            topics::GROWTH,
            v(&GrowthAttempt {
                site: 0,
                tree: Some(0),
                target: vec![1.0, 1.0],
                outcome: GrowthOutcome::Advanced,
                new_node: Some(2),
                step: 0.1,
                iteration: 3,
            }),
        ),
        (
            topics::QUERIES,
            v(&Query {
                name: "main".into(),
                start: vec![0.0, 0.0],
                goal: vec![1.0, 1.0],
                solved: true,
                path: vec![0, 2, 1],
                length: Some(1.5),
                iteration: 4,
                nodes: 3,
            }),
        ),
        (
            topics::QUERIES,
            v(&Query {
                name: "main".into(),
                start: vec![0.0],
                goal: vec![1.0],
                solved: false,
                path: vec![],
                length: None,
                iteration: 4,
                nodes: 3,
            }),
        ),
        (
            topics::RUN_PHASE,
            v(&PhaseStarted {
                phase: 0,
                planner: "basic-prm".into(),
                nodes: 0,
                samples: 0,
                iteration: 0,
                after_stage: None,
                after_bin: None,
            }),
        ),
        (
            topics::RUN_PHASE,
            v(&PhaseStarted {
                phase: 1,
                planner: "obprm".into(),
                nodes: 221,
                samples: 240,
                iteration: 221,
                after_stage: Some("learning-decay".into()),
                after_bin: Some(11),
            }),
        ),
        (
            topics::RUN_END,
            v(&RunEnd {
                stop_reason: StopReason::Interrupted,
                counts: Counts {
                    iterations: 1,
                    samples: 2,
                    ..Counts::default()
                },
                time: Timing {
                    total_ns: Some(5),
                    ..Timing::default()
                },
            }),
        ),
    ]
}

/// Any message as a JSON value, so one list holds every kind.
mod erased {
    pub trait Ser {
        fn value(&self) -> serde_json::Value;
    }
    impl<T: serde::Serialize> Ser for T {
        fn value(&self) -> serde_json::Value {
            serde_json::to_value(self).expect("message serializes")
        }
    }
}
