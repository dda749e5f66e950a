//! The Python module `mrlc`: the library `mrlc-core` with NumPy arrays.
//!
//! Every result is built by `mrlc_core::report` (or another library
//! record) and reaches Python through its JSON form, so that a dict has
//! exactly the keys of the CLI's `--json` output; the samples the CLI
//! writes as CSV come as NumPy arrays. Long computations release the
//! interpreter. `docs/python.md` is the user's guide; `mrlc.pyi` the
//! typed signatures.

mod analysis;
mod design;
mod errors;
mod fit;
mod map;
mod measure;
mod orbit;
mod preset;
mod record;
mod reproduce;
mod request;
mod simulate;
mod trajectory;

use pyo3::prelude::*;

/// mrlc: antagonistic magneto-rheological clutch actuators in a PD
/// position loop. Simulate the loop, find its limit cycles exactly,
/// predict them and bound the gains that keep it free of them.
/// SI units throughout; every name carries its unit.
#[pymodule]
fn mrlc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("OutOfRangeError", py.get_type::<errors::OutOfRangeError>())?;
    m.add("NumericalError", py.get_type::<errors::NumericalError>())?;
    m.add_class::<preset::Preset>()?;
    m.add_class::<record::Record>()?;
    m.add_class::<trajectory::Trajectory>()?;
    m.add_class::<simulate::Simulation>()?;
    m.add_class::<orbit::Orbit>()?;
    m.add_class::<orbit::BranchResult>()?;
    m.add_class::<map::Map>()?;
    m.add_class::<fit::FitResult>()?;
    m.add_class::<analysis::Nyquist>()?;
    m.add_function(wrap_pyfunction!(preset::keys, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::predict, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::bound, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::nyquist, m)?)?;
    m.add_function(wrap_pyfunction!(orbit::orbit, m)?)?;
    m.add_function(wrap_pyfunction!(orbit::continuation, m)?)?;
    m.add_function(wrap_pyfunction!(map::map, m)?)?;
    m.add_function(wrap_pyfunction!(measure::measure, m)?)?;
    m.add_function(wrap_pyfunction!(fit::fit, m)?)?;
    m.add_function(wrap_pyfunction!(design::design, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce::reproduce, m)?)?;
    Ok(())
}
