//! A trajectory by columns: the samples of `trajectory.csv`, one array per
//! column, for front ends that draw them (the web API's `/api/trajectory`):
//! about half the bytes of one object per sample, and arrays a plotting
//! library takes as they are.

use crate::simulate::Sample;
use serde::{Deserialize, Serialize};

/// The columns of a trajectory: each field is the column of the
/// [`Sample`] field of the same name (a test holds the names together).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryColumns {
    /// t, s.
    pub time_s: Vec<f64>,
    /// θ_l, rad.
    pub position_rad: Vec<f64>,
    /// θ̇_l, rad/s.
    pub velocity_rad_s: Vec<f64>,
    /// H1, A/m.
    pub field1_a_m: Vec<f64>,
    /// H2, A/m.
    pub field2_a_m: Vec<f64>,
    /// The coil current the clutches see, A.
    pub current_a: Vec<f64>,
    /// The current the driver is commanded, A.
    pub commanded_current_a: Vec<f64>,
    /// Clutch 1's torque on the link, N·m.
    pub torque1_n_m: Vec<f64>,
    /// Clutch 2's torque on the link, N·m.
    pub torque2_n_m: Vec<f64>,
}

impl TrajectoryColumns {
    /// The columns' names, in `trajectory.csv`'s order (the [`Sample`]
    /// fields).
    pub const NAMES: [&'static str; 9] = [
        "time_s",
        "position_rad",
        "velocity_rad_s",
        "field1_a_m",
        "field2_a_m",
        "current_a",
        "commanded_current_a",
        "torque1_n_m",
        "torque2_n_m",
    ];

    /// The columns of `samples`, in their order.
    pub fn new(samples: &[Sample]) -> TrajectoryColumns {
        let mut c = TrajectoryColumns::with_capacity(samples.len());
        for s in samples {
            c.push(s);
        }
        c
    }

    /// Empty columns with room for `n` samples.
    pub fn with_capacity(n: usize) -> TrajectoryColumns {
        let column = || Vec::with_capacity(n);
        TrajectoryColumns {
            time_s: column(),
            position_rad: column(),
            velocity_rad_s: column(),
            field1_a_m: column(),
            field2_a_m: column(),
            current_a: column(),
            commanded_current_a: column(),
            torque1_n_m: column(),
            torque2_n_m: column(),
        }
    }

    /// Appends one sample.
    #[inline]
    pub fn push(&mut self, s: &Sample) {
        self.time_s.push(s.time_s);
        self.position_rad.push(s.position_rad);
        self.velocity_rad_s.push(s.velocity_rad_s);
        self.field1_a_m.push(s.field1_a_m);
        self.field2_a_m.push(s.field2_a_m);
        self.current_a.push(s.current_a);
        self.commanded_current_a.push(s.commanded_current_a);
        self.torque1_n_m.push(s.torque1_n_m);
        self.torque2_n_m.push(s.torque2_n_m);
    }

    /// The columns, moved out, in the order of [`TrajectoryColumns::NAMES`].
    pub fn into_columns(self) -> [Vec<f64>; 9] {
        [
            self.time_s,
            self.position_rad,
            self.velocity_rad_s,
            self.field1_a_m,
            self.field2_a_m,
            self.current_a,
            self.commanded_current_a,
            self.torque1_n_m,
            self.torque2_n_m,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(k: f64) -> Sample {
        Sample {
            time_s: k,
            position_rad: k + 0.1,
            velocity_rad_s: k + 0.2,
            field1_a_m: k + 0.3,
            field2_a_m: k + 0.4,
            current_a: k + 0.5,
            commanded_current_a: k + 0.6,
            torque1_n_m: k + 0.7,
            torque2_n_m: k + 0.8,
            ..Sample::default()
        }
    }

    #[test]
    fn the_names_are_the_serialised_columns_in_order() {
        let columns = serde_json::to_value(TrajectoryColumns::default()).unwrap();
        let keys: Vec<&str> = columns
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        let mut names = TrajectoryColumns::NAMES.to_vec();
        let mut sorted = keys.clone();
        sorted.sort_unstable();
        names.sort_unstable();
        assert_eq!(sorted, names);
    }

    #[test]
    fn every_column_is_the_sample_field_of_its_name() {
        let samples = [sample(1.0), sample(2.0)];
        let columns = serde_json::to_value(TrajectoryColumns::new(&samples)).unwrap();
        let columns = columns.as_object().unwrap();
        for (i, s) in samples.iter().enumerate() {
            let row = serde_json::to_value(s).unwrap();
            let row = row.as_object().unwrap();
            assert_eq!(row.len(), columns.len(), "one column per Sample field");
            for (key, value) in row {
                assert_eq!(&columns[key][i], value, "column {key}, row {i}");
            }
        }
    }
}
