//! `mrlc.predict` and `mrlc.bound`: the dicts of `predict --json` and
//! `bound --json`, built by `mrlc_core::report`; `mrlc.nyquist`: the
//! library's `NyquistDiagram` (`describe --out`'s `nyquist.json`).

use crate::errors::OrRaise;
use crate::preset::Preset;
use crate::record::{columns_of, to_dict, Record};
use crate::request::from_kwargs;
use mrlc_core::report::{bound_report, prediction_report};
use mrlc_core::request::{BoundRequest, NyquistRequest, PredictRequest};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Predicts the limit cycle without simulating: the linear model, Hurwitz
/// stability, the corrected harmonic balance (frequency, amplitude, Loeb
/// stability) and the paper's eqs. 24–27 as printed. The keywords are the
/// library's `PredictRequest`: `kp` (A/rad), `kd` (A·s/rad) (default: the
/// preset's), `damping`: `fluid` (b + 2℘2, default) or `paper` (b);
/// `roll_off`: `clutch_law_along_cycle` (default), `clutch_law` or
/// `paper_dead_zone`. Returns the dict of `mrlc predict --json`: under a
/// load acting at rest the biased balance, its mean in `corrected["bias"]`
/// (`mean_position_rad`, `mean_current_a`, ...), and no `paper`. With
/// friction on the link (`load.coulomb_friction_n_m`) the dict also holds
/// `left_out` (the roll-off's balance leaves friction out) and `hunting`:
/// the stick–slip cycle (`hunting`, `integral_action`, `cycle` with
/// `period_s`, `amplitude_rad`, `stuck_fraction`, `slide_s`,
/// `peak_velocity_rad_s`, ..., `validity`, `reason`; docs/loads.md).
#[pyfunction]
#[pyo3(signature = (preset, **request))]
pub fn predict<'py>(
    py: Python<'py>,
    preset: PyRef<'py, Preset>,
    request: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let request: PredictRequest = from_kwargs(py, "predict", request)?;
    let gains = request.preset(&preset.preset).or_raise()?;
    let model = gains.model().or_raise()?;
    let options = request.options();
    let provenance = preset.provenance(&gains);
    let report = py
        .detach(|| prediction_report(provenance, &model, &options))
        .or_raise()?;
    to_dict(py, &report)
}

/// The gain bound for no limit cycle, by every method (eq. 29 as printed,
/// the exact boundary with either damping, and bisection with the full
/// model when `simulated`): kd_min at `kp` A/rad (default: the preset's),
/// or kp_max at `kd` A·s/rad when only `kd` is given. With both, the report
/// of that operating point: kd_min at its kp, kp_max at its kd, the margins
/// of the linearised loop (gain margin as a factor and in dB, phase margin
/// in degrees, crossovers and bandwidth in Hz, delay margin in s, the
/// dominant pole) and which side of every boundary it is on
/// (`operating_point`).
///
/// The keywords are the library's `BoundRequest` (`mrlc bound`'s flags):
/// `simulated`: bisect with the full model too (default: yes for one gain,
/// no for both); `tolerance` is the bisection's (A·s/rad or A/rad),
/// `t_end` and `max_t_end` (s) its probe runs. `damping`: the linear
/// damping of the margins, the solved value and the robust bounds,
/// `fluid` (b + 2℘2, default) or `paper` (b). `solve`: a key of
/// `mrlc.keys()` to solve for its boundary value at the gains (confirmed by
/// simulating either side unless `confirm=False`). `ranges`: uncertain
/// values, `{key: (lo, hi)}` or `["KEY=LO:HI", ...]` (at most 4, in each
/// key's unit): the worst case of everything over that box (`robust`).
/// Returns the dict of `mrlc bound --json` with the same flags; the
/// interpreter is released while it runs.
#[pyfunction]
#[pyo3(signature = (preset, **request))]
pub fn bound<'py>(
    py: Python<'py>,
    preset: PyRef<'py, Preset>,
    request: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let request: BoundRequest = from_kwargs(py, "bound", request)?;
    let provenance = preset.provenance(&preset.preset);
    let base = &preset.preset;
    let report = py
        .detach(|| bound_report(provenance, base, &request))
        .or_raise()?;
    to_dict(py, &report)
}

/// The Nyquist diagram of the linearised loop with the −1/N(A) locus of
/// the clutch roll-off and their intersections (the predicted cycles, with
/// their stability): the record `mrlc describe --out` writes as
/// `nyquist.json` (the loop's points, in rad/(N·m·s) against frequency in
/// rad/s; the locus against velocity amplitude in rad/s). The keywords
/// are the library's `NyquistRequest`: `kp` (A/rad), `kd` (A·s/rad)
/// (default: the preset's), `damping`: `fluid` (default) or `paper`;
/// `roll_off`: `clutch_law` (default) or `paper_dead_zone`;
/// `loop_points`, `locus_points`: the curves' samples. The arrays of
/// `nyquist.csv` and `locus.csv` are `.loop_columns` and `.locus_columns`.
#[pyfunction]
#[pyo3(signature = (preset, **request))]
pub fn nyquist(
    py: Python<'_>,
    preset: PyRef<'_, Preset>,
    request: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<Nyquist>> {
    let request: NyquistRequest = from_kwargs(py, "nyquist", request)?;
    let model = request
        .preset(&preset.preset)
        .or_raise()?
        .model()
        .or_raise()?;
    request.validate().or_raise()?;
    let options = request.options();
    let diagram = py
        .detach(|| mrlc_core::prediction::nyquist(&model, &options))
        .or_raise()?;
    let nyquist = Nyquist {
        loop_columns: columns_of(py, &diagram.loop_points)?.unbind(),
        locus_columns: columns_of(py, &diagram.locus)?.unbind(),
    };
    Py::new(
        py,
        PyClassInitializer::from(Record::new(py, &diagram)?).add_subclass(nyquist),
    )
}

/// The Nyquist diagram: the record of `nyquist.json` (`kp_a_per_rad`,
/// `kd_a_s_per_rad`, `damping`, `roll_off_model`, `loop_points`, `locus`,
/// `locus_frequency_hz`, `intersections`) and its two curves as arrays.
#[pyclass(extends = Record, module = "mrlc", frozen)]
pub struct Nyquist {
    loop_columns: Py<PyDict>,
    locus_columns: Py<PyDict>,
}

#[pymethods]
impl Nyquist {
    /// The loop's curve, the columns of `nyquist.csv`: `frequency_rad_s`
    /// (rad/s), `real_rad_per_n_m_s`, `imag_rad_per_n_m_s` (rad/(N·m·s)).
    #[getter]
    fn loop_columns<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.loop_columns.bind(py).clone()
    }

    /// The −1/N(A) locus, the columns of `locus.csv`:
    /// `velocity_amplitude_rad_s` (rad/s), `describing_damping_n_m_s`
    /// (N·m·s), `real_rad_per_n_m_s`, `imag_rad_per_n_m_s` (rad/(N·m·s)).
    #[getter]
    fn locus_columns<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.locus_columns.bind(py).clone()
    }
}
