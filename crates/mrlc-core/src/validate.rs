//! The one validation vocabulary of the library: a value, the field it came
//! from and the range it must lie in. Every options struct, preset and
//! measured input is checked with these helpers, so every refusal reads the
//! same way (`field = value is out of range: allowed …`) and a front end
//! never needs to re-check what the library checks.

/// A value outside its allowed range. NaN is never in range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {} is out of range: allowed {allowed}", number(*value))]
pub struct OutOfRange {
    /// The field, as a user names it (a preset key such as
    /// `magnetic.lambda1_per_s`, or an option such as `rtol`).
    pub field: String,
    /// The value given.
    pub value: f64,
    /// The allowed range in words, with its unit (`> 0 s and finite`).
    pub allowed: String,
}

/// A number as messages print it: plain digits in [1e-4, 1e15), otherwise
/// the shortest exponent form (1.35e154, not 155 digits); both read back
/// exactly.
pub fn number(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-4..1e15).contains(&magnitude) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// `Ok(value)` when `ok` holds and `value` is not NaN, else the refusal.
pub fn check(
    field: &str,
    value: f64,
    ok: bool,
    allowed: impl Into<String>,
) -> Result<f64, OutOfRange> {
    if ok && !value.is_nan() {
        Ok(value)
    } else {
        Err(OutOfRange {
            field: field.to_string(),
            value,
            allowed: allowed.into(),
        })
    }
}

/// `value` > 0 and finite; `unit` is printed after the bound (may be "").
///
/// ```
/// use mrlc_core::validate::positive;
///
/// assert_eq!(positive("inertia_kg_m2", 0.1337, "kg·m²"), Ok(0.1337));
/// assert!(positive("inertia_kg_m2", 0.0, "kg·m²").is_err());
/// assert!(positive("inertia_kg_m2", f64::NAN, "kg·m²").is_err());
/// let err = positive("end_s", -1.0, "s").unwrap_err();
/// assert_eq!(err.field, "end_s");
/// ```
pub fn positive(field: &str, value: f64, unit: &str) -> Result<f64, OutOfRange> {
    check(
        field,
        value,
        value > 0.0 && value.is_finite(),
        with_unit("> 0", unit, " and finite"),
    )
}

/// `value` ≥ 0 and finite.
pub fn non_negative(field: &str, value: f64, unit: &str) -> Result<f64, OutOfRange> {
    check(
        field,
        value,
        value >= 0.0 && value.is_finite(),
        with_unit(">= 0", unit, " and finite"),
    )
}

/// `value` finite.
pub fn finite(field: &str, value: f64) -> Result<f64, OutOfRange> {
    check(field, value, value.is_finite(), "finite")
}

/// 0 < `value` < 1 (a relative tolerance, a fraction).
pub fn open_unit(field: &str, value: f64) -> Result<f64, OutOfRange> {
    check(field, value, value > 0.0 && value < 1.0, "in (0, 1)")
}

/// `low` ≤ `value` ≤ `high`.
pub fn within(field: &str, value: f64, low: f64, high: f64, unit: &str) -> Result<f64, OutOfRange> {
    check(
        field,
        value,
        (low..=high).contains(&value),
        with_unit(&format!("{low}..={high}"), unit, ""),
    )
}

/// `value` ≤ `max` (a physical bound far beyond any actuator, below where
/// floating point breaks: products of such values stay finite and terms
/// that should cancel do not lose every digit).
pub fn at_most(field: &str, value: f64, max: f64, unit: &str) -> Result<f64, OutOfRange> {
    check(
        field,
        value,
        value <= max,
        with_unit(
            &format!("<= {max:e}"),
            unit,
            " (a physical bound; beyond it floating point breaks)",
        ),
    )
}

/// A count: `value` ≥ `min`.
pub fn at_least(field: &str, value: usize, min: usize) -> Result<usize, OutOfRange> {
    check(field, value as f64, value >= min, format!(">= {min}")).map(|_| value)
}

fn with_unit(bound: &str, unit: &str, tail: &str) -> String {
    if unit.is_empty() {
        format!("{bound}{tail}")
    } else {
        format!("{bound} {unit}{tail}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_name_field_value_and_range() {
        let e = positive("clutch.gap_m", -1.0, "m").unwrap_err();
        assert_eq!(
            e.to_string(),
            "clutch.gap_m = -1 is out of range: allowed > 0 m and finite"
        );
        assert!(non_negative("kd", f64::NAN, "A·s/rad").is_err());
        assert!(positive("x", f64::INFINITY, "").is_err());
        assert_eq!(open_unit("rtol", 1e-8), Ok(1e-8));
        assert!(open_unit("rtol", 1.0).is_err());
        assert!(within("nodes", 201.0, 1.0, 200.0, "").is_err());
        assert_eq!(at_least("count", 2, 2), Ok(2));
        assert_eq!(
            at_most("kp", 1.35e154, 1e6, "A/rad").unwrap_err().to_string(),
            "kp = 1.35e154 is out of range: allowed <= 1e6 A/rad (a physical bound; beyond it floating point breaks)"
        );
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(-1e-9), "-1e-9");
        assert_eq!(
            at_least("count", 1, 2).unwrap_err().to_string(),
            "count = 1 is out of range: allowed >= 2"
        );
    }
}
