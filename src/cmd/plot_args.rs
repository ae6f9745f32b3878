//! Plot flags shared by `analyze --plots` and `compare --plots`.

use clap::ValueEnum;
use planscope_analyzer::plots::{ColorBy, Format, Options};

#[derive(Clone, Copy, ValueEnum)]
pub enum PlotFormat {
    Png,
    Svg,
    Both,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Colour {
    /// Node class (cc-create, cc-merge, cc-expand, cc-oversample).
    Class,
    /// Visibility group (low, mid, high).
    Region,
}

#[derive(clap::Args)]
pub struct PlotArgs {
    /// Plot file format.
    #[arg(long, value_enum, default_value_t = PlotFormat::Png)]
    pub plot_format: PlotFormat,
    /// Node counts on a log scale.
    #[arg(long)]
    pub log_x: bool,
    /// Two coordinates (0-based indices) for the roadmap projection, e.g. `--dofs 0,1`.
    #[arg(long, value_name = "I,J", value_delimiter = ',', default_values_t = [0, 1])]
    pub dofs: Vec<usize>,
    /// What colours the roadmap projection's nodes.
    #[arg(long, value_enum, default_value_t = Colour::Class)]
    pub color_by: Colour,
}

impl PlotArgs {
    pub fn options(&self) -> anyhow::Result<Options> {
        if self.dofs.len() != 2 {
            anyhow::bail!("--dofs: give two coordinate indices, e.g. --dofs 0,1");
        }
        Ok(Options {
            format: match self.plot_format {
                PlotFormat::Png => Format::Png,
                PlotFormat::Svg => Format::Svg,
                PlotFormat::Both => Format::Both,
            },
            log_x: self.log_x,
            dofs: [self.dofs[0], self.dofs[1]],
            color_by: match self.color_by {
                Colour::Class => ColorBy::Class,
                Colour::Region => ColorBy::Region,
            },
        })
    }
}
