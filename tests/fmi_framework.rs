//! A minimal model on the framework: a decaying quantity x(t) = x0 e^(-t/tau)
//! declared in a few rows, described, instantiated and stepped.

use hsi_walker::fmi::framework::fmu::Fmu;
use hsi_walker::fmi::framework::*;
use hsi_walker::physics::{ParamError, SolverOptions, StateError};
use std::sync::LazyLock;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Config {
    x0: f64,
    tau: f64,
}

#[derive(Clone, Debug)]
struct Decay {
    config: Config,
    t: f64,
}

static TABLE: LazyLock<Table<Config, f64>> = LazyLock::new(|| {
    Table::new(
        Config { x0: 1.0, tau: 2.0 },
        vec![
            Row::parameter_at("x0", "m", Range::ANY, "Start value", |c: &mut Config| {
                &mut c.x0
            }),
            Row::parameter_at(
                "tau",
                "s",
                Range::POSITIVE,
                "Time constant",
                |c: &mut Config| &mut c.tau,
            ),
            Row::output("x", "m", "x0 exp(-t/tau)", |x: &f64| *x).derivatives(vec![]),
        ],
    )
});
static KIND: ModelKind = ModelKind::of::<Decay>();

impl Registered for Decay {
    fn kind() -> &'static ModelKind {
        &KIND
    }
}

impl Physics for Decay {
    const NAME: &'static str = "Decay";
    const INTERPOLATES_INPUTS: bool = false;
    type Config = Config;
    type Outputs = f64;
    fn table() -> &'static Table<Config, f64> {
        &TABLE
    }
    fn about() -> About {
        let text = String::new;
        About {
            description: "Exponential decay",
            default_experiment: text(),
            title: text(),
            documentation: text(),
            resources_readme: text(),
        }
    }
    fn build(config: &Config, _: SolverOptions) -> Result<Self, ParamError> {
        Ok(Self {
            config: *config,
            t: 0.0,
        })
    }
    fn apply(&mut self, _: &Config, _: &Config) -> Result<Vec<String>, String> {
        Ok(Vec::new())
    }
    fn advance_to(&mut self, t: f64) -> Result<(), String> {
        self.t = t;
        Ok(())
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn outputs(&self, _: &InputsOf<Self>) -> f64 {
        self.config.x0 * (-self.t / self.config.tau).exp()
    }
    fn write_state(&self, out: &mut Vec<u8>) {
        out.extend(self.t.to_le_bytes())
    }
    fn read_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        self.t = f64::from_le_bytes(bytes.try_into().expect("8 bytes"));
        Ok(())
    }
}

#[test]
fn a_minimal_model_is_described_and_steps() {
    let xml = (KIND.model_description)();
    assert!(
        xml.contains(KIND.guid()) && xml.contains("name=\"tau\""),
        "{xml}"
    );
    let mut model = Fmu::<Decay>::new().unwrap();
    assert!(model.set_reals(&[1], &[-1.0], Phase::Configuring).is_err());
    model
        .set_reals(&[0, 1], &[3.0, 0.5], Phase::Configuring)
        .unwrap();
    model.advance_to(1.0).unwrap();
    let mut x = [0.0];
    model.get_reals(&[2], &mut x).unwrap();
    assert_eq!(x[0], 3.0 * (-2.0f64).exp());
}
