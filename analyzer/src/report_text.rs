//! The readable summary `analyze` prints on stdout.

use crate::columns::Num;
use crate::report::Report;
use crate::rows::STAGE_NAMES;
use std::fmt::Write as _;

impl Report {
    /// The readable summary printed on stdout.
    pub fn summary_text(&self) -> String {
        let s = &self.summary;
        let last = self.bins.last().cloned().unwrap_or_default();
        let mut t = format!(
            "{}: {} on {} (seed {}){}\n",
            s.log,
            s.planner,
            s.problem,
            s.seed,
            if s.truncated { "  [TRUNCATED]" } else { "" }
        );
        let _ = writeln!(
            t,
            "  nodes {}  edges {} of {} tried  components {} (largest {})",
            s.nodes, s.edges, last.edges_tried, s.components, s.largest_component
        );
        let _ = writeln!(
            t,
            "  samples {} ({} valid)  collision checks {}",
            last.samples, last.valid_samples, last.checks
        );
        let _ = writeln!(
            t,
            "  diameters: max {}  sum {}",
            Num(s.max_diameter),
            Num(s.sum_diameter)
        );
        let _ = write!(t, "  node classes:");
        for (name, c) in &s.classes {
            let _ = write!(t, "  {name} {} ({:.1}%)", c.count, 100.0 * c.proportion);
        }
        let v = &s.visibility;
        let _ = writeln!(
            t,
            "\n  growth sites {} ({:.1}% of nodes), V_g in [0,1/3) {:.1}%  [1/3,2/3) {:.1}%  [2/3,1] {:.1}%",
            v.growth_sites,
            100.0 * v.growth_site_fraction,
            100.0 * v.low,
            100.0 * v.mid,
            100.0 * v.high
        );
        let _ = write!(t, "  stages:");
        for (name, c) in STAGE_NAMES.iter().zip(&s.stages) {
            match c.nodes {
                Some(n) => {
                    let _ = write!(
                        t,
                        "  {name}={} from bin {} ({n} nodes)",
                        c.threshold,
                        c.bin.unwrap_or(0)
                    );
                }
                None => {
                    let _ = write!(t, "  {name}={} not reached", c.threshold);
                }
            }
        }
        t.push('\n');
        if let Some(rs) = &s.regions {
            let _ = write!(t, "  regions:");
            let fam = self.summary.regions.as_ref().map(|r| &r.last_bin);
            if let Some(rows) = fam {
                let feature: Vec<String> = rows
                    .iter()
                    .filter(|r| r.family == "visibility" || r.family == "expansion")
                    .map(|r| format!("{} {} {:.1}%", r.family, r.region, 100.0 * r.share))
                    .collect();
                let _ = write!(t, " {}", feature.join(", "));
            }
            match rs.coverage_radius {
                Some(radius) => {
                    let _ = write!(
                        t,
                        "; coverage {} regions (r = {radius:.4}, rate {:.3})",
                        rs.coverage_regions, rs.coverage_rate
                    );
                }
                None => {
                    let _ = write!(
                        t,
                        "; coverage: none (the log's C-space is not one planscope knows)"
                    );
                }
            }
            for (name, boxes) in &rs.boxes {
                let _ = write!(t, "; {name} {} boxes", boxes.len());
            }
            t.push('\n');
        }
        if let Some((tests, checks)) = s.offline_tests {
            let _ = writeln!(
                t,
                "  offline expansion tests {tests} ({checks} collision checks)"
            );
        }
        if let Some(f) = &s.first_solution {
            let secs = f.seconds.map_or(String::new(), |x| format!("{x:.3} s, "));
            let _ = writeln!(
                t,
                "  solved: first solution at {secs}{} nodes, {} checks; length {}",
                f.nodes,
                f.checks,
                s.solution_length.map_or("?".into(), |l| format!("{l:.4}"))
            );
        } else if !s.queries_first_solved.is_empty() {
            let _ = writeln!(t, "  solved: no");
        }
        for (q, n) in &s.queries_first_solved {
            match n {
                Some(n) => {
                    let _ = writeln!(t, "  query {q}: first solved at {n} nodes");
                }
                None => {
                    let _ = writeln!(t, "  query {q}: not solved");
                }
            }
        }
        if let Some(d) = &s.stop_at {
            let get = |k: &str| d.get(k).map_or("?", String::as_str);
            let _ = writeln!(
                t,
                "  stopped while planning at the start of {} (bin {}, {} nodes; recorded)",
                get("stage"),
                get("bin"),
                get("nodes")
            );
        }
        if s.phases.len() > 1 {
            for p in &s.phases {
                let _ = writeln!(
                    t,
                    "  phase {} {}: nodes {}-{}, {} checks, ended by {}",
                    p.phase,
                    p.planner,
                    p.first_node,
                    (p.first_node + p.nodes).saturating_sub(1),
                    p.checks,
                    p.ended_by
                );
            }
        }
        t
    }
}
