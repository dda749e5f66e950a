//! The names a request accepts (its fields and their aliases, read from
//! the request's own `Deserialize`), so that a front end can refuse a name
//! no request has before reading any value, and suggest the one meant.

use serde::de::{self, Deserialize, Deserializer, Visitor};
use std::cell::RefCell;

/// Every name `T` (a struct) deserialises from: its fields and their
/// aliases, in declaration order.
///
/// ```
/// use mrlc_core::request::{names::accepted, OrbitRequest};
///
/// let names = accepted::<OrbitRequest>();
/// assert!(names.contains(&"rtol") && names.contains(&"warmup_x0"));
/// ```
pub fn accepted<'de, T: Deserialize<'de>>() -> Vec<&'static str> {
    let probe = Probe(RefCell::new(Vec::new()));
    // The probe answers every call with an error after noting the fields.
    let _ = T::deserialize(&probe);
    probe.0.into_inner()
}

/// A name no request field has, with the closest one (if any is close).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} `{name}`{}; accepted: {}", .suggestion.as_ref().map_or(String::new(), |s| format!(" (did you mean `{s}`?)")), .accepted.join(", "))]
pub struct UnknownName {
    /// What names are (`keyword`, `parameter`).
    pub what: &'static str,
    /// The name given.
    pub name: String,
    /// The closest accepted name, when one is close.
    pub suggestion: Option<String>,
    /// Every accepted name.
    pub accepted: Vec<String>,
}

/// Refuses the first of `given` that is not in `accepted`.
pub fn check<'a>(
    what: &'static str,
    given: impl IntoIterator<Item = &'a str>,
    accepted: &[&str],
) -> Result<(), UnknownName> {
    for name in given {
        if !accepted.contains(&name) {
            return Err(UnknownName {
                what,
                name: name.to_string(),
                suggestion: closest(name, accepted).map(str::to_string),
                accepted: accepted.iter().map(|s| s.to_string()).collect(),
            });
        }
    }
    Ok(())
}

/// The accepted name closest to `name` (Jaro–Winkler ≥ 0.8), if any.
fn closest<'a>(name: &str, accepted: &[&'a str]) -> Option<&'a str> {
    let lower = name.to_lowercase();
    accepted
        .iter()
        .map(|a| (strsim::jaro_winkler(&lower, a), *a))
        .filter(|(score, _)| *score >= 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, a)| a)
}

struct Probe(RefCell<Vec<&'static str>>);

impl<'de> Deserializer<'de> for &Probe {
    type Error = de::value::Error;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
        Err(de::Error::custom("not a struct"))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Self::Error> {
        self.0.borrow_mut().extend_from_slice(fields);
        Err(de::Error::custom("probed"))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf option unit unit_struct newtype_struct seq tuple
        tuple_struct map enum identifier ignored_any
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::request::SimulateRequest;

    #[test]
    fn a_misspelt_name_is_refused_with_the_one_meant() {
        let names = accepted::<SimulateRequest>();
        assert!(names.contains(&"t_end") && names.contains(&"t_end_s"));
        let e = check("keyword", ["kp", "t_ned"], &names).unwrap_err();
        assert_eq!(e.name, "t_ned");
        assert_eq!(e.suggestion.as_deref(), Some("t_end"));
        assert!(e.to_string().contains("did you mean `t_end`?"), "{e}");
        let e = check("keyword", ["zzz"], &names).unwrap_err();
        assert_eq!(e.suggestion, None);
        assert!(check("keyword", ["kp", "x0", "rtol"], &names).is_ok());
    }
}
