//! A minimal model on the framework: a decaying quantity x(t) = x0 e^(-t/tau)
//! declared in a few rows, described, instantiated, stepped and saved, with
//! the framework's defaults for everything else (description texts, input
//! hand-over, the codec of a state of a few Reals).

use hsi_walker::fmi::codec::{Reader, Writer};
use hsi_walker::fmi::framework::fmu::Fmu;
use hsi_walker::fmi::framework::*;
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

impl Physics for Decay {
    const NAME: &'static str = "Decay";
    type Config = Config;
    type Outputs = f64;
    fn table() -> &'static Table<Config, f64> {
        &TABLE
    }
    fn build(config: &Config, _: SolverOptions) -> Result<Self, ParamError> {
        Ok(Self {
            config: *config,
            t: 0.0,
        })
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
    fn plain_state(&mut self) -> Vec<&mut f64> {
        vec![&mut self.t]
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

#[test]
fn the_default_codec_restores_a_plain_state_and_refuses_a_damaged_one() {
    let mut model = Fmu::<Decay>::new().unwrap();
    model.advance_to(1.5).unwrap();
    let mut out = Writer::new();
    model.write(&mut out);
    let bytes = out.into_bytes();
    let restored = Fmu::<Decay>::read(&mut Reader::new(&bytes)).unwrap();
    assert_eq!(restored.time(), 1.5);

    let mut physics = Decay::build(TABLE.start(), SolverOptions::default()).unwrap();
    let mut state = Vec::new();
    physics.write_state(&mut state);
    assert_eq!(state, 0.0f64.to_le_bytes());
    assert!(physics.read_state(&state[..7]).is_err());
    let longer = [state.as_slice(), &[0]].concat();
    assert!(physics.read_state(&longer).is_err());
    assert!(physics.read_state(&f64::NAN.to_le_bytes()).is_err());
    physics.read_state(&2.5f64.to_le_bytes()).unwrap();
    assert_eq!(physics.time(), 2.5);
}
