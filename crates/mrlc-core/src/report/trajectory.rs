//! A trajectory by columns: the samples of `trajectory.csv`, one array per
//! column, for front ends that draw them (the web API's `/api/trajectory`,
//! the Python module's arrays): about half the bytes of one object per
//! sample, and arrays a plotting library takes as they are. A controller
//! other than the PD adds its columns as the CSV has them: the command
//! before the limit (`unsaturated_current_a`) and its states under the
//! law's own names (`integral_rad_s`, …; model.md §12). A run tracking a
//! reference other than a step adds `reference_rad` and
//! `tracking_error_rad` after the nine (docs/references.md).

use crate::model::controller::Controller;
use crate::simulate::Sample;
use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The columns of a trajectory: each field is the column of the
/// [`Sample`] field of the same name, the controller's states under the
/// names [`Controller::state_names`] gives them (a test holds the names
/// together). A PD's trajectory has no controller columns and serialises
/// as it did before they existed.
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
    /// θ_ref, rad, of a run tracking a reference other than a step; empty,
    /// and left out of the serialised columns, otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reference_rad: Vec<f64>,
    /// θ_ref − θ_l, rad, beside `reference_rad`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tracking_error_rad: Vec<f64>,
    /// The command before the current limit, A, of a controller other than
    /// the PD (where a PID's windup shows beside `current_a`); empty, and
    /// left out of the serialised columns, for the PD.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unsaturated_current_a: Vec<f64>,
    /// The controller's states, each a column under its name with its
    /// unit, serialised beside the others; none for a law without states.
    #[serde(flatten)]
    pub controller_states: StateColumns,
}

/// A column with its name (a controller's, in `trajectory.csv`'s header).
pub type NamedColumn = (String, Vec<f64>);

/// A controller's state columns in the order of its states, each under
/// the name [`Controller::state_names`] gives it (`integral_rad_s`,
/// `filtered_velocity_rad_s`, `lead_state_a`, `transfer_state_1`…).
/// Serialised as one entry per column, so that flattened into
/// [`TrajectoryColumns`] they read as the CSV's columns.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StateColumns {
    columns: Vec<NamedColumn>,
}

impl StateColumns {
    /// Empty columns under `names`, with room for `n` samples each.
    pub fn with_capacity(names: &[&str], n: usize) -> StateColumns {
        StateColumns {
            columns: names
                .iter()
                .map(|name| (name.to_string(), Vec::with_capacity(n)))
                .collect(),
        }
    }

    /// The columns' names, in the order of the states.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.iter().map(|(name, _)| name.as_str())
    }

    /// The column named `name`, if the controller has that state.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, column)| column.as_slice())
    }

    /// How many states there are.
    pub fn len(&self) -> usize {
        self.columns.len()
    }

    /// Whether the law has no states (the PD's case).
    pub fn is_empty(&self) -> bool {
        self.columns.is_empty()
    }

    /// The columns with their names, moved out, in the order of the states.
    pub fn into_columns(self) -> Vec<NamedColumn> {
        self.columns
    }

    /// Appends a sample's states, the k-th to the k-th column (a sample
    /// carries as many as its controller has names).
    #[inline]
    fn push(&mut self, s: &Sample) {
        let states = [
            s.controller_state_1,
            s.controller_state_2,
            s.controller_state_3,
            s.controller_state_4,
        ];
        for ((_, column), x) in self.columns.iter_mut().zip(states) {
            if let Some(x) = x {
                column.push(x);
            }
        }
    }
}

impl Serialize for StateColumns {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.columns.len()))?;
        for (name, column) in &self.columns {
            map.serialize_entry(name, column)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for StateColumns {
    /// The columns left over once the named fields are read, in the order
    /// written.
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Columns;
        impl<'de> Visitor<'de> for Columns {
            type Value = StateColumns;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("controller state columns: name → array of numbers")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<StateColumns, A::Error> {
                let mut columns = Vec::new();
                while let Some(entry) = map.next_entry::<String, Vec<f64>>()? {
                    columns.push(entry);
                }
                Ok(StateColumns { columns })
            }
        }
        deserializer.deserialize_map(Columns)
    }
}

impl TrajectoryColumns {
    /// The columns every trajectory has, in `trajectory.csv`'s order (the
    /// [`Sample`] fields before the controller's).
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

    /// The columns a run tracking a reference adds after the nine.
    pub const TRACKING_NAMES: [&'static str; 2] = ["reference_rad", "tracking_error_rad"];

    /// The columns of a trajectory of `controller`, in `trajectory.csv`'s
    /// order: [`TrajectoryColumns::NAMES`], then when the run `tracks` a
    /// reference other than a step [`TrajectoryColumns::TRACKING_NAMES`],
    /// then for a controller other than the PD `unsaturated_current_a` and
    /// its states' names.
    pub fn names(controller: &Controller, tracks: bool) -> Vec<&'static str> {
        let mut names = Self::NAMES.to_vec();
        if tracks {
            names.extend(Self::TRACKING_NAMES);
        }
        if !controller.is_pd() {
            names.push("unsaturated_current_a");
            names.extend(controller.state_names());
        }
        names
    }

    /// The columns of `samples` of a run of `controller`, in their order.
    pub fn new(controller: &Controller, samples: &[Sample]) -> TrajectoryColumns {
        let mut c = TrajectoryColumns::with_capacity(controller, samples.len());
        for s in samples {
            c.push(s);
        }
        c
    }

    /// Empty columns for a run of `controller` (its states' columns named),
    /// with room for `n` samples.
    pub fn with_capacity(controller: &Controller, n: usize) -> TrajectoryColumns {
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
            // Filled only by a tracking run's samples.
            reference_rad: Vec::new(),
            tracking_error_rad: Vec::new(),
            unsaturated_current_a: if controller.is_pd() {
                Vec::new()
            } else {
                column()
            },
            controller_states: StateColumns::with_capacity(&controller.state_names(), n),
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
        if let (Some(r), Some(e)) = (s.reference_rad, s.tracking_error_rad) {
            self.reference_rad.push(r);
            self.tracking_error_rad.push(e);
        }
        if let Some(i) = s.unsaturated_current_a {
            self.unsaturated_current_a.push(i);
        }
        self.controller_states.push(s);
    }

    /// The columns, moved out: the nine of [`TrajectoryColumns::NAMES`] in
    /// that order, then the others with their names in `trajectory.csv`'s
    /// order: a tracking run's two ([`TrajectoryColumns::TRACKING_NAMES`]),
    /// and the controller's (`unsaturated_current_a`, then the states; none
    /// for the PD).
    pub fn into_columns(self) -> ([Vec<f64>; 9], Vec<NamedColumn>) {
        let mut named = Vec::with_capacity(3 + self.controller_states.len());
        if !self.reference_rad.is_empty() {
            named.push(("reference_rad".to_string(), self.reference_rad));
            named.push(("tracking_error_rad".to_string(), self.tracking_error_rad));
        }
        if !self.unsaturated_current_a.is_empty() {
            named.push((
                "unsaturated_current_a".to_string(),
                self.unsaturated_current_a,
            ));
        }
        named.extend(self.controller_states.into_columns());
        (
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
            ],
            named,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::controller::{AntiWindup, Law, LeadLag, Pid};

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

    /// A PID with both states (∫e dt and the filtered velocity).
    fn pid() -> Controller {
        let mut c = Controller::pd(0.5, 0.03);
        c.law = Law::Pid(Pid {
            ki_a_per_rad_s: 0.005,
            setpoint_weight: 1.0,
            derivative_filter_s: 0.01,
            anti_windup: AntiWindup::None,
        });
        c
    }

    fn lead_lag() -> Controller {
        let mut c = Controller::pd(0.5, 0.01);
        c.law = Law::LeadLag(LeadLag {
            gain: 1.2,
            zero_s: 0.8,
            pole_s: 0.1,
        });
        c
    }

    /// The keys of `columns` serialised, in the order written.
    fn keys_in_order(columns: &TrajectoryColumns) -> Vec<String> {
        let json = serde_json::to_string(columns).unwrap();
        let map: serde_json::Map<String, serde_json::Value> = serde_json::from_str(&json).unwrap();
        let mut keys: Vec<(usize, String)> = map
            .keys()
            .map(|k| (json.find(&format!("\"{k}\":")).unwrap(), k.clone()))
            .collect();
        keys.sort_unstable();
        keys.into_iter().map(|(_, k)| k).collect()
    }

    #[test]
    fn the_names_are_the_serialised_columns_in_order() {
        let pd = Controller::pd(0.5, 0.0);
        for (controller, tracks) in [pd, pid(), lead_lag()]
            .into_iter()
            .flat_map(|c| [(c, false), (c, true)])
        {
            // One sample as the simulator records it for this controller.
            let mut s = sample(1.0);
            if tracks {
                s.reference_rad = Some(0.2);
                s.tracking_error_rad = Some(0.1);
            }
            if !controller.is_pd() {
                s = s.with_controller(0.5, &vec![0.25; controller.state_names().len()]);
            }
            let columns = TrajectoryColumns::new(&controller, &[s]);
            assert_eq!(
                keys_in_order(&columns),
                TrajectoryColumns::names(&controller, tracks),
                "{:?} tracking {tracks}",
                controller.kind()
            );
        }
        // The PD's columns are the nine, as before the controller's existed.
        assert_eq!(
            TrajectoryColumns::names(&pd, false),
            TrajectoryColumns::NAMES
        );
        assert_eq!(
            TrajectoryColumns::names(&pd, true)[9..],
            ["reference_rad", "tracking_error_rad"]
        );
        assert_eq!(
            TrajectoryColumns::names(&pid(), false)[9..],
            [
                "unsaturated_current_a",
                "integral_rad_s",
                "filtered_velocity_rad_s"
            ]
        );
        assert_eq!(
            keys_in_order(&TrajectoryColumns::default()),
            TrajectoryColumns::NAMES
        );
    }

    #[test]
    fn every_column_is_the_sample_field_of_its_name() {
        let samples = [sample(1.0), sample(2.0)];
        let pd = Controller::pd(0.5, 0.0);
        let columns = serde_json::to_value(TrajectoryColumns::new(&pd, &samples)).unwrap();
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

    #[test]
    fn a_controllers_states_are_columns_under_the_laws_names() {
        let controller = pid();
        let samples =
            [1.0, 2.0, 3.0].map(|k| sample(k).with_controller(k + 0.9, &[k + 1.1, k + 1.2]));
        let columns = TrajectoryColumns::new(&controller, &samples);
        let json = serde_json::to_value(&columns).unwrap();
        let json = json.as_object().unwrap();
        fn renamed(key: &str) -> &str {
            match key {
                "controller_state_1" => "integral_rad_s",
                "controller_state_2" => "filtered_velocity_rad_s",
                other => other,
            }
        }
        for (i, s) in samples.iter().enumerate() {
            let row = serde_json::to_value(s).unwrap();
            let row = row.as_object().unwrap();
            assert_eq!(
                row.len(),
                12,
                "the nine, the unsaturated current, two states"
            );
            assert_eq!(row.len(), json.len(), "one column per Sample field");
            for (key, value) in row {
                assert_eq!(&json[renamed(key)][i], value, "column {key}, row {i}");
            }
        }
        assert_eq!(
            columns.controller_states.get("integral_rad_s"),
            Some(&[2.1, 3.1, 4.1][..])
        );
        assert_eq!(columns.controller_states.get("lead_state_a"), None);
        // Read back as written, the states' order kept.
        let written = serde_json::to_string(&columns).unwrap();
        let back: TrajectoryColumns = serde_json::from_str(&written).unwrap();
        assert_eq!(back, columns);
        let (nine, controller_columns) = back.into_columns();
        assert_eq!(nine[0], [1.0, 2.0, 3.0]);
        let names: Vec<&str> = controller_columns.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, TrajectoryColumns::names(&controller, false)[9..]);
        assert_eq!(controller_columns[0].1, [1.9, 2.9, 3.9]);
    }

    #[test]
    fn a_pds_columns_serialise_without_the_controllers() {
        let pd = Controller::pd(0.5, 0.0);
        // Values exact in binary, so that the expected text is unambiguous.
        let s = Sample {
            time_s: 1.0,
            position_rad: 0.5,
            velocity_rad_s: -0.25,
            field1_a_m: 2.0,
            field2_a_m: 0.0,
            current_a: 0.125,
            commanded_current_a: 0.125,
            torque1_n_m: 0.75,
            torque2_n_m: -0.75,
            ..Sample::default()
        };
        let json = serde_json::to_string(&TrajectoryColumns::new(&pd, &[s])).unwrap();
        assert_eq!(
            json,
            "{\"time_s\":[1.0],\"position_rad\":[0.5],\"velocity_rad_s\":[-0.25],\
             \"field1_a_m\":[2.0],\"field2_a_m\":[0.0],\"current_a\":[0.125],\
             \"commanded_current_a\":[0.125],\"torque1_n_m\":[0.75],\"torque2_n_m\":[-0.75]}"
        );
    }
}
