//! Tables of named columns, written as CSV with a header row; numbers in Rust's shortest
//! round-trip representation, so a table reads back bit for bit, or, for long sampled
//! columns, at a stated number of decimals ([`Table::fixed_column`]: the precision the data
//! has, and several times faster to write).

/// One column's cells.
#[derive(Debug, Clone, PartialEq)]
enum Cells {
    Numbers(Vec<f64>),
    /// Numbers written with this many decimals.
    Fixed(Vec<f64>, usize),
    Text(Vec<String>),
}

impl Cells {
    fn len(&self) -> usize {
        match self {
            Cells::Numbers(v) | Cells::Fixed(v, _) => v.len(),
            Cells::Text(v) => v.len(),
        }
    }

    /// Appends cell `r` (nothing past the column's end).
    fn write_cell(&self, r: usize, out: &mut Vec<u8>) {
        match self {
            Cells::Numbers(v) => {
                if let Some(x) = v.get(r) {
                    write_number(out, *x);
                }
            }
            Cells::Fixed(v, d) => {
                if let Some(x) = v.get(r) {
                    push_fixed(out, *x, *d);
                }
            }
            Cells::Text(v) => {
                if let Some(t) = v.get(r) {
                    out.extend_from_slice(t.as_bytes());
                }
            }
        }
    }
}

/// A table of named columns (numeric, or text such as a variable's name and unit).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    headers: Vec<String>,
    columns: Vec<Cells>,
}

impl Table {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a numeric column. Columns should have equal lengths; a shorter one leaves its
    /// cells empty.
    pub fn column(mut self, header: &str, values: Vec<f64>) -> Self {
        self.headers.push(header.to_string());
        self.columns.push(Cells::Numbers(values));
        self
    }

    /// Adds a numeric column written with `decimals` decimals (at most 12), as
    /// `format!("{v:.decimals$}")` writes it (the same text, by a faster path): for sampled
    /// data stored at the precision it has (`NaN`, `inf`, `-inf` spelled out).
    pub fn fixed_column(mut self, header: &str, values: Vec<f64>, decimals: usize) -> Self {
        self.headers.push(header.to_string());
        self.columns.push(Cells::Fixed(values, decimals.min(12)));
        self
    }

    /// Adds a text column (written as is: the cells must not hold commas or newlines).
    pub fn text_column(mut self, header: &str, values: Vec<String>) -> Self {
        self.headers.push(header.to_string());
        self.columns.push(Cells::Text(values));
        self
    }

    /// The headers, in column order.
    pub fn headers(&self) -> &[String] {
        &self.headers
    }

    /// The numeric column named `header` (`None` for a text column or an unknown name).
    pub fn numbers(&self, header: &str) -> Option<&[f64]> {
        let i = self.headers.iter().position(|h| h == header)?;
        match &self.columns[i] {
            Cells::Numbers(v) | Cells::Fixed(v, _) => Some(v),
            Cells::Text(_) => None,
        }
    }

    /// Number of rows (of the longest column).
    pub fn rows(&self) -> usize {
        self.columns.iter().map(Cells::len).max().unwrap_or(0)
    }

    /// The CSV text: the header row, then one line per row.
    pub fn to_csv(&self) -> String {
        let rows = self.rows();
        let mut s = Vec::with_capacity(rows.saturating_mul(12 * self.columns.len() + 1));
        s.extend_from_slice(self.headers.join(",").as_bytes());
        s.push(b'\n');
        for r in 0..rows {
            for (c, col) in self.columns.iter().enumerate() {
                if c > 0 {
                    s.push(b',');
                }
                col.write_cell(r, &mut s);
            }
            s.push(b'\n');
        }
        ascii_string(s)
    }
}

/// The text of bytes that are UTF-8 by construction (headers and text cells are `String`s,
/// numbers ASCII); never fails, never copies on the path taken.
pub(crate) fn ascii_string(bytes: Vec<u8>) -> String {
    match String::from_utf8(bytes) {
        Ok(s) => s,
        Err(e) => String::from_utf8_lossy(e.as_bytes()).into_owned(),
    }
}

/// Shortest round-trip text of a number (`NaN`, `inf` and `-inf` spelled out).
pub fn format_number(v: f64) -> String {
    let mut s = Vec::new();
    write_number(&mut s, v);
    ascii_string(s)
}

fn write_number(out: &mut Vec<u8>, v: f64) {
    if v.is_nan() {
        out.extend_from_slice(b"NaN");
    } else if v.is_infinite() {
        out.extend_from_slice(if v > 0.0 { b"inf" } else { b"-inf" });
    } else {
        use std::io::Write as _;
        // writing into a Vec<u8> cannot fail
        let _ = write!(out, "{v}");
    }
}

/// $10^d$ for $d \le 12$: exact, the values `10f64.powi(d)` gives.
const POW10: [f64; 13] = [
    1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12,
];

/// The two-digit pairs "00" to "99".
const PAIRS: &[u8; 200] = b"\
0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// Appends `v` with `d` decimals (at most 12), the text of `format!("{v:.d$}")`:
/// $v \cdot 10^d$ rounded to an integer (half away from zero, as the standard formatter
/// rounds the exact decimal value) and its digits written with the point inserted. The
/// product's own rounding error is at most half an ulp ($< 10^{-7}$ for
/// $|v \cdot 10^d| < 10^9$), so the integer is the correctly rounded one unless the product
/// lies within $10^{-6}$ of a tie; those, and products beyond $10^9$, take the standard
/// (exact) formatter. No allocation, no libm call (rounding by truncation: $|v 10^d| < 10^9$
/// converts to `i64` exactly and its fraction is exact), digits two at a time: the fast path
/// of `timeseries.csv` (issue 21, "Speed").
pub(crate) fn push_fixed(out: &mut Vec<u8>, v: f64, d: usize) {
    if !v.is_finite() {
        write_number(out, v);
        return;
    }
    let d = d.min(12);
    let scaled = v * POW10[d];
    if scaled.abs() >= 1e9 {
        use std::io::Write as _;
        let _ = write!(out, "{v:.d$}");
        return;
    }
    // |scaled| < 1e9 < 2^53: truncation is exact and so is the fraction
    let t = scaled as i64;
    let frac = scaled - t as f64;
    let a = frac.abs();
    if (a.min(1.0 - a) - 0.5).abs() < 1e-6 {
        use std::io::Write as _;
        let _ = write!(out, "{v:.d$}");
        return;
    }
    let n = t.unsigned_abs() + u64::from(a > 0.5);
    if v.is_sign_negative() {
        out.push(b'-');
    }
    // digits of n, at least d + 1 of them (leading zeros), from the end of the buffer
    let mut buf = [b'0'; 24];
    let mut pos = buf.len();
    let mut m = n;
    while m >= 100 {
        let k = (m % 100) as usize * 2;
        m /= 100;
        pos -= 2;
        buf[pos..pos + 2].copy_from_slice(&PAIRS[k..k + 2]);
    }
    if m >= 10 {
        let k = m as usize * 2;
        pos -= 2;
        buf[pos..pos + 2].copy_from_slice(&PAIRS[k..k + 2]);
    } else {
        pos -= 1;
        buf[pos] = b'0' + m as u8;
    }
    let len = (buf.len() - pos).max(d + 1);
    let start = buf.len() - len; // the leading zeros are already in the buffer
    let point = buf.len() - d;
    out.extend_from_slice(&buf[start..point]);
    if d > 0 {
        out.push(b'.');
        out.extend_from_slice(&buf[point..]);
    }
}

/// A JSON number, or `null` for NaN and infinities (JSON has no such numbers).
pub fn json_number(v: f64) -> serde_json::Value {
    serde_json::Number::from_f64(v)
        .map(serde_json::Value::Number)
        .unwrap_or(serde_json::Value::Null)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_numbers_round_trip() {
        let t = Table::new()
            .column("x", vec![0.1, 1.0 / 3.0, f64::NAN])
            .column("y", vec![1e-300, -2.5]);
        let csv = t.to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "x,y");
        let x: f64 = lines[2].split(',').next().unwrap().parse().unwrap();
        assert_eq!(x.to_bits(), (1.0f64 / 3.0).to_bits());
        assert_eq!(lines[3], "NaN,");
    }

    /// The fast fixed-decimal path gives `format!("{v:.d$}")`'s text exactly: random values
    /// over many magnitudes and signs, exact ties (0.125, 2.5), -0.0, values that round to
    /// -0, large and non-finite values.
    #[test]
    fn fixed_decimals_match_the_standard_formatter() {
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut values = vec![
            0.0,
            -0.0,
            0.125,
            -0.125,
            2.5,
            0.5,
            1e-7,
            -1e-7,
            0.0005,
            0.00049999,
            999.9995,
            123456.7891,
            1e12,
            -3e15,
            1e300,
            0.1,
            0.7,
            1.005,
        ];
        for _ in 0..20000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let mantissa = (x >> 11) as f64 / (1u64 << 53) as f64;
            let exp = ((x & 0xff) as i32 % 24) - 12;
            let sign = if x & 0x100 == 0 { 1.0 } else { -1.0 };
            values.push(sign * mantissa * 10f64.powi(exp));
        }
        for d in 0..=9 {
            for &v in &values {
                let mut s = Vec::new();
                push_fixed(&mut s, v, d);
                assert_eq!(
                    String::from_utf8(s).unwrap(),
                    format!("{v:.d$}"),
                    "{v:e} with {d} decimals"
                );
            }
        }
        let t = Table::new()
            .fixed_column("a", vec![1.0, f64::NAN, -f64::INFINITY], 3)
            .column("b", vec![0.1]);
        assert_eq!(t.to_csv(), "a,b\n1.000,0.1\nNaN,\n-inf,\n");
        assert_eq!(t.numbers("a").unwrap().len(), 3);
    }

    #[test]
    fn text_columns_and_lookup() {
        let t = Table::new()
            .text_column("variable", vec!["k_f".into(), "c_f".into()])
            .column("gain", vec![1.0, f64::INFINITY]);
        assert_eq!(t.to_csv(), "variable,gain\nk_f,1\nc_f,inf\n");
        assert_eq!(t.numbers("gain"), Some(&[1.0, f64::INFINITY][..]));
        assert_eq!(t.numbers("variable"), None);
    }
}
