//! [`Fmu`]: any model's values, physics and outputs behind the one
//! [`FmuModel`] the glue drives.
//!
//! Values are checked in two stages. Each value on its own must lie in its
//! variable's range; this is checked when it is set. Combinations (e.g.
//! `gait.speed_dip <= gait.peak_speed`) are checked by the physics: while
//! stepping, every set is checked at once on a copy of the physics and
//! refused as a whole if the result is not valid; before the end of
//! initialization, values may be set in any order and the physics checks
//! the whole configuration when it is built (at the latest at
//! `fmi2ExitInitializationMode`).

use super::checks::{check_range, check_settable, check_tolerance, listing, lookup, Phase};
use super::model::{FmuModel, SetReport};
use super::physics::{InputsOf, Physics};
use super::table::{Access, Derivatives, Row, Table};
use super::variable::{Causality, ValueType, Variable};
use crate::fmi::codec::{Reader, Writer};
use crate::physics::SolverOptions;

/// One instance of the model with physics `P`.
#[derive(Clone, Debug)]
pub struct Fmu<P: Physics> {
    /// The model's table: [`Physics::table`], or one made at run time for
    /// the data the model was instantiated with (a deck file).
    table: &'static Table<P::Config, P::Outputs>,
    inputs: InputsOf<P>,
    tolerance: f64,
    /// Built from `inputs`; `None` while the configuration is not valid.
    physics: Option<P>,
    /// Inputs were set since the physics last took them.
    touched: bool,
    cache: Option<P::Outputs>,
}

fn options(tolerance: f64) -> SolverOptions {
    SolverOptions { tolerance }
}

impl<P: Physics> Fmu<P> {
    /// The model at its start values.
    pub fn new() -> Result<Self, String> {
        Self::with_table(P::table())
    }

    /// The model of `table` at its start values.
    pub fn with_table(table: &'static Table<P::Config, P::Outputs>) -> Result<Self, String> {
        let inputs = InputsOf::<P>::start(table, P::INTERPOLATES_INPUTS);
        let tolerance = SolverOptions::DEFAULT_TOLERANCE;
        let physics = P::build(inputs.config(), options(tolerance)).map_err(|e| e.to_string())?;
        Ok(Self {
            table,
            inputs,
            tolerance,
            physics: Some(physics),
            touched: true,
            cache: None,
        })
    }

    fn variables(&self) -> &'static [Variable] {
        self.table.variables()
    }

    fn row(
        &self,
        vr: u32,
        expected: ValueType,
    ) -> Result<&'static Row<P::Config, P::Outputs>, String> {
        lookup(self.variables(), vr, expected)?;
        Ok(self.table.row(vr).expect("looked up"))
    }

    /// Rebuilds the physics from the values; why not, if it cannot.
    fn rebuild(&mut self) -> Option<String> {
        self.cache = None;
        self.touched = true;
        match P::build(self.inputs.config(), options(self.tolerance)) {
            Ok(physics) => {
                self.physics = Some(physics);
                None
            }
            Err(e) => {
                self.physics = None;
                Some(e.to_string())
            }
        }
    }

    /// Before the end of initialization: takes `candidate` and rebuilds if
    /// anything changed.
    fn configure(&mut self, candidate: InputsOf<P>) -> SetReport {
        let unchanged = candidate == self.inputs && self.physics.is_some();
        self.inputs = candidate;
        SetReport {
            messages: Vec::new(),
            incomplete: if unchanged { None } else { self.rebuild() },
        }
    }

    fn ready(&mut self) -> Result<&mut P, String> {
        if self.physics.is_none() {
            if let Some(e) = self.rebuild() {
                return Err(e);
            }
        }
        Ok(self.physics.as_mut().expect("just built"))
    }

    /// Hands the inputs set since the last hand-over to the physics.
    fn sync_inputs(&mut self) -> Result<(), String> {
        if self.touched {
            let inputs = self.inputs.clone();
            self.ready()?.prepare_step(&inputs)?;
            self.touched = false;
        }
        Ok(())
    }

    fn outputs(&mut self) -> Result<&P::Outputs, String> {
        if self.cache.is_none() {
            self.ready()?;
            self.sync_inputs()?;
            let inputs = &self.inputs;
            let physics = self.physics.as_ref().expect("built");
            self.cache = Some(physics.outputs(inputs));
        }
        Ok(self.cache.as_ref().expect("just filled"))
    }

    /// The output derivative of `order` of a Real output row.
    fn derivative(&mut self, row: &Row<P::Config, P::Outputs>, order: i32) -> Option<f64> {
        let Access::RealOutput(get) = &row.access else {
            return None;
        };
        let k = usize::try_from(order)
            .ok()
            .filter(|k| (1..=2).contains(k))?;
        match &row.derivatives {
            Derivatives::Zero => return Some(0.0),
            Derivatives::Exact(exact) if k <= exact.len() => {
                return self.outputs().ok().map(|o| exact[k - 1](o));
            }
            _ => {}
        }
        let physics = self.physics.as_ref()?;
        physics
            .output_rates(&self.inputs, order)
            .map(|rates| get(&rates))
    }

    /// Reads what [`FmuModel::write`] wrote, checking every value and
    /// rebuilding the physics from the parameters before restoring its
    /// dynamic state.
    pub fn read(input: &mut Reader<'_>) -> Result<Self, String> {
        Self::read_with(P::table(), input)
    }

    /// [`Fmu::read`] for the model of `table`.
    pub fn read_with(
        table: &'static Table<P::Config, P::Outputs>,
        input: &mut Reader<'_>,
    ) -> Result<Self, String> {
        let invalid = |e: String| format!("serialized state is invalid: {e}");
        let variables = table.variables();
        let start = InputsOf::<P>::start(table, P::INTERPOLATES_INPUTS);
        let inputs = InputsOf::<P>::read(input, start, |vr, value| {
            check_range(&variables[vr as usize], value).map_err(invalid)
        })?;
        let tolerance = input.finite("tolerance")?;
        check_tolerance(tolerance).map_err(invalid)?;
        let touched = input.bool("inputs touched")?;
        let physics = if input.bool("simulation present")? {
            let mut physics = P::build(inputs.config(), options(tolerance))
                .map_err(|e| invalid(e.to_string()))?;
            physics
                .read_state(input.blob("simulation state")?)
                .map_err(|e| e.to_string())?;
            physics.check_restored(inputs.config()).map_err(invalid)?;
            Some(physics)
        } else {
            None
        };
        Ok(Self {
            table,
            inputs,
            tolerance,
            physics,
            touched,
            cache: None,
        })
    }
}

/// The outputs that have derivatives, for error messages.
fn available(variables: &[Variable], orders: &[i32]) -> String {
    let names = |order: i32| {
        variables
            .iter()
            .zip(orders)
            .filter(|(v, &o)| v.causality == Causality::Output && o == order)
            .map(|(v, _)| v.name)
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "Output derivatives are available up to order 2 for {} and up to order 1 for {}",
        names(2),
        names(1)
    )
}

impl<P: Physics> FmuModel for Fmu<P> {
    fn clone_box(&self) -> Box<dyn FmuModel> {
        Box::new(self.clone())
    }

    fn time(&self) -> f64 {
        self.physics.as_ref().map_or(0.0, P::time)
    }

    fn simulation_time(&self) -> Option<f64> {
        self.physics.as_ref().map(P::time)
    }

    fn tolerance(&self) -> f64 {
        self.tolerance
    }

    fn set_tolerance(&mut self, tolerance: f64) -> Result<(), String> {
        check_tolerance(tolerance)?;
        if tolerance.to_bits() != self.tolerance.to_bits() {
            self.tolerance = tolerance;
            self.rebuild();
        }
        Ok(())
    }

    fn ensure_ready(&mut self) -> Result<(), String> {
        self.ready().map(|_| ())
    }

    /// All values of one call are applied together or not at all: a
    /// refused value leaves every old value in force.
    fn set_reals(
        &mut self,
        vrs: &[u32],
        values: &[f64],
        phase: Phase,
    ) -> Result<SetReport, String> {
        let time = self.time();
        let mut candidate = self.inputs.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            let row = self.row(vr, ValueType::Real)?;
            check_settable(&row.variable, phase)?;
            check_range(&row.variable, value)?;
            if let Access::Real { set, .. } = &row.access {
                set(candidate.config_mut(), value);
            }
            candidate.anchor(vr, time);
        }
        if phase == Phase::Configuring {
            return Ok(self.configure(candidate));
        }
        let old = self.inputs.config().clone();
        let mut trial = self.ready()?.clone();
        let messages = trial.apply(&old, candidate.config()).map_err(|e| {
            format!(
                "{e} (refused: {}; the old values stay)",
                listing(self.variables(), vrs, values)
            )
        })?;
        self.physics = Some(trial);
        self.inputs = candidate;
        self.touched = true;
        self.cache = None;
        Ok(SetReport {
            messages,
            incomplete: None,
        })
    }

    fn set_booleans(
        &mut self,
        vrs: &[u32],
        values: &[bool],
        phase: Phase,
    ) -> Result<SetReport, String> {
        let mut candidate = self.inputs.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            let row = self.row(vr, ValueType::Boolean)?;
            check_settable(&row.variable, phase)?;
            if let Access::Flag { set, .. } = &row.access {
                set(candidate.config_mut(), value);
            }
        }
        Ok(self.configure(candidate))
    }

    fn set_integers(
        &mut self,
        vrs: &[u32],
        values: &[i32],
        phase: Phase,
    ) -> Result<SetReport, String> {
        let mut candidate = self.inputs.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            let row = self.row(vr, ValueType::Integer)?;
            check_settable(&row.variable, phase)?;
            if let Access::Integer { set, .. } = &row.access {
                set(candidate.config_mut(), value);
            }
        }
        Ok(self.configure(candidate))
    }

    fn get_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String> {
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            *value = match &self.row(vr, ValueType::Real)?.access {
                Access::Real { get, .. } => get(self.inputs.config()),
                Access::RealOutput(get) => get(self.outputs()?),
                _ => unreachable!("a Real row has a Real accessor"),
            };
        }
        Ok(())
    }

    fn get_integers(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), String> {
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            *value = match &self.row(vr, ValueType::Integer)?.access {
                Access::Integer { get, .. } => get(self.inputs.config()),
                Access::IntegerOutput(get) => {
                    i32::try_from(get(self.outputs()?)).unwrap_or(i32::MAX)
                }
                _ => unreachable!("an Integer row has an Integer accessor"),
            };
        }
        Ok(())
    }

    fn get_booleans(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), String> {
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            *value = match &self.row(vr, ValueType::Boolean)?.access {
                Access::Flag { get, .. } => get(self.inputs.config()),
                Access::BooleanOutput(get) => get(self.outputs()?),
                _ => unreachable!("a Boolean row has a Boolean accessor"),
            };
        }
        Ok(())
    }

    fn advance_to(&mut self, time: f64) -> Result<Vec<String>, String> {
        // The marks, not the outputs: those are computed when read.
        self.ready()?;
        self.sync_inputs()?;
        let marks = |fmu: &Self| fmu.physics.as_ref().expect("built").marks(&fmu.inputs);
        let before = marks(self);
        self.cache = None;
        self.ready()?.advance_to(time)?;
        Ok(P::events(&before, &marks(self), time))
    }

    fn refresh(&mut self) -> Result<(), String> {
        self.outputs().map(|_| ())
    }

    fn initialization_messages(&self) -> Vec<String> {
        self.physics
            .as_ref()
            .map(P::initialization_messages)
            .unwrap_or_default()
    }

    fn output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<(), String> {
        let table = self.table;
        for ((&vr, &order), value) in vrs.iter().zip(orders).zip(values.iter_mut()) {
            let row = self.row(vr, ValueType::Real)?;
            let name = row.variable.name;
            let orders = table.derivative_orders(P::OUTPUT_RATE_ORDER);
            if row.variable.causality != Causality::Output {
                return Err(format!(
                    "{name} is not an output; output derivatives exist only for outputs. {}",
                    available(self.variables(), &orders)
                ));
            }
            self.outputs()?;
            *value = self.derivative(row, order).ok_or_else(|| {
                let own = match orders[vr as usize] {
                    0 => format!("{name} has no output derivatives"),
                    max => format!("{name} has output derivatives of order 1 to {max}"),
                };
                format!(
                    "no derivative of order {order} of {name}: {own}. {}",
                    available(self.variables(), &orders)
                )
            })?;
        }
        Ok(())
    }

    fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<(), String> {
        if !P::INTERPOLATES_INPUTS {
            return Err(
                "input derivatives are not used (canInterpolateInputs is false): each input \
                 keeps the value set by fmi2SetReal until it is set again"
                    .to_owned(),
            );
        }
        let time = self.time();
        let mut candidate = self.inputs.clone();
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            let var = &self.row(vr, ValueType::Real)?.variable;
            if var.causality != Causality::Input {
                return Err(format!(
                    "{} is not an input; input derivatives exist only for inputs",
                    var.name
                ));
            }
            if !(order == 1 || order == 2) {
                return Err(format!(
                    "derivative order {order} of {} is not supported: orders 1 and 2 are",
                    var.name
                ));
            }
            if !value.is_finite() {
                return Err(format!(
                    "derivative of order {order} of {} = {value} is not finite",
                    var.name
                ));
            }
            candidate.set_derivative(vr, order as usize, value, time);
        }
        self.inputs = candidate;
        self.touched = true;
        self.cache = None;
        Ok(())
    }

    fn write(&self, out: &mut Writer) {
        self.inputs.write(out);
        out.f64(self.tolerance);
        out.bool(self.touched);
        out.bool(self.physics.is_some());
        if let Some(physics) = &self.physics {
            let mut state = Vec::new();
            physics.write_state(&mut state);
            out.blob(&state);
        }
    }
}
