//! A corpus of bad `quadsim run` / `paper` / `campaign` / `merge` inputs, through the library
//! calls behind the commands. Each case asserts the error's kind (and the key or text it names),
//! that nothing was created, changed or removed outside `--out` (the whole temporary root is
//! compared before and after; a stream resumed in `--out` is compared too), and that no
//! completion file (`results.json`, `campaign.json`) and no temporary file is left in `--out`.
//!
//! Classes: names, `--set`, run bounds, values, key paths and keys a kind does not read, parse
//! errors, files that are not regular (FIFO, device, socket, directory: refused before opening,
//! so never blocking — a watchdog opens every FIFO for writing after 10 s, turning a hang into a
//! failure), nesting depth, output directories (foreign, a campaign's stream, links in them),
//! and stream records that are not what their campaign wrote (resume and merge).

use quad_controller::schema::SchemaError;
use quadsim::bounds::BoundError;
use quadsim::campaign::Shard;
use quadsim::name::NameError;
use quadsim::scenario::ScenarioError;
use quadsim_cli::commands::{self, CampaignOptions, CommandError, RunOptions};
use quadsim_cli::output_dir::{OutputError, MANIFEST, TEMP_PREFIX};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The kind of an error as a short string: `invalid:KEY`, `bound:KEY`, `name:WHY`, `set>KIND`
/// (caused by a `--set`), `set-syntax`, `parse`, `read`, `too-large`, `duplicate-name`,
/// `output:WHY`.
fn kind(e: &CommandError) -> String {
    match e {
        CommandError::Scenario(s) => scenario_kind(s),
        CommandError::Campaign(_) => "campaign".into(),
        CommandError::Output(o) => match o {
            OutputError::Foreign { .. } => "output:foreign".into(),
            OutputError::Preserved { .. } => "output:preserved".into(),
            OutputError::Busy { .. } => "output:busy".into(),
            OutputError::NotADirectory(_) => "output:not-a-directory".into(),
            OutputError::CorruptManifest { .. } => "output:corrupt-manifest".into(),
            OutputError::Directory { .. } => "output:directory".into(),
            other => format!("output:{other}"),
        },
        other => format!("other:{other}"),
    }
}

fn scenario_kind(e: &ScenarioError) -> String {
    match e {
        ScenarioError::Parse(_) => "parse".into(),
        ScenarioError::Read { .. } => "read".into(),
        ScenarioError::TooLarge { .. } => "too-large".into(),
        ScenarioError::Schema(SchemaError::Invalid { key, .. }) => format!("invalid:{key}"),
        ScenarioError::Bound(BoundError { key, .. }) => format!("bound:{key}"),
        ScenarioError::Name { source, .. } => match source {
            NameError::Empty => "name:empty".into(),
            NameError::TooLong { .. } => "name:too-long".into(),
            NameError::Character { .. } => "name:character".into(),
            NameError::Reserved(_) => "name:reserved".into(),
        },
        ScenarioError::Schema(SchemaError::Controller(_)) => "controller".into(),
        ScenarioError::Schema(SchemaError::Design(_)) => "design".into(),
        ScenarioError::Schema(SchemaError::Vehicle(_)) => "vehicle".into(),
        ScenarioError::OverrideSyntax { .. } => "set-syntax".into(),
        ScenarioError::Override { source, .. } => format!("set>{}", scenario_kind(source)),
        ScenarioError::DuplicateName(_) => "duplicate-name".into(),
        ScenarioError::Reference(_) => "reference".into(),
    }
}

/// Every file and directory under `root` with its contents (directories: `None`; a link: its
/// target; a FIFO, socket or device: its kind, never read).
fn snapshot(root: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let meta = fs::symlink_metadata(&path).unwrap();
            let kind = meta.file_type();
            if kind.is_dir() {
                stack.push(path.clone());
                out.insert(path, None);
            } else if kind.is_symlink() {
                let target = fs::read_link(&path).unwrap();
                out.insert(path, Some(target.to_string_lossy().as_bytes().to_vec()));
            } else if kind.is_file() {
                out.insert(path.clone(), Some(fs::read(&path).unwrap_or_default()));
            } else {
                out.insert(path, Some(format!("{kind:?}").into_bytes()));
            }
        }
    }
    out
}

/// Every FIFO under `root`.
fn fifos(root: &Path) -> Vec<PathBuf> {
    use std::os::unix::fs::FileTypeExt;
    snapshot(root)
        .keys()
        .filter(|p| {
            fs::symlink_metadata(p)
                .map(|m| m.file_type().is_fifo())
                .unwrap_or(false)
        })
        .cloned()
        .collect()
}

/// After 10 s, opens every FIFO in `fifos` for writing (non-blocking: only a reader blocked in
/// its open lets it succeed) and closes it again, so a command that blocked on one goes on and
/// its case fails instead of hanging. Stops when `done` is set.
fn watchdog(fifos: Vec<PathBuf>, done: Arc<AtomicBool>) {
    use std::os::unix::fs::OpenOptionsExt;
    std::thread::spawn(move || {
        let started = Instant::now();
        while started.elapsed() < Duration::from_secs(10) {
            if done.load(Ordering::Relaxed) {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        for fifo in fifos {
            let _ = fs::OpenOptions::new()
                .write(true)
                .custom_flags(rustix::fs::OFlags::NONBLOCK.bits() as i32)
                .open(fifo);
        }
    });
}

fn mkfifo(path: &Path) {
    let status = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .unwrap();
    assert!(status.success(), "mkfifo {}", path.display());
}

enum Command {
    /// `quadsim run in/<file> --out out [--set ...]`.
    Run {
        file: &'static str,
        text: Vec<u8>,
        overrides: Vec<String>,
    },
    /// `quadsim run <path> --out out` for a path that is not a regular scenario file.
    RunPath(&'static str),
    /// `quadsim paper --out out [--set ...]`.
    Paper(Vec<String>),
    /// `quadsim campaign <file> --out out --shard K/N [--resume]` (4 runs of [`BASE`] by
    /// default), `file` relative to the root, written with `text` first if given.
    Campaign {
        file: &'static str,
        text: Option<String>,
        shard: &'static str,
        resume: bool,
    },
    /// `quadsim merge <inputs> --out out`, the inputs relative to the root.
    Merge(Vec<&'static str>),
}

struct Case {
    what: String,
    command: Command,
    /// Prepares the root before the command (e.g. an existing `out`).
    setup: Box<dyn Fn(&Path)>,
    kind: &'static str,
    /// A text the message must contain.
    says: &'static str,
    /// `--out`, relative to the root.
    out: &'static str,
}

fn no_setup(_: &Path) {}

fn run(text: &str) -> Command {
    Command::Run {
        file: "case.toml",
        text: text.as_bytes().to_vec(),
        overrides: Vec::new(),
    }
}

fn run_set(text: &str, overrides: &[&str]) -> Command {
    Command::Run {
        file: "case.toml",
        text: text.as_bytes().to_vec(),
        overrides: overrides.iter().map(|s| s.to_string()).collect(),
    }
}

fn paper(overrides: &[&str]) -> Command {
    Command::Paper(overrides.iter().map(|s| s.to_string()).collect())
}

fn case(what: &str, command: Command, kind: &'static str, says: &'static str) -> Case {
    set_up(what, command, no_setup, kind, says)
}

fn set_up(
    what: &str,
    command: Command,
    setup: impl Fn(&Path) + 'static,
    kind: &'static str,
    says: &'static str,
) -> Case {
    Case {
        what: what.to_string(),
        command,
        setup: Box::new(setup),
        kind,
        says,
        out: "out",
    }
}

/// A fast base scenario for campaigns: 0.4 s of hover, disturbed (written to `in/base.toml`
/// in every case).
const BASE: &str = "[simulation]\nend_time = 0.4\n[reference]\nkind = \"hover\"\n\
                    position = [0.0, 0.0, 1.0]\n[disturbance]\nforce_amplitude = 0.3\n\
                    moment_amplitude = 0.005\n[metrics]\nskip = 0.1\n";

/// The campaign of the stream cases: 4 runs of [`BASE`], seed 3, the standard draws.
const CAMPAIGN: &str = "base = \"base.toml\"\nruns = 4\nseed = 3\n";

/// [`CAMPAIGN`] drawing only the force amplitude (the mass factor is the base's in every run).
const FORCE_ONLY: &str = "base = \"base.toml\"\nruns = 4\nseed = 3\n[draws]\n\
                          force_amplitude = [0.1, 0.5]\n";

fn campaign(file: &'static str, text: Option<&str>, shard: &'static str, resume: bool) -> Command {
    Command::Campaign {
        file,
        text: text.map(str::to_string),
        shard,
        resume,
    }
}

/// Runs shard `shard` of the campaign file `in/<file>` (written with `text`) into `root/<dir>`.
fn run_shard(root: &Path, text: &str, shard: &str, dir: &str) {
    let file = root.join("in/stream-campaign.toml");
    fs::write(&file, text).unwrap();
    commands::campaign(
        &CampaignOptions {
            file: Some(file.clone()),
            runs: None,
            seed: None,
            threads: Some(1),
            shard: shard.parse().unwrap(),
            resume: false,
            out: root.join(dir),
        },
        false,
    )
    .unwrap();
    fs::remove_file(file).unwrap();
}

/// Replaces line `line` (1-based) of the stream `path` by `edit` of its JSON.
fn edit_line(path: &Path, line: usize, edit: impl Fn(&mut serde_json::Value)) {
    let text = fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut value: serde_json::Value = serde_json::from_str(&lines[line - 1]).unwrap();
    edit(&mut value);
    lines[line - 1] = value.to_string();
    fs::write(path, lines.join("\n") + "\n").unwrap();
}

type Edit = fn(&mut serde_json::Value);

/// Edits of a shard 2/2 stream of [`CAMPAIGN`] (header, run 1, run 3) and what the refusal says.
fn record_edits() -> Vec<(&'static str, usize, Edit, &'static str)> {
    vec![
        (
            "a draw outside its range",
            2,
            |v| v["draw"]["mass_factor"] = 5.0.into(),
            "line 2: run 1: `draw.mass_factor` = 5.0, but for run 1 the campaign draws",
        ),
        (
            "a draw one ulp off",
            3,
            |v| {
                let p = v["draw"]["phases"][2].as_f64().unwrap();
                v["draw"]["phases"][2] = f64::from_bits(p.to_bits() ^ 1).into();
            },
            "line 3: run 3: `draw.phases[2]`",
        ),
        (
            "a negative ISE",
            3,
            |v| v["ise"]["z"] = (-1.0).into(),
            "line 3: run 3: `ise.z` = -1.0: expected a finite number >= 0",
        ),
        (
            "a negative ISI",
            2,
            |v| v["isi"] = (-0.5).into(),
            "`isi` = -0.5",
        ),
        (
            "a negative max error",
            2,
            |v| v["max_abs_error"]["psi"] = (-1e-3).into(),
            "`max_abs_error.psi`",
        ),
        (
            "diverged without a divergence",
            2,
            |v| v["diverged"] = true.into(),
            "`diverged` = true but there is no `divergence`",
        ),
        (
            "a divergence not flagged",
            3,
            |v| v["divergence"] = serde_json::json!([0.2, "non-finite plant state"]),
            "`diverged` = false but there is a `divergence`",
        ),
        (
            "indexes of a diverged run",
            2,
            |v| {
                v["diverged"] = true.into();
                v["divergence"] = serde_json::json!([0.2, "non-finite plant state"]);
            },
            "`ise` is given for a run that diverged",
        ),
        (
            "a missing index",
            3,
            |v| v["isi"] = serde_json::Value::Null,
            "`isi` is missing for a run that did not diverge",
        ),
        (
            "an unknown key in an index",
            2,
            |v| v["ise"]["w"] = 1.0.into(),
            "unknown field `w`",
        ),
        (
            "a header of 10^18 runs",
            1,
            |v| v["campaign"]["runs"] = 1_000_000_000_000_000_000u64.into(),
            "`campaign.runs` = 1000000000000000000",
        ),
        (
            "a header with a crossed draw range",
            1,
            |v| v["campaign"]["draws"]["mass_factor"] = serde_json::json!([1.2, 0.8]),
            "`campaign.draws.mass_factor` = [1.2, 0.8]",
        ),
    ]
}

const CUSTOM_ACTUATORS: &str = "[actuators]\npreset = \"custom\"\narm_length = 0.1\n";

/// The design rule on RotorPy's Crazyflie (scenarios/aggressive_step.toml's), its `[controller]`
/// table open for one more key.
const RULE: &str = "[vehicle]\nmass = 0.03\ninertia = [1.43e-5, 1.43e-5, 2.89e-5]\n\
rotor_positions = [[0.0304, 0.0304, 0.0], [0.0304, -0.0304, 0.0], [-0.0304, -0.0304, 0.0], [-0.0304, 0.0304, 0.0]]\n\
rotor_directions = [1, -1, 1, -1]\nthrust_curve = [2.3e-8, 0.0]\nmoment_curve = [7.8e-10, 0.0]\n\
rotor_speed_range = [0.0, 2500.0]\nmotor_time_constant = 0.072\n\
[controller]\ndesign = \"authority\"\n";

/// scenarios/aggressive_step.toml's reference: 0.5 m in x and z in 1 s from t = 0.5 s.
const AGGRESSIVE_STEP: &str = "[reference]\nkind = \"smooth_step\"\nstart = [0.0, 0.0, 0.0]\n\
target = [0.5, 0.0, 0.5]\nstart_time = 0.5\nduration = 1.0\n[simulation]\nend_time = 3.0\n[metrics]\nskip = 0.5\n";

fn corpus() -> Vec<Case> {
    let long_name = format!("name = \"{}\"", "a".repeat(49));
    let huge = format!("# {}\n", "x".repeat(1 << 20));
    let deep = format!("a = {}{}\n", "[".repeat(100_000), "]".repeat(100_000));
    let long_key = format!("{} = 1\n", "k".repeat(100_000));
    let very_long_name = format!("name = \"{}\"\n", "n".repeat(100_000));
    let mut cases = vec![
        // Names.
        case("name ../x", run("name = \"../x\""), "name:character", "`name`"),
        case("absolute name", run("name = \"/tmp/x\""), "name:character", "'/'"),
        case("empty name", run("name = \"\""), "name:empty", "empty"),
        case("name with a dot", run("name = \"hover.v2\""), "name:character", "'.'"),
        case("hidden name", run("name = \".hidden\""), "name:character", "'.'"),
        case("name with a slash", run("name = \"a/b\""), "name:character", "'/'"),
        case("name with a backslash", run("name = 'a\\b'"), "name:character", "'\\\\'"),
        case("name with a space", run("name = \"a b\""), "name:character", "' '"),
        case("name with a tab", run("name = \"a\\tb\""), "name:character", "'\\t'"),
        case("name with a newline", run("name = \"a\\nb\""), "name:character", "'\\n'"),
        case("non-ASCII name", run("name = \"émile\""), "name:character", "'é'"),
        case("option-like name", run("name = \"-rf\""), "name:character", "'-'"),
        case("49-character name", Command::Run { file: "case.toml", text: long_name.into_bytes(), overrides: vec![] }, "name:too-long", "48"),
        case("reserved output name", run("name = \"fig6_saturation\""), "name:reserved", "reserved"),
        case("reserved device name", run("name = \"NUL\""), "name:reserved", "reserved"),
        case("name of the wrong type", run("name = 3"), "parse", "name"),
        case(
            "invalid file stem",
            Command::Run { file: "my.scenario.toml", text: Vec::new(), overrides: vec![] },
            "name:character",
            "file stem",
        ),
        case("paper, one name for all", paper(&["name=\"same\""]), "duplicate-name", "same"),
        case("paper, name ../p", paper(&["name=\"../p\""]), "set>name:character", "--set name=\"../p\""),
        case("paper, bare name ../p", paper(&["name=../p"]), "set-syntax", "not one TOML value"),
        // --set syntax.
        case("--set without =", run_set("", &["simulation.end_time"]), "set-syntax", "KEY=VALUE"),
        case("--set bare word for a number", run_set("", &["simulation.end_time=forty"]), "set-syntax", "forty"),
        case("--set unclosed array", run_set("", &["controller.time_scales=[2,2,2,2"]), "set-syntax", "time_scales"),
        case("--set with a newline", run_set("", &["name=\"a\"\nsimulation.end_time=1"]), "set-syntax", "line break"),
        case("--set with a carriage return", run_set("", &["simulation.end_time=1\r"]), "set-syntax", "line break"),
        case("--set empty key", run_set("", &["=3"]), "set-syntax", "KEY"),
        case("--set empty key segment", run_set("", &["simulation..end_time=3"]), "set-syntax", "KEY"),
        case("--set empty value", run_set("", &["simulation.end_time="]), "set-syntax", "VALUE"),
        case("--set two values", run_set("", &["simulation.end_time=1 2"]), "set-syntax", "VALUE"),
        case("--set a second key", run_set("", &["simulation.end_time=1, x = 2"]), "set-syntax", "VALUE"),
        case("--set unknown key", run_set("", &["plant.mass_factr=0.9"]), "set>parse", "mass_factr"),
        case("--set wrong type", run_set("", &["simulation.end_time=true"]), "set>parse", "--set simulation.end_time=true"),
        case("--set a table as a number", run_set("", &["simulation=3"]), "set>parse", "--set simulation=3"),
        case(
            "--set below a number",
            run_set("", &["simulation.substeps=2", "simulation.substeps.x=1"]),
            "set>invalid:simulation.substeps",
            "--set simulation.substeps.x=1",
        ),
        case("--set unknown variant", run_set("", &["controller.linearization=sideways"]), "set>parse", "sideways"),
        case("unknown feedforward source", run("[controller]\nfeedforward = \"derivative\""), "parse", "reference_rate"),
        case("--set negative factor", run_set("", &["plant.mass_factor=-1"]), "set>invalid:plant.mass_factor", "-1"),
        case(
            "--set blamed after a valid one",
            run_set("", &["simulation.end_time=20", "metrics.skip=30"]),
            "set>invalid:metrics.skip",
            "--set metrics.skip=30",
        ),
        // Run bounds.
        case("end time 1e300", run("[simulation]\nend_time = 1e300"), "bound:simulation.end_time", "1e300"),
        case("end time 1e9", run("[simulation]\nend_time = 1e9"), "bound:simulation.end_time", "100000000"),
        case("end time 1e5", run("[simulation]\nend_time = 1e5"), "bound:simulation.end_time", "1000000000 controller samples"),
        case("sample time 1e-12", run("[controller]\nsample_time = 1e-12"), "bound:controller.sample_time", "1e-6"),
        case("sample time 10 s", run("[controller]\nsample_time = 10.0"), "bound:controller.sample_time", "0.01"),
        case("substeps 1e9", run("[simulation]\nsubsteps = 1000000000"), "bound:simulation.substeps", "1000"),
        case("substeps 0", run("[simulation]\nsubsteps = 0"), "bound:simulation.substeps", "1..=1000"),
        case("substeps past u32", run("[simulation]\nsubsteps = 5000000000"), "parse", "substeps"),
        case(
            "RK4 steps",
            run("[simulation]\nend_time = 5000.0\nsubsteps = 1000"),
            "bound:simulation.substeps",
            "RK4 steps",
        ),
        case(
            "recorded rows",
            run("[simulation]\nend_time = 9000.0\noutput_rate = 10000.0"),
            "bound:simulation.output_rate",
            "recorded rows",
        ),
        case(
            "end time under half a sample",
            run("[simulation]\nend_time = 4e-5\n[metrics]\nskip = 0.0"),
            "bound:metrics.skip",
            "holds 1 controller sample",
        ),
        case(
            "one-sample metrics window",
            run("[metrics]\nskip = 39.99995"),
            "bound:metrics.skip",
            "1 controller sample",
        ),
        case("window past the end", run("[metrics]\nskip = 40.0"), "invalid:metrics.skip", "40"),
        case("paper, end time 1e300", paper(&["simulation.end_time=1e300"]), "set>bound:simulation.end_time", "1e300"),
        // Values.
        case("negative end time", run("[simulation]\nend_time = -1.0"), "invalid:simulation.end_time", "-1"),
        case("NaN end time", run("[simulation]\nend_time = nan"), "invalid:simulation.end_time", "NaN"),
        case("infinite end time", run("[simulation]\nend_time = inf"), "invalid:simulation.end_time", "inf"),
        case("zero sample time", run("[controller]\nsample_time = 0.0"), "invalid:controller.sample_time", "0"),
        case("negative gain", run("[controller]\ngains = [800.0, -1.0, 800.0, 400.0]"), "invalid:controller.gains[1]", "-1"),
        case("negative model drag", run("[controller]\nrotor_drag = [-0.1, 0.0]"), "invalid:controller.rotor_drag", "-0.1"),
        case("NaN model drag", run("[controller]\nrotor_drag = [0.4, nan]"), "invalid:controller.rotor_drag", "NaN"),
        case("infinite model drag", run("[controller]\nrotor_drag = [inf, 0.0]"), "invalid:controller.rotor_drag", "inf"),
        case("scalar model drag", run("[controller]\nrotor_drag = 0.3"), "parse", "array of length 2"),
        case("--set negative model drag", run_set("", &["controller.rotor_drag=[0.1,-2.0]"]), "set>invalid:controller.rotor_drag", "-2"),
        case("three gains", run("[controller]\ngains = [800.0, 800.0, 800.0]"), "parse", "gains"),
        case("differentiator input without differentiators", run("[controller]\ndifferentiator_input = \"model\""), "invalid:controller.differentiator_input", "model"),
        case("unknown differentiator input", run("[controller]\nderivative_source = \"differentiator\"\ndifferentiator_input = \"kalman\""), "parse", "expected `none` or `model`"),
        case("negative disturbance bandwidth", run("[controller]\ndisturbance_bandwidth = -3.0"), "invalid:controller.disturbance_bandwidth", "-3"),
        case("NaN disturbance bandwidth", run_set("", &["controller.disturbance_bandwidth=nan"]), "set>invalid:controller.disturbance_bandwidth", "NaN"),
        // Issue 20: the motor-lag compensation, the thrust range, the reference bounds, the rule's options.
        case("compensated lag above the lag", run("[controller]\nmotor_lag = [0.05, 0.06]"), "controller", "motor_lag.compensated_time_constant"),
        case("zero motor lag", run("[controller]\nmotor_lag = [0.0, 0.0]"), "controller", "motor_lag.time_constant"),
        case("thrust range crossed", run("[controller]\nthrust_range = [1.0, 0.5]"), "controller", "thrust_range[1]"),
        case("zero reference snap bound", run("[controller.reference_bounds]\nsnap = 0.0"), "controller", "reference_bounds.snap"),
        case("unknown reference bound", run("[controller.reference_bounds]\nsnap = 10.0\njerk = 1.0"), "parse", "unknown field `jerk`"),
        case("snap bound without the rule", run("[controller]\nsnap_bound = 100.0"), "invalid:controller.snap_bound", "design"),
        case("lag compensation without the rule", run("[controller]\nlag_compensation = false"), "invalid:controller.lag_compensation", "design"),
        case("the rule and an explicit motor lag", run(&format!("{RULE}motor_lag = [0.072, 0.04]")), "invalid:controller.motor_lag", "the rule sets it"),
        case("the rule with a lag compensation that is not a bool", run(&format!("{RULE}lag_compensation = 1")), "parse", "lag_compensation"),
        // The aggressive step (scenarios/aggressive_step.toml's reference) for the default rule
        // (no compensation: A = 1.5e-3 / 0.072⁴ = 55.8 m/s⁴): its x⁽⁵⁾ at the start, 7484 m/s⁵ over
        // the first 1-ms sample, times τ_m + Ts = 73 ms is 546 m/s⁴, refused before flying.
        case("a reference beyond the lag bound", run(&format!("{RULE}{AGGRESSIVE_STEP}")), "reference", "t = 0.5010 s: reference lag residual (τ + Ts)|x*⁽⁵⁾| = 546."),
        case("--set a reference beyond the lag bound", run_set(&format!("{RULE}lag_compensation = true\n{AGGRESSIVE_STEP}"), &["controller.lag_compensation=false"]), "set>reference", "preflight = false"),
        case("preflight that is not a bool", run(&format!("{RULE}preflight = \"no\"\n{AGGRESSIVE_STEP}")), "parse", "preflight"),
        case("zero-length smooth step", run("[reference]\nkind = \"smooth_step\"\ntarget = [0.5, 0.0, 0.5]\nduration = 0.0"), "invalid:reference.duration", "0"),
        case("unknown controller scalar", run("[controller]\nscalar = \"f16\""), "parse", "expected `f64` or `f32`"),
        case("f32 controller on f64 inputs", run("[controller]\nscalar = \"f32\"\n[simulation]\ncontroller_inputs = \"f64\""), "invalid:simulation.controller_inputs", "f32"),
        // Too many elements in a file (the direct TOML parse would keep the first ones).
        case("five gains", run("[controller]\ngains = [800.0, 800.0, 800.0, 400.0, 1.0]"), "parse", "expected fewer elements"),
        case("three model drags", run("[controller]\nrotor_drag = [0.1, 0.1, 0.1]"), "parse", "expected fewer elements"),
        case("four plant drags", run("[plant]\nrotor_drag = [0.1, 0.1, 0.1, 0.1]"), "parse", "expected fewer elements"),
        case("four inertias", run("[nominal]\nmass = 0.5\ninertia = [1e-3, 1e-3, 2e-3, 1.0]"), "parse", "expected fewer elements"),
        case("zero mass factor", run("[plant]\nmass_factor = 0.0"), "invalid:plant.mass_factor", "0"),
        case("output rate over the controller rate", run("[simulation]\noutput_rate = 1e6"), "invalid:simulation.output_rate", "1000000"),
        case("tilt bound past 90°", run("[divergence]\nmax_tilt_deg = 120.0"), "invalid:divergence.max_tilt_deg", "120"),
        case("negative nominal mass", run("[nominal]\nmass = -0.5\ninertia = [1e-3, 1e-3, 2e-3]"), "invalid:nominal.mass", "-0.5"),
        case("zero inertia", run("[nominal]\nmass = 0.5\ninertia = [0.0, 1e-3, 2e-3]"), "invalid:nominal.inertia[0]", "0"),
        case("zero gravity", run("[nominal]\nmass = 0.5\ngravity = 0.0\ninertia = [1e-3, 1e-3, 2e-3]"), "invalid:nominal.gravity", "0"),
        case("custom actuators incomplete", run(CUSTOM_ACTUATORS), "invalid:actuators.yaw_moment_coefficient", "custom"),
        case(
            "rotor limits crossed",
            run("[actuators]\npreset = \"ar_drone_2\"\nmin_rotor_thrust = 3.0\nmax_rotor_thrust = 2.0"),
            "invalid:actuators.max_rotor_thrust",
            "min_rotor_thrust",
        ),
        case("noise without seed", run("[noise]\nposition = 0.01"), "parse", "seed"),
        case("negative noise", run("[noise]\nposition = -0.01\nseed = 1"), "invalid:noise.position", "-0.01"),
        case(
            "NaN initial state",
            run("[initial_state]\nkind = \"explicit\"\nstate = [nan, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]"),
            "invalid:initial_state.state",
            "NaN",
        ),
        case(
            "infinite hover position",
            run("[reference]\nkind = \"hover\"\nposition = [0.0, inf, 1.0]"),
            "invalid:reference.position",
            "inf",
        ),
        case(
            "Lipschitz constants without a differentiator",
            run("[controller]\ndifferentiator_lipschitz = [1.0, 1.0, 1.0, 1.0]"),
            "invalid:controller.differentiator_lipschitz",
            "differentiator",
        ),
        case(
            "blend after the helix start",
            run("[reference]\nkind = \"smooth_helix\"\nblend_start = 6.0"),
            "invalid:reference.helix.start_time",
            "blend_start",
        ),
        case(
            "helix before the step",
            run("[reference]\nkind = \"step_helix\"\nstep_time = 6.0"),
            "invalid:reference.helix.start_time",
            "step_time",
        ),
        // Parse errors.
        case("unknown top-level key", run("bogus = 1"), "parse", "bogus"),
        case("unknown section", run("[sim]\nend_time = 1.0"), "parse", "sim"),
        case("not TOML", run("[[[\n"), "parse", "line 1"),
        case("string for a number", run("[simulation]\nend_time = \"long\""), "parse", "long"),
        case("duplicate key", run("[simulation]\nend_time = 1.0\nend_time = 2.0"), "parse", "end_time"),
        case("unknown reference kind", run("[reference]\nkind = \"spiral\""), "parse", "spiral"),
        // Files.
        case("invalid UTF-8", Command::Run { file: "case.toml", text: vec![b'#', 0xff, b'\n'], overrides: vec![] }, "read", "UTF-8"),
        case("file over 1 MiB", Command::Run { file: "case.toml", text: huge.into_bytes(), overrides: vec![] }, "too-large", "1048576"),
        case("missing file", Command::RunPath("in/absent.toml"), "read", "absent.toml"),
        case("a directory as the file", Command::RunPath("in"), "read", "a directory, not a regular file"),
        case("an endless device", Command::RunPath("/dev/zero"), "read", "a character device, not a regular file"),
    ];
    // Long or deep input: bounded errors (the message length is asserted below).
    cases.push(case(
        "nested 100 000 deep",
        Command::Run {
            file: "case.toml",
            text: deep.into_bytes(),
            overrides: vec![],
        },
        "parse",
        "recursion limit",
    ));
    cases.push(case(
        "a 100 kB key",
        Command::Run {
            file: "case.toml",
            text: long_key.into_bytes(),
            overrides: vec![],
        },
        "parse",
        "…",
    ));
    cases.push(case(
        "a 100 kB name",
        Command::Run {
            file: "case.toml",
            text: very_long_name.into_bytes(),
            overrides: vec![],
        },
        "name:too-long",
        "(this one has 100000)",
    ));
    let long_set = format!("name=\"{}\"", "s".repeat(100_000));
    cases.push(case(
        "a 100 kB --set",
        run_set("", &[&long_set]),
        "set>name:too-long",
        "…",
    ));
    // Output directories.
    cases.push(Case {
        what: "out is a file".into(),
        command: run(""),
        setup: Box::new(|root: &Path| fs::write(root.join("out"), "a file").unwrap()),
        kind: "output:not-a-directory",
        says: "not a directory",
        out: "out",
    });
    cases.push(Case {
        what: "out holds a user's file".into(),
        command: run(""),
        setup: Box::new(|root: &Path| {
            fs::create_dir(root.join("out")).unwrap();
            fs::write(root.join("out/thesis.tex"), "my work").unwrap();
        }),
        kind: "output:foreign",
        says: "thesis.tex",
        out: "out",
    });
    cases.push(Case {
        what: "out holds a results.json quadsim did not list".into(),
        command: paper(&[]),
        setup: Box::new(|root: &Path| {
            fs::create_dir(root.join("out")).unwrap();
            fs::write(root.join("out").join(MANIFEST), "# quadsim\n").unwrap();
            fs::write(root.join("out/results.json"), "[]").unwrap();
        }),
        kind: "output:foreign",
        says: "results.json",
        out: "out",
    });
    cases.push(Case {
        what: "a manifest pointing outside".into(),
        command: run(""),
        setup: Box::new(|root: &Path| {
            fs::create_dir(root.join("out")).unwrap();
            fs::write(root.join("out").join(MANIFEST), "../in/keep.txt\n").unwrap();
            fs::write(root.join("in/keep.txt"), "keep").unwrap();
        }),
        kind: "output:corrupt-manifest",
        says: "../in/keep.txt",
        out: "out",
    });
    cases.push(Case {
        what: "out below a file".into(),
        command: run(""),
        setup: Box::new(|root: &Path| fs::write(root.join("blocker"), "x").unwrap()),
        kind: "output:directory",
        says: "blocker",
        out: "blocker/out",
    });
    cases.extend(key_path_cases());
    cases.extend(file_cases());
    cases.extend(depth_cases());
    cases.extend(stream_cases());
    cases
}

/// Errors name the key path (an array of the wrong length too), and a key that the chosen
/// `kind` does not read is refused, not ignored.
fn key_path_cases() -> Vec<Case> {
    let vehicle = "[controller]\ndesign = \"authority\"\n[vehicle]\nmass = 0.5\n\
                   inertia = [3.65e-3, 3.68e-3, 7.03e-3]\nrotor_positions = [[0.085, 0.085], \
                   [0.085, -0.085, 0.0], [-0.085, -0.085, 0.0], [-0.085, 0.085, 0.0]]\n\
                   rotor_directions = [1, -1, 1, -1]\nthrust_curve = [5.57e-6, 0.0]\n\
                   moment_curve = [1.36e-7, 0.0]\nrotor_speed_range = [0.0, 1500.0]\n\
                   motor_time_constant = 0.005\n";
    vec![
        case("a short array", run("[reference]\nkind = \"hover\"\nposition = [1.0, 2.0]"), "parse", "key `reference.position`: TOML parse error at line 3"),
        case("a short inner array", run(vehicle), "parse", "key `vehicle.rotor_positions[0]`"),
        case("a long array", run("[plant]\nrotor_drag = [0.1, 0.1, 0.1, 0.1]"), "parse", "key `plant.rotor_drag`"),
        case("--set a short array", run_set("", &["controller.gains=[1,2,3]"]), "set>parse", "key `controller.gains`: invalid length 3"),
        case("--set a long array", run_set("", &["controller.time_scales=[1,1,1,1,1]"]), "set>parse", "key `controller.time_scales`"),
        case("a mistyped helix key", run("[reference.helix]\nradius = \"wide\""), "parse", "key `reference.helix.radius`"),
        case("an unknown key", run("[metrics]\nskipp = 1.0"), "parse", "key `metrics.skipp`"),
        case("an unknown reference kind", run("[reference]\nkind = \"spiral\""), "parse", "key `reference.kind`"),
        case("a state on the reference", run("[initial_state]\nkind = \"on_reference\"\nstate = [0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0]"), "invalid:initial_state.state", "no value with initial_state.kind = \"on_reference\""),
        case("an explicit state missing", run("[initial_state]\nkind = \"explicit\""), "invalid:initial_state.state", "required with initial_state.kind = \"explicit\""),
        case("a hover target", run("[reference]\nkind = \"hover\"\nposition = [0.0, 0.0, 1.0]\ntarget = [1.0, 0.0, 1.0]"), "invalid:reference.target", "it reads position, yaw"),
        case("a hover helix", run("[reference]\nkind = \"hover\"\nposition = [0.0, 0.0, 1.0]\n[reference.helix]\nradius = 2.0"), "invalid:reference.helix", "reference.kind = \"hover\""),
        case("a step position", run("[reference]\nkind = \"step_helix\"\nposition = [0.0, 0.0, 1.0]"), "invalid:reference.position", "reference.kind = \"step_helix\""),
        case("a smooth step time", run("[reference]\nkind = \"smooth_helix\"\nstep_time = 1.0"), "invalid:reference.step_time", "smooth_helix"),
        case("a hover without position", run("[reference]\nkind = \"hover\""), "invalid:reference.position", "required"),
        case("--set a state on the reference", run_set("", &["initial_state.kind=on_reference", "initial_state.state=[0,0,1,0,0,0,0,0,0,0,0,0]"]), "set>invalid:initial_state.state", "--set initial_state.state="),
        case("campaign: a short draw range", campaign("in/camp.toml", Some("[draws]\nmass_factor = [0.9]\n"), "1/1", false), "parse", "key `draws.mass_factor`"),
        case("campaign: a mistyped set entry", campaign("in/camp.toml", Some("set = [\"simulation.end_time=1\", 2]\n"), "1/1", false), "parse", "key `set[1]`"),
        case("campaign: a bad set entry", campaign("in/camp.toml", Some("base = \"base.toml\"\nset = [\"simulation.end_time=1\", \"controller.gains=[1,2]\"]\n"), "1/1", false), "parse", "key `set[1]` = \"controller.gains=[1,2]\": key `controller.gains`"),
        case("campaign: a set entry without =", campaign("in/camp.toml", Some("set = [\"nonsense\"]\n"), "1/1", false), "parse", "key `set[0]` = \"nonsense\": expected KEY=VALUE"),
        case("campaign: a negative run count", campaign("in/camp.toml", Some("runs = -3\n"), "1/1", false), "parse", "key `runs`"),
        set_up("campaign: a bad base value", campaign("in/camp.toml", Some("base = \"bad.toml\"\n"), "1/1", false), |root| fs::write(root.join("in/bad.toml"), "[plant]\nmass_factor = -1.0\n").unwrap(), "parse", "`base` = \"bad.toml\""),
    ]
}

/// Files that are not regular, refused before they are opened (a FIFO would block the open).
fn file_cases() -> Vec<Case> {
    vec![
        set_up(
            "a FIFO as the scenario",
            Command::RunPath("in/fifo.toml"),
            |root| mkfifo(&root.join("in/fifo.toml")),
            "read",
            "it is a named pipe (FIFO), not a regular file",
        ),
        set_up(
            "a link to a FIFO",
            Command::RunPath("in/link.toml"),
            |root| {
                mkfifo(&root.join("in/fifo"));
                std::os::unix::fs::symlink("fifo", root.join("in/link.toml")).unwrap();
            },
            "read",
            "named pipe (FIFO)",
        ),
        case(
            "a character device",
            Command::RunPath("/dev/null"),
            "read",
            "it is a character device",
        ),
        set_up(
            "a socket as the scenario",
            Command::RunPath("in/socket.toml"),
            |root| {
                drop(std::os::unix::net::UnixListener::bind(root.join("in/socket.toml")).unwrap());
            },
            "read",
            "it is a socket",
        ),
        set_up(
            "a FIFO as the campaign file",
            campaign("in/fifo.toml", None, "1/1", false),
            |root| mkfifo(&root.join("in/fifo.toml")),
            "read",
            "named pipe (FIFO)",
        ),
        set_up(
            "a FIFO as the campaign's base",
            campaign("in/camp.toml", Some("base = \"fifo.toml\"\n"), "1/1", false),
            |root| mkfifo(&root.join("in/fifo.toml")),
            "read",
            "named pipe (FIFO)",
        ),
        set_up(
            "a directory as the campaign's base",
            campaign("in/camp.toml", Some("base = \"sub\"\n"), "1/1", false),
            |root| fs::create_dir(root.join("in/sub")).unwrap(),
            "read",
            "a directory, not a regular file",
        ),
        case(
            "a device as the campaign's base",
            campaign("in/camp.toml", Some("base = \"/dev/zero\"\n"), "1/1", false),
            "read",
            "a character device",
        ),
        set_up(
            "a FIFO as a merge input",
            Command::Merge(vec!["in/fifo.jsonl"]),
            |root| mkfifo(&root.join("in/fifo.jsonl")),
            "campaign",
            "named pipe (FIFO)",
        ),
        set_up(
            "a shard directory whose stream is a FIFO",
            Command::Merge(vec!["in/shard"]),
            |root| {
                fs::create_dir(root.join("in/shard")).unwrap();
                mkfifo(&root.join("in/shard/runs.jsonl"));
            },
            "campaign",
            "named pipe (FIFO)",
        ),
        set_up(
            "a FIFO as the stream to resume",
            campaign("in/camp.toml", Some(CAMPAIGN), "2/2", true),
            |root| {
                run_shard(root, CAMPAIGN, "2/2", "out");
                fs::remove_file(root.join("out/runs.jsonl")).unwrap();
                mkfifo(&root.join("out/runs.jsonl"));
            },
            "campaign",
            "named pipe (FIFO)",
        ),
        set_up(
            "a FIFO as the manifest",
            run(""),
            |root| {
                fs::create_dir(root.join("out")).unwrap();
                mkfifo(&root.join("out").join(MANIFEST));
            },
            "output:directory",
            "named pipe (FIFO)",
        ),
    ]
}

/// Nesting without a bound is refused by every parser (TOML files, `--set`, stream lines).
fn depth_cases() -> Vec<Case> {
    let deep = |n: usize| format!("{}{}", "[".repeat(n), "]".repeat(n));
    vec![
        case(
            "--set nested 100 000 deep",
            run_set("", &[&format!("controller.gains={}", deep(100_000))]),
            "set-syntax",
            "not one TOML value",
        ),
        case(
            "a campaign file nested 100 000 deep",
            campaign(
                "in/camp.toml",
                Some(&format!("runs = {}\n", deep(100_000))),
                "1/1",
                false,
            ),
            "parse",
            "recursion limit",
        ),
        set_up(
            "a stream line nested 20 000 deep (within the line bound)",
            Command::Merge(vec!["in/deep.jsonl"]),
            |root| {
                run_shard(root, CAMPAIGN, "1/1", "in/whole");
                let header = fs::read_to_string(root.join("in/whole/runs.jsonl")).unwrap();
                let header = header.lines().next().unwrap();
                let line = format!(
                    "{{\"index\": {}}}",
                    "[".repeat(20_000) + &"]".repeat(20_000)
                );
                fs::write(root.join("in/deep.jsonl"), format!("{header}\n{line}\n")).unwrap();
            },
            "campaign",
            "line 2: not a run record",
        ),
    ]
}

/// A campaign's stream is never removed by another command; a link in place of the stream is not
/// followed; every record read back (resume, merge) is checked against its campaign.
fn stream_cases() -> Vec<Case> {
    let mut cases = vec![
        set_up(
            "run on a campaign's directory",
            run(""),
            |root| run_shard(root, CAMPAIGN, "1/2", "out"),
            "output:preserved",
            "runs.jsonl",
        ),
        set_up(
            "paper on a campaign's directory",
            paper(&[]),
            |root| run_shard(root, CAMPAIGN, "1/2", "out"),
            "output:preserved",
            "--resume",
        ),
        set_up(
            "a campaign without --resume on a stream",
            campaign("in/camp.toml", Some(CAMPAIGN), "1/2", false),
            |root| run_shard(root, CAMPAIGN, "1/2", "out"),
            "output:preserved",
            "pass --resume",
        ),
        set_up(
            "merge into a campaign's directory",
            Command::Merge(vec!["in/s1", "in/s2"]),
            |root| {
                run_shard(root, CAMPAIGN, "1/2", "in/s1");
                run_shard(root, CAMPAIGN, "2/2", "in/s2");
                run_shard(root, FORCE_ONLY, "1/2", "out");
            },
            "output:preserved",
            "runs.jsonl",
        ),
        set_up(
            "resume through a link to a stream elsewhere",
            campaign("in/camp.toml", Some(CAMPAIGN), "2/2", true),
            |root| {
                run_shard(root, CAMPAIGN, "2/2", "out");
                let text = fs::read_to_string(root.join("out/runs.jsonl")).unwrap();
                let cut = &text[..text.len() - 5];
                fs::write(root.join("in/elsewhere.jsonl"), cut).unwrap();
                fs::remove_file(root.join("out/runs.jsonl")).unwrap();
                std::os::unix::fs::symlink("../in/elsewhere.jsonl", root.join("out/runs.jsonl"))
                    .unwrap();
            },
            "campaign",
            "symbolic link, which quadsim does not follow",
        ),
        set_up(
            "resume through a dangling link",
            campaign("in/camp.toml", Some(CAMPAIGN), "2/2", true),
            |root| {
                run_shard(root, CAMPAIGN, "2/2", "out");
                fs::remove_file(root.join("out/runs.jsonl")).unwrap();
                std::os::unix::fs::symlink("../in/new.jsonl", root.join("out/runs.jsonl")).unwrap();
            },
            "campaign",
            "symbolic link",
        ),
    ];
    for (what, line, edit, says) in record_edits() {
        let resumed = move |root: &Path| {
            run_shard(root, CAMPAIGN, "2/2", "out");
            edit_line(&root.join("out/runs.jsonl"), line, edit);
        };
        let merged = move |root: &Path| {
            run_shard(root, CAMPAIGN, "2/2", "in/shard");
            edit_line(&root.join("in/shard/runs.jsonl"), line, edit);
        };
        cases.push(set_up(
            &format!("resume: {what}"),
            campaign("in/camp.toml", Some(CAMPAIGN), "2/2", true),
            resumed,
            "campaign",
            says,
        ));
        cases.push(set_up(
            &format!("merge: {what}"),
            Command::Merge(vec!["in/shard"]),
            merged,
            "campaign",
            says,
        ));
    }
    // A quantity the campaign does not draw is the same in every run.
    let undrawn = |root: &Path, dir: &str| {
        run_shard(root, FORCE_ONLY, "2/2", dir);
        edit_line(&root.join(dir).join("runs.jsonl"), 3, |v| {
            v["draw"]["mass_factor"] = 1.05.into()
        });
    };
    cases.push(set_up("an undrawn quantity edited (resume)", campaign("in/camp.toml", Some(FORCE_ONLY), "2/2", true), move |root| undrawn(root, "out"), "campaign", "line 3: run 3: `draw.mass_factor` = 1.05, but for run 3 the campaign does not draw it: every run has 1.0"));
    cases.push(set_up(
        "an undrawn quantity edited (merge)",
        Command::Merge(vec!["in/shard"]),
        move |root| undrawn(root, "in/shard"),
        "campaign",
        "the campaign does not draw it: every run has 1.0",
    ));
    // On resume the base is known: a run cannot diverge after its end (0.4 s).
    cases.push(set_up(
        "resume: a divergence after the end of the run",
        campaign("in/camp.toml", Some(CAMPAIGN), "2/2", true),
        |root| {
            run_shard(root, CAMPAIGN, "2/2", "out");
            edit_line(&root.join("out/runs.jsonl"), 2, |v| {
                v["diverged"] = true.into();
                v["divergence"] = serde_json::json!([5.0, "non-finite plant state"]);
                for key in ["ise", "isi", "max_abs_error"] {
                    v[key] = serde_json::Value::Null;
                }
            });
        },
        "campaign",
        "line 2: run 1: `divergence` time 5.0 is after the end of the run (0.4 s)",
    ));
    cases.push(set_up(
        "a manifest over 1 MiB",
        run(""),
        |root| {
            fs::create_dir(root.join("out")).unwrap();
            let names = "a.csv\n".repeat(200_000);
            fs::write(root.join("out").join(MANIFEST), names).unwrap();
        },
        "output:corrupt-manifest",
        "more than 1048576 bytes",
    ));
    cases
}

#[test]
fn every_bad_input_fails_cleanly_with_its_kind() {
    let cases = corpus();
    assert!(cases.len() >= 150, "{} cases", cases.len());
    for c in cases {
        let root = tempfile::tempdir().unwrap();
        let root = root.path();
        fs::create_dir(root.join("in")).unwrap();
        fs::write(root.join("in/base.toml"), BASE).unwrap();
        (c.setup)(root);
        let done = Arc::new(AtomicBool::new(false));
        watchdog(fifos(root), done.clone());
        let out = root.join(c.out);
        let opts = |overrides: &[String]| RunOptions {
            out: out.clone(),
            overrides: overrides.to_vec(),
            progress_bar: false,
        };
        let (before, result) = match &c.command {
            Command::Run {
                file,
                text,
                overrides,
            } => {
                let path = root.join("in").join(file);
                fs::write(&path, text).unwrap();
                let before = snapshot(root);
                (before, commands::run(&path, &opts(overrides)))
            }
            Command::RunPath(p) => {
                let path = if p.starts_with('/') {
                    PathBuf::from(p)
                } else {
                    root.join(p)
                };
                let before = snapshot(root);
                (before, commands::run(&path, &opts(&[])))
            }
            Command::Paper(overrides) => {
                let before = snapshot(root);
                (before, commands::paper(&opts(overrides), None))
            }
            Command::Campaign {
                file,
                text,
                shard,
                resume,
            } => {
                let path = root.join(file);
                if let Some(text) = text {
                    fs::write(&path, text).unwrap();
                }
                let before = snapshot(root);
                let options = CampaignOptions {
                    file: Some(path),
                    runs: None,
                    seed: None,
                    threads: Some(1),
                    shard: shard.parse::<Shard>().unwrap(),
                    resume: *resume,
                    out: out.clone(),
                };
                (before, commands::campaign(&options, false))
            }
            Command::Merge(inputs) => {
                let inputs: Vec<PathBuf> = inputs.iter().map(|p| root.join(p)).collect();
                let before = snapshot(root);
                (before, commands::merge(&inputs, &out))
            }
        };
        done.store(true, Ordering::Relaxed);
        let e = match result {
            Ok(done) => panic!("{}: accepted ({done:?})", c.what),
            Err(e) => e,
        };
        assert_eq!(kind(&e), c.kind, "{}: {e}", c.what);
        let message = e.to_string();
        assert!(
            message.contains(c.says),
            "{}: the message does not say {:?}: {message}",
            c.what,
            c.says
        );
        assert!(message.len() < 2000, "{}: {} bytes", c.what, message.len());
        // Nothing changed outside `out`; inside it, at most the (new) manifest.
        let mut after = snapshot(root);
        let created_out = !before.contains_key(&out) && after.contains_key(&out);
        if created_out {
            after.remove(&out);
            after.remove(&out.join(MANIFEST));
        }
        assert_eq!(
            after.keys().collect::<Vec<_>>(),
            before.keys().collect::<Vec<_>>(),
            "{}: files changed",
            c.what
        );
        assert!(after == before, "{}: contents changed", c.what);
        if out.is_dir() {
            for entry in fs::read_dir(&out).unwrap() {
                let name = entry.unwrap().file_name().to_string_lossy().into_owned();
                // A results.json that was there before (a user's) is left untouched, as checked.
                let preexisting = before.contains_key(&out.join(&name));
                let completion = ["results.json", "campaign.json", "readings.json"];
                assert!(
                    !completion.contains(&name.as_str()) || preexisting,
                    "{}",
                    c.what
                );
                assert!(!name.starts_with(TEMP_PREFIX), "{}: {name}", c.what);
            }
        }
    }
}
