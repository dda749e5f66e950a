//! Uncertain ranges as a request gives them, parsed by the library.

use super::forms::RangeSpec;
use crate::boundary::robust::{RobustError, UncertainRange};
use crate::preset::Key;

/// The ranges of `specs`, each parsed and checked ([`UncertainRange`]'s
/// `KEY=LO:HI` parser, or its constructor for (key, lo, hi)).
pub fn uncertain_ranges(specs: &[RangeSpec]) -> Result<Vec<UncertainRange>, RobustError> {
    specs
        .iter()
        .map(|spec| match spec {
            RangeSpec::Text(text) => text.parse(),
            RangeSpec::Parts(key, low, high) => {
                UncertainRange::new(key.parse::<Key>()?, *low, *high)
            }
        })
        .collect()
}

impl From<&UncertainRange> for RangeSpec {
    fn from(r: &UncertainRange) -> RangeSpec {
        RangeSpec::Parts(r.key.name().to_string(), r.low, r.high)
    }
}
