//! The outputs of a study as in-memory documents: what files a study writes, and what each
//! holds. A study's result (a road analysis, a lap estimate, a tuner report, a Pareto
//! front) becomes an [`Artifacts`] list of named [`Document`]s - [`Table`]s (CSV) and
//! [`Figure`]s (SVG) - which the `suspension` command writes into the experiment's folder
//! and a Rust program can write, render or inspect itself. This crate reads and writes no
//! files (the workspace rule: only `telemetry` and the CLI touch files); it decides the
//! presentation, the domain crates the numbers.
//!
//! One module per kind of study, each a function from the domain crate's result type to
//! its artifacts:
//!
//! - [`quarter_car`]: the single-wheel station's H2 sweep and optima (5.1.2);
//! - [`index_study`]: the 3-DOF index study (2.2.2-2.3, Figs. 2.3.1-2.3.4);
//! - [`experiment`]: a virtual experiment's ground truth (3.2);
//! - [`evaluate`]: chosen chapter-5 designs run again (indices, histories, dyno curves);
//! - [`road`]: profile and PSD against the fitted ISO 8608 class band (thesis 2.2.2, A.2);
//! - [`estimate`]: the estimated tyre forces, the residuals of the five dynamic equations
//!   (thesis Figs. 3.2.3-3.2.4, 3.4.1-3.4.2) and the comparison with the true forces;
//! - [`tuning`]: the tuner's histograms, velocity CDF and knees (5.2.2), airtime;
//! - [`fronts`]: a NSGA-II result (population, front against a reference front);
//! - [`design`]: the chapter-5 suspension study (fronts, correlations, gains in physical
//!   units, spring and damper curves, the cross-scenario comparison, Fig. 5.3.4).
//!
//! ```
//! use report::{Artifacts, Plot, Series, Table};
//! let table = Table::new().column("t_s", vec![0.0, 0.1]).column("z_m", vec![0.0, 0.02]);
//! let plot = Plot::new("Profile", "t [s]", "z [m]")
//!     .with(Series::line("z", vec![(0.0, 0.0), (0.1, 0.02)]));
//! let out = Artifacts::new().table("z.csv", table).figure("z.svg", plot);
//! let files = out.render().unwrap();
//! assert_eq!(files[0], ("z.csv".to_string(), "t_s,z_m\n0,0\n0.1,0.02\n".to_string()));
//! assert!(files[1].1.starts_with("<svg"));
//! ```

pub mod design;
pub mod estimate;
pub mod evaluate;
pub mod experiment;
pub mod fronts;
pub mod html;
pub mod index_study;
pub mod plot;
pub mod quarter_car;
pub mod road;
pub mod table;
pub mod tuning;
pub mod uncertainty;

pub use plot::{
    Figure, Plot, Series, Style, envelope, envelope_by, envelope_uniform, heatmap_svg, stack_svg,
};
pub use table::{Table, format_number, json_number};

/// Errors of rendering.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The SVG backend failed to draw a figure.
    #[error("rendering a figure: {0}")]
    Render(String),
    /// A result handed in is inconsistent (for example columns of different lengths).
    #[error("{0}")]
    Input(String),
}

/// What one output file holds.
#[derive(Debug, Clone)]
pub enum Document {
    /// A CSV table.
    Table(Table),
    /// An SVG figure.
    Figure(Figure),
    /// Text written as is (a CSV of labelled rows, a note).
    Text(String),
}

impl Document {
    /// The file's text.
    pub fn render(&self) -> Result<String, Error> {
        match self {
            Document::Table(t) => Ok(t.to_csv()),
            Document::Figure(f) => f.to_svg(),
            Document::Text(t) => Ok(t.clone()),
        }
    }
}

/// An interactive view of a set of designs for `report.html` (no file of its own): a
/// scatter of two columns (a Pareto front's objectives) with every column of the design
/// under the cursor, the figures of a clicked design (its spring and damper curves), and a
/// parallel-coordinates view of all columns with range brushing.
#[derive(Debug, Clone, Default)]
pub struct FrontView {
    /// Caption.
    pub title: String,
    /// Column names with units (variables, then objectives).
    pub columns: Vec<String>,
    /// One row per design, as long as `columns`.
    pub rows: Vec<Vec<f64>>,
    /// The two columns of the scatter (x, y).
    pub axes: (usize, usize),
    /// Per row, the plots shown when the design is clicked (empty: none).
    pub details: Vec<Vec<Plot>>,
    /// A reference curve under the scatter (a known front), as (x, y) points.
    pub reference: Vec<(f64, f64)>,
}

/// What `report.html` shows besides the files: views with no file of their own.
#[derive(Debug, Clone)]
pub enum View {
    /// An interactive chart (e.g. the convergence of an optimisation per generation).
    Chart(Plot),
    /// A set of designs to explore ([`FrontView`]).
    Front(FrontView),
}

/// The named documents a study writes, in order (file names relative to the experiment's
/// folder; a name may hold a sub-folder, `braking/front.csv`), and the report-only
/// [`View`]s.
#[derive(Debug, Clone, Default)]
pub struct Artifacts {
    /// (file name, document) pairs.
    pub files: Vec<(String, Document)>,
    /// (heading, view) pairs shown in `report.html` only.
    pub views: Vec<(String, View)>,
}

impl Artifacts {
    /// No documents.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a CSV table.
    pub fn table(mut self, name: impl Into<String>, t: Table) -> Self {
        self.files.push((name.into(), Document::Table(t)));
        self
    }

    /// Adds an SVG figure.
    pub fn figure(mut self, name: impl Into<String>, f: impl Into<Figure>) -> Self {
        self.files.push((name.into(), Document::Figure(f.into())));
        self
    }

    /// Adds a text file.
    pub fn text(mut self, name: impl Into<String>, t: impl Into<String>) -> Self {
        self.files.push((name.into(), Document::Text(t.into())));
        self
    }

    /// Adds a report-only view under `heading`.
    pub fn view(mut self, heading: impl Into<String>, v: View) -> Self {
        self.views.push((heading.into(), v));
        self
    }

    /// Appends another study's documents and views.
    pub fn extend(mut self, other: Artifacts) -> Self {
        self.files.extend(other.files);
        self.views.extend(other.views);
        self
    }

    /// The documents and views of `other` under the sub-folder `dir` (`dir/name`).
    pub fn nest(mut self, dir: &str, other: Artifacts) -> Self {
        self.files.extend(
            other
                .files
                .into_iter()
                .map(|(n, d)| (format!("{dir}/{n}"), d)),
        );
        self.views.extend(
            other
                .views
                .into_iter()
                .map(|(n, v)| (format!("{dir}/{n}"), v)),
        );
        self
    }

    /// The document named `name`.
    pub fn get(&self, name: &str) -> Option<&Document> {
        self.files.iter().find(|(n, _)| n == name).map(|(_, d)| d)
    }

    /// Every file's name and text.
    pub fn render(&self) -> Result<Vec<(String, String)>, Error> {
        self.files
            .iter()
            .map(|(n, d)| Ok((n.clone(), d.render()?)))
            .collect()
    }
}
