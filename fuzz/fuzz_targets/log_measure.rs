//! A two-column `time,position` CSV log → `examine_log` (detection, then
//! the estimator) and `measure_cycle`: never panic.
//!
//! The parser is the simplest a log reader can be: one sample per line,
//! two comma-separated numbers; lines that are not (a header, comments,
//! garbage) are skipped. Non-finite and non-increasing samples are passed
//! through, since the library must refuse those itself. The first three
//! bytes choose the detection's options (false-alarm rate, samples per
//! period needed, a given quantisation step or none), so every branch of
//! the detection path (no cycle, undersampled, quantised, a cycle) is
//! reached with settings other than the defaults too.

#![no_main]

use libfuzzer_sys::fuzz_target;
use mrlc_core::measure::{examine_log, measure_cycle, CycleOptions};

fn parse(text: &str) -> (Vec<f64>, Vec<f64>) {
    let mut time = Vec::new();
    let mut position = Vec::new();
    for line in text.lines() {
        let Some((t, x)) = line.split_once(',') else {
            continue;
        };
        if let (Ok(t), Ok(x)) = (t.trim().parse::<f64>(), x.trim().parse::<f64>()) {
            time.push(t);
            position.push(x);
        }
    }
    (time, position)
}

/// Options from the first bytes of the input (valid and invalid alike).
fn options(data: &[u8]) -> CycleOptions {
    let byte = |i: usize| data.get(i).copied().unwrap_or(0);
    let mut o = CycleOptions::default();
    o.false_alarm_rate = [1e-3, 0.5, 1e-12, 0.0, 0.9][byte(0) as usize % 5];
    o.min_samples_per_period = [8.0, 4.0, 3.0, 1e6, f64::NAN][byte(1) as usize % 5];
    o.quantum_rad = [
        None,
        Some(1e-3),
        Some(2.0 * std::f64::consts::PI / 4096.0),
        Some(0.0),
    ][byte(2) as usize % 4];
    o
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let (time, position) = parse(&text);
    let _ = examine_log(&time, &position, &options(data));
    let _ = measure_cycle(&time, &position, &CycleOptions::default());
    // Unequal lengths must be refused, not indexed past.
    if !time.is_empty() {
        let _ = measure_cycle(&time[1..], &position, &CycleOptions::default());
    }
});
