//! NumPy `.npy` files holding one 2-D `float64` array.
//!
//! The writer produces exactly the bytes `numpy.save` writes for a C-ordered `float64`
//! array of the same shape (format version 1.0):
//!
//! ```text
//! \x93NUMPY \x01 \x00      magic string and version 1.0
//! HEADER_LEN               u16, little-endian
//! {'descr': '<f8', 'fortran_order': False, 'shape': (R, C), }
//!                          then spaces and a final '\n'
//! data                     R*C little-endian f64, row after row
//! ```
//!
//! As NumPy does, the header text is followed by `21 - len(str(R))` spaces of spare room (so
//! the row count can later grow in place) and then padded with spaces so that the data
//! starts at a multiple of 64 bytes; the padding always ends with `\n`.
//!
//! The reader accepts versions 1.0, 2.0 and 3.0, C or Fortran order, and descriptors `<f8`
//! (also written `<d`); it returns the data in C order.

use std::path::{Path, PathBuf};

use crate::error::{IoError, Result};

const MAGIC: &[u8; 6] = b"\x93NUMPY";
/// NumPy's `ARRAY_ALIGN`: the data starts at a multiple of this many bytes.
const ALIGN: usize = 64;
/// NumPy's `GROWTH_AXIS_MAX_DIGITS`: room left in the header for the row count to grow.
const GROWTH_AXIS_MAX_DIGITS: usize = 21;

/// A 2-D array of `f64` in row-major (C) order.
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// `rows * cols` values, row after row.
    pub data: Vec<f64>,
}

impl NpyArray {
    /// The value at row `r`, column `c`.
    pub fn get(&self, r: usize, c: usize) -> f64 {
        self.data[r * self.cols + c]
    }

    /// Row `r` as a slice.
    pub fn row(&self, r: usize) -> &[f64] {
        &self.data[r * self.cols..(r + 1) * self.cols]
    }
}

/// The header (magic, version, length and padded dictionary) NumPy writes for a C-ordered
/// `float64` array of shape `(rows, cols)`. Its length is a multiple of 64.
pub fn npy_header(rows: usize, cols: usize) -> Vec<u8> {
    let mut dict =
        format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    let digits = rows.to_string().len();
    dict.push_str(&" ".repeat(GROWTH_AXIS_MAX_DIGITS.saturating_sub(digits)));
    // Bytes before the dictionary: magic (6), version (2), header length (2).
    let prefix = MAGIC.len() + 2 + 2;
    let hlen = dict.len() + 1; // with the final '\n'
    let padlen = ALIGN - (prefix + hlen) % ALIGN;
    let total = hlen + padlen;
    let mut out = Vec::with_capacity(prefix + total);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    let len = u16::try_from(total).expect("a 2-D header is far below 65535 bytes");
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out.resize(out.len() + padlen, b' ');
    out.push(b'\n');
    out
}

/// The complete `.npy` bytes for `data`, a `rows x cols` array in row-major order.
/// Panics if `data.len() != rows * cols`; [`write_npy`] reports that as an error instead.
pub fn npy_bytes(rows: usize, cols: usize, data: &[f64]) -> Vec<u8> {
    assert_eq!(
        data.len(),
        rows * cols,
        "npy_bytes: data does not match shape"
    );
    let mut out = npy_header(rows, cols);
    out.reserve(data.len() * 8);
    for x in data {
        out.extend_from_slice(&x.to_le_bytes());
    }
    out
}

/// Writes `data`, a `rows x cols` array in row-major order, to `path` as `.npy`.
///
/// ```
/// use ridechaos_io::{read_npy, write_npy};
/// # let tmp = tempfile::tempdir().unwrap();
/// let path = tmp.path().join("a.npy");
/// write_npy(&path, 2, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0])?;
/// let a = read_npy(&path)?;
/// assert_eq!((a.rows, a.cols), (2, 3));
/// assert_eq!(a.row(1), &[4.0, 5.0, 6.0]);
/// # Ok::<(), ridechaos_io::IoError>(())
/// ```
pub fn write_npy(path: impl AsRef<Path>, rows: usize, cols: usize, data: &[f64]) -> Result<()> {
    let path = path.as_ref();
    if rows.checked_mul(cols) != Some(data.len()) {
        return Err(IoError::ShapeMismatch {
            path: path.to_path_buf(),
            rows,
            cols,
            len: data.len(),
        });
    }
    std::fs::write(path, npy_bytes(rows, cols, data)).map_err(|source| IoError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes a 2-D `float64` `.npy` file row by row, in constant memory, for arrays whose row
/// count is known only at the end.
///
/// The header is written first with 0 rows and rewritten in place by [`finish`](Self::finish)
/// with the final count: NumPy's header keeps spare room for the digits of the row count, so
/// its length does not change and the finished file is byte-identical to what
/// [`write_npy`] (and `numpy.save`) write for the same array. A file left unfinished reads as
/// a valid array of 0 rows.
///
/// ```
/// use ridechaos_io::{read_npy, NpyWriter};
/// # let tmp = tempfile::tempdir().unwrap();
/// let path = tmp.path().join("a.npy");
/// let mut w = NpyWriter::create(&path, 2)?;
/// w.write_row(&[1.0, 2.0])?;
/// w.write_row(&[3.0, 4.0])?;
/// w.finish()?;
/// assert_eq!(read_npy(&path)?.row(1), &[3.0, 4.0]);
/// # Ok::<(), ridechaos_io::IoError>(())
/// ```
#[derive(Debug)]
pub struct NpyWriter {
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
    cols: usize,
    rows: usize,
}

impl NpyWriter {
    /// Creates (or truncates) `path` for an array of `cols` columns.
    pub fn create(path: impl AsRef<Path>, cols: usize) -> Result<NpyWriter> {
        let path = path.as_ref().to_path_buf();
        let file = std::fs::File::create(&path).map_err(|source| IoError::Write {
            path: path.clone(),
            source,
        })?;
        let mut w = NpyWriter {
            path,
            out: std::io::BufWriter::with_capacity(crate::WRITE_BUFFER_BYTES, file),
            cols,
            rows: 0,
        };
        let header = npy_header(0, cols);
        w.put(&header)?;
        Ok(w)
    }

    fn put(&mut self, bytes: &[u8]) -> Result<()> {
        use std::io::Write;
        self.out.write_all(bytes).map_err(|source| IoError::Write {
            path: self.path.clone(),
            source,
        })
    }

    /// Appends one row of exactly `cols` values.
    pub fn write_row(&mut self, row: &[f64]) -> Result<()> {
        if row.len() != self.cols {
            return Err(IoError::ShapeMismatch {
                path: self.path.clone(),
                rows: 1,
                cols: self.cols,
                len: row.len(),
            });
        }
        for x in row {
            self.put(&x.to_le_bytes())?;
        }
        self.rows += 1;
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Writes the final row count into the header and flushes the file.
    pub fn finish(self) -> Result<()> {
        use std::io::{Seek, SeekFrom, Write};
        let path = self.path;
        let err = |source| IoError::Write {
            path: path.clone(),
            source,
        };
        let mut file = self.out.into_inner().map_err(|e| err(e.into_error()))?;
        let header = npy_header(self.rows, self.cols);
        debug_assert_eq!(header.len(), npy_header(0, self.cols).len());
        file.seek(SeekFrom::Start(0)).map_err(err)?;
        file.write_all(&header).map_err(err)?;
        file.flush().map_err(err)
    }
}

/// Reads a 2-D `float64` `.npy` file.
pub fn read_npy(path: impl AsRef<Path>) -> Result<NpyArray> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| IoError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_npy(&bytes).map_err(|message| IoError::Npy {
        path: path.to_path_buf(),
        message,
    })
}

/// Parses `.npy` bytes; the error is a description of what is wrong.
fn parse_npy(bytes: &[u8]) -> std::result::Result<NpyArray, String> {
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return Err("missing the \\x93NUMPY magic string".to_string());
    }
    let (major, minor) = (bytes[6], bytes[7]);
    let (hlen, start): (usize, usize) = match major {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        _ => return Err(format!("unsupported format version {major}.{minor}")),
    };
    let end = start
        .checked_add(hlen)
        .filter(|&e| e <= bytes.len())
        .ok_or("file ends inside the header")?;
    let header = std::str::from_utf8(&bytes[start..end]).map_err(|_| "header is not text")?;

    let descr = dict_value(header, "descr")?;
    let descr = descr
        .strip_prefix('\'')
        .and_then(|d| d.strip_suffix('\''))
        .or_else(|| descr.strip_prefix('"').and_then(|d| d.strip_suffix('"')))
        .ok_or_else(|| format!("descr {descr} is not a string"))?;
    if descr != "<f8" && descr != "<d" {
        return Err(format!(
            "element type {descr:?}, expected '<f8' (little-endian float64)"
        ));
    }
    let fortran = match dict_value(header, "fortran_order")? {
        "False" => false,
        "True" => true,
        other => return Err(format!("fortran_order is {other}, expected True or False")),
    };
    let shape = dict_value(header, "shape")?;
    let dims: Vec<usize> = shape
        .strip_prefix('(')
        .and_then(|s| s.strip_suffix(')'))
        .ok_or_else(|| format!("shape {shape} is not a tuple"))?
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("shape {shape} is not a tuple of sizes"))?;
    let [rows, cols] = dims[..] else {
        return Err(format!(
            "shape {shape} has {} dimensions, expected 2",
            dims.len()
        ));
    };

    let n = rows
        .checked_mul(cols)
        .ok_or_else(|| format!("shape {shape} is too large"))?;
    let payload = &bytes[end..];
    if payload.len() != n * 8 {
        return Err(format!(
            "shape {shape} needs {} data bytes, the file has {}",
            n * 8,
            payload.len()
        ));
    }
    let values = payload
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("chunks of 8")));
    let data = if fortran {
        let col_major: Vec<f64> = values.collect();
        let mut data = vec![0.0; n];
        for c in 0..cols {
            for r in 0..rows {
                data[r * cols + c] = col_major[c * rows + r];
            }
        }
        data
    } else {
        values.collect()
    };
    Ok(NpyArray { rows, cols, data })
}

/// The text of the value of `key` in a Python dict literal such as NumPy writes: from after
/// the colon to the next top-level comma (or the closing brace), trimmed.
fn dict_value<'a>(header: &'a str, key: &str) -> std::result::Result<&'a str, String> {
    let missing = || format!("header has no {key:?} entry");
    let pos = header
        .find(&format!("'{key}'"))
        .or_else(|| header.find(&format!("\"{key}\"")))
        .ok_or_else(missing)?;
    let rest = &header[pos + key.len() + 2..];
    let rest = rest.trim_start().strip_prefix(':').ok_or_else(missing)?;
    let mut depth = 0usize;
    for (i, c) in rest.char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth = depth.saturating_sub(1),
            ',' | '}' if depth == 0 => return Ok(rest[..i].trim()),
            _ => {}
        }
    }
    Err(missing())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_is_aligned_for_many_shapes() {
        for rows in [0, 1, 9, 10, 99, 12345, usize::MAX] {
            for cols in [0, 1, 7, 1000] {
                let h = npy_header(rows, cols);
                assert_eq!(h.len() % ALIGN, 0, "({rows}, {cols})");
                assert_eq!(*h.last().unwrap(), b'\n');
                let hlen = u16::from_le_bytes([h[8], h[9]]) as usize;
                assert_eq!(hlen + 10, h.len());
            }
        }
    }

    #[test]
    fn fortran_order_is_converted() {
        let mut bytes = npy_header(2, 3);
        let pos = bytes.windows(5).position(|w| w == b"False").unwrap();
        bytes.splice(pos..pos + 5, b"True ".iter().copied());
        // Column-major storage of [[1, 2, 3], [4, 5, 6]].
        for x in [1.0f64, 4.0, 2.0, 5.0, 3.0, 6.0] {
            bytes.extend_from_slice(&x.to_le_bytes());
        }
        let a = parse_npy(&bytes).unwrap();
        assert_eq!(a.data, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    }

    #[test]
    fn rejects_other_types_and_shapes() {
        let mut bytes = npy_header(2, 1);
        let pos = bytes.windows(3).position(|w| w == b"<f8").unwrap();
        bytes.splice(pos..pos + 3, b"<f4".iter().copied());
        bytes.extend_from_slice(&[0; 8]);
        assert!(parse_npy(&bytes).unwrap_err().contains("<f4"));

        let mut bytes = npy_header(2, 2);
        bytes.extend_from_slice(&[0; 8]);
        assert!(parse_npy(&bytes).unwrap_err().contains("data bytes"));

        assert!(parse_npy(b"not an npy file").is_err());
    }
}
