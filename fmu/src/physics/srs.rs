//! Shock response spectra (SRS) of base-acceleration records, by the ramp-invariant recursive
//! filter of ISO 18431-4 (Smallwood 1981).
//!
//! Each natural frequency f is a base-excited one-degree-of-freedom oscillator
//! z̈ + 2ζω ż + ω² z = −ü (ω = 2πf, z the displacement relative to the base, ü the base
//! acceleration), whose absolute acceleration is ẍ = −(ω² z + 2ζω ż). The recursion is the
//! exact solution of that oscillator for an input linear between samples ("ramp invariant"):
//! [`StepCoefficients`] holds the 2×2 transition of (z, ż) and the weights of the input at both
//! ends of a step, for any step length h. For a uniformly sampled record the absolute
//! acceleration it gives is the ISO 18431-4 filter exactly (its b/a coefficients are the same
//! map written as a second-order IIR), and because it is exact for any h, the same
//! [`SrsOscillator`] / [`RunningSrs`] can follow a simulation's internal steps of varying length.
//!
//! Conventions, the same as endaq-python's `shock_spectrum` and pyyeti's `srs` (`ic='zero'`):
//! the oscillator is at rest before the record, the input rises linearly from 0 over the one
//! sample interval before the first sample (the recursion started from zero), and after the last
//! sample it falls linearly to 0 over one interval. **Residual response**: the record is then
//! extended with zeros for one damped period 1/(f √(1−ζ²)) of each oscillator (for the whole
//! spectrum, at least one period of the lowest frequency): the free vibration after a record
//! decays by e^(−2πζ/√(1−ζ²)) per period, so its largest positive and negative excursions occur
//! within that first period.
//!
//! Kinds ([`SpectrumKind`]): absolute acceleration (maximax, and the positive and negative
//! sides), pseudo-velocity ω·max|z| (PVSS) and relative displacement max|z|.

use nalgebra::Complex;
use std::f64::consts::PI;
use std::fmt;

/// ζ = 0.05, Q = 1/(2ζ) = 10: the damping of the usual shock specifications.
pub const DEFAULT_DAMPING: f64 = 0.05;

/// The highest natural frequency a sampled record supports, as a fraction of its sample rate
/// (ISO 18431-4): above it, samples a third of a period apart or more say little about the
/// response's peak between them.
pub const MAX_FREQUENCY_OVER_SAMPLE_RATE: f64 = 1.0 / 3.0;

/// What the SRS functions refuse, each naming the problem.
#[derive(Clone, Debug, PartialEq)]
pub enum SrsError {
    /// The record has no samples.
    EmptyRecord,
    /// A sample is NaN or infinite (index from 0).
    NonFiniteSample { index: usize, value: f64 },
    /// The sample interval (or a step length) is not positive and finite.
    StepLength { value: f64 },
    /// ζ must satisfy 0 < ζ < 1 (an underdamped oscillator).
    Damping { value: f64 },
    /// No natural frequency was given.
    NoFrequencies,
    /// A natural frequency is not positive and finite.
    Frequency { value: f64 },
    /// A natural frequency at or above a third of the sample rate.
    AboveSampleRateLimit { frequency: f64, sample_rate: f64 },
    /// A 1/N-octave grid that cannot be built.
    Grid {
        fmin: f64,
        fmax: f64,
        per_octave: u32,
    },
    /// [`RunningSrs::advance`] was given a number of inputs other than its channels.
    Channels { expected: usize, found: usize },
    /// [`RunningSrs::set_state`] was given a state of the wrong length or with a non-finite
    /// value.
    State { expected: usize, found: usize },
}

impl fmt::Display for SrsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SrsError::EmptyRecord => write!(f, "the record is empty: an SRS needs samples"),
            SrsError::NonFiniteSample { index, value } => {
                write!(f, "sample {index} of the record is not finite ({value})")
            }
            SrsError::StepLength { value } => write!(
                f,
                "the sample interval / step length {value} s is not positive and finite"
            ),
            SrsError::Damping { value } => write!(
                f,
                "damping ratio {value} is outside (0, 1): the SRS oscillator must be underdamped"
            ),
            SrsError::NoFrequencies => write!(f, "no natural frequency given"),
            SrsError::Frequency { value } => {
                write!(f, "natural frequency {value} Hz is not positive and finite")
            }
            SrsError::AboveSampleRateLimit {
                frequency,
                sample_rate,
            } => write!(
                f,
                "natural frequency {frequency} Hz is at or above a third of the sample rate \
                 ({sample_rate} Hz / 3 = {} Hz): sample faster or lower the frequency",
                sample_rate / 3.0
            ),
            SrsError::Grid {
                fmin,
                fmax,
                per_octave,
            } => write!(
                f,
                "cannot build a 1/{per_octave}-octave grid from {fmin} Hz to {fmax} Hz: need \
                 0 < fmin ≤ fmax, both finite, and at least one band per octave"
            ),
            SrsError::Channels { expected, found } => {
                write!(f, "expected {expected} input channels, found {found}")
            }
            SrsError::State { expected, found } => write!(
                f,
                "a running SRS state of {expected} finite values was expected, got {found} \
                 values (or a non-finite one)"
            ),
        }
    }
}

impl std::error::Error for SrsError {}

/// Which peak of the oscillator's response a spectrum reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SpectrumKind {
    /// max |ẍ| of the absolute acceleration (the usual SRS) [m/s²].
    Maximax,
    /// max ẍ (the positive side) [m/s²].
    Positive,
    /// max (−ẍ) (the negative side, as a positive number) [m/s²].
    Negative,
    /// Pseudo-velocity ω · max |z| (PVSS) [m/s].
    PseudoVelocity,
    /// Relative displacement max |z| [m].
    RelativeDisplacement,
}

impl SpectrumKind {
    pub const ALL: [SpectrumKind; 5] = [
        SpectrumKind::Maximax,
        SpectrumKind::Positive,
        SpectrumKind::Negative,
        SpectrumKind::PseudoVelocity,
        SpectrumKind::RelativeDisplacement,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SpectrumKind::Maximax => "maximax",
            SpectrumKind::Positive => "positive",
            SpectrumKind::Negative => "negative",
            SpectrumKind::PseudoVelocity => "pvss",
            SpectrumKind::RelativeDisplacement => "reldisp",
        }
    }

    /// The kind named by [`name`](Self::name).
    pub fn from_name(name: &str) -> Option<SpectrumKind> {
        SpectrumKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// The peaks of one oscillator's response so far; every [`SpectrumKind`] is read from them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ResponsePeaks {
    /// Largest absolute acceleration ẍ (≥ 0: the oscillator starts at rest) [m/s²].
    pub max_acceleration: f64,
    /// Smallest absolute acceleration ẍ (≤ 0) [m/s²].
    pub min_acceleration: f64,
    /// Largest |z| [m].
    pub max_displacement: f64,
}

impl ResponsePeaks {
    /// The spectrum value of `kind` for an oscillator of angular frequency `omega` [rad/s].
    pub fn value(&self, kind: SpectrumKind, omega: f64) -> f64 {
        match kind {
            SpectrumKind::Maximax => self.max_acceleration.max(-self.min_acceleration),
            SpectrumKind::Positive => self.max_acceleration,
            SpectrumKind::Negative => -self.min_acceleration,
            SpectrumKind::PseudoVelocity => omega * self.max_displacement,
            SpectrumKind::RelativeDisplacement => self.max_displacement,
        }
    }

    #[inline(always)]
    fn update(&mut self, acceleration: f64, displacement: f64) {
        self.max_acceleration = self.max_acceleration.max(acceleration);
        self.min_acceleration = self.min_acceleration.min(acceleration);
        self.max_displacement = self.max_displacement.max(displacement.abs());
    }
}

fn check_damping(damping: f64) -> Result<(), SrsError> {
    if damping.is_finite() && damping > 0.0 && damping < 1.0 {
        Ok(())
    } else {
        Err(SrsError::Damping { value: damping })
    }
}

fn check_frequency(frequency: f64) -> Result<(), SrsError> {
    if frequency.is_finite() && frequency > 0.0 {
        Ok(())
    } else {
        Err(SrsError::Frequency { value: frequency })
    }
}

fn check_step(h: f64) -> Result<(), SrsError> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(SrsError::StepLength { value: h })
    }
}

/// The 1/N-octave grid f_k = fmin · 2^(k/N), k = 0, 1, … while f_k ≤ fmax (the last point
/// within 1e-9 relative of fmax counts).
pub fn octave_grid(fmin: f64, fmax: f64, per_octave: u32) -> Result<Vec<f64>, SrsError> {
    let ok = fmin.is_finite() && fmax.is_finite() && fmin > 0.0 && fmin <= fmax && per_octave > 0;
    if !ok {
        return Err(SrsError::Grid {
            fmin,
            fmax,
            per_octave,
        });
    }
    let n = per_octave as f64;
    let last = (n * (fmax / fmin).log2() + 1e-9).floor() as u32;
    Ok((0..=last).map(|k| fmin * (k as f64 / n).exp2()).collect())
}

/// φ₁(x) = (eˣ − 1)/x and φ₂(x) = (eˣ − 1 − x)/x², with eˣ, for complex x; a Taylor series
/// near 0 where the quotients would cancel.
fn phi_functions(x: Complex<f64>) -> (Complex<f64>, Complex<f64>, Complex<f64>) {
    let ex = x.exp();
    if x.norm() >= 1.0 {
        let one = Complex::new(1.0, 0.0);
        let phi1 = (ex - one) / x;
        let phi2 = (ex - one - x) / (x * x);
        return (ex, phi1, phi2);
    }
    // φ₁ = Σ x^k/(k+1)!, φ₂ = Σ x^k/(k+2)!; |x| < 1, so 20 terms reach rounding.
    let mut phi1 = Complex::new(0.0, 0.0);
    let mut phi2 = Complex::new(0.0, 0.0);
    let mut power = Complex::new(1.0, 0.0); // x^k
    let mut factorial = 1.0; // (k+1)!
    for k in 0..20 {
        factorial *= (k + 1) as f64;
        phi1 += power / factorial;
        phi2 += power / (factorial * (k + 2) as f64);
        power *= x;
    }
    (ex, phi1, phi2)
}

/// The exact step of the oscillator over a step of length h with the base acceleration linear
/// from u₀ to u₁: (z, ż)₁ = Φ (z, ż)₀ + g₀ u₀ + g₁ u₁.
///
/// With A the oscillator's matrix and b = (0, −1): Φ = e^{Ah}, g₀ = h (φ₁ − φ₂)(Ah) b,
/// g₁ = h φ₂(Ah) b, each matrix function of the 2×2 A evaluated through its eigenvalue
/// λ = −ζω + iω_d as F(A) = 2 Re(F(λh) (A − λ̄I)/(λ − λ̄)), which keeps every coefficient
/// accurate to rounding for any ωh (no 1/(ωh)³ cancellation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepCoefficients {
    /// The step length these coefficients are for [s].
    pub h: f64,
    /// Φ = [[p_zz, p_zv], [p_vz, p_vv]].
    p_zz: f64,
    p_zv: f64,
    p_vz: f64,
    p_vv: f64,
    /// Weights of u₀ and u₁ in z₁ and ż₁.
    g0_z: f64,
    g0_v: f64,
    g1_z: f64,
    g1_v: f64,
    /// ẍ = −(ω² z + 2ζω ż).
    omega2: f64,
    two_zeta_omega: f64,
}

impl StepCoefficients {
    /// Coefficients for angular frequency `omega` [rad/s], damping `zeta` and step `h` [s].
    /// The arguments are not checked here (the public constructors check them).
    pub fn new(omega: f64, zeta: f64, h: f64) -> StepCoefficients {
        let sigma = zeta * omega;
        let omega_d = omega * (1.0 - zeta * zeta).sqrt();
        let (ex, phi1, phi2) = phi_functions(Complex::new(-sigma * h, omega_d * h));
        let ratio = sigma / omega_d;
        // F(A) for F(λh) = c: [[Re c + ratio Im c, Im c / ω_d], [−ω² Im c / ω_d, Re c − ratio Im c]].
        let column_b = |c: Complex<f64>| (-c.im / omega_d, -(c.re - ratio * c.im)); // F(A) b
        let (g1_z, g1_v) = column_b(phi2);
        let (g0_z, g0_v) = column_b(phi1 - phi2);
        StepCoefficients {
            h,
            p_zz: ex.re + ratio * ex.im,
            p_zv: ex.im / omega_d,
            p_vz: -omega * omega * ex.im / omega_d,
            p_vv: ex.re - ratio * ex.im,
            g0_z: g0_z * h,
            g0_v: g0_v * h,
            g1_z: g1_z * h,
            g1_v: g1_v * h,
            omega2: omega * omega,
            two_zeta_omega: 2.0 * zeta * omega,
        }
    }

    /// (z, ż) after one step from (z, ż) with the input linear from `u0` to `u1`.
    #[inline(always)]
    fn advance(&self, z: f64, v: f64, u0: f64, u1: f64) -> (f64, f64) {
        (
            self.p_zz * z + self.p_zv * v + (self.g0_z * u0 + self.g1_z * u1),
            self.p_vz * z + self.p_vv * v + (self.g0_v * u0 + self.g1_v * u1),
        )
    }

    #[inline(always)]
    fn absolute_acceleration(&self, z: f64, v: f64) -> f64 {
        -(self.omega2 * z + self.two_zeta_omega * v)
    }
}

/// One SRS oscillator that can be stepped sample by sample or over steps of any length with
/// the base acceleration linear over each step; it keeps its response peaks.
#[derive(Clone, Debug, PartialEq)]
pub struct SrsOscillator {
    frequency: f64,
    damping: f64,
    coefficients: StepCoefficients,
    /// Relative displacement and velocity.
    z: f64,
    v: f64,
    peaks: ResponsePeaks,
}

impl SrsOscillator {
    /// An oscillator of natural frequency `frequency` [Hz] and damping ratio `damping`, at rest,
    /// with coefficients for the step `h` [s]. Refuses f ≥ 1/(3h), as for a record sampled
    /// at 1/h.
    pub fn new(frequency: f64, damping: f64, h: f64) -> Result<SrsOscillator, SrsError> {
        check_frequency(frequency)?;
        check_damping(damping)?;
        check_step(h)?;
        if frequency * h >= MAX_FREQUENCY_OVER_SAMPLE_RATE {
            return Err(SrsError::AboveSampleRateLimit {
                frequency,
                sample_rate: 1.0 / h,
            });
        }
        Ok(SrsOscillator {
            frequency,
            damping,
            coefficients: StepCoefficients::new(2.0 * PI * frequency, damping, h),
            z: 0.0,
            v: 0.0,
            peaks: ResponsePeaks::default(),
        })
    }

    pub fn frequency(&self) -> f64 {
        self.frequency
    }

    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// The step length of the cached coefficients [s].
    pub fn step_length(&self) -> f64 {
        self.coefficients.h
    }

    /// One step of the cached length with the base acceleration linear from `a_prev` to
    /// `a_next` [m/s²]. Non-finite inputs are refused and change nothing.
    pub fn step(&mut self, a_prev: f64, a_next: f64) -> Result<(), SrsError> {
        check_input(a_prev, a_next)?;
        let c = self.coefficients;
        self.apply(&c, a_prev, a_next);
        Ok(())
    }

    /// One step of length `h` (any positive length: the step is exact for an input linear over
    /// it). The coefficients are recomputed only when h differs from the cached one. Peaks are
    /// seen at step ends only.
    pub fn step_over(&mut self, h: f64, a_prev: f64, a_next: f64) -> Result<(), SrsError> {
        check_step(h)?;
        check_input(a_prev, a_next)?;
        if h != self.coefficients.h {
            self.coefficients = StepCoefficients::new(2.0 * PI * self.frequency, self.damping, h);
        }
        let c = self.coefficients;
        self.apply(&c, a_prev, a_next);
        Ok(())
    }

    /// One step with coefficients supplied by the caller (e.g. shared by many channels of the
    /// same frequency); they must be for this oscillator's frequency and damping.
    pub fn step_with(&mut self, coefficients: &StepCoefficients, a_prev: f64, a_next: f64) {
        self.apply(coefficients, a_prev, a_next);
    }

    #[inline(always)]
    fn apply(&mut self, c: &StepCoefficients, a_prev: f64, a_next: f64) {
        let (z, v) = c.advance(self.z, self.v, a_prev, a_next);
        self.z = z;
        self.v = v;
        self.peaks.update(c.absolute_acceleration(z, v), z);
    }

    /// Absolute acceleration ẍ now [m/s²].
    pub fn absolute_acceleration(&self) -> f64 {
        self.coefficients.absolute_acceleration(self.z, self.v)
    }

    /// Relative displacement z and velocity ż now [m, m/s].
    pub fn relative_motion(&self) -> (f64, f64) {
        (self.z, self.v)
    }

    pub fn peaks(&self) -> ResponsePeaks {
        self.peaks
    }

    /// The spectrum value of `kind` so far.
    pub fn value(&self, kind: SpectrumKind) -> f64 {
        self.peaks.value(kind, 2.0 * PI * self.frequency)
    }

    /// The peaks if the input fell linearly from `a_last` to 0 over one cached step and stayed
    /// 0 for one damped period (the residual response); the oscillator itself is unchanged.
    pub fn peaks_with_residual(&self, a_last: f64) -> ResponsePeaks {
        let mut copy = self.clone();
        let c = copy.coefficients;
        copy.apply(&c, a_last, 0.0);
        for _ in 0..residual_steps(self.frequency, self.damping, c.h) {
            copy.apply(&c, 0.0, 0.0);
        }
        copy.peaks
    }

    /// Back to rest, peaks cleared.
    pub fn reset(&mut self) {
        self.z = 0.0;
        self.v = 0.0;
        self.peaks = ResponsePeaks::default();
    }
}

fn check_input(a_prev: f64, a_next: f64) -> Result<(), SrsError> {
    for (index, value) in [(0, a_prev), (1, a_next)] {
        if !value.is_finite() {
            return Err(SrsError::NonFiniteSample { index, value });
        }
    }
    Ok(())
}

/// Zero samples after the record's fall to 0 that cover one damped period of the oscillator.
fn residual_steps(frequency: f64, damping: f64, h: f64) -> usize {
    let period = 1.0 / (frequency * (1.0 - damping * damping).sqrt());
    (period / h).ceil() as usize + 1
}

/// The response peaks at each natural frequency of a record.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    /// Natural frequencies [Hz].
    pub frequencies: Vec<f64>,
    pub damping: f64,
    /// Peaks per frequency (residual response included).
    pub peaks: Vec<ResponsePeaks>,
}

impl Spectrum {
    /// The spectrum of `kind`, one value per frequency.
    pub fn values(&self, kind: SpectrumKind) -> Vec<f64> {
        self.frequencies
            .iter()
            .zip(&self.peaks)
            .map(|(f, p)| p.value(kind, 2.0 * PI * f))
            .collect()
    }
}

/// Checks a record and its analysis settings (see [`SrsError`]).
pub fn check_record(
    record: &[f64],
    sample_interval: f64,
    frequencies: &[f64],
    damping: f64,
) -> Result<(), SrsError> {
    if record.is_empty() {
        return Err(SrsError::EmptyRecord);
    }
    if let Some((index, &value)) = record.iter().enumerate().find(|(_, a)| !a.is_finite()) {
        return Err(SrsError::NonFiniteSample { index, value });
    }
    check_step(sample_interval)?;
    check_damping(damping)?;
    if frequencies.is_empty() {
        return Err(SrsError::NoFrequencies);
    }
    for &f in frequencies {
        check_frequency(f)?;
        if f * sample_interval >= MAX_FREQUENCY_OVER_SAMPLE_RATE {
            return Err(SrsError::AboveSampleRateLimit {
                frequency: f,
                sample_rate: 1.0 / sample_interval,
            });
        }
    }
    Ok(())
}

/// The response peaks of a uniformly sampled base-acceleration record (samples `record` [m/s²]
/// every `sample_interval` [s]) at each of `frequencies` [Hz] for damping ratio `damping`,
/// residual response included (see the module documentation).
pub fn spectrum(
    record: &[f64],
    sample_interval: f64,
    frequencies: &[f64],
    damping: f64,
) -> Result<Spectrum, SrsError> {
    check_record(record, sample_interval, frequencies, damping)?;
    let coefficients: Vec<StepCoefficients> = frequencies
        .iter()
        .map(|&f| StepCoefficients::new(2.0 * PI * f, damping, sample_interval))
        .collect();
    let mut peaks = Vec::with_capacity(frequencies.len());
    let mut chunks = coefficients.chunks_exact(LANES);
    for chunk in &mut chunks {
        let lanes: &[StepCoefficients; LANES] = chunk.try_into().expect("chunks of LANES");
        let states = run_lanes(lanes, record);
        for (lane, state) in states.into_iter().enumerate() {
            let f = frequencies[peaks.len()];
            peaks.push(finish(&lanes[lane], state, record, f, damping));
        }
    }
    for c in chunks.remainder() {
        let f = frequencies[peaks.len()];
        let state = run_lanes(std::array::from_ref(c), record)[0];
        peaks.push(finish(c, state, record, f, damping));
    }
    Ok(Spectrum {
        frequencies: frequencies.to_vec(),
        damping,
        peaks,
    })
}

/// [`spectrum`] reduced to one kind: the value at each frequency.
pub fn shock_response_spectrum(
    record: &[f64],
    sample_interval: f64,
    frequencies: &[f64],
    damping: f64,
    kind: SpectrumKind,
) -> Result<Vec<f64>, SrsError> {
    match kind {
        SpectrumKind::Maximax | SpectrumKind::Positive | SpectrumKind::Negative => {
            check_record(record, sample_interval, frequencies, damping)?;
            let mut values = Vec::with_capacity(frequencies.len());
            let mut chunks = frequencies.chunks_exact(LANES);
            for chunk in &mut chunks {
                let lanes: &[f64; LANES] = chunk.try_into().expect("chunks of LANES");
                let peaks = acceleration_lanes(lanes, damping, sample_interval, record);
                values.extend(peaks.iter().map(|p| p.value(kind, 0.0)));
            }
            for f in chunks.remainder() {
                let peaks =
                    acceleration_lanes(std::array::from_ref(f), damping, sample_interval, record);
                values.push(peaks[0].value(kind, 0.0));
            }
            Ok(values)
        }
        SpectrumKind::PseudoVelocity | SpectrumKind::RelativeDisplacement => {
            Ok(spectrum(record, sample_interval, frequencies, damping)?.values(kind))
        }
    }
}

/// The absolute acceleration alone as the second-order recursion
/// y_k = b₀u_k + b₁u_{k−1} + b₂u_{k−2} − a₁y_{k−1} − a₂y_{k−2} (the ISO 18431-4 form), derived
/// from the state-space step by Cayley–Hamilton (a₁ = −tr Φ, a₂ = det Φ, b₀ = c g₁,
/// b₁ = c(Φg₁ + g₀ + a₁g₁), b₂ = c(Φg₀ + a₁g₀), c = −(ω², 2ζω)): half the arithmetic of the
/// state step, for the acceleration kinds.
#[derive(Clone, Copy, Debug)]
struct AccelerationFilter {
    a1: f64,
    a2: f64,
    b0: f64,
    b1: f64,
    b2: f64,
}

impl AccelerationFilter {
    fn new(c: &StepCoefficients) -> AccelerationFilter {
        let out = |z: f64, v: f64| c.absolute_acceleration(z, v);
        let phi = |z: f64, v: f64| (c.p_zz * z + c.p_zv * v, c.p_vz * z + c.p_vv * v);
        let a1 = -(c.p_zz + c.p_vv);
        let a2 = c.p_zz * c.p_vv - c.p_zv * c.p_vz;
        let (pg1z, pg1v) = phi(c.g1_z, c.g1_v);
        let (pg0z, pg0v) = phi(c.g0_z, c.g0_v);
        AccelerationFilter {
            a1,
            a2,
            b0: out(c.g1_z, c.g1_v),
            b1: out(pg1z + c.g0_z + a1 * c.g1_z, pg1v + c.g0_v + a1 * c.g1_v),
            b2: out(pg0z + a1 * c.g0_z, pg0v + a1 * c.g0_v),
        }
    }
}

/// Up to L acceleration recursions over the record and their residual responses.
#[inline(always)]
fn acceleration_lanes<const L: usize>(
    frequencies: &[f64; L],
    damping: f64,
    h: f64,
    record: &[f64],
) -> [ResponsePeaks; L] {
    let filters: [AccelerationFilter; L] = std::array::from_fn(|i| {
        AccelerationFilter::new(&StepCoefficients::new(
            2.0 * PI * frequencies[i],
            damping,
            h,
        ))
    });
    let pick =
        |f: fn(&AccelerationFilter) -> f64| -> [f64; L] { std::array::from_fn(|i| f(&filters[i])) };
    let (a1, a2, b0, b1, b2) = (
        pick(|c| c.a1),
        pick(|c| c.a2),
        pick(|c| c.b0),
        pick(|c| c.b1),
        pick(|c| c.b2),
    );
    let (mut y1, mut y2) = ([0.0; L], [0.0; L]);
    let (mut max_a, mut min_a) = ([0.0; L], [0.0; L]);
    let (mut u1, mut u2) = (0.0, 0.0);
    for &u0 in record {
        for i in 0..L {
            let y = b0[i] * u0 + b1[i] * u1 + b2[i] * u2 - a1[i] * y1[i] - a2[i] * y2[i];
            y2[i] = y1[i];
            y1[i] = y;
            max_a[i] = if y > max_a[i] { y } else { max_a[i] };
            min_a[i] = if y < min_a[i] { y } else { min_a[i] };
        }
        (u2, u1) = (u1, u0);
    }
    // The residual response, the lanes again side by side: step k counts for lane i while
    // k ≤ its own residual length (the fall to 0, then one damped period of zeros).
    let lengths: [usize; L] = std::array::from_fn(|i| residual_steps(frequencies[i], damping, h));
    let longest = lengths.iter().copied().max().unwrap_or(0);
    for k in 0..=longest {
        for i in 0..L {
            let y = b1[i] * u1 + b2[i] * u2 - a1[i] * y1[i] - a2[i] * y2[i];
            y2[i] = y1[i];
            y1[i] = y;
            let counts = k <= lengths[i];
            max_a[i] = if counts && y > max_a[i] { y } else { max_a[i] };
            min_a[i] = if counts && y < min_a[i] { y } else { min_a[i] };
        }
        (u2, u1) = (u1, 0.0);
    }
    std::array::from_fn(|i| ResponsePeaks {
        max_acceleration: max_a[i],
        min_acceleration: min_a[i],
        max_displacement: 0.0,
    })
}

/// Oscillators run side by side over a record: independent recursions interleaved, so that
/// the processor overlaps their latencies.
const LANES: usize = 16;

#[derive(Clone, Copy, Default)]
struct LaneState {
    z: f64,
    v: f64,
    peaks: ResponsePeaks,
}

/// Runs up to L oscillators over the record, coefficients laid out lane by lane (structure of
/// arrays) so that the compiler can keep the lanes in vector registers.
#[inline(always)]
fn run_lanes<const L: usize>(lanes: &[StepCoefficients; L], record: &[f64]) -> [LaneState; L] {
    let pick =
        |f: fn(&StepCoefficients) -> f64| -> [f64; L] { std::array::from_fn(|i| f(&lanes[i])) };
    let (p_zz, p_zv, p_vz, p_vv) = (
        pick(|c| c.p_zz),
        pick(|c| c.p_zv),
        pick(|c| c.p_vz),
        pick(|c| c.p_vv),
    );
    let (g0_z, g0_v, g1_z, g1_v) = (
        pick(|c| c.g0_z),
        pick(|c| c.g0_v),
        pick(|c| c.g1_z),
        pick(|c| c.g1_v),
    );
    let (omega2, two_zeta_omega) = (pick(|c| c.omega2), pick(|c| c.two_zeta_omega));
    let mut z = [0.0; L];
    let mut v = [0.0; L];
    let mut max_a = [0.0; L];
    let mut min_a = [0.0; L];
    let mut max_z = [0.0_f64; L];
    let mut u0 = 0.0;
    for &u1 in record {
        for i in 0..L {
            let zn = p_zz[i] * z[i] + p_zv[i] * v[i] + (g0_z[i] * u0 + g1_z[i] * u1);
            let vn = p_vz[i] * z[i] + p_vv[i] * v[i] + (g0_v[i] * u0 + g1_v[i] * u1);
            z[i] = zn;
            v[i] = vn;
            let a = -(omega2[i] * zn + two_zeta_omega[i] * vn);
            max_a[i] = if a > max_a[i] { a } else { max_a[i] };
            min_a[i] = if a < min_a[i] { a } else { min_a[i] };
            let d = zn.abs();
            max_z[i] = if d > max_z[i] { d } else { max_z[i] };
        }
        u0 = u1;
    }
    std::array::from_fn(|i| LaneState {
        z: z[i],
        v: v[i],
        peaks: ResponsePeaks {
            max_acceleration: max_a[i],
            min_acceleration: min_a[i],
            max_displacement: max_z[i],
        },
    })
}

/// The residual response of one oscillator after the record: the fall to 0 over one interval,
/// then one damped period of zeros.
fn finish(
    c: &StepCoefficients,
    state: LaneState,
    record: &[f64],
    frequency: f64,
    damping: f64,
) -> ResponsePeaks {
    let LaneState {
        mut z,
        mut v,
        mut peaks,
    } = state;
    let mut u0 = *record.last().expect("checked non-empty");
    for _ in 0..=residual_steps(frequency, damping, c.h) {
        (z, v) = c.advance(z, v, u0, 0.0);
        peaks.update(c.absolute_acceleration(z, v), z);
        u0 = 0.0;
    }
    peaks
}

/// A bank of oscillators over a frequency grid for several input channels, stepped along a
/// simulation: [`advance`](Self::advance) takes each step's length and the inputs at both of
/// its ends (linear in between), of any length and varying from step to step. Coefficients are
/// shared by the channels and cached for the last two step lengths (recomputed, a fraction of a
/// microsecond per frequency, only for a third); no allocation after construction.
#[derive(Clone, Debug, PartialEq)]
pub struct RunningSrs {
    frequencies: Vec<f64>,
    damping: f64,
    channels: usize,
    coefficients: Vec<StepCoefficients>,
    /// The coefficients of the step length used before the current one.
    spare: Vec<StepCoefficients>,
    /// Oscillator states and peaks, frequency-major: index `k * channels + channel`, so that
    /// one frequency's coefficients serve its channels side by side.
    z: Vec<f64>,
    v: Vec<f64>,
    peaks: Vec<ResponsePeaks>,
}

impl RunningSrs {
    /// A bank at rest. `frequencies` must be positive and finite (no sample-rate limit: steps
    /// may be of any length; peaks are only seen at step ends, so steps much longer than a
    /// third of a period under-read the peak).
    pub fn new(frequencies: &[f64], damping: f64, channels: usize) -> Result<Self, SrsError> {
        check_damping(damping)?;
        if frequencies.is_empty() {
            return Err(SrsError::NoFrequencies);
        }
        for &f in frequencies {
            check_frequency(f)?;
        }
        // Placeholder step (a sixth of the shortest period) until the first advance sets it.
        let h =
            MAX_FREQUENCY_OVER_SAMPLE_RATE * 0.5 / frequencies.iter().cloned().fold(0.0, f64::max);
        let coefficients: Vec<StepCoefficients> = frequencies
            .iter()
            .map(|&f| StepCoefficients::new(2.0 * PI * f, damping, h))
            .collect();
        let n = channels * frequencies.len();
        Ok(RunningSrs {
            frequencies: frequencies.to_vec(),
            damping,
            channels,
            spare: coefficients.clone(),
            coefficients,
            z: vec![0.0; n],
            v: vec![0.0; n],
            peaks: vec![ResponsePeaks::default(); n],
        })
    }

    pub fn frequencies(&self) -> &[f64] {
        &self.frequencies
    }

    pub fn damping(&self) -> f64 {
        self.damping
    }

    pub fn channels(&self) -> usize {
        self.channels
    }

    /// One step of length `h` with channel c's input linear from `start[c]` to `end[c]`.
    /// Refused (nothing changed) for a bad h, a wrong number of channels or a non-finite input.
    pub fn advance(&mut self, h: f64, start: &[f64], end: &[f64]) -> Result<(), SrsError> {
        check_step(h)?;
        for inputs in [start, end] {
            if inputs.len() != self.channels {
                return Err(SrsError::Channels {
                    expected: self.channels,
                    found: inputs.len(),
                });
            }
        }
        for (&a, &b) in start.iter().zip(end) {
            check_input(a, b)?;
        }
        if h != self.coefficients[0].h {
            // Two step lengths are kept: a fixed solver step and the shorter last step of a
            // communication interval then alternate without recomputing.
            if h != self.spare[0].h {
                for (c, &f) in self.spare.iter_mut().zip(&self.frequencies) {
                    *c = StepCoefficients::new(2.0 * PI * f, self.damping, h);
                }
            }
            std::mem::swap(&mut self.coefficients, &mut self.spare);
        }
        let m = self.channels;
        for (k, c) in self.coefficients.iter().enumerate() {
            let range = k * m..(k + 1) * m;
            let (z, v) = (&mut self.z[range.clone()], &mut self.v[range.clone()]);
            let peaks = &mut self.peaks[range];
            for ch in 0..m {
                let (zn, vn) = c.advance(z[ch], v[ch], start[ch], end[ch]);
                z[ch] = zn;
                v[ch] = vn;
                peaks[ch].update(c.absolute_acceleration(zn, vn), zn);
            }
        }
        Ok(())
    }

    fn index(&self, channel: usize, k: usize) -> usize {
        assert!(
            channel < self.channels && k < self.frequencies.len(),
            "index out of range"
        );
        k * self.channels + channel
    }

    /// The value of `kind` so far for `channel` at frequency index `k` (panics if either is out
    /// of range).
    pub fn value(&self, channel: usize, k: usize, kind: SpectrumKind) -> f64 {
        self.peaks[self.index(channel, k)].value(kind, 2.0 * PI * self.frequencies[k])
    }

    /// The spectrum of `kind` so far for `channel`.
    pub fn values(&self, channel: usize, kind: SpectrumKind) -> Vec<f64> {
        (0..self.frequencies.len())
            .map(|k| self.value(channel, k, kind))
            .collect()
    }

    /// The spectrum of `kind` for `channel` if its input fell linearly from `last_input` to 0
    /// over one step of the last [`advance`](Self::advance)'s length and stayed 0 for one
    /// damped period (the residual response, as in [`spectrum`]); the bank is unchanged.
    pub fn values_with_residual(
        &self,
        channel: usize,
        kind: SpectrumKind,
        last_input: f64,
    ) -> Vec<f64> {
        self.coefficients
            .iter()
            .zip(&self.frequencies)
            .enumerate()
            .map(|(k, (c, &f))| {
                let i = self.index(channel, k);
                let (mut z, mut v, mut peaks) = (self.z[i], self.v[i], self.peaks[i]);
                let mut u0 = last_input;
                for _ in 0..=residual_steps(f, self.damping, c.h) {
                    (z, v) = c.advance(z, v, u0, 0.0);
                    peaks.update(c.absolute_acceleration(z, v), z);
                    u0 = 0.0;
                }
                peaks.value(kind, 2.0 * PI * f)
            })
            .collect()
    }

    /// Back to rest, peaks cleared.
    pub fn reset(&mut self) {
        self.z.fill(0.0);
        self.v.fill(0.0);
        self.peaks.fill(ResponsePeaks::default());
    }

    /// Values per oscillator in [`state`](Self::state): z, ż and the three peaks.
    pub const STATE_PER_OSCILLATOR: usize = 5;

    /// The bank's state as plain numbers (for an FMU's get/serialize state): per frequency, per
    /// channel, z, ż, max ẍ, min ẍ, max |z|.
    pub fn state(&self) -> Vec<f64> {
        (0..self.z.len())
            .flat_map(|i| {
                let p = &self.peaks[i];
                [
                    self.z[i],
                    self.v[i],
                    p.max_acceleration,
                    p.min_acceleration,
                    p.max_displacement,
                ]
            })
            .collect()
    }

    /// Restores a [`state`](Self::state) of a bank with the same frequencies and channels;
    /// refused (nothing changed) when the length is wrong or a value is not finite.
    pub fn set_state(&mut self, values: &[f64]) -> Result<(), SrsError> {
        let expected = self.z.len() * Self::STATE_PER_OSCILLATOR;
        if values.len() != expected || values.iter().any(|v| !v.is_finite()) {
            return Err(SrsError::State {
                expected,
                found: values.len(),
            });
        }
        for (i, chunk) in values.chunks_exact(Self::STATE_PER_OSCILLATOR).enumerate() {
            self.z[i] = chunk[0];
            self.v[i] = chunk[1];
            self.peaks[i] = ResponsePeaks {
                max_acceleration: chunk[2],
                min_acceleration: chunk[3],
                max_displacement: chunk[4],
            };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ISO 18431-4 / Smallwood absolute-acceleration recursion as printed (b/a form),
    /// written out independently of the state-space step.
    fn smallwood(record: &[f64], f: f64, zeta: f64, h: f64) -> Vec<f64> {
        let w = 2.0 * PI * f;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let e = (-zeta * w * h).exp();
        let b = wd * h;
        let c = e * b.cos();
        let s = e * b.sin() / b;
        let (b0, b1, b2) = (1.0 - s, 2.0 * (s - c), e * e - s);
        let (a1, a2) = (-2.0 * c, e * e);
        let mut y = vec![0.0; record.len()];
        for k in 0..record.len() {
            let x = |i: usize| if k >= i { record[k - i] } else { 0.0 };
            let yp = |i: usize| if k >= i { y[k - i] } else { 0.0 };
            y[k] = b0 * x(0) + b1 * x(1) + b2 * x(2) - a1 * yp(1) - a2 * yp(2);
        }
        y
    }

    fn test_record(n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| ((k * 7919 % 1000) as f64 / 500.0 - 1.0) + (k as f64 * 0.01).sin())
            .collect()
    }

    #[test]
    fn step_equals_the_iso_recursion() {
        let record = test_record(4000);
        for f in [0.5, 3.0, 50.0, 700.0, 3000.0] {
            let h = 1e-4;
            let mut osc = SrsOscillator::new(f, 0.05, h).unwrap();
            let reference = smallwood(&record, f, 0.05, h);
            let mut prev = 0.0;
            let scale = reference.iter().fold(0.0_f64, |m, y| m.max(y.abs()));
            for (k, &a) in record.iter().enumerate() {
                osc.step(prev, a).unwrap();
                prev = a;
                // The b/a form cancels to ~ε/(ωh)² at low ωh, hence the input's scale (~1) too.
                let err = (osc.absolute_acceleration() - reference[k]).abs();
                assert!(
                    err <= 1e-10 * scale + 1e-10,
                    "f {f}: sample {k} off by {err}"
                );
            }
        }
    }

    #[test]
    fn steps_of_any_length_compose() {
        // Two half steps with the input linear over the whole step = one full step.
        let (f, h) = (40.0, 2e-3);
        let mut one = SrsOscillator::new(f, 0.05, h).unwrap();
        let mut two = one.clone();
        for k in 0..200 {
            let (a0, a1) = ((k as f64 * 0.3).sin(), ((k + 1) as f64 * 0.3).sin());
            one.step(a0, a1).unwrap();
            let mid = 0.5 * (a0 + a1);
            two.step_over(h / 2.0, a0, mid).unwrap();
            two.step_over(h / 2.0, mid, a1).unwrap();
            let (z1, v1) = one.relative_motion();
            let (z2, v2) = two.relative_motion();
            assert!(
                (z1 - z2).abs() <= 1e-12 * z1.abs().max(1e-6),
                "step {k}: z {z1} vs {z2}"
            );
            assert!(
                (v1 - v2).abs() <= 1e-12 * v1.abs().max(1e-4),
                "step {k}: v {v1} vs {v2}"
            );
        }
    }

    #[test]
    fn tiny_steps_keep_their_accuracy() {
        // A constant input a over a long time at ωh ≈ 6e-6: z → −a/ω² (static deflection).
        let (f, h, a) = (1.0, 1e-6, 3.0);
        let c = StepCoefficients::new(2.0 * PI * f, 0.05, h);
        // One step from rest with constant input: z = −a h²/2 to leading order.
        let (z, v) = c.advance(0.0, 0.0, a, a);
        assert!((z / (-a * h * h / 2.0) - 1.0).abs() < 1e-6, "z {z}");
        assert!((v / (-a * h) - 1.0).abs() < 1e-6, "v {v}");
        // A ramp from 0 to a over one step: z = −a h²/6.
        let (z, _) = c.advance(0.0, 0.0, 0.0, a);
        assert!((z / (-a * h * h / 6.0) - 1.0).abs() < 1e-6, "ramp z {z}");
    }

    #[test]
    fn errors_name_the_problem() {
        let f = [10.0];
        assert_eq!(spectrum(&[], 1e-3, &f, 0.05), Err(SrsError::EmptyRecord));
        assert!(matches!(
            spectrum(&[0.0, f64::NAN], 1e-3, &f, 0.05),
            Err(SrsError::NonFiniteSample { index: 1, .. })
        ));
        for zeta in [0.0, -0.1, 1.0, 1.5, f64::NAN] {
            assert!(matches!(
                spectrum(&[1.0], 1e-3, &f, zeta),
                Err(SrsError::Damping { .. })
            ));
        }
        let e = spectrum(&[1.0], 1e-3, &[333.4], 0.05).unwrap_err();
        assert!(matches!(e, SrsError::AboveSampleRateLimit { .. }), "{e}");
        assert!(e.to_string().contains("third of the sample rate"));
        assert!(spectrum(&[1.0], 1e-3, &[333.0], 0.05).is_ok());
        assert_eq!(
            spectrum(&[1.0], 1e-3, &[], 0.05),
            Err(SrsError::NoFrequencies)
        );
        assert!(matches!(
            spectrum(&[1.0], 0.0, &f, 0.05),
            Err(SrsError::StepLength { .. })
        ));
        assert!(matches!(
            spectrum(&[1.0], 1e-3, &[-1.0], 0.05),
            Err(SrsError::Frequency { .. })
        ));
        assert!(octave_grid(10.0, 1.0, 12).is_err());
        assert!(octave_grid(1.0, 10.0, 0).is_err());
    }

    #[test]
    fn refused_steps_change_nothing() {
        let mut bank = RunningSrs::new(&[5.0, 50.0], 0.05, 2).unwrap();
        bank.advance(1e-3, &[0.0, 0.0], &[1.0, 2.0]).unwrap();
        let before = bank.clone();
        assert!(bank.advance(1e-3, &[0.0], &[1.0]).is_err());
        assert!(bank.advance(f64::NAN, &[0.0, 0.0], &[1.0, 2.0]).is_err());
        assert!(bank
            .advance(1e-3, &[0.0, 0.0], &[f64::INFINITY, 2.0])
            .is_err());
        assert_eq!(bank, before);
    }

    #[test]
    fn acceleration_recursion_equals_the_state_step() {
        let record = test_record(5000);
        let freqs = octave_grid(1.0, 3000.0, 6).unwrap();
        let full = spectrum(&record, 1e-4, &freqs, 0.05).unwrap();
        for kind in [
            SpectrumKind::Maximax,
            SpectrumKind::Positive,
            SpectrumKind::Negative,
        ] {
            let fast = shock_response_spectrum(&record, 1e-4, &freqs, 0.05, kind).unwrap();
            for ((f, a), b) in freqs.iter().zip(&fast).zip(full.values(kind)) {
                assert!(
                    (a - b).abs() <= 1e-9 * b.abs().max(1e-3),
                    "{kind:?} {f} Hz: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn running_bank_follows_steps_of_varying_length() {
        // A piecewise-linear input on a 1 ms grid; one bank steps the grid, the other splits
        // every interval into two or three unequal steps along the same straight lines. The
        // recursion is exact for linear input, so both end in the same state.
        let freqs = octave_grid(2.0, 200.0, 3).unwrap();
        let mut uniform = RunningSrs::new(&freqs, 0.05, 2).unwrap();
        let mut irregular = uniform.clone();
        let h = 1e-3;
        let input = |k: usize| [((k * 37 % 11) as f64) - 5.0, (k as f64 * 0.05).cos()];
        for k in 0..600 {
            let (a, b) = (input(k), input(k + 1));
            uniform.advance(h, &a, &b).unwrap();
            let cuts: &[f64] = if k % 2 == 0 {
                &[0.0, 0.3, 1.0]
            } else {
                &[0.0, 0.1, 0.75, 1.0]
            };
            for w in cuts.windows(2) {
                let at = |s: f64| [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
                irregular
                    .advance((w[1] - w[0]) * h, &at(w[0]), &at(w[1]))
                    .unwrap();
            }
        }
        for (x, y) in uniform
            .state()
            .iter()
            .zip(irregular.state().iter())
            .step_by(5)
        {
            assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-6), "z {x} vs {y}");
        }
        // Its spectrum with the residual response is the record's (same samples, same h).
        let record: Vec<f64> = (1..=600).map(|k| input(k)[0]).collect();
        let mut bank = RunningSrs::new(&freqs, 0.05, 1).unwrap();
        let mut previous = 0.0;
        for &a in &record {
            bank.advance(h, &[previous], &[a]).unwrap();
            previous = a;
        }
        let offline = spectrum(&record, h, &freqs, 0.05).unwrap();
        for kind in SpectrumKind::ALL {
            assert_eq!(
                bank.values_with_residual(0, kind, previous),
                offline.values(kind),
                "{kind:?}"
            );
        }
        // And its state survives a round trip; a bad state is refused and changes nothing.
        let mut copy = RunningSrs::new(&freqs, 0.05, 1).unwrap();
        copy.set_state(&bank.state()).unwrap();
        assert_eq!(copy.state(), bank.state());
        let before = copy.clone();
        assert!(copy.set_state(&[0.0; 3]).is_err());
        assert_eq!(copy, before);
    }

    #[test]
    fn octave_grid_spacing() {
        let grid = octave_grid(1.0, 2000.0, 12).unwrap();
        assert_eq!(grid[0], 1.0);
        assert!((grid[12] - 2.0).abs() < 1e-12);
        assert!(*grid.last().unwrap() <= 2000.0);
        assert!(*grid.last().unwrap() * 2f64.powf(1.0 / 12.0) > 2000.0);
        assert_eq!(octave_grid(1.0, 8.0, 3).unwrap().len(), 10);
    }

    #[test]
    fn lanes_and_single_oscillators_agree() {
        let record = test_record(3000);
        let freqs = octave_grid(2.0, 300.0, 3).unwrap(); // 22 points: 5 chunks of 4 and 2 left
        let s = spectrum(&record, 1e-3, &freqs, 0.05).unwrap();
        for (k, &f) in freqs.iter().enumerate() {
            let mut osc = SrsOscillator::new(f, 0.05, 1e-3).unwrap();
            let mut prev = 0.0;
            for &a in &record {
                osc.step(prev, a).unwrap();
                prev = a;
            }
            assert_eq!(osc.peaks_with_residual(prev), s.peaks[k], "f {f}");
        }
    }
}
