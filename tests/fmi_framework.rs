//! A minimal model on the framework: a decaying quantity x(t) = x0 e^(-t/tau)
//! declared in a few rows, described, instantiated, stepped and saved, with
//! the framework's defaults for everything else (description texts, input
//! hand-over, the codec of a state of a few Reals). It counts the times
//! its outputs are computed and reports each whole second it enters, to
//! show that the outputs are computed only when read and that the events
//! come from the marks.

use hsi_walker::fmi::codec::{Reader, Writer};
use hsi_walker::fmi::framework::fmu::Fmu;
use hsi_walker::fmi::framework::*;
use std::cell::Cell;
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
    /// How many times the outputs were computed.
    outputs_made: Cell<u32>,
}

/// `x`, and how many times the outputs were computed, this one included.
type Outputs = (f64, f64);

static TABLE: LazyLock<Table<Config, Outputs>> = LazyLock::new(|| {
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
            Row::output("x", "m", "x0 exp(-t/tau)", |o: &Outputs| o.0).derivatives(vec![]),
            Row::output("made", "1", "Outputs computed so far", |o: &Outputs| o.1)
                .derivatives(vec![]),
        ],
    )
});
static KIND: ModelKind = ModelKind::of::<Decay>();

impl Physics for Decay {
    const NAME: &'static str = "Decay";
    type Config = Config;
    type Outputs = Outputs;
    /// The whole seconds elapsed.
    type Marks = u64;
    fn table() -> &'static Table<Config, Outputs> {
        &TABLE
    }
    fn build(config: &Config, _: SolverOptions) -> Result<Self, ParamError> {
        Ok(Self {
            config: *config,
            t: 0.0,
            outputs_made: Cell::new(0),
        })
    }
    fn advance_to(&mut self, t: f64) -> Result<(), String> {
        self.t = t;
        Ok(())
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn outputs(&self, _: &InputsOf<Self>) -> Outputs {
        self.outputs_made.set(self.outputs_made.get() + 1);
        let x = self.config.x0 * (-self.t / self.config.tau).exp();
        (x, f64::from(self.outputs_made.get()))
    }
    fn marks(&self, _: &InputsOf<Self>) -> u64 {
        self.t as u64
    }
    fn events(before: &u64, after: &u64, time: f64) -> Vec<String> {
        (before != after)
            .then(|| format!("second {after} began by t = {time}"))
            .into_iter()
            .collect()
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
fn outputs_are_computed_when_first_read_and_events_come_from_the_marks() {
    let mut model = Fmu::<Decay>::new().unwrap();
    let mut messages = Vec::new();
    for k in 1..=5 {
        messages.extend(model.advance_to(0.5 * f64::from(k)).unwrap());
    }
    assert_eq!(
        messages,
        ["second 1 began by t = 1", "second 2 began by t = 2"]
    );
    // Five steps, no output computed: the first read computes them once.
    let mut values = [0.0; 2];
    model.get_reals(&[2, 3], &mut values).unwrap();
    assert_eq!(values, [(-2.5f64 / 2.0).exp(), 1.0]);
    model.get_reals(&[3], &mut values[..1]).unwrap();
    assert_eq!(values[0], 1.0, "kept until the next step");
    model.advance_to(3.0).unwrap();
    model.get_reals(&[3], &mut values[..1]).unwrap();
    assert_eq!(values[0], 2.0, "made afresh after a step");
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
