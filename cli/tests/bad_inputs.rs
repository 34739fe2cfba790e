//! A corpus of bad `quadsim run` / `quadsim paper` inputs, through the library calls behind the
//! commands. Each case asserts the error's kind (and the key or text it names), that nothing was
//! created, changed or removed outside `--out` (the whole temporary root is compared before and
//! after), and that no `results.json` and no temporary file is left in `--out`.

use quad_controller::schema::SchemaError;
use quadsim::bounds::BoundError;
use quadsim::name::NameError;
use quadsim::scenario::ScenarioError;
use quadsim_cli::commands::{self, CommandError, RunOptions};
use quadsim_cli::output_dir::{OutputError, MANIFEST, TEMP_PREFIX};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// The kind of an error as a short string: `invalid:KEY`, `bound:KEY`, `name:WHY`, `set>KIND`
/// (caused by a `--set`), `set-syntax`, `parse`, `read`, `too-large`, `duplicate-name`,
/// `output:WHY`.
fn kind(e: &CommandError) -> String {
    match e {
        CommandError::Scenario(s) => scenario_kind(s),
        CommandError::Output(o) => match o {
            OutputError::Foreign { .. } => "output:foreign".into(),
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
    }
}

/// Every file and directory under `root` with its contents (directories: `None`).
fn snapshot(root: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let meta = fs::symlink_metadata(&path).unwrap();
            if meta.is_dir() {
                stack.push(path.clone());
                out.insert(path, None);
            } else {
                out.insert(path.clone(), Some(fs::read(&path).unwrap_or_default()));
            }
        }
    }
    out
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
}

struct Case {
    what: &'static str,
    command: Command,
    /// Prepares the root before the command (e.g. an existing `out`).
    setup: fn(&Path),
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

fn case(what: &'static str, command: Command, kind: &'static str, says: &'static str) -> Case {
    Case {
        what,
        command,
        setup: no_setup,
        kind,
        says,
        out: "out",
    }
}

const CUSTOM_ACTUATORS: &str = "[actuators]\npreset = \"custom\"\narm_length = 0.1\n";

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
        case("a directory as the file", Command::RunPath("in"), "read", "directory"),
        case("an endless device", Command::RunPath("/dev/zero"), "too-large", "1048576"),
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
        what: "out is a file",
        command: run(""),
        setup: |root| fs::write(root.join("out"), "a file").unwrap(),
        kind: "output:not-a-directory",
        says: "not a directory",
        out: "out",
    });
    cases.push(Case {
        what: "out holds a user's file",
        command: run(""),
        setup: |root| {
            fs::create_dir(root.join("out")).unwrap();
            fs::write(root.join("out/thesis.tex"), "my work").unwrap();
        },
        kind: "output:foreign",
        says: "thesis.tex",
        out: "out",
    });
    cases.push(Case {
        what: "out holds a results.json quadsim did not list",
        command: paper(&[]),
        setup: |root| {
            fs::create_dir(root.join("out")).unwrap();
            fs::write(root.join("out").join(MANIFEST), "# quadsim\n").unwrap();
            fs::write(root.join("out/results.json"), "[]").unwrap();
        },
        kind: "output:foreign",
        says: "results.json",
        out: "out",
    });
    cases.push(Case {
        what: "a manifest pointing outside",
        command: run(""),
        setup: |root| {
            fs::create_dir(root.join("out")).unwrap();
            fs::write(root.join("out").join(MANIFEST), "../in/keep.txt\n").unwrap();
            fs::write(root.join("in/keep.txt"), "keep").unwrap();
        },
        kind: "output:corrupt-manifest",
        says: "../in/keep.txt",
        out: "out",
    });
    cases.push(Case {
        what: "out below a file",
        command: run(""),
        setup: |root| fs::write(root.join("blocker"), "x").unwrap(),
        kind: "output:directory",
        says: "blocker",
        out: "blocker/out",
    });
    cases
}

#[test]
fn every_bad_input_fails_cleanly_with_its_kind() {
    let cases = corpus();
    assert!(cases.len() >= 60, "{} cases", cases.len());
    for c in cases {
        let root = tempfile::tempdir().unwrap();
        let root = root.path();
        fs::create_dir(root.join("in")).unwrap();
        (c.setup)(root);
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
        };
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
                assert!(name != "results.json" || preexisting, "{}", c.what);
                assert!(!name.starts_with(TEMP_PREFIX), "{}: {name}", c.what);
            }
        }
    }
}
