//! Each bin's metrics as one JSON message on `/planscope/metrics`, so Foxglove's Plot panel can
//! draw any of them against time (`/planscope/metrics.max_diameter`, ...).

use foxglove::{Encode, Schema};
use planscope_analyzer::report::{share, Bin, Report};
use planscope_schemas::NodeClass;
use serde::Serialize;

/// One bin's metrics.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct BinMetrics {
    /// Bin index.
    pub bin: u64,
    /// Nodes at the bin's end.
    pub nodes: u64,
    /// Samples drawn so far.
    pub samples: u64,
    /// Collision checks so far.
    pub checks: u64,
    /// Connected components.
    pub components: u64,
    /// Largest component diameter (the analysis's weight: hops, length or steps).
    pub max_diameter: f64,
    /// Sum of the component diameters.
    pub sum_diameter: f64,
    /// Rate of change of max_diameter.
    pub delta_max_diameter: f64,
    /// Rate of change of sum_diameter.
    pub delta_sum_diameter: f64,
    /// Learning stage (first-fall rule).
    pub stage: String,
    /// cc-create, cc-merge, cc-expand, cc-oversample shares of the nodes.
    pub cc_create: f64,
    /// See `cc_create`.
    pub cc_merge: f64,
    /// See `cc_create`.
    pub cc_expand: f64,
    /// See `cc_create`.
    pub cc_oversample: f64,
    /// Growth sites with V_g < 1/3, as a share of growth sites.
    pub visibility_low: f64,
    /// Growth sites with 1/3 <= V_g < 2/3.
    pub visibility_mid: f64,
    /// Growth sites with V_g >= 2/3.
    pub visibility_high: f64,
    /// Witness queries solved so far, as a share of the queries.
    pub queries_solved: f64,
}

impl BinMetrics {
    /// Of bin `b` of `report`.
    pub fn of(b: &Bin, report: &Report) -> BinMetrics {
        let queries = report.summary.queries_first_solved.len() as u64;
        let c = |k: NodeClass| share(b.classified[k], b.nodes);
        let v = |k: usize| share(b.visibility[k], b.growth_sites);
        BinMetrics {
            bin: b.bin,
            nodes: b.nodes,
            samples: b.samples,
            checks: b.checks,
            components: b.components,
            max_diameter: b.max_diameter,
            sum_diameter: b.sum_diameter,
            delta_max_diameter: b.delta_max_diameter,
            delta_sum_diameter: b.delta_sum_diameter,
            stage: b.stage.map_or_else(String::new, |s| s.name().into()),
            cc_create: c(NodeClass::Create),
            cc_merge: c(NodeClass::Merge),
            cc_expand: c(NodeClass::Expand),
            cc_oversample: c(NodeClass::Oversample),
            visibility_low: v(0),
            visibility_mid: v(1),
            visibility_high: v(2),
            queries_solved: share(b.queries_solved, queries),
        }
    }
}

impl Encode for BinMetrics {
    type Error = serde_json::Error;

    fn get_schema() -> Option<Schema> {
        let schema = schemars::schema_for!(BinMetrics);
        let text = serde_json::to_vec(&schema).ok()?;
        Some(Schema::new("planscope.BinMetrics", "jsonschema", text))
    }

    fn get_message_encoding() -> String {
        "json".into()
    }

    fn encode(&self, buf: &mut impl bytes::BufMut) -> Result<(), Self::Error> {
        let bytes = serde_json::to_vec(self)?;
        buf.put_slice(&bytes);
        Ok(())
    }
}
