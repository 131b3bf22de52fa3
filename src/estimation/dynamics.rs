//! Forecasting by the learned motion of the curve's Fourier coefficients.
//!
//! Extrapolating the fit's time polynomial past the end of its window is what the
//! paper warns about (Sec. 6.1.2): the polynomial is centred on the window, so a
//! 30-s horizon sits far out on its quadratic term. This model instead learns how
//! the curve has been moving. Every tick's fit gives the Fourier coefficients B(t)
//! of the curve at that instant, and over the last [`HISTORY_HORIZONS`] horizons
//! each coefficient is fitted by least squares with a trend and one oscillation
//! whose frequency all coefficients share:
//!
//! B(t) ≈ c₀ + c₁ t + a cos ωt + b sin ωt
//!
//! ω is chosen from a grid (periods from two horizons to twice the history) by the
//! pooled residual, and the trend alone competes with it by the final prediction
//! error, which charges for the extra terms. A drifting or growing boundary is a
//! trend or a long period; a breathing one, like the paper's, an oscillation. The
//! forecast evaluates the fitted motion one horizon ahead. Fitting over many ticks
//! averages out the tick-to-tick jitter of the estimates.
//!
//! The origin of s is a convention the fleet keeps up as it goes, and it slides a
//! little (the leader's consensus, the breathing of the perimeter). Such a slide
//! changes the coefficients but not the curve, so before learning, every B(t) is
//! put in one phase: the origin where the first positive-frequency term of
//! x + iy is real and positive (the usual normalisation of elliptic Fourier
//! descriptors). The forecast is the same curve in that parameterization.
//!
//! Rolling-origin check: two forecasts are made every tick, persistence and the
//! learned motion, and each is scored, when its time comes, against the fit made
//! then (the fleet never sees the truth), by a score the caller gives (the
//! simulation uses δ between the two curves, which no parameterization can fool).
//! The motion is used once it has been scored [`MIN_SCORES`] times and while its
//! running score is lower by [`SWITCH_MARGIN`]; persistence otherwise. Until its
//! horizon forecasts have been scored, its forecasts a sixth of the horizon ahead
//! stand in, scored by the curves' RMS distance relative to persistence's at that
//! lag. The RMS distance of the
//! chosen method's past forecasts to those fits gives the forecast's spread.
//! (Adding the fit's own polynomial extrapolation as a third candidate was
//! measured and made the shipped scenarios' forecasts worse: judged against later
//! fits it looked better than it was against the truth.)
//!
//! Further candidates can join the check: Kalman filters of the coefficients
//! (`estimation::kalman`), each scored like the others. And when the fits change
//! model (the lowered time degree of the early estimates rising), the caller can
//! restart the learned motion, which would otherwise learn the jump as motion.
//!
//! It runs on the fused fits only, so it needs no messages of its own: the
//! requester keeps the history (a real fleet would pass it along with the fusion
//! token, or let every robot keep it from the fits it relays).

use std::collections::VecDeque;

use nalgebra::{Cholesky, SMatrix, U2, U4, Vector2, Vector4};

use super::kalman::CoefficientFilter;

/// History the motion is fitted over, in horizons.
pub const HISTORY_HORIZONS: usize = 6;
/// Fewest horizons of history before the model forecasts.
pub const MIN_HISTORY_HORIZONS: usize = 2;
/// Scored forecasts needed before the model is trusted over persistence.
pub const MIN_SCORES: usize = 5;
/// The learned motion replaces persistence only while its running score is this
/// many times better: on the physics scenarios, where the estimates jitter, a
/// near-tie flipped between the two and lost to persistence (1.06–1.20 of it).
const SWITCH_MARGIN: f64 = 1.25;
/// The short forecasts look a sixth of the horizon ahead (5 s at 30 s). On the
/// paper's boundary, a third, a sixth and a tenth gave forecast δ means of 6.1,
/// 5.9 and 5.8 % (7.1 % without them): the sooner the evidence, the sooner the
/// learned motion is trusted after the full model takes over.
const SHORT_SHARE: usize = 6;
/// Weight of the newest score in the running mean-square errors.
const SCORE_WEIGHT: f64 = 0.02;
/// Frequencies tried, log-spaced.
const OMEGA_GRID: usize = 40;
/// Ticks between two searches for ω; between them the last choice is refitted.
const SEARCH_EVERY: usize = 8;
/// Most history points the search for ω looks at (every few ticks of a long history).
const SEARCH_POINTS: usize = 90;

/// Fourier coefficients of a curve: (x, y) per term of g(s).
pub type Coefficients = Vec<[f64; 2]>;

/// What made a forecast.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The latest fit, held.
    Persistence,
    /// The learned trend-and-oscillation motion of the coefficients.
    Motion,
    /// A Kalman filter of the coefficients (`estimation::kalman`) carried ahead.
    Kalman,
    /// The fit's own polynomial time terms at the horizon: the paper's forecast.
    Polynomial,
    /// The fit's own oscillating time terms at the horizon (`time_basis =
    /// "oscillation"`), a candidate of the check where the caller offers them.
    Oscillation,
    /// The latest fit carried by the measured current (`estimation::flow`; not chosen here).
    Advection,
}

impl Method {
    pub const ALL: [Method; 6] = [
        Method::Persistence,
        Method::Motion,
        Method::Kalman,
        Method::Polynomial,
        Method::Oscillation,
        Method::Advection,
    ];

    /// Its name in the summary.
    pub fn name(self) -> &'static str {
        match self {
            Method::Persistence => "persistence",
            Method::Motion => "motion",
            Method::Kalman => "kalman",
            Method::Polynomial => "polynomial",
            Method::Oscillation => "oscillation",
            Method::Advection => "advection",
        }
    }
}

/// One of the forecasts the rolling-origin check chooses between.
enum Candidate {
    Persistence,
    Motion,
    Filter(CoefficientFilter),
    /// The fit's own (oscillating) time terms carried to the horizon, where the
    /// caller gives them.
    Extrapolation,
}

impl Candidate {
    fn method(&self) -> Method {
        match self {
            Candidate::Persistence => Method::Persistence,
            Candidate::Motion => Method::Motion,
            Candidate::Filter(_) => Method::Kalman,
            Candidate::Extrapolation => Method::Oscillation,
        }
    }
}

/// A forecast of the coefficients, with the method that made it.
#[derive(Debug, Clone, PartialEq)]
pub struct CoefficientForecast {
    pub b: Coefficients,
    pub method: Method,
    /// Recent RMS error of that method, per coordinate, m (None before any score).
    pub spread: Option<f64>,
}

/// How one method has done lately.
#[derive(Debug, Clone, Copy, Default)]
struct Track {
    /// Running mean of the caller's score against the fits at the forecasts' time.
    error: Option<f64>,
    /// Running mean-square curve distance of the same.
    spread: Option<f64>,
    scores: usize,
}

struct Pending {
    due: usize,
    /// Each candidate's forecast, in their order.
    forecasts: Vec<Option<Coefficients>>,
}

pub struct CoefficientDynamics {
    horizon_ticks: usize,
    /// (tick, coefficients) of the recent fits, oldest first.
    history: VecDeque<(usize, Coefficients)>,
    /// ω per horizon of the last search; `Some(None)` is the trend alone.
    omega: Option<Option<f64>>,
    since_search: usize,
    /// The least squares' sums over the history for that ω, kept up as it slides
    /// and made anew at every search.
    sums: Option<MotionSums>,
    pending: VecDeque<Pending>,
    /// Persistence first.
    candidates: Vec<Candidate>,
    tracks: Vec<Track>,
    /// Ticks of the short forecasts that stand in for a method's score until its
    /// horizon forecasts are scored, their queue and their tracks.
    short_ticks: usize,
    pending_short: VecDeque<Pending>,
    short_tracks: Vec<Track>,
    /// Horizons of history the learned motion is fitted over, and the fewest it needs.
    history_horizons: usize,
    min_history: usize,
}

impl CoefficientDynamics {
    /// Forecasts `horizon_ticks` ticks ahead, by persistence or the learned motion.
    pub fn new(horizon_ticks: usize) -> Self {
        Self::with_candidates(horizon_ticks, true, Vec::new())
    }

    /// Forecasts `horizon_ticks` ticks ahead, by persistence, the learned motion
    /// (if `motion`) or any of `filters`.
    pub fn with_candidates(horizon_ticks: usize, motion: bool, filters: Vec<CoefficientFilter>) -> Self {
        let mut candidates = vec![Candidate::Persistence];
        if motion {
            candidates.push(Candidate::Motion);
        }
        candidates.extend(filters.into_iter().map(Candidate::Filter));
        Self {
            horizon_ticks: horizon_ticks.max(1),
            history: VecDeque::new(),
            omega: None,
            since_search: 0,
            sums: None,
            pending: VecDeque::new(),
            tracks: vec![Track::default(); candidates.len()],
            short_ticks: (horizon_ticks / SHORT_SHARE).max(1),
            pending_short: VecDeque::new(),
            short_tracks: vec![Track::default(); candidates.len()],
            candidates,
            history_horizons: HISTORY_HORIZONS,
            min_history: MIN_HISTORY_HORIZONS,
        }
    }

    /// The fit's own time terms, carried ahead, as one more candidate: given to
    /// [`Self::observe_with`] on the ticks they are worth trying.
    pub fn with_extrapolation(mut self) -> Self {
        self.candidates.push(Candidate::Extrapolation);
        self.tracks.push(Track::default());
        self.short_tracks.push(Track::default());
        self
    }

    /// The learned motion fitted over `history` horizons, once it has `least`.
    pub fn fitted_over(mut self, history: usize, least: usize) -> Self {
        self.history_horizons = history.max(1);
        self.min_history = least.clamp(1, self.history_horizons);
        self
    }

    /// Record tick `tick`'s fit (`None` when there was none), score the forecasts
    /// due now against it with `score(forecast, fit)` (lower is better), and forecast.
    pub fn observe(
        &mut self,
        tick: usize,
        b: Option<&[[f64; 2]]>,
        score: impl Fn(&[[f64; 2]], &[[f64; 2]]) -> f64,
    ) -> Option<CoefficientForecast> {
        self.observe_with(tick, b, None::<fn(f64) -> Coefficients>, score)
    }

    /// As [`Self::observe`], with the fit's own coefficients `ahead(u)` at `u`
    /// horizons after the tick, for the extrapolation candidate.
    pub fn observe_with(
        &mut self,
        tick: usize,
        b: Option<&[[f64; 2]]>,
        ahead: Option<impl Fn(f64) -> Coefficients>,
        score: impl Fn(&[[f64; 2]], &[[f64; 2]]) -> f64,
    ) -> Option<CoefficientForecast> {
        let now = in_standard_phase(b?);
        Self::score_queue(&mut self.pending, &mut self.tracks, tick, &now, &score);
        // The short forecasts only rank the methods among themselves: the curves' RMS
        // distance does that as well as δ, at a fraction of its cost.
        let rms = |f: &[[f64; 2]], now: &[[f64; 2]]| curve_distance_sq(f, now).sqrt();
        Self::score_queue(&mut self.pending_short, &mut self.short_tracks, tick, &now, &rms);
        let oldest = tick.saturating_sub(self.history_horizons * self.horizon_ticks);
        self.history.push_back((tick, now.clone()));
        while self.history.front().is_some_and(|h| h.0 < oldest) {
            let (at, b) = self.history.pop_front().expect("checked non-empty");
            if let Some(sums) = self.sums.as_mut().filter(|sums| at <= sums.newest) {
                sums.remove(at, &b, self.horizon_ticks);
            }
        }
        let near = self.short_ticks as f64 / self.horizon_ticks as f64;
        let mut forecasts = Vec::with_capacity(self.candidates.len());
        let mut shorts = Vec::with_capacity(self.candidates.len());
        for i in 0..self.candidates.len() {
            let (f, short) = match &mut self.candidates[i] {
                Candidate::Persistence => (Some(now.clone()), Some(now.clone())),
                Candidate::Filter(k) => {
                    k.observe(tick, &now);
                    (k.forecast(1.0), k.forecast(near))
                }
                Candidate::Motion => (None, None),
                Candidate::Extrapolation => match &ahead {
                    Some(a) => (Some(in_standard_phase(&a(1.0))), Some(in_standard_phase(&a(near)))),
                    None => (None, None),
                },
            };
            let (f, short) = match self.candidates[i] {
                Candidate::Motion => self.learned_forecast(tick, near).unzip(),
                _ => (f, short),
            };
            // A forecast that is not finite is no candidate (persistence always is).
            let finite = |f: Option<Coefficients>| f.filter(|f| f.iter().flatten().all(|v| v.is_finite()));
            forecasts.push(finite(f));
            shorts.push(finite(short));
        }
        let best = (0..self.candidates.len())
            .filter(|&i| forecasts[i].is_some())
            .filter_map(|i| self.charged(i).map(|e| (i, e)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0, |(i, _)| i);
        self.pending_short.push_back(Pending { due: tick + self.short_ticks, forecasts: shorts });
        let out = CoefficientForecast {
            b: forecasts[best].clone().expect("the chosen method has a forecast"),
            method: self.candidates[best].method(),
            spread: self.tracks[best].spread.map(|e| (0.5 * e).sqrt()),
        };
        self.pending.push_back(Pending { due: tick + self.horizon_ticks, forecasts });
        Some(out)
    }

    /// Forget the history the motion is learned from (the fits changed model, and
    /// a motion fitted across the change learns the jump). The filters, whose memory
    /// is short, ride it out; the scores and the forecasts awaiting them are kept.
    pub fn restart(&mut self) {
        self.history.clear();
        self.omega = None;
        self.sums = None;
    }

    /// Candidate `i`'s running score, charged [`SWITCH_MARGIN`] unless persistence;
    /// `None` until it has been scored [`MIN_SCORES`] times. Until then a method's
    /// forecasts a sixth of the horizon ahead stand in: its score is persistence's
    /// times the ratio of the two at that lag (by the curves' RMS distance), once
    /// both have been scored as often.
    /// A forecast made when the fits start cannot be judged for a whole horizon; a
    /// short one can, and the two rank the methods alike where the motion is smooth.
    fn charged(&self, i: usize) -> Option<f64> {
        let margin = if i == 0 { 1.0 } else { SWITCH_MARGIN };
        let scored = |t: &Track| t.error.filter(|_| t.scores >= MIN_SCORES);
        let error = scored(&self.tracks[i]).or_else(|| {
            let ratio = scored(&self.short_tracks[i])? / scored(&self.short_tracks[0])?;
            // Against a persistence that is exact (a still boundary) there is no ratio.
            Some(ratio * scored(&self.tracks[0])?).filter(|e| e.is_finite())
        })?;
        Some(margin * error)
    }

    /// Score the forecasts of `queue` due at `tick` against `now` into `tracks`.
    fn score_queue(
        queue: &mut VecDeque<Pending>,
        tracks: &mut [Track],
        tick: usize,
        now: &[[f64; 2]],
        score: &impl Fn(&[[f64; 2]], &[[f64; 2]]) -> f64,
    ) {
        while queue.front().is_some_and(|p| p.due <= tick) {
            let p = queue.pop_front().expect("checked non-empty");
            if p.due != tick {
                continue;
            }
            for (track, forecast) in tracks.iter_mut().zip(&p.forecasts) {
                if let Some(f) = forecast {
                    blend(&mut track.error, score(f, now));
                    blend(&mut track.spread, curve_distance_sq(f, now));
                    track.scores += 1;
                }
            }
        }
    }

    /// The fitted motion one horizon after `tick`, and `near` horizons after it,
    /// once the history is long enough.
    fn learned_forecast(&mut self, tick: usize, near: f64) -> Option<(Coefficients, Coefficients)> {
        let first = self.history.front()?.0;
        if tick - first < self.min_history * self.horizon_ticks || self.history.len() < 8 {
            return None;
        }
        if self.omega.is_none() || self.since_search >= SEARCH_EVERY {
            self.omega = Some(oscillation_frequency(&self.history, tick, self.horizon_ticks).map(|(w, _)| w));
            self.since_search = 0;
            // Made anew, so that the sliding sums' rounding lasts a search at most.
            self.sums = None;
        }
        self.since_search += 1;
        let omega = self.omega?;
        let sums = match &mut self.sums {
            Some(sums) => {
                sums.extend(&self.history, self.horizon_ticks);
                sums.move_to(tick, self.horizon_ticks);
                sums
            }
            None => self.sums.insert(MotionSums::new(&self.history, tick, self.horizon_ticks, omega)),
        };
        let design = MotionDesign::from_gram(omega, &sums.gram)?;
        let (mut forecast, mut near_values) =
            (Vec::with_capacity(sums.rhs.len()), Vec::with_capacity(sums.rhs.len()));
        let nearer = MotionDesign::row(omega, near);
        for series in &sums.rhs {
            let c = design.solve(series);
            forecast.push(design.dot(&c, &design.ahead));
            near_values.push(design.dot(&c, &nearer));
        }
        Some((pairs(&forecast), pairs(&near_values)))
    }
}

/// The frequency, per `unit` ticks, of the one oscillation that every coefficient
/// of the `history` of fits (in standard phase, oldest first) shares best on top of
/// a trend, seen from `tick`, and the share of the trend's residual it leaves;
/// `None` when the trend alone predicts as well (see [`MotionSamples::best_omega`]).
/// Periods from two units to twice the history.
pub fn oscillation_frequency(
    history: &VecDeque<(usize, Coefficients)>,
    tick: usize,
    unit: usize,
) -> Option<(f64, f64)> {
    let first = history.front()?.0;
    let stride = history.len().div_ceil(SEARCH_POINTS);
    let sparse = MotionSamples::new(history, tick, unit, stride);
    sparse.best_omega((tick - first) as f64 / unit as f64)
}

/// Σᵢ rowᵢ rowᵢᵀ and Σᵢ rowᵢ yᵢ of every series (term, coordinate) over the
/// history, rows [1, u, cos ωu, sin ωu] at u = (tickᵢ − `tick`) / horizon. A tick
/// later every u falls by 1 / horizon, and a row at u − d is a fixed linear map of
/// the row at u (a shear of the trend, a rotation of the oscillation), so the
/// sums move with the same map; the fits that join or leave are added or taken
/// out. That is a handful of operations per series a tick, where summing the
/// whole history again was a tenth of a `paper-analytic` run.
struct MotionSums {
    omega: Option<f64>,
    /// The tick the u are measured from, and the newest fit in the sums.
    tick: usize,
    newest: usize,
    gram: [[f64; 4]; 4],
    rhs: Vec<[f64; 4]>,
}

impl MotionSums {
    fn new(
        history: &VecDeque<(usize, Coefficients)>,
        tick: usize,
        horizon: usize,
        omega: Option<f64>,
    ) -> Self {
        let terms = history.front().map_or(0, |h| h.1.len());
        let mut sums = Self { omega, tick, newest: 0, gram: [[0.0; 4]; 4], rhs: vec![[0.0; 4]; 2 * terms] };
        // Newest first, as the search reads them.
        for (at, b) in history.iter().rev() {
            sums.add(*at, b, horizon, 1.0);
        }
        sums.newest = history.back().map_or(0, |h| h.0);
        sums
    }

    /// Add (`sign` 1) or take out (−1) the fit made at tick `at`.
    fn add(&mut self, at: usize, b: &[[f64; 2]], horizon: usize, sign: f64) {
        let row = MotionDesign::row(self.omega, lag(at, self.tick, horizon));
        add_outer(&mut self.gram, &row, sign);
        for (pair, coefficient) in self.rhs.chunks_exact_mut(2).zip(b) {
            for (r, y) in pair.iter_mut().zip(coefficient) {
                for (ra, rowa) in r.iter_mut().zip(row) {
                    *ra += sign * rowa * y;
                }
            }
        }
    }

    fn remove(&mut self, at: usize, b: &[[f64; 2]], horizon: usize) {
        self.add(at, b, horizon, -1.0);
    }

    /// Add the fits newer than the newest in the sums.
    fn extend(&mut self, history: &VecDeque<(usize, Coefficients)>, horizon: usize) {
        let fresh = history.iter().rev().take_while(|h| h.0 > self.newest).count();
        for (at, b) in history.range(history.len() - fresh..) {
            self.add(*at, b, horizon, 1.0);
        }
        self.newest = history.back().map_or(self.newest, |h| h.0.max(self.newest));
    }

    /// Measure the u from `tick` on: row(u − d) = T row(u) with d the ticks moved
    /// over the horizon, so the gram becomes T G Tᵀ and each right-hand side T r.
    fn move_to(&mut self, tick: usize, horizon: usize) {
        if tick == self.tick {
            return;
        }
        let d = (tick as f64 - self.tick as f64) / horizon as f64;
        let (sin, cos) = self.omega.map_or((0.0, 1.0), |w| (w * d).sin_cos());
        let map = |r: [f64; 4]| [r[0], r[1] - d * r[0], cos * r[2] + sin * r[3], cos * r[3] - sin * r[2]];
        let rows = self.gram.map(map);
        let columns = [0, 1, 2, 3].map(|b| map([rows[0][b], rows[1][b], rows[2][b], rows[3][b]]));
        self.gram = [0, 1, 2, 3].map(|a| [0, 1, 2, 3].map(|b| columns[b][a]));
        for r in &mut self.rhs {
            *r = map(*r);
        }
        self.tick = tick;
    }
}

/// gram += `weight` row rowᵀ.
fn add_outer(gram: &mut [[f64; 4]; 4], row: &[f64; 4], weight: f64) {
    for (g, ra) in gram.iter_mut().zip(row) {
        for (gab, rb) in g.iter_mut().zip(row) {
            *gab += weight * ra * rb;
        }
    }
}

/// u of the fit made at tick `at`, seen from `tick`: (at − tick) / horizon, ≤ 0
/// for a fit made before it.
fn lag(at: usize, tick: usize, horizon: usize) -> f64 {
    (at as f64 - tick as f64) / horizon as f64
}

/// (x, y) pairs of consecutive values.
fn pairs(v: &[f64]) -> Coefficients {
    v.chunks(2).map(|v| [v[0], v[1]]).collect()
}

/// The least squares on [1, u] or [1, u, cos ωu, sin ωu]: the factor of the
/// normal matrix and the row one horizon ahead.
struct MotionDesign {
    /// Terms per series: 2 or 4.
    k: usize,
    normal: NormalFactor,
    ahead: [f64; 4],
}

/// The normal matrix's factor, of a size fixed at compile time: the search for ω
/// solves it for every series at every frequency tried (40 × 42 solves on
/// `paper-analytic`), where a factor sized at run time spent more on its loops
/// than on its arithmetic. The arithmetic is the same, in the same order.
enum NormalFactor {
    Trend(Cholesky<f64, U2>),
    Oscillation(Cholesky<f64, U4>),
}

impl MotionDesign {
    /// The design of the rows at times `u`, and those rows.
    fn new(u: &[f64], omega: Option<f64>) -> Option<(Self, Vec<[f64; 4]>)> {
        let rows: Vec<[f64; 4]> = u.iter().map(|&u| Self::row(omega, u)).collect();
        let mut gram = [[0.0; 4]; 4];
        for r in &rows {
            add_outer(&mut gram, r, 1.0);
        }
        Some((Self::from_gram(omega, &gram)?, rows))
    }

    /// The design whose normal matrix is Σ row rowᵀ = `gram` (its leading block
    /// for the trend alone).
    fn from_gram(omega: Option<f64>, gram: &[[f64; 4]; 4]) -> Option<Self> {
        // The trend and a slow oscillation are nearly collinear; the ridge keeps the
        // factor finite without moving a well-posed fit.
        fn ridged<const K: usize>(gram: &[[f64; 4]; 4]) -> SMatrix<f64, K, K> {
            let mut g = SMatrix::<f64, K, K>::from_fn(|a, b| gram[a][b]);
            let ridge = 1e-9 * g.trace();
            for a in 0..K {
                g[(a, a)] += ridge;
            }
            g
        }
        let (k, normal) = match omega {
            None => (2, NormalFactor::Trend(Cholesky::new(ridged::<2>(gram))?)),
            Some(_) => (4, NormalFactor::Oscillation(Cholesky::new(ridged::<4>(gram))?)),
        };
        Some(Self { k, normal, ahead: Self::row(omega, 1.0) })
    }

    /// The fit's terms for a right-hand side (its first k entries; the rest are 0).
    fn solve(&self, rhs: &[f64; 4]) -> [f64; 4] {
        match &self.normal {
            NormalFactor::Trend(f) => {
                let mut c = Vector2::new(rhs[0], rhs[1]);
                f.solve_mut(&mut c);
                [c[0], c[1], 0.0, 0.0]
            }
            NormalFactor::Oscillation(f) => {
                let mut c = Vector4::from(*rhs);
                f.solve_mut(&mut c);
                c.into()
            }
        }
    }

    /// Σ aᵢ bᵢ over the fit's k terms, summed in order.
    fn dot(&self, a: &[f64; 4], b: &[f64; 4]) -> f64 {
        a[..self.k].iter().zip(&b[..self.k]).fold(0.0, |sum, (a, b)| sum + a * b)
    }

    fn row(omega: Option<f64>, u: f64) -> [f64; 4] {
        match omega {
            None => [1.0, u, 0.0, 0.0],
            Some(w) => [1.0, u, (w * u).cos(), (w * u).sin()],
        }
    }
}

/// The history as the least squares wants it: u = (tick − now) / horizon ≤ 0, and
/// every coefficient's series with its Parseval weight. The search for ω fits
/// these many times, so they are laid out by series once.
struct MotionSamples {
    u: Vec<f64>,
    /// series[j][i]: component j (term, coordinate) at history point i.
    series: Vec<Vec<f64>>,
    /// Σᵢ yᵢ² and the trend's right-hand side Σᵢ [1, uᵢ] yᵢ of each series, which
    /// no ω changes.
    squares: Vec<f64>,
    trend_rhs: Vec<[f64; 2]>,
    weights: Vec<f64>,
}

impl MotionSamples {
    /// Every `stride`-th point of the history, the newest always included.
    fn new(history: &VecDeque<(usize, Coefficients)>, tick: usize, horizon: usize, stride: usize) -> Self {
        let picked: Vec<&(usize, Coefficients)> = history.iter().rev().step_by(stride.max(1)).collect();
        let u: Vec<f64> = picked.iter().map(|h| lag(h.0, tick, horizon)).collect();
        let len = history[0].1.len();
        let mut series: Vec<Vec<f64>> = Vec::with_capacity(2 * len);
        let mut weights = Vec::with_capacity(2 * len);
        for k in 0..len {
            for c in 0..2 {
                series.push(picked.iter().map(|h| h.1[k][c]).collect());
                weights.push(parseval_weight(k));
            }
        }
        let squares = series.iter().map(|y| y.iter().map(|v| v * v).sum()).collect();
        let trend_rhs = series
            .iter()
            .map(|y| u.iter().zip(y).fold([0.0, 0.0], |[one, slope], (ui, yi)| [one + yi, slope + ui * yi]))
            .collect();
        Self { u, series, squares, trend_rhs, weights }
    }

    /// The ω (per horizon) with the least pooled residual over a history of `span`
    /// horizons, or `None` (the trend alone) when that predicts as well once the
    /// extra terms are paid for, by the final prediction error rss (n + k)/(n − k).
    /// With it, the share of the trend's residual sum of squares the oscillation leaves.
    fn best_omega(&self, span: f64) -> Option<(f64, f64)> {
        let (lo, hi) = (std::f64::consts::PI / span, std::f64::consts::PI);
        let n = self.u.len() as f64;
        let fpe = |(rss, k): (f64, usize)| {
            let k = k as f64;
            if n > k { rss * (n + k) / (n - k) } else { f64::INFINITY }
        };
        let trend = self.residual(None);
        let trend_fpe = trend.map_or(f64::INFINITY, fpe);
        let (omega, rss) = (0..OMEGA_GRID)
            .map(|i| lo * (hi / lo).powf(i as f64 / (OMEGA_GRID - 1) as f64))
            .filter_map(|w| self.residual(Some(w)).map(|f| (w, fpe(f), f.0)))
            .filter(|(_, e, _)| *e < trend_fpe)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(w, _, rss)| (w, rss))?;
        let share = trend.map_or(0.0, |(all, _)| if all > 0.0 { rss / all } else { 0.0 });
        Some((omega, share))
    }

    /// The pooled weighted residual sum of squares of every series fitted on
    /// [1, u] or [1, u, cos ωu, sin ωu], and the terms per series.
    fn residual(&self, omega: Option<f64>) -> Option<(f64, usize)> {
        let (design, rows) = MotionDesign::new(&self.u, omega)?;
        let k = design.k;
        let mut r = [0.0; 4];
        let mut rss = 0.0;
        for (((y, w), yy), trend) in
            self.series.iter().zip(&self.weights).zip(&self.squares).zip(&self.trend_rhs)
        {
            // The trend's two sums are the same for every ω; only the oscillation's are summed here.
            r[0] = trend[0];
            r[1] = trend[1];
            if k == 4 {
                let (mut cos, mut sin) = (0.0, 0.0);
                for (ri, yi) in rows.iter().zip(y) {
                    cos += ri[2] * yi;
                    sin += ri[3] * yi;
                }
                (r[2], r[3]) = (cos, sin);
            }
            let c = design.solve(&r);
            rss += w * (yy - design.dot(&c, &r)).max(0.0);
        }
        Some((rss, k))
    }
}

/// The same curve with its s origin moved to where α₁, the e^{2πis} term of
/// x + iy, is real and positive. With g = [1, sin 2πks…, cos 2πks…] (k = 1..M),
/// α₁ = ((c₁ˣ + s₁ʸ) + i(c₁ʸ − s₁ˣ)) / 2, and moving the origin by φ turns the
/// k-th sine/cosine pair of each coordinate by 2πkφ.
pub fn in_standard_phase(b: &[[f64; 2]]) -> Coefficients {
    let m = (b.len() - 1) / 2;
    let mut out = b.to_vec();
    if m == 0 {
        return out;
    }
    let (s1, c1) = (b[1], b[m + 1]);
    let (re, im) = (c1[0] + s1[1], c1[1] - s1[0]);
    if re == 0.0 && im == 0.0 {
        return out;
    }
    let phi = -im.atan2(re) / std::f64::consts::TAU;
    for k in 1..=m {
        let (sn, cs) = (std::f64::consts::TAU * k as f64 * phi).sin_cos();
        for c in 0..2 {
            let (sk, ck) = (b[k][c], b[m + k][c]);
            out[k][c] = sk * cs - ck * sn;
            out[m + k][c] = sk * sn + ck * cs;
        }
    }
    out
}

/// Mean over s of |γ₁(s) − γ₂(s)|², by Parseval: the constant term counts whole,
/// each sine and cosine half.
pub fn curve_distance_sq(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(k, (p, q))| parseval_weight(k) * ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)))
        .sum()
}

fn parseval_weight(term: usize) -> f64 {
    if term == 0 { 1.0 } else { 0.5 }
}

fn blend(mean: &mut Option<f64>, x: f64) {
    *mean = Some(match *mean {
        None => x,
        Some(m) => m + SCORE_WEIGHT * (x - m),
    });
}

#[cfg(test)]
mod tests {
    use nalgebra::{DMatrix, DVector};

    use super::*;

    /// Coefficients of a circle of radius r centred at (cx, 0), M = 1 (g = [1, sin, cos]).
    fn circle(cx: f64, r: f64) -> Coefficients {
        vec![[cx, 0.0], [0.0, r], [r, 0.0]]
    }

    /// (forecast error, persistence error) at every tick where the model was used.
    fn run(truth: impl Fn(f64) -> Coefficients, horizon: usize, ticks: usize) -> Vec<(f64, f64)> {
        let mut d = CoefficientDynamics::new(horizon);
        let mut out = Vec::new();
        for k in 0..ticks {
            let f = d.observe(k, Some(&truth(k as f64)), curve_distance_sq).unwrap();
            let want = truth((k + horizon) as f64);
            if f.method == Method::Motion {
                out.push((
                    curve_distance_sq(&f.b, &want).sqrt(),
                    curve_distance_sq(&truth(k as f64), &want).sqrt(),
                ));
            }
        }
        out
    }

    #[test]
    fn a_breathing_circle_is_forecast_closely() {
        // Radius 50 + 10 sin(0.03 t), one tick a second, a 30-s horizon.
        let truth = |t: f64| circle(0.0, 50.0 + 10.0 * (0.03 * t).sin());
        let scored = run(truth, 30, 600);
        assert!(scored.len() > 300, "the model takes over: {}", scored.len());
        let mean = |s: &[(f64, f64)]| {
            let n = s.len() as f64;
            (s.iter().map(|s| s.0).sum::<f64>() / n, s.iter().map(|s| s.1).sum::<f64>() / n)
        };
        // Taken up on its short forecasts' evidence, it beats persistence from the
        // first (3.7–5.3 m against 7.1–8.7 m over the first ten ticks) ...
        let (err, pers) = mean(&scored);
        assert!(err < 0.1 * pers, "forecast {err} m, persistence {pers} m");
        assert!(scored[..10].iter().all(|s| s.0 < 0.75 * s.1), "{:?}", &scored[..10]);
        // ... and once learned over three horizons more, ω comes from a grid, so not
        // exact; persistence errs by 5.5 m on average.
        let (err, pers) = mean(&scored[90..]);
        assert!(err < 0.05 * pers, "forecast {err} m, persistence {pers} m");
    }

    #[test]
    fn a_steady_drift_is_forecast_exactly() {
        let truth = |t: f64| circle(3.0 + 0.2 * t, 40.0);
        let scored = run(truth, 20, 300);
        assert!(!scored.is_empty());
        for (err, pers) in scored {
            // Exact but for the normal equations' ridge of 1e-9 of their trace, which
            // moves the fitted coefficients (tens of metres) by about 1e-7 of themselves.
            assert!(err < 1e-7 * 80.0 && (pers - 4.0).abs() < 1e-9, "{err} vs {pers}");
        }
    }

    #[test]
    fn a_filter_candidate_takes_over_a_steady_drift() {
        use crate::estimation::kalman::{CoefficientFilter, Motion};
        // The centre drifts by 0.2 m a tick: persistence errs by 4 m at 20 ticks,
        // the constant-velocity filter by nothing once its start is forgotten.
        let truth = |t: f64| circle(3.0 + 0.2 * t, 40.0);
        let filter = CoefficientFilter::new(Motion::ConstantVelocity, 0.1, 20);
        let mut d = CoefficientDynamics::with_candidates(20, false, vec![filter]);
        let mut last = None;
        for k in 0..200 {
            last = d.observe(k, Some(&truth(k as f64)), curve_distance_sq);
        }
        let f = last.unwrap();
        assert_eq!(f.method, Method::Kalman);
        assert!(curve_distance_sq(&f.b, &truth(219.0)).sqrt() < 1e-6);
        // The spread still remembers the first forecasts, made before the filter had
        // a velocity (measured 0.46 m); persistence's is 4 m / √2 per coordinate.
        assert!(f.spread.unwrap() < 0.25 * 4.0 / 2f64.sqrt(), "{:?}", f.spread);
    }

    #[test]
    fn the_fits_own_terms_are_a_candidate_only_where_offered() {
        // The fit's terms carried ahead are exact here (a drift of 0.2 m a tick),
        // offered from tick 100 only; persistence errs by 4 m at 20 ticks.
        let truth = |t: f64| circle(3.0 + 0.2 * t, 40.0);
        let mut d = CoefficientDynamics::with_candidates(20, false, Vec::new()).with_extrapolation();
        for k in 0..200 {
            let ahead = (k >= 100).then_some(move |u: f64| truth(k as f64 + 20.0 * u));
            let f = d.observe_with(k, Some(&truth(k as f64)), ahead, curve_distance_sq).unwrap();
            if k < 100 {
                assert_eq!(f.method, Method::Persistence, "tick {k}");
            }
            if k >= 130 {
                assert_eq!(f.method, Method::Oscillation, "tick {k}");
                assert!(curve_distance_sq(&f.b, &truth(k as f64 + 20.0)).sqrt() < 1e-9);
            }
        }
    }

    #[test]
    fn short_forecasts_stand_in_until_the_horizon_ones_are_scored() {
        // A 30-tick horizon; the motion forecasts from tick 60 (two horizons of
        // history). Its horizon forecasts are first scored at 90, so would count from
        // 94; the 5-tick ones from 65, so count from 69.
        let truth = |t: f64| circle(3.0 + 0.2 * t, 40.0);
        let mut d = CoefficientDynamics::new(30);
        let first = (0..200)
            .find(|&k| {
                d.observe(k, Some(&truth(k as f64)), curve_distance_sq).unwrap().method == Method::Motion
            })
            .expect("the motion takes over");
        assert_eq!(first, 69);
        // And it is the right choice: the drift is forecast closely.
        let f = d.observe(200, Some(&truth(200.0)), curve_distance_sq).unwrap();
        assert_eq!(f.method, Method::Motion);
        // Persistence errs by 6 m.
        let err = curve_distance_sq(&f.b, &truth(230.0)).sqrt();
        assert!(err < 1e-3, "{err}");
    }

    #[test]
    fn a_restart_forgets_the_motion_but_not_the_scores() {
        let truth = |t: f64| circle(3.0 + 0.2 * t, 40.0);
        let mut d = CoefficientDynamics::new(20).fitted_over(6, 1);
        for k in 0..100 {
            d.observe(k, Some(&truth(k as f64)), curve_distance_sq);
        }
        let scores = d.tracks[1].scores;
        d.restart();
        // Until a horizon of new history, persistence (the scores are kept).
        for k in 100..115 {
            let f = d.observe(k, Some(&truth(k as f64)), curve_distance_sq).unwrap();
            assert_eq!(f.method, Method::Persistence);
        }
        assert_eq!(d.tracks[1].scores, scores + 15);
    }

    #[test]
    fn a_still_boundary_gives_a_still_forecast() {
        let mut d = CoefficientDynamics::new(6);
        for k in 0..100 {
            let f = d.observe(k, Some(&circle(1.0, 7.0)), curve_distance_sq).unwrap();
            assert!(curve_distance_sq(&f.b, &circle(1.0, 7.0)) < 1e-18);
        }
    }

    #[test]
    fn the_method_that_has_done_best_lately_is_chosen() {
        // A random walk of the centre: nothing to learn. Whatever is chosen has the
        // lowest running score among the methods scored enough.
        let mut rng = 12345u64;
        let mut centre = 0.0;
        let mut d = CoefficientDynamics::new(10);
        for k in 0..2000 {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            centre += ((rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0;
            let f = d.observe(k, Some(&circle(centre, 10.0)), curve_distance_sq).unwrap();
            // The motion is charged SWITCH_MARGIN times its score.
            let chosen = d.candidates.iter().position(|c| c.method() == f.method).unwrap();
            let charged = |i: usize| d.tracks[i].error.map(|e| if i == 0 { e } else { SWITCH_MARGIN * e });
            let best = (0..d.candidates.len())
                .filter(|&i| d.tracks[i].scores >= MIN_SCORES)
                .filter_map(charged)
                .fold(f64::INFINITY, f64::min);
            if best.is_finite() {
                assert_eq!(charged(chosen).unwrap(), best);
            }
        }
        assert!(d.tracks.iter().all(|t| t.scores > 1000));
    }

    #[test]
    fn the_learned_forecast_is_the_least_squares_fit_of_each_coefficient() {
        // Coefficients that wander (a trend, an oscillation and a pseudo-random
        // jitter each): the forecast must be every series' own least-squares fit on
        // [1, u, cos ωu, sin ωu] (or [1, u]) at u = 1, for the ω the search chose,
        // here solved independently by SVD of the design matrix.
        let (horizon, ticks) = (10, 75);
        let mut rng = 99u64;
        let mut jitter = || {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let history: Vec<Coefficients> = (0..ticks)
            .map(|k| {
                let t = k as f64;
                let mut b = circle(2.0 + 0.05 * t, 30.0 + 4.0 * (0.2 * t).sin());
                for c in b.iter_mut().flatten() {
                    *c += 0.3 * jitter();
                }
                in_standard_phase(&b)
            })
            .collect();
        let mut d = CoefficientDynamics::new(horizon);
        for (k, b) in history.iter().enumerate().take(ticks - 1) {
            d.observe(k, Some(b), curve_distance_sq);
        }
        let tick = ticks - 1;
        d.history.push_back((tick, history[tick].clone()));
        let (forecast, near) = d.learned_forecast(tick, 0.5).expect("history long enough");
        let omega = d.omega.expect("searched");
        let kept: Vec<usize> = d.history.iter().map(|h| h.0).collect();
        let row = |u: f64| match omega {
            Some(w) => vec![1.0, u, (w * u).cos(), (w * u).sin()],
            None => vec![1.0, u],
        };
        let u_of = |k: usize| (k as f64 - tick as f64) / horizon as f64;
        let design = DMatrix::from_fn(kept.len(), row(0.0).len(), |i, j| row(u_of(kept[i]))[j]);
        let svd = design.clone().svd(true, true);
        for (term, (f, n)) in forecast.iter().zip(&near).enumerate() {
            for c in 0..2 {
                let y = DVector::from_iterator(kept.len(), kept.iter().map(|&k| history[k][term][c]));
                let coef = svd.solve(&y, 1e-12).unwrap();
                let at = |u: f64| DVector::from_vec(row(u)).dot(&coef);
                let scale = y.amax().max(1.0);
                assert!((f[c] - at(1.0)).abs() < 1e-6 * scale, "term {term}.{c}: {} vs {}", f[c], at(1.0));
                assert!(
                    (n[c] - at(0.5)).abs() < 1e-6 * scale,
                    "term {term}.{c} near: {} vs {}",
                    n[c],
                    at(0.5)
                );
            }
        }
        assert!(omega.is_some(), "the oscillation is found");
    }

    /// The sums kept up as the history slides (fits joining, leaving, and ticks
    /// without a fit) against the same sums made anew from the history.
    #[test]
    fn the_sliding_sums_match_sums_made_anew() {
        let horizon = 10;
        let mut d = CoefficientDynamics::new(horizon);
        let (mut compared, mut slid) = (0, 0);
        for k in 0..400 {
            let t = k as f64;
            let b = circle(2.0 + 0.05 * t + 0.3 * (1.7 * t).sin(), 30.0 + 4.0 * (0.2 * t).sin());
            let fit = (k % 7 != 3 && !(150..170).contains(&k)).then_some(b);
            d.observe(k, fit.as_deref(), curve_distance_sq);
            let Some(sums) = &d.sums else { continue };
            let made = MotionSums::new(&d.history, sums.tick, horizon, sums.omega);
            let scale = made.gram[0][0];
            for (a, b) in sums.gram.iter().flatten().zip(made.gram.iter().flatten()) {
                assert!((a - b).abs() < 1e-11 * scale, "tick {k}: gram {a} vs {b}");
            }
            for (a, b) in sums.rhs.iter().flatten().zip(made.rhs.iter().flatten()) {
                assert!((a - b).abs() < 1e-11 * 40.0 * scale, "tick {k}: rhs {a} vs {b}");
            }
            compared += 1;
            slid += usize::from(d.since_search > 1);
        }
        assert!(compared > 300 && slid > 250, "{compared} ticks compared, {slid} slid");
    }

    #[test]
    fn moving_the_origin_of_s_does_not_change_the_standard_phase() {
        use crate::estimation::basis::{Basis, TimeScaling};
        use crate::estimation::curve::fourier_curve;
        // An off-centre ellipse with a second harmonic, M = 2: [1, s1, s2, c1, c2].
        let b: Coefficients = vec![[3.0, -1.0], [0.4, 20.0], [0.3, -0.2], [40.0, 1.5], [-0.7, 0.9]];
        let basis = Basis::new(2, 0, TimeScaling::IDENTITY);
        // The same curve with s shifted by 0.13: sample it there and refit by projection.
        let k = 512;
        let shifted: Vec<[f64; 2]> = {
            let pts = fourier_curve(&basis, &b, k);
            let mut g = vec![0.0; 5];
            let mut out = [[0.0; 2]; 5];
            for j in 0..k {
                basis.fourier_terms(j as f64 / k as f64, &mut g);
                let p = pts[(j + (0.13 * k as f64) as usize) % k];
                for (o, gb) in out.iter_mut().zip(&g) {
                    o[0] += p.x * gb / k as f64;
                    o[1] += p.y * gb / k as f64;
                }
            }
            out.iter().enumerate().map(|(i, o)| if i == 0 { *o } else { [2.0 * o[0], 2.0 * o[1]] }).collect()
        };
        let (a, s) = (in_standard_phase(&b), in_standard_phase(&shifted));
        assert!(curve_distance_sq(&b, &shifted) > 10.0, "the shift moved the coefficients");
        assert!(curve_distance_sq(&a, &s) < 1e-6, "{a:?} vs {s:?}");
    }
}
