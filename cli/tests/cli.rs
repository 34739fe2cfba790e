//! The `quadsim` binary under faults: exit statuses (documented in `--help`), usage errors,
//! closed or full stdout/stderr, SIGTERM/SIGINT during a run, and a file size limit (write
//! fault). After every failure: no results.json, no temporary file, and every file present is
//! complete (it was renamed into place after being written in full).

use quadsim_cli::output_dir::{MANIFEST, TEMP_PREFIX};
use std::fs;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::Instant;

const QUADSIM: &str = env!("CARGO_BIN_EXE_quadsim");

/// A short paper run (2 s simulated, metrics from 1 s): fb_perturbed and ff_perturbed diverge.
const SHORT: [&str; 4] = ["--set", "simulation.end_time=2", "--set", "metrics.skip=1"];

fn quadsim(args: &[&str]) -> Output {
    Command::new(QUADSIM).args(args).output().unwrap()
}

/// Runs `script` with `sh -c`, `$Q` being the binary.
fn sh(script: &str) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .env("Q", QUADSIM)
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn no_panic(o: &Output) {
    assert_ne!(o.status.code(), Some(101), "panicked: {}", text(&o.stderr));
    assert!(!text(&o.stderr).contains("panicked"), "{}", text(&o.stderr));
}

/// Every file in `dir` is listed in its manifest, none is a temporary, and results.json is
/// present exactly when `complete`; a present CSV ends with a newline.
fn check_dir(dir: &Path, complete: bool) {
    if !dir.exists() {
        assert!(!complete, "{} missing", dir.display());
        return;
    }
    let manifest = fs::read_to_string(dir.join(MANIFEST)).unwrap_or_default();
    let listed: Vec<&str> = manifest.lines().filter(|l| !l.starts_with('#')).collect();
    let mut results = false;
    for entry in fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with(TEMP_PREFIX), "temporary left: {name}");
        if name == MANIFEST {
            continue;
        }
        assert!(
            listed.contains(&name.as_str()),
            "{name} not in the manifest"
        );
        results |= name == "results.json";
        if name.ends_with(".csv") {
            let csv = fs::read(dir.join(&name)).unwrap();
            assert_eq!(csv.last(), Some(&b'\n'), "{name} truncated");
        }
    }
    assert_eq!(results, complete, "results.json in {}", dir.display());
}

#[test]
fn help_documents_the_exit_statuses() {
    let o = quadsim(&["--help"]);
    assert!(o.status.success());
    let help = text(&o.stdout);
    for needle in [
        "Exit status",
        "0 ",
        "1 ",
        "2 ",
        "3 ",
        "130, 143",
        "--fail-on-divergence",
    ] {
        assert!(help.contains(needle), "--help lacks {needle:?}:\n{help}");
    }
    let o = quadsim(&["paper", "--help"]);
    assert!(text(&o.stdout).contains("--fail-on-divergence"));
}

#[test]
fn usage_errors_exit_2_and_bad_input_exits_1() {
    for args in [
        &["frobnicate"][..],
        &["run"],
        &["paper", "--unknown"],
        &["campaign", "--runs", "0"],
        &["campaign", "--threads", "x"],
    ] {
        let o = quadsim(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o.stderr));
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = quadsim(&[
        "paper",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "name=\"same\"",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).starts_with("error: two scenarios"),
        "{}",
        text(&o.stderr)
    );
    assert!(
        !out.exists(),
        "nothing is created before the scenarios are valid"
    );
}

#[test]
fn divergence_is_a_result_unless_asked_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let mut args = vec!["paper", "--out", out];
    args.extend(SHORT);
    let o = quadsim(&args);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("DIVERGED"));
    check_dir(Path::new(out), true);
    // Same directory again (quadsim's own: replaced as a whole), now failing on divergence.
    args.push("--fail-on-divergence");
    let o = quadsim(&args);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("2 run(s) diverged"),
        "{}",
        text(&o.stderr)
    );
    check_dir(Path::new(out), true);
}

#[test]
fn closed_or_full_standard_streams_exit_1_without_panic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().display();
    let short = SHORT.join(" ");
    // `( … ; echo $? > status) | true`: the reader is gone before the first report line, so
    // writing it fails with EPIPE (a closed pipe, as under `| head`).
    for (what, script, out) in [
        (
            "stdout full",
            format!("$Q paper --out {d}/a {short} > /dev/full"),
            "a",
        ),
        (
            "stdout a closed pipe",
            format!("($Q paper --out {d}/b {short}; echo $? > {d}/b.status) | true"),
            "b",
        ),
        (
            "stderr full, bad input",
            format!("$Q run {d}/none.toml --out {d}/c 2> /dev/full"),
            "c",
        ),
        (
            "stderr closed, bad input",
            format!("$Q run {d}/none.toml --out {d}/e 2>&-"),
            "e",
        ),
        (
            "stdout full, stderr closed",
            format!("$Q paper --out {d}/f {short} > /dev/full 2>&-"),
            "f",
        ),
    ] {
        let o = sh(&script);
        no_panic(&o);
        let status = match fs::read_to_string(dir.path().join(format!("{out}.status"))) {
            Ok(s) => s.trim().parse().ok(),
            Err(_) => o.status.code(),
        };
        assert_eq!(status, Some(1), "{what}: {}", text(&o.stderr));
        check_dir(&dir.path().join(out), false);
    }
    // A descriptor closed before start (which the Rust runtime reopens on /dev/null) is an
    // error before anything runs: the report would be lost.
    let o = sh(&format!("$Q paper --out {d}/g {short} >&-"));
    no_panic(&o);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("standard output is closed"),
        "{}",
        text(&o.stderr)
    );
    assert!(!dir.path().join("g").exists());
    // /dev/null itself is a fine destination.
    let o = sh(&format!("$Q paper --out {d}/n {short} > /dev/null"));
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    check_dir(&dir.path().join("n"), true);
    // Help to a full stdout is an error too; a usage error with stderr closed keeps status 2.
    let o = sh("$Q --help > /dev/full");
    no_panic(&o);
    assert_eq!(o.status.code(), Some(1));
    let o = sh("$Q frobnicate 2>&-");
    no_panic(&o);
    assert_eq!(o.status.code(), Some(2));
    let o = sh("$Q --help >&-");
    no_panic(&o);
    assert_eq!(o.status.code(), Some(1));
}

/// Every subcommand with stdout closed at start, full, or a closed pipe: status 1, no completion
/// file (campaign.json, readings.json); the campaign's summary and merge's report are printed
/// before the completion file is written.
#[test]
fn every_subcommand_exits_1_on_a_closed_or_full_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().display();
    let hover = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/hover.toml");
    let campaign = dir.path().join("c.toml");
    fs::write(&campaign, "base = \"base.toml\"\nruns = 2\n").unwrap();
    fs::write(
        dir.path().join("base.toml"),
        "[simulation]\nend_time = 0.3\n[metrics]\nskip = 0.1\n[reference]\nkind = \"hover\"\n\
         position = [0.0, 0.0, 1.0]\n",
    )
    .unwrap();
    let c = campaign.display();
    // Shards to merge, written with a working stdout.
    for k in 1..=2 {
        let o = sh(&format!(
            "$Q campaign {c} --shard {k}/2 --out {d}/s{k} > /dev/null"
        ));
        assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    }
    let commands = [
        (
            "run",
            format!("run {hover} --set simulation.end_time=11 --out"),
            "results.json",
        ),
        ("campaign", format!("campaign {c} --out"), "campaign.json"),
        (
            "merge",
            format!("merge {d}/s1 {d}/s2 --out"),
            "campaign.json",
        ),
        ("reproduce", "reproduce --out".to_string(), "readings.json"),
    ];
    for (name, command, completion) in commands {
        let mut ways = vec![("closed", ">&-"), ("a closed pipe", "| true")];
        // A full stdout is found only when the report is written, after the runs; reproduce's
        // runs take a minute, so it is tried closed only.
        if name != "reproduce" {
            ways.push(("full", "> /dev/full"));
        }
        for (way, redirect) in ways {
            let out = dir.path().join(format!("{name}-{}", way.replace(' ', "-")));
            let script = if redirect.starts_with('|') {
                format!(
                    "($Q {command} {}; echo $? > {}.status) {redirect}",
                    out.display(),
                    out.display()
                )
            } else {
                format!("$Q {command} {} {redirect}", out.display())
            };
            let o = sh(&script);
            no_panic(&o);
            let status = match fs::read_to_string(format!("{}.status", out.display())) {
                Ok(s) => s.trim().parse().ok(),
                Err(_) => o.status.code(),
            };
            assert_eq!(status, Some(1), "{name}, stdout {way}: {}", text(&o.stderr));
            assert!(!out.join(completion).exists(), "{name}, stdout {way}");
        }
    }
}

/// Numeric options are bounded, each bound said in `--help`, and a negative number or `-1/2`
/// gets quadsim's own message (not clap's "unexpected argument").
#[test]
fn numeric_options_are_bounded_with_clear_messages() {
    let runs = "expected an integer from 1 to 100000000";
    let seeds = "expected an integer from 0 to 18446744073709551615";
    for (args, says) in [
        (
            &["reproduce", "--search", "--starts", "18446744073709551615"][..],
            "expected an integer from 0 to 1000",
        ),
        (
            &["reproduce", "--max-fitted", "1000000"],
            "expected an integer from 0 to 13",
        ),
        (
            &["reproduce", "--passes", "101"],
            "expected an integer from 0 to 100",
        ),
        (
            &["reproduce", "--starts", "-1"],
            "'-1' for '--starts <STARTS>': expected an integer from 0 to 1000",
        ),
        (
            &["reproduce", "--threads", "0"],
            "expected an integer from 1 to 1024",
        ),
        (&["campaign", "--runs", "-5"], runs),
        (&["campaign", "--runs", "100000001"], runs),
        (&["campaign", "--runs", "1e3"], runs),
        (
            &["campaign", "--threads", "100000"],
            "expected an integer from 1 to 1024",
        ),
        (&["campaign", "--seed", "-1"], seeds),
        (&["campaign", "--seed", "18446744073709551616"], seeds),
        (
            &["campaign", "--shard", "-1/2"],
            "shard `-1/2`: expected K/N",
        ),
        (
            &["campaign", "--shard", "3/2"],
            "shard 3/2: expected K/N with 1 <= K <= N",
        ),
    ] {
        let o = quadsim(args);
        no_panic(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o.stderr));
        let stderr = text(&o.stderr);
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert!(!stderr.contains("tip: to pass"), "{args:?}: {stderr}");
    }
    let help = text(&quadsim(&["reproduce", "--help"]).stdout);
    for bound in ["(0 to 1000)", "(0 to 13,", "(0 to 100;", "(1 to 1024;"] {
        assert!(
            help.contains(bound),
            "reproduce --help lacks {bound:?}:\n{help}"
        );
    }
    let help = text(&quadsim(&["campaign", "--help"]).stdout);
    for bound in [
        "(1 to 10^8;",
        "(0 to 2^64 - 1;",
        "(1 to 1024;",
        "1 <= K <= N <= 10^8",
    ] {
        assert!(
            help.contains(bound),
            "campaign --help lacks {bound:?}:\n{help}"
        );
    }
}

/// Two quadsim processes on one `--out`: the second is refused at once with a clear message and
/// changes nothing; the first finishes normally. A merge of a shard still being written is
/// refused too.
#[test]
fn a_second_writer_of_one_directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    fs::write(
        dir.path().join("base.toml"),
        "[simulation]\nend_time = 0.4\n[metrics]\nskip = 0.1\n",
    )
    .unwrap();
    let campaign = dir.path().join("c.toml");
    // Long enough (its runs diverge within a second) for the second writers to reach the lock
    // while it runs: `paper` first checks its twelve references whole (quadsim's preflight).
    fs::write(&campaign, "base = \"base.toml\"\nruns = 1000\n").unwrap();
    let first = Command::new(QUADSIM)
        .arg("campaign")
        .arg(&campaign)
        .args(["--threads", "1", "--shard", "1/2", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stream = out.join("runs.jsonl");
    let started = Instant::now();
    while !stream.exists() {
        assert!(
            started.elapsed().as_secs() < 60,
            "the first campaign never started"
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let hover = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/hover.toml");
    let out_s = out.to_str().unwrap();
    let merged = dir.path().join("merged");
    let merged = merged.to_str().unwrap();
    let second: [&[&str]; 3] = [
        &["run", hover, "--out", out_s],
        &["paper", "--out", out_s],
        &["merge", out_s, "--out", merged],
    ];
    for args in second {
        let o = quadsim(args);
        no_panic(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains("is being written by another quadsim process"),
            "{args:?}: {}",
            text(&o.stderr)
        );
    }
    let o = Command::new(QUADSIM)
        .arg("campaign")
        .arg(&campaign)
        .args(["--shard", "1/2", "--resume", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("another quadsim process"));
    let o = first.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    // The first one's stream is whole: the 500 runs of shard 1/2, each once.
    let text_of_stream = fs::read_to_string(&stream).unwrap();
    assert_eq!(text_of_stream.lines().count(), 1 + 500);
    assert!(!dir.path().join("merged").exists());
}

/// SIGTERM and SIGINT at spread points of `quadsim paper` (each once a given output has appeared,
/// from the claim of the directory to the last scenario's CSV, so always before results.json):
/// status 128 + signal, no results.json, no temporary, only complete files. The directory holds
/// a complete earlier run first, so a stale results.json would be caught.
#[test]
fn signals_stop_the_run_and_leave_no_complete_looking_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out_s = out.to_str().unwrap();
    let o = quadsim(&["paper", "--out", out_s]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    check_dir(&out, true);
    let triggers = [
        "results.json", // gone: the claim has begun
        "fb_nominal.csv",
        "ff_nominal.png",
        "fb_perturbed.csv",
        "ff_perturbed.svg",
        "fb_saturated.csv",
    ];
    for (i, trigger) in triggers.iter().enumerate() {
        let (signal, code) = if i % 2 == 0 {
            ("TERM", 143)
        } else {
            ("INT", 130)
        };
        if i > 0 {
            // Left by an earlier interrupted claim: it must appear anew.
            let _ = fs::remove_file(out.join(trigger));
        }
        let child = Command::new(QUADSIM)
            .args(["paper", "--out", out_s])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let seen = |name: &str| out.join(name).exists();
        let started = Instant::now();
        while started.elapsed().as_secs() < 60 {
            let fired = if i == 0 {
                !seen("results.json")
            } else {
                seen(trigger) && !seen("results.json")
            };
            if fired {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        // The shell's built-in kill (no procps needed).
        let killed = sh(&format!("kill -{signal} {}", child.id()));
        assert!(killed.status.success());
        let o = child.wait_with_output().unwrap();
        no_panic(&o);
        assert_eq!(
            o.status.code(),
            Some(code),
            "SIG{signal} after {trigger}: {}",
            text(&o.stderr)
        );
        check_dir(&out, false);
    }
}

/// A file size limit (RLIMIT_FSIZE): the write past it raises SIGXFSZ, which quadsim catches, so
/// the write fails with EFBIG; the write error is reported (status 1, not 153 = killed by
/// SIGXFSZ), its temporary removed, and no results.json is written.
#[test]
fn a_write_fault_removes_what_it_began() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().display();
    // dash counts `ulimit -f` in 512-byte blocks: 200 kB, under one full-rate CSV (4 MB).
    let o = sh(&format!("ulimit -f 400; exec $Q paper --out {d}/out"));
    no_panic(&o);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let stderr = text(&o.stderr);
    assert!(
        stderr.contains("cannot write") && stderr.contains("fb_nominal.csv"),
        "{stderr}"
    );
    check_dir(&dir.path().join("out"), false);
    // A small CSV (10 Hz) passes; the figure's PNG (≈ 500 kB) does not: the renderer's error is
    // reported and both of its temporaries (PNG, SVG) are removed.
    let hover = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/hover.toml");
    let o = sh(&format!(
        "ulimit -f 400; exec $Q run {hover} --set simulation.output_rate=10 --out {d}/fig"
    ));
    no_panic(&o);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("cannot write hover.png, hover.svg"),
        "{}",
        text(&o.stderr)
    );
    let fig = dir.path().join("fig");
    check_dir(&fig, false);
    assert!(fig.join("hover.csv").exists() && !fig.join("hover.png").exists());
    // A campaign's stream past the limit (one 512-byte block: the header fits, the first run's
    // line does not): status 1, no campaign.json, and the stream resumes (its partial last line
    // cut off) to the campaign an unlimited run writes.
    let o = sh(&format!(
        "ulimit -f 1; exec $Q campaign --runs 2 --out {d}/campaign"
    ));
    no_panic(&o);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("File too large"),
        "{}",
        text(&o.stderr)
    );
    let campaign = dir.path().join("campaign");
    assert!(!campaign.join("campaign.json").exists());
    let resumed = sh(&format!("$Q campaign --runs 2 --resume --out {d}/campaign"));
    assert!(resumed.status.success(), "{}", text(&resumed.stderr));
    let fresh = sh(&format!("$Q campaign --runs 2 --out {d}/fresh"));
    assert!(fresh.status.success(), "{}", text(&fresh.stderr));
    assert_eq!(
        fs::read(campaign.join("campaign.json")).unwrap(),
        fs::read(dir.path().join("fresh/campaign.json")).unwrap()
    );
}
