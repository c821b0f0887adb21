//! Whole-or-nothing output files and reproducible number formatting.
//!
//! Every output file of the workbench is written through [`write_atomic`]: the
//! bytes go to a temporary file in the destination's directory, which is then
//! renamed over the destination. A reader therefore sees either the old file,
//! the complete new file, or no file, never a half-written one.
//!
//! CSV is assembled in memory by the `csv` crate and written the same way
//! ([`write_csv_atomic`]). Floats are formatted with [`fmt_f64`], Rust's
//! shortest round-trip representation, so the same numbers give the same
//! bytes on every platform and parse back to the identical `f64`.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A counter that keeps temporary names distinct between threads of one process.
static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// The temporary sibling of `path`: `.<file name>.<pid>.<n>.tmp` in the same
/// directory, so that the final rename never crosses a file system.
fn temp_sibling(path: &Path) -> io::Result<PathBuf> {
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("`{}` has no file name", path.display()),
        )
    })?;
    let n = TMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp_name = format!(
        ".{}.{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id(),
        n
    );
    Ok(path.with_file_name(tmp_name))
}

/// Writes `bytes` to `path` whole or not at all.
///
/// Creates missing parent directories, writes a temporary file beside `path`
/// and renames it into place. On any error the temporary file is removed and
/// `path` is left as it was.
///
/// The error names `path` (a full disk says which file it could not write).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_streamed(path, |w| w.write_all(bytes))
        .map_err(|e| io::Error::new(e.kind(), format!("cannot write {}: {e}", path.display())))
}

/// Writes `path` through `write` into a temporary sibling, renamed over
/// `path` once `write` succeeds (and removed if it fails): a file too large
/// to hold in memory first, with the same all-or-nothing outcome as
/// [`write_atomic`].
pub fn write_streamed(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    if let Some(parent) = path.parent() {
        if !parent.as_os_str().is_empty() {
            fs::create_dir_all(parent)?;
        }
    }
    let tmp = temp_sibling(path)?;
    let result = (|| {
        let mut file = io::BufWriter::new(fs::File::create(&tmp)?);
        write(&mut file)?;
        drop(file.into_inner().map_err(|e| e.into_error())?);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Formats a float for CSV: the shortest decimal that parses back to the
/// identical `f64`, deterministic across platforms.
///
/// Magnitudes in [1e-5, 1e16) (and zero) use Rust's `Display` (`0.25`, `-3`,
/// `123.5`); others use its `LowerExp` (`1e-20`, `2.5e17`), which is equally
/// shortest round-trip but keeps tiny and huge numbers short (`Display` alone
/// would write 1e-300 with 300 zeros). Non-finite values come out as `NaN`,
/// `inf` and `-inf`, which `f64::from_str` reads back. Negative zero is `-0`.
pub fn fmt_f64(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || !a.is_finite() || (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `s` on one line: control characters (a newline inside a JSON string that a
/// message quotes, say) are written as escapes, so that every error stays one
/// line.
pub fn one_line(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_string();
    }
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// `x` rounded to `sig` significant digits (1–17), as the `f64` nearest that
/// decimal: `round_sig(9.999999999999997e-6, 3)` is `1e-5`, which
/// [`fmt_f64`] and [`fmt_short`] then print short. Non-finite `x` is kept.
pub fn round_sig(x: f64, sig: usize) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    let sig = sig.clamp(1, 17);
    format!("{:.*e}", sig - 1, x).parse().unwrap_or(x)
}

/// A float for people to read, at most 3 significant digits: plain in
/// [0.001, 10000) (`0.05`, `12.3`, `1500`), else in e-notation without
/// trailing zeros (`1e-5`, `2.15e-6`, `3.2e7`); `0`, `NaN`, `inf` as such.
/// For messages and labels; data files use [`fmt_f64`].
pub fn fmt_short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let r = round_sig(x, 3);
    if (1e-3..1e4).contains(&r.abs()) {
        format!("{r}")
    } else {
        let s = format!("{r:.2e}");
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    }
}

/// Writes a CSV file whole or not at all (see [`write_atomic`]): an
/// optional header line, then one line per row, through a [`csv::Writer`]
/// (fields joined by commas and quoted only where needed, RFC 4180; each
/// line ended by `\n`; rows may differ in length).
///
/// Fields are text: numbers come formatted by [`fmt_f64`], so that the bytes
/// do not depend on the writer. A field that is a non-finite number (`NaN`,
/// `inf`, `-inf`, as [`fmt_f64`] writes them) is refused: no output file of
/// wavrad holds one, and nothing is written.
pub fn write_csv_atomic<I, R, F>(path: &Path, header: Option<&[&str]>, rows: I) -> io::Result<()>
where
    I: IntoIterator<Item = R>,
    R: IntoIterator<Item = F>,
    F: AsRef<str>,
{
    // Streamed to the temporary file: samples.csv of a 100 000-quad floor
    // is about 1 GB.
    let rows = rows.into_iter();
    let written = write_streamed(path, |out| {
        let mut w = csv::WriterBuilder::new()
            .flexible(true)
            .terminator(csv::Terminator::Any(b'\n'))
            .from_writer(out);
        write_csv_rows(&mut w, path, header, rows)?;
        w.flush()
    });
    written.map_err(|e| match e.kind() {
        io::ErrorKind::InvalidData => e,
        _ => io::Error::new(e.kind(), format!("cannot write {}: {e}", path.display())),
    })
}

/// The CSV records of [`write_csv_atomic`], refusing a non-finite field.
fn write_csv_rows<W, I, R, F>(
    w: &mut csv::Writer<W>,
    path: &Path,
    header: Option<&[&str]>,
    rows: I,
) -> io::Result<()>
where
    W: Write,
    I: Iterator<Item = R>,
    R: IntoIterator<Item = F>,
    F: AsRef<str>,
{
    if let Some(h) = header {
        w.write_record(h).map_err(io::Error::other)?;
    }
    for (r, row) in rows.enumerate() {
        for (c, field) in row.into_iter().enumerate() {
            let field = field.as_ref();
            if matches!(field, "NaN" | "inf" | "-inf") {
                let column = header
                    .and_then(|h| h.get(c))
                    .map(|h| format!("`{h}`"))
                    .unwrap_or_else(|| format!("{}", c + 1));
                return Err(io::Error::new(
                    io::ErrorKind::InvalidData,
                    format!(
                        "refusing to write {}: row {}, column {column} is {field} (not a finite number)",
                        path.display(),
                        r + 1,
                    ),
                ));
            }
            w.write_field(field).map_err(io::Error::other)?;
        }
        w.write_record(std::iter::empty::<&[u8]>())
            .map_err(io::Error::other)?;
    }
    Ok(())
}

/// Writes a dense matrix as a bare CSV (no header), one matrix row per line,
/// entries formatted with [`fmt_f64`].
pub fn write_matrix_csv_atomic(path: &Path, matrix: &ndarray::Array2<f64>) -> io::Result<()> {
    let rows = matrix
        .rows()
        .into_iter()
        .map(|r| r.into_iter().map(|&x| fmt_f64(x)));
    write_csv_atomic(path, None, rows)
}

/// A size in bytes for people to read, in binary units with one decimal:
/// `512.0 B`, `1.5 GiB`.
pub fn human_bytes(b: u128) -> String {
    const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut x = b as f64;
    let mut u = 0;
    while x >= 1024.0 && u + 1 < UNITS.len() {
        x /= 1024.0;
        u += 1;
    }
    format!("{x:.1} {}", UNITS[u])
}

/// Gives the memory the allocator holds free back to the system (glibc's
/// `malloc_trim`; nothing elsewhere). Refinement frees its caches, hundreds
/// of megabytes on large scenes, in pieces the allocator keeps: without
/// this, the outputs' large buffers come on top of them in the resident
/// memory.
pub fn release_free_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free pages of the allocator's own
    // heaps to the system; it touches no memory in use.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// Peak resident memory of this process in bytes (Linux `VmHWM`), if known.
pub fn peak_resident_bytes() -> Option<u64> {
    status_bytes("VmHWM:")
}

/// Resident memory of this process now, in bytes (Linux `VmRSS`), if known.
pub fn resident_bytes() -> Option<u64> {
    status_bytes("VmRSS:")
}

/// A `kB` line of /proc/self/status, in bytes.
fn status_bytes(key: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers() {
        assert_eq!(round_sig(9.999999999999997e-6, 3), 1e-5);
        assert_eq!(round_sig(3.6704000000000003, 5), 3.6704);
        assert_eq!(fmt_short(9.999999999999997e-6), "1e-5");
        assert_eq!(fmt_short(2.1544346900318843e-6), "2.15e-6");
        assert_eq!(fmt_short(0.05), "0.05");
        assert_eq!(fmt_short(3.6704000000000003), "3.67");
        assert_eq!(fmt_short(-1234.5), "-1230");
        assert_eq!(fmt_short(32000000.0), "3.2e7");
        assert_eq!(fmt_short(0.0), "0");
        assert_eq!(fmt_short(f64::NAN), "NaN");
        assert!(round_sig(f64::INFINITY, 3).is_infinite());
        assert_eq!(human_bytes(512), "512.0 B");
        assert_eq!(human_bytes(3 << 29), "1.5 GiB");
        assert_eq!(
            human_bytes(u128::MAX),
            format!("{:.1} EiB", u128::MAX as f64 / 2f64.powi(60))
        );
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("wavrad-io-{}-{}", name, std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn fmt_f64_round_trips() {
        for &x in &[
            0.0,
            -0.0,
            1.0,
            0.1,
            1.0 / 3.0,
            std::f64::consts::PI,
            1e-300,
            -2.5e17,
            f64::MIN_POSITIVE,
            f64::MAX,
            5e-324,
        ] {
            let s = fmt_f64(x);
            let y: f64 = s.parse().unwrap();
            assert_eq!(x.to_bits(), y.to_bits(), "{x} -> {s}");
        }
        assert_eq!(fmt_f64(0.1), "0.1");
        assert_eq!(fmt_f64(2.0), "2");
        assert_eq!(fmt_f64(-2.5e17), "-2.5e17");
        assert_eq!(fmt_f64(1e-300), "1e-300");
        assert_eq!(fmt_f64(0.000123), "0.000123");
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let y: f64 = fmt_f64(x).parse().unwrap();
            assert!(y.is_nan() == x.is_nan() && (x.is_nan() || x == y));
        }
    }

    #[test]
    fn atomic_write_creates_dirs_and_leaves_no_temp() {
        let dir = scratch("atomic");
        let path = dir.join("a/b/out.txt");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second");
        let names: Vec<_> = fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.txt")]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn atomic_write_failure_keeps_old_file() {
        let dir = scratch("fail");
        // The destination is a non-empty directory: rename must fail.
        let path = dir.join("target");
        fs::create_dir_all(path.join("inside")).unwrap();
        assert!(write_atomic(&path, b"x").is_err());
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("target")]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn csv_with_header_and_quoting() {
        let dir = scratch("csv");
        let path = dir.join("t.csv");
        let rows = vec![
            vec!["1".to_string(), fmt_f64(0.25)],
            vec!["a,b".to_string(), "say \"hi\"".to_string()],
        ];
        write_csv_atomic(&path, Some(&["name", "value"]), rows).unwrap();
        let text = fs::read_to_string(&path).unwrap();
        assert_eq!(text, "name,value\n1,0.25\n\"a,b\",\"say \"\"hi\"\"\"\n");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn non_finite_fields_are_refused_and_nothing_is_written() {
        let dir = scratch("nonfinite");
        let path = dir.join("t.csv");
        let rows = vec![vec!["1".to_string(), fmt_f64(f64::INFINITY)]];
        let e = write_csv_atomic(&path, Some(&["a", "x"]), rows).unwrap_err();
        assert!(e.to_string().contains("row 1, column `x` is inf"), "{e}");
        assert!(!path.exists());
        let m = ndarray::array![[1.0, f64::NAN]];
        assert!(write_matrix_csv_atomic(&path, &m).is_err());
        assert!(!path.exists());
    }

    #[test]
    fn bare_matrix_csv() {
        let dir = scratch("matrix");
        let path = dir.join("m.csv");
        let m = ndarray::array![[1.0, 0.5], [-3.0, 1e-20]];
        write_matrix_csv_atomic(&path, &m).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "1,0.5\n-3,1e-20\n");
        fs::remove_dir_all(&dir).unwrap();
    }
}
