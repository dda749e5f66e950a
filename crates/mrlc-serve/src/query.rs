//! Query strings: the preset choice (`preset`, repeated `set=KEY=VALUE`)
//! and the endpoint's request (`mrlc_core::request`), both deserialised by
//! serde from the same query (`serde_html_form`, which reads repeated
//! names as a list). A name neither takes is refused before any value is
//! read, so a typo (`kP=0.5`) never passes silently; a value the request
//! cannot read is refused naming its parameter.

use crate::error::ApiError;
use mrlc_core::request::names::{accepted, check};
use mrlc_core::request::PresetChoice;
use serde::de::DeserializeOwned;

/// Longest query accepted, bytes (a preset's worth of settings fits
/// many times over).
pub const MAX_QUERY_BYTES: usize = 16 * 1024;

/// A parsed query: the preset choice, the request and the server's own
/// parameters (`format`).
#[derive(Debug, Clone)]
pub struct Query<R> {
    /// `preset=` and the `set=` settings, in order.
    pub choice: PresetChoice,
    /// The endpoint's request.
    pub request: R,
    own: Vec<(String, String)>,
}

impl<R: DeserializeOwned> Query<R> {
    /// Parses `raw` (URL-encoded): the names of [`PresetChoice`], of `R`
    /// (its fields and their aliases) and `own`, the server's own.
    pub fn parse(raw: Option<&str>, own: &[&str]) -> Result<Query<R>, ApiError> {
        let raw = raw.unwrap_or("");
        if raw.len() > MAX_QUERY_BYTES {
            return Err(ApiError::bad(
                "query",
                format!("{} bytes", raw.len()),
                format!("at most {MAX_QUERY_BYTES} bytes"),
            ));
        }
        let pairs: Vec<(String, String)> = form_urlencoded::parse(raw.as_bytes())
            .into_owned()
            .collect();
        let choice_names = accepted::<PresetChoice>();
        let request_names = accepted::<R>();
        let names: Vec<&str> = choice_names
            .iter()
            .chain(&request_names)
            .chain(own)
            .copied()
            .collect();
        check("parameter", pairs.iter().map(|(n, _)| n.as_str()), &names).map_err(|e| {
            ApiError {
                message: e.to_string(),
                ..ApiError::bad(
                    "query",
                    e.name.as_str(),
                    format!("one of: {}", names.join(", ")),
                )
            }
        })?;
        let part = |keep: &dyn Fn(&str) -> bool| -> Vec<(String, String)> {
            pairs.iter().filter(|(n, _)| keep(n)).cloned().collect()
        };
        let choice = deserialize(&part(&|n| choice_names.contains(&n)))?;
        let request = deserialize(&part(&|n| request_names.contains(&n)))?;
        Ok(Query {
            choice,
            request,
            own: part(&|n| own.contains(&n)),
        })
    }
}

impl<R> Query<R> {
    /// One of `choices` for the server's own parameter `name` (the first
    /// is the default).
    pub fn own_choice<'a>(&self, name: &str, choices: &[&'a str]) -> Result<&'a str, ApiError> {
        let given: Vec<&str> = self
            .own
            .iter()
            .filter(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
            .collect();
        match given.as_slice() {
            [] => Ok(choices[0]),
            [text] => choices.iter().find(|c| *c == text).copied().ok_or_else(|| {
                ApiError::bad(name, *text, format!("one of {}", choices.join(", ")))
            }),
            [_, second, ..] => Err(twice(name, second)),
        }
    }
}

/// `T` from `pairs`, a refusal naming the parameter it could not read.
fn deserialize<T: DeserializeOwned>(pairs: &[(String, String)]) -> Result<T, ApiError> {
    let text = form_urlencoded::Serializer::new(String::new())
        .extend_pairs(pairs)
        .finish();
    let deserializer = serde_html_form::Deserializer::from_bytes(text.as_bytes());
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let field = e.path().to_string();
        let given: Vec<&str> = pairs
            .iter()
            .filter(|(n, _)| *n == field)
            .map(|(_, v)| v.as_str())
            .collect();
        match given.as_slice() {
            [_, second, ..] => twice(&field, second),
            [value] => ApiError::bad(&field, *value, e.inner().to_string()),
            [] => ApiError::other(axum::http::StatusCode::BAD_REQUEST, e.to_string()),
        }
    })
}

fn twice(name: &str, value: &str) -> ApiError {
    ApiError::bad(name, value, "one value (the parameter is given twice)")
}
