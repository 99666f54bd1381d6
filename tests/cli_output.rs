//! What the `uvlm-fmu` command does with its streams and options, end to end: a closed stdout
//! ends it quietly, a bad `--wake-rows` is one error line naming the option, `none` runs an
//! untruncated wake, an unsettled steady free wake is one warning line.

use std::process::{Command, Stdio};

const EXE: &str = env!("CARGO_BIN_EXE_uvlm-fmu");

fn case(name: &str) -> String {
    format!("{}/examples/cases/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `uvlm-fmu flutter --case <name> --history-at --free-wake --duration <duration> <extra>
/// --out <out>`, run to its end.
fn free_wake_history(
    name: &str,
    duration: &str,
    extra: &[&str],
    out: &std::path::Path,
) -> std::process::Output {
    Command::new(EXE)
        .args([
            "flutter",
            "--case",
            &case(name),
            "--history-at",
            "--free-wake",
        ])
        .args(["--duration", duration])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// `uvlm-fmu ... | head -c 0`: the reader is gone before the first line. The command stops at
/// that write as a Unix filter does (by SIGPIPE) or succeeds, with nothing on stderr; before,
/// `println!` panicked with "Broken pipe".
#[test]
fn a_closed_stdout_ends_the_command_quietly() {
    let dir = tempfile::tempdir().unwrap();
    let beam = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/goland_beam.json");
    let elastic = case("elastic_above.json");
    let runs = [
        vec![
            "modes",
            "--beam",
            beam,
            "--modes",
            "2",
            "--stations",
            "21",
            "--out",
        ],
        vec![
            "flutter", "--case", &elastic, "--count", "3", "--json", "--out",
        ],
    ];
    for args in runs {
        let mut child = Command::new(EXE)
            .args(&args)
            .arg(dir.path().join(args[0]))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let done = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&done.stderr);
        assert!(stderr.is_empty(), "{}: {stderr}", args[0]);
        use std::os::unix::process::ExitStatusExt;
        assert!(
            done.status.success() || done.status.signal() == Some(libc::SIGPIPE),
            "{}: {:?}",
            args[0],
            done.status
        );
    }
}

#[test]
fn a_bad_wake_row_count_is_one_line_naming_the_option() {
    for bad in ["0", "-3", "forty", "4.5"] {
        let done = Command::new(EXE)
            .args([
                "static",
                "--case",
                &case("elastic_above.json"),
                "--wake-rows",
                bad,
            ])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(1), "{bad}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{bad}: {stderr}");
        assert!(
            stderr.starts_with("uvlm-fmu: error: --wake-rows") && stderr.contains(bad),
            "{bad}: {stderr}"
        );
    }
}

/// `--wake-rows none` on a 40-row case: the free wake keeps every row it sheds, 60 near rows
/// and the closing row of the steady start plus one a step; 40 rows cut it back.
#[test]
fn wake_rows_none_keeps_every_shed_row() {
    let dir = tempfile::tempdir().unwrap();
    let wake = |rows: &str| {
        let done = free_wake_history(
            "elastic_above.json",
            "0.05",
            &["--wake-rows", rows],
            &dir.path().join(rows),
        );
        let stdout = String::from_utf8_lossy(&done.stdout).into_owned();
        assert!(
            done.status.success(),
            "{stdout}{}",
            String::from_utf8_lossy(&done.stderr)
        );
        let line = stdout
            .lines()
            .find(|l| l.starts_with("wake at t ="))
            .unwrap_or_else(|| panic!("no wake size in {stdout}"))
            .to_string();
        let steps: usize = stdout
            .split(" steps of ")
            .next()
            .and_then(|head| head.rsplit(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no step count in {stdout}"));
        (line, steps)
    };
    let (untruncated, steps) = wake("none");
    assert!((32..=33).contains(&steps), "{steps}");
    // 10 spanwise panels: rows x 10 rings, rows x 21 + 11 segments.
    let rows = 61 + steps;
    assert!(
        untruncated.contains(&format!(
            ": {rows} ring rows, {} rings, {} vortex segments",
            rows * 10,
            rows * 21 + 10
        )),
        "{untruncated}"
    );
    let (truncated, _) = wake("40");
    assert!(
        truncated.contains(": 40 ring rows, 400 rings, 850 vortex segments"),
        "{truncated}"
    );
}

/// A history from a steady free-wake start says, in one warning line, when the relaxation did
/// not settle (the elastic wing's core of 1e-4 chord keeps its roll-up moving), and says nothing
/// when it did (the rigid wing's).
#[test]
fn an_unsettled_steady_free_wake_is_one_warning_line() {
    let dir = tempfile::tempdir().unwrap();
    let stderr = |name: &str, duration: &str| {
        let done = free_wake_history(name, duration, &[], &dir.path().join(name));
        let stderr = String::from_utf8_lossy(&done.stderr).into_owned();
        assert!(done.status.success(), "{stderr}");
        stderr
    };
    let elastic = stderr("elastic_above.json", "0.05");
    let warnings: Vec<&str> = elastic.lines().filter(|l| l.contains("warning")).collect();
    assert_eq!(warnings.len(), 1, "{elastic}");
    assert!(
        warnings[0].starts_with("uvlm-fmu: warning: the steady start's free wake did not settle")
            && warnings[0].contains("of 30 relaxation sweeps"),
        "{elastic}"
    );
    let rigid = stderr("rigid_above.json", "0.3");
    assert!(!rigid.contains("did not settle"), "{rigid}");
}
