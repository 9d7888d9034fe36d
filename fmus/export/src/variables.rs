//! The variable table: the single source of truth for a model's interface. The model
//! description, value references, range checks and the state layout all derive from it.

/// `causality` of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    Local,
}

/// `variability` of a scalar variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Continuous,
}

/// `initial` of a scalar variable (absent for inputs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
}

/// One scalar variable, Real unless marked [`Variable::integer`]. Its value reference is
/// its position in the table; the model sees every value as `f64`.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    /// An FMI Integer, read and written by `fmi2Get/SetInteger` only (whole numbers).
    pub integer: bool,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub start: Option<f64>,
    pub unit: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
    pub description: String,
    /// For a state derivative: the value reference of its state.
    pub derivative_of: Option<usize>,
}

impl Variable {
    fn new(name: &str, causality: Causality, variability: Variability) -> Self {
        Variable {
            name: name.to_owned(),
            integer: false,
            causality,
            variability,
            initial: None,
            start: None,
            unit: None,
            min: None,
            max: None,
            nominal: None,
            description: String::new(),
            derivative_of: None,
        }
    }

    /// A fixed parameter with its start value.
    pub fn parameter(name: &str, start: f64) -> Self {
        Variable {
            initial: Some(Initial::Exact),
            start: Some(start),
            ..Variable::new(name, Causality::Parameter, Variability::Fixed)
        }
    }

    /// A continuous input with its start value.
    pub fn input(name: &str, start: f64) -> Self {
        Variable {
            start: Some(start),
            ..Variable::new(name, Causality::Input, Variability::Continuous)
        }
    }

    /// A continuous output computed by the model.
    pub fn output(name: &str) -> Self {
        Variable {
            initial: Some(Initial::Calculated),
            ..Variable::new(name, Causality::Output, Variability::Continuous)
        }
    }

    /// Makes the variable an FMI Integer (a whole-number setting: a count, a choice).
    pub fn integer(mut self) -> Self {
        self.integer = true;
        self
    }

    /// Sets the unit (SI symbol, e.g. `m/s`); Integer variables have none in FMI 2.0.
    pub fn unit(mut self, unit: &str) -> Self {
        self.unit = Some(unit.to_owned());
        self
    }

    /// Sets the lower bound, checked on every set.
    pub fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }

    /// Sets the upper bound, checked on every set.
    pub fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }

    /// Sets the nominal value.
    pub fn nominal(mut self, nominal: f64) -> Self {
        self.nominal = Some(nominal);
        self
    }

    /// Sets the description.
    pub fn describe(mut self, text: &str) -> Self {
        self.description = text.to_owned();
        self
    }

    /// Whether an importer may set this variable at all.
    pub fn is_settable(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
    }

    /// The range violation of `value`, if any, as a message.
    pub fn check_range(&self, value: f64) -> Result<(), String> {
        if value.is_nan() {
            return Err(format!("value NaN for '{}' is not a number", self.name));
        }
        if let Some(min) = self.min.filter(|&m| value < m) {
            return Err(format!(
                "value {value} for '{}' is below its min {min}",
                self.name
            ));
        }
        if let Some(max) = self.max.filter(|&m| value > m) {
            return Err(format!(
                "value {value} for '{}' is above its max {max}",
                self.name
            ));
        }
        Ok(())
    }
}

/// Static facts about a model: names, capabilities-relevant sizes and the default experiment.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    /// `modelName` and `modelIdentifier` (the library and FMU file name).
    pub name: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub version: &'static str,
    pub default_stop_time: f64,
    pub default_step: f64,
    /// Default of the internal integrator step parameter, s.
    pub internal_step: f64,
}

/// Name of the parameter that sets the fixed integrator step inside `fmi2DoStep`.
pub const INTERNAL_STEP: &str = "internal_step";

/// The complete, ordered variable table of a model.
#[derive(Clone, Debug)]
pub struct ModelTable {
    pub info: ModelInfo,
    pub variables: Vec<Variable>,
    /// Value references of the continuous states, in state-vector order.
    pub states: Vec<usize>,
    /// Value references of the state derivatives, in state-vector order.
    pub derivatives: Vec<usize>,
    /// Value references of the inputs, in input-vector order.
    pub inputs: Vec<usize>,
    /// Value reference of the [`INTERNAL_STEP`] parameter.
    pub internal_step: usize,
    /// Whether the model gives exact directional derivatives
    /// ([`Model::directional`](crate::Model::directional)).
    pub directional: bool,
    /// What each value reference is, indexed by value reference.
    pub roles: Vec<Role>,
    /// The GUID ([`crate::guid`]), computed on first use: every instantiation checks it.
    pub(crate) guid: std::sync::OnceLock<String>,
}

/// What a value reference is to the model's vectors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Element `i` of the state vector (also an output).
    State(usize),
    /// The derivative of state `i`.
    Derivative(usize),
    /// Element `i` of the input vector.
    Input(usize),
    /// An output that is not a state, computed by [`Model::outputs`](crate::Model::outputs).
    Output,
    /// A parameter or other variable the model only reads.
    Other,
}

impl ModelTable {
    /// The value reference of a variable by name.
    pub fn vr(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }

    /// Start values of every variable (zero where the variable has none).
    pub fn start_values(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.start.unwrap_or(0.0)).collect()
    }

    /// Whether the value of `vr` is computed from the state (a derivative, or an output that
    /// is not a state), as opposed to being set or being a state.
    pub fn is_derived(&self, vr: usize) -> bool {
        matches!(self.roles[vr], Role::Derivative(_) | Role::Output)
    }

    /// Value references of the outputs, in table order.
    pub fn outputs(&self) -> impl Iterator<Item = usize> + '_ {
        self.variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(i, _)| i)
    }
}

/// Builds a [`ModelTable`]; value references follow the order of the calls.
pub struct TableBuilder {
    info: ModelInfo,
    variables: Vec<Variable>,
    states: Vec<usize>,
    inputs: Vec<usize>,
    directional: bool,
}

impl TableBuilder {
    /// An empty table for the model `info`.
    pub fn new(info: ModelInfo) -> Self {
        TableBuilder {
            info,
            variables: Vec::new(),
            states: Vec::new(),
            inputs: Vec::new(),
            directional: false,
        }
    }

    /// Declares that the model gives exact directional derivatives
    /// ([`Model::directional`](crate::Model::directional)): the FMU answers
    /// `fmi2GetDirectionalDerivative` and says so in its model description.
    pub fn directional(&mut self) {
        self.directional = true;
    }

    /// Adds a variable and returns its value reference.
    pub fn add(&mut self, var: Variable) -> usize {
        assert!(
            self.variables.iter().all(|v| v.name != var.name),
            "variable '{}' declared twice",
            var.name
        );
        if var.causality == Causality::Input {
            self.inputs.push(self.variables.len());
        }
        self.variables.push(var);
        self.variables.len() - 1
    }

    /// Adds a continuous state, exposed as an output; its derivative `der(name)` is added
    /// by [`TableBuilder::build`]. States are initialized by the model, never set directly.
    pub fn state(&mut self, var: Variable) -> usize {
        let vr = self.add(Variable {
            causality: Causality::Output,
            variability: Variability::Continuous,
            initial: Some(Initial::Calculated),
            start: None,
            ..var
        });
        self.states.push(vr);
        vr
    }

    /// Finishes the table: appends the internal step parameter and the derivatives.
    pub fn build(mut self) -> ModelTable {
        let internal_step = self.add(
            Variable::parameter(INTERNAL_STEP, self.info.internal_step)
                .unit("s")
                .min(1e-9)
                .describe(
                    "Fixed step of the RK4 integrator inside fmi2DoStep; a communication \
                     step is split into ceil(h / internal_step) equal substeps",
                ),
        );
        let derivatives = self
            .states
            .clone()
            .into_iter()
            .map(|s| {
                let state = &self.variables[s];
                let unit = state.unit.as_ref().map(|u| per_second(u));
                let mut der = Variable::new(
                    &format!("der({})", state.name),
                    Causality::Local,
                    Variability::Continuous,
                );
                der.initial = Some(Initial::Calculated);
                der.unit = unit;
                der.description = format!("Time derivative of {}", state.name);
                der.derivative_of = Some(s);
                self.add(der)
            })
            .collect::<Vec<_>>();
        let mut roles: Vec<Role> = self
            .variables
            .iter()
            .map(|v| match v.causality {
                Causality::Output => Role::Output,
                _ => Role::Other,
            })
            .collect();
        for (i, &vr) in self.states.iter().enumerate() {
            roles[vr] = Role::State(i);
        }
        for (i, &vr) in derivatives.iter().enumerate() {
            roles[vr] = Role::Derivative(i);
        }
        for (i, &vr) in self.inputs.iter().enumerate() {
            roles[vr] = Role::Input(i);
        }
        ModelTable {
            info: self.info,
            variables: self.variables,
            states: self.states,
            derivatives,
            inputs: self.inputs,
            internal_step,
            directional: self.directional,
            roles,
            guid: std::sync::OnceLock::new(),
        }
    }
}

/// The unit of a time derivative: `rad` -> `rad/s`, `m/s` -> `m/s2`.
fn per_second(unit: &str) -> String {
    match unit.strip_suffix("/s") {
        Some(base) => format!("{base}/s2"),
        None if unit == "1" => "1/s".to_owned(),
        None => format!("{unit}/s"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> ModelInfo {
        ModelInfo {
            name: "T",
            description: "",
            author: "",
            version: "1",
            default_stop_time: 1.0,
            default_step: 0.1,
            internal_step: 0.01,
        }
    }

    #[test]
    fn build_appends_internal_step_and_derivatives() {
        let mut b = TableBuilder::new(info());
        b.add(Variable::parameter("k", 2.0));
        b.state(Variable::output("x").unit("m/s"));
        b.add(Variable::input("u", 0.0));
        let t = b.build();
        assert_eq!(t.states, vec![1]);
        assert_eq!(t.inputs, vec![2]);
        assert_eq!(t.internal_step, 3);
        assert_eq!(t.derivatives, vec![4]);
        assert_eq!(t.variables[4].name, "der(x)");
        assert_eq!(t.variables[4].unit.as_deref(), Some("m/s2"));
        assert_eq!(t.variables[4].derivative_of, Some(1));
    }

    #[test]
    fn range_check_names_the_variable() {
        let v = Variable::parameter("area", 1.0).min(0.1).max(10.0);
        assert!(v.check_range(1.0).is_ok());
        assert!(
            v.check_range(0.0)
                .unwrap_err()
                .contains("'area' is below its min 0.1")
        );
        assert!(v.check_range(11.0).unwrap_err().contains("above its max 10"));
        assert!(v.check_range(f64::NAN).unwrap_err().contains("NaN"));
    }
}
