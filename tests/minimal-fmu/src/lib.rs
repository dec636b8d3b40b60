//! A first-order lag as an FMU: dx/dt = (u - x) / tau, x(0) = x0, exact
//! over each step with u held. [`Lag`] at t = 0 is also the configuration.

use hsi_walker::fmi::framework::*;
use std::sync::LazyLock;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lag {
    tau: f64,
    u: f64,
    t: f64,
    x: f64,
}

static TABLE: LazyLock<Table<Lag, Lag>> = LazyLock::new(|| {
    let rate = |l: &Lag| (l.u - l.x) / l.tau;
    let rows = vec![
        Row::parameter_at("x0", "m", Range::ANY, "x(0)", |c: &mut Lag| &mut c.x),
        Row::parameter_at("tau", "s", Range::POSITIVE, "Lag", |c: &mut Lag| &mut c.tau),
        Row::input_at("u", "m", Range::ANY, "Target of x", |c: &mut Lag| &mut c.u),
        Row::output("x", "m", "Lagging value", |l: &Lag| l.x)
            .derivatives(vec![read(rate), read(move |l| -rate(l) / l.tau)]),
    ];
    let (tau, u, t, x) = (0.5, 0.0, 0.0, 1.0);
    Table::new(Lag { tau, u, t, x }, rows)
});

pub static LAG: ModelKind = ModelKind::of::<Lag>();
hsi_walker::export_fmi2!(Registry::new(&[&LAG]));

impl Physics for Lag {
    const NAME: &'static str = "Lag";
    type Config = Lag;
    type Outputs = Lag;
    type Marks = ();
    fn table() -> &'static Table<Lag, Lag> {
        &TABLE
    }
    fn build(config: &Lag, _: SolverOptions) -> Result<Self, ParamError> {
        Ok(*config)
    }
    fn apply(&mut self, _: &Lag, new: &Lag) -> Result<Vec<String>, String> {
        self.u = new.u;
        Ok(Vec::new())
    }
    fn advance_to(&mut self, t: f64) -> Result<(), String> {
        self.x = self.u + (self.x - self.u) * ((self.t - t) / self.tau).exp();
        self.t = t;
        Ok(())
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn outputs(&self, _: &InputsOf<Self>) -> Lag {
        *self
    }
    fn plain_state(&mut self) -> Vec<&mut f64> {
        vec![&mut self.t, &mut self.x]
    }
}
