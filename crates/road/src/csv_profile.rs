//! Measured profiles from (x, z) text tables, parsed from a string the caller has read.
//!
//! Rules: lines that are blank or whose first non-blank character is `#` are skipped; the
//! delimiter is a comma, else a semicolon, else a tab, else runs of spaces (decided on the
//! first data line); the first data line may be a header (it is skipped when its selected
//! columns are not numbers); every other line must hold finite numbers in the selected
//! columns, with strictly increasing $x$. Errors name the line (1-based).
//!
//! ```
//! use road::csv_profile::parse_xz;
//! let text = "# u_m,z_m\nx,z\n0.00,0.001\n0.05,0.002\n0.10,-0.001\n";
//! let p = parse_xz(text, 0, 1).unwrap();
//! assert_eq!(p.z(), &[0.001, 0.002, -0.001]);
//! assert!((p.spacing().unwrap() - 0.05).abs() < 1e-12);
//! ```

use crate::error::{Error, Location, Result};
use crate::profile::Profile;

const FORMAT: &str = "CSV profile";

fn perr<T>(line: usize, reason: impl Into<String>) -> Result<T> {
    Err(Error::Parse {
        format: FORMAT,
        location: Location::Line(line),
        reason: reason.into(),
    })
}

#[derive(Clone, Copy)]
enum Delim {
    Char(char),
    Space,
}

fn split(line: &str, d: Delim) -> Vec<&str> {
    match d {
        Delim::Char(c) => line.split(c).map(str::trim).collect(),
        Delim::Space => line.split_whitespace().collect(),
    }
}

/// Parses a profile from columns `x_col` and `z_col` (0-based) of a delimited text.
pub fn parse_xz(text: &str, x_col: usize, z_col: usize) -> Result<Profile> {
    let mut delim = None;
    let (mut xs, mut zs) = (Vec::new(), Vec::new());
    let mut first_data = true;
    let mut last_line = 0;
    for (k, raw) in text.lines().enumerate() {
        let line_no = k + 1;
        last_line = line_no;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let d = *delim.get_or_insert_with(|| {
            [',', ';', '\t']
                .into_iter()
                .find(|&c| line.contains(c))
                .map_or(Delim::Space, Delim::Char)
        });
        let fields = split(line, d);
        let need = x_col.max(z_col) + 1;
        if fields.len() < need {
            if first_data {
                first_data = false;
                continue; // a header with fewer names than columns
            }
            return perr(
                line_no,
                format!("expected at least {need} columns, found {}", fields.len()),
            );
        }
        let (fx, fz) = (fields[x_col], fields[z_col]);
        let (px, pz) = (fx.parse::<f64>(), fz.parse::<f64>());
        if first_data && (px.is_err() || pz.is_err()) {
            first_data = false;
            continue; // header row
        }
        first_data = false;
        let x = px.map_err(|_| Error::Parse {
            format: FORMAT,
            location: Location::Line(line_no),
            reason: format!("column {}: cannot read {fx:?} as a number", x_col + 1),
        })?;
        let z = pz.map_err(|_| Error::Parse {
            format: FORMAT,
            location: Location::Line(line_no),
            reason: format!("column {}: cannot read {fz:?} as a number", z_col + 1),
        })?;
        if !x.is_finite() || !z.is_finite() {
            return perr(line_no, format!("non-finite value (x = {fx}, z = {fz})"));
        }
        if let Some(&prev) = xs.last()
            && x <= prev
        {
            return perr(
                line_no,
                format!("x = {x} does not increase (previous {prev})"),
            );
        }
        xs.push(x);
        zs.push(z);
    }
    if xs.len() < 2 {
        return perr(
            last_line,
            format!("{} data rows: a profile needs at least two", xs.len()),
        );
    }
    Profile::from_points(xs, zs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delimiters_and_headers() {
        let p = parse_xz("x;z\n0;1\n1;2\n", 0, 1).unwrap();
        assert_eq!(p.z(), &[1.0, 2.0]);
        let p = parse_xz("0 1\n 1   2 \n\n# end\n", 0, 1).unwrap();
        assert_eq!(p.z(), &[1.0, 2.0]);
        let p = parse_xz("u\tz1\tz2\n0\t1\t5\n2\t2\t6\n", 0, 2).unwrap();
        assert_eq!(p.z(), &[5.0, 6.0]);
        assert_eq!(p.length(), 2.0);
        let p = parse_xz("0,1\n1,2\n3,4\n", 0, 1).unwrap();
        assert_eq!(p.spacing(), None); // irregular grid kept as points
        assert_eq!(p.z_at(2.0), 3.0);
    }

    #[test]
    fn errors_name_the_line() {
        let e = |t: &str| parse_xz(t, 0, 1).unwrap_err();
        assert_eq!(
            e("x,z\n0,1\n1,abc\n"),
            Error::Parse {
                format: FORMAT,
                location: Location::Line(3),
                reason: "column 2: cannot read \"abc\" as a number".into()
            }
        );
        assert!(
            e("0,1\n1\n")
                .to_string()
                .contains("line 2: expected at least 2 columns")
        );
        assert!(e("0,1\n1,NaN\n").to_string().contains("line 2: non-finite"));
        assert!(
            e("0,1\n0,2\n")
                .to_string()
                .contains("line 2: x = 0 does not increase")
        );
        assert!(e("x,z\n0,1\n").to_string().contains("at least two"));
        assert!(e("").to_string().contains("0 data rows"));
    }
}
