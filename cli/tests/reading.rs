//! Readings of the paper's unstated choices: the as-printed reading is the scenario files
//! unchanged, `quadsim paper --reading` selects one reading (an unknown name is an error), and
//! the search's ranking does not depend on the thread count.

use quadsim::scenario::{self, Condition};
use quadsim_cli::commands::RunOptions;
use quadsim_paper::reading::{self, Reading};
use quadsim_paper::reproduce::{self, SearchOptions};

#[test]
fn the_as_printed_reading_is_the_scenario_files_unchanged() {
    let files = scenario::paper_scenarios(&[]).unwrap();
    let read = reproduce::reading_scenarios(&Reading::as_printed(), &[], false).unwrap();
    assert_eq!(files, read);
    // And a reading changes the table runs it should: the closest one's perturbed runs carry
    // its disturbance amplitude, its nominal runs stay undisturbed and nominal.
    let closest = reading::named(reading::CLOSEST).unwrap().reading();
    let s = reproduce::reading_scenarios(&closest, &[], true).unwrap();
    assert_eq!(s.len(), 4);
    assert!(s[0].disturbance().is_none() && s[0].condition() == Condition::Nominal);
    assert_eq!(s[2].condition(), Condition::Perturbed);
    assert_eq!(
        s[2].disturbance().unwrap().moment_amplitude,
        reading::DU2_TWENTY_PERCENT
    );
}

/// `DU2_TWENTY_PERCENT` is 20 % of the as-printed nominal FB run's largest torque command
/// max |u23| (its documentation), rounded to the 1.1315 N m it states: the run is flown here, so
/// the constant cannot drift from the run it is argued from.
#[test]
fn du2_twenty_percent_is_a_fifth_of_the_nominal_runs_largest_yaw_torque() {
    let files = scenario::paper_scenarios(&[]).unwrap();
    let nominal = files
        .iter()
        .find(|s| s.name().as_str() == "fb_nominal")
        .unwrap();
    let run = quadsim::run::simulate(nominal).unwrap();
    assert!(run.divergence.is_none());
    let max_u23 = run
        .samples
        .iter()
        .map(|s| s.input[3].abs())
        .fold(0.0, f64::max);
    let stated = reading::DU2_TWENTY_PERCENT / 0.2;
    assert!(
        (max_u23 - stated).abs() < 5e-5,
        "max |u23| = {max_u23}: DU2_TWENTY_PERCENT / 0.2 = {stated} no longer rounds it"
    );
}

#[test]
fn paper_runs_one_named_reading_and_rejects_an_unknown_one() {
    let dir = tempfile::tempdir().unwrap();
    let opts = RunOptions {
        out: dir.path().join("paper"),
        overrides: Vec::new(),
        progress_bar: false,
    };
    let err = quadsim_cli::commands::paper(&opts, Some("no_such_reading"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("no_such_reading") && err.contains(reading::CLOSEST),
        "{err}"
    );
    assert!(
        !opts.out.exists(),
        "nothing is written for an unknown reading"
    );

    quadsim_cli::commands::paper(&opts, Some(reading::AS_PRINTED)).unwrap();
    let text = std::fs::read_to_string(opts.out.join("results.json")).unwrap();
    let entries: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    assert_eq!(entries.len(), 6);
    assert!(entries.iter().all(|e| e["reading"] == reading::AS_PRINTED));
    // The as-printed runs are the scenario files' runs, bit for bit.
    for (e, s) in entries.iter().zip(scenario::paper_scenarios(&[]).unwrap()) {
        let o = quadsim::run::simulate(&s).unwrap();
        // Through the same text as results.json (serde_json's parser rounds some decimals).
        let direct = quadsim::results::ResultEntry::new(&s, &o);
        let direct: serde_json::Value =
            serde_json::from_str(&serde_json::to_string_pretty(&direct).unwrap()).unwrap();
        for key in ["ise", "isi", "divergence", "diverged"] {
            assert_eq!(e[key], direct[key], "{} {key}", s.name());
        }
    }
    // Table runs carry the distance of their cells; the saturated ones do not.
    assert!(
        entries[2]["distance"]["ise_d"][0].is_null(),
        "diverged: d = ∞ is null"
    );
    assert!(entries[0]["distance"]["ise_d"][3].is_number());
    assert!(entries[4].get("distance").is_none());
    let tables = std::fs::read_to_string(opts.out.join("tables.md")).unwrap();
    assert!(tables.contains("N (as_printed) | d |"), "{tables}");
    assert!(!tables.contains("(closest)"), "{tables}");
}

#[test]
fn the_search_ranking_does_not_depend_on_the_thread_count() {
    // Only argued choices (no fitted knob): a small but complete search (descents from the
    // as-printed reading and a random start, the grid, the last descent).
    let opts = SearchOptions {
        starts: 1,
        seed: 3,
        max_fitted: 0,
        passes: 2,
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| reproduce::search(&opts, |_| {}).unwrap())
    };
    let (one, two) = (run(1), run(2));
    assert!(one.len() > 5, "{} readings", one.len());
    assert_eq!(
        serde_json::to_string(&one).unwrap(),
        serde_json::to_string(&two).unwrap()
    );
    // Ranked closest first: the misses never decrease down the list.
    assert!(one
        .windows(2)
        .all(|w| w[0].score.misses <= w[1].score.misses));
    assert!(one.iter().all(|r| r.fitted_knobs == 0));
}
