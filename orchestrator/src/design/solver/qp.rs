//! Clarabel glue shared by the tangent program and the projection onto the feasible set.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder};

/// One sparse row `sum entries <= bound`, entries as `(column, value)`.
pub type SparseRow = (Vec<(usize, f64)>, f64);

/// `A x <= b` in Clarabel's form from rows of `(column, value)` entries and their bound
/// (at most one entry per column in a row).
pub fn constraint_matrix(rows: &[SparseRow], n: usize) -> (CscMatrix<f64>, Vec<f64>) {
    let mut entries: Vec<(usize, usize, f64)> = rows
        .iter()
        .enumerate()
        .flat_map(|(i, (row, _))| row.iter().map(move |&(col, v)| (col, i, v)))
        .collect();
    entries.sort_by_key(|&(col, row, _)| (col, row));
    let mut colptr = vec![0usize; n + 1];
    for &(col, _, _) in &entries {
        colptr[col + 1] += 1;
    }
    for j in 0..n {
        colptr[j + 1] += colptr[j];
    }
    let rowval = entries.iter().map(|e| e.1).collect();
    let nzval = entries.iter().map(|e| e.2).collect();
    let b = rows.iter().map(|(_, b)| *b).collect();
    (CscMatrix::new(rows.len(), n, colptr, rowval, nzval), b)
}

/// Clarabel's settings for the small QPs of the design loop: quiet, tight tolerances.
pub(super) fn tight_settings() -> Result<DefaultSettings<f64>, String> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .build()
        .map_err(|e| format!("QP settings: {e:?}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_become_compressed_columns() {
        // [[1, 0, 2], [0, 3, 4]] x <= [5, 6], the entries given out of column order.
        let rows = vec![(vec![(2, 2.0), (0, 1.0)], 5.0), (vec![(1, 3.0), (2, 4.0)], 6.0)];
        let (a, b) = constraint_matrix(&rows, 3);
        assert_eq!(a.colptr, vec![0, 1, 2, 4]);
        assert_eq!(a.rowval, vec![0, 1, 0, 1]);
        assert_eq!(a.nzval, vec![1.0, 3.0, 2.0, 4.0]);
        assert_eq!(b, vec![5.0, 6.0]);
    }
}
