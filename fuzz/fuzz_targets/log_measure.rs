//! A two-column `time,position` CSV log → `measure_cycle`: never panics.
//!
//! The parser is the simplest a log reader can be: one sample per line,
//! two comma-separated numbers; lines that are not (a header, comments,
//! garbage) are skipped. Non-finite and non-increasing samples are passed
//! through, since `measure_cycle` must refuse those itself.

#![no_main]

use libfuzzer_sys::fuzz_target;
use mrlc_core::measure::{measure_cycle, CycleOptions};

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

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let (time, position) = parse(&text);
    let _ = measure_cycle(&time, &position, &CycleOptions::default());
    // Unequal lengths must be refused, not indexed past.
    if !time.is_empty() {
        let _ = measure_cycle(&time[1..], &position, &CycleOptions::default());
    }
});
