//! The seed's learning stages (VI.B), named once for every crate: the analyzer labels bins
//! with them, the live analysis reports them to planners, `record --stop-at` and
//! `--switch-at` take their names.

use serde::{Serialize, Serializer};
use std::fmt;

/// A learning stage: quick learning until the t_hg crossing, model enhancement until the t_lw
/// crossing, learning decay after (the rates of change of both diameters, chapter VI).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// The roadmap's diameters still change fast.
    QuickLearning,
    /// They change, more slowly: the roadmap refines its model.
    ModelEnhancement,
    /// They barely change: new samples no longer teach the roadmap much.
    LearningDecay,
}

impl Stage {
    /// Every stage, in the order a run goes through them. Index k is also the crossing
    /// (`stages.thresholds[k]`: t_hg, t_md, t_lw) by which `--stop-at` and `--switch-at`
    /// name the stage: quick learning's end (t_hg), model enhancement's t_md, learning decay's
    /// start (t_lw).
    pub const ALL: [Stage; 3] = [
        Stage::QuickLearning,
        Stage::ModelEnhancement,
        Stage::LearningDecay,
    ];

    /// Its name in bins.csv, summaries and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Stage::QuickLearning => "quick-learning",
            Stage::ModelEnhancement => "model-enhancement",
            Stage::LearningDecay => "learning-decay",
        }
    }

    /// Its index in [`Stage::ALL`] (and so its crossing's in `stages.thresholds`).
    pub fn index(self) -> usize {
        self as usize
    }

    /// The other names [`Stage::from_name`] takes, each saying which boundary it is: the
    /// crossing `--stop-at quick-learning` stops at ends quick learning, the t_md crossing falls
    /// inside model enhancement, and t_lw's starts learning decay.
    pub const ALIASES: [(&'static str, Stage); 5] = [
        ("end-of-quick-learning", Stage::QuickLearning),
        ("t_hg", Stage::QuickLearning),
        ("t_md", Stage::ModelEnhancement),
        ("start-of-learning-decay", Stage::LearningDecay),
        ("t_lw", Stage::LearningDecay),
    ];

    /// The stage named `name` (its name or one of [`Stage::ALIASES`]), if any.
    pub fn from_name(name: &str) -> Option<Stage> {
        Stage::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .or_else(|| {
                Stage::ALIASES
                    .iter()
                    .find(|(a, _)| *a == name)
                    .map(|(_, s)| *s)
            })
    }

    /// Every name [`Stage::from_name`] takes with the crossing it stands for, for messages
    /// that list them.
    pub fn names_with_aliases() -> String {
        Stage::ALL
            .map(|s| {
                let aliases: Vec<&str> = Stage::ALIASES
                    .iter()
                    .filter(|(_, a)| *a == s)
                    .map(|(n, _)| *n)
                    .collect();
                format!("{} ({})", s.name(), aliases.join(", "))
            })
            .join("; ")
    }

    /// Every stage's name, comma-separated (for messages that list them).
    pub fn names() -> String {
        Stage::ALL.map(Stage::name).join(", ")
    }
}

impl Serialize for Stage {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::Stage;

    #[test]
    fn names_and_indices_go_both_ways() {
        for (k, s) in Stage::ALL.into_iter().enumerate() {
            assert_eq!(s.index(), k);
            assert_eq!(Stage::from_name(s.name()), Some(s));
            assert_eq!(s.to_string(), s.name());
        }
        assert_eq!(Stage::from_name("decay"), None);
        assert_eq!(
            Stage::from_name("end-of-quick-learning"),
            Some(Stage::QuickLearning)
        );
        assert_eq!(Stage::from_name("t_md"), Some(Stage::ModelEnhancement));
        assert_eq!(
            Stage::from_name("start-of-learning-decay"),
            Some(Stage::LearningDecay)
        );
        assert_eq!(
            Stage::names_with_aliases(),
            "quick-learning (end-of-quick-learning, t_hg); model-enhancement (t_md); \
             learning-decay (start-of-learning-decay, t_lw)"
        );
        assert_eq!(
            Stage::names(),
            "quick-learning, model-enhancement, learning-decay"
        );
    }
}
