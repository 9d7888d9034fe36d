//! The contract a plant fills in to become an FMU.

use crate::variables::ModelTable;

/// A continuous-time plant `x' = f(t, x, u; parameters)` with outputs.
///
/// The export layer owns the values of all variables (a `Vec<f64>` indexed by value
/// reference, see [`ModelTable`]); the model reads its parameters from them once, when it
/// is built, and is then called with the state vector and the input vector (inputs in the
/// order of [`ModelTable::inputs`]).
pub trait Model: Clone + Send + Sized + 'static {
    /// The variable table, built once.
    fn table() -> &'static ModelTable;

    /// Builds the model from the current values of all variables, at the end of
    /// initialization. An `Err` (e.g. an inconsistent parameter set) is reported to the
    /// importer as `fmi2Error` with this message.
    fn new(values: &[f64]) -> Result<Self, String>;

    /// The initial continuous state.
    fn initial_state(&self, x: &mut [f64]);

    /// State derivatives at `(t, x, u)`.
    fn derivatives(&self, t: f64, x: &[f64], u: &[f64], dx: &mut [f64]);

    /// Writes the outputs that are not states into `values`. States and derivatives are
    /// written by the export layer; most models need nothing here.
    fn outputs(&self, _t: f64, _x: &[f64], _u: &[f64], _values: &mut [f64]) {}

    /// The derivatives at `(t, x, u)` along the state direction `dx` and the input
    /// direction `du`: of the state derivatives into `ddx`, and of the outputs that are not
    /// states into `values` at their value references (where [`Model::outputs`] writes
    /// them). Called only for a model whose table declares it
    /// ([`TableBuilder::directional`](crate::TableBuilder::directional)).
    #[allow(clippy::too_many_arguments)]
    fn directional(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        _dx: &[f64],
        _du: &[f64],
        _ddx: &mut [f64],
        _values: &mut [f64],
    ) {
    }
}
