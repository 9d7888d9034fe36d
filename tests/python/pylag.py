"""A first-order lag as a Python FMU, built by pythonfmu in the tests (tests/tests/pythonfmu.rs)."""

import math

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class PyLag(Fmi2Slave):
    author = "fmusyn tests"
    description = "A first-order lag y' = (k u - y) / tau, stepped exactly"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.y = 0.0
        self.k = 1.0
        self.tau = 0.5
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("y", causality=Fmi2Causality.output))
        self.register_variable(Real("k", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))
        self.register_variable(Real("tau", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))

    def do_step(self, current_time, step_size):
        self.y += (self.k * self.u - self.y) * (1.0 - math.exp(-step_size / self.tau))
        return True
