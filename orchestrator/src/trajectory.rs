//! Sampled signals on a time grid, and their CSV form (first column `time`, quoted
//! names, as in the FMI cross-check rules).

use std::path::Path;

/// Named columns sampled at increasing times, stored row by row.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trajectory {
    /// Column names, `time` excluded.
    pub names: Vec<String>,
    pub time: Vec<f64>,
    /// `time.len() * names.len()` values, row-major.
    pub values: Vec<f64>,
}

impl Trajectory {
    /// An empty trajectory with these columns.
    pub fn new(names: Vec<String>) -> Self {
        Trajectory {
            names,
            time: Vec::new(),
            values: Vec::new(),
        }
    }

    /// Appends a row.
    pub fn push(&mut self, t: f64, row: &[f64]) {
        debug_assert_eq!(row.len(), self.names.len());
        self.time.push(t);
        self.values.extend_from_slice(row);
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Index of a column by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// A whole column.
    pub fn column(&self, j: usize) -> impl Iterator<Item = f64> + '_ {
        let n = self.names.len();
        self.values.iter().skip(j).step_by(n).copied()
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        let n = self.names.len();
        &self.values[i * n..(i + 1) * n]
    }

    /// Column `j` at time `t`: linear interpolation, constant beyond the ends.
    pub fn interpolate(&self, j: usize, t: f64) -> f64 {
        let n = self.names.len();
        let at = |i: usize| self.values[i * n + j];
        let k = self.time.partition_point(|&ti| ti <= t);
        if k == 0 {
            return at(0);
        }
        if k == self.time.len() {
            return at(k - 1);
        }
        let (t0, t1) = (self.time[k - 1], self.time[k]);
        if t1 == t0 {
            return at(k);
        }
        let w = (t - t0) / (t1 - t0);
        at(k - 1) + w * (at(k) - at(k - 1))
    }

    /// Reads a CSV file whose first column is time.
    pub fn read_csv(path: &Path) -> Result<Self, String> {
        Self::read_csv_with_texts(path, &|_| false).map(|(traj, _)| traj)
    }

    /// Reads a CSV file whose first column is time; the columns `is_text` names hold text
    /// (String inputs) and come apart, the others must be numbers.
    pub fn read_csv_with_texts(
        path: &Path,
        is_text: &dyn Fn(&str) -> bool,
    ) -> Result<(Self, TextColumns), String> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(crate::files::open_regular(path).map_err(|e| format!("{}: {e}", path.display()))?);
        let headers = reader
            .headers()
            .map_err(|e| format!("{}: {e}", path.display()))?
            .clone();
        if headers.get(0) != Some("time") {
            return Err(format!("{}: the first column must be \"time\"", path.display()));
        }
        let columns: Vec<&str> = headers.iter().skip(1).collect();
        let text: Vec<bool> = columns.iter().map(|c| is_text(c)).collect();
        let pick = |want: bool| -> Vec<String> {
            columns
                .iter()
                .zip(&text)
                .filter(|(_, t)| **t == want)
                .map(|(c, _)| (*c).to_owned())
                .collect()
        };
        let mut traj = Trajectory::new(pick(false));
        let mut texts = TextColumns {
            names: pick(true),
            ..TextColumns::default()
        };
        let mut row = Vec::with_capacity(traj.names.len());
        for (i, record) in reader.records().enumerate() {
            let record = record.map_err(|e| format!("{}: {e}", path.display()))?;
            let line = i + 2;
            let parse = |s: &str, col: &str| {
                s.parse::<f64>()
                    .map_err(|_| format!("{}: line {line}: {col} = \"{s}\" is not a number", path.display()))
            };
            if record.len() != columns.len() + 1 {
                return Err(format!(
                    "{}: line {line}: {} fields where the header has {}",
                    path.display(),
                    record.len(),
                    columns.len() + 1
                ));
            }
            let t = parse(&record[0], "time")?;
            if traj.time.last().is_some_and(|&last| t < last) {
                return Err(format!(
                    "{}: line {line}: time {t} goes backwards",
                    path.display()
                ));
            }
            row.clear();
            let mut text_row = Vec::with_capacity(texts.names.len());
            for (j, name) in columns.iter().enumerate() {
                if text[j] {
                    text_row.push(record[j + 1].to_owned());
                } else {
                    row.push(parse(&record[j + 1], name)?);
                }
            }
            traj.push(t, &row);
            texts.time.push(t);
            texts.rows.push(text_row);
        }
        if traj.is_empty() {
            return Err(format!("{}: no data rows", path.display()));
        }
        if texts.names.is_empty() {
            texts = TextColumns::default();
        }
        Ok((traj, texts))
    }

    /// Writes the CSV form, values in shortest round-trip notation.
    pub fn write_csv(&self, path: &Path) -> Result<(), String> {
        use std::io::Write;
        let err = |e: std::io::Error| format!("{}: {e}", path.display());
        let mut out = std::io::BufWriter::new(std::fs::File::create(path).map_err(err)?);
        write_csv_header(&mut out, &self.names).map_err(err)?;
        for i in 0..self.len() {
            write_csv_row(&mut out, self.time[i], self.row(i), &[]).map_err(err)?;
        }
        out.flush().map_err(err)
    }
}

/// Text columns of a CSV file (String inputs), sampled at its times.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TextColumns {
    pub names: Vec<String>,
    pub time: Vec<f64>,
    /// One row per time, one cell per name.
    pub rows: Vec<Vec<String>>,
}

impl TextColumns {
    /// Column `j` at time `t`: the last sample at or before `t` (the first before it).
    pub fn held(&self, j: usize, t: f64) -> &str {
        let i = self.time.partition_point(|&s| s <= t).saturating_sub(1);
        &self.rows[i][j]
    }
}

/// `s` as a quoted CSV field.
fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

/// The CSV header of [`Trajectory::write_csv`]: `"time"`, then the quoted names.
pub fn write_csv_header(out: &mut impl std::io::Write, names: &[String]) -> std::io::Result<()> {
    let header: Vec<String> = std::iter::once("time")
        .chain(names.iter().map(String::as_str))
        .map(quoted)
        .collect();
    writeln!(out, "{}", header.join(","))
}

/// One CSV row of [`Trajectory::write_csv`]: the numbers, each of which reads back to
/// the same bits, then `texts` quoted.
pub fn write_csv_row(
    out: &mut impl std::io::Write,
    time: f64,
    row: &[f64],
    texts: &[String],
) -> std::io::Result<()> {
    write!(out, "{time:?}")?;
    for v in row {
        write!(out, ",{v:?}")?;
    }
    for s in texts {
        write!(out, ",{}", quoted(s))?;
    }
    writeln!(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_linear_and_held_at_the_ends() {
        let mut t = Trajectory::new(vec!["u".into()]);
        t.push(0.0, &[0.0]);
        t.push(1.0, &[2.0]);
        t.push(1.0, &[5.0]);
        t.push(2.0, &[7.0]);
        assert_eq!(t.interpolate(0, -1.0), 0.0);
        assert_eq!(t.interpolate(0, 0.5), 1.0);
        assert_eq!(
            t.interpolate(0, 1.0),
            5.0,
            "after a repeated time the later row holds"
        );
        assert_eq!(t.interpolate(0, 1.5), 6.0);
        assert_eq!(t.interpolate(0, 9.0), 7.0);
    }

    #[test]
    fn csv_round_trip_is_exact() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.csv");
        let mut t = Trajectory::new(vec!["x".into(), "der(x)".into()]);
        t.push(0.0, &[0.1 + 0.2, 1e-300]);
        t.push(0.01, &[-3.0e17, f64::MIN_POSITIVE]);
        t.write_csv(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("\"time\",\"x\",\"der(x)\"\n"));
        assert_eq!(Trajectory::read_csv(&path).unwrap(), t);
    }

    #[test]
    fn bad_csv_names_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.csv");
        std::fs::write(&path, "time,u\n0,1\n0.1,abc\n").unwrap();
        let e = Trajectory::read_csv(&path).unwrap_err();
        assert!(
            e.contains("bad.csv") && e.contains("line 3") && e.contains("abc"),
            "{e}"
        );
        std::fs::write(&path, "t,u\n0,1\n").unwrap();
        assert!(Trajectory::read_csv(&path).unwrap_err().contains("first column"));
    }
}
