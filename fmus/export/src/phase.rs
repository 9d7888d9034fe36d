//! The FMI 2.0 instance state machine: which call is allowed in which state.

/// The state of an instance (FMI 2.0 sections 3.2.3 and 4.2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    /// Model Exchange only.
    EventMode,
    /// Model Exchange only.
    ContinuousTimeMode,
    /// Co-Simulation only.
    StepComplete,
    Terminated,
    /// After a call returned fmi2Error: only inspection, reset and free are allowed.
    Error,
    /// After fmi2Fatal: only free is allowed.
    Fatal,
}

/// The fmi2 functions whose permission depends on the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetValues,
    SetValues,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializeFmuState,
    DeserializeFmuState,
    DirectionalDerivative,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetContinuousStates,
    GetNominals,
    InputDerivatives,
    OutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

impl Phase {
    /// Whether `call` is allowed in this state.
    pub fn allows(self, call: Call) -> bool {
        use Phase::*;
        let after_init = matches!(
            self,
            InitializationMode | EventMode | ContinuousTimeMode | StepComplete | Terminated | Error
        );
        match call {
            Call::SetDebugLogging | Call::FreeFmuState | Call::SerializeFmuState => self != Fatal,
            Call::Reset => self != Fatal,
            Call::SetupExperiment | Call::EnterInitializationMode => self == Instantiated,
            Call::ExitInitializationMode => self == InitializationMode,
            Call::Terminate => matches!(self, EventMode | ContinuousTimeMode | StepComplete),
            Call::GetValues | Call::DirectionalDerivative => after_init,
            Call::SetValues => matches!(
                self,
                Instantiated | InitializationMode | EventMode | ContinuousTimeMode | StepComplete
            ),
            Call::GetFmuState | Call::SetFmuState | Call::DeserializeFmuState => {
                self == Instantiated || after_init
            }
            Call::EnterEventMode => matches!(self, EventMode | ContinuousTimeMode),
            Call::NewDiscreteStates | Call::EnterContinuousTimeMode => self == EventMode,
            Call::CompletedIntegratorStep | Call::SetContinuousStates => self == ContinuousTimeMode,
            Call::SetTime => matches!(self, EventMode | ContinuousTimeMode),
            Call::GetDerivatives | Call::GetContinuousStates => matches!(
                self,
                InitializationMode | EventMode | ContinuousTimeMode | Terminated | Error
            ),
            Call::GetNominals => {
                matches!(
                    self,
                    Instantiated | EventMode | ContinuousTimeMode | Terminated | Error
                )
            }
            Call::InputDerivatives => {
                matches!(self, Instantiated | InitializationMode | StepComplete)
            }
            Call::OutputDerivatives => matches!(self, StepComplete | Terminated | Error),
            Call::DoStep => self == StepComplete,
            // No step is ever pending: doStep always completes synchronously.
            Call::CancelStep => false,
            Call::GetStatus => matches!(self, StepComplete | Terminated),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lifecycle_permissions() {
        assert!(Phase::Instantiated.allows(Call::SetupExperiment));
        assert!(!Phase::StepComplete.allows(Call::SetupExperiment));
        assert!(!Phase::Instantiated.allows(Call::DoStep));
        assert!(Phase::StepComplete.allows(Call::DoStep));
        assert!(!Phase::Terminated.allows(Call::DoStep));
        assert!(Phase::Error.allows(Call::GetValues));
        assert!(!Phase::Error.allows(Call::SetValues));
        assert!(Phase::Error.allows(Call::Reset));
        assert!(!Phase::Fatal.allows(Call::Reset));
        assert!(!Phase::StepComplete.allows(Call::SetContinuousStates));
    }
}
