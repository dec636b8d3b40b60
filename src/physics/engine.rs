//! The one engine: a modal deck carrying any number of internal walkers
//! (their eq. 14 solved with the deck, MODEL.md "Many walkers") heading
//! either way, people standing on it, plus the external loads of any number
//! of ports, advanced by a co-simulation master.
//!
//! The integrator works on `y = (eta, eta')` and never crosses a break: a
//! walker's start, a foot change, a walker's footprint crossing a kink of the
//! mode shapes, a port's announced change or its loaded footprint crossing a
//! kink. Two kinds are no breaks: the kink crossings of a walker with the
//! interaction off (its load, `B_j m_j (g - x_r'')`, does not see its
//! footprint), and, while the load depends on no state (no port, nobody
//! standing, no walker of the interaction on the deck), the starts and foot
//! changes of walkers with the interaction off: each is a jump of the load
//! by that walker's share after it less its share before, which the stepper
//! integrates exactly from the change on inside its step
//! ([`Forcing::jumps`]). A crowd's steps are then set by the deck and the
//! smooth part of the load, not by the spacing of its foot changes. Without ports its steps may reach past the requested time and the
//! state there comes from the dense output, so they do not depend on the
//! communication grid; with ports it lands on every communication point,
//! since the port loads are samples valid until the next one.
//!
//! A walker whose stance foot is off the deck loads nothing (its `B_j` is
//! zero, whatever its footprint does): while it walks towards the deck or
//! away from it, its foot changes and kink crossings are no breaks and it
//! is not evaluated, so a crowd arriving from far away costs nothing until
//! it steps on. The foot changes at which it steps on or off stay breaks.
//! Its schedule is then brought up to date lazily ([`Walker::at`]): it may
//! lag behind the integrator's node by foot changes stepped across.

use crate::physics::coupled::{influence, ModeCoefficients};
use crate::physics::deck::{KinkSide, ModalDeck, ModeSample};
use crate::physics::error::{ParamError, SimError};
use crate::physics::frozen::{FrozenLoad, Reuse};
use crate::physics::gait::Gait;
use crate::physics::heading::WalkerFrame;
use crate::physics::integrator::{SolverOptions, Statistics};
use crate::physics::loads::{ActiveWalker, Loading, Scratch};
use crate::physics::ports::{PortLoad, Ports};
use crate::physics::standing::StandingLoad;
use crate::physics::stepper::{Forcing, Stepper, DEGREE};
use crate::physics::walker::{validate_mass, StandingPerson, Walker, WalkerOnDeck};
use crate::physics::walker_breaks::{event_is_break, first_break, loads_deck};
use nalgebra::Vector3;
use std::cell::RefCell;

mod reads;
mod saved;

impl WalkerOnDeck {
    /// This walker's share of the right-hand side while its schedule is `walker`.
    fn active(
        &self,
        walker: &Walker,
        frame: WalkerFrame,
        deck: &ModalDeck,
        modes: &[ModeCoefficients],
        at_foot: &mut [ModeSample],
    ) -> ActiveWalker {
        ActiveWalker::new(walker, self.mass, &self.setup, frame, deck, modes, at_foot)
    }
}

/// The fraction of the proposed step within which the first foot change of
/// a walker moving freely makes the step take them as jumps.
const JUMP_REACH: f64 = 0.5;

/// A foot change (or start) of a walker whose share of the load does not
/// depend on the state, inside a step whose load does not either: the load
/// jumps by its share after the change less its share before, and the
/// stepper integrates that from the change on instead of stopping there.
#[derive(Clone, Copy, Debug)]
struct Jump {
    time: f64,
    walker: usize,
    /// The walker's share before: one of its shares ahead, or (`None`) the
    /// share of the step under way.
    before: Option<usize>,
    /// The walker's share after: one of its shares ahead.
    after: usize,
}

/// The load `u = eta'' - q` of the stepper at its nodes, from the
/// right-hand side of the deck with its walkers and ports.
struct StepLoads<'a> {
    loading: Loading<'a>,
    scratch: &'a mut Scratch,
    nodes: &'a mut [FrozenLoad],
    jumps: &'a [Jump],
    jump_times: &'a [f64],
    shares_ahead: &'a [Vec<ActiveWalker>],
    /// The break the step may land on.
    next_break: f64,
}

impl Forcing for StepLoads<'_> {
    /// A step starts and ends on its breaks: its first node takes the
    /// shapes on the side of a kink its footprints head into, its last the
    /// side they come from.
    fn prepare(&mut self, node: usize, t: f64) -> Result<(), SimError> {
        let side = match node {
            0 => KinkSide::Ahead,
            DEGREE => KinkSide::Behind,
            _ => KinkSide::Either,
        };
        // The first node is frozen afresh after a break, at the instant of
        // the last step's last: the walkers the break left alone are
        // taken over from there, if it landed on the break.
        let (first, rest) = self.nodes.split_at_mut(1);
        let (frozen, reuse) = match node {
            0 => (
                &mut first[0],
                rest.last().map_or(Reuse::Afresh, Reuse::From),
            ),
            DEGREE if t == self.next_break => (&mut rest[DEGREE - 1], Reuse::Keep),
            _ => (&mut rest[node - 1], Reuse::Afresh),
        };
        self.loading.freeze(t, side, frozen, reuse, self.scratch)
    }

    fn load(&mut self, node: usize, y: &[f64], u: &mut [f64]) -> Result<(), SimError> {
        let (eta, eta_dot) = y.split_at(u.len());
        self.loading
            .frozen_load(&self.nodes[node], eta, eta_dot, u, self.scratch)
    }

    fn depends_on_state(&self) -> bool {
        self.loading.depends_on_state()
    }

    fn jumps(&self) -> &[f64] {
        self.jump_times
    }

    fn jump_load(&mut self, jump: usize, t: f64, u: &mut [f64]) -> Result<(), SimError> {
        let Jump {
            walker,
            before,
            after,
            ..
        } = self.jumps[jump];
        let ahead = &self.shares_ahead[walker];
        let before = before.map_or(&self.loading.walkers[walker], |i| &ahead[i]);
        u.fill(0.0);
        ahead[after].add_free_load(t, 1.0, u);
        before.add_free_load(t, -1.0, u);
        Ok(())
    }
}

/// What takes the deck's modal accelerations on a fixed grid of instants
/// while the engine advances ([`Engine::advance_sampling`]).
pub trait ModalSampler {
    /// The next instant due (s).
    fn next_time(&self) -> f64;
    /// The sampling interval (s): samples due up to a millionth of it after
    /// the target are taken with the target's, so that a communication
    /// point a rounding error short of a sample instant still sees it.
    fn interval(&self) -> f64;
    /// `eta''` at [`ModalSampler::next_time`]; the next instant is then due.
    fn take(&mut self, eta_ddot: &[f64]);
}

/// A walker's kink crossings in one step of its schedule: the instants
/// its footprint crosses a kink of the mode shapes, found once per step
/// (from the step's start, so that they depend on the schedule only).
#[derive(Clone, Debug, Default)]
struct Crossings {
    /// The schedule they were found for; `None`: to be found.
    schedule: Option<Walker>,
    /// Whether the walker loads the deck in that step.
    loads_deck: bool,
    times: Vec<f64>,
}

impl Crossings {
    /// Brings the crossings up to `walker`'s current step.
    fn update(&mut self, walker: &Walker, frame: &WalkerFrame, deck: &ModalDeck, kinks: &[f64]) {
        if self.schedule == Some(*walker) {
            return;
        }
        self.schedule = Some(*walker);
        self.loads_deck = loads_deck(frame, deck, walker);
        self.times.clear();
        if self.loads_deck {
            let step = walker.current_step();
            self.times.extend(
                (kinks.iter()).filter_map(|&x| step.time_reaching(frame.x(x), step.start_time)),
            );
        }
    }
}

/// The engine's state at one instant, as its outputs see it: `(eta, eta')`
/// and every walker's schedule as it stands then.
#[derive(Clone, Debug)]
pub struct Instant {
    pub time: f64,
    pub y: Vec<f64>,
    pub walkers: Vec<Walker>,
}

/// The deck with its walkers and ports (see the module documentation).
#[derive(Clone, Debug)]
pub struct Engine {
    deck: ModalDeck,
    coefficients: Vec<ModeCoefficients>,
    kinks: Vec<f64>,
    options: SolverOptions,
    push_through: bool,
    /// Each walker's own frame on the deck.
    frames: Vec<WalkerFrame>,
    /// Each walker's next event that is a break ([`first_break`]), valid
    /// while after the node; NaN to be found afresh.
    event_breaks: Vec<f64>,
    /// Each walker's kink crossings in its current step, for the schedule
    /// they were found for.
    crossings: Vec<Crossings>,
    standing: Vec<StandingLoad>,
    // Dynamic state: everything below is saved by `write_state`.
    walkers: Vec<WalkerOnDeck>,
    ports: Ports,
    /// The instant the master has reached (`<=` the stepper's node).
    time: f64,
    stepper: Stepper,
    // Derived from the schedules at the node: each walker's share of the
    // step under way.
    active: Vec<ActiveWalker>,
    scratch: Scratch,
    /// Work space of the reads, which take `&self` (its contents carry
    /// nothing from one use to the next).
    read_scratch: RefCell<Scratch>,
    /// The stepper's nodes, frozen once per step.
    frozen: Vec<FrozenLoad>,
    /// The jumps the step under way may meet, by time.
    jumps: Vec<Jump>,
    jump_times: Vec<f64>,
    /// Each walker's shares after the changes of its load that `jumps`
    /// holds, in order: kept from step to step while they stay ahead, so
    /// that each is made once (a share depends only on its schedule and
    /// mass, so keeping it changes no result).
    shares_ahead: Vec<Vec<ActiveWalker>>,
}

impl Engine {
    /// The deck at rest at `t = 0` with `walkers` and `ports` unloaded ports.
    pub fn new(
        deck: ModalDeck,
        walkers: Vec<WalkerOnDeck>,
        ports: usize,
        options: SolverOptions,
    ) -> Result<Self, ParamError> {
        Self::with_standing(deck, walkers, &[], 0.0, ports, options)
    }

    /// The deck at rest at `t = 0` with `walkers`, `standing` people in
    /// gravity `gravity` (m/s^2) and `ports` unloaded ports.
    pub fn with_standing(
        deck: ModalDeck,
        walkers: Vec<WalkerOnDeck>,
        standing: &[StandingPerson],
        gravity: f64,
        ports: usize,
        options: SolverOptions,
    ) -> Result<Self, ParamError> {
        options.validate()?;
        let n = deck.mode_count();
        let coefficients = ModeCoefficients::of_deck(&deck);
        let standing = (standing.iter().enumerate())
            .map(|(i, person)| StandingLoad::new(i, person, gravity, &deck, &coefficients))
            .collect::<Result<Vec<_>, _>>()?;
        let frames = (walkers.iter())
            .map(|w| WalkerFrame::new(w.setup.direction, deck.shapes()))
            .collect();
        Ok(Self {
            kinks: deck.shapes().kinks_along_x(),
            options,
            push_through: true,
            event_breaks: vec![f64::NAN; walkers.len()],
            crossings: vec![Crossings::default(); walkers.len()],
            frames,
            standing,
            active: Vec::new(),
            scratch: Scratch::new(n),
            read_scratch: RefCell::new(Scratch::new(n)),
            frozen: vec![FrozenLoad::default(); DEGREE + 1],
            jumps: Vec::new(),
            jump_times: Vec::new(),
            shares_ahead: vec![Vec::new(); walkers.len()],
            walkers,
            ports: Ports::new(ports, n),
            time: 0.0,
            stepper: Stepper::new(&coefficients, options.tolerance),
            coefficients,
            deck,
        })
    }

    /// Whether one walker with nobody standing and no ports uses eq. (14)'s
    /// 3x3 push-through form (the default) or the dense `n_m x n_m` solve.
    pub fn set_push_through(&mut self, allowed: bool) {
        self.push_through = allowed;
        self.stepper.invalidate_derivative();
    }

    pub fn deck(&self) -> &ModalDeck {
        &self.deck
    }

    pub fn options(&self) -> SolverOptions {
        self.options
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn statistics(&self) -> Statistics {
        self.stepper.statistics()
    }

    pub fn walkers(&self) -> &[WalkerOnDeck] {
        &self.walkers
    }

    pub fn ports(&self) -> &Ports {
        &self.ports
    }

    /// Walker `j` as it stands at `time()`: at a foot change the new step.
    pub fn walker_now(&self, j: usize) -> Walker {
        self.walkers[j].walker.at(self.time)
    }

    /// How walker `j`'s own frame lies on the deck.
    pub fn frame(&self, j: usize) -> &WalkerFrame {
        &self.frames[j]
    }

    /// The standing people's shares of the deck's equations.
    pub fn standing(&self) -> &[StandingLoad] {
        &self.standing
    }

    /// Whether walker `j` loads the deck at `time()`: started, its stance
    /// foot on the deck.
    pub fn walker_on_deck(&self, j: usize) -> bool {
        loads_deck(&self.frames[j], &self.deck, &self.walker_now(j))
    }

    /// Puts the deck at `t = 0` at rest in static equilibrium under the
    /// weight of the walkers whose stance foot is on it and of the standing
    /// people: "Many walkers" (MODEL.md) with `eta'' = eta' = 0` and no
    /// reference acceleration, `Omega^2 eta = sum_j B_j m_j g`, mode by mode
    /// since `K` is diagonal. A crowd already on the deck at the start then
    /// sets off no step response of its weight, only what its walking adds.
    /// Refused once the run has begun.
    pub fn start_in_static_equilibrium(&mut self) -> Result<(), SimError> {
        if self.time != 0.0 || self.stepper.node_time() != 0.0 {
            return Err(SimError::AlreadyStarted { time: self.time });
        }
        let n = self.deck.mode_count();
        let mut generalised = vec![0.0; n];
        let mut at_foot = vec![ModeSample::default(); n];
        let mut rows = vec![Vector3::zeros(); n];
        for j in 0..self.walkers.len() {
            if !self.walker_on_deck(j) {
                continue;
            }
            let walker = &self.walkers[j];
            let [x, y] = self.frames[j].stance_foot(&self.walker_now(j).current_step());
            self.deck.shapes().evaluate(x, y, &mut at_foot);
            influence(&self.coefficients, &at_foot, &mut rows);
            let weight = Vector3::new(0.0, 0.0, -walker.setup.gravity * walker.mass);
            for (g, row) in generalised.iter_mut().zip(&rows) {
                *g += row.dot(&weight);
            }
        }
        for person in &self.standing {
            for (g, row) in generalised.iter_mut().zip(&person.rows) {
                *g += row.dot(&person.weight);
            }
        }
        let mut y = vec![0.0; 2 * n];
        for ((eta, g), mode) in y.iter_mut().zip(&generalised).zip(&self.coefficients) {
            *eta = g / mode.omega_squared;
        }
        self.stepper.start_from(&y);
        Ok(())
    }

    /// A new mass of walker `j` acts from the current instant on.
    pub fn set_mass(&mut self, j: usize, mass: f64) -> Result<(), ParamError> {
        validate_mass(mass)?;
        if mass.to_bits() != self.walkers[j].mass.to_bits() {
            self.restart_now();
            self.walkers[j].mass = mass;
        }
        Ok(())
    }

    /// A new gait of walker `j` acts from its next foot change (MODEL.md,
    /// "Inputs that change during a run"); before the start it is the first
    /// step's gait. A value that is not a gait is refused and the old stays.
    pub fn set_gait(&mut self, j: usize, gait: Gait) -> Result<(), ParamError> {
        gait.validate()?;
        let stored = self.walkers[j].walker;
        let now = stored.at(self.time);
        if now.next_event_time() < self.stepper.node_time() {
            // The integrator stepped across foot changes of this walker off
            // the deck that the new gait moves: go back to now.
            self.restart_now();
        }
        self.walkers[j].walker = now;
        self.event_breaks[j] = f64::NAN;
        if self.walkers[j].request_gait(self.time, gait)? || now != stored {
            self.stepper.invalidate_derivative();
        }
        Ok(())
    }

    /// New port loads, sampled now, one per port; on error nothing changes.
    pub fn set_loads(&mut self, loads: &[PortLoad]) -> Result<(), ParamError> {
        if loads.len() != self.ports.len() {
            return Err(ParamError::new(
                "walker ports",
                loads.len() as f64,
                format!("{} (one load per port)", self.ports.len()),
            ));
        }
        Ports::validate(loads)?;
        if self
            .ports
            .set(loads, self.time, &self.deck, &self.coefficients)
        {
            self.restart_now();
        }
        Ok(())
    }

    /// Moves the node back to `time()` for an input that acts from now on.
    /// A walker moving freely keeps its schedule as at the start of the last
    /// step until the next step takes the foot changes that one took as
    /// jumps. The restart loses that start, so the schedules take their
    /// changes now, up to the new node: they then stand as after any other
    /// step, and a state saved now can be restored.
    fn restart_now(&mut self) {
        self.stepper.restart_at(self.time);
        self.take_events();
    }

    /// Advances the coupled state to `t_end >= time()`.
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), SimError> {
        if !(t_end.is_finite() && t_end >= self.time) {
            return Err(SimError::BadTarget {
                current: self.time,
                target: t_end,
            });
        }
        while self.stepper.node_time() < t_end {
            self.integrate_one_step(t_end)?;
        }
        self.time = t_end;
        Ok(())
    }

    /// [`Engine::advance_to`], handing `sampler` `eta''` at every instant
    /// it asks for up to `t_end`, from the stepper's dense output
    /// ([`Stepper::acceleration_at`]); an instant due at the node before
    /// the first step is evaluated exactly. The instants do not depend on
    /// how the advance is divided into calls, nor the values on the
    /// communication grid (the steps do not, without ports). With ports the
    /// integrator lands on `t_end`, and instants after it wait for the next
    /// call.
    pub fn advance_sampling(
        &mut self,
        t_end: f64,
        sampler: &mut impl ModalSampler,
    ) -> Result<(), SimError> {
        if !(t_end.is_finite() && t_end >= self.time) {
            return Err(SimError::BadTarget {
                current: self.time,
                target: t_end,
            });
        }
        let reach = t_end + 1e-6 * sampler.interval();
        let n = self.coefficients.len();
        let (mut y, mut eta_ddot) = (vec![0.0; 2 * n], vec![0.0; n]);
        loop {
            while sampler.next_time() <= reach.min(self.stepper.node_time()) {
                let t = sampler.next_time();
                if !(self.stepper).acceleration_at(t, sampler.interval(), &mut y, &mut eta_ddot) {
                    let node = self.stepper.node_time();
                    if t != node {
                        return Err(SimError::SampleOutOfReach { time: t, node });
                    }
                    let instant = self.instant_at_node();
                    self.accelerations_at(&instant, &mut eta_ddot, None)?;
                }
                sampler.take(&eta_ddot);
            }
            if self.stepper.node_time() >= t_end {
                break;
            }
            self.integrate_one_step(t_end)?;
        }
        self.time = t_end;
        Ok(())
    }

    /// The state at the stepper's node, with every schedule as it stands there.
    fn instant_at_node(&self) -> Instant {
        let time = self.stepper.node_time();
        Instant {
            time,
            y: self.stepper.node().to_vec(),
            walkers: self.walkers.iter().map(|w| w.walker.at(time)).collect(),
        }
    }

    /// Takes every walker event the node has reached, and finds the next
    /// break of each walker whose last one has been reached.
    fn take_events(&mut self) {
        let node_time = self.stepper.node_time();
        let walkers = self.walkers.iter_mut().zip(&self.frames);
        for ((on_deck, frame), event_break) in walkers.zip(&mut self.event_breaks) {
            while node_time >= on_deck.walker.next_event_time() {
                // A change before the node was a jump of the last step,
                // already in the load at the node.
                if on_deck.walker.next_event_time() == node_time
                    && event_is_break(frame, &self.deck, &on_deck.walker)
                {
                    self.stepper.invalidate_derivative();
                }
                on_deck.walker.take_next_event();
            }
            if event_break.is_nan() || *event_break <= node_time {
                *event_break = first_break(frame, &self.deck, &on_deck.walker);
            }
        }
        let walkers = self.walkers.iter().zip(&self.frames);
        for ((on_deck, frame), crossings) in walkers.zip(&mut self.crossings) {
            crossings.update(&on_deck.walker, frame, &self.deck, &self.kinks);
        }
    }

    /// Whether walker `j`'s share of the load depends on no state
    /// ([`WalkerOnDeck::moves_freely`]): its kink crossings are no breaks.
    fn moves_freely(&self, j: usize) -> bool {
        self.walkers[j].moves_freely()
    }

    /// Whether the step from the node takes the foot changes of walkers
    /// that move freely as jumps: the load depends on no state (no ports,
    /// nobody standing, no walker of the interaction on the deck; one that
    /// steps on is a break), and landing on the first would cut the step
    /// the stepper proposes by more than [`JUMP_REACH`] of it (a lone
    /// walker's foot changes, far apart, cost less as breaks). Needs the
    /// shares at the node and the walkers' next breaks.
    fn jumps_allowed(&self) -> bool {
        let state_free = self.ports.is_empty()
            && self.standing.is_empty()
            && (self.active.iter().enumerate())
                .all(|(j, share)| self.moves_freely(j) || share.loading_motion().is_none());
        let first = (self.event_breaks.iter().enumerate())
            .filter(|&(j, _)| self.moves_freely(j))
            .fold(f64::INFINITY, |first, (_, &time)| first.min(time));
        let reach = JUMP_REACH * self.stepper.proposed_width();
        state_free && first < self.stepper.node_time() + reach
    }

    /// The next break after the node (infinite if none); the foot changes
    /// of walkers that move freely are none if `jumps` are allowed.
    fn next_break(&self, t_end: f64, jumps: bool) -> f64 {
        let node_time = self.stepper.node_time();
        let resolution = 1e-12 * node_time.abs().max(1.0);
        let mut limit = f64::INFINITY;
        let walkers = self.event_breaks.iter().zip(&self.crossings).enumerate();
        for (j, (&event_break, crossings)) in walkers {
            if self.moves_freely(j) {
                if !jumps {
                    limit = limit.min(event_break);
                }
                continue;
            }
            limit = limit.min(event_break);
            limit = (crossings.times.iter())
                .filter(|&&t| t > node_time + resolution)
                .fold(limit, |limit, &t| limit.min(t));
        }
        if !self.ports.is_empty() {
            limit = limit.min(self.ports.next_break(node_time, t_end, &self.kinks));
        }
        limit
    }

    /// The jumps a step from the node may meet: every change of the load
    /// by a walker that moves freely, up to the longest step.
    fn find_jumps(&mut self) {
        self.jumps.clear();
        self.jump_times.clear();
        // Jumps at or after the step's end are not read: the step cannot
        // reach past this.
        let horizon = self.stepper.node_time() + self.stepper.longest_next_width();
        for j in 0..self.walkers.len() {
            let kept = std::mem::take(&mut self.shares_ahead[j]);
            if !self.moves_freely(j) {
                continue;
            }
            let mut kept = kept.into_iter().peekable();
            let on_deck = &self.walkers[j];
            let frame = &self.frames[j];
            let ahead = &mut self.shares_ahead[j];
            let mut schedule = on_deck.walker;
            while schedule.next_event_time() < horizon {
                let time = schedule.next_event_time();
                let changes = event_is_break(frame, &self.deck, &schedule);
                schedule.take_next_event();
                if !changes {
                    continue;
                }
                // The share kept from the last step, if it made this one.
                while kept
                    .next_if(|share| !share.made_for(&schedule, on_deck.mass))
                    .is_some()
                {}
                let after = kept.next().unwrap_or_else(|| {
                    on_deck.active(
                        &schedule,
                        frame.clone(),
                        &self.deck,
                        &self.coefficients,
                        self.scratch.samples(),
                    )
                });
                ahead.push(after);
                self.jumps.push(Jump {
                    time,
                    walker: j,
                    before: (ahead.len() > 1).then(|| ahead.len() - 2),
                    after: ahead.len() - 1,
                });
            }
        }
        self.jumps.sort_by(|a, b| a.time.total_cmp(&b.time));
        self.jump_times
            .extend(self.jumps.iter().map(|jump| jump.time));
    }

    fn integrate_one_step(&mut self, t_end: f64) -> Result<(), SimError> {
        self.take_events();
        if self.active.len() != self.walkers.len() {
            let samples = self.scratch.samples();
            self.active = (self.walkers.iter().zip(&self.frames))
                .map(|(w, frame)| {
                    let frame = frame.clone();
                    w.active(&w.walker, frame, &self.deck, &self.coefficients, samples)
                })
                .collect();
        }
        for (active, on_deck) in self.active.iter_mut().zip(&self.walkers) {
            let samples = self.scratch.samples();
            active.update(
                &on_deck.walker,
                on_deck.mass,
                &self.deck,
                &self.coefficients,
                samples,
            );
        }
        let jumps = self.jumps_allowed();
        let next_break = self.next_break(t_end, jumps);
        let limit = if self.ports.is_empty() {
            next_break
        } else {
            next_break.min(t_end)
        };
        if jumps {
            self.find_jumps();
        } else {
            self.jumps.clear();
            self.jump_times.clear();
        }
        let loading = Loading {
            deck: &self.deck,
            coefficients: &self.coefficients,
            walkers: &self.active,
            standing: &self.standing,
            ports: &self.ports,
            push_through: self.push_through,
        };
        let mut forcing = StepLoads {
            loading,
            scratch: &mut self.scratch,
            nodes: &mut self.frozen,
            jumps: &self.jumps,
            jump_times: &self.jump_times,
            shares_ahead: &self.shares_ahead,
            next_break,
        };
        let taken = self.stepper.step(&mut forcing, limit)?;
        if taken.landed && limit == next_break {
            // F is discontinuous at a break: start afresh there.
            self.stepper.invalidate_derivative();
            if self.ports.changes_at(limit) {
                self.ports
                    .update_effective(limit, &self.deck, &self.coefficients);
            }
        }
        Ok(())
    }
}
