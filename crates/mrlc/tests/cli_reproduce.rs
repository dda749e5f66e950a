//! `mrlc reproduce` through the real binary: the report, its figures and
//! data, as a reviewer would receive them.

use std::path::Path;
use std::process::Command;

fn reproduce(dir: &Path) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_mrlc"))
        .args(["reproduce", "--out", "out"])
        .current_dir(dir)
        .output()
        .expect("mrlc runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The image links of a Markdown text.
fn figures(report: &str) -> Vec<String> {
    report
        .lines()
        .filter_map(|l| l.strip_prefix("!["))
        .filter_map(|l| l.split_once("]("))
        .map(|(_, rest)| rest.trim_end_matches(')').to_string())
        .collect()
}

#[test]
fn report_covers_every_claim_with_figures_data_and_verdicts() {
    let dir = tempfile::tempdir().unwrap();
    let stdout = reproduce(dir.path());
    let out = dir.path().join("out");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for n in 1..=9 {
        assert!(
            report.contains(&format!("## Claim {n}:")),
            "claim {n} missing"
        );
    }
    assert_eq!(
        report.matches("**Verdict: ").count(),
        report.matches("## Claim ").count()
    );
    assert!(report.contains("## Summary") && report.contains("## The preset `paper`"));
    assert!(report.contains("| `clutch.inner_radius_m` | 0.0449 | R1 — Table I"));
    assert!(stdout.contains("wrote out/report.md"));

    let figures = figures(&report);
    assert_eq!(figures.len(), 13, "{figures:?}");
    for figure in &figures {
        let png = out.join(figure);
        let image = image::open(&png).unwrap_or_else(|e| panic!("{figure}: {e}"));
        assert!(
            image.width() >= 800 && image.height() >= 600,
            "{figure}: {}x{}",
            image.width(),
            image.height()
        );
        // Not blank: a figure has more than a handful of distinct colours.
        let rgb = image.to_rgb8();
        let mut colours: Vec<[u8; 3]> = rgb.pixels().step_by(97).map(|p| p.0).collect();
        colours.sort();
        colours.dedup();
        assert!(colours.len() > 8, "{figure} looks blank");
        let svg = std::fs::read_to_string(png.with_extension("svg")).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("<text") && svg.len() > 5_000,
            "{figure}: bad SVG"
        );
    }
    for link in report
        .lines()
        .flat_map(|l| l.split("](").skip(1))
        .filter_map(|r| r.split(')').next())
        .filter(|l| l.ends_with(".csv"))
    {
        let text =
            std::fs::read_to_string(out.join(link)).unwrap_or_else(|e| panic!("{link}: {e}"));
        assert!(text.lines().count() > 2, "{link} is empty");
    }
}
