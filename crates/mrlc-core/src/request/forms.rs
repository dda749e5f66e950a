//! The shapes a request's values arrive in. A query string has only text
//! (`x0=0.5,0,0,0`, `range=KEY=LO:HI` repeated), Python has tuples, lists
//! and dicts, JSON has arrays and objects: each value here reads every one
//! of them, and writes the structured form. Only the shape is read here;
//! what a text or a tuple means (a key, a range, an axis) is parsed by the
//! library's own parsers when the request is converted, so that a bad
//! value is refused with the library's typed error.

use crate::model::State;
use serde::de::{self, DeserializeOwned, Deserializer, IntoDeserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::fmt;

/// `n` numbers from `a,b,…` text or a sequence of numbers.
fn numbers<'de, D: Deserializer<'de>>(
    d: D,
    n: usize,
    what: &'static str,
) -> Result<Vec<f64>, D::Error> {
    struct Numbers(usize, &'static str);
    impl<'de> Visitor<'de> for Numbers {
        type Value = Vec<f64>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            write!(
                f,
                "{} numbers ({}), as a sequence or comma-separated",
                self.0, self.1
            )
        }
        fn visit_str<E: de::Error>(self, text: &str) -> Result<Vec<f64>, E> {
            let values: Vec<f64> = text
                .split(',')
                .map(|p| p.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    E::custom(format!(
                        "`{text}` is not {} comma-separated numbers ({})",
                        self.0, self.1
                    ))
                })?;
            if values.len() != self.0 {
                return Err(E::custom(format!(
                    "`{text}` is not {} comma-separated numbers ({}): it has {}",
                    self.0,
                    self.1,
                    values.len()
                )));
            }
            Ok(values)
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f64>, A::Error> {
            let mut values = Vec::with_capacity(self.0);
            while let Some(v) = seq.next_element::<f64>()? {
                values.push(v);
            }
            if values.len() != self.0 {
                return Err(de::Error::custom(format!(
                    "expected a sequence of length {} ({}), got {}",
                    self.0,
                    self.1,
                    values.len()
                )));
            }
            Ok(values)
        }
    }
    d.deserialize_any(Numbers(n, what))
}

/// A state θ, θ̇, H1, H2 (rad, rad/s, A/m, A/m) from `0.5,0,0,0` text or
/// a sequence of four numbers.
pub fn state<'de, D: Deserializer<'de>>(d: D) -> Result<State, D::Error> {
    let v = numbers(d, 4, "θ rad, θ̇ rad/s, H1 A/m, H2 A/m")?;
    Ok([v[0], v[1], v[2], v[3]])
}

/// The text of a state as the CLI's flags take it (`0.5,0,0,0`).
pub fn state_text(x: &State) -> String {
    x.map(|v| v.to_string()).join(",")
}

/// An optional value of a fixed count of numbers ([`Numbered`]: a
/// current pulse) from null, `a,b,…` text, a sequence, or its
/// structured form (a map).
pub fn optional_numbers<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: Deserializer<'de>,
    T: Numbered + DeserializeOwned,
{
    Option::<Shaped<T>>::deserialize(d).map(|o| o.map(|s| s.0))
}

/// A value made of a fixed count of numbers.
pub trait Numbered: Sized {
    /// How many.
    const COUNT: usize;
    /// What they are, with units (for messages).
    const WHAT: &'static str;
    /// The value of the numbers.
    fn from_numbers(v: &[f64]) -> Self;
}

impl Numbered for crate::model::excitation::CurrentPulse {
    const COUNT: usize = 3;
    const WHAT: &'static str = "start s, end s, current A";
    fn from_numbers(v: &[f64]) -> Self {
        Self {
            start_s: v[0],
            end_s: v[1],
            current_a: v[2],
        }
    }
}

struct Shaped<T>(T);

impl<'de, T: Numbered + DeserializeOwned> Deserialize<'de> for Shaped<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Numbered + DeserializeOwned> Visitor<'de> for V<T> {
            type Value = T;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "{} numbers ({})", T::COUNT, T::WHAT)
            }
            fn visit_str<E: de::Error>(self, text: &str) -> Result<T, E> {
                let v = numbers(text.into_deserializer(), T::COUNT, T::WHAT)?;
                Ok(T::from_numbers(&v))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<T, A::Error> {
                let v = numbers(
                    de::value::SeqAccessDeserializer::new(seq),
                    T::COUNT,
                    T::WHAT,
                )?;
                Ok(T::from_numbers(&v))
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
                T::deserialize(de::value::MapAccessDeserializer::new(map))
            }
        }
        d.deserialize_any(V(std::marker::PhantomData)).map(Shaped)
    }
}

/// A library enum by one of `names`, its serialised names, also with
/// hyphens for underscores (`clutch-law`, as the CLI spells it).
pub fn named<'de, D, T>(d: D, names: &[&str]) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: DeserializeOwned,
{
    let text = String::deserialize(d)?;
    let snake = text.replace('-', "_");
    let refuse = || {
        let kebab: Vec<String> = names.iter().map(|n| n.replace('_', "-")).collect();
        let mut allowed = names.join(", ");
        if kebab.iter().zip(names).any(|(k, n)| k != n) {
            allowed += &format!(" (or {})", kebab.join(", "));
        }
        de::Error::custom(format!("`{text}` is not one of {allowed}"))
    };
    if !names.contains(&snake.as_str()) {
        return Err(refuse());
    }
    T::deserialize(de::value::StrDeserializer::<de::value::Error>::new(&snake))
        .map_err(|_| refuse())
}

/// An uncertain range as given: `KEY=LO:HI` text or (key, lo, hi).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum RangeSpec {
    /// `KEY=LO:HI`.
    Text(String),
    /// (key, low, high), in the key's unit.
    Parts(String, f64, f64),
}

/// The ranges of a request from one `KEY=LO:HI` text, a sequence of texts
/// or (key, lo, hi), or a map `{key: (lo, hi)}`.
pub fn ranges<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<RangeSpec>, D::Error> {
    struct V;
    impl<'de> Visitor<'de> for V {
        type Value = Vec<RangeSpec>;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("ranges: \"KEY=LO:HI\", (key, lo, hi), or {key: (lo, hi)}")
        }
        fn visit_str<E: de::Error>(self, text: &str) -> Result<Self::Value, E> {
            Ok(vec![RangeSpec::Text(text.to_string())])
        }
        fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(Vec::new())
        }
        fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(Vec::new())
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
            let mut out = Vec::new();
            while let Some(r) = seq.next_element::<RangeSpec>()? {
                out.push(r);
            }
            Ok(out)
        }
        fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
            let mut out = Vec::new();
            while let Some((key, (low, high))) = map.next_entry::<String, (f64, f64)>()? {
                out.push(RangeSpec::Parts(key, low, high));
            }
            Ok(out)
        }
    }
    d.deserialize_any(V)
}

/// A map axis as given: `NAME=START:STOP:COUNT` or (name, start, stop, count).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum AxisSpec {
    /// `NAME=START:STOP:COUNT`.
    Text(String),
    /// (name, start, stop, count).
    Parts(String, f64, f64, u64),
}

impl AxisSpec {
    /// The text the library's axis parser reads.
    pub fn text(&self) -> String {
        match self {
            AxisSpec::Text(t) => t.clone(),
            AxisSpec::Parts(name, start, stop, count) => format!("{name}={start}:{stop}:{count}"),
        }
    }
}

/// The next element of a sequence of parts (`None`: no more).
type NextPart<'a> = &'a mut dyn FnMut() -> Option<Result<PartValue, String>>;
/// Reads a value from its parts.
type FromParts<T> = fn(NextPart<'_>) -> Result<T, String>;

/// Text, or a sequence read by `parts`: a range or an axis as given.
fn text_or_parts<'de, D, T>(
    d: D,
    expecting: &'static str,
    text: fn(String) -> T,
    parts: FromParts<T>,
) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
{
    struct V<T> {
        expecting: &'static str,
        text: fn(String) -> T,
        parts: FromParts<T>,
    }
    impl<'de, T> Visitor<'de> for V<T> {
        type Value = T;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str(self.expecting)
        }
        fn visit_str<E: de::Error>(self, v: &str) -> Result<T, E> {
            Ok((self.text)(v.to_string()))
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<T, A::Error> {
            let mut next = || {
                seq.next_element::<PartValue>()
                    .map_err(|e| e.to_string())
                    .transpose()
            };
            (self.parts)(&mut next).map_err(de::Error::custom)
        }
    }
    d.deserialize_any(V {
        expecting,
        text,
        parts,
    })
}

/// One element of a range's or an axis' parts: a name or a number.
#[derive(Deserialize)]
#[serde(untagged)]
enum PartValue {
    Name(String),
    Number(f64),
}

impl PartValue {
    fn name(self) -> Result<String, String> {
        match self {
            PartValue::Name(n) => Ok(n),
            PartValue::Number(v) => Err(format!("expected a key, got the number {v}")),
        }
    }

    fn number(self) -> Result<f64, String> {
        match self {
            PartValue::Number(v) => Ok(v),
            PartValue::Name(n) => Err(format!("expected a number, got `{n}`")),
        }
    }
}

/// The next part, or a message naming what is missing.
fn part(next: NextPart<'_>, what: &str) -> Result<PartValue, String> {
    next().unwrap_or_else(|| Err(format!("missing {what}")))
}

impl<'de> Deserialize<'de> for RangeSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        text_or_parts(
            d,
            "a range: \"KEY=LO:HI\" or (key, lo, hi)",
            RangeSpec::Text,
            |next| {
                let key = part(next, "the key")?.name()?;
                let low = part(next, "LO")?.number()?;
                let high = part(next, "HI")?.number()?;
                match next() {
                    None => Ok(RangeSpec::Parts(key, low, high)),
                    Some(_) => Err("a range is (key, lo, hi): three parts".into()),
                }
            },
        )
    }
}

impl<'de> Deserialize<'de> for AxisSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        text_or_parts(
            d,
            "an axis: \"NAME=START:STOP:COUNT\" or (name, start, stop, count)",
            AxisSpec::Text,
            |next| {
                let name = part(next, "the name")?.name()?;
                let start = part(next, "START")?.number()?;
                let stop = part(next, "STOP")?.number()?;
                let count = part(next, "COUNT")?.number()?;
                if count < 0.0 || count.fract() != 0.0 || count > u64::MAX as f64 {
                    return Err(format!("COUNT must be a whole number ≥ 0, got {count}"));
                }
                match next() {
                    None => Ok(AxisSpec::Parts(name, start, stop, count as u64)),
                    Some(_) => Err("an axis is (name, start, stop, count): four parts".into()),
                }
            },
        )
    }
}
