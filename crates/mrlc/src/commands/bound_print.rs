//! The tables `mrlc bound` prints for an operating point, a solved value and
//! a robust bound (the JSON is the library's record as it is).

use mrlc_core::boundary::robust::{FoundBy, RobustBounds};
use mrlc_core::boundary::solve::{Side, Solved};
use mrlc_core::report::{LinearisedAbout, OperatingPoint};

use crate::number::sig;

fn or_none(value: Option<f64>, digits: usize, unit: &str, none: &str) -> String {
    match value {
        Some(v) => format!("{} {unit}", sig(v, digits)),
        None => none.to_string(),
    }
}

/// The loaded rest the exact answers are linearised about (model.md §13).
pub fn linearised_about(rest: &LinearisedAbout) {
    println!(
        "linearised about the loaded rest at kp = {} A/rad (model.md §13):",
        sig(rest.kp_a_per_rad, 6)
    );
    println!(
        "  position θ_eq                        {} rad",
        sig(rest.position_rad, 6)
    );
    println!(
        "  current i_eq                         {} A (powered clutch's field {} A/m)",
        sig(rest.current_a, 6),
        sig(rest.field_a_m, 6)
    );
    println!(
        "  torque slope k_T                     {} N·m/A",
        sig(rest.torque_slope_n_m_per_a, 6)
    );
    println!(
        "  load torque                          {} N·m",
        sig(rest.load_torque_n_m, 6)
    );
    println!(
        "  load stiffness k_load                {} N·m/rad",
        sig(rest.load_stiffness_n_m_per_rad, 6)
    );
    if rest.load_damping_n_m_s_per_rad != 0.0 {
        println!(
            "  load damping (in b_lin)              {} N·m·s/rad",
            sig(rest.load_damping_n_m_s_per_rad, 6)
        );
    }
    if rest.moves_with_kp {
        println!("  the rest moves with kp: kd_min is this kp's, kp_max is found about each kp's own rest");
    }
}

pub fn operating_point(op: &OperatingPoint) {
    let m = &op.margins;
    println!();
    let gains = match op.kp_max_a_per_rad {
        Some(_) => format!(
            "kp = {} A/rad, kd = {} A·s/rad",
            sig(m.kp_a_per_rad, 6),
            sig(m.kd_a_s_per_rad, 6)
        ),
        None => "the law as given".to_string(),
    };
    println!(
        "operating point {gains} ({}{} loop, damping {}: {})",
        if m.controller_kind.is_empty() {
            String::new()
        } else {
            format!("{} controller, ", m.controller_kind)
        },
        m.loop_kind,
        m.damping.as_str(),
        m.damping_meaning
    );
    println!(
        "  linearised loop                      {}",
        if m.stable { "stable" } else { "UNSTABLE" }
    );
    if let Some(v) = op.kd_min_a_s_per_rad {
        println!(
            "  kd_min at this kp (exact)            {} A·s/rad",
            sig(v, 6)
        );
    }
    if let Some(v) = op.kd_max_a_s_per_rad {
        let label = if m.loop_kind == "sampled" {
            "(exact, sampled)  "
        } else {
            "(exact)           "
        };
        println!("  kd_max at this kp {label} {} A·s/rad", sig(v, 6));
    }
    if let Some(v) = op.ki_max_a_per_rad_s {
        println!(
            "  ki_max at this kp, kd (exact)        {} A/(rad·s)",
            sig(v, 6)
        );
    }
    if let Some(v) = op.kp_max_a_per_rad {
        println!("  kp_max at this kd (exact)            {} A/rad", sig(v, 6));
    } else {
        println!("  kd_min, kp_max                       do not apply: the law takes its gains from its coefficients");
    }
    let gm = match (m.gain_margin_factor, m.gain_margin_db) {
        (Some(k), Some(db)) => format!("{} × the loop gain ({} dB)", sig(k, 5), sig(db, 4)),
        _ => "infinite (no loop-gain factor reaches the boundary)".into(),
    };
    println!("  gain margin                          {gm}");
    println!(
        "  phase margin                         {}",
        match (m.phase_margin_deg, m.gain_crossover_hz) {
            (Some(pm), Some(f)) => format!("{} deg at {} Hz", sig(pm, 4), sig(f, 4)),
            _ => "none (|L| never reaches 1)".into(),
        }
    );
    println!(
        "  delay margin                         {}",
        or_none(m.delay_margin_s, 4, "s", "none (unstable, or no crossover)")
    );
    println!(
        "  closed-loop bandwidth (−3 dB)        {}",
        or_none(m.bandwidth_hz, 4, "Hz", "none found")
    );
    let p = &m.dominant_pole;
    println!(
        "  dominant poles                       {} ± {}j 1/s: damping ratio ζ = {}, natural frequency {} rad/s",
        sig(p.real_per_s, 4),
        sig(p.imag_rad_s, 4),
        sig(p.damping_ratio, 4),
        sig(p.natural_frequency_rad_s, 4)
    );
    print_sides(op);
}

fn print_sides(op: &OperatingPoint) {
    if op.sides.is_empty() {
        return;
    }
    println!("  sides of every boundary:");
    for s in &op.sides {
        let (value, unit) = match (s.kd_a_s_per_rad, s.kp_a_per_rad, s.ki_a_per_rad_s) {
            (Some(v), _, _) => (v, "A·s/rad"),
            (_, Some(v), _) => (v, "A/rad"),
            (_, _, Some(v)) => (v, "A/(rad·s)"),
            _ => continue,
        };
        println!(
            "    {:<7} {:<20} {:>12} {unit:<8} {:<10} ({})",
            s.boundary,
            s.method,
            sig(value, 6),
            s.side,
            s.relative_margin
                .map_or("no bound".into(), |m| format!("{:+.1} %", 100.0 * m))
        );
    }
    println!(
        "  verdict: {}",
        if op.cycle_free {
            "cycle-free side of every exact boundary (the paper's eq. 29 and the paper-damping rows are shown for comparison only)"
        } else {
            "on the cycle side of at least one boundary: expect a limit cycle"
        }
    );
}

pub fn solved(s: &Solved) {
    println!();
    let side = match s.safe_side {
        Side::Below => "≤",
        Side::Above => "≥",
    };
    println!(
        "solved for {}: cycle-free for {side} {} {} (exact boundary, damping {}); now {} {}, {}",
        s.key,
        sig(s.boundary_value, 6),
        s.unit,
        s.damping.as_str(),
        sig(s.current_value, 6),
        s.unit,
        if s.current_is_safe {
            "on the safe side"
        } else {
            "on the cycle side"
        }
    );
    if s.crossings.len() > 1 {
        let all: Vec<String> = s
            .crossings
            .iter()
            .map(|c| format!("{} (safe {:?})", sig(c.value, 6), c.safe_side).to_lowercase())
            .collect();
        println!(
            "  every boundary in {}..{}: {}",
            sig(s.scan_low, 3),
            sig(s.scan_high, 3),
            all.join(", ")
        );
    }
    match &s.confirmation {
        None => println!("  not confirmed by simulation (--no-confirm)"),
        Some(c) => {
            println!(
                "  simulated at {} (safe side): {}; at {} (other side): {}",
                sig(c.safe_probe.value, 6),
                c.safe_probe.class,
                sig(c.cycle_probe.value, 6),
                c.cycle_probe.class
            );
            println!(
                "  {}: {}",
                if c.confirmed {
                    "confirmed"
                } else {
                    "NOT confirmed"
                },
                c.note
            );
        }
    }
}

pub fn robust(b: &RobustBounds) {
    println!();
    let boxed: Vec<String> = b
        .ranges
        .iter()
        .map(|r| {
            format!(
                "{} in [{}, {}] {}",
                r.key,
                sig(r.low, 6),
                sig(r.high, 6),
                r.unit
            )
        })
        .collect();
    println!(
        "robust over {} ({} grid values per key, damping {})",
        boxed.join(", "),
        b.grid_points_per_key,
        b.damping.as_str()
    );
    for w in &b.worst {
        let at: Vec<String> =
            w.at.iter()
                .map(|kv| format!("{} = {}", kv.key, sig(kv.value, 6)))
                .collect();
        let how = match (w.corners_exact, w.found_by) {
            (true, _) => "monotone on every grid line: the corners are exact",
            (false, FoundBy::Corner) => "not monotone; worst at a corner after the interior search",
            (false, FoundBy::Interior) => {
                "not monotone; worst inside the box (grid + compass search)"
            }
        };
        println!(
            "  {:<28} worst {} (nominal {}) at {}  [{how}]",
            w.quantity,
            sig(w.worst, 5),
            sig(w.nominal, 5),
            at.join(", ")
        );
    }
    println!(
        "  {}",
        if b.stable_over_box {
            "the operating point is stable (linearised) at every point evaluated"
        } else {
            "the operating point is UNSTABLE at some points of the box (a delay margin of 0 means unstable there)"
        }
    );
}
