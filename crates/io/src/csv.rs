//! CSV files: a deterministic writer with a streaming (append) mode, and a reader.
//!
//! # Format
//!
//! - Comma separated, one header line of column names, lines end with `\n`.
//! - A text cell is quoted with `"` when it contains a comma, a quote, `\r` or `\n`; quotes
//!   inside are doubled (RFC 4180). Other cells are written as they are.
//! - Numbers are written by [`format_f64`]: the shortest digits that read back to the same
//!   `f64`, so the same numbers always give the same bytes.
//!
//! The reader accepts what the writer writes and RFC 4180 files in general (quoted cells with
//! embedded newlines, `\r\n` line ends).

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::error::{IoError, Result};

/// Formats `x` deterministically with the shortest decimal digits that parse back to exactly
/// `x` (the Ryu algorithm; where two shortest forms are equally close, the even last digit).
///
/// - `0.0` is `0`, `-0.0` is `-0`, `0.1 + 0.2` is `0.30000000000000004`.
/// - Plain decimal notation when `1e-5 <= |x| < 1e16`, scientific otherwise (`1e-300`,
///   `1.5e20`), so that tiny and huge values stay short.
/// - NaN is `nan`, infinities are `inf` and `-inf` (as NumPy, pandas and Python read them).
///
/// ```
/// use ridechaos_io::format_f64;
/// assert_eq!(format_f64(0.1 + 0.2), "0.30000000000000004");
/// assert_eq!(format_f64(1e-300), "1e-300");
/// assert_eq!(format_f64(-0.0), "-0");
/// assert_eq!(format_f64(f64::NAN), "nan");
/// assert_eq!(format_f64(f64::NEG_INFINITY), "-inf");
/// ```
pub fn format_f64(x: f64) -> String {
    let mut text = String::new();
    push_f64(&mut text, x);
    text
}

/// Appends [`format_f64`]`(x)` to `line` (no allocation of its own).
fn push_f64(line: &mut String, x: f64) {
    if x.is_nan() {
        line.push_str("nan");
    } else if x.is_infinite() {
        line.push_str(if x > 0.0 { "inf" } else { "-inf" });
    } else {
        // Ryu's notation switches at the same magnitudes; it spells integers `1.0`.
        let mut buffer = ryu::Buffer::new();
        let text = buffer.format_finite(x);
        line.push_str(text.strip_suffix(".0").unwrap_or(text));
    }
}

/// Parses a number written by [`format_f64`] or by other tools (`nan`, `NaN`, `inf`,
/// `-Infinity`, `1E5`, surrounding spaces are accepted).
pub fn parse_f64(text: &str) -> Option<f64> {
    text.trim().parse::<f64>().ok()
}

/// One cell of a CSV row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell<'a> {
    /// A number, written with [`format_f64`].
    Num(f64),
    /// A text cell, quoted if needed.
    Text(&'a str),
}

impl From<f64> for Cell<'_> {
    fn from(x: f64) -> Self {
        Cell::Num(x)
    }
}

impl<'a> From<&'a str> for Cell<'a> {
    fn from(s: &'a str) -> Self {
        Cell::Text(s)
    }
}

impl<'a> From<&'a String> for Cell<'a> {
    fn from(s: &'a String) -> Self {
        Cell::Text(s)
    }
}

/// Appends `text` to `line`, quoted if it contains a comma, quote or line break.
fn push_text(line: &mut String, text: &str) {
    if text.contains([',', '"', '\n', '\r']) {
        line.push('"');
        line.push_str(&text.replace('"', "\"\""));
        line.push('"');
    } else {
        line.push_str(text);
    }
}

fn header_line(header: &[String]) -> String {
    let mut line = String::new();
    for (i, name) in header.iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        push_text(&mut line, name);
    }
    line.push('\n');
    line
}

/// Writes a CSV file row by row.
///
/// [`create`](Self::create) buffers and writes the file once; call [`finish`](Self::finish)
/// to flush and see any error. [`append`](Self::append) is for streaming sweeps: every
/// [`write_row`](Self::write_row) / [`write_rows`](Self::write_rows) call is flushed to the
/// operating system before it returns, so a killed process keeps every row written so far.
///
/// ```
/// use ridechaos_io::{read_csv, Cell, CsvWriter};
/// # let tmp = tempfile::tempdir().unwrap();
/// let path = tmp.path().join("points.csv");
/// let mut w = CsvWriter::create(&path, &["param", "verdict"])?;
/// w.write_row(&[Cell::Num(0.5), Cell::Text("periodic")])?;
/// w.finish()?;
/// let table = read_csv(&path)?;
/// assert_eq!(table.column_f64("param")?, vec![0.5]);
/// # Ok::<(), ridechaos_io::IoError>(())
/// ```
#[derive(Debug)]
pub struct CsvWriter {
    path: PathBuf,
    out: BufWriter<File>,
    columns: usize,
    flush_each: bool,
    line: String,
}

impl CsvWriter {
    /// Creates (or truncates) `path` and writes the header.
    pub fn create<S: AsRef<str>>(path: impl AsRef<Path>, header: &[S]) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let header = owned(header);
        let file = File::create(&path).map_err(|source| IoError::Write {
            path: path.clone(),
            source,
        })?;
        let mut w = Self {
            path,
            out: BufWriter::with_capacity(crate::WRITE_BUFFER_BYTES, file),
            columns: header.len(),
            flush_each: false,
            line: String::new(),
        };
        w.put(header_line(&header).as_bytes())?;
        Ok(w)
    }

    /// Opens `path` for appending, flushing after every write call.
    ///
    /// A missing or empty file is started with the header. An existing file must have exactly
    /// this header ([`IoError::HeaderMismatch`] otherwise). If the file ends in an incomplete
    /// line (a run killed mid-write), that fragment is cut off first, so the file holds only
    /// complete rows.
    pub fn append<S: AsRef<str>>(path: impl AsRef<Path>, header: &[S]) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        let header = owned(header);
        let write_err = |source| IoError::Write {
            path: path.clone(),
            source,
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(write_err)?;
        let mut existing = Vec::new();
        file.read_to_end(&mut existing)
            .map_err(|source| IoError::Read {
                path: path.clone(),
                source,
            })?;
        let keep = match existing.iter().rposition(|&b| b == b'\n') {
            Some(i) => i + 1,
            None => 0,
        };
        if keep < existing.len() {
            file.set_len(keep as u64).map_err(write_err)?;
        }
        file.seek(SeekFrom::End(0)).map_err(write_err)?;
        let write_header = if keep == 0 {
            true
        } else {
            let table = parse_csv(&path, &existing[..keep])?;
            if table.header != header {
                return Err(IoError::HeaderMismatch {
                    path,
                    expected: header,
                    found: table.header,
                });
            }
            false
        };
        let mut w = Self {
            path,
            out: BufWriter::new(file),
            columns: header.len(),
            flush_each: true,
            line: String::new(),
        };
        if write_header {
            w.put(header_line(&header).as_bytes())?;
            w.flush()?;
        }
        Ok(w)
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn put(&mut self, bytes: &[u8]) -> Result<()> {
        self.out.write_all(bytes).map_err(|source| IoError::Write {
            path: self.path.clone(),
            source,
        })
    }

    /// Appends one row of `cells` to the line buffer, or an error (nothing appended) if
    /// their number differs from the header's.
    fn format_row<'c>(&mut self, cells: impl ExactSizeIterator<Item = Cell<'c>>) -> Result<()> {
        if cells.len() != self.columns {
            return Err(IoError::RowWidth {
                path: self.path.clone(),
                expected: self.columns,
                found: cells.len(),
            });
        }
        for (i, cell) in cells.enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            match cell {
                Cell::Num(x) => push_f64(&mut self.line, x),
                Cell::Text(s) => push_text(&mut self.line, s),
            }
        }
        self.line.push('\n');
        Ok(())
    }

    fn emit(&mut self) -> Result<()> {
        let line = std::mem::take(&mut self.line);
        let result = self.put(line.as_bytes());
        self.line = line;
        self.line.clear();
        result?;
        if self.flush_each {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes one row; it must have one cell per header column.
    pub fn write_row(&mut self, cells: &[Cell<'_>]) -> Result<()> {
        self.line.clear();
        self.format_row(cells.iter().copied())?;
        self.emit()
    }

    /// Writes one row of numbers.
    pub fn write_numbers(&mut self, values: &[f64]) -> Result<()> {
        self.line.clear();
        self.format_row(values.iter().map(|&x| Cell::Num(x)))?;
        self.emit()
    }

    /// Writes several rows as one batch (in append mode: one write and one flush, so a killed
    /// process keeps either none or, almost always, all of the batch; an incomplete last line is
    /// cut off at the next [`append`](Self::append)). No row is written if any has the wrong
    /// width.
    pub fn write_rows<'a, R>(&mut self, rows: impl IntoIterator<Item = R>) -> Result<()>
    where
        R: AsRef<[Cell<'a>]>,
    {
        self.line.clear();
        for row in rows {
            if let Err(e) = self.format_row(row.as_ref().iter().copied()) {
                self.line.clear();
                return Err(e);
            }
        }
        self.emit()
    }

    /// Flushes buffered rows to the operating system.
    pub fn flush(&mut self) -> Result<()> {
        self.out.flush().map_err(|source| IoError::Write {
            path: self.path.clone(),
            source,
        })
    }

    /// Flushes and closes the file, reporting any error.
    pub fn finish(mut self) -> Result<()> {
        self.flush()
    }
}

fn owned<S: AsRef<str>>(header: &[S]) -> Vec<String> {
    header.iter().map(|s| s.as_ref().to_string()).collect()
}

/// A CSV file read into memory: its header and its rows as text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CsvTable {
    /// The file the table was read from (used in error messages).
    pub path: PathBuf,
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each with one cell per column.
    pub rows: Vec<Vec<String>>,
    /// The 1-based line on which each row starts (for error messages).
    pub lines: Vec<usize>,
}

impl CsvTable {
    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Result<usize> {
        self.header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| IoError::MissingColumn {
                path: self.path.clone(),
                column: name.to_string(),
                available: self.header.clone(),
            })
    }

    /// The text of row `row`, column `col` (0-based indices).
    pub fn text(&self, row: usize, col: usize) -> &str {
        &self.rows[row][col]
    }

    /// The number in row `row`, column `col` (0-based indices); the error names the file, line
    /// and column.
    pub fn f64_at(&self, row: usize, col: usize) -> Result<f64> {
        let text = &self.rows[row][col];
        parse_f64(text).ok_or_else(|| IoError::Parse {
            path: self.path.clone(),
            line: self.lines[row],
            column: col + 1,
            message: format!("{:?}: cannot read {text:?} as a number", self.header[col]),
        })
    }

    /// All numbers of column `name`.
    pub fn column_f64(&self, name: &str) -> Result<Vec<f64>> {
        let col = self.column(name)?;
        (0..self.rows.len()).map(|r| self.f64_at(r, col)).collect()
    }

    /// All text cells of column `name`.
    pub fn column_text(&self, name: &str) -> Result<Vec<&str>> {
        let col = self.column(name)?;
        Ok(self.rows.iter().map(|r| r[col].as_str()).collect())
    }
}

/// Reads a whole CSV file. Errors name the file and the line (and column) that is malformed;
/// every row must have as many cells as the header. A last line without `\n` is accepted.
pub fn read_csv(path: impl AsRef<Path>) -> Result<CsvTable> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| IoError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_csv(path, &bytes)
}

/// Parses CSV `bytes` as if read from `path` (which only appears in error messages).
pub fn parse_csv(path: &Path, bytes: &[u8]) -> Result<CsvTable> {
    let parse_err = |line: usize, column: usize, message: String| IoError::Parse {
        path: path.to_path_buf(),
        line,
        column,
        message,
    };
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        parse_err(line, 1, "not valid UTF-8".to_string())
    })?;

    let mut records: Vec<(usize, Vec<String>)> = Vec::new();
    let mut chars = text.chars().peekable();
    let mut line = 1;
    while chars.peek().is_some() {
        let start = line;
        let mut record = Vec::new();
        let mut cell = String::new();
        loop {
            let column = record.len() + 1;
            // One cell.
            if chars.peek() == Some(&'"') {
                chars.next();
                loop {
                    match chars.next() {
                        None => {
                            return Err(parse_err(
                                start,
                                column,
                                "quoted cell is never closed".to_string(),
                            ))
                        }
                        Some('"') if chars.peek() == Some(&'"') => {
                            chars.next();
                            cell.push('"');
                        }
                        Some('"') => break,
                        Some(c) => {
                            if c == '\n' {
                                line += 1;
                            }
                            cell.push(c);
                        }
                    }
                }
                match chars.peek() {
                    None | Some(',') | Some('\n') | Some('\r') => {}
                    Some(c) => {
                        return Err(parse_err(
                            line,
                            column,
                            format!("unexpected {c:?} after a closing quote"),
                        ))
                    }
                }
            } else {
                while let Some(&c) = chars.peek() {
                    if c == ',' || c == '\n' || c == '\r' {
                        break;
                    }
                    if c == '"' {
                        return Err(parse_err(
                            line,
                            column,
                            "quote inside an unquoted cell".to_string(),
                        ));
                    }
                    cell.push(c);
                    chars.next();
                }
            }
            record.push(std::mem::take(&mut cell));
            // What ends the cell.
            match chars.next() {
                Some(',') => continue,
                Some('\r') => {
                    if chars.peek() == Some(&'\n') {
                        chars.next();
                    }
                    line += 1;
                    break;
                }
                Some('\n') => {
                    line += 1;
                    break;
                }
                None => break,
                Some(_) => unreachable!("cells end only at a separator or line end"),
            }
        }
        records.push((start, record));
    }

    let mut records = records.into_iter();
    let Some((_, header)) = records.next() else {
        return Err(parse_err(1, 1, "file is empty: no header line".to_string()));
    };
    let mut rows = Vec::new();
    let mut lines = Vec::new();
    for (start, record) in records {
        if record.len() != header.len() {
            return Err(parse_err(
                start,
                record.len().min(header.len()) + 1,
                format!(
                    "row has {} cells but the header has {} columns",
                    record.len(),
                    header.len()
                ),
            ));
        }
        rows.push(record);
        lines.push(start);
    }
    Ok(CsvTable {
        path: path.to_path_buf(),
        header,
        rows,
        lines,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random finite values: every bit pattern half the time, values of every decimal
    /// magnitude from 1e-20 to 1e20 the other half.
    fn random_values(count: usize) -> Vec<f64> {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut values = Vec::with_capacity(count);
        while values.len() < count {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let x = if values.len() % 2 == 0 {
                f64::from_bits(seed)
            } else {
                let unit = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                unit * 10f64.powi((seed % 41) as i32 - 20)
            };
            if x.is_finite() {
                values.push(x);
            }
        }
        values
    }

    /// The significant digits of a formatted number (sign, point, exponent and leading or
    /// trailing zeros dropped).
    fn significant_digits(text: &str) -> String {
        let mantissa = text.split('e').next().unwrap();
        let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
        digits.trim_matches('0').to_string()
    }

    #[test]
    fn random_values_round_trip_in_the_fewest_digits_and_the_documented_notation() {
        for x in random_values(200_000) {
            let text = format_f64(x);
            let back = parse_f64(&text).unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{text}");
            // As many significant digits as the standard library's shortest form, which
            // differs at most in the last digit (exact ties).
            let reference = format!("{x:e}");
            let (ours, theirs) = (significant_digits(&text), significant_digits(&reference));
            assert_eq!(ours.len(), theirs.len(), "{x:e}: {text}");
            let common = ours.len().saturating_sub(1);
            assert_eq!(ours[..common], theirs[..common], "{x:e}: {text}");
            let a = x.abs();
            let plain = a == 0.0 || (1e-5..1e16).contains(&a);
            assert_eq!(!text.contains('e'), plain, "{text}");
            assert!(!text.ends_with(".0") && !text.contains(".0e"), "{text}");
        }
    }

    #[test]
    fn formats_are_shortest_and_round_trip() {
        let cases = [
            (0.0, "0"),
            (-0.0, "-0"),
            (1.0, "1"),
            (-2.5, "-2.5"),
            (0.1 + 0.2, "0.30000000000000004"),
            (1e-300, "1e-300"),
            (1.5e20, "1.5e20"),
            (1e-5, "0.00001"),
            (9.999e-6, "9.999e-6"),
            (f64::MAX, "1.7976931348623157e308"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
            (5e-324, "5e-324"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::NAN, "nan"),
        ];
        for (x, text) in cases {
            assert_eq!(format_f64(x), text);
            let back = parse_f64(text).unwrap();
            if x.is_nan() {
                assert!(back.is_nan());
            } else {
                assert_eq!(back.to_bits(), x.to_bits(), "{text}");
            }
        }
    }

    #[test]
    fn parses_quotes_and_crlf() {
        let t = parse_csv(
            Path::new("x.csv"),
            b"a,b\r\n\"x,\"\"y\"\"\",2\r\n\"multi\nline\",3\n",
        )
        .unwrap();
        assert_eq!(t.header, vec!["a", "b"]);
        assert_eq!(t.rows[0], vec!["x,\"y\"", "2"]);
        assert_eq!(t.rows[1], vec!["multi\nline", "3"]);
        assert_eq!(t.lines, vec![2, 3]);
    }

    #[test]
    fn empty_cells_and_missing_final_newline() {
        let t = parse_csv(Path::new("x.csv"), b"a,b,c\n,,\n1,,3").unwrap();
        assert_eq!(t.rows, vec![vec!["", "", ""], vec!["1", "", "3"]]);
    }

    #[test]
    fn malformed_input_names_line_and_column() {
        let err = parse_csv(Path::new("x.csv"), b"a,b\n1,2\n3\n").unwrap_err();
        assert!(matches!(err, IoError::Parse { line: 3, .. }), "{err}");
        let err = parse_csv(Path::new("x.csv"), b"a,b\n1,\"2\n").unwrap_err();
        assert!(
            matches!(
                err,
                IoError::Parse {
                    line: 2,
                    column: 2,
                    ..
                }
            ),
            "{err}"
        );
        let err = parse_csv(Path::new("x.csv"), b"").unwrap_err();
        assert!(matches!(err, IoError::Parse { line: 1, .. }), "{err}");
    }
}
