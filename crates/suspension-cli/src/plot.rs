//! SVG plots with plotters' SVG backend: text is written as SVG `<text>`, so no system fonts
//! or font files are needed to produce them.

use plotters::prelude::*;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A polyline through the points.
    Line,
    /// A marker at each point.
    Points,
}

/// One named series of (x, y) points.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// The points; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Line or markers.
    pub style: Style,
}

impl Series {
    /// A line series.
    pub fn line(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Line,
        }
    }

    /// A marker series.
    pub fn points(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Points,
        }
    }
}

/// A plot: title, axis labels, log axes, series.
#[derive(Debug, Clone, Default)]
pub struct Plot {
    /// Caption.
    pub title: String,
    /// x-axis label (with unit).
    pub x_label: String,
    /// y-axis label (with unit).
    pub y_label: String,
    /// Logarithmic x axis (non-positive x are skipped).
    pub log_x: bool,
    /// Logarithmic y axis (non-positive y are skipped).
    pub log_y: bool,
    /// The series, drawn in order.
    pub series: Vec<Series>,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];

impl Plot {
    /// A plot with a title and axis labels.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    /// Adds a series.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// Log-log axes.
    pub fn log_log(mut self) -> Self {
        self.log_x = true;
        self.log_y = true;
        self
    }

    fn usable(&self, p: &(f64, f64)) -> bool {
        p.0.is_finite()
            && p.1.is_finite()
            && (!self.log_x || p.0 > 0.0)
            && (!self.log_y || p.1 > 0.0)
    }

    fn range(&self, axis: impl Fn(&(f64, f64)) -> f64, log: bool) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in &self.series {
            for p in s.points.iter().filter(|p| self.usable(p)) {
                lo = lo.min(axis(p));
                hi = hi.max(axis(p));
            }
        }
        if !lo.is_finite() {
            return if log { (1.0, 10.0) } else { (0.0, 1.0) };
        }
        if log {
            if hi <= lo {
                (lo / 2.0, hi * 2.0)
            } else {
                (lo, hi)
            }
        } else if hi <= lo {
            (lo - 0.5 - lo.abs() * 0.05, hi + 0.5 + hi.abs() * 0.05)
        } else {
            let pad = 0.03 * (hi - lo);
            (lo - pad, hi + pad)
        }
    }

    /// Renders the plot as an SVG document (800 x 500 px).
    pub fn to_svg(&self) -> Result<String, String> {
        let mut svg = String::new();
        let (x0, x1) = self.range(|p| p.0, self.log_x);
        let (y0, y1) = self.range(|p| p.1, self.log_y);
        {
            let root = SVGBackend::with_string(&mut svg, (800, 500)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            macro_rules! draw {
                ($xr:expr, $yr:expr) => {{
                    let mut chart = ChartBuilder::on(&root)
                        .caption(&self.title, ("sans-serif", 20))
                        .margin(12)
                        .x_label_area_size(45)
                        .y_label_area_size(70)
                        .build_cartesian_2d($xr, $yr)
                        .map_err(|e| e.to_string())?;
                    chart
                        .configure_mesh()
                        .x_desc(self.x_label.as_str())
                        .y_desc(self.y_label.as_str())
                        .draw()
                        .map_err(|e| e.to_string())?;
                    for (i, s) in self.series.iter().enumerate() {
                        let color = PALETTE[i % PALETTE.len()];
                        let pts: Vec<(f64, f64)> = s
                            .points
                            .iter()
                            .copied()
                            .filter(|p| self.usable(p))
                            .collect();
                        match s.style {
                            Style::Line => chart
                                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                                .map_err(|e| e.to_string())?
                                .label(s.label.as_str())
                                .legend(move |(x, y)| {
                                    PathElement::new(vec![(x, y), (x + 20, y)], color)
                                }),
                            Style::Points => chart
                                .draw_series(
                                    pts.into_iter().map(|p| Circle::new(p, 3, color.filled())),
                                )
                                .map_err(|e| e.to_string())?
                                .label(s.label.as_str())
                                .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled())),
                        };
                    }
                    if self.series.len() > 1 {
                        chart
                            .configure_series_labels()
                            .background_style(WHITE.mix(0.85))
                            .border_style(BLACK)
                            .draw()
                            .map_err(|e| e.to_string())?;
                    }
                }};
            }
            match (self.log_x, self.log_y) {
                (false, false) => draw!(x0..x1, y0..y1),
                (true, false) => draw!((x0..x1).log_scale(), y0..y1),
                (false, true) => draw!(x0..x1, (y0..y1).log_scale()),
                (true, true) => draw!((x0..x1).log_scale(), (y0..y1).log_scale()),
            }
            root.present().map_err(|e| e.to_string())?;
        }
        Ok(svg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_svg_with_labels_and_skips_bad_points() {
        let p = Plot::new("PSD", "n [cycles/m]", "G [m^3]")
            .log_log()
            .with(Series::line(
                "estimate",
                vec![(0.0, 1.0), (0.1, 1e-4), (1.0, 1e-6), (f64::NAN, 1.0)],
            ))
            .with(Series::points("fit", vec![(0.1, 2e-4)]));
        let svg = p.to_svg().unwrap();
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("PSD") && svg.contains("estimate") && svg.contains("cycles/m"));
    }

    #[test]
    fn empty_plot_still_renders() {
        assert!(Plot::new("empty", "x", "y").to_svg().is_ok());
    }
}
