//! One claim of the paper, checked: what the paper states, where, and how
//! it fares with this model.

use serde::Serialize;

/// How a claim of the paper fares with this model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The claim holds, with the paper's value where it states one.
    Holds,
    /// The claim holds, but with a value other than the paper's.
    HoldsWithADifferentValue,
    /// The claim does not hold.
    DoesNotHold,
}

impl Verdict {
    /// The verdict in words, as the report prints it.
    pub fn as_str(&self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::HoldsWithADifferentValue => "holds with a different value",
            Verdict::DoesNotHold => "does not hold",
        }
    }

    /// [`Verdict::Holds`] if `holds`, else [`Verdict::DoesNotHold`].
    pub fn of(holds: bool) -> Verdict {
        if holds {
            Verdict::Holds
        } else {
            Verdict::DoesNotHold
        }
    }
}

/// A claim of the paper with this model's findings `T` and the verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Claim<T> {
    /// The claim's number in the report (1–9).
    pub number: usize,
    /// The claim in one line.
    pub title: &'static str,
    /// The paper's statement, quoted or closely paraphrased, with its source.
    pub paper: &'static str,
    /// The errata of model.md that matter here.
    pub errata: Vec<&'static str>,
    /// How the claim fares.
    pub verdict: Verdict,
    /// The numbers the verdict rests on.
    #[serde(flatten)]
    pub findings: T,
}

/// The statement of a claim, before it is checked.
#[derive(Debug, Clone, Copy)]
pub struct Statement {
    /// See [`Claim::number`].
    pub number: usize,
    /// See [`Claim::title`].
    pub title: &'static str,
    /// See [`Claim::paper`].
    pub paper: &'static str,
    /// See [`Claim::errata`].
    pub errata: &'static [&'static str],
}

impl Statement {
    /// The claim with these findings and this verdict.
    pub fn judged<T>(&self, verdict: Verdict, findings: T) -> Claim<T> {
        Claim {
            number: self.number,
            title: self.title,
            paper: self.paper,
            errata: self.errata.to_vec(),
            verdict,
            findings,
        }
    }
}
