//! Planner parameters: names, defaults, meaning, and `--set key=value` overrides.

use crate::error::{Error, Result};
use crate::Problem;
use std::collections::BTreeMap;

/// One planner parameter.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    /// Name, as given to `--set`.
    pub name: &'static str,
    /// Default unless the problem file's `[planner]` table gives one.
    pub default: f64,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// Whole numbers only.
    pub integer: bool,
    /// What it means.
    pub help: &'static str,
}

/// Resolved parameter values of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Params(pub BTreeMap<String, f64>);

impl Params {
    /// Resolves defaults, then the problem's shared defaults, then the problem's own values for
    /// this planner (`[planner.NAME]`), then `overrides`, checking every name and range against
    /// `specs`.
    pub fn resolve(
        planner: &str,
        specs: &[ParamSpec],
        problem: &Problem,
        overrides: &[(String, String)],
    ) -> Result<Params> {
        let mut out = BTreeMap::new();
        let own = problem.planner_own.get(planner);
        for s in specs {
            let v = own
                .and_then(|t| t.get(s.name))
                .or_else(|| problem.planner_defaults.get(s.name))
                .copied()
                .unwrap_or(s.default);
            out.insert(s.name.to_string(), v);
        }
        let names = || specs.iter().map(|s| s.name).collect::<Vec<_>>().join(", ");
        for k in problem.planner_own.keys() {
            super::planner(k).map_err(|e| {
                Error::Planner(format!("problem '{}': [planner.{k}]: {e}", problem.name))
            })?;
        }
        if let Some(own) = own {
            if let Some(k) = own.keys().find(|k| !specs.iter().any(|s| s.name == *k)) {
                return Err(Error::Planner(format!(
                    "problem '{}': [planner.{planner}] has no parameter '{k}' (parameters: {})",
                    problem.name,
                    names()
                )));
            }
        }
        for (k, v) in overrides {
            let spec = specs.iter().find(|s| s.name == k).ok_or_else(|| {
                Error::Planner(format!(
                    "{planner} has no parameter '{k}' (parameters: {})",
                    names()
                ))
            })?;
            let x: f64 = v
                .parse()
                .map_err(|_| Error::Planner(format!("{planner}: {k}={v}: not a number")))?;
            out.insert(spec.name.to_string(), x);
        }
        for s in specs {
            let v = out[s.name];
            if !v.is_finite() || v < s.min || v > s.max || (s.integer && v.fract() != 0.0) {
                return Err(Error::Planner(format!(
                    "{planner}: {}={v} is out of range ({}{} to {})",
                    s.name,
                    if s.integer { "whole number, " } else { "" },
                    s.min,
                    s.max
                )));
            }
        }
        Ok(Params(out))
    }

    /// Value of parameter `name`; an error naming the parameters there are when it is not one.
    pub fn get(&self, name: &str) -> Result<f64> {
        self.0.get(name).copied().ok_or_else(|| {
            Error::Planner(format!(
                "no parameter '{name}' (parameters: {})",
                self.0.keys().cloned().collect::<Vec<_>>().join(", ")
            ))
        })
    }

    /// Value of a whole-number parameter (its spec makes it one).
    pub fn int(&self, name: &str) -> Result<usize> {
        Ok(self.get(name)? as usize)
    }

    /// Value of a 0/1 parameter.
    pub fn flag(&self, name: &str) -> Result<bool> {
        Ok(self.get(name)? == 1.0)
    }
}

/// Parses `key=value`.
pub fn parse_assignment(s: &str) -> Result<(String, String)> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| Error::Planner(format!("'{s}': expected key=value")))?;
    Ok((k.trim().to_string(), v.trim().to_string()))
}
