//! The rigid fit's entry point ([`fit_rigid_model`]): the record checked, the method chosen,
//! the constant force kept when the record can tell it from the dry friction, the fit made, a
//! reversed position found and corrected, and the physical checks turned into warnings. The
//! regressions are the methods' files; this one only decides.
//!
//! **The choice** ([`RigidMethod::Auto`]): a record that starts at rest and moves one way (one
//! move) is fitted by double integration, which is exact there and differentiates nothing; any
//! other record (one that reverses, or does not start at rest) by the inverse-dynamics method;
//! a record that cannot be filtered (uneven time steps, too short for the low-pass to settle) by
//! double integration. Tested on the records of `tests/identify.rs` and `tests/rigid_axis.rs`.
//!
//! **A reversed position**: reversing the position's sign reverses `a`, `v` and `sgn(v)`, so the
//! column space is the same and the fit is that of `−m`, `−fv`, `−fc` with the same residual. A
//! fitted mass that is negative and farther from 0 than its bound is taken for a position that
//! counts against the force: the three are reversed and the fit says so.

use super::filter::{Cutoff, CutoffReason, cutoff_from_record};
use super::fit::{MethodReason, Omitted, RigidBound, RigidBounds, RigidFit, RigidWarning, Sides};
use super::options::{
    CONSTANT_FORCE_SHARE, IdentifyError, POOR_MASS_BOUND, RESIDUAL_LIMIT, RigidMethod,
    RigidOptions, TWO_WAY_SHARE, plausible_limits,
};
use super::record::{BandLimited, Peaks, Regressors, RigidRecord, Solution};
use super::{integrated, inverse};
use crate::engine::identification::record::AxisUnits;

/// The force `kf·i` \[N] of a current record \[A] and the motor's force constant `kf` \[N/A].
///
/// # Errors
/// [`IdentifyError::ForceConstant`] when `kf` is not a positive number.
pub fn force_from_current(
    current_a: &[f64],
    force_constant_n_per_a: f64,
) -> Result<Vec<f64>, IdentifyError> {
    if !(force_constant_n_per_a.is_finite() && force_constant_n_per_a > 0.0) {
        return Err(IdentifyError::ForceConstant(force_constant_n_per_a));
    }
    Ok(current_a
        .iter()
        .map(|i| force_constant_n_per_a * i)
        .collect())
}

/// A method's prepared columns.
enum Method<'a> {
    Integrated(integrated::Integrated<'a>),
    Inverse(inverse::Inverse<'a>),
}

impl Method<'_> {
    fn each_way(&self) -> (usize, usize) {
        match self {
            Self::Integrated(p) => p.each_way,
            Self::Inverse(p) => p.each_way,
        }
    }

    fn fit(&self, columns: Regressors) -> Result<Solution, IdentifyError> {
        match self {
            Self::Integrated(p) => p.fit(columns),
            Self::Inverse(p) => p.fit(columns),
        }
    }
}

/// The method for `asked` on `record`, whose band-limited view is `band` (`None` when it
/// cannot be filtered, with why).
fn choose(
    asked: RigidMethod,
    band: Result<&BandLimited, MethodReason>,
) -> Result<(RigidMethod, MethodReason), IdentifyError> {
    match (asked, band) {
        (RigidMethod::DoubleIntegration, _) => {
            Ok((RigidMethod::DoubleIntegration, MethodReason::Asked))
        }
        (RigidMethod::InverseDynamics, Ok(_)) => {
            Ok((RigidMethod::InverseDynamics, MethodReason::Asked))
        }
        (RigidMethod::InverseDynamics, Err(why)) => Err(IdentifyError::NotFilterable(
            if why == MethodReason::Uneven {
                "evenly spaced samples"
            } else {
                "a record longer than a few periods of its low-pass"
            },
        )),
        (RigidMethod::Auto, Err(why)) => Ok((RigidMethod::DoubleIntegration, why)),
        (RigidMethod::Auto, Ok(band)) => {
            let direction = band.direction();
            let (plus, minus) = super::record::each_way(&direction);
            let one_way = (plus.min(minus) as f64) < TWO_WAY_SHARE * (plus + minus) as f64;
            let at_rest = direction.first().is_some_and(|d| *d == 0.0);
            Ok(match (at_rest, one_way) {
                (true, true) => (
                    RigidMethod::DoubleIntegration,
                    MethodReason::OneMoveFromRest,
                ),
                (true, false) => (RigidMethod::InverseDynamics, MethodReason::Reverses),
                (false, _) => (RigidMethod::InverseDynamics, MethodReason::NotAtRest),
            })
        }
    }
}

/// `1.96·σ` of each of the first `parameters` from `solution`'s covariance, plus its shift for
/// half a sample of the force's timing.
fn bounds(solution: &Solution, parameters: usize) -> Vec<RigidBound> {
    (0..parameters)
        .map(|j| match &solution.covariance {
            Ok(c) => RigidBound::Half95(1.96 * c[(j, j)].max(0.0).sqrt() + solution.timing[j]),
            Err(u) => RigidBound::Undetermined(*u),
        })
        .collect()
}

/// A reversed position, a negative parameter, a residual beyond [`RESIDUAL_LIMIT`].
fn sign_and_residual_checks(
    theta: &[f64],
    dry_friction_n: Option<f64>,
    reversed: bool,
    relative_residual: f64,
) -> Vec<RigidWarning> {
    let mut warnings = Vec::new();
    if reversed {
        warnings.push(RigidWarning::ReversedPosition);
    } else if theta[0] < 0.0 {
        warnings.push(RigidWarning::NegativeMass { mass: theta[0] });
    }
    if theta[1] < 0.0 {
        warnings.push(RigidWarning::NegativeViscousFriction { viscous: theta[1] });
    }
    if let Some(dry) = dry_friction_n.filter(|fc| *fc < 0.0) {
        warnings.push(RigidWarning::NegativeDryFriction { dry });
    }
    if relative_residual > RESIDUAL_LIMIT {
        warnings.push(RigidWarning::LargeResidual {
            relative: relative_residual,
        });
    }
    warnings
}

/// Fitted without `f0` (`columns`), the record refitted with it: a warning when it holds one
/// beyond its bound and [`CONSTANT_FORCE_SHARE`] of the peak force.
fn missing_constant_force(
    prepared: &Method<'_>,
    columns: Regressors,
    peaks: Option<Peaks>,
    record: &RigidRecord<'_>,
) -> Result<Option<RigidWarning>, IdentifyError> {
    let with = prepared.fit(Regressors {
        constant: true,
        ..columns
    })?;
    let j = columns.count();
    let force = with.theta[j];
    let peak = peaks.map_or_else(
        || record.f.iter().fold(0.0_f64, |m, f| m.max(f.abs())),
        |p| p.force,
    );
    Ok(bounds(&with, j + 1)[j]
        .half_width()
        .filter(|b| force.abs() > *b && force.abs() > CONSTANT_FORCE_SHARE * peak)
        .map(|bound| RigidWarning::MissingConstantForce { force, bound }))
}

/// A motion faster than a real axis's, a mass the record does not determine.
fn motion_checks(
    peaks: Option<Peaks>,
    units: AxisUnits,
    theta: &[f64],
    mass_bound: &RigidBound,
) -> Vec<RigidWarning> {
    let mut warnings = Vec::new();
    if let Some(peaks) = peaks {
        let (speed, acceleration) = plausible_limits(units);
        if peaks.speed > speed || peaks.acceleration > acceleration {
            warnings.push(RigidWarning::ImplausibleMotion {
                speed: peaks.speed,
                acceleration: peaks.acceleration,
            });
        }
    }
    if let Some(b) = mass_bound.half_width()
        && b > POOR_MASS_BOUND * theta[0].abs()
    {
        warnings.push(RigidWarning::PoorlyExcited {
            relative_bound: b / theta[0].abs().max(f64::MIN_POSITIVE),
        });
    }
    warnings
}

/// The cut-off given (checked to lie in `(0, fs/10]`) or chosen from `record`.
fn cutoff(given_hz: Option<f64>, record: &RigidRecord<'_>) -> Result<Cutoff, IdentifyError> {
    let highest_hz = 0.1 / record.dt;
    match given_hz {
        Some(hz) if hz.is_finite() && hz > 0.0 && hz <= highest_hz => Ok(Cutoff {
            hz,
            reason: CutoffReason::Given,
        }),
        Some(cutoff_hz) => Err(IdentifyError::Cutoff {
            cutoff_hz,
            highest_hz,
        }),
        None => Ok(cutoff_from_record(record.x, record.dt)),
    }
}

/// The solution of `prepared` with `columns`, its bounds and the columns it was made with: a
/// constant force the record does not show (its 95 % interval holds 0) is left out and the fit
/// made again without it, and said, since fitted it would take from `fc` the model's errors it
/// absorbs.
fn solve_significant(
    prepared: &Method<'_>,
    mut columns: Regressors,
) -> Result<(Solution, Vec<RigidBound>, Regressors, Option<Omitted>), IdentifyError> {
    let solution = prepared.fit(columns)?;
    let bound = bounds(&solution, columns.count());
    let j = 2 + usize::from(columns.dry);
    let Some(half) = columns
        .constant
        .then(|| bound[j].half_width())
        .flatten()
        .filter(|half| solution.theta[j].abs() <= *half)
    else {
        return Ok((solution, bound, columns, None));
    };
    let omitted = Omitted::NotSignificant {
        force: solution.theta[j],
        bound: half,
    };
    columns.constant = false;
    let solution = prepared.fit(columns)?;
    let bound = bounds(&solution, columns.count());
    Ok((solution, bound, columns, Some(omitted)))
}

/// Fits the rigid model `m·a + fv·v + fc·sgn(v) + f0 = F` to a record of time `t_s` \[s],
/// `position` (m, or rad for a rotary axis) and `force` (N, or N·m): see the module's notes and
/// [`RigidOptions`].
///
/// # Errors
/// [`IdentifyError`] when the record is malformed, an option out of its range, or the record
/// does not excite the parameters.
pub fn fit_rigid_model(
    t_s: &[f64],
    position: &[f64],
    force: &[f64],
    options: &RigidOptions,
) -> Result<RigidFit, IdentifyError> {
    if !(options.count.is_finite() && options.count >= 0.0) {
        return Err(IdentifyError::EncoderCount(options.count));
    }
    let record = RigidRecord::new(t_s, position, force)?;
    let cutoff = cutoff(options.cutoff_hz, &record)?;
    let band = record
        .even
        .then(|| BandLimited::new(&record, cutoff, options.count));
    let filterable = match &band {
        None => Err(MethodReason::Uneven),
        Some(b) if record.len() < 4 * b.low.settle + 40 => Err(MethodReason::TooShortForFilter),
        Some(b) => Ok(b),
    };
    let (method, method_reason) = choose(options.method, filterable)?;
    let prepared = match method {
        RigidMethod::InverseDynamics => {
            let Ok(b) = filterable else {
                return Err(IdentifyError::NotExcited);
            };
            Method::Inverse(inverse::Inverse::new(record, b))
        }
        RigidMethod::DoubleIntegration | RigidMethod::Auto => Method::Integrated(
            integrated::Integrated::new(record, band.as_ref(), options.count)?,
        ),
    };
    let (plus, minus) = prepared.each_way();
    // With `fc` fitted, `f0` needs motion both ways to be told from it.
    let separable =
        !options.dry_friction || (plus.min(minus) as f64) >= TWO_WAY_SHARE * (plus + minus) as f64;
    let columns = Regressors {
        dry: options.dry_friction,
        constant: options.constant_force && separable,
    };
    let (solution, bound, columns, significance) = solve_significant(&prepared, columns)?;
    let omitted = if options.constant_force && !separable {
        Some(Omitted::OneWay)
    } else {
        significance
    };
    let mut theta = solution.theta.clone();
    let reversed = theta[0] < 0.0 && bound[0].half_width().is_some_and(|b| -theta[0] > b);
    if reversed {
        for value in theta.iter_mut().take(2 + usize::from(columns.dry)) {
            *value = -*value;
        }
    }
    let dry_friction_n = columns.dry.then(|| theta[2]);
    let constant_force_n = columns
        .constant
        .then(|| theta[2 + usize::from(columns.dry)]);
    let peaks = band.as_ref().map(|b| b.peaks);
    let relative_residual = solution.relative_residual();

    let mut warnings =
        sign_and_residual_checks(&theta, dry_friction_n, reversed, relative_residual);
    if !options.constant_force && separable {
        warnings.extend(missing_constant_force(&prepared, columns, peaks, &record)?);
    }
    warnings.extend(motion_checks(peaks, options.units, &theta, &bound[0]));

    let residual_rms = solution.residual_rms();
    let samples_used = solution.measured.len();
    Ok(RigidFit {
        mass_kg: theta[0],
        viscous_friction_n_s_per_m: theta[1],
        dry_friction_n,
        constant_force_n,
        constant_force_omitted: omitted,
        bounds: RigidBounds {
            mass_kg: bound[0],
            viscous_friction_n_s_per_m: bound[1],
            dry_friction_n: columns.dry.then(|| bound[2]),
            constant_force_n: columns
                .constant
                .then(|| bound[2 + usize::from(columns.dry)]),
        },
        method,
        method_reason,
        cutoff: band.as_ref().map(|b| b.cutoff),
        decimation: match &prepared {
            Method::Inverse(p) => p.decimation,
            Method::Integrated(_) => 1,
        },
        position_reversed: reversed,
        warnings,
        sides: Sides {
            time_s: solution.time_s,
            measured: solution.measured,
            fitted: solution.fitted,
        },
        relative_residual,
        residual_rms,
        samples_used,
        peaks,
        units: options.units,
    })
}
