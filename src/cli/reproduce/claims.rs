//! The paper's stated numbers, kept as data ([`CLAIMS`]), and how ours is measured for each
//! ([`Ours`], [`measure`]).

use gfins::input::Device;
use gfins::propagation::{crossing_time_s, Axes, NoiseBudget};
use gfins::psd::{AccelerometerModel, Psd, Quantity};
use gfins::record::Record;
use gfins::simulate::SimulationReport;

/// One row of the report: a number the paper states, ours, and why they differ.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportRow {
    /// What is compared.
    pub quantity: &'static str,
    /// Where the paper states it.
    pub source: &'static str,
    /// The paper's value as it writes it.
    pub paper_text: &'static str,
    /// The paper's value as a number.
    pub paper: f64,
    /// Ours (NaN when not reached within the record).
    pub ours: f64,
    /// Unit of both.
    pub unit: &'static str,
    /// Why they differ (or agree).
    pub note: &'static str,
}

impl ReportRow {
    /// ours / paper.
    pub fn ratio(&self) -> f64 {
        self.ours / self.paper
    }
}

/// Everything the numbers are measured on: the four predictions, the three simulations, the
/// models and the comparison devices.
pub(super) struct Numbers<'a> {
    pub p_hf: &'a NoiseBudget,
    pub p_lf: &'a NoiseBudget,
    pub p_lf_stat: &'a NoiseBudget,
    pub p_lft: &'a NoiseBudget,
    /// The thermal limit on a record of 4 h (τ = 1 h at T/4).
    pub p_lft_hour: &'a NoiseBudget,
    pub s_hf: &'a SimulationReport,
    pub s_lf: &'a SimulationReport,
    pub s_lf_motion: &'a SimulationReport,
    pub lf: &'a AccelerometerModel,
    pub lft: &'a AccelerometerModel,
    pub adis: &'a Device,
    pub astrix: &'a Device,
}

/// A prediction of [`Numbers`].
#[derive(Debug, Clone, Copy)]
pub(super) enum Pred {
    Hf,
    Lf,
    LfStationary,
    LfThermal,
    LfThermalHour,
}

/// A simulation at rest of [`Numbers`].
#[derive(Debug, Clone, Copy)]
pub(super) enum Sim {
    Hf,
    Lf,
}

/// A level the 95 % bounds cross.
#[derive(Debug, Clone, Copy)]
pub(super) enum Level {
    /// Position error of 1 m.
    Position1m,
    /// Orientation error of 2π rad.
    Orientation2pi,
}

/// How ours is measured.
#[derive(Debug, Clone, Copy)]
pub(super) enum Ours {
    /// The angular-acceleration PSD gain `P_33` of the HF prediction.
    AngularGain,
    /// Linear-acceleration (`true`) or angular-velocity ADEV at τ = 1 s, x axis.
    Adev1s(Pred, bool),
    /// LF model ASD over the thermal-limit ASD at 1 Hz.
    LfOverThermalAsd,
    /// The thermal-limit single accelerometer's ADEV at τ = 100 s.
    ThermalSingleAdev100s,
    /// Thermal-limit GF-INS linear ADEV σ(1000 s)/σ(1 s).
    ThermalFlatness,
    /// Mean leakage crossover over the axes.
    Crossover(Pred),
    /// Simulated 95 % bound (x) crossing a level.
    SimulatedCrossing(Sim, Level),
    /// Engine 95 % position bound (x) reaching 1 m.
    EngineReaches1m(Pred),
    /// Log-log slope of the simulated position bound after its 1 m crossing.
    GrowthExponent(Sim),
    /// First histogram time at which the position distribution fits Cauchy better.
    CauchyOnset(Sim),
    /// Engine: first time the position's tail ratio p95/p50 is 10 % off a Gaussian's (x).
    EngineNonGaussian(Pred),
    /// Frequency of the motion run's linear-acceleration ASD peak near a line.
    MotionLine(usize, f64),
    /// Start and end of the τ interval where HF beats the MEMS accelerometer.
    HfBeatsMemsFrom,
    HfBeatsMemsTo,
    /// Last τ where LF crosses the MEMS accelerometer.
    LfBeatsMemsTo,
    /// Last τ where the thermal-limit angular velocity crosses the FOG.
    ThermalFogTo,
    /// Angular-velocity ADEV (x) at τ (s).
    AngularAdevAt(Pred, f64),
    /// End of the τ interval where the GF-INS angular velocity beats the MEMS gyro.
    GyroBeatsMemsTo(Pred),
    /// predict's leakage onset (x).
    LeakageOnset(Pred),
    /// The thermal-limit model's ASD at 1 Hz.
    ThermalAsd1Hz,
}

const CALIBRATED: &str = "The measured curves of Figure 2 are not public; the bundled model (read-out floor + red excess) was fitted to the paper's numbers together, these among them (section Recalibration).";
const SHAPE: &str = "Position and orientation grow with the integrated low-frequency noise, which our fitted models carry only approximately (Figure 2's curves are not public below 0.1 Hz); this is where the models, not the method, differ from the paper (section Recalibration).";
const PEAK: &str = "Frequency of the highest simulated linear-acceleration ASD bin within ±25 % of the line (bins 0.1 mHz apart); the engine predicts the same lines (Eq. 18 generalised to a convolution).";
const GYRO: &str = "τ where the GF-INS angular-velocity ADEV rises through the ADIS16490 gyro's (IEEE 952 terms from its data sheet: angle random walk 0.09°/√h, bias instability 1.8°/h). The GF-INS angular velocity integrates a red angular acceleration: its deviation rises with τ and crosses the gyro's once; ours is within the paper's \"a few seconds\".";
const ONSET: &str = "predict's leakage_onset_s: the time at which the leakage's rms in the linear acceleration reaches the direct term's (the angular-velocity error integrated from zero, as the bounds), which is where the time series of Figure 5 leave their initial band.";
const MEMS: &str = "τ where the GF-INS linear-acceleration ADEV crosses the ADIS16490 accelerometer's (IEEE 952 terms from its data sheet; rate random walk not stated, so the MEMS curve stays flat at long τ).";

/// A number the paper states.
pub(super) struct Claim {
    pub quantity: &'static str,
    pub source: &'static str,
    pub paper_text: &'static str,
    pub paper: f64,
    pub unit: &'static str,
    pub ours: Ours,
    pub note: &'static str,
}

const fn claim(
    quantity: &'static str,
    source: &'static str,
    paper_text: &'static str,
    paper: f64,
    unit: &'static str,
    ours: Ours,
    note: &'static str,
) -> Claim {
    Claim {
        quantity,
        source,
        paper_text,
        paper,
        unit,
        ours,
        note,
    }
}

/// Every number the paper states that the report compares, in report order.
pub(super) const CLAIMS: &[Claim] = &[
    claim("Angular-acceleration PSD gain S_Ω̇/S_n at ℓ = 0.25 m", "Eq. 6", "1/(8ℓ²) = 2", 2.0, "1", Ours::AngularGain,
        "Eq. 6 as printed is 4× too small: each angular row of Eq. 4 sums four sensors weighted 1/(2√2ℓ), so the gain is 4/(8ℓ²) = 1/(2ℓ²). Ours is computed from the estimator's pseudo-inverse and matches Eq. 9's second term."),
    claim("HF linear-acceleration ADEV at τ = 1 s", "Sec. 5, Fig. 11", "~1e-5", 1e-5, "m/s²", Ours::Adev1s(Pred::Hf, true), CALIBRATED),
    claim("HF angular-velocity ADEV at τ = 1 s", "Sec. 5, Fig. 11", "~5e-4", 5e-4, "rad/s", Ours::Adev1s(Pred::Hf, false),
        "Fitted as above; the ratio of 50 between the two deviations needs an excess steeper than any single power law at fixed 1 s deviations (≈40 at most, near PSD exponent −2.4): the fitted f⁻⁴ excess reaches ~42, so the angular one is a few % low."),
    claim("LF linear-acceleration ADEV at τ = 1 s", "Sec. 5, Fig. 11", "~1e-7", 1e-7, "m/s²", Ours::Adev1s(Pred::Lf, true), CALIBRATED),
    claim("LF angular-velocity ADEV at τ = 1 s", "Sec. 5, Fig. 11", "~1e-5", 1e-5, "rad/s", Ours::Adev1s(Pred::Lf, false), CALIBRATED),
    claim("LF model ASD / thermal-limit ASD at 1 Hz", "Sec. 2", "1000", 1000.0, "1", Ours::LfOverThermalAsd,
        "The LF model's ASD at 1 Hz (its excess 4.67e-8, fitted with this ratio among the targets) against the thermal 5e-11/√f."),
    claim("Thermal-limit single-accelerometer ADEV (flat), at τ = 100 s", "Sec. 5", "≃5e-11", 5e-11, "m/s²", Ours::ThermalSingleAdev100s,
        "A 1/f PSD h/f has the flat Allan variance 2 ln2·h: √(2 ln 2)·5e-11 = 5.9e-11; the paper rounds it. (At τ = 1 s, one sample of the 1 Hz record, the samples carry the whole band up to fs/2: σ² = Cin(π)·h = 1.65h, 6.4e-11.)"),
    claim("Thermal-limit GF-INS linear ADEV, σ(1000 s)/σ(1 s)", "Sec. 5, Fig. 11 (flat blue trace)", "1 (flat, no leakage)", 1.0, "1", Ours::ThermalFlatness,
        "Leakage is negligible at the thermal limit; the deviation is flat between the record's edges: at τ = 1 s (one sample at 1 Hz) the samples carry the whole band up to fs/2 (for h/f, σ² = Cin(π)·h = 1.65h against the flat 2 ln2·h, 9 % higher in deviation), and the 1/T lowest frequency bends it down at τ approaching T/4."),
    claim("LF leakage crossover (finite record, default)", "Sec. 3.1, Fig. 4", "~6 mHz", 6e-3, "Hz", Ours::Crossover(Pred::Lf),
        "Our default treats the angular-velocity error as integrated from zero over the finite record (the exact expected Hann periodogram); docs/theory.md shows that the paper's hard 1/T cut underestimates the simulated leakage ~10× near 5/T. The crossover lies below the paper's because our fitted model is not Figure 2's measured curve."),
    claim("LF leakage crossover (stationary, 1/T cut)", "Sec. 3.1, Fig. 4", "~6 mHz", 6e-3, "Hz", Ours::Crossover(Pred::LfStationary),
        "The paper's own treatment (Eqs. 9–10, hard cut at 1/T): lower still, as expected; both depend on the unpublished low-frequency shape of the LF curve."),
    claim("HF: 95 % position error reaches 1 m (simulated)", "Sec. 4.1, Fig. 9", "~100 s", 100.0, "s", Ours::SimulatedCrossing(Sim::Hf, Level::Position1m), SHAPE),
    claim("HF: 95 % position error reaches 1 m (engine, leakage included)", "Sec. 4.1, Fig. 9", "~100 s", 100.0, "s", Ours::EngineReaches1m(Pred::Hf),
        "The engine's bound includes the leakage's generalised chi-square (docs/theory.md §7); it agrees with the simulation within 10 % at every output time (docs/validation.md)."),
    claim("HF: 95 % orientation error reaches 2π rad (simulated)", "Sec. 4.1, Fig. 9", "~200 s", 200.0, "s", Ours::SimulatedCrossing(Sim::Hf, Level::Orientation2pi), SHAPE),
    claim("LF: 95 % position error reaches 1 m (simulated)", "Sec. 4.1, Fig. 9", "~1000 s", 1000.0, "s", Ours::SimulatedCrossing(Sim::Lf, Level::Position1m), SHAPE),
    claim("LF: 95 % position error reaches 1 m (engine, leakage included)", "Sec. 4.1, Fig. 9", "~1000 s", 1000.0, "s", Ours::EngineReaches1m(Pred::Lf),
        "As for HF, leakage included."),
    claim("LF: 95 % orientation error reaches 2π rad (simulated)", "Sec. 4.1, Fig. 9", "~2000 s", 2000.0, "s", Ours::SimulatedCrossing(Sim::Lf, Level::Orientation2pi), SHAPE),
    claim("HF: position-error growth exponent after 1 m", "Sec. 4.1", "t⁵", 5.0, "1", Ours::GrowthExponent(Sim::Hf),
        "Log-log slope of the simulated 95 % bound from the 1 m crossing to the end of the record; the exponent follows the low-frequency slope of the noise model."),
    claim("LF: position-error growth exponent after 1 m", "Sec. 4.1", "t⁴", 4.0, "1", Ours::GrowthExponent(Sim::Lf),
        "As for HF: the slope follows the model's low-frequency exponent, not the paper's measured curve."),
    claim("HF: position distribution turns Cauchy-like", "Sec. 4.1, Fig. 7", "t > 500 s", 500.0, "s", Ours::CauchyOnset(Sim::Hf),
        "First histogram time (of 50, 100, 200, 300, 400, 500 s) at which two of three axes fit a Cauchy better than a Gaussian (KS distance). Leakage, hence the heavy tail, sets in earlier with our HF model."),
    claim("LF: position distribution turns Cauchy-like", "Sec. 4.1, Fig. 8", "~2000 s", 2000.0, "s", Ours::CauchyOnset(Sim::Lf),
        "First of 500, 1000, 2000, 4000, 6000, 10000 s; a coarse grid, so the ratio is within a factor of the grid step."),
    claim("Fig. 10: x-axis line (20 mHz)", "Sec. 4.2, Fig. 10", "20 mHz", 0.02, "Hz", Ours::MotionLine(0, 0.02), PEAK),
    claim("Fig. 10: y-axis line at 10 mHz", "Sec. 4.2, Fig. 10", "10 mHz", 0.01, "Hz", Ours::MotionLine(1, 0.01), PEAK),
    claim("Fig. 10: y-axis line at 20 mHz", "Sec. 4.2, Fig. 10", "20 mHz", 0.02, "Hz", Ours::MotionLine(1, 0.02), PEAK),
    claim("Fig. 10: z-axis line (10 mHz)", "Sec. 4.2, Fig. 10", "10 mHz", 0.01, "Hz", Ours::MotionLine(2, 0.01), PEAK),
    claim("HF beats the MEMS accelerometer from", "Sec. 5, Fig. 11", "a few 10 ms (~0.03 s)", 0.03, "s", Ours::HfBeatsMemsFrom,
        "τ where the GF-INS linear-acceleration ADEV crosses the ADIS16490 accelerometer's (IEEE 952 terms from its data sheet; rate random walk not stated, so the MEMS curve stays flat at long τ). Our HF model's read-out floor is the published 7.9e-7 m/s²/√Hz, so it is better already at the shortest τ of the record (1/fs = 0.01 s); a crossing at 0.03 s needs ~3e-4 m/s²/√Hz at 10–50 Hz, which Figure 2's curve must hold and the text does not describe."),
    claim("HF beats the MEMS accelerometer up to", "Sec. 5, Fig. 11", "a few s (~3 s)", 3.0, "s", Ours::HfBeatsMemsTo, MEMS),
    claim("LF beats the MEMS accelerometer up to", "Sec. 5, Fig. 11", "hundreds of s (~300 s)", 300.0, "s", Ours::LfBeatsMemsTo, MEMS),
    claim("Thermal-limit GF-INS angular velocity comparable to the FOG up to", "Sec. 5, Fig. 11", "~1000 s", 1000.0, "s", Ours::ThermalFogTo,
        "τ where the thermal-limit GF-INS angular-velocity ADEV rises through the Astrix gyro's. The Astrix NS values are stand-ins (Astrix 120 data sheet; flagged in models/astrix-ns.toml)."),
    claim("Thermal-limit GF-INS angular-velocity ADEV at τ = 1 s", "Abstract", "around 1e-10", 1e-10, "rad/s", Ours::AngularAdevAt(Pred::LfThermal, 1.0),
        "The thermal limit 5e-11/√f through the cube's angular PSD gain 1/(2ℓ²) = 8 (√8 = 2.83 in deviation) and one integration, on the LF record (1 Hz, 10 000 s). With Eq. 6 as printed (a gain 4× lower, row 1) it would be half, 1.4e-10: the paper's value is consistent with its Eq. 6."),
    claim("Thermal-limit GF-INS angular-velocity ADEV at τ = 1 h (record T = 14 400 s = 4τ)", "Abstract", "5e-7", 5e-7, "rad/s", Ours::AngularAdevAt(Pred::LfThermalHour, 3600.0),
        "On the shortest record whose τ reach 1 h at T/4 (fs = 1 Hz). The angular velocity of a flicker angular acceleration (PSD ∝ f⁻³ from the term's lowest frequency 1/T) depends on the record at long τ: the same command gives 4.5e-7 on T = 57 600 s and 5.6e-7 on T = 144 000 s (`gfins predict lf-thermal --duration-s T --tau-s 1,3600`), so the paper's 5e-7 corresponds to a record of about a day."),
    claim("HF angular velocity better than the MEMS gyro up to", "Abstract, Sec. 5", "a few seconds (~3 s)", 3.0, "s", Ours::GyroBeatsMemsTo(Pred::Hf),
        "τ where the GF-INS angular-velocity ADEV rises through the ADIS16490 gyro's (angle random walk 0.09°/√h = 2.6e-5 rad/s at 1 s). By the paper's own 1 s values (HF 5e-4 rad/s) the HF array is 19× worse than that gyro at 1 s, so the crossing must lie well below a second (5e-4·τ = 2.6e-5/√τ gives 0.14 s): \"a few seconds\" holds for LF (next row), not for HF."),
    claim("LF angular velocity better than the MEMS gyro up to", "Abstract, Sec. 5", "a few seconds (~3 s)", 3.0, "s", Ours::GyroBeatsMemsTo(Pred::Lf), GYRO),
    claim("HF beats the MEMS accelerometer up to (abstract)", "Abstract", "shorter than 10 s", 10.0, "s", Ours::HfBeatsMemsTo,
        "The same crossing as row 26, against the abstract's \"shorter than 10 s\" (Section 5 says \"a few seconds\", row 26): ours lies between the two statements."),
    claim("HF linear acceleration diverges after (leakage onset)", "Sec. 4.1, Fig. 5", "~50 s", 50.0, "s", Ours::LeakageOnset(Pred::Hf), ONSET),
    claim("LF linear acceleration corrupted for t > (leakage onset)", "Sec. 4.1, Fig. 5", "t > 2000 s", 2000.0, "s", Ours::LeakageOnset(Pred::Lf),
        "As for HF. Our LF model carries more noise below ~10 mHz than Figure 2's curve must (the simulated 1 m crossing comes at 0.50 of the paper's, row 14), so the angular-velocity error and its leakage grow sooner, as the position and orientation rows 14–16 show (0.35–0.54 of the paper's times)."),
    claim("Thermal limit of the LF accelerometer (ASD at 1 Hz)", "Discussion (vs Secs. 2 and 5)", "1e-11", 1e-11, "m/s²/√Hz", Ours::ThermalAsd1Hz,
        "The Discussion writes 1e-11; Sections 2 and 5 write 5e-11/√f (and its flat Allan deviation ≃5e-11), Section 2 with its reference [23]. The bundled lf-thermal uses 5e-11/√f: two sections state it, one with its source, and Figure 11's blue traces are computed from it; 1e-11 matches neither and looks like the order of magnitude rounded down."),
    claim("HF: position distribution stops being Gaussian (engine)", "Sec. 4.1, Fig. 7", "t > 500 s", 500.0, "s", Ours::EngineNonGaussian(Pred::Hf),
        "predict's position_error_non_gaussian_from_s: the first output time at which the tail ratio p95/p50 of the x error's magnitude is more than 10 % off a Gaussian's 2.906 (docs/theory.md §7); it precedes the KS verdict of rows 19–20, which asks for a better Cauchy fit."),
    claim("LF: position distribution stops being Gaussian (engine)", "Sec. 4.1, Fig. 8", "~2000 s", 2000.0, "s", Ours::EngineNonGaussian(Pred::Lf),
        "As for HF, on the LF record (predict gives the velocity's as well: velocity_error_non_gaussian_from_s)."),
];

/// The report's rows: every claim with ours measured.
pub(super) fn rows(n: &Numbers<'_>) -> Vec<ReportRow> {
    CLAIMS
        .iter()
        .map(|c| ReportRow {
            quantity: c.quantity,
            source: c.source,
            paper_text: c.paper_text,
            paper: c.paper,
            ours: measure(c.ours, n),
            unit: c.unit,
            note: c.note,
        })
        .collect()
}

/// Ours for one claim (NaN when not reached).
pub(super) fn measure(what: Ours, n: &Numbers<'_>) -> f64 {
    let pred = |p: Pred| match p {
        Pred::Hf => n.p_hf,
        Pred::Lf => n.p_lf,
        Pred::LfStationary => n.p_lf_stat,
        Pred::LfThermal => n.p_lft,
        Pred::LfThermalHour => n.p_lft_hour,
    };
    let sim = |s: Sim| match s {
        Sim::Hf => n.s_hf,
        Sim::Lf => n.s_lf,
    };
    let mems = |b: &NoiseBudget| device_adev(n.adis, Quantity::LinearAcceleration, &b.tau_s);
    match what {
        Ours::AngularGain => n.p_hf.inputs.gain_matrix[3][3],
        Ours::Adev1s(p, linear) => {
            let b = pred(p);
            let v = if linear {
                &b.linear_acceleration_adev.x
            } else {
                &b.angular_velocity_adev.x
            };
            at(&b.tau_s, v, 1.0)
        }
        Ours::LfOverThermalAsd => asd_at_1hz(n.lf) / asd_at_1hz(n.lft),
        Ours::ThermalSingleAdev100s => single_adev(n.lft, 100.0),
        Ours::ThermalFlatness => {
            let (t, v) = (&n.p_lft.tau_s, &n.p_lft.linear_acceleration_adev.x);
            at(t, v, 1000.0) / at(t, v, 1.0)
        }
        Ours::Crossover(p) => mean_axes(&pred(p).leakage_crossover_hz),
        Ours::SimulatedCrossing(s, level) => crossing(sim(s), level),
        Ours::EngineReaches1m(p) => pred(p)
            .position_error_p95_reaches_1m_s
            .x
            .unwrap_or(f64::NAN),
        Ours::GrowthExponent(s) => {
            let s = sim(s);
            let t1 = crossing(s, Level::Position1m);
            loglog_slope(
                &s.time_s,
                &s.position_error_p95_m.x,
                t1,
                s.inputs.settings.record.duration_s(),
            )
        }
        Ours::CauchyOnset(s) => cauchy_onset_s(sim(s)),
        Ours::EngineNonGaussian(p) => pred(p)
            .position_error_non_gaussian_from_s
            .x
            .unwrap_or(f64::NAN),
        Ours::MotionLine(axis, f0) => peak_near(n.s_lf_motion, axis, f0),
        Ours::HfBeatsMemsFrom => {
            better_interval(
                &n.p_hf.tau_s,
                &n.p_hf.linear_acceleration_adev.x,
                &mems(n.p_hf),
            )
            .0
        }
        Ours::HfBeatsMemsTo => {
            better_interval(
                &n.p_hf.tau_s,
                &n.p_hf.linear_acceleration_adev.x,
                &mems(n.p_hf),
            )
            .1
        }
        Ours::LfBeatsMemsTo => last(crossings(
            &n.p_lf.tau_s,
            &n.p_lf.linear_acceleration_adev.x,
            &mems(n.p_lf),
        )),
        Ours::AngularAdevAt(p, tau) => {
            let b = pred(p);
            at(&b.tau_s, &b.angular_velocity_adev.x, tau)
        }
        Ours::GyroBeatsMemsTo(p) => {
            let b = pred(p);
            better_interval(
                &b.tau_s,
                &b.angular_velocity_adev.x,
                &device_adev(n.adis, Quantity::AngularVelocity, &b.tau_s),
            )
            .1
        }
        Ours::LeakageOnset(p) => pred(p).leakage_onset_s.x.unwrap_or(f64::NAN),
        Ours::ThermalAsd1Hz => asd_at_1hz(n.lft),
        Ours::ThermalFogTo => last(crossings(
            &n.p_lft.tau_s,
            &n.p_lft.angular_velocity_adev.x,
            &device_adev(n.astrix, Quantity::AngularVelocity, &n.p_lft.tau_s),
        )),
    }
}

fn last(v: Vec<f64>) -> f64 {
    v.last().copied().unwrap_or(f64::NAN)
}

/// A model's ASD at 1 Hz (on a 10 Hz record, so that 1 Hz is in band).
fn asd_at_1hz(m: &AccelerometerModel) -> f64 {
    m.band_limited(&Record::new(10.0, 100.0).expect("valid"))
        .map_or(f64::NAN, |b| b.asd(1.0))
}

/// A single accelerometer's ADEV at `tau_s` on its model's own record.
fn single_adev(m: &AccelerometerModel, tau_s: f64) -> f64 {
    let r = m.record().expect("bundled models have a [record]");
    super::figures::single_adev(m, r, &[tau_s]).map_or(f64::NAN, |v| v[0])
}

/// A device's IEEE 952 ADEV at each τ (NaN when it does not measure `q`).
pub(super) fn device_adev(d: &Device, q: Quantity, taus: &[f64]) -> Vec<f64> {
    d.terms(q).map_or(vec![f64::NAN; taus.len()], |m| {
        taus.iter().map(|&t| m.adev(t)).collect()
    })
}

/// The value at τ = `t` (NaN when `t` is not one of the τ).
fn at(tau: &[f64], v: &[f64], t: f64) -> f64 {
    tau.iter()
        .position(|&x| (x - t).abs() < 1e-9 * t)
        .map_or(f64::NAN, |i| v[i])
}

/// When the simulated 95 % bound (x) crosses `level`.
fn crossing(s: &SimulationReport, level: Level) -> f64 {
    let (v, l) = match level {
        Level::Position1m => (&s.position_error_p95_m.x, 1.0),
        Level::Orientation2pi => (&s.orientation_error_p95_rad.x, 2.0 * std::f64::consts::PI),
    };
    crossing_time_s(&s.time_s, v, l).unwrap_or(f64::NAN)
}

/// τ where `a` and `b` cross (log-log interpolation), in increasing τ.
fn crossings(tau: &[f64], a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    for i in 1..tau.len() {
        let d0 = (a[i - 1] / b[i - 1]).ln();
        let d1 = (a[i] / b[i]).ln();
        if d0.is_finite() && d1.is_finite() && d0.signum() != d1.signum() {
            let s = d0 / (d0 - d1);
            out.push((tau[i - 1].ln() + s * (tau[i].ln() - tau[i - 1].ln())).exp());
        }
    }
    out
}

/// The τ interval in which `a < b`: from its first τ (or the crossing into it) to the
/// crossing out of it (NaN when it never ends within the τ range).
fn better_interval(tau: &[f64], a: &[f64], b: &[f64]) -> (f64, f64) {
    let x = crossings(tau, a, b);
    let starts_better = a.first().zip(b.first()).is_some_and(|(a, b)| a < b);
    if starts_better {
        (tau[0], x.first().copied().unwrap_or(f64::NAN))
    } else {
        (
            x.first().copied().unwrap_or(f64::NAN),
            x.get(1).copied().unwrap_or(f64::NAN),
        )
    }
}

/// Least-squares log-log slope of `y(t)` for `t` in `[t0, t1]`.
fn loglog_slope(t: &[f64], y: &[f64], t0: f64, t1: f64) -> f64 {
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(y)
        .filter(|(&t, &y)| t >= t0 && t <= t1 && t > 0.0 && y > 0.0)
        .map(|(&t, &y)| (t.ln(), y.ln()))
        .collect();
    let n = pts.len() as f64;
    if n < 3.0 {
        return f64::NAN;
    }
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// First histogram time at which at least two of the three position axes fit a Cauchy
/// distribution better (KS distance) than a Gaussian; NaN when none does.
fn cauchy_onset_s(sim: &SimulationReport) -> f64 {
    sim.histograms
        .iter()
        .find(|h| {
            [
                &h.position_error_m.x,
                &h.position_error_m.y,
                &h.position_error_m.z,
            ]
            .iter()
            .filter(|f| f.better_fit == gfins::stats::Fit::Cauchy)
            .count()
                >= 2
        })
        .map_or(f64::NAN, |h| h.time_s)
}

fn mean_axes(a: &Axes<Option<f64>>) -> f64 {
    let v: Vec<f64> = [a.x, a.y, a.z].into_iter().flatten().collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Frequency of the largest simulated linear-acceleration ASD bin of `axis` within ±25 % of
/// `f0`.
fn peak_near(s: &SimulationReport, axis: usize, f0: f64) -> f64 {
    let v = s.linear_acceleration_asd.get(axis);
    s.frequency_hz
        .iter()
        .zip(v)
        .filter(|(&f, _)| f > 0.75 * f0 && f < 1.25 * f0)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or(f64::NAN, |(&f, _)| f)
}
