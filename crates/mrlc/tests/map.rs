//! `mrlc map` and `mrlc map merge` end to end: determinism across thread
//! counts, resume after interruption, shards, and refusals. Grids are small
//! and runs short (30 s) so the whole file takes seconds.

use std::path::Path;
use std::process::{Command, Output};

const X: &str = "kp=0.2:0.8:4";
const Y: &str = "kd=0:0.04:3";

fn mrlc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mrlc"))
        .args(args)
        .output()
        .expect("mrlc runs")
}

fn ok(args: &[&str]) -> Output {
    let out = mrlc(args);
    assert!(
        out.status.success(),
        "mrlc {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs a refused command and returns its error message.
fn refused(args: &[&str]) -> String {
    let out = mrlc(args);
    assert!(!out.status.success(), "mrlc {args:?} should fail");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `mrlc map` of the test grid into `dir` with extra flags.
fn map(dir: &Path, extra: &[&str]) -> Output {
    let dir = dir.to_str().unwrap();
    let mut args = vec![
        "map",
        "--x",
        X,
        "--y",
        Y,
        "--t-end",
        "30",
        "--out",
        dir,
        "--no-plot",
    ];
    args.extend_from_slice(extra);
    ok(&args)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn the_map_is_byte_identical_for_any_thread_count() {
    let tmp = tempfile::tempdir().unwrap();
    let maps: Vec<String> = ["1", "2", "3"]
        .iter()
        .map(|threads| {
            let dir = tmp.path().join(format!("t{threads}"));
            map(&dir, &["--threads", threads]);
            read(&dir.join("map.csv"))
        })
        .collect();
    assert_eq!(maps[0], maps[1]);
    assert_eq!(maps[0], maps[2]);
    let lines: Vec<&str> = maps[0].lines().collect();
    assert_eq!(
        lines[0],
        "kp_a_per_rad,kd_a_s_per_rad,class,amplitude_rad,frequency_hz,growth_per_period,decided_by"
    );
    assert_eq!(lines.len(), 1 + 12);
    // Grid order: x fastest.
    assert!(lines[1].starts_with("0.2,0,"), "{}", lines[1]);
    assert!(lines[2].starts_with("0.4,0,"), "{}", lines[2]);
    assert!(lines[5].starts_with("0.2,0.02,"), "{}", lines[5]);
    // kp = 0.8, kd = 0 oscillates and kp = 0.2, kd = 0.04 converges.
    assert!(lines[4].contains(",limit_cycle,"), "{}", lines[4]);
    assert!(lines[9].contains(",converged,"), "{}", lines[9]);
}

#[test]
fn an_interrupted_run_resumes_to_the_same_map() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    map(&whole, &[]);
    let expected = read(&whole.join("map.csv"));

    // Stopped after 5 points, then resumed: only the other 7 are computed.
    let stopped = tmp.path().join("stopped");
    let first = map(&stopped, &["--max-points", "5"]);
    assert!(!stopped.join("map.csv").exists());
    assert!(String::from_utf8_lossy(&first.stdout).contains("remaining 7"));
    let second = map(&stopped, &["--threads", "2"]);
    assert!(
        stderr(&second).contains("5 already in the journal, computing 7"),
        "{}",
        stderr(&second)
    );
    assert_eq!(read(&stopped.join("map.csv")), expected);
    // Off a terminal, progress is plain lines on stderr.
    assert!(stderr(&second).contains("map: computed 7 points"));

    // Killed mid-write: the journal's last line is torn and map.csv missing.
    let killed = tmp.path().join("killed");
    map(&killed, &[]);
    let journal = killed.join("journal.csv");
    let text = read(&journal);
    let lines: Vec<&str> = text.lines().collect();
    let torn = format!("{}\n{}", lines[..9].join("\n"), &lines[9][..7]);
    std::fs::write(&journal, torn).unwrap();
    std::fs::remove_file(killed.join("map.csv")).unwrap();
    let resumed = map(&killed, &[]);
    assert!(
        stderr(&resumed).contains("8 already in the journal, computing 4"),
        "{}",
        stderr(&resumed)
    );
    assert_eq!(read(&killed.join("map.csv")), expected);
    // The repaired journal holds every point once.
    assert_eq!(read(&journal).lines().count(), 1 + 12);

    // A complete folder run again computes nothing and changes nothing.
    let again = map(&whole, &[]);
    assert!(stderr(&again).contains("12 already in the journal, computing 0"));
    assert_eq!(read(&whole.join("map.csv")), expected);
}

#[test]
fn a_folder_of_another_map_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("m");
    map(&dir, &["--max-points", "2"]);
    let d = dir.to_str().unwrap();
    let base = ["map", "--t-end", "30", "--out", d, "--no-plot"];
    let other_grid = refused(&[&base[..], &["--x", "kp=0.2:0.8:5", "--y", Y]].concat());
    assert!(other_grid.contains("other settings"), "{other_grid}");
    assert!(other_grid.contains("x axis"), "{other_grid}");
    let other_preset =
        refused(&[&base[..], &["--x", X, "--y", Y, "--current-limit", "1"]].concat());
    assert!(other_preset.contains("preset"), "{other_preset}");
    let other_options = refused(&["map", "--x", X, "--y", Y, "--t-end", "31", "--out", d]);
    assert!(
        other_options.contains("run option end_s: 30.0 in the folder, 31.0 in this command"),
        "{other_options}"
    );
    // A corrupt line in the middle of the journal is never trusted: it is
    // dropped, said so, and its point computed again.
    map(&dir, &[]);
    let expected = read(&dir.join("map.csv"));
    let journal = dir.join("journal.csv");
    let text = read(&journal).replacen(",converged,", ",convergd,", 1);
    std::fs::write(&journal, text).unwrap();
    let repaired = map(&dir, &[]);
    assert!(
        stderr(&repaired).contains("1 damaged journal line dropped"),
        "{}",
        stderr(&repaired)
    );
    assert!(stderr(&repaired).contains("11 already in the journal, computing 1"));
    assert_eq!(read(&dir.join("map.csv")), expected);
}

#[test]
fn merged_shards_equal_the_whole_map() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    map(&whole, &[]);
    let shards: Vec<String> = (0..3)
        .map(|k| {
            let dir = tmp.path().join(format!("shard{k}"));
            let out = map(&dir, &["--shard", &format!("{k}/3")]);
            assert!(String::from_utf8_lossy(&out.stdout).contains("complete"));
            dir.to_str().unwrap().to_string()
        })
        .collect();
    let merged = tmp.path().join("merged");
    let m = merged.to_str().unwrap();
    // Given in any order.
    ok(&[
        "map",
        "merge",
        &shards[2],
        &shards[0],
        &shards[1],
        "--out",
        m,
        "--no-plot",
    ]);
    assert_eq!(read(&merged.join("map.csv")), read(&whole.join("map.csv")));
    assert_eq!(
        read(&merged.join("summary.json")),
        read(&whole.join("summary.json"))
    );
    // The merged folder is a whole map: running its command resumes nothing.
    let again = map(&merged, &[]);
    assert!(stderr(&again).contains("computing 0"), "{}", stderr(&again));

    let out = tmp.path().join("bad").to_str().unwrap().to_string();
    let missing = refused(&["map", "merge", &shards[0], &shards[1], "--out", &out]);
    assert!(
        missing.contains("2/3") && missing.contains("missing"),
        "{missing}"
    );
    let twice = refused(&[
        "map", "merge", &shards[0], &shards[0], &shards[1], "--out", &out,
    ]);
    assert!(twice.contains("given twice"), "{twice}");

    let partial = tmp.path().join("partial");
    map(&partial, &["--shard", "2/3", "--max-points", "1"]);
    let p = partial.to_str().unwrap();
    let incomplete = refused(&["map", "merge", &shards[0], &shards[1], p, "--out", &out]);
    assert!(incomplete.contains("incomplete"), "{incomplete}");

    let other = tmp.path().join("other");
    let o = other.to_str().unwrap();
    ok(&[
        "map",
        "--x",
        X,
        "--y",
        Y,
        "--t-end",
        "20",
        "--out",
        o,
        "--no-plot",
        "--shard",
        "2/3",
    ]);
    let mismatched = refused(&["map", "merge", &shards[0], &shards[1], o, "--out", &out]);
    assert!(
        mismatched.contains("not shards of the same map"),
        "{mismatched}"
    );
}

#[test]
fn bad_grid_specs_and_shards_are_refused_clearly() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("m");
    let d = d.to_str().unwrap();
    for (x, message) in [
        ("kp", "no `=`"),
        ("kp=0:1", "2 part(s)"),
        ("kp=0:one:3", "STOP `one`"),
        ("kp=0:1:-3", "COUNT `-3`"),
        ("kp=1:0:3", "START must be below STOP"),
        ("kp=-1:1:3", "controller.kp_a_per_rad"),
        ("magnetic.lambda_1=1:2:3", "magnetic.lambda_1"),
        ("kd=0:1:3", "both axes sweep `kd`"),
    ] {
        let err = refused(&["map", "--x", x, "--y", "kd=0:0.05:3", "--out", d]);
        assert!(err.contains(message), "{x}: {err}");
        assert!(
            !Path::new(d).exists(),
            "{x}: a refused map must not create its folder"
        );
    }
    for (shard, message) in [
        ("3/3", "not below N"),
        ("1", "no `/`"),
        ("0/0", "at least 1"),
    ] {
        let err = refused(&["map", "--x", X, "--y", Y, "--out", d, "--shard", shard]);
        assert!(err.contains(message), "{shard}: {err}");
    }
}

#[test]
fn preset_keys_can_be_swept_and_the_figure_is_drawn() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("m");
    let d = dir.to_str().unwrap();
    let out = ok(&[
        "map",
        "--x",
        "magnetic.lambda1_per_s=5:10:2",
        "--y",
        "kd=0:0.04:2",
        "--kp",
        "0.5",
        "--t-end",
        "30",
        "--out",
        d,
    ]);
    let csv = read(&dir.join("map.csv"));
    assert!(
        csv.starts_with("magnetic.lambda1_per_s,kd_a_s_per_rad,class,"),
        "{csv}"
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("no Hurwitz comparison"));
    assert!(dir.join("map.png").exists() && dir.join("map.svg").exists());
}

#[test]
fn a_tied_key_is_an_axis_and_set_values_reach_the_manifest() {
    // The τ_T axis holds k_T (c scaled with λ); --set is part of the base
    // preset the manifest records, so a resume with another --set is refused.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let y = "magnetic.time_constant_s=0.05:0.13:2";
    let base = ["map", "--x", X, "--y", y, "--t-end", "30", "--out", d];
    ok(&[
        &base[..],
        &["--no-plot", "--set", "link.link_inertia_kg_m2=0.1"],
    ]
    .concat());
    let table = read(&dir.path().join("map.csv"));
    assert!(
        table
            .lines()
            .next()
            .unwrap()
            .contains("magnetic.time_constant_s"),
        "{table}"
    );
    assert_eq!(table.lines().count(), 1 + 4 * 2, "{table}");
    let manifest = read(&dir.path().join("manifest.json"));
    assert!(manifest.contains("link_inertia_kg_m2 = 0.1"), "{manifest}");
    let other = refused(
        &[
            &base[..],
            &["--no-plot", "--set", "link.link_inertia_kg_m2=0.2"],
        ]
        .concat(),
    );
    assert!(other.contains("preset"), "{other}");
}
