//! What the solver sees of a design problem: a function that evaluates a design and gives
//! the linear pieces of its tangent model. It never sees an FMU.

/// One linear piece of the tangent model: `value + grad . h` approximates a violation (or
/// the objective).
#[derive(Clone, Debug, PartialEq)]
pub struct Piece {
    pub value: f64,
    pub grad: Vec<f64>,
    /// Whether the piece belongs to the hard constraints `g` rather than to `f`.
    pub hard: bool,
}

/// What the solver reads of an evaluated design.
pub trait Evaluated: Clone {
    /// The design.
    fn kappa(&self) -> &[f64];
    /// The objective: the soft violation, or a smooth objective.
    fn f(&self) -> f64;
    /// The hard violation (signed), if there are hard constraints.
    fn g(&self) -> Option<f64>;
    /// Whether `f` is a smooth objective rather than a violation.
    fn smooth(&self) -> bool;

    /// The largest violation over all constraints (0 when all are met).
    fn max_violation(&self) -> f64 {
        max_violation(self.f(), self.g(), self.smooth())
    }
}

/// The largest violation of a design with objective `f`, hard violation `g` and `f` smooth
/// or not: 0 when every constraint is met.
pub fn max_violation(f: f64, g: Option<f64>, smooth: bool) -> f64 {
    let soft = if smooth { 0.0 } else { f };
    soft.max(g.unwrap_or(0.0)).max(0.0)
}

/// A design problem as Algorithm 1 sees it.
pub trait DesignFunction {
    /// An evaluated design, with whatever the caller reports of it.
    type Point: Evaluated;
    /// Why a design cannot be evaluated (an FMU error, a NaN, a lost worker).
    type Error: std::error::Error;

    /// The design `kappa` evaluated.
    fn evaluate(&self, kappa: &[f64]) -> Result<Self::Point, Self::Error>;

    /// The design `kappa` evaluated, with the pieces of its tangent model.
    fn linearize(&self, kappa: &[f64]) -> Result<(Self::Point, Vec<Piece>), Self::Error>;

    /// The pieces of the tangent model at a design already evaluated (the line search's
    /// accepted trial), with the point as [`DesignFunction::linearize`] gives it. A
    /// function may reuse what `point` holds; by default it evaluates the design again.
    fn linearize_at(&self, point: Self::Point) -> Result<(Self::Point, Vec<Piece>), Self::Error> {
        self.linearize(point.kappa())
    }

    /// Evaluations spent so far (simulations, for an FMU), for the history.
    fn simulations(&self) -> usize;
}
