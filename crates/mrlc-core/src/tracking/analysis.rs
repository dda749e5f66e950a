//! The tracking report of a run's samples (see [`super`] for the
//! criteria): the error over the window, its spectral lines against the
//! reference's, then the verdict.

use super::record::{TrackingClass, TrackingError, TrackingOptions, TrackingReport};
use super::signal::{
    amplitude_at, detrended, less_periodic_part, mean_half_swing, mismatch_after, refine,
};
use crate::measure::detect::{significant_lines, SpectralLine, GUARD_BINS};
use crate::model::reference::Reference;
use crate::numerics::fft::smooth_length_at_most;
use crate::validate::check;

/// Samples whose intervals differ from their mean by more than this
/// fraction are not evenly spaced.
const EVEN_SPACING: f64 = 1e-6;
/// A line whose strongest ordinate is within this many bins of a frequency
/// of the reference's is the reference's (an off-bin line peaks within
/// half a bin of its frequency; the rest is margin).
const REFERENCE_BINS: f64 = 2.0;
/// The reference's harmonics must lie this many bins apart for a line
/// halfway between two of them to stay a line of its own: more than
/// [`GUARD_BINS`] from each, or the detection merges it into theirs.
const MIN_HARMONIC_SPACING_BINS: f64 = 2.0 * (GUARD_BINS as f64 + 1.0);
/// Harmonics of the reference removed from the error before the cycle's
/// amplitude is read.
const MAX_HARMONICS: usize = 64;
/// Lines tried, strongest first, for one that persists.
const MAX_CANDIDATES: usize = 8;
/// A locked cycle's line lies at p/q·f_ref to this fraction of a bin (its
/// refined frequency is that accurate; a cycle slipping past a lock sits
/// tenths of a bin away).
const LOCK_BINS: f64 = 0.05;

/// The tracking report of the samples (t, θ_ref, θ) of a run that follows
/// `reference`, evenly spaced (the simulator's sample grid).
///
/// ```
/// use mrlc_core::model::reference::{Reference, Sine};
/// use mrlc_core::tracking::{track, TrackingClass, TrackingOptions};
/// use std::f64::consts::PI;
///
/// // A loop that lags a 0.1 Hz sine by a tenth of its amplitude.
/// let sine = Sine { offset_rad: 0.0, amplitude_rad: 1.0, frequency_hz: 0.1, phase_rad: 0.0 };
/// let t: Vec<f64> = (0..=20_000).map(|k| k as f64 * 0.01).collect();
/// let r: Vec<f64> = t.iter().map(|t| (2.0 * PI * 0.1 * t).sin()).collect();
/// let x: Vec<f64> = t.iter().map(|t| 0.9 * (2.0 * PI * 0.1 * t).sin()).collect();
/// let report = track(&t, &r, &x, &Reference::Sine(sine), &TrackingOptions::default())?;
/// assert_eq!(report.class, TrackingClass::Tracking);
/// assert!((report.peak_error_rad - 0.1).abs() < 1e-6);
/// # Ok::<(), mrlc_core::tracking::TrackingError>(())
/// ```
pub fn track(
    time_s: &[f64],
    reference_rad: &[f64],
    position_rad: &[f64],
    reference: &Reference,
    options: &TrackingOptions,
) -> Result<TrackingReport, TrackingError> {
    options.validate()?;
    let (start, spacing_s, settling_s) = window(time_s, reference_rad, position_rad, options)?;
    let error: Vec<f64> = reference_rad[start..]
        .iter()
        .zip(&position_rad[start..])
        .map(|(r, x)| r - x)
        .collect();
    let n = error.len() as f64;
    let mean = error.iter().sum::<f64>() / n;
    let keep = smooth_length_at_most(error.len());
    let spectral = Spectral {
        error: detrended(&error[error.len() - keep..]),
        raw: error[error.len() - keep..].to_vec(),
        spacing_s,
        span_s: keep as f64 * spacing_s,
    };
    let own = own_lines(
        reference,
        &reference_rad[reference_rad.len() - keep..],
        &spectral,
        options,
    );
    let mut report = TrackingReport {
        reference: reference.kind().to_string(),
        class: TrackingClass::Tracking,
        reason: String::new(),
        settling_s,
        window_s: (error.len() - 1) as f64 * spacing_s,
        rms_error_rad: (error.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
        peak_error_rad: error.iter().fold(0.0, |m: f64, e| m.max(e.abs())),
        mean_error_rad: mean,
        reference_frequency_hz: own.fundamental_hz,
        frequency_resolution_hz: 1.0 / spectral.span_s,
        cycle_frequency_hz: None,
        cycle_amplitude_rad: None,
        cycle_line_amplitude_rad: None,
        locked_periods: None,
        locked_harmonic: None,
    };
    verdict(&mut report, &spectral, &own, options);
    Ok(report)
}

/// The error's last N samples (N with small prime factors, for the FFT),
/// detrended for its spectrum and as they are for the time-domain tests
/// (a trend taken out of a periodic error would keep it from repeating),
/// their spacing and span.
struct Spectral {
    error: Vec<f64>,
    raw: Vec<f64>,
    spacing_s: f64,
    span_s: f64,
}

impl Spectral {
    fn bin_hz(&self, bin: f64) -> f64 {
        bin / self.span_s
    }
}

/// The reference's own frequencies: its fundamental (a sine's, a table's
/// strongest line), that line's amplitude, and a table's other lines (bins).
struct OwnLines {
    fundamental_hz: Option<f64>,
    amplitude_rad: f64,
    bins: Vec<usize>,
}

/// The first sample of the window, the spacing and the settling time.
fn window(
    time_s: &[f64],
    reference_rad: &[f64],
    position_rad: &[f64],
    options: &TrackingOptions,
) -> Result<(usize, f64, f64), TrackingError> {
    let n = time_s.len();
    if reference_rad.len() != n || position_rad.len() != n || n < 2 {
        return Err(TrackingError::Samples(format!(
            "{n} times, {} references, {} positions",
            reference_rad.len(),
            position_rad.len()
        )));
    }
    let (first, last) = (time_s[0], time_s[n - 1]);
    let spacing_s = (last - first) / (n - 1) as f64;
    if let Some(w) = time_s
        .windows(2)
        .find(|w| ((w[1] - w[0]) / spacing_s - 1.0).abs() > EVEN_SPACING)
    {
        return Err(TrackingError::Samples(format!(
            "the interval at t = {} s is {} s, the mean {spacing_s} s",
            w[0],
            w[1] - w[0]
        )));
    }
    let settling_s = options.settling_s.unwrap_or(first + 0.5 * (last - first));
    check(
        "settling_s",
        settling_s,
        settling_s < last,
        format!("< the last sample's time {last} s"),
    )?;
    let start = time_s.partition_point(|&t| t < settling_s);
    Ok((start, spacing_s, settling_s))
}

/// The reference's own lines over the spectral window (`reference_rad`,
/// its last N samples).
fn own_lines(
    reference: &Reference,
    reference_rad: &[f64],
    spectral: &Spectral,
    options: &TrackingOptions,
) -> OwnLines {
    let none = OwnLines {
        fundamental_hz: None,
        amplitude_rad: 0.0,
        bins: Vec::new(),
    };
    match reference {
        Reference::Sine(sine) => OwnLines {
            fundamental_hz: Some(sine.frequency_hz),
            amplitude_rad: sine.amplitude_rad,
            bins: Vec::new(),
        },
        Reference::Table(_) => {
            let lines =
                significant_lines(reference_rad, options.false_alarm_rate).unwrap_or_default();
            let Some(strongest) = lines
                .iter()
                .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
            else {
                return none;
            };
            let series = detrended(reference_rad);
            let (f, a) = refine(
                &series,
                spectral.spacing_s,
                spectral.bin_hz(strongest.bin as f64),
                1.0 / spectral.span_s,
            );
            OwnLines {
                fundamental_hz: Some(f),
                amplitude_rad: a,
                bins: lines.iter().map(|l| l.bin).collect(),
            }
        }
        Reference::Ramp(_) | Reference::Step(_) => none,
    }
}

impl OwnLines {
    /// The harmonic of the fundamental a line at `bin` is (within
    /// [`REFERENCE_BINS`]), if any.
    fn harmonic(&self, bin: usize, span_s: f64) -> Option<u32> {
        let per_bin = self.fundamental_hz? * span_s;
        let h = (bin as f64 / per_bin).round().max(1.0);
        ((bin as f64 - h * per_bin).abs() <= REFERENCE_BINS).then_some(h as u32)
    }

    /// Whether a line at `bin` is the reference's.
    fn has(&self, bin: usize, span_s: f64) -> bool {
        self.harmonic(bin, span_s).is_some()
            || self
                .bins
                .iter()
                .any(|&b| (b as f64 - bin as f64).abs() <= REFERENCE_BINS)
    }
}

/// Sets the class, the cycle and the reason.
fn verdict(
    report: &mut TrackingReport,
    spectral: &Spectral,
    own: &OwnLines,
    options: &TrackingOptions,
) {
    if let Some(f) = own.fundamental_hz {
        let periods = f * spectral.span_s;
        if periods < MIN_HARMONIC_SPACING_BINS {
            report.class = TrackingClass::Undetermined;
            report.reason = format!(
                "the {:.1} s read hold {periods:.1} periods of the reference's {f:.4} Hz; telling a cycle from its harmonics needs {MIN_HARMONIC_SPACING_BINS} ({:.0} s): run longer or settle sooner",
                spectral.span_s,
                MIN_HARMONIC_SPACING_BINS / f
            );
            return;
        }
    }
    let Some(lines) = significant_lines(&spectral.error, options.false_alarm_rate) else {
        report.class = TrackingClass::Undetermined;
        report.reason = format!(
            "{} samples after settling are too few for the spectral test",
            spectral.error.len()
        );
        return;
    };
    let (cycle, transient) = persistent_cycle(&lines, spectral, own, options);
    match cycle {
        Some(line) => with_cycle(report, spectral, own, options, line),
        None => without_cycle(report, &lines, spectral, own, options, transient),
    }
}

/// A line of the error, its frequency refined.
#[derive(Debug, Clone, Copy)]
struct Line {
    frequency_hz: f64,
    amplitude_rad: f64,
}

/// A line that decays across the window: its amplitude over the first
/// half and over the second.
#[derive(Debug, Clone, Copy)]
struct Transient {
    frequency_hz: f64,
    early_rad: f64,
    late_rad: f64,
}

/// The strongest line the reference does not have that persists across
/// the window, and the strongest that did not.
fn persistent_cycle(
    lines: &[SpectralLine],
    spectral: &Spectral,
    own: &OwnLines,
    options: &TrackingOptions,
) -> (Option<Line>, Option<Transient>) {
    let mut foreign: Vec<&SpectralLine> = lines
        .iter()
        .filter(|l| {
            !own.has(l.bin, spectral.span_s) && l.amplitude >= options.min_cycle_amplitude_rad
        })
        .collect();
    foreign.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    let resolution = 1.0 / spectral.span_s;
    let half = spectral.error.len() / 2;
    let mut transient = None;
    for line in foreign.into_iter().take(MAX_CANDIDATES) {
        let (f, a) = refine(
            &spectral.error,
            spectral.spacing_s,
            spectral.bin_hz(line.bin as f64),
            resolution,
        );
        let early = amplitude_at(&spectral.error[..half], spectral.spacing_s, f);
        let late = amplitude_at(&spectral.error[half..], spectral.spacing_s, f);
        if a < options.min_cycle_amplitude_rad {
            continue;
        }
        if late >= options.persistence * early {
            let line = Line {
                frequency_hz: f,
                amplitude_rad: a,
            };
            return (Some(line), transient);
        }
        transient.get_or_insert(Transient {
            frequency_hz: f,
            early_rad: early,
            late_rad: late,
        });
    }
    (None, transient)
}

/// A cycle rides on the tracking, or is locked to the reference.
fn with_cycle(
    report: &mut TrackingReport,
    spectral: &Spectral,
    own: &OwnLines,
    options: &TrackingOptions,
    line: Line,
) {
    let (frequency_hz, line_amplitude_rad) = (line.frequency_hz, line.amplitude_rad);
    let rest = match own.fundamental_hz {
        Some(f) => less_periodic_part(&spectral.raw, spectral.spacing_s, f, MAX_HARMONICS),
        None => spectral.error.clone(),
    };
    report.cycle_frequency_hz = Some(frequency_hz);
    report.cycle_amplitude_rad = Some(mean_half_swing(&rest));
    report.cycle_line_amplitude_rad = Some(line_amplitude_rad);
    report.class = TrackingClass::TrackingWithCycle;
    let Some(f_ref) = own.fundamental_hz else {
        report.reason = format!(
            "a line at {frequency_hz:.4} Hz, {line_amplitude_rad:.3e} rad, persisting across the window: a cycle riding on the {}",
            report.reference
        );
        return;
    };
    for q in 2..=options.max_locked_periods {
        let shift_s = q as f64 / f_ref;
        if 2.0 * shift_s > spectral.span_s {
            break;
        }
        let p = (frequency_hz * q as f64 / f_ref).round();
        let off_bins = (frequency_hz - p * f_ref / q as f64).abs() * spectral.span_s;
        let mismatch = mismatch_after(&spectral.raw, spectral.spacing_s, shift_s);
        if p >= 1.0 && off_bins <= LOCK_BINS && mismatch <= options.lock_tolerance {
            let p = p as u32;
            report.class = TrackingClass::Entrained;
            report.locked_periods = Some(q);
            report.locked_harmonic = Some(p);
            report.reason = format!(
                "a cycle at {frequency_hz:.4} Hz = {p}/{q} of the reference's {f_ref:.4} Hz: the error repeats every {q} reference periods (to {mismatch:.1e} of its rms)"
            );
            return;
        }
    }
    report.reason = format!(
        "a line at {frequency_hz:.4} Hz, {line_amplitude_rad:.3e} rad, not a harmonic of the reference's {f_ref:.4} Hz, persisting across the window, and the error does not repeat after 2 to {} reference periods: a cycle riding on the tracking",
        options.max_locked_periods
    );
}

/// No line of its own: tracking, or a cycle locked on a harmonic far
/// larger than the reference.
fn without_cycle(
    report: &mut TrackingReport,
    lines: &[SpectralLine],
    spectral: &Spectral,
    own: &OwnLines,
    options: &TrackingOptions,
    transient: Option<Transient>,
) {
    let of_reference = match own.fundamental_hz {
        Some(f) => format!("outside the reference's harmonics (k·{f:.4} Hz)"),
        None => "at all".to_string(),
    };
    report.reason = format!(
        "no spectral line of the error {of_reference} above the noise floor (false-alarm rate {}) and {:e} rad",
        options.false_alarm_rate, options.min_cycle_amplitude_rad
    );
    if let Some(t) = transient {
        report.reason += &format!(
            "; the line at {:.4} Hz decays ({:.2e} to {:.2e} rad across the window): a transient",
            t.frequency_hz, t.early_rad, t.late_rad
        );
    }
    let Some(f_ref) = own.fundamental_hz else {
        return;
    };
    let strongest = lines
        .iter()
        .filter_map(|l| own.harmonic(l.bin, spectral.span_s))
        .map(|h| {
            (
                h,
                amplitude_at(&spectral.error, spectral.spacing_s, h as f64 * f_ref),
            )
        })
        .max_by(|a, b| a.1.total_cmp(&b.1));
    let Some((h, amplitude)) = strongest else {
        return;
    };
    let locked = mismatch_after(&spectral.raw, spectral.spacing_s, 1.0 / f_ref);
    if own.amplitude_rad > 0.0
        && amplitude >= options.entrainment_ratio * own.amplitude_rad
        && locked <= options.lock_tolerance
    {
        report.class = TrackingClass::Entrained;
        report.locked_periods = Some(1);
        report.locked_harmonic = Some(h);
        report.cycle_frequency_hz = Some(h as f64 * f_ref);
        report.cycle_line_amplitude_rad = Some(amplitude);
        report.cycle_amplitude_rad = Some(mean_half_swing(&spectral.raw));
        report.reason = format!(
            "the error repeats with the reference ({locked:.1e} of its rms) but its line at {h}·{f_ref:.4} Hz is {amplitude:.3e} rad, {:.1} times the reference's amplitude: a cycle locked to the reference",
            amplitude / own.amplitude_rad
        );
    }
}
