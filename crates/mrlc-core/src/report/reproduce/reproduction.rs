//! The reproduction of the paper (model.md §10): every claim checked on a
//! preset, in order, each with its numbers, the paper's values, the
//! tolerances and a verdict.

use super::bandwidth::{self, Bandwidth};
use super::claim::{Claim, Verdict};
use super::conditions::{self, Conditions};
use super::context::Context;
use super::fig6::{self, TorqueVelocity};
use super::frequency::{self, FrequencyGrowth};
use super::prediction::{self, CyclePrediction};
use super::responses::{self, DerivativeGain, SingleCase};
use super::rig::{self, SampledRig};
use crate::preset::Preset;
use crate::report::error::ReportError;
use crate::report::provenance::Provenance;
use serde::Serialize;

/// The claims in the order they are checked, by short name.
pub const CLAIMS: [&str; 9] = [
    "Fig. 6: torque against velocity",
    "Fig. 10: kp = 0.1, kd = 0",
    "Fig. 11: kp = 0.5, kd = 0",
    "Fig. 12: kd = 0.01 and 0.026",
    "Eqs. 24-27: predicted cycle",
    "Eqs. 28-29: gains that satisfy them",
    "Eq. 30 and Fig. 13: frequency against kp",
    "Conclusion: magnetic bandwidth",
    "Sec. IV: the 1 kHz sampled rig",
];

/// The linearisation the analysis uses (E2), for the report's preamble.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Linearisation {
    /// b_lin = b + 2℘2, the fluid's own damping, N·m·s.
    pub fluid_b_lin_n_m_s: f64,
    /// b_lin = b, the paper's, N·m·s.
    pub paper_b_lin_n_m_s: f64,
    /// k_T, N·m/A.
    pub k_t_n_m_per_a: f64,
    /// τ_T, s.
    pub tau_t_s: f64,
    /// J, kg·m².
    pub inertia_kg_m2: f64,
}

/// Every claim of the paper, checked (`mrlc reproduce`).
#[derive(Debug, Clone, Serialize)]
pub struct ReproductionReport {
    /// The preset and its settings.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// The linearisation of the preset.
    pub linearisation: Linearisation,
    /// Claim 1.
    pub fig6: Claim<TorqueVelocity>,
    /// Claim 2.
    pub fig10: Claim<SingleCase>,
    /// Claim 3.
    pub fig11: Claim<SingleCase>,
    /// Claim 4.
    pub fig12: Claim<DerivativeGain>,
    /// Claim 5.
    pub prediction: Claim<CyclePrediction>,
    /// Claim 6.
    pub conditions: Claim<Conditions>,
    /// Claim 7.
    pub frequency: Claim<FrequencyGrowth>,
    /// Claim 8.
    pub bandwidth: Claim<Bandwidth>,
    /// Claim 9.
    pub rig: Claim<SampledRig>,
}

impl ReproductionReport {
    /// Each claim's number, title and verdict, in order.
    pub fn verdicts(&self) -> [(usize, &'static str, Verdict); 9] {
        macro_rules! v {
            ($c:expr) => {
                ($c.number, $c.title, $c.verdict)
            };
        }
        [
            v!(self.fig6),
            v!(self.fig10),
            v!(self.fig11),
            v!(self.fig12),
            v!(self.prediction),
            v!(self.conditions),
            v!(self.frequency),
            v!(self.bandwidth),
            v!(self.rig),
        ]
    }
}

/// Checks every claim on `preset`, in the order of [`CLAIMS`], calling
/// `on_claim(index)` as each starts (for progress). Parallel inside each
/// claim (rayon's global pool); the results do not depend on the schedule.
///
/// ```
/// use mrlc_core::prelude::*;
/// use mrlc_core::report::reproduce::{reproduce, Verdict};
/// use mrlc_core::report::Provenance;
///
/// let preset = Preset::paper();
/// let report = reproduce(Provenance::new(&preset, vec![]), &preset, |_| {})?;
/// // Fig. 11: kp = 0.5, kd = 0 ends in a limit cycle, as the paper shows.
/// assert_eq!(report.fig11.verdict, Verdict::Holds);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn reproduce(
    provenance: Provenance,
    preset: &Preset,
    mut on_claim: impl FnMut(usize),
) -> Result<ReproductionReport, ReportError> {
    let ctx = Context::new(preset)?;
    let on = &mut on_claim;
    Ok(ReproductionReport {
        provenance,
        linearisation: Linearisation {
            fluid_b_lin_n_m_s: ctx.fluid.b_lin_n_m_s,
            paper_b_lin_n_m_s: ctx.paper.b_lin_n_m_s,
            k_t_n_m_per_a: ctx.fluid.k_t_n_m_per_a,
            tau_t_s: ctx.fluid.tau_t_s,
            inertia_kg_m2: ctx.fluid.inertia_kg_m2,
        },
        fig6: check(0, on, || Ok(fig6::claim(&ctx)))?,
        fig10: check(1, on, || responses::fig10(&ctx))?,
        fig11: check(2, on, || responses::fig11(&ctx))?,
        fig12: check(3, on, || responses::fig12(&ctx))?,
        prediction: check(4, on, || prediction::claim(&ctx))?,
        conditions: check(5, on, || conditions::claim(&ctx))?,
        frequency: check(6, on, || frequency::claim(&ctx))?,
        bandwidth: check(7, on, || bandwidth::claim(&ctx))?,
        rig: check(8, on, || rig::claim(&ctx))?,
    })
}

/// Runs claim `index`, announcing it first; its error names it.
fn check<T>(
    index: usize,
    on_claim: &mut impl FnMut(usize),
    run: impl FnOnce() -> Result<T, ReportError>,
) -> Result<T, ReportError> {
    on_claim(index);
    run().map_err(|error| ReportError::Claim {
        claim: CLAIMS[index],
        error: Box::new(error),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::{kd_min, Method};
    use crate::linear::Damping;
    use crate::prediction::paper_eqs::PaperRoot;
    use crate::report::reproduce::Verdict;

    /// The whole reproduction once (about 3 s), each claim's verdict held
    /// against the number it rests on, computed here by another path.
    #[test]
    fn every_claim_is_judged_on_its_own_numbers() {
        let preset = Preset::paper();
        let mut started = Vec::new();
        let r = reproduce(Provenance::new(&preset, vec![]), &preset, |i| {
            started.push(i)
        })
        .unwrap();
        assert_eq!(started, (0..CLAIMS.len()).collect::<Vec<_>>());
        let numbers: Vec<usize> = r.verdicts().iter().map(|v| v.0).collect();
        assert_eq!(numbers, (1..=9).collect::<Vec<_>>());

        // Claim 4: the exact boundary is the library's kd_min (another code
        // path), the simulated one agrees with it to the bisection's
        // tolerance (for small velocities the full model is that linear
        // model), and neither is the paper's 0.025 within 1 %: a different value.
        let g = &r.fig12.findings;
        let model = preset.model().unwrap().with_gains(0.5, 0.0).unwrap();
        let exact = kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
        assert!((g.exact_fluid_kd_min_a_s_per_rad / exact - 1.0).abs() < 1e-9);
        let simulated = g.simulated.kd_min_a_s_per_rad.unwrap();
        assert!(
            (simulated - exact).abs() <= 2.0 * g.simulated.tolerance,
            "{simulated} vs {exact}"
        );
        assert_eq!(g.reported_value, (simulated / 0.025 - 1.0).abs() < 0.01);
        assert_eq!(r.fig12.verdict, Verdict::HoldsWithADifferentValue);

        // Claim 5: E6, the root β = kp·τ_l/kd does not satisfy p(jω) = 0,
        // and the corrected prediction meets its targets (docs/validation.md).
        let p = &r.prediction.findings;
        let spurious = p
            .paper
            .roots
            .iter()
            .find(|b| b.root == PaperRoot::KpTauLOverKd);
        assert!(!spurious.unwrap().satisfies_p_jw);
        assert!(p.corrected_ok && p.orbits_stable);
        assert_eq!(r.prediction.verdict, Verdict::of(p.printed_ok));

        // Claim 7: the trend is read off the simulated sweep at kp = 1 and 2.
        let f = &r.frequency.findings;
        let t = f.trend.unwrap();
        assert_eq!(Some(t.frequency_at_kp1_hz), f.at(1.0));
        assert!(
            (t.exponent - (t.frequency_at_kp2_hz / t.frequency_at_kp1_hz).log2()).abs() < 1e-12
        );
        // Fig. 13's two points are fitted exactly with λ and c free (fit docs).
        let full = f.full_model.fitted.as_ref().unwrap();
        assert!(full.worst_relative_error < 1e-6);

        // Claim 8: the simulated boundary grows with τ_T, as the verdict says.
        let b = &r.bandwidth.findings;
        let sim: Vec<f64> = b
            .rows
            .iter()
            .filter_map(|r| r.simulated_kd_min_a_s_per_rad)
            .collect();
        assert_eq!(
            b.increasing,
            sim.windows(2).all(|w| w[1] >= w[0]) && sim[sim.len() - 1] > sim[0]
        );
        assert_eq!(r.bandwidth.verdict, Verdict::of(b.increasing));

        // Claim 9: the continuous kd_min is the library's exact one.
        let rig = &r.rig.findings;
        assert!((rig.continuous_kd_min_a_s_per_rad / exact - 1.0).abs() < 1e-12);
    }
}
