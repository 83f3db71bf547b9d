//! `corrugation receptance` and `corrugation modes` end to end: nothing is written unless
//! `--svg PATH` asks; a track or wheelset can be a scenario JSON file in its wire form;
//! hysteretic damping is accepted for the full FE model and refused, naming the flag's field,
//! for the reduced (time-stepping) model.

use std::path::Path;
use std::process::{Command, Output};

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run binary")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

const FEW: [&str; 6] = ["--from-hz", "100", "--to-hz", "200", "--per-decade", "3"];

#[test]
fn receptance_writes_a_file_only_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec!["receptance", "--wheelset", "c20-like"];
    args.extend(FEW);
    let out = run(dir.path(), &args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("freq_hz"), "table printed");
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "no file written unasked: {left:?}");
    args.extend(["--svg", "plot.svg"]);
    let out = run(dir.path(), &args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let svg = std::fs::read_to_string(dir.path().join("plot.svg")).expect("--svg writes");
    assert!(svg.starts_with("<svg"));
}

#[test]
fn scenario_files_describe_the_track_and_the_wheelset() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("track.json");
    std::fs::write(
        &file,
        r#"{"preset": "stockholm-r120", "overrides": {"track": {"bays": 20}}}"#,
    )
    .unwrap();
    let f = file.to_str().unwrap();
    let mut args = vec!["receptance", "--track", f, "--pad-loss-factor", "0.25"];
    args.extend(FEW);
    let out = run(dir.path(), &args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("loss factors pad 0.25 / ballast viscous"),
        "{stdout}"
    );
    // The reduced model is the time-stepping one: refused, with the field named.
    args.push("--reduced");
    let out = run(dir.path(), &args);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("pad_loss_factor") && err.contains("not causal"),
        "{err}"
    );
    // A field out of range in the file is named with its allowed range.
    std::fs::write(&file, r#"{"overrides": {"track": {"bays": 5}}}"#).unwrap();
    let out = run(dir.path(), &["receptance", "--track", f]);
    let err = text(&out.stderr);
    assert!(!out.status.success() && err.contains("track.bays"), "{err}");
    // modes: the scenario's wheelset.
    std::fs::write(&file, r#"{"preset": "stockholm-r120"}"#).unwrap();
    let out = run(dir.path(), &["modes", "--wheelset", f, "--to-hz", "300"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("freq_hz"));
}
