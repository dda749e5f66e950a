//! A reference as a front end names it (docs/references.md): in text,
//! `step:T_S,RAD`, `ramp:RATE_RAD_S,T0_S,T1_S`,
//! `sine:OFFSET_RAD,AMPLITUDE_RAD,FREQUENCY_HZ[,PHASE_RAD]` or
//! `table:FILE.csv[,linear|cubic]` (plain `T_S,RAD` is a step, as `--step`
//! takes it); structured, the library's [`Reference`] (`{"sine":
//! {"offset_rad": …}}`, `{"table": {"time_s": […], "position_rad": […]}}`),
//! or a step's two numbers. A table's file is read by the front end
//! ([`ReferenceText::read`]): the library reads no files.

use crate::model::reference::{Ramp, Reference, ReferenceStep, Sine};
use crate::model::reference_table::{Interpolation, ReferenceTable, TableError};
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use std::str::FromStr;

/// The text forms, for messages and help.
pub const REFERENCE_FORMS: &str = "step:T_S,RAD, ramp:RATE_RAD_S,T0_S,T1_S, \
     sine:OFFSET_RAD,AMPLITUDE_RAD,FREQUENCY_HZ[,PHASE_RAD] or table:FILE.csv[,linear|cubic]";

/// Why a reference's text or table was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    /// The text is not one of the forms.
    #[error("reference `{text}`: {reason} (the forms: {REFERENCE_FORMS})")]
    Syntax {
        /// The text given.
        text: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The table's file could not be read.
    #[error("cannot read the reference table {path}: {reason}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// The table's contents were refused.
    #[error("reference table {path}: {refusal}")]
    Table {
        /// The file.
        path: String,
        /// The row refused and why (not the error's source: the message
        /// carries it).
        refusal: TableError,
    },
}

/// A reference's text, parsed: the reference itself, or a table still to
/// be read from its file.
#[derive(Debug, Clone, PartialEq)]
pub enum ReferenceText {
    /// A step, ramp or sine, complete.
    Reference(Reference),
    /// `table:FILE[,linear|cubic]`.
    TableFile {
        /// The CSV file, as given.
        path: String,
        /// How it is interpolated.
        interpolation: Interpolation,
    },
}

impl FromStr for ReferenceText {
    type Err = ReferenceError;

    fn from_str(text: &str) -> Result<Self, ReferenceError> {
        let syntax = |reason: String| ReferenceError::Syntax {
            text: text.to_string(),
            reason,
        };
        let (kind, rest) = match text.split_once(':') {
            Some((kind, rest)) => (kind.trim(), rest),
            None => ("step", text),
        };
        if kind == "table" {
            return table_file(rest).map_err(syntax);
        }
        let names: &[&str] = match kind {
            "step" => &["T_S", "RAD"],
            "ramp" => &["RATE_RAD_S", "T0_S", "T1_S"],
            "sine" => &["OFFSET_RAD", "AMPLITUDE_RAD", "FREQUENCY_HZ", "PHASE_RAD"],
            other => return Err(syntax(format!("`{other}` is not a kind of reference"))),
        };
        let v = numbers(kind, rest, names).map_err(syntax)?;
        Ok(ReferenceText::Reference(match kind {
            "step" => Reference::Step(ReferenceStep {
                time_s: v[0],
                position_rad: v[1],
            }),
            "ramp" => Reference::Ramp(Ramp {
                rate_rad_s: v[0],
                start_s: v[1],
                end_s: v[2],
            }),
            _ => Reference::Sine(Sine {
                offset_rad: v[0],
                amplitude_rad: v[1],
                frequency_hz: v[2],
                phase_rad: v.get(3).copied().unwrap_or(0.0),
            }),
        }))
    }
}

impl ReferenceText {
    /// The reference, a table's file read by `read` (path → its text, or
    /// why it cannot be read).
    pub fn read(
        self,
        read: impl FnOnce(&str) -> Result<String, String>,
    ) -> Result<Reference, ReferenceError> {
        match self {
            ReferenceText::Reference(reference) => Ok(reference),
            ReferenceText::TableFile {
                path,
                interpolation,
            } => {
                let text = read(&path).map_err(|reason| ReferenceError::Read {
                    path: path.clone(),
                    reason,
                })?;
                ReferenceTable::from_csv(&text, interpolation)
                    .map(Reference::Table)
                    .map_err(|refusal| ReferenceError::Table { path, refusal })
            }
        }
    }
}

/// `FILE[,linear|cubic]`.
fn table_file(rest: &str) -> Result<ReferenceText, String> {
    let (path, interpolation) = match rest.rsplit_once(',') {
        Some((path, "cubic")) => (path, Interpolation::Cubic),
        Some((path, "linear")) => (path, Interpolation::Linear),
        _ => (rest, Interpolation::Linear),
    };
    let path = path.trim();
    if path.is_empty() {
        return Err("table: needs the CSV file's path".into());
    }
    Ok(ReferenceText::TableFile {
        path: path.to_string(),
        interpolation,
    })
}

/// The numbers of `KIND:a,b,…`, as many as `names` (a sine's phase
/// optional).
fn numbers(kind: &str, text: &str, names: &[&str]) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let optional = usize::from(kind == "sine");
    if parts.len() > names.len() || parts.len() + optional < names.len() {
        let (required, rest) = names.split_at(names.len() - optional);
        let optional = rest.iter().map(|n| format!("[,{n}]")).collect::<String>();
        return Err(format!(
            "{kind} takes {}{optional}, got {} value(s)",
            required.join(","),
            parts.len()
        ));
    }
    parts
        .iter()
        .zip(names)
        .map(|(part, name)| {
            part.parse::<f64>()
                .map_err(|_| format!("{kind} {name} `{part}` is not a number"))
        })
        .collect()
}

/// An optional reference from null, its text (not a table's file), a
/// step's two numbers, or its structured form (see the module docs).
pub fn optional_reference<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Reference>, D::Error> {
    Option::<Shaped>::deserialize(d).map(|o| o.map(|s| s.0))
}

struct Shaped(Reference);

impl<'de> Deserialize<'de> for Shaped {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Reference;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(
                    f,
                    "a reference: {REFERENCE_FORMS}, a step's (time s, θ_ref rad), or {{kind: {{…}}}}"
                )
            }
            fn visit_str<E: de::Error>(self, text: &str) -> Result<Reference, E> {
                match text.parse::<ReferenceText>().map_err(E::custom)? {
                    ReferenceText::Reference(reference) => Ok(reference),
                    ReferenceText::TableFile { path, .. } => Err(E::custom(format!(
                        "reference `{text}`: the table's file {path} is read by the front end \
                         (`mrlc simulate --reference table:FILE`, Python's reference=\"table:FILE\"); \
                         here give its columns: {{\"table\": {{\"time_s\": […], \"position_rad\": […]}}}}"
                    ))),
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Reference, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    v.push(x);
                }
                match v[..] {
                    [time_s, position_rad] => Ok(Reference::Step(ReferenceStep {
                        time_s,
                        position_rad,
                    })),
                    _ => Err(de::Error::custom(format!(
                        "a sequence is a step's (time s, θ_ref rad): expected 2 numbers, got {}",
                        v.len()
                    ))),
                }
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<Reference, A::Error> {
                MapForm::deserialize(de::value::MapAccessDeserializer::new(map))?
                    .reference()
                    .map_err(de::Error::custom)
            }
        }
        d.deserialize_any(V).map(Shaped)
    }
}

/// A reference's structured form: one kind (`{"ramp": {…}}`), or a step's
/// own two fields (`{"time_s": 1, "position_rad": 0.3}`, the form `step`
/// always had).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MapForm {
    time_s: Option<f64>,
    position_rad: Option<f64>,
    step: Option<ReferenceStep>,
    ramp: Option<Ramp>,
    sine: Option<Sine>,
    table: Option<ReferenceTable>,
}

impl MapForm {
    fn reference(self) -> Result<Reference, String> {
        let mut kinds = [
            self.step.map(Reference::Step),
            self.ramp.map(Reference::Ramp),
            self.sine.map(Reference::Sine),
            self.table.map(Reference::Table),
        ]
        .into_iter()
        .flatten();
        match (kinds.next(), kinds.next(), self.time_s, self.position_rad) {
            (Some(reference), None, None, None) => Ok(reference),
            (None, None, Some(time_s), Some(position_rad)) => Ok(Reference::Step(ReferenceStep {
                time_s,
                position_rad,
            })),
            _ => Err(
                "a reference is one of {\"step\": …}, {\"ramp\": …}, {\"sine\": …}, \
                 {\"table\": …}, or a step's {\"time_s\": …, \"position_rad\": …}"
                    .into(),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parsed(text: &str) -> Result<ReferenceText, String> {
        text.parse::<ReferenceText>().map_err(|e| e.to_string())
    }

    #[test]
    fn the_text_forms() {
        assert_eq!(
            parsed("ramp:0.1,2,12"),
            Ok(ReferenceText::Reference(Reference::Ramp(Ramp {
                rate_rad_s: 0.1,
                start_s: 2.0,
                end_s: 12.0
            })))
        );
        let sine = |phase_rad| {
            Ok(ReferenceText::Reference(Reference::Sine(Sine {
                offset_rad: 0.0,
                amplitude_rad: 0.2,
                frequency_hz: 0.05,
                phase_rad,
            })))
        };
        assert_eq!(parsed("sine:0,0.2,0.05"), sine(0.0));
        assert_eq!(parsed("sine: 0, 0.2, 0.05, 1.5"), sine(1.5));
        let step = Ok(ReferenceText::Reference(Reference::Step(ReferenceStep {
            time_s: 1.0,
            position_rad: 0.3,
        })));
        assert_eq!(parsed("1,0.3"), step);
        assert_eq!(parsed("step:1,0.3"), step);
        assert_eq!(
            parsed("table:runs/ref,1.csv,cubic"),
            Ok(ReferenceText::TableFile {
                path: "runs/ref,1.csv".into(),
                interpolation: Interpolation::Cubic
            })
        );
        assert_eq!(
            parsed("table:ref.csv"),
            Ok(ReferenceText::TableFile {
                path: "ref.csv".into(),
                interpolation: Interpolation::Linear
            })
        );
        let e = parsed("ramp:0.1,x,3").unwrap_err();
        assert!(
            e.starts_with("reference `ramp:0.1,x,3`: ramp T0_S `x` is not a number"),
            "{e}"
        );
        let e = parsed("sine:0,1").unwrap_err();
        assert!(
            e.contains("sine takes OFFSET_RAD,AMPLITUDE_RAD,FREQUENCY_HZ[,PHASE_RAD], got 2"),
            "{e}"
        );
        assert!(parsed("square:1,2")
            .unwrap_err()
            .contains("`square` is not a kind"));
        assert!(parsed("table:")
            .unwrap_err()
            .contains("needs the CSV file's path"));
    }

    #[test]
    fn a_tables_file_is_read_by_the_callers_reader_and_refused_by_its_line() {
        let text = "table:ref.csv,cubic".parse::<ReferenceText>().unwrap();
        let read = |path: &str| {
            assert_eq!(path, "ref.csv");
            Ok("time_s,position_rad\n0,0\n1,1\n2,1\n".to_string())
        };
        let Reference::Table(t) = text.clone().read(read).unwrap() else {
            panic!("a table")
        };
        assert_eq!((t.len(), t.interpolation()), (3, Interpolation::Cubic));
        let e = text
            .clone()
            .read(|_| Ok("time_s,position_rad\n0,0\n0,1\n".into()))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "reference table ref.csv: line 3: time_s = 0 is not after the previous row's 0: times must increase"
        );
        let e = text.read(|_| Err("No such file".into())).unwrap_err();
        assert_eq!(
            e.to_string(),
            "cannot read the reference table ref.csv: No such file"
        );
    }

    #[test]
    fn the_shapes_a_request_takes() {
        #[derive(Deserialize, Debug)]
        struct R {
            #[serde(deserialize_with = "optional_reference", default)]
            reference: Option<Reference>,
        }
        let of = |v: serde_json::Value| {
            serde_json::from_value::<R>(serde_json::json!({ "reference": v }))
                .map(|r| r.reference)
                .map_err(|e| e.to_string())
        };
        let step = Some(Reference::Step(ReferenceStep {
            time_s: 1.0,
            position_rad: 0.3,
        }));
        assert_eq!(of(serde_json::json!("1,0.3")), Ok(step.clone()));
        assert_eq!(of(serde_json::json!([1, 0.3])), Ok(step.clone()));
        assert_eq!(
            of(serde_json::json!({"time_s": 1, "position_rad": 0.3})),
            Ok(step.clone())
        );
        assert_eq!(
            of(serde_json::json!({"step": {"time_s": 1, "position_rad": 0.3}})),
            Ok(step)
        );
        assert_eq!(of(serde_json::Value::Null), Ok(None));
        let table = of(serde_json::json!({"table": {"time_s": [0, 1], "position_rad": [0, 2]}}))
            .unwrap()
            .unwrap();
        assert_eq!(table.at(0.5).position_rad, 1.0);
        // The serialised form reads back.
        let text = serde_json::to_value(&table).unwrap();
        assert_eq!(of(text), Ok(Some(table)));
        let e = of(serde_json::json!("table:ref.csv")).unwrap_err();
        assert!(e.contains("is read by the front end"), "{e}");
        let e = of(serde_json::json!({"table": {"time_s": [0, 0], "position_rad": [0, 2]}}))
            .unwrap_err();
        assert!(e.contains("row 1: time_s = 0 is not after"), "{e}");
        let e = of(
            serde_json::json!({"ramp": {"rate_rad_s": 1, "start_s": 0, "end_s": 1},
                                       "time_s": 1}),
        )
        .unwrap_err();
        assert!(e.contains("a reference is one of"), "{e}");
    }
}
