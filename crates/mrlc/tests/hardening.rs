//! Regressions of the hostile tester's findings, one test each, named after
//! the defect. Every crafted input is made here (no binary fixtures); a
//! command that once hung runs under a timeout so that a regression fails
//! instead of stalling the suite.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const X: &str = "kp=0.2:0.8:2";
const Y: &str = "kd=0:0.04:2";
const TRAJECTORY_HEADER: &str =
    "time_s,position_rad,velocity_rad_s,field1_a_m,field2_a_m,current_a,commanded_current_a,torque1_n_m,torque2_n_m";

fn mrlc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mrlc"))
}

/// Runs `mrlc args`, killing it after `limit`.
fn run_within(args: &[&str], limit: Duration) -> Output {
    let mut child = mrlc()
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mrlc runs");
    let start = Instant::now();
    while child.try_wait().expect("mrlc can be waited for").is_none() {
        if start.elapsed() > limit {
            child.kill().ok();
            panic!("mrlc {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("mrlc's output")
}

fn run(args: &[&str]) -> Output {
    run_within(args, Duration::from_secs(120))
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn ok(args: &[&str]) -> Output {
    let out = run(args);
    assert!(out.status.success(), "mrlc {args:?}: {}", stderr(&out));
    out
}

/// The error message of a refused command (exit code 1, no panic).
fn refused(args: &[&str]) -> String {
    let out = run(args);
    let message = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "mrlc {args:?}: {message}");
    assert!(!message.contains("panicked"), "mrlc {args:?}: {message}");
    message
}

fn map_args<'a>(dir: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "map",
        "--x",
        X,
        "--y",
        Y,
        "--t-end",
        "20",
        "--out",
        dir,
        "--no-plot",
    ];
    args.extend_from_slice(extra);
    args
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[cfg(target_os = "linux")]
#[test]
fn stdout_full_is_an_error_not_a_panic() {
    for args in [
        &["simulate", "--t-end", "10"][..],
        &["describe", "--yield-stress", "1000"][..],
        // Not (yet) printed through outln!: caught by the panic hook.
        &["preset", "show", "paper"][..],
    ] {
        let out = mrlc()
            .args(args)
            .stdout(std::fs::File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        let message = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {message}");
        assert!(
            message.contains("error: cannot write to standard output"),
            "{args:?}: {message}"
        );
        assert!(!message.contains("panicked"), "{args:?}: {message}");
    }
}

#[cfg(unix)]
#[test]
fn a_closed_pipe_still_ends_quietly() {
    let mut child = mrlc()
        .args(["preset", "show", "paper"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(stderr(&out), "");
}

#[test]
fn negative_values_reach_the_range_checks() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("m");
    let d = d.to_str().unwrap();
    let e = refused(&["simulate", "--t-end", "-1"]);
    assert!(e.contains("end_s = -1 is out of range"), "{e}");
    // Signed exponents and infinities, which clap's number test misses.
    let e = refused(&["simulate", "--rtol", "-1e-8"]);
    assert!(e.contains("rtol = -1e-8 is out of range"), "{e}");
    let e = refused(&["simulate", "--t-end", "-inf"]);
    assert!(e.contains("end_s = -inf is out of range"), "{e}");
    let mut args = map_args(d, &[]);
    args[6] = "-5";
    let e = refused(&args);
    assert!(e.contains("end_s = -5 is out of range"), "{e}");
    let e = refused(&map_args(d, &["--current-limit", "-2"]));
    assert!(e.contains("-2 is out of range"), "{e}");
    let e = refused(&["describe", "--yield-stress", "-1"]);
    assert!(e.contains("--yield-stress = -1 is out of range"), "{e}");
    let e = refused(&["describe", "--amplitudes", "-1,2"]);
    assert!(e.contains("--amplitudes = -1 is out of range"), "{e}");
    let e = refused(&["predict", "--kp", "-1"]);
    assert!(e.contains("kp_a_per_rad = -1 is out of range"), "{e}");
    assert!(!tmp.path().join("m").exists());
}

#[test]
fn threads_are_bounded() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("m");
    for n in ["100000", "0"] {
        let e = refused(&map_args(d.to_str().unwrap(), &["--threads", n]));
        assert!(
            e.contains(&format!("threads = {n} is out of range: allowed 1..=256")),
            "{e}"
        );
    }
    assert!(!d.exists(), "refused before the folder is made");
}

#[test]
fn the_step_limit_error_names_the_flag_that_raises_it() {
    let e = refused(&["simulate", "--t-end", "10", "--max-steps", "5"]);
    assert!(e.contains("after 5 steps"), "{e}");
    assert!(e.contains("--max-steps"), "{e}");
    // Said once (regression: the cause was both in the message and its
    // source, so the chained message repeated it).
    assert_eq!(e.matches("after 5 steps").count(), 1, "{e}");
}

#[test]
fn huge_simulate_outputs_are_refused_up_front() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("D");
    let d = d.to_str().unwrap();
    for args in [
        &["simulate", "--t-end", "1e12", "--out", d][..],
        &["simulate", "--sample-rate", "1e9", "--out", d][..],
    ] {
        let e = run_within(args, Duration::from_secs(10));
        let e = stderr(&e);
        for flag in ["--max-output-bytes", "--t-end", "--sample-rate"] {
            assert!(e.contains(flag), "{args:?}: {e}");
        }
    }
    let log = tmp.path().join("rig.csv");
    let e = refused(&["simulate", "--t-end", "1e9", "--log", log.to_str().unwrap()]);
    assert!(e.contains("--log-rate"), "{e}");
    assert!(!tmp.path().join("D").exists() && !log.exists());
    // The limit is the user's to raise or lower.
    let e = refused(&[
        "simulate",
        "--t-end",
        "10",
        "--out",
        d,
        "--max-output-bytes",
        "1000",
    ]);
    assert!(e.contains("more than --max-output-bytes = 1000"), "{e}");
}

#[test]
fn rig_log_time_stamps_are_distinct_at_10_mhz() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("rig.csv");
    ok(&[
        "simulate",
        "--t-end",
        "0.002",
        "--log",
        log.to_str().unwrap(),
        "--log-rate",
        "1e7",
    ]);
    let text = read(&log);
    let times: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(times.len() > 19_000, "{} rows", times.len());
    assert!(
        times.windows(2).all(|w| w[1] > w[0]),
        "repeated time stamps"
    );
}

#[test]
fn plot_refuses_non_finite_and_absurd_values() {
    let tmp = tempfile::tempdir().unwrap();
    let write = |name: &str, rows: &[&str]| {
        let dir = tmp.path().join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let text = format!("{TRAJECTORY_HEADER}\n{}\n", rows.join("\n"));
        std::fs::write(dir.join("trajectory.csv"), text).unwrap();
        dir.to_str().unwrap().to_string()
    };
    let nan = write("nan", &["0,0.5,0,0,0,0,0,0,0", "0.01,NaN,0,0,0,0,0,0,0"]);
    let e = refused(&["plot", &nan]);
    assert!(e.contains("line 3: position_rad = NaN"), "{e}");
    let inf = write("inf", &["0,0.5,0,0,0,0,0,0,0", "0.01,0.5,-inf,0,0,0,0,0,0"]);
    let e = refused(&["plot", &inf]);
    assert!(e.contains("line 3: velocity_rad_s = -inf"), "{e}");
    let huge = write(
        "huge",
        &["0,1.7e308,0,0,0,0,0,0,0", "0.01,-1.7e308,0,0,0,0,0,0,0"],
    );
    let out = run_within(&["plot", &huge], Duration::from_secs(30));
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("axis would run from"),
        "{}",
        stderr(&out)
    );
    let large = write("large", &["0,1e200,0,0,0,0,0,0,0", "0.01,0,0,0,0,0,0,0,0"]);
    let out = run_within(&["plot", &large], Duration::from_secs(30));
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    #[cfg(unix)]
    {
        let zero = tmp.path().join("zero");
        std::fs::create_dir_all(&zero).unwrap();
        std::os::unix::fs::symlink("/dev/zero", zero.join("trajectory.csv")).unwrap();
        let out = run_within(&["plot", zero.to_str().unwrap()], Duration::from_secs(30));
        assert!(
            stderr(&out).contains("is not a regular file"),
            "{}",
            stderr(&out)
        );
    }
}

#[test]
fn describe_refuses_amplitudes_beyond_its_bound() {
    let e = refused(&[
        "describe",
        "--yield-stress",
        "1000",
        "--amplitudes",
        "1e308",
    ]);
    assert!(
        e.contains("--amplitudes = 1e308") && e.contains("allowed > 0 and <= 1e6"),
        "{e}"
    );
    let out = ok(&[
        "describe",
        "--yield-stress",
        "1000",
        "--amplitudes",
        "1e6",
        "--json",
    ]);
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for family in ["continuous_dead_zone", "switched_gain"] {
        let row = &report[family][0];
        let (exact, numerical) = (row["closed_form"].as_f64(), row["numerical"].as_f64());
        // Closed form against projection at the bound, to 1e-9.
        assert!((exact.unwrap() - numerical.unwrap()).abs() < 1e-9, "{row}");
    }
}

/// A complete map of the test grid in `dir`.
fn complete_map(dir: &Path, extra: &[&str]) -> String {
    ok(&map_args(dir.to_str().unwrap(), extra));
    read(&dir.join("map.csv"))
}

#[test]
fn merge_refuses_a_manifest_whose_shard_is_out_of_range() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    complete_map(&a, &["--shard", "0/2"]);
    complete_map(&b, &["--shard", "1/2"]);
    let manifest = b.join("manifest.json");
    let text = read(&manifest);
    let out = tmp.path().join("whole");
    let (a, b, out) = (
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        out.to_str().unwrap(),
    );
    for (from, to, shown) in [
        ("\"index\": 1", "\"index\": 7", "index 7, count 2"),
        ("\"count\": 2", "\"count\": 0", "index 1, count 0"),
    ] {
        std::fs::write(&manifest, text.replace(from, to)).unwrap();
        let e = refused(&["map", "merge", a, b, "--out", out, "--no-plot"]);
        assert!(e.contains(shown), "{e}");
        assert!(e.contains("damaged"), "{e}");
    }
}

#[cfg(unix)]
#[test]
fn a_journal_that_is_not_a_regular_file_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("m");
    let d = dir.to_str().unwrap();
    ok(&map_args(d, &["--max-points", "1"]));
    let journal = dir.join("journal.csv");
    std::fs::remove_file(&journal).unwrap();
    std::os::unix::fs::symlink("/dev/zero", &journal).unwrap();
    let out = run_within(&map_args(d, &[]), Duration::from_secs(30));
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("is not a regular file"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn an_oversized_journal_is_refused_without_reading_it_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("m");
    let d = dir.to_str().unwrap();
    ok(&map_args(d, &["--max-points", "1"]));
    let junk = "x".repeat(64 * 1024);
    std::fs::write(dir.join("journal.csv"), junk).unwrap();
    let e = refused(&map_args(d, &[]));
    assert!(e.contains("is longer than"), "{e}");
}

#[test]
fn damaged_journal_lines_are_recomputed_not_trusted() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("m");
    let expected = complete_map(&dir, &[]);
    let journal = dir.join("journal.csv");
    let text = read(&journal);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], format!("index,kp_a_per_rad,kd_a_s_per_rad,class,amplitude_rad,frequency_hz,growth_per_period,decided_by,crc32"));
    // A well-formed line with a valid checksum but values out of range.
    let resigned = |line: &str, field: usize, value: &str| -> String {
        let mut fields: Vec<&str> = line.split(',').collect();
        fields.pop();
        fields[field] = value;
        let content = fields.join(",");
        format!("{content},{:08x}", crc32fast::hash(content.as_bytes()))
    };
    let edited = [
        // Class flipped, checksum kept.
        if lines[1].contains(",converged,") {
            lines[1].replacen(",converged,", ",limit_cycle,", 1)
        } else {
            lines[1].replacen(",limit_cycle,", ",converged,", 1)
        },
        // Digits cut (from the amplitude when it has some to lose, else
        // from the checksum).
        {
            let f: Vec<&str> = lines[2].split(',').collect();
            let field = if f[4].len() > 3 { f[4] } else { f[8] };
            lines[2].replacen(field, &field[..field.len() - 2], 1)
        },
        resigned(lines[3], 4, "1e300"),
        resigned(lines[4], 6, "-inf"),
    ];
    for (original, damaged) in lines[1..5].iter().zip(&edited) {
        assert_ne!(original, damaged);
    }
    let mut damaged = vec![lines[0].to_string()];
    damaged.extend(edited.iter().cloned());
    std::fs::write(&journal, damaged.join("\n") + "\n").unwrap();
    std::fs::remove_file(dir.join("map.csv")).unwrap();
    let out = ok(&map_args(dir.to_str().unwrap(), &[]));
    let e = stderr(&out);
    assert!(e.contains("4 damaged journal lines dropped"), "{e}");
    assert!(e.contains("0 already in the journal, computing 4"), "{e}");
    assert_eq!(read(&dir.join("map.csv")), expected);
    // The journal was rewritten: a further run trusts every line.
    let again = ok(&map_args(dir.to_str().unwrap(), &[]));
    assert!(!stderr(&again).contains("damaged"), "{}", stderr(&again));
    assert!(stderr(&again).contains("4 already in the journal, computing 0"));
}

#[test]
fn a_different_preset_value_is_named_with_both_values() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("m");
    let d = dir.to_str().unwrap();
    ok(&map_args(d, &["--max-points", "1"]));
    let e = refused(&map_args(d, &["--current-limit", "1"]));
    assert!(
        e.contains("preset controller.current_limit_a: absent in the folder, 1.0 in this command"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn a_folder_in_use_is_refused_naming_the_holder() {
    use std::io::Write;
    use std::os::unix::io::AsRawFd;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("m");
    std::fs::create_dir_all(&dir).unwrap();
    let mut lock = std::fs::File::create(dir.join("map.lock")).unwrap();
    // SAFETY: flock on a descriptor `lock` keeps open.
    assert_eq!(
        unsafe { libc::flock(lock.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) },
        0
    );
    writeln!(lock, "4242").unwrap();
    let e = refused(&map_args(dir.to_str().unwrap(), &[]));
    assert!(e.contains(&format!("{} is in use", dir.display())), "{e}");
    assert!(e.contains("pid 4242"), "{e}");
    assert!(!dir.join("manifest.json").exists());
    // Unlock before closing: a child that another test thread forks in the
    // meantime holds a copy of the descriptor until its exec, and the lock
    // (on the shared open file) would outlive the close (seen once under a
    // load of 8).
    // SAFETY: as above.
    assert_eq!(unsafe { libc::flock(lock.as_raw_fd(), libc::LOCK_UN) }, 0);
    drop(lock);
    ok(&map_args(dir.to_str().unwrap(), &["--max-points", "1"]));
}

#[test]
fn two_runs_started_together_cannot_both_claim_a_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("m");
    let d = dir.to_str().unwrap();
    let spawn = |t_end: &str| {
        let mut args = map_args(d, &[]);
        args[6] = t_end;
        mrlc()
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn("20"), spawn("21"));
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let winners: Vec<(&str, &Output)> = [("20.0", &a), ("21.0", &b)]
        .into_iter()
        .filter(|(_, o)| o.status.success())
        .collect();
    assert_eq!(winners.len(), 1, "{}\n{}", stderr(&a), stderr(&b));
    let manifest: serde_json::Value =
        serde_json::from_str(&read(&dir.join("manifest.json"))).unwrap();
    assert_eq!(manifest["run"]["end_s"].to_string(), winners[0].0);
    let loser = if a.status.success() { &b } else { &a };
    let e = stderr(loser);
    assert!(
        e.contains("is in use by another mrlc run") || e.contains("other settings"),
        "{e}"
    );
}
