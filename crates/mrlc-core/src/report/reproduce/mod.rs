//! The reproduction of the paper (`mrlc reproduce`, model.md §10): each
//! claim of the paper computed on a preset and judged against the paper's
//! statement (holds / holds with a different value / does not hold), one
//! file a claim, with the data its figures need. A front end renders the
//! record: the CLI as `report.md` with figures and CSVs, Python as a dict.

pub mod bandwidth;
pub mod claim;
pub mod conditions;
pub mod context;
pub mod fig6;
pub mod frequency;
pub mod frequency_fit;
pub mod prediction;
pub mod reproduction;
pub mod responses;
pub mod rig;

pub use claim::{Claim, Verdict};
pub use context::{Context, SimulatedCase, SimulatedKdMin};
pub use reproduction::{reproduce, Linearisation, ReproductionReport, CLAIMS};
