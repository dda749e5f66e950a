//! The reproduction report: one section per claim of the paper, then a
//! summary table, rendered as Markdown.

use mrlc_core::report::reproduce::{Claim, Verdict};
use std::fmt::Write as _;

/// One claim, checked.
#[derive(Debug, Clone)]
pub struct ClaimReport {
    pub number: usize,
    pub title: String,
    /// The paper's statement, quoted or closely paraphrased, with its source.
    pub paper: String,
    /// Commands that check the claim on their own.
    pub commands: Vec<String>,
    /// Markdown: this model's figures and numbers.
    pub findings: String,
    /// Relative paths of the figures (PNG) shown in the section.
    pub figures: Vec<String>,
    /// Relative paths of the CSVs behind them.
    pub data: Vec<String>,
    /// Errata of model.md that matter here.
    pub errata: Vec<&'static str>,
    pub verdict: Verdict,
    /// One line for the summary table.
    pub summary: String,
}

impl ClaimReport {
    /// The section of `claim`: its statement and verdict from the core,
    /// the rest to be filled in by the claim's renderer.
    pub fn of<T>(claim: &Claim<T>) -> ClaimReport {
        ClaimReport {
            number: claim.number,
            title: claim.title.to_string(),
            paper: claim.paper.to_string(),
            commands: Vec::new(),
            findings: String::new(),
            figures: Vec::new(),
            data: Vec::new(),
            errata: claim.errata.clone(),
            verdict: claim.verdict,
            summary: String::new(),
        }
    }
}

/// Escapes a cell of a Markdown table.
pub fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// Renders the whole report.
pub fn render(preamble: &str, claims: &[ClaimReport], appendix: &str) -> String {
    let mut md = String::new();
    md.push_str(preamble);
    for c in claims {
        let _ = writeln!(md, "\n## Claim {}: {}\n", c.number, c.title);
        let _ = writeln!(md, "**Paper.** {}\n", c.paper);
        if !c.commands.is_empty() {
            md.push_str("**Check.**\n\n```sh\n");
            for command in &c.commands {
                let _ = writeln!(md, "{command}");
            }
            md.push_str("```\n\n");
        }
        let _ = writeln!(md, "**This model.** {}\n", c.findings.trim_end());
        for figure in &c.figures {
            let _ = writeln!(md, "![{figure}]({figure})\n");
        }
        if !c.data.is_empty() {
            let list: Vec<String> = c.data.iter().map(|d| format!("[`{d}`]({d})")).collect();
            let _ = writeln!(md, "Data: {}.\n", list.join(", "));
        }
        if !c.errata.is_empty() {
            let _ = writeln!(md, "Errata that matter here: {}.\n", c.errata.join("; "));
        }
        let _ = writeln!(md, "**Verdict: {}.**", c.verdict.as_str());
    }
    md.push_str("\n## Summary\n\n| # | claim | verdict | this model |\n|---|---|---|---|\n");
    for c in claims {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |",
            c.number,
            cell(&c.title),
            c.verdict.as_str(),
            cell(&c.summary)
        );
    }
    md.push_str(appendix);
    md
}
