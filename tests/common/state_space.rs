//! A state-space export's matrix read from `stability --json` as a user reads it, shared by the
//! test files that rebuild the exported loops (included by path).

use nalgebra::DMatrix;

/// A matrix of a state-space export (a list of rows).
pub(crate) fn matrix(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .expect("rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("a row")
                .iter()
                .map(|x| x.as_f64().expect("a number"))
                .collect()
        })
        .collect();
    let columns = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(rows.len(), columns, |i, j| rows[i][j])
}
