//! Numbers as tables and figures print them.

/// A number for a title: up to `digits` significant digits, trailing zeros
/// dropped ("0.5", not "0.5000"), never "-0".
pub fn short(value: f64, digits: usize) -> String {
    let s = sig(value, digits);
    if s.contains('.') && !s.contains('e') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A number with `digits` significant digits, never "-0".
pub fn sig(value: f64, digits: usize) -> String {
    if !value.is_finite() {
        return format!("{value}");
    }
    if value == 0.0 {
        return "0".into();
    }
    let magnitude = value.abs().log10().floor() as i32;
    let text = if !(-4..6).contains(&magnitude) {
        format!("{:.*e}", digits.saturating_sub(1), value)
    } else {
        let decimals = (digits as i32 - 1 - magnitude).max(0) as usize;
        format!("{value:.decimals$}")
    };
    // A value that rounds to zero prints as 0, not -0.000.
    if text.starts_with('-') && text[1..].chars().all(|c| c == '0' || c == '.') {
        text[1..].to_string()
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::sig;

    #[test]
    fn numbers_print_without_a_negative_zero() {
        assert_eq!(sig(-0.0000001, 3), "-1.00e-7");
        assert_eq!(sig(-0.0, 3), "0");
        assert_eq!(sig(0.023845, 4), "0.02385");
        assert_eq!(sig(-0.00004, 2), "-4.0e-5");
        assert_eq!(sig(123.456, 4), "123.5");
    }
}
