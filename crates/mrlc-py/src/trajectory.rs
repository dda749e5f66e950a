//! Samples of a run as NumPy arrays: the columns of the CLI's
//! `trajectory.csv`, one array each, a tracking run's reference and error
//! and a controller's columns (its command before the limit, its states
//! under the law's names) included.

use crate::record::Record;
use mrlc_core::report::trajectory::TrajectoryColumns;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The names of the columns every trajectory has, in `trajectory.csv`'s
/// order (the fields of `mrlc_core::simulate::Sample`; a test holds them
/// against the CLI's header).
pub const COLUMNS: [&str; 9] = TrajectoryColumns::NAMES;

/// A read-only 1-D array.
pub fn frozen_array<'py, T: numpy::Element>(
    py: Python<'py>,
    values: impl IntoIterator<Item = T>,
) -> Py<PyAny> {
    let array = PyArray1::from_iter(py, values);
    array.readwrite().make_nonwriteable();
    array.into_any().unbind()
}

/// A record with the samples of a trajectory as NumPy arrays (1-D, one
/// value per sample, SI units as named). `Simulation` and `Orbit` extend it.
#[pyclass(extends = Record, subclass, module = "mrlc", frozen)]
pub struct Trajectory {
    arrays: [Py<PyArray1<f64>>; 9],
    /// The other columns by name, in `trajectory.csv`'s order: a tracking
    /// run's `reference_rad` and `tracking_error_rad`, then a controller's
    /// `unsaturated_current_a` and its states (none for the PD).
    named: Vec<(String, Py<PyArray1<f64>>)>,
}

impl Trajectory {
    /// The trajectory of `columns`, moved (not copied) into read-only
    /// NumPy arrays.
    pub fn new(py: Python<'_>, columns: TrajectoryColumns) -> Trajectory {
        let frozen = |column: Vec<f64>| {
            let array = PyArray1::from_vec(py, column);
            array.readwrite().make_nonwriteable();
            array.unbind()
        };
        let (arrays, named) = columns.into_columns();
        Trajectory {
            arrays: arrays.map(frozen),
            named: named
                .into_iter()
                .map(|(name, column)| (name, frozen(column)))
                .collect(),
        }
    }

    /// The column `name` beyond the nine, if the run has one.
    fn named_column<'py>(&self, py: Python<'py>, name: &str) -> Option<Bound<'py, PyArray1<f64>>> {
        self.named
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, array)| array.bind(py).clone())
    }

    fn array<'py>(&self, py: Python<'py>, index: usize) -> Bound<'py, PyArray1<f64>> {
        self.arrays[index].bind(py).clone()
    }
}

#[pymethods]
impl Trajectory {
    /// t, s.
    #[getter]
    fn time_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.array(py, 0)
    }

    /// θ_l, the link angle, rad.
    #[getter]
    fn position_rad<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.array(py, 1)
    }

    /// θ̇_l, rad/s.
    #[getter]
    fn velocity_rad_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.array(py, 2)
    }

    /// H1, clutch 1's field, A/m.
    #[getter]
    fn field1_a_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.array(py, 3)
    }

    /// H2, clutch 2's field, A/m.
    #[getter]
    fn field2_a_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.array(py, 4)
    }

    /// The coil current the clutches see, A (a sampled loop: the driver's).
    #[getter]
    fn current_a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.array(py, 5)
    }

    /// The current the driver is commanded, A (a sampled loop: the held,
    /// delayed controller output; otherwise equal to `current_a`).
    #[getter]
    fn commanded_current_a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.array(py, 6)
    }

    /// Clutch 1's torque on the link, N·m.
    #[getter]
    fn torque1_n_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.array(py, 7)
    }

    /// Clutch 2's torque on the link, N·m.
    #[getter]
    fn torque2_n_m<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.array(py, 8)
    }

    /// The command before the current limit, A, of a controller other
    /// than the PD (where a PID's windup shows beside `current_a`); `None`
    /// for the PD.
    #[getter]
    fn unsaturated_current_a<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.named_column(py, "unsaturated_current_a")
    }

    /// θ_ref, rad, of a run tracking a reference other than a step (a
    /// ramp, a sine, a table); `None` otherwise.
    #[getter]
    fn reference_rad<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.named_column(py, "reference_rad")
    }

    /// The tracking error θ_ref − θ_l, rad, beside `reference_rad`; `None`
    /// when the run tracks no reference but a step.
    #[getter]
    fn tracking_error_rad<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.named_column(py, "tracking_error_rad")
    }

    /// The controller's states by the law's names with their units
    /// (`integral_rad_s`, `filtered_velocity_rad_s`, `lead_state_a`,
    /// `transfer_state_1`…), in the order of its states; empty for a law
    /// without states.
    #[getter]
    fn controller_states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let states = PyDict::new(py);
        let not_states = [
            "unsaturated_current_a",
            "reference_rad",
            "tracking_error_rad",
        ];
        for (name, array) in &self.named {
            if !not_states.contains(&name.as_str()) {
                states.set_item(name, array.bind(py))?;
            }
        }
        Ok(states)
    }

    /// Every column by its `trajectory.csv` name, in that order, a
    /// tracking run's and a controller's columns included (e.g. for
    /// `pandas.DataFrame(r.trajectory)`).
    #[getter]
    fn trajectory<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let columns = PyDict::new(py);
        for (index, name) in COLUMNS.iter().enumerate() {
            columns.set_item(name, self.array(py, index))?;
        }
        for (name, array) in &self.named {
            columns.set_item(name, array.bind(py))?;
        }
        Ok(columns)
    }
}
