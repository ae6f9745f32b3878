//! One chart description drawn by plotters to PNG or SVG. Text is drawn with DejaVu Sans from
//! the `dejavu` crate, registered with plotters' `ab_glyph` backend, so no system font is read.

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// A line, optionally with a band (mean +- std).
pub struct Line {
    /// Legend entry.
    pub name: String,
    /// Colour.
    pub color: RGBColor,
    /// (x, y).
    pub points: Vec<(f64, f64)>,
    /// (x, low, high), drawn as a translucent band under the line.
    pub band: Option<Vec<(f64, f64, f64)>>,
}

/// What a chart shows.
#[derive(Default)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// X axis description.
    pub x_label: String,
    /// Y axis description.
    pub y_label: String,
    /// Lines.
    pub lines: Vec<Line>,
    /// Vertical markers (x, label).
    pub vlines: Vec<(f64, String)>,
    /// Horizontal markers (y, label).
    pub hlines: Vec<(f64, String)>,
    /// Bars (x from, x to, height).
    pub bars: Vec<(f64, f64, f64)>,
    /// Points (x, y, colour index into `legend`).
    pub points: Vec<(f64, f64, usize)>,
    /// Segments drawn under the points.
    pub segments: Vec<((f64, f64), (f64, f64))>,
    /// Names and colours of the point categories.
    pub legend: Vec<(String, RGBColor)>,
    /// X values are plotted as log10(x) (ticks show x).
    pub log_x: bool,
    /// Fixed y range.
    pub y_range: Option<(f64, f64)>,
}

/// PNG, SVG, or both.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// PNG (800 x 500).
    Png,
    /// SVG.
    Svg,
    /// Both files.
    Both,
}

const SIZE: (u32, u32) = (800, 500);

fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bundled font is valid TrueType; were it not, text would be missing, not wrong.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

impl Chart {
    /// Writes `<stem>.png` and/or `<stem>.svg`; returns the files written.
    pub fn write(&self, stem: &Path, format: Format) -> Result<usize> {
        fonts();
        let fail = |p: &Path, e: String| Error::Report {
            path: p.into(),
            message: format!("drawing the plot: {e}"),
        };
        let mut n = 0;
        if matches!(format, Format::Png | Format::Both) {
            let p = stem.with_extension("png");
            let root = BitMapBackend::new(&p, SIZE).into_drawing_area();
            self.draw(&root).map_err(|e| fail(&p, e))?;
            n += 1;
        }
        if matches!(format, Format::Svg | Format::Both) {
            let p = stem.with_extension("svg");
            let root = SVGBackend::new(&p, SIZE).into_drawing_area();
            self.draw(&root).map_err(|e| fail(&p, e))?;
            n += 1;
        }
        Ok(n)
    }

    fn x(&self, x: f64) -> f64 {
        if self.log_x {
            x.max(1.0).log10()
        } else {
            x
        }
    }

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xs: Vec<f64> = Vec::new();
        let mut ys: Vec<f64> = Vec::new();
        for l in &self.lines {
            xs.extend(l.points.iter().map(|p| self.x(p.0)));
            ys.extend(l.points.iter().map(|p| p.1));
            if let Some(b) = &l.band {
                ys.extend(b.iter().flat_map(|p| [p.1, p.2]));
            }
        }
        for &(a, b, h) in &self.bars {
            xs.extend([a, b]);
            ys.extend([0.0, h]);
        }
        for &(x, y, _) in &self.points {
            xs.push(x);
            ys.push(y);
        }
        xs.extend(self.vlines.iter().map(|v| self.x(v.0)));
        let fin = |v: &Vec<f64>| {
            let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if lo.is_finite() && hi.is_finite() {
                (lo, hi)
            } else {
                (0.0, 1.0)
            }
        };
        let (mut x0, mut x1) = fin(&xs);
        let (mut y0, mut y1) = match self.y_range {
            Some(r) => r,
            None => fin(&ys),
        };
        if self.points.is_empty() && self.y_range.is_none() {
            y0 = y0.min(0.0);
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        if y1 <= y0 {
            y1 = y0 + 1.0;
        }
        if !self.points.is_empty() {
            let (dx, dy) = ((x1 - x0) * 0.03, (y1 - y0) * 0.03);
            (x0, x1, y0, y1) = (x0 - dx, x1 + dx, y0 - dy, y1 + dy);
        } else if self.y_range.is_none() {
            y1 += (y1 - y0) * 0.05;
        }
        ((x0, x1), (y0, y1))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(root)
            .caption(
                &self.title,
                ("sans-serif", if self.title.len() > 64 { 15 } else { 20 }),
            )
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        let log_x = self.log_x;
        let fmt_x = move |v: &f64| {
            let x = if log_x { 10f64.powf(*v) } else { *v };
            if x.abs() >= 100.0 || x.fract() == 0.0 {
                format!("{x:.0}")
            } else {
                format!("{x:.2}")
            }
        };
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&fmt_x)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(e)?;
        for &(a, b) in &self.segments {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![a, b],
                    RGBColor(150, 150, 150).mix(0.5).stroke_width(1),
                )))
                .map_err(e)?;
        }
        for &(a, b, h) in &self.bars {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a, 0.0), (b, h)],
                    RGBColor(70, 110, 180).mix(0.8).filled(),
                )))
                .map_err(e)?;
        }
        for l in &self.lines {
            let color = l.color;
            if let Some(band) = &l.band {
                let mut poly: Vec<(f64, f64)> = band.iter().map(|p| (self.x(p.0), p.2)).collect();
                poly.extend(band.iter().rev().map(|p| (self.x(p.0), p.1)));
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        poly,
                        color.mix(0.18).filled(),
                    )))
                    .map_err(e)?;
            }
            chart
                .draw_series(LineSeries::new(
                    l.points.iter().map(|p| (self.x(p.0), p.1)),
                    color.stroke_width(2),
                ))
                .map_err(e)?
                .label(l.name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        for (i, (name, color)) in self.legend.iter().enumerate() {
            let color = *color;
            let pts = self.points.iter().filter(|p| p.2 == i);
            chart
                .draw_series(pts.map(|p| Circle::new((p.0, p.1), 2, color.filled())))
                .map_err(e)?
                .label(name.as_str())
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
        }
        // The legend goes under the markers, whose labels must stay readable.
        if !self.lines.is_empty() || !self.legend.is_empty() {
            chart
                .configure_series_labels()
                .label_font(("sans-serif", 13))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.4))
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(e)?;
        }
        let marker = RGBColor(60, 60, 60);
        // Markers at the same x share one line and one label.
        let mut vlines: Vec<(f64, String)> = Vec::new();
        for (x, label) in &self.vlines {
            match vlines.iter_mut().find(|v| v.0 == *x) {
                Some(v) => {
                    v.1.push_str(", ");
                    v.1.push_str(label);
                }
                None => vlines.push((*x, label.clone())),
            }
        }
        for (i, (x, label)) in vlines.iter().enumerate() {
            let x = self.x(*x);
            // Labels of nearby markers are staggered downwards so they do not overprint.
            let drop = 0.02 + 0.05 * (i % 4) as f64;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, y0), (x, y1)],
                    marker.mix(0.7).stroke_width(1),
                )))
                .map_err(e)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (x, y1 - (y1 - y0) * drop),
                    ("sans-serif", 13),
                )))
                .map_err(e)?;
        }
        for (i, (y, label)) in self.hlines.iter().enumerate() {
            // Close thresholds (0.1, 0.05, 0.02) get their labels side by side.
            let along = 0.01 + 0.14 * i as f64;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x0, *y), (x1, *y)],
                    RGBColor(180, 60, 60).mix(0.6).stroke_width(1),
                )))
                .map_err(e)?;
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (x0 + (x1 - x0) * along, *y),
                    ("sans-serif", 12),
                )))
                .map_err(e)?;
        }
        root.present().map_err(e)?;
        Ok(())
    }
}
