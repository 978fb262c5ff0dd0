//! Figures: line, marker and band series on linear or log axes, stacked panels and
//! correlation heat maps, rendered to SVG with plotters' SVG backend (text is written as
//! SVG `<text>`, so no system fonts or font files are needed).

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::Error;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A polyline through the points.
    Line,
    /// A marker at each point.
    Points,
    /// A wide, light polyline drawn under the others: a reference such as the true value
    /// beside an estimate drawn as [`Style::Line`] in the same colour.
    Band,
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
    /// Palette index of the colour; `None`: the series' position in the plot.
    pub color: Option<usize>,
    /// Steps of the dash pattern added to the automatic one ([`Series::dash_pattern`]):
    /// 1 dashed, 2 dotted - for series of one colour, e.g. the front's normal and braking
    /// forces; beyond the ten palette colours the pattern changes by itself.
    pub dash: usize,
}

impl Series {
    /// A line series.
    pub fn line(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Line,
            color: None,
            dash: 0,
        }
    }

    /// A marker series.
    pub fn points(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Points,
            color: None,
            dash: 0,
        }
    }

    /// A wide, light reference line ([`Style::Band`]).
    pub fn band(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            style: Style::Band,
            color: None,
            dash: 0,
        }
    }

    /// Draws the series in palette colour `k` (to pair an estimate with its reference).
    pub fn colored(mut self, k: usize) -> Self {
        self.color = Some(k);
        self
    }

    /// Draws the line dashed.
    pub fn dashed(mut self) -> Self {
        self.dash = 1;
        self
    }

    /// Draws the line dotted.
    pub fn dotted(mut self) -> Self {
        self.dash = 2;
        self
    }

    /// The dash pattern of the series at position `i` of its plot: 0 solid, 1 dashed,
    /// 2 dotted, 3 long dashes. The colour cycles through the palette and the pattern steps
    /// once per cycle, so that 40 series never look alike; [`Series::dash`] adds its steps.
    pub fn dash_pattern(&self, i: usize) -> usize {
        (self.color.unwrap_or(i) / PALETTE.len() + self.dash) % DASH_PATTERNS.len()
    }
}

/// One colour per suspension end in every plot of the workspace: the front (fork) in
/// palette colour 0 (blue), the rear (shock) in 1 (red).
pub const FRONT_COLOR: usize = 0;
/// See [`FRONT_COLOR`].
pub const REAR_COLOR: usize = 1;

/// Dash patterns as (dash, gap) in px; the first is solid.
pub const DASH_PATTERNS: [(u32, u32); 4] = [(0, 0), (8, 4), (2, 3), (14, 4)];

/// Decimation for plotting that keeps the peaks: when `points` has more than `max_points`
/// points, they are cut into `max_points / 2` consecutive buckets and each bucket gives its
/// minimum and its maximum (by y, in x order). Plain every-n-th decimation would drop the
/// short peaks (landings, impacts) that a residual or force plot is read for; this keeps
/// the envelope of the signal exactly, at a bounded file size. Non-finite points are kept
/// out of the extremes of their bucket.
pub fn envelope(points: &[(f64, f64)], max_points: usize) -> Vec<(f64, f64)> {
    envelope_by(points.len(), |i| points[i], max_points)
}

/// [`envelope`] of the `len` points `point(0), point(1), ...`, computed as they are
/// visited: the same points, without the whole series in memory (a one-hour 1 kHz log's
/// travel is 3.6 M points, 58 MB as pairs; issue 21, "Speed").
pub fn envelope_by(
    len: usize,
    point: impl Fn(usize) -> (f64, f64),
    max_points: usize,
) -> Vec<(f64, f64)> {
    let buckets = (max_points / 2).max(1);
    if len <= max_points.max(2) {
        return (0..len).map(point).collect();
    }
    let size = len.div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    let mut from = 0;
    while from < len {
        let to = (from + size).min(len);
        let mut lo: Option<(f64, f64)> = None;
        let mut hi: Option<(f64, f64)> = None;
        for p in (from..to).map(&point) {
            if !(p.0.is_finite() && p.1.is_finite()) {
                continue;
            }
            if lo.is_none_or(|l| p.1 < l.1) {
                lo = Some(p);
            }
            if hi.is_none_or(|h| p.1 > h.1) {
                hi = Some(p);
            }
        }
        match (lo, hi) {
            (Some(l), Some(h)) if l.0 <= h.0 => out.extend([l, h]),
            (Some(l), Some(h)) => out.extend([h, l]),
            _ => {}
        }
        from = to;
    }
    out.dedup_by(|a, b| a.0 == b.0 && a.1 == b.1);
    out
}

/// [`envelope_by`] of the points $(t_0 + i / f_s, y_i)$, $i = 0 .. len$: a uniformly
/// sampled series, whose times are computed only for the points kept (a division per
/// sample saved: issue 21, "Speed"). The same points as [`envelope_by`] whenever every
/// time is finite (checked; otherwise it is that function).
pub fn envelope_uniform(
    len: usize,
    start: f64,
    rate: f64,
    y: impl Fn(usize) -> f64,
    max_points: usize,
) -> Vec<(f64, f64)> {
    let t = |i: usize| start + i as f64 / rate;
    let buckets = (max_points / 2).max(1);
    // times increase with i: every one is finite when the first and last are
    if len <= max_points.max(2) || !(t(0).is_finite() && t(len).is_finite()) {
        return envelope_by(len, |i| (t(i), y(i)), max_points);
    }
    let size = len.div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets);
    let mut from = 0;
    while from < len {
        let to = (from + size).min(len);
        // the first smallest and the first largest finite value of the bucket, in plain
        // scalars (an `Option` pair was kept on the stack: a store-to-load chain per
        // sample, 8 % of the one-hour telemetry run; issue 21, "Speed"): every finite value
        // is below +inf and above -inf, so the first finite value sets both, as before
        let (mut lo_i, mut lo_v) = (usize::MAX, f64::INFINITY);
        let (mut hi_i, mut hi_v) = (usize::MAX, f64::NEG_INFINITY);
        for i in from..to {
            let v = y(i);
            if !v.is_finite() {
                continue;
            }
            if v < lo_v {
                (lo_i, lo_v) = (i, v);
            }
            if v > hi_v {
                (hi_i, hi_v) = (i, v);
            }
        }
        if lo_i != usize::MAX && hi_i != usize::MAX {
            let (l, h) = ((t(lo_i), lo_v), (t(hi_i), hi_v));
            out.extend(if l.0 <= h.0 { [l, h] } else { [h, l] });
        }
        from = to;
    }
    out.dedup_by(|a, b| a.0 == b.0 && a.1 == b.1);
    out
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
    /// Bar groups, drawn under the series (issue 21: histograms in % of travel).
    pub bars: Vec<Bars>,
    /// Shaded x intervals `(from, to, palette colour)`, drawn first (issue 21: airtimes on
    /// travel against time in orange, colour 3; idle in grey, colour 8).
    pub spans: Vec<(f64, f64, usize)>,
    /// Lines of text written in the plot's upper left corner (issue 21: the statistics on
    /// a histogram).
    pub notes: Vec<String>,
}

/// Vertical bars: one per x (the centre), from `base` (0 when empty) to `base + height`;
/// stacked bars are groups whose `base` is the sum of the groups below.
#[derive(Debug, Clone, PartialEq)]
pub struct Bars {
    /// Legend label.
    pub label: String,
    /// (centre x, height) of each bar.
    pub points: Vec<(f64, f64)>,
    /// Bottom of each bar (empty: 0).
    pub base: Vec<f64>,
    /// Bar width in x units.
    pub width: f64,
    /// Palette index of the colour; `None`: the group's position.
    pub color: Option<usize>,
}

impl Bars {
    /// Bars of `width` from 0.
    pub fn new(label: &str, points: Vec<(f64, f64)>, width: f64) -> Self {
        Self {
            label: label.into(),
            points,
            base: Vec::new(),
            width,
            color: None,
        }
    }

    /// Stacked on `base` (one per bar).
    pub fn on(mut self, base: Vec<f64>) -> Self {
        self.base = base;
        self
    }

    /// Palette colour `k`.
    pub fn colored(mut self, k: usize) -> Self {
        self.color = Some(k);
        self
    }

    /// (x0, y0, x1, y1) of each finite bar.
    fn rects(&self) -> impl Iterator<Item = (f64, f64, f64, f64)> + '_ {
        self.points.iter().enumerate().filter_map(|(i, &(x, h))| {
            let b = self.base.get(i).copied().unwrap_or(0.0);
            (x.is_finite() && h.is_finite() && b.is_finite()).then_some((
                x - 0.5 * self.width,
                b,
                x + 0.5 * self.width,
                b + h,
            ))
        })
    }
}

/// Ten distinguishable colours (the first six as before, then four more of the "tab10"
/// set), so that up to ten series never share a colour (issue 17: the index study's eight
/// series had two pairs on a six-colour palette).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

/// A tick label: at most four significant digits, trailing zeros dropped (`400`, not
/// `400.0`; `0.25`), scientific beyond [1e-3, 1e5) (`1e-15`, not
/// `9.999999999999999e-16`, the rounding of a log axis' tick).
pub fn tick_label(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let t = format!("{v:.digits$}");
        let t = if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            t
        };
        if t == "-0" { "0".into() } else { t }
    } else {
        let t = format!("{v:.3e}");
        match t.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => t,
        }
    }
}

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

    /// Adds a bar group.
    pub fn with_bars(mut self, b: Bars) -> Self {
        self.bars.push(b);
        self
    }

    /// Adds a shaded x interval in orange (palette colour 3: an airtime).
    pub fn with_span(self, from: f64, to: f64) -> Self {
        self.with_colored_span(from, to, 3)
    }

    /// Adds a shaded x interval in palette colour `k`.
    pub fn with_colored_span(mut self, from: f64, to: f64, k: usize) -> Self {
        self.spans.push((from, to, k));
        self
    }

    /// Adds a line of text in the upper left corner.
    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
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
        for (x0, y0, x1, y1) in self.bars.iter().flat_map(Bars::rects) {
            for p in [(x0, y0), (x1, y1)] {
                if self.usable(&p) {
                    lo = lo.min(axis(&p));
                    hi = hi.max(axis(&p));
                }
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
    pub fn to_svg(&self) -> Result<String, Error> {
        stack_svg(std::slice::from_ref(self), 500)
    }

    /// Draws the plot into `area` (one panel). A log axis is drawn as a linear axis of
    /// $\log_{10}$ of the values, labelled with the values themselves: the ticks then
    /// cover the whole range, however many decades (plotters' own log axis labelled only
    /// the upper part of a 25-decade PSD, and a range within one decade with one label).
    fn draw_on<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String> {
        if self.log_x || self.log_y {
            let (lx, ly) = (self.log_x, self.log_y);
            let t = |v: f64, log: bool| if log { v.log10() } else { v };
            let series = self
                .series
                .iter()
                .map(|s| Series {
                    points: s
                        .points
                        .iter()
                        .filter(|p| self.usable(p))
                        .map(|&(x, y)| (t(x, lx), t(y, ly)))
                        .collect(),
                    ..s.clone()
                })
                .collect();
            let linear = Plot {
                log_x: false,
                log_y: false,
                series,
                ..self.clone()
            };
            return linear.draw_linear(area, lx, ly);
        }
        self.draw_linear(area, false, false)
    }

    /// Draws the plot on linear axes; `pow_x`/`pow_y`: the axis holds $\log_{10}$ of the
    /// values and is labelled with $10^v$.
    fn draw_linear<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
        pow_x: bool,
        pow_y: bool,
    ) -> Result<(), String> {
        let (x0, x1) = self.range(|p| p.0, false);
        let (y0, y1) = self.range(|p| p.1, false);
        // A log axis is labelled at the powers of ten only (`1e-15`, `0.001`, `10`; the
        // ticks between them unlabelled) when it spans a decade or more; a shorter one
        // keeps its plain labels (issue 17: `3.162e-13` between `1e-15` and `1e-10`).
        let (span_x, span_y) = (x1 - x0, y1 - y0);
        let label = |v: f64, pow: bool, span: f64| {
            if !pow {
                // a tick at zero computed as -1.388e-17 (a road profile's axis) is 0
                tick_label(if v.abs() < 1e-9 * span { 0.0 } else { v })
            } else if (v - v.round()).abs() < 1e-6 || span < 1.0 {
                tick_label(10f64.powf(if span < 1.0 { v } else { v.round() }))
            } else {
                String::new()
            }
        };
        // The legend is a strip right of the plot area, so that it never covers data
        // (issue 17: the index study's legend covered its curves).
        let (w, _) = area.dim_in_pixel();
        let with_legend = self.series.len() + self.bars.len() > 1;
        let legend_w = if with_legend {
            legend_width(&self.series, &self.bars).min(w / 3)
        } else {
            0
        };
        let (plot_area, legend_area) = area.split_horizontally(w - legend_w);
        let color_of = |i: usize, s: &Series| PALETTE[s.color.unwrap_or(i) % PALETTE.len()];
        macro_rules! draw {
            ($xr:expr, $yr:expr) => {{
                let mut chart = ChartBuilder::on(&plot_area)
                    .caption(&self.title, ("sans-serif", 18))
                    .margin(12)
                    .x_label_area_size(45)
                    .y_label_area_size(70)
                    .build_cartesian_2d($xr, $yr)
                    .map_err(|e| e.to_string())?;
                chart
                    .configure_mesh()
                    .x_desc(self.x_label.as_str())
                    .y_desc(self.y_label.as_str())
                    .x_labels(8)
                    .y_labels(8)
                    .x_label_formatter(&|v| label(*v, pow_x, span_x))
                    .y_label_formatter(&|v| label(*v, pow_y, span_y))
                    .draw()
                    .map_err(|e| e.to_string())?;
                // shaded spans, then bars, under every series
                for &(a, b, k) in &self.spans {
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(a, y0), (b, y1)],
                            PALETTE[k % PALETTE.len()].mix(0.2).filled(),
                        )))
                        .map_err(|e| e.to_string())?;
                }
                for (i, g) in self.bars.iter().enumerate() {
                    let color = PALETTE[g.color.unwrap_or(i) % PALETTE.len()];
                    chart
                        .draw_series(g.rects().map(|(x0, y0, x1, y1)| {
                            Rectangle::new([(x0, y0), (x1, y1)], color.mix(0.6).filled())
                        }))
                        .map_err(|e| e.to_string())?;
                }
                // reference bands first, so that the estimates are drawn over them
                let order = self
                    .series
                    .iter()
                    .enumerate()
                    .filter(|(_, s)| s.style == Style::Band)
                    .chain(
                        self.series
                            .iter()
                            .enumerate()
                            .filter(|(_, s)| s.style != Style::Band),
                    );
                for (i, s) in order {
                    let color = color_of(i, s);
                    let pts: Vec<(f64, f64)> = s
                        .points
                        .iter()
                        .copied()
                        .filter(|p| self.usable(p))
                        .collect();
                    match (s.style, DASH_PATTERNS[s.dash_pattern(i)]) {
                        (Style::Line, (0, _)) => {
                            chart
                                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                                .map_err(|e| e.to_string())?;
                        }
                        (Style::Line, (dash, gap)) => {
                            chart
                                .draw_series(DashedLineSeries::new(
                                    pts,
                                    dash,
                                    gap,
                                    color.stroke_width(2),
                                ))
                                .map_err(|e| e.to_string())?;
                        }
                        (Style::Band, _) => {
                            chart
                                .draw_series(LineSeries::new(pts, color.mix(0.3).stroke_width(6)))
                                .map_err(|e| e.to_string())?;
                        }
                        (Style::Points, _) => {
                            chart
                                .draw_series(
                                    pts.into_iter().map(|p| Circle::new(p, 3, color.filled())),
                                )
                                .map_err(|e| e.to_string())?;
                        }
                    }
                }
                for (k, note) in self.notes.iter().enumerate() {
                    let at = (
                        x0 + 0.02 * (x1 - x0),
                        y1 - (0.03 + 0.05 * k as f64) * (y1 - y0),
                    );
                    chart
                        .plotting_area()
                        .draw(&Text::new(
                            note.clone(),
                            at,
                            ("sans-serif", 13).into_font().color(&BLACK),
                        ))
                        .map_err(|e| e.to_string())?;
                }
            }};
        }
        draw!(x0..x1, y0..y1);
        if with_legend {
            let draw = |e: Result<(), _>| {
                e.map_err(|e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string())
            };
            let row = |k: usize| 44 + 18 * i32::try_from(k).unwrap_or(i32::MAX / 64);
            // the bar groups first (drawn under the series), then the series
            for (k, g) in self.bars.iter().enumerate() {
                let color = PALETTE[g.color.unwrap_or(k) % PALETTE.len()];
                let y = row(k);
                draw(legend_area.draw(&Rectangle::new(
                    [(6, y - 4), (24, y + 4)],
                    color.mix(0.6).filled(),
                )))?;
                draw(legend_area.draw(&Text::new(
                    g.label.as_str(),
                    (32, y - 6),
                    ("sans-serif", 12).into_font().color(&BLACK),
                )))?;
            }
            for (i, s) in self.series.iter().enumerate() {
                let color = color_of(i, s);
                let y = row(self.bars.len() + i);
                match (s.style, DASH_PATTERNS[s.dash_pattern(i)]) {
                    (Style::Points, _) => {
                        draw(legend_area.draw(&Circle::new((14, y), 3, color.filled())))?;
                    }
                    (Style::Band, _) => draw(legend_area.draw(&PathElement::new(
                        vec![(4, y), (26, y)],
                        color.mix(0.3).stroke_width(6),
                    )))?,
                    (Style::Line, (0, _)) => draw(legend_area.draw(&PathElement::new(
                        vec![(4, y), (26, y)],
                        color.stroke_width(2),
                    )))?,
                    (Style::Line, (dash, gap)) => {
                        let mut x = 4;
                        while x < 26 {
                            let end = (x + i32::try_from(dash).unwrap_or(8)).min(26);
                            draw(legend_area.draw(&PathElement::new(
                                vec![(x, y), (end, y)],
                                color.stroke_width(2),
                            )))?;
                            x = end + i32::try_from(gap).unwrap_or(4);
                        }
                    }
                }
                draw(legend_area.draw(&Text::new(
                    s.label.as_str(),
                    (32, y - 6),
                    ("sans-serif", 12).into_font().color(&BLACK),
                )))?;
            }
        }
        Ok(())
    }
}

/// Width of the legend strip: room for the longest label at ~6.6 px per character of the
/// 12 px font, the sample line and margins, between 110 and 320 px.
fn legend_width(series: &[Series], bars: &[Bars]) -> u32 {
    let chars = series
        .iter()
        .map(|s| s.label.chars().count())
        .chain(bars.iter().map(|b| b.label.chars().count()))
        .max()
        .unwrap_or(0);
    u32::try_from(chars * 66 / 10 + 44)
        .unwrap_or(320)
        .clamp(110, 320)
}

/// Renders `plots` as panels stacked top to bottom in one SVG document, 800 px wide and
/// `panel_height` px per panel (e.g. the normal and the tangential forces of a figure).
pub fn stack_svg(plots: &[Plot], panel_height: u32) -> Result<String, Error> {
    render_stack(plots, panel_height).map_err(Error::Render)
}

fn render_stack(plots: &[Plot], panel_height: u32) -> Result<String, String> {
    let mut svg = String::new();
    {
        let n = plots.len().max(1);
        let height = panel_height.saturating_mul(u32::try_from(n).unwrap_or(u32::MAX));
        let root = SVGBackend::with_string(&mut svg, (800, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        for (p, area) in plots.iter().zip(root.split_evenly((n, 1))) {
            p.draw_on(&area)?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// What a figure file holds.
#[derive(Debug, Clone)]
pub enum Figure {
    /// One plot, 800 x 500 px.
    Plot(Plot),
    /// Panels stacked top to bottom, 800 px wide and `panel_height` px each ([`stack_svg`]).
    Stack {
        /// The panels, top first.
        panels: Vec<Plot>,
        /// Height of each panel \[px\].
        panel_height: u32,
    },
    /// A correlation matrix as a heat map ([`heatmap_svg`]).
    Heatmap {
        /// Caption.
        title: String,
        /// Row and column names.
        names: Vec<String>,
        /// The matrix, row by row.
        matrix: Vec<Vec<f64>>,
    },
}

impl Figure {
    /// The SVG document.
    pub fn to_svg(&self) -> Result<String, Error> {
        match self {
            Figure::Plot(p) => p.to_svg(),
            Figure::Stack {
                panels,
                panel_height,
            } => stack_svg(panels, *panel_height),
            Figure::Heatmap {
                title,
                names,
                matrix,
            } => Ok(heatmap_svg(title, names, matrix)),
        }
    }
}

impl From<Plot> for Figure {
    fn from(p: Plot) -> Self {
        Figure::Plot(p)
    }
}

/// The colour of a correlation `v` in the heat maps: blue at -1, white at 0, red at +1
/// (clamped); `None` for a non-finite value.
pub fn correlation_rgb(v: f64) -> Option<(f64, f64, f64)> {
    if !v.is_finite() {
        return None;
    }
    let a = v.clamp(-1.0, 1.0);
    Some(if a >= 0.0 {
        (255.0, 255.0 * (1.0 - a), 255.0 * (1.0 - a))
    } else {
        (255.0 * (1.0 + a), 255.0 * (1.0 + a), 255.0)
    })
}

/// A correlation matrix as an SVG heat map (blue -1, white 0, red +1; values printed) with
/// its colour bar, drawn with plotters like every other figure (same fonts and text).
pub fn heatmap_svg(title: &str, names: &[String], m: &[Vec<f64>]) -> String {
    let n = u32::try_from(names.len()).unwrap_or(u32::MAX / 64).min(200);
    let (cell, left, top, bar) = (44u32, 60u32, 64u32, 90u32);
    let (w, h) = (left + cell * n + bar, (top + cell * n + 24).max(top + 220));
    let mut svg = String::new();
    let drawn = (|| -> Result<(), String> {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        let e = |r: Result<(), DrawingAreaErrorKind<_>>| r.map_err(|e| e.to_string());
        e(root.fill(&WHITE))?;
        e(root.draw(&Text::new(title, (10, 10), ("sans-serif", 16).into_font())))?;
        let px = |k: u32| i32::try_from(k).unwrap_or(i32::MAX / 2);
        let font = ("sans-serif", 11).into_font();
        let centred = |x: i32, y: i32, t: &str| {
            Text::new(
                t.to_string(),
                (x, y),
                TextStyle::from(font.clone()).pos(Pos::new(HPos::Center, VPos::Center)),
            )
        };
        for (i, name) in names.iter().enumerate().take(n as usize) {
            let c = px(left + cell * i as u32 + cell / 2);
            e(root.draw(&centred(c, px(top) - 10, name)))?;
            e(root.draw(&Text::new(
                name.clone(),
                (px(left) - 6, px(top + cell * i as u32 + cell / 2)),
                TextStyle::from(font.clone()).pos(Pos::new(HPos::Right, VPos::Center)),
            )))?;
        }
        for (i, row) in m.iter().enumerate().take(n as usize) {
            for (j, &v) in row.iter().enumerate().take(n as usize) {
                let (r, g, b) = correlation_rgb(v).unwrap_or((200.0, 200.0, 200.0));
                let (x, y) = (px(left + cell * j as u32), px(top + cell * i as u32));
                let fill = RGBColor(r as u8, g as u8, b as u8);
                e(root.draw(&Rectangle::new(
                    [(x, y), (x + px(cell), y + px(cell))],
                    fill.filled(),
                )))?;
                e(root.draw(&Rectangle::new(
                    [(x, y), (x + px(cell), y + px(cell))],
                    RGBColor(136, 136, 136),
                )))?;
                let label = if v.is_finite() {
                    format!("{v:.2}")
                } else {
                    "-".into()
                };
                e(root.draw(&centred(x + px(cell / 2), y + px(cell / 2), &label)))?;
            }
        }
        // the colour bar: +1 at the top, -1 at the bottom, 180 px
        let (bx, by, bh) = (px(left + cell * n + 24), px(top), 180);
        for k in 0..bh {
            let v = 1.0 - 2.0 * f64::from(k) / f64::from(bh - 1);
            let (r, g, b) = correlation_rgb(v).unwrap_or((200.0, 200.0, 200.0));
            e(root.draw(&Rectangle::new(
                [(bx, by + k), (bx + 16, by + k + 1)],
                RGBColor(r as u8, g as u8, b as u8).filled(),
            )))?;
        }
        e(root.draw(&Rectangle::new(
            [(bx, by), (bx + 16, by + bh)],
            RGBColor(136, 136, 136),
        )))?;
        for (v, y) in [("+1", by), ("0", by + bh / 2), ("-1", by + bh)] {
            e(root.draw(&Text::new(
                v,
                (bx + 22, y),
                TextStyle::from(font.clone()).pos(Pos::new(HPos::Left, VPos::Center)),
            )))?;
        }
        e(root.draw(&Text::new("r", (bx + 4, by - 14), font.clone())))?;
        root.present().map_err(|e| e.to_string())
    })();
    if let Err(e) = drawn {
        return format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\"><text>{}</text></svg>\n",
            crate::html::escape(&e)
        );
    }
    svg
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

    /// The envelope keeps every bucket's extremes: a one-sample spike survives a 100-fold
    /// decimation, the output stays within its budget and in x order.
    #[test]
    fn envelope_uniform_is_the_envelope_of_its_points() {
        // a signal with repeats (ties pick the first), NaN, a bucket of NaN only,
        // infinities (left out like NaN) and zeros of both signs (equal: the first kept)
        let y: Vec<f64> = (0..10_007)
            .map(|i| match i {
                500..=520 => f64::NAN,
                530 | 7001 => f64::INFINITY,
                531 | 7003 => f64::NEG_INFINITY,
                2000..=2100 if i % 2 == 0 => -0.0,
                2000..=2100 => 0.0,
                _ => ((i * 7919) % 613) as f64 / 61.0 - 5.0,
            })
            .collect();
        for (start, rate, max) in [(0.0, 1000.0, 400), (12.5, 1600.0, 3), (3.0, 7.0, 20_000)] {
            let pts: Vec<(f64, f64)> = (0..y.len())
                .map(|i| (start + i as f64 / rate, y[i]))
                .collect();
            let want = envelope(&pts, max);
            let got = envelope_uniform(y.len(), start, rate, |i| y[i], max);
            assert_eq!(
                format!("{got:?}"),
                format!("{want:?}"),
                "{start} {rate} {max}"
            );
        }
    }

    #[test]
    fn envelope_keeps_peaks_within_budget() {
        let mut pts: Vec<(f64, f64)> = (0..10_000).map(|i| (i as f64, 0.0)).collect();
        pts[4321].1 = 7.0;
        pts[777].1 = -3.0;
        let e = envelope(&pts, 100);
        assert!(e.len() <= 100, "{}", e.len());
        assert!(e.contains(&(4321.0, 7.0)) && e.contains(&(777.0, -3.0)));
        assert!(e.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(envelope(&pts[..50], 100).len(), 50);
    }

    #[test]
    fn stacked_panels_render_every_title() {
        let a = Plot::new("top", "t", "y").with(Series::line("a", vec![(0.0, 1.0), (1.0, 2.0)]));
        let b = Plot::new("bottom", "t", "y")
            .with(Series::band("b true", vec![(0.0, 1.0), (1.0, 2.0)]).colored(1))
            .with(Series::line("b", vec![(0.0, 1.1), (1.0, 2.1)]).colored(1));
        let svg = stack_svg(&[a, b], 300).unwrap();
        assert!(svg.contains("top") && svg.contains("bottom") && svg.contains("b true"));
        assert!(svg.contains("height=\"600\""), "{}", &svg[..200]);
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick_label(400.0), "400");
        assert_eq!(tick_label(1000.0), "1000");
        assert_eq!(tick_label(0.25), "0.25");
        assert_eq!(tick_label(9.999999999999999e-16), "1e-15");
        assert_eq!(tick_label(2.5e-4), "2.5e-4");
        assert_eq!(tick_label(-1.5), "-1.5");
        assert_eq!(tick_label(123456.0), "1.235e5");
        assert_eq!(tick_label(0.0), "0");
        assert_eq!(tick_label(0.1 + 0.2), "0.3");
    }

    /// The PSD of a road on log axes: no label carries rounding noise.
    #[test]
    fn log_axis_labels_carry_no_rounding_noise() {
        let pts: Vec<(f64, f64)> = (1..200)
            .map(|i| (0.01 * i as f64, 1e-4 * (0.01 * i as f64).powi(-2)))
            .collect();
        let svg = Plot::new("PSD", "n", "G")
            .log_log()
            .with(Series::line("a", pts))
            .to_svg()
            .unwrap();
        // the text nodes: what follows a '>' up to the next '<'
        let texts: Vec<&str> = svg
            .split('>')
            .filter_map(|t| t.split('<').next())
            .filter(|t| !t.trim().is_empty())
            .collect();
        assert!(texts.iter().any(|t| t.contains("e-")), "{texts:?}");
        // over several decades only the powers of ten are labelled
        let numbers: Vec<&str> = texts
            .iter()
            .map(|t| t.trim())
            .filter(|t| t.parse::<f64>().is_ok())
            .collect();
        assert!(numbers.len() >= 3, "{numbers:?}");
        for t in numbers {
            let v: f64 = t.parse().unwrap();
            if v > 0.0 {
                assert!(
                    (v.log10() - v.log10().round()).abs() < 1e-9,
                    "{t} is not a power of ten"
                );
            }
        }
        let noisy: Vec<&&str> = texts
            .iter()
            .filter(|t| t.contains("99999") || t.contains("00000"))
            .collect();
        assert!(noisy.is_empty(), "noisy tick labels: {noisy:?}");
    }

    /// The `<text>` nodes of an SVG with their x coordinate.
    fn texts(svg: &str) -> Vec<(f64, String)> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| {
                let x = t.split("x=\"").nth(1)?.split('"').next()?.parse().ok()?;
                let body = t.split('>').nth(1)?.split('<').next()?.trim().to_string();
                Some((x, body))
            })
            .collect()
    }

    /// Issue 17: the legend is a strip right of the plot area (it never covers data), it has
    /// one entry per series (none left out), and beyond ten series the dash pattern
    /// changes, so that no two series look alike.
    #[test]
    fn legend_outside_the_plot_with_one_entry_per_series() {
        let mut p = Plot::new("many", "x", "y");
        for k in 0..12 {
            let pts = (0..50).map(|i| (i as f64, (k * i) as f64)).collect();
            p = p.with(Series::line(&format!("series number {k}"), pts));
        }
        let svg = p.to_svg().unwrap();
        let t = texts(&svg);
        let width = legend_width(&p.series, &[]);
        for k in 0..12 {
            let label = format!("series number {k}");
            let at: Vec<&(f64, String)> = t.iter().filter(|(_, b)| *b == label).collect();
            assert_eq!(at.len(), 1, "{label}: one legend entry");
            assert!(
                at[0].0 >= f64::from(800 - width),
                "{label} at x = {}",
                at[0].0
            );
        }
        // every tick label is left of the legend strip
        let ticks: Vec<_> = t.iter().filter(|(_, b)| b.parse::<f64>().is_ok()).collect();
        assert!(!ticks.is_empty());
        assert!(
            ticks.iter().all(|(x, _)| *x < f64::from(800 - width)),
            "{ticks:?}"
        );
        let patterns: Vec<usize> = p
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| s.dash_pattern(i))
            .collect();
        assert_eq!(patterns[0], 0);
        assert_ne!(patterns[0], patterns[10], "same colour, other dash");
        assert_eq!(
            Series::line("a", vec![])
                .colored(1)
                .dashed()
                .dash_pattern(0),
            1
        );
    }

    /// Issue 17: tick labels carry no rounding noise and stay short on awkward ranges,
    /// linear and logarithmic (a 25-decade PSD, 0.1 + 0.2 steps, values near 1e5).
    #[test]
    fn tick_labels_stay_short_on_awkward_ranges() {
        let plots = [
            Plot::new("psd", "n", "G").log_log().with(Series::line(
                "a",
                (1..400)
                    .map(|i| (0.01 * f64::from(i), 1e-25_f64.powf(f64::from(i) / 400.0)))
                    .collect(),
            )),
            Plot::new("lin", "x", "y").with(Series::line(
                "a",
                (0..30)
                    .map(|i| (0.1 * f64::from(i) + 0.2, 99_990.0 + 0.3 * f64::from(i)))
                    .collect(),
            )),
            Plot::new("tiny", "x", "y").with(Series::line(
                "a",
                (0..30)
                    .map(|i| (f64::from(i), 1e-7 * f64::from(i)))
                    .collect(),
            )),
        ];
        for p in plots {
            let svg = p.to_svg().unwrap();
            for (_, t) in texts(&svg) {
                if t.parse::<f64>().is_ok() {
                    assert!(t.len() <= 9, "{}: tick label {t:?}", p.title);
                }
            }
        }
    }

    /// Issue 17: the heat map is drawn by plotters (the same text as every figure), prints
    /// each value and carries its colour bar from -1 to +1.
    #[test]
    fn heatmap_has_values_and_a_colour_bar() {
        let names = vec!["k1".to_string(), "c2".to_string(), "J1".to_string()];
        let m = vec![
            vec![1.0, -0.25, 0.7],
            vec![-0.25, 1.0, f64::NAN],
            vec![0.7, f64::NAN, 1.0],
        ];
        let svg = heatmap_svg("r over the front", &names, &m);
        let t: Vec<String> = texts(&svg).into_iter().map(|(_, b)| b).collect();
        for want in [
            "r over the front",
            "-0.25",
            "0.70",
            "+1",
            "-1",
            "-",
            "k1",
            "J1",
        ] {
            assert!(t.iter().any(|b| b == want), "{want} missing in {t:?}");
        }
        assert!(
            svg.matches("<rect").count() >= 9 + 180,
            "cells and the colour bar"
        );
    }

    #[test]
    fn empty_plot_still_renders() {
        assert!(Plot::new("empty", "x", "y").to_svg().is_ok());
    }
}
