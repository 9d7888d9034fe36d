//! What drives a simulation's inputs, and what it records besides the outputs.

use crate::controller::Controller;
use crate::signal::Signal;
use crate::trajectory::{TextColumns, Trajectory};

/// What drives the FMU inputs, and what is recorded besides the outputs.
#[derive(Default)]
pub struct Drive<'a> {
    /// Signals on FMU inputs (disturbances, open-loop commands), by input name. An
    /// Integer, Enumeration or Boolean input holds a table's last sample (it is not
    /// interpolated) and takes whole numbers (Booleans: nonzero is true).
    pub inputs: Vec<(String, Signal)>,
    /// Closed loop: the controller and one reference signal per regulated output.
    pub controller: Option<(&'a Controller, Vec<Signal>)>,
    /// Text signals on String inputs (columns of an input file), each holding its last
    /// sample; they change at communication points.
    pub text_inputs: Option<std::sync::Arc<TextColumns>>,
    /// Variables of any causality and type recorded after the outputs.
    pub record: Vec<String>,
    /// Model Exchange: also record a row just before and one just after every event,
    /// at the event's time, between the communication points.
    pub record_events: bool,
}

impl Drive<'_> {
    /// Input signals from the columns of a trajectory (e.g. a CSV file).
    pub fn table_inputs(table: &Trajectory) -> Vec<(String, Signal)> {
        let data = std::sync::Arc::new(table.clone());
        (0..table.names.len())
            .map(|column| {
                (
                    table.names[column].clone(),
                    Signal::Table {
                        data: data.clone(),
                        column,
                    },
                )
            })
            .collect()
    }
}
