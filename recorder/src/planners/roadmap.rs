//! What the roadmap planners share: the incremental PRM loop (one node per iteration, up to
//! `attempts` tries, connected to its `k` nearest nodes) and its parameters.

use super::{Ctx, ParamSpec, Params};
use crate::error::Result;
use crate::record::Recorder;
use planscope_schemas::StopReason;

/// A candidate node: its configuration and the sample it was recorded as.
pub(super) type Candidate = (Vec<f64>, u64);

pub(super) const K: ParamSpec = ParamSpec {
    name: "k",
    default: 20.0,
    min: 1.0,
    max: 1e6,
    integer: true,
    help: "nearest nodes each new node is connected to",
};
pub(super) const COMPONENTS: ParamSpec = ParamSpec {
    name: "components",
    default: 0.0,
    min: 0.0,
    max: 1.0,
    integer: true,
    help: "1: only connect to nodes in other components (components strategy)",
};
pub(super) const ATTEMPTS: ParamSpec = ParamSpec {
    name: "attempts",
    default: 10.0,
    min: 1.0,
    max: 1e6,
    integer: true,
    help: "node generation attempts per iteration",
};
pub(super) const D: ParamSpec = ParamSpec {
    name: "d",
    default: 1.0,
    min: 1e-9,
    max: 1e12,
    integer: false,
    help:
        "distance for pairs (Gauss, Bridge), pushes (OBPRM, MAPRM) and near samples (adaptive-prm)",
};

/// The connection settings every PRM variant has.
#[derive(Debug, Clone, Copy)]
pub(super) struct Connect {
    k: usize,
    attempts: usize,
    components: bool,
}

impl Connect {
    pub(super) fn from_params(p: &Params) -> Result<Self> {
        Ok(Connect {
            k: p.int("k")?,
            attempts: p.int("attempts")?,
            components: p.flag("components")?,
        })
    }

    /// The PRM loop: each iteration makes up to `attempts` candidates with `make`, adds the
    /// first as a node and connects it.
    pub(super) fn run<R: Recorder>(
        self,
        ctx: &mut Ctx<'_, R>,
        mut make: impl FnMut(&mut Ctx<'_, R>) -> Option<Candidate>,
    ) -> StopReason {
        loop {
            if let Some(r) = ctx.should_stop() {
                return r;
            }
            ctx.iteration += 1;
            let mut made = None;
            for _ in 0..self.attempts {
                made = make(ctx);
                if made.is_some() {
                    break;
                }
            }
            if let Some((q, sample)) = made {
                let v = ctx.add_node(q, Some(sample), None, None);
                self.connect(ctx, v);
            }
        }
    }

    /// Connects node `v` to its `k` nearest nodes (only other components with `components`).
    fn connect<R: Recorder>(self, ctx: &mut Ctx<'_, R>, v: usize) {
        let q = ctx.node(v).to_vec();
        let near = ctx.k_nearest(&q, self.k, |i| i == v);
        for (u, _) in near {
            if self.components && ctx.connected(u, v) {
                continue;
            }
            ctx.try_edge(v, u, "connect", true);
        }
    }
}
