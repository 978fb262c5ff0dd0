//! `report.html`: one self-contained page per experiment - every script and style inlined,
//! no network at view time, opens from disk. It shows the headline numbers of
//! `summary.json` as a table with units (from the key's unit suffix, `_m`, `_s`, `_hz`,
//! `_n`, `_m_s2`, ...), every figure of the experiment as an interactive chart (uPlot
//! 1.6.32, vendored in `vendor/` with its MIT licence: zoom by dragging, double-click to
//! reset, values at the cursor in the legend, series toggled by clicking their legend
//! entry), the heat maps as coloured tables, the list of files, the experiment's resolved
//! config and its provenance. [`index_html`] is the run folder's `index.html`: one row per
//! experiment with a link to its report.
//!
//! The charts are drawn from the same [`Figure`]s as the SVG files: each series keeps its
//! own points and the page aligns them on the union of their x values (uPlot's data model),
//! lines bridging the gaps. Beyond the 10 colours of the palette series are told apart by
//! dash patterns. The page sets `data-charts` on `<body>` to the number of charts it drew
//! and `data-errors` to the number that failed, which the Chromium test reads.

use std::fmt::Write as _;

use serde_json::{Value, json};

use crate::{
    Artifacts, Document, Error, Figure, FrontView, Plot, Style, View, envelope, format_number,
};

/// The vendored uPlot's version.
pub const UPLOT_VERSION: &str = "1.6.32";
const UPLOT_JS: &str = include_str!("../vendor/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("../vendor/uPlot.min.css");

/// The unit of a summary key from its suffix (`rms4_accel_m_s2` -> `m/s^2`), or "".
pub fn unit_of(key: &str) -> &'static str {
    const UNITS: [(&str, &str); 21] = [
        ("_m_s2", "m/s²"),
        ("_n_s", "N s"),
        ("_rad_s", "rad/s"),
        ("_ns_m", "N s/m"),
        ("_n_m", "N/m"),
        ("_m_s", "m/s"),
        ("_cycles_per_m", "cycles/m"),
        ("_m3", "m³"),
        ("_mm", "mm"),
        ("_nm", "N m"),
        ("_hz", "Hz"),
        ("_kg", "kg"),
        ("_deg", "°"),
        ("_rad", "rad"),
        ("_ns", "ns"),
        ("_pct", "%"),
        ("_ms", "ms"),
        ("_n", "N"),
        ("_s", "s"),
        ("_m", "m"),
        ("_g", "g"),
    ];
    let k = key.to_ascii_lowercase();
    UNITS
        .iter()
        .find(|(suffix, _)| k.ends_with(suffix))
        .map_or("", |(_, u)| u)
}

/// The unit of a dotted summary key: of its last segment with a unit suffix
/// (`braking_impulse_n_s.front` -> `N s`, `input_checks[0].time_s` -> `s`).
pub fn unit_of_path(key: &str) -> &'static str {
    key.rsplit('.')
        .map(|seg| unit_of(seg.split('[').next().unwrap_or(seg)))
        .find(|u| !u.is_empty())
        .unwrap_or("")
}

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The summary flattened to (dotted key, value text) rows: numbers in shortest round-trip
/// form, short numeric arrays inline, long ones as their length.
fn flatten(prefix: &str, v: &Value, rows: &mut Vec<(String, String)>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, rows);
            }
        }
        Value::Array(items) if items.iter().all(|x| !x.is_object()) && items.len() <= 8 => {
            let cells: Vec<String> = items.iter().map(cell).collect();
            rows.push((prefix.to_string(), format!("[{}]", cells.join(", "))));
        }
        Value::Array(items) if items.iter().all(|x| !x.is_object()) => {
            rows.push((prefix.to_string(), format!("[{} values]", items.len())));
        }
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), x, rows);
            }
        }
        x => rows.push((prefix.to_string(), cell(x))),
    }
}

fn cell(v: &Value) -> String {
    match v {
        Value::Null => "-".into(),
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), format_number),
        Value::String(s) => s.clone(),
        x => x.to_string(),
    }
}

/// Points per line or band series in a chart: longer series are decimated by
/// [`envelope`] (each bucket's minimum and maximum, so short peaks survive); the full data
/// stays in the CSV files. 2000 points are four per pixel of a 500 px wide plot area.
pub const DISPLAY_POINTS: usize = 2000;

/// A value for the page: rounded to 6 significant digits (a pixel is ~1/500 of an axis;
/// the hover shows 5), `null` when not finite. Halves the page against 17-digit numbers.
fn finite(v: f64) -> Value {
    if !v.is_finite() {
        return Value::Null;
    }
    json!(round_6_digits(v))
}

/// $10^k$ for $k \le 22$: every one exact in `f64`.
const POW10_EXACT: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// `format!("{v:.5e}").parse()`, bit for bit, without the text (the report page rounds
/// every point it draws; the formatter was an eighth of a five-file telemetry run, issue 16):
/// $|v|$ scaled by an exact power of ten to $[10^5, 10^6)$ (one rounding, relative error
/// $\le 2^{-53}$, so $< 2 \cdot 10^{-10}$ absolute), rounded to the integer $m$ (correct
/// unless the fraction lies within $10^{-9}$ of one half), and $m \cdot 10^{-k}$ formed by
/// one multiplication or division by the exact power: the correctly rounded value of the
/// decimal, which is what `parse` returns. Ties, zeros, exponents beyond $10^{\pm 22}$ and
/// scalings that miss the range take the formatter.
fn round_6_digits(v: f64) -> f64 {
    let slow = |v: f64| -> f64 { format!("{v:.5e}").parse().unwrap_or(v) };
    let a = v.abs();
    if !(a.is_finite() && a > 0.0) {
        return slow(v);
    }
    let k = 5 - a.log10().floor() as i32;
    let Some(&p) = POW10_EXACT.get(k.unsigned_abs() as usize) else {
        return slow(v);
    };
    let scaled = if k >= 0 { a * p } else { a / p };
    if !(99_999.5..999_999.5).contains(&scaled) {
        return slow(v);
    }
    let t = scaled.trunc();
    let frac = scaled - t; // exact: scaled < 2^53
    if (frac - 0.5).abs() < 1e-9 {
        return slow(v);
    }
    let m = if frac > 0.5 { t + 1.0 } else { t };
    let r = if k >= 0 { m / p } else { m * p };
    r.copysign(v)
}

/// Decades a log axis of a chart spans at most: uPlot draws nothing on a log axis of ~24
/// decades (a road PSD whose Welch estimate falls to 1e-24 at the Nyquist end), so values
/// more than 12 decades below the largest are left out of the chart (the SVG and the CSV
/// keep them).
pub const MAX_LOG_DECADES: f64 = 12.0;

/// A chart's JSON for the page's script (long series decimated to [`DISPLAY_POINTS`], log
/// axes cut to [`MAX_LOG_DECADES`]).
pub fn chart_spec(p: &Plot) -> Value {
    let floor = |log: bool, v: &dyn Fn(&(f64, f64)) -> f64| -> f64 {
        if !log {
            return f64::NEG_INFINITY;
        }
        let top = p
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(v))
            .filter(|x| x.is_finite() && *x > 0.0)
            .fold(f64::NEG_INFINITY, f64::max);
        top * 10f64.powf(-MAX_LOG_DECADES)
    };
    let (fx, fy) = (floor(p.log_x, &|q| q.0), floor(p.log_y, &|q| q.1));
    let series: Vec<Value> = p
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let pts = envelope(&s.points, DISPLAY_POINTS);
            let keep = |q: &(f64, f64)| !(q.0 < fx || q.1 < fy);
            json!({
                "label": s.label,
                "style": match s.style { Style::Line => "line", Style::Points => "points", Style::Band => "band" },
                "color": s.color,
                "dash": s.dash_pattern(i),
                "x": pts.iter().map(|q| if keep(q) { finite(q.0) } else { Value::Null }).collect::<Vec<_>>(),
                "y": pts.iter().map(|q| if keep(q) { finite(q.1) } else { Value::Null }).collect::<Vec<_>>(),
            })
        })
        .collect();
    // bar groups as their tops (base + height) at each centre: the page draws the groups
    // of a stack from the top one down, so that each lower group covers the one above
    let bars: Vec<Value> = p
        .bars
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let top = |i: usize, h: f64| b.base.get(i).copied().unwrap_or(0.0) + h;
            json!({
                "label": b.label,
                "color": b.color.unwrap_or(k),
                "x": b.points.iter().map(|q| finite(q.0)).collect::<Vec<_>>(),
                "y": b.points.iter().enumerate().map(|(i, q)| finite(top(i, q.1))).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({
        "title": p.title, "x_label": p.x_label, "y_label": p.y_label,
        "log_x": p.log_x, "log_y": p.log_y, "series": series, "bars": bars,
        "spans": p.spans.iter().map(|s| json!([finite(s.0), finite(s.1), s.2])).collect::<Vec<_>>(),
        "notes": p.notes,
    })
}

fn front_spec(f: &FrontView) -> Value {
    json!({
        "title": f.title,
        "columns": f.columns,
        "rows": f.rows.iter().map(|r| r.iter().map(|v| finite(*v)).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "axes": [f.axes.0, f.axes.1],
        "details": f.details.iter().map(|d| d.iter().map(chart_spec).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "reference": f.reference.iter().map(|p| json!([finite(p.0), finite(p.1)])).collect::<Vec<_>>(),
    })
}

/// The data of an experiment's report, from the documents and views it wrote: one section
/// per figure file (its charts or its heat map) and per view, and the list of files. The
/// CLI writes it as `report-data.json` beside `report.html`, so that `suspension report
/// DIR` can draw the page again without running anything.
pub fn report_data(files: &Artifacts) -> Value {
    let mut sections = Vec::new();
    // the fronts to explore first, then the files' figures, then the report-only charts
    for (heading, view) in &files.views {
        if let View::Front(f) = view {
            sections.push(json!({"heading": heading, "front": front_spec(f)}));
        }
    }
    for (name, doc) in &files.files {
        let Document::Figure(f) = doc else { continue };
        sections.push(match f {
            Figure::Plot(p) => json!({"heading": name, "charts": [chart_spec(p)]}),
            Figure::Stack { panels, .. } => {
                json!({"heading": name, "charts": panels.iter().map(chart_spec).collect::<Vec<_>>()})
            }
            Figure::Heatmap {
                title,
                names,
                matrix,
            } => json!({"heading": name, "heatmap": {
                "title": title, "names": names,
                "matrix": matrix.iter().map(|r| r.iter().map(|v| finite(*v)).collect::<Vec<_>>()).collect::<Vec<_>>(),
            }}),
        });
    }
    for (heading, view) in &files.views {
        if let View::Chart(p) = view {
            sections.push(json!({"heading": heading, "charts": [chart_spec(p)]}));
        }
    }
    let names: Vec<&str> = files.files.iter().map(|(n, _)| n.as_str()).collect();
    json!({"version": 1, "sections": sections, "files": names})
}

/// A heat map as a coloured HTML table (blue -1, white 0, red +1) with its colour bar.
fn heatmap_table(h: &Value) -> String {
    let title = h["title"].as_str().unwrap_or("");
    let names: Vec<&str> = h["names"]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let mut s = format!(
        "<h3>{}</h3><div class=\"heatwrap\"><table class=\"heat\"><tr><th></th>",
        escape(title)
    );
    for n in &names {
        let _ = write!(s, "<th>{}</th>", escape(n));
    }
    s.push_str("</tr>");
    for (i, row) in h["matrix"].as_array().into_iter().flatten().enumerate() {
        let _ = write!(
            s,
            "<tr><th>{}</th>",
            escape(names.get(i).copied().unwrap_or(""))
        );
        for v in row.as_array().into_iter().flatten() {
            let v = v.as_f64().unwrap_or(f64::NAN);
            let (bg, text) = match crate::plot::correlation_rgb(v) {
                Some((r, g, b)) => (format!("rgb({r:.0},{g:.0},{b:.0})"), format!("{v:.2}")),
                None => ("#ccc".to_string(), "-".to_string()),
            };
            let _ = write!(s, "<td style=\"background:{bg}\" title=\"{v}\">{text}</td>");
        }
        s.push_str("</tr>");
    }
    s.push_str(
        "</table><div class=\"colorbar\"><span>+1</span><div class=\"bar\"></div><span>-1</span></div></div>",
    );
    s
}

/// What a report shows.
#[derive(Debug, Clone, Copy)]
pub struct ReportPage<'a> {
    /// The experiment's name.
    pub name: &'a str,
    /// Its kind (`road`, `estimate`, ...).
    pub kind: &'a str,
    /// Its `summary.json`.
    pub summary: &'a Value,
    /// Its resolved config (TOML text).
    pub config: &'a str,
    /// (what, value) pairs: tool version, commit, config and input hashes, ...
    pub provenance: &'a [(String, String)],
    /// Its [`report_data`].
    pub data: &'a Value,
}

/// The page of one experiment (see the module docs).
pub fn experiment_html(page: &ReportPage<'_>) -> Result<String, Error> {
    let mut charts: Vec<&Value> = Vec::new();
    let mut fronts: Vec<&Value> = Vec::new();
    let mut body = String::new();
    let mut toc = String::new();
    for (k, sec) in page.data["sections"]
        .as_array()
        .into_iter()
        .flatten()
        .enumerate()
    {
        let heading = sec["heading"].as_str().unwrap_or("");
        let _ = write!(toc, "<a href=\"#s{k}\">{}</a> ", escape(heading));
        let _ = write!(
            body,
            "<section class=\"figure\" id=\"s{k}\"><h2>{}</h2>",
            escape(heading)
        );
        for c in sec["charts"].as_array().into_iter().flatten() {
            let _ = write!(
                body,
                "<div class=\"chart\" data-chart=\"{}\"></div>",
                charts.len()
            );
            charts.push(c);
        }
        if let Some(f) = sec.get("front") {
            let _ = write!(
                body,
                "<div class=\"front\" data-front=\"{}\"></div>",
                fronts.len()
            );
            fronts.push(f);
        }
        if let Some(h) = sec.get("heatmap") {
            body.push_str(&heatmap_table(h));
        }
        if let Some(img) = sec["image"].as_str() {
            let _ = write!(body, "<img src=\"{0}\" alt=\"{0}\">", escape(img));
        }
        body.push_str("</section>");
    }
    let mut listed = String::new();
    for name in page.data["files"].as_array().into_iter().flatten() {
        let name = name.as_str().unwrap_or("");
        let _ = write!(listed, "<li><a href=\"{0}\">{0}</a></li>", escape(name));
    }
    let mut rows = Vec::new();
    flatten("", page.summary, &mut rows);
    let mut table =
        String::from("<table class=\"summary\"><tr><th>key</th><th>value</th><th>unit</th></tr>");
    for (k, v) in &rows {
        let _ = write!(
            table,
            "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(k),
            escape(v),
            unit_of_path(k)
        );
    }
    table.push_str("</table>");
    let mut prov = String::from("<table class=\"summary\">");
    for (k, v) in page.provenance {
        let _ = write!(
            prov,
            "<tr><td>{}</td><td>{}</td></tr>",
            escape(k),
            escape(v)
        );
    }
    prov.push_str("</table>");
    let data = serde_json::to_string(&json!({"charts": charts, "fronts": fronts}))
        .map_err(|e| Error::Input(format!("chart data: {e}")))?
        .replace("</", "<\\/");
    let title = format!("{} ({})", page.name, page.kind);
    Ok(format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{t}</title>
<meta name="generator" content="suspension report, uPlot {UPLOT_VERSION}">
<style>{UPLOT_CSS}</style>
<style>{STYLE}</style>
</head><body data-charts="0" data-fronts="0" data-errors="0">
<h1>{t}</h1>
<nav><a href="{up}index.html">all experiments</a> · <a href="summary.json">summary.json</a> · <a href="config.resolved.toml">config.resolved.toml</a></nav>
<p class="help">Charts: drag to zoom (x and y), double-click to reset, click a legend entry to hide or show its series; values at the cursor in the legend. Fronts: hover a design for its values, click it for its curves; drag along an axis of the parallel coordinates to keep a range, double-click to clear.</p>
<h2>Headline numbers</h2>
<div class="scroll">{table}</div>
<nav class="toc">{toc}</nav>
{body}
<h2>Files</h2><ul>{listed}</ul>
<h2>Resolved config</h2><pre>{config}</pre>
<h2>Provenance</h2>{prov}
<script type="application/json" id="charts">{data}</script>
<script>{UPLOT_JS}</script>
<script>{SCRIPT}</script>
</body></html>
"#,
        t = escape(&title),
        config = escape(page.config),
        up = "../".repeat(page.name.split('/').count()),
    ))
}

/// A folder path as a link: `%` (of the sweep folders' `%XX` escapes) written `%25`, so
/// that the browser does not decode it, and HTML-escaped.
pub fn href(path: &str) -> String {
    escape(&path.replace('%', "%25"))
}

/// One experiment of a run folder's index.
#[derive(Debug, Clone)]
pub struct IndexEntry {
    /// Its name (the folder).
    pub name: String,
    /// Its kind.
    pub kind: String,
    /// A few (key, value) headline numbers.
    pub headline: Vec<(String, String)>,
}

/// The run folder's `index.html`: every experiment with its kind, a link to its report and
/// its first headline numbers.
pub fn index_html(title: &str, entries: &[IndexEntry]) -> String {
    let mut rows = String::new();
    for e in entries {
        let numbers: Vec<String> = e
            .headline
            .iter()
            .map(|(k, v)| format!("{} = {v} {}", escape(k), unit_of_path(k)))
            .collect();
        let _ = write!(
            rows,
            "<tr><td><a href=\"{3}/report.html\">{0}</a></td><td>{1}</td><td>{2}</td></tr>",
            escape(&e.name),
            escape(&e.kind),
            numbers.join("<br>"),
            href(&e.name)
        );
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title><style>{STYLE}</style></head><body>\n<h1>{t}</h1>\n<table class=\"summary\"><tr><th>experiment</th><th>kind</th><th>headline</th></tr>{rows}</table>\n</body></html>\n",
        t = escape(title)
    )
}

/// The first `n` scalar (key, value) rows of a summary, for the index.
pub fn headline(summary: &Value, n: usize) -> Vec<(String, String)> {
    let mut rows = Vec::new();
    flatten("", summary, &mut rows);
    rows.into_iter()
        .filter(|(k, v)| {
            k != "name" && k != "kind" && !k.starts_with("provenance.") && !v.starts_with('[')
        })
        .take(n)
        .collect()
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:1.5em auto;max-width:1100px;padding:0 1em;color:#222}\
table.summary{border-collapse:collapse;font-size:13px}table.summary td,table.summary th{border:1px solid #ccc;padding:2px 8px;text-align:left}\
table.heat{border-collapse:collapse;font-size:11px}table.heat td{width:44px;height:30px;text-align:center;border:1px solid #888}\
.heatwrap{display:flex;gap:12px;align-items:center}.colorbar{display:flex;flex-direction:column;align-items:center;font-size:11px}\
.colorbar .bar{width:16px;height:180px;border:1px solid #888;background:linear-gradient(rgb(255,0,0),rgb(255,255,255),rgb(0,0,255))}\
pre{background:#f6f6f6;padding:1em;overflow:auto;font-size:12px;max-height:420px}\
.scroll{max-height:340px;overflow:auto;display:inline-block;border:1px solid #ddd}nav.toc{margin:1em 0;font-size:13px;line-height:1.8}nav.toc a{margin-right:.8em}section.figure{margin:1.5em 0}.chart{min-height:420px}\
p.help{font-size:12px;color:#555}.ftitle{font-weight:600;margin:.5em 0}.ftop{display:flex;gap:16px;align-items:flex-start}\
.tip{font-size:12px;min-width:260px;max-height:400px;overflow:auto;border:1px solid #ddd;padding:6px}.tip td{padding:0 6px}\
canvas.scatter,canvas.parallel{border:1px solid #eee;cursor:crosshair}.details{display:flex;flex-wrap:wrap;gap:8px}.details .chart{width:540px}.notes{font-size:12px;color:#333;margin:2px 0 0 70px}";

/// Draws every chart of `#charts` (uPlot) and every front (canvas scatter, parallel
/// coordinates, the clicked design's charts); counts drawn and failed ones on `<body>`.
/// With `#selftest` in the URL it then drives the page as a user would (a mouse move over
/// every chart and scatter, a click on a design, a brush on a parallel axis) and writes
/// what responded into `data-*` attributes of `<body>`, which the Chromium test reads.
const SCRIPT: &str = r##"
(function () {
  const t0 = performance.now();
  const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"];
  const DASHES = [[], [8, 4], [2, 3], [14, 4]]; // plot::DASH_PATTERNS
  const DATA = JSON.parse(document.getElementById("charts").textContent);
  const plots = [], fronts = [];
  let drawn = 0, failed = 0;
  function usable(spec, x, y) {
    return x !== null && y !== null && (!spec.log_x || x > 0) && (!spec.log_y || y > 0);
  }
  function aligned(spec) {
    const xs = new Set();
    const all = (spec.bars || []).slice().reverse().concat(spec.series);
    all.forEach(s => s.x.forEach((x, i) => { if (usable(spec, x, s.y[i])) xs.add(x); }));
    const x = Array.from(xs).sort((a, b) => a - b);
    const at = new Map(x.map((v, i) => [v, i]));
    const data = [x];
    all.forEach(s => {
      const y = new Array(x.length).fill(null);
      s.x.forEach((v, i) => { if (usable(spec, v, s.y[i])) y[at.get(v)] = s.y[i]; });
      data.push(y);
    });
    return data;
  }
  // tick values are round multiples of the increment: 6 significant digits drop the
  // floating-point noise without merging neighbours (uPlot's default printed 0.0195 as 0.02)
  const ticksText = (u, splits) => splits.map(v => v === null ? "" : String(+v.toPrecision(6)));
  function makeChart(spec, el) {
    const series = [{ label: spec.x_label }];
    (spec.bars || []).slice().reverse().forEach(b => {
      const c = PALETTE[b.color % PALETTE.length];
      series.push({ label: b.label, stroke: c, fill: c + "99", width: 1, paths: uPlot.paths.bars({ size: [0.9, 200] }), points: { show: false } });
    });
    spec.series.forEach((s, i) => {
      const k = s.color === null ? i : s.color;
      const color = PALETTE[k % PALETTE.length];
      const dash = DASHES[s.dash || 0];
      if (s.style === "points") {
        series.push({ label: s.label, stroke: color, fill: color, paths: () => null, points: { show: true, size: 6, fill: color } });
      } else if (s.style === "band") {
        series.push({ label: s.label, stroke: color + "55", width: 6, spanGaps: true, points: { show: false } });
      } else {
        series.push({ label: s.label, stroke: color, width: 1.5, dash: dash, spanGaps: true, points: { show: false } });
      }
    });
    const opts = {
      title: spec.title, width: Math.max(480, el.clientWidth || 1000), height: 400,
      scales: { x: { time: false, distr: spec.log_x ? 3 : 1 }, y: { distr: spec.log_y ? 3 : 1 } },
      axes: [
        spec.log_x ? { label: spec.x_label } : { label: spec.x_label, values: ticksText },
        spec.log_y ? { label: spec.y_label, size: 70 } : { label: spec.y_label, size: 70, values: ticksText },
      ],
      cursor: { drag: { x: true, y: true, uni: 20 } },
      series: series,
      hooks: { drawClear: [u => {
        // shaded x spans (airtimes orange, idle grey) under everything
        const g = u.ctx;
        g.save();
        (spec.spans || []).forEach(s => {
          if (s[0] === null || s[1] === null) return;
          g.fillStyle = PALETTE[s[2] % PALETTE.length] + "2e";
          const a = u.valToPos(s[0], "x", true), b = u.valToPos(s[1], "x", true);
          g.fillRect(Math.min(a, b), u.bbox.top, Math.abs(b - a), u.bbox.height);
        });
        g.restore();
      }] },
    };
    const u = new uPlot(opts, aligned(spec), el);
    u.spec = spec;
    if ((spec.notes || []).length) {
      const n = document.createElement("div"); n.className = "notes";
      n.textContent = spec.notes.join(" · ");
      el.appendChild(n);
    }
    return u;
  }
  document.querySelectorAll("div.chart").forEach(el => {
    try { plots.push(makeChart(DATA.charts[Number(el.dataset.chart)], el)); drawn += 1; }
    catch (e) { failed += 1; el.textContent = "chart failed: " + e; }
  });

  function fmt(v) {
    if (v === null || v === undefined) return "-";
    const a = Math.abs(v);
    return a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(3) : String(+v.toPrecision(5));
  }
  function esc(t) { return String(t).replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;"); }
  function ticks(lo, hi, n) {
    const step0 = (hi - lo || 1) / n, mag = Math.pow(10, Math.floor(Math.log10(step0))), r = step0 / mag;
    const step = (r < 1.5 ? 1 : r < 3 ? 2 : r < 7 ? 5 : 10) * mag, out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(+v.toPrecision(12));
    return out;
  }
  function extent(vals) {
    let lo = Infinity, hi = -Infinity;
    vals.forEach(v => { if (v !== null && isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } });
    if (!isFinite(lo)) return [0, 1];
    if (hi <= lo) return [lo - 0.5, hi + 0.5];
    const p = 0.04 * (hi - lo);
    return [lo - p, hi + p];
  }
  function canvas2d(c, w, h) {
    const r = window.devicePixelRatio || 1;
    c.width = w * r; c.height = h * r; c.style.width = w + "px"; c.style.height = h + "px";
    const g = c.getContext("2d");
    g.setTransform(r, 0, 0, r, 0, 0);
    return g;
  }
  function drawFront(el, spec) {
    const cols = spec.columns, rows = spec.rows, ax = spec.axes[0], ay = spec.axes[1];
    const add = (tag, cls, parent) => { const e = document.createElement(tag); e.className = cls; (parent || el).appendChild(e); return e; };
    add("div", "ftitle").textContent = spec.title + " (" + rows.length + " designs)";
    const top = add("div", "ftop"), sc = add("canvas", "scatter", top), tip = add("div", "tip", top);
    const pc = add("canvas", "parallel"), det = add("div", "details");
    const W = 560, H = 400, M = { l: 72, r: 16, t: 12, b: 46 };
    const g = canvas2d(sc, W, H);
    const xr = extent(rows.map(r => r[ax]).concat(spec.reference.map(p => p[0])));
    const yr = extent(rows.map(r => r[ay]).concat(spec.reference.map(p => p[1])));
    const X = v => M.l + (v - xr[0]) / (xr[1] - xr[0]) * (W - M.l - M.r);
    const Y = v => H - M.b - (v - yr[0]) / (yr[1] - yr[0]) * (H - M.t - M.b);
    const ok = i => rows[i][ax] !== null && rows[i][ay] !== null;
    const state = { selected: -1, hover: -1, brushes: {} };
    const kept = i => Object.keys(state.brushes).every(k => {
      const b = state.brushes[k], v = rows[i][k];
      return v !== null && v >= b[0] && v <= b[1];
    });
    const PW = Math.max(640, el.clientWidth || 1000), PH = 320, PM = { l: 50, r: 50, t: 56, b: 28 };
    const pg = canvas2d(pc, PW, PH);
    const ranges = cols.map((_, k) => { const e = extent(rows.map(r => r[k])), p = (e[1] - e[0]) / 1.08 * 0.04; return [e[0] + p, e[1] - p]; });
    const PX = k => PM.l + (cols.length < 2 ? 0 : k / (cols.length - 1)) * (PW - PM.l - PM.r);
    const PY = (k, v) => PH - PM.b - (v - ranges[k][0]) / (ranges[k][1] - ranges[k][0]) * (PH - PM.t - PM.b);
    const PV = (k, y) => ranges[k][0] + (PH - PM.b - y) / (PH - PM.t - PM.b) * (ranges[k][1] - ranges[k][0]);
    function drawScatter() {
      g.fillStyle = "#fff"; g.fillRect(0, 0, W, H);
      g.strokeStyle = "#999"; g.fillStyle = "#333"; g.font = "11px sans-serif"; g.lineWidth = 1;
      g.strokeRect(M.l, M.t, W - M.l - M.r, H - M.t - M.b);
      g.textAlign = "center";
      ticks(xr[0], xr[1], 6).forEach(v => { g.fillText(fmt(v), X(v), H - M.b + 14); });
      g.fillText(cols[ax], (M.l + W - M.r) / 2, H - 10);
      g.textAlign = "right";
      ticks(yr[0], yr[1], 6).forEach(v => { g.fillText(fmt(v), M.l - 6, Y(v) + 4); });
      g.save(); g.translate(14, (M.t + H - M.b) / 2); g.rotate(-Math.PI / 2); g.textAlign = "center"; g.fillText(cols[ay], 0, 0); g.restore();
      if (spec.reference.length > 1) {
        g.strokeStyle = "#888"; g.beginPath();
        spec.reference.forEach((p, i) => { if (p[0] !== null && p[1] !== null) { i ? g.lineTo(X(p[0]), Y(p[1])) : g.moveTo(X(p[0]), Y(p[1])); } });
        g.stroke();
      } else if (spec.reference.length === 1 && spec.reference[0][0] !== null) {
        const p = spec.reference[0];
        g.fillStyle = PALETTE[1]; g.fillRect(X(p[0]) - 4, Y(p[1]) - 4, 8, 8);
        g.textAlign = "right"; g.fillText("reference", X(p[0]) - 7, Y(p[1]) + 4);
      }
      rows.forEach((r, i) => {
        if (!ok(i)) return;
        g.fillStyle = kept(i) ? PALETTE[0] : "#ccc";
        g.beginPath(); g.arc(X(r[ax]), Y(r[ay]), 3.5, 0, 2 * Math.PI); g.fill();
      });
      [[state.hover, PALETTE[3]], [state.selected, "#000"]].forEach(([i, c]) => {
        if (i < 0 || !ok(i)) return;
        g.strokeStyle = c; g.lineWidth = 2; g.beginPath(); g.arc(X(rows[i][ax]), Y(rows[i][ay]), 7, 0, 2 * Math.PI); g.stroke(); g.lineWidth = 1;
      });
    }
    function polyline(i) {
      pg.beginPath();
      let on = false;
      rows[i].forEach((v, k) => { if (v === null) { on = false; return; } on ? pg.lineTo(PX(k), PY(k, v)) : pg.moveTo(PX(k), PY(k, v)); on = true; });
      pg.stroke();
    }
    function drawParallel() {
      pg.fillStyle = "#fff"; pg.fillRect(0, 0, PW, PH);
      pg.lineWidth = 1;
      pg.strokeStyle = "rgba(180,180,180,0.5)";
      rows.forEach((_, i) => { if (!kept(i)) polyline(i); });
      pg.strokeStyle = "rgba(31,119,180,0.45)";
      rows.forEach((_, i) => { if (kept(i)) polyline(i); });
      pg.lineWidth = 2.5;
      if (state.hover >= 0) { pg.strokeStyle = PALETTE[3]; polyline(state.hover); }
      if (state.selected >= 0) { pg.strokeStyle = "#000"; polyline(state.selected); }
      pg.lineWidth = 1; pg.font = "11px sans-serif"; pg.fillStyle = "#333";
      cols.forEach((c, k) => {
        const x = PX(k);
        pg.strokeStyle = "#666"; pg.beginPath(); pg.moveTo(x, PM.t); pg.lineTo(x, PH - PM.b); pg.stroke();
        pg.textAlign = "center";
        if (cols.length < 2 || PX(1) - PX(0) >= 56) { // room for the range labels
          pg.fillText(fmt(ranges[k][1]), x, PM.t - 4);
          pg.fillText(fmt(ranges[k][0]), x, PH - PM.b + 14);
        }
        pg.save(); pg.translate(x, PM.t - 16); pg.rotate(-Math.PI / 7); pg.textAlign = "left"; pg.fillText(c, 0, 0); pg.restore();
        const b = state.brushes[k];
        if (b) { pg.strokeStyle = "#000"; pg.strokeRect(x - 6, PY(k, b[1]), 12, PY(k, b[0]) - PY(k, b[1])); }
      });
    }
    function redraw() { drawScatter(); drawParallel(); }
    function nearest(mx, my) {
      let best = -1, bd = 100;
      rows.forEach((r, i) => {
        if (!ok(i)) return;
        const dx = X(r[ax]) - mx, dy = Y(r[ay]) - my, d = dx * dx + dy * dy;
        if (d < bd) { bd = d; best = i; }
      });
      return best;
    }
    function showTip(i) {
      if (i < 0) { tip.textContent = "hover a design for its values, click it for its curves"; return; }
      let h = "<b>design " + i + "</b><table>";
      cols.forEach((c, k) => { h += "<tr><td>" + esc(c) + "</td><td>" + fmt(rows[i][k]) + "</td></tr>"; });
      tip.innerHTML = h + "</table>";
    }
    const api = { spec, scatter: sc, parallel: pc, tip, details: [], state, kept, px: i => [X(rows[i][ax]), Y(rows[i][ay])], PX, PY };
    function select(i) {
      state.selected = i; det.innerHTML = ""; api.details = [];
      (spec.details[i] || []).forEach(cs => {
        const div = document.createElement("div"); div.className = "chart"; det.appendChild(div);
        try { api.details.push(makeChart(cs, div)); } catch (e) { failed += 1; div.textContent = "chart failed: " + e; }
      });
      showTip(i); redraw();
    }
    api.select = select;
    const local = (c, ev) => { const b = c.getBoundingClientRect(); return [ev.clientX - b.left, ev.clientY - b.top]; };
    sc.addEventListener("mousemove", ev => {
      const [mx, my] = local(sc, ev), i = nearest(mx, my);
      if (i !== state.hover) { state.hover = i; showTip(i >= 0 ? i : state.selected); redraw(); }
    });
    sc.addEventListener("mouseleave", () => { state.hover = -1; showTip(state.selected); redraw(); });
    sc.addEventListener("click", ev => { const [mx, my] = local(sc, ev), i = nearest(mx, my); if (i >= 0) select(i); });
    let brush = null;
    pc.addEventListener("mousedown", ev => {
      const [mx, my] = local(pc, ev);
      let k = -1; cols.forEach((_, j) => { if (Math.abs(PX(j) - mx) < 12) k = j; });
      if (k >= 0) { brush = { k: k, y0: my }; ev.preventDefault(); }
    });
    pc.addEventListener("mousemove", ev => {
      if (!brush) return;
      const [, my] = local(pc, ev), a = PV(brush.k, brush.y0), b = PV(brush.k, my);
      state.brushes[brush.k] = [Math.min(a, b), Math.max(a, b)];
      redraw();
    });
    window.addEventListener("mouseup", () => { brush = null; });
    pc.addEventListener("dblclick", () => { state.brushes = {}; redraw(); });
    showTip(-1); redraw();
    return api;
  }
  document.querySelectorAll("div.front").forEach(el => {
    try { fronts.push(drawFront(el, DATA.fronts[Number(el.dataset.front)])); }
    catch (e) { failed += 1; el.textContent = "front failed: " + e; }
  });
  const body = document.body.dataset;
  body.charts = String(drawn);
  body.fronts = String(fronts.length);
  body.errors = String(failed);
  body.loadMs = String(Math.round(performance.now() - t0)); // this script: data parse and drawing
  body.pageMs = String(Math.round(performance.now())); // since navigation start: the whole load

  function painted(c) {
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4 * 5) if (d[i + 3] > 0 && (d[i] < 230 || d[i + 1] < 230 || d[i + 2] < 230)) n++;
    return n > 50;
  }
  function move(target, type, x, y) {
    const b = target.getBoundingClientRect();
    target.dispatchEvent(new MouseEvent(type, { clientX: b.left + x, clientY: b.top + y, bubbles: true }));
  }
  const pause = ms => new Promise(r => setTimeout(r, ms));
  async function selftest() {
    let hovered = 0, mismatch = 0, blank = 0, fhover = 0, fclick = 0, fblank = 0, brushed = 0;
    const blankList = [];
    await pause(50); // uPlot draws in a microtask / animation frame after construction
    plots.forEach(u => {
      if (u.series.length - 1 !== u.spec.series.length + (u.spec.bars || []).length) mismatch += 1;
      if (!painted(u.ctx.canvas)) { blank += 1; blankList.push(u.spec.title); }
      const b = u.over.getBoundingClientRect();
      move(u.over, "mousemove", b.width / 2, b.height / 2);
      const values = Array.from(u.root.querySelectorAll(".u-legend .u-value")).map(e => e.textContent);
      if (u.cursor.idx !== null && u.cursor.idx !== undefined && values.some(v => v !== "" && v !== "--")) hovered += 1;
    });
    for (const f of fronts) {
      if (!painted(f.scatter) || !painted(f.parallel)) fblank += 1;
      const i = f.spec.rows.findIndex(r => r[f.spec.axes[0]] !== null && r[f.spec.axes[1]] !== null);
      if (i < 0) continue;
      const [x, y] = f.px(i);
      move(f.scatter, "mousemove", x, y);
      if (f.state.hover === i && f.tip.textContent.includes(fmt(f.spec.rows[i][f.spec.axes[1]]))) fhover += 1;
      move(f.scatter, "click", x, y);
      await pause(50);
      const want = (f.spec.details[i] || []).length;
      if (f.state.selected === i && f.details.length === want && f.details.every(u => painted(u.ctx.canvas))) fclick += 1;
      const k = f.spec.axes[1], x0 = f.PX(k);
      move(f.parallel, "mousedown", x0, f.PY(k, f.spec.rows[i][k]) - 2);
      move(f.parallel, "mousemove", x0, f.PY(k, f.spec.rows[i][k]) + 2);
      window.dispatchEvent(new MouseEvent("mouseup"));
      const keptRows = f.spec.rows.filter((_, j) => f.kept(j)).length;
      if (f.kept(i) && keptRows < f.spec.rows.length) brushed += 1;
    }
    Object.assign(body, { hovered: hovered, seriesMismatch: mismatch, blank: blank, frontHover: fhover, frontClick: fclick, frontBlank: fblank, brushed: brushed, blankCharts: blankList.join(" | "), selftest: "done" });
  }
  if (location.hash === "#selftest") selftest();
  // `#only=s0,s2`: the title and those sections alone (for screenshots)
  if (location.hash.startsWith("#only=")) {
    const keep = new Set(location.hash.slice(6).split(","));
    Array.from(document.body.children).forEach(e => {
      if (e.tagName !== "H1" && e.tagName !== "SCRIPT" && !keep.has(e.id)) e.style.display = "none";
    });
  }
})();
"##;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Series, Table};

    /// The fast rounding of the page's values equals the formatter and parser bit for bit:
    /// random values over 80 decades and both signs, decimal ties, powers of ten and their
    /// neighbours, values just below a power of ten that round up to it, zeros, subnormals.
    #[test]
    fn round_6_digits_equals_format_and_parse() {
        let slow = |v: f64| -> f64 { format!("{v:.5e}").parse().unwrap() };
        let mut values = vec![
            0.0, -0.0, 100000.5, 1.000005, 999999.5, 9.999995, 9.9999949, 0.1, 0.3, 1.5e-300,
            5e-324, 1.7e308, 123456.5, -2.5e-7,
        ];
        for e in -30..=30 {
            let p = 10f64.powi(e);
            values.extend([p, p.next_up(), p.next_down(), 0.99999951 * p, -p]);
        }
        let mut x: u64 = 0x2545_f491_4f6c_dd1d;
        for _ in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let mantissa = 1.0 + (x >> 11) as f64 / (1u64 << 53) as f64;
            let exp = ((x & 0xff) as i32 % 80) - 40;
            let sign = if x & 0x100 == 0 { 1.0 } else { -1.0 };
            values.push(sign * mantissa * 10f64.powi(exp));
        }
        for v in values {
            assert_eq!(round_6_digits(v).to_bits(), slow(v).to_bits(), "{v:e}");
        }
    }

    /// A sweep's point `name/label=value` links back two folders up; `%` of the folder
    /// names' escapes survives the browser's decoding in the index's links.
    #[test]
    fn nested_experiments_link_to_the_run_index() {
        let data = report_data(&Artifacts::new());
        let page = experiment_html(&ReportPage {
            name: "sweep/c_s=600,k=1%2F2",
            kind: "quarter-car",
            summary: &json!({}),
            config: "",
            provenance: &[],
            data: &data,
        })
        .unwrap();
        assert!(page.contains("href=\"../../index.html\""));
        let index = index_html(
            "run",
            &[IndexEntry {
                name: "sweep/k=1%2F2".into(),
                kind: "road".into(),
                headline: vec![],
            }],
        );
        assert!(
            index.contains("href=\"sweep/k=1%252F2/report.html\""),
            "{index}"
        );
    }

    #[test]
    fn units_from_suffixes() {
        assert_eq!(unit_of("rms4_accel_m_s2"), "m/s²");
        assert_eq!(unit_of("flying_time_s"), "s");
        assert_eq!(unit_of("gd_n0_m3"), "m³");
        assert_eq!(unit_of("c_s_ns_m"), "N s/m");
        assert_eq!(unit_of("rms8_normal_n"), "N");
        assert_eq!(unit_of("detachments"), "");
        assert_eq!(unit_of("driving_impulse_n_s"), "N s");
        assert_eq!(unit_of_path("braking_impulse_n_s.front"), "N s");
        assert_eq!(unit_of_path("rms8_normal_n.total"), "N");
        assert_eq!(unit_of_path("input_checks[0].time_s"), "s");
        assert_eq!(unit_of_path("detachments.front"), "");
    }

    #[test]
    fn page_is_self_contained_and_lists_every_chart() {
        let p = Plot::new("PSD <x>", "n", "G")
            .log_log()
            .with(Series::line("a", vec![(0.1, 1.0), (1.0, f64::NAN)]));
        let files = Artifacts::new()
            .figure("psd.svg", p)
            .table("psd.csv", Table::new().column("x", vec![1.0]));
        let summary = json!({"rms_m": 0.5, "fit": {"points": 3}, "list": [1.0, 2.0]});
        let data = report_data(&files);
        let html = experiment_html(&ReportPage {
            name: "road",
            kind: "road",
            summary: &summary,
            config: "[[experiment]]\nname = \"road\"",
            provenance: &[("tool".into(), "suspension 0.1.0".into())],
            data: &data,
        })
        .unwrap();
        // nothing is loaded from elsewhere (uPlot's banner names its repository in a comment)
        for load in ["src=\"http", "href=\"http", "url(http", "@import", "fetch("] {
            assert!(!html.contains(load), "no network: {load}");
        }
        assert!(html.contains("data-chart=\"0\"") && !html.contains("data-chart=\"1\""));
        assert!(html.contains("PSD &lt;x&gt;") || html.contains("PSD <x>"));
        assert!(html.contains("<td>fit.points</td><td>3</td>"));
        assert!(html.contains("<td>rms_m</td><td>0.5</td><td>m</td>"));
        assert!(html.contains("psd.csv"));
        assert!(!html.contains("</script>\n<script>\n</"), "json is escaped");
    }

    /// Long traces reach the page decimated by the peak-keeping envelope; fronts become
    /// sections before the files' figures, report-only charts after them; heat maps carry
    /// their colour bar.
    #[test]
    fn report_data_decimates_and_orders_views_first() {
        let mut pts: Vec<(f64, f64)> = (0..100_000).map(|i| (i as f64, 0.0)).collect();
        pts[54_321].1 = 9.0;
        let files = Artifacts::new()
            .figure(
                "trace.svg",
                Plot::new("t", "x", "y").with(Series::line("a", pts)),
            )
            .figure(
                "corr.svg",
                Figure::Heatmap {
                    title: "r".into(),
                    names: vec!["a".into(), "b".into()],
                    matrix: vec![vec![1.0, -0.5], vec![-0.5, 1.0]],
                },
            )
            .view(
                "front",
                View::Front(FrontView {
                    title: "f".into(),
                    columns: vec!["x".into(), "f1".into(), "f2".into()],
                    rows: vec![vec![0.1, 1.0, 2.0], vec![0.2, f64::NAN, 1.0]],
                    axes: (1, 2),
                    details: vec![vec![Plot::new("c", "v", "F")], vec![]],
                    reference: vec![],
                }),
            );
        let data = report_data(&files);
        let sections = data["sections"].as_array().unwrap();
        assert_eq!(sections.len(), 3);
        assert_eq!(sections[0]["heading"], "front");
        assert!(sections[0]["front"]["rows"][1][1].is_null(), "NaN -> null");
        let x = sections[1]["charts"][0]["series"][0]["y"]
            .as_array()
            .unwrap();
        assert!(x.len() <= DISPLAY_POINTS, "{}", x.len());
        assert!(
            x.iter().any(|v| v.as_f64() == Some(9.0)),
            "the peak survives"
        );
        assert_eq!(data["files"], json!(["trace.svg", "corr.svg"]));
        let html = experiment_html(&ReportPage {
            name: "n",
            kind: "optimise",
            summary: &json!({}),
            config: "",
            provenance: &[],
            data: &data,
        })
        .unwrap();
        assert!(html.contains("data-front=\"0\"") && html.contains("class=\"colorbar\""));
        assert_eq!(html.matches("<div class=\"chart\" data-chart=").count(), 1);
    }
}
