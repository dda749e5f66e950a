//! Query strings: `name=value` pairs, each name at most once except
//! `set=KEY=VALUE` and `range=KEY=LO:HI` (repeatable, in order). A name an
//! endpoint does not take is refused, so a typo (`kP=0.5`) never passes
//! silently.

use crate::error::ApiError;
use mrlc_core::preset::Setting;

/// The parsed query of one request.
#[derive(Debug, Clone, Default)]
pub struct Params {
    pairs: Vec<(String, String)>,
}

/// The parameters that may be given more than once.
const REPEATABLE: [&str; 2] = ["set", "range"];

/// Longest query accepted, bytes (a preset's worth of settings fits
/// many times over).
pub const MAX_QUERY_BYTES: usize = 16 * 1024;

impl Params {
    /// Parses `raw` (URL-encoded), accepting only the names in `allowed`
    /// (`set` and `range`, when `allowed` holds them, repeated).
    pub fn parse(raw: Option<&str>, allowed: &[&str]) -> Result<Params, ApiError> {
        let raw = raw.unwrap_or("");
        if raw.len() > MAX_QUERY_BYTES {
            return Err(ApiError::bad(
                "query",
                format!("{} bytes", raw.len()),
                format!("at most {MAX_QUERY_BYTES} bytes"),
            ));
        }
        let mut pairs: Vec<(String, String)> = Vec::new();
        for (name, value) in form_urlencoded::parse(raw.as_bytes()) {
            if !allowed.contains(&name.as_ref()) {
                return Err(ApiError::bad(
                    "query",
                    name.as_ref(),
                    format!("one of: {}", allowed.join(", ")),
                ));
            }
            if !REPEATABLE.contains(&name.as_ref()) && pairs.iter().any(|(n, _)| *n == name) {
                return Err(ApiError::bad(
                    name.as_ref(),
                    value.as_ref(),
                    "one value (the parameter is given twice)",
                ));
            }
            pairs.push((name.into_owned(), value.into_owned()));
        }
        Ok(Params { pairs })
    }

    /// The text of `name`, if given.
    pub fn text(&self, name: &str) -> Option<&str> {
        self.pairs
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// The number `name`, if given; text that is not a number is refused.
    pub fn number(&self, name: &str) -> Result<Option<f64>, ApiError> {
        self.text(name)
            .map(|text| {
                text.trim()
                    .parse::<f64>()
                    .map_err(|_| ApiError::bad(name, text, "a number"))
            })
            .transpose()
    }

    /// The number `name`, or `default`.
    pub fn number_or(&self, name: &str, default: f64) -> Result<f64, ApiError> {
        Ok(self.number(name)?.unwrap_or(default))
    }

    /// The whole number `name`, if given.
    pub fn count(&self, name: &str) -> Result<Option<u64>, ApiError> {
        self.text(name)
            .map(|text| {
                text.trim()
                    .parse::<u64>()
                    .map_err(|_| ApiError::bad(name, text, "a whole number ≥ 0"))
            })
            .transpose()
    }

    /// `true`/`false` (also `1`/`0`) of `name`, or `default`.
    pub fn flag(&self, name: &str, default: bool) -> Result<bool, ApiError> {
        match self.text(name) {
            None => Ok(default),
            Some("true" | "1") => Ok(true),
            Some("false" | "0") => Ok(false),
            Some(text) => Err(ApiError::bad(name, text, "true or false")),
        }
    }

    /// One of `choices` for `name`, or `default`.
    pub fn choice<'a>(
        &self,
        name: &str,
        choices: &[&'a str],
        default: &'a str,
    ) -> Result<&'a str, ApiError> {
        match self.text(name) {
            None => Ok(default),
            Some(text) => choices
                .iter()
                .find(|c| **c == text)
                .copied()
                .ok_or_else(|| ApiError::bad(name, text, format!("one of {}", choices.join(", ")))),
        }
    }

    /// `n` comma-separated numbers of `name`, if given.
    pub fn list(&self, name: &str, n: usize) -> Result<Option<Vec<f64>>, ApiError> {
        let Some(text) = self.text(name) else {
            return Ok(None);
        };
        let bad = || ApiError::bad(name, text, format!("{n} comma-separated numbers"));
        let values: Vec<f64> = text
            .split(',')
            .map(|p| p.trim().parse::<f64>().map_err(|_| bad()))
            .collect::<Result<_, _>>()?;
        if values.len() != n {
            return Err(bad());
        }
        Ok(Some(values))
    }

    /// Every value of `name`, in order (a repeatable parameter's).
    pub fn all<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a str> {
        self.pairs
            .iter()
            .filter(move |(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// The `set=KEY=VALUE` settings, in order.
    pub fn settings(&self) -> Result<Vec<Setting>, ApiError> {
        self.all("set")
            .map(|text| text.parse::<Setting>().map_err(ApiError::from))
            .collect()
    }
}
