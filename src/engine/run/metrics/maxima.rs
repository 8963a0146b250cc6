//! The running maxima the scores are made of: one value at a time ([`raise`]), or over a block of
//! samples, four maxima side by side ([`raise_over`], [`raise_over_pairs`]). The floor of
//! `metrics`: it names no other file of it and knows no metric.

/// Raises `largest` to `value` when `value` is larger: a running maximum of the finite numbers
/// a run scores (a run stops before a value that is not finite).
#[inline(always)]
pub(super) fn raise(largest: &mut f64, value: f64) {
    if value > *largest {
        *largest = value;
    }
}

/// Raises `largest` to the largest `score(x)` over `xs` ([`raise_over_pairs`]).
#[inline(always)]
pub(super) fn raise_over(largest: &mut f64, xs: &[f64], score: impl Fn(f64) -> f64) {
    raise_over_pairs(largest, xs, xs, |x, _| score(x));
}

/// Raises `largest` to the largest `score(x, y)` over the pairs of `xs` and `ys`, four running
/// maxima side by side (a maximum of finite numbers does not depend on their order).
#[inline(always)]
pub(super) fn raise_over_pairs(
    largest: &mut f64,
    xs: &[f64],
    ys: &[f64],
    score: impl Fn(f64, f64) -> f64,
) {
    let mut lanes = [*largest; 4];
    let (xs, ys) = (xs.chunks_exact(4), ys.chunks_exact(4));
    let (x_rest, y_rest) = (xs.remainder(), ys.remainder());
    for (x, y) in xs.zip(ys) {
        for ((lane, &x), &y) in lanes.iter_mut().zip(x).zip(y) {
            raise(lane, score(x, y));
        }
    }
    for (&x, &y) in x_rest.iter().zip(y_rest) {
        raise(largest, score(x, y));
    }
    for lane in lanes {
        raise(largest, lane);
    }
}
