//! A law's linear part as matrices: `xc(n+1) = A·xc(n) + B·[y(n); w(n)]`,
//! `u(n) = C·xc(n) + D·[y(n); w(n)]` over the law's own states and its filters', from the
//! equations with every signal substituted, the applied current taken as the command. What
//! `engine::linear` reads; the simulation steps the compiled equations instead.

use nalgebra::DMatrix;

use super::elements::LawFilters;

/// A law's linear part, the applied current being the command: `(A, B, C, D)` over the states
/// `[xc; speed filter; current filter]`, the speed filter's states its previous position and
/// its sections' (see
/// [`Sections::state_space`](crate::engine::control::filter::Sections::state_space)).
pub(super) struct LinearPart {
    pub(super) a: DMatrix<f64>,
    pub(super) b: DMatrix<f64>,
    pub(super) c: DMatrix<f64>,
    pub(super) d: DMatrix<f64>,
}

impl LinearPart {
    /// From the expanded command `u` and updates `next` over `[xc; y; w; vf; applied]`
    /// (`states` states, `inputs` inputs), and the `filters` at sample time `te_s`.
    pub(super) fn new(
        u: &[f64],
        next: &[Vec<f64>],
        states: usize,
        inputs: usize,
        filters: &LawFilters,
        te_s: f64,
    ) -> Self {
        let (speed_sections, current_sections) = (
            filters.speed.as_slice().len(),
            filters.current.as_slice().len(),
        );
        let nq = if speed_sections == 0 {
            0
        } else {
            1 + 2 * speed_sections
        };
        let nr = 2 * current_sections;
        let order = states + nq + nr;
        // Rows over [X; y; w], X the whole state.
        let width = order + inputs;
        let (q0, r0) = (states, states + nq);
        let (vf_col, applied_col) = (states + inputs, states + inputs + 1);
        // A core row over [xc; y; w] placed in the whole state's columns.
        let place = |row: &[f64]| -> Vec<f64> {
            let mut out = vec![0.0; width];
            out[..states].copy_from_slice(&row[..states]);
            out[order..].copy_from_slice(&row[states..states + inputs]);
            out
        };
        let add = |out: &mut [f64], k: f64, row: &[f64]| {
            if k != 0.0 {
                for (o, r) in out.iter_mut().zip(row) {
                    *o += k * r;
                }
            }
        };
        // The filtered speed: its sections on (y − p)/Te, p the previous position.
        let mut vf = vec![0.0; width];
        let mut speed_rows: Vec<Vec<f64>> = Vec::with_capacity(nq);
        if nq > 0 {
            let (sa, sb, sc, sd) = filters.speed.state_space();
            vf[q0] = -sd / te_s;
            vf[order] = sd / te_s;
            let mut previous = vec![0.0; width];
            previous[order] = 1.0;
            speed_rows.push(previous);
            for i in 0..2 * speed_sections {
                vf[q0 + 1 + i] = sc[i];
                let mut row = vec![0.0; width];
                row[q0] = -sb[i] / te_s;
                row[order] = sb[i] / te_s;
                for j in 0..2 * speed_sections {
                    row[q0 + 1 + j] = sa[(i, j)];
                }
                speed_rows.push(row);
            }
        }
        let mut raw = place(u);
        add(&mut raw, u[vf_col], &vf);
        // The command through the current filters.
        let mut command = raw.clone();
        let mut current_rows: Vec<Vec<f64>> = Vec::with_capacity(nr);
        if nr > 0 {
            let (ca, cb, cc, cd) = filters.current.state_space();
            command = raw.iter().map(|v| cd * v).collect();
            for i in 0..nr {
                command[r0 + i] += cc[i];
                let mut row: Vec<f64> = raw.iter().map(|v| cb[i] * v).collect();
                for j in 0..nr {
                    row[r0 + j] += ca[(i, j)];
                }
                current_rows.push(row);
            }
        }
        let mut rows: Vec<Vec<f64>> = next
            .iter()
            .map(|row| {
                let mut out = place(row);
                add(&mut out, row[vf_col], &vf);
                add(&mut out, row[applied_col], &command);
                out
            })
            .collect();
        rows.extend(speed_rows);
        rows.extend(current_rows);
        let mut a = DMatrix::zeros(order, order);
        let mut b = DMatrix::zeros(order, inputs);
        for (i, row) in rows.iter().enumerate() {
            for (j, &coef) in row.iter().enumerate() {
                if j < order {
                    a[(i, j)] = coef;
                } else {
                    b[(i, j - order)] = coef;
                }
            }
        }
        Self {
            a,
            b,
            c: DMatrix::from_row_slice(1, order, &command[..order]),
            d: DMatrix::from_row_slice(1, inputs, &command[order..]),
        }
    }
}
