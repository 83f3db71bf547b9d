//! `corrugation curving` end to end: a table a person reads by default (wheelset positions,
//! angles of attack, creep forces, sliding state), JSON with `--json`, and the default cant
//! of the `stockholm-r120` growth preset (60 mm, presets.md §7).

use std::process::Command;

fn curving(args: &[&str]) -> (String, String, bool) {
    let out = Command::new(env!("CARGO_BIN_EXE_corrugation"))
        .arg("curving")
        .args(args)
        .output()
        .expect("run binary");
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.success(),
    )
}

#[test]
fn default_output_is_a_table_and_json_is_for_machines() {
    let (table, err, ok) = curving(&[]);
    assert!(ok, "{err}");
    assert!(table.contains("cant 60 mm"), "stockholm-r120 cant: {table}");
    for want in ["wheelset", "AoA", "Fη[kN]", "leading", "trailing"] {
        assert!(table.contains(want), "`{want}` missing:\n{table}");
    }
    assert!(
        table.contains("sliding") || table.contains("adhesion"),
        "sliding state: {table}"
    );
    assert!(table.lines().count() < 30, "short: {table}");
    assert!(serde_json::from_str::<serde_json::Value>(&table).is_err());

    let (json, err, ok) = curving(&["--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).expect("--json prints JSON");
    assert!((v["case"]["cant_m"].as_f64().unwrap() - 0.060).abs() < 1e-12);
    assert_eq!(v["wheelsets"].as_array().unwrap().len(), 2);

    let (_, err, ok) = curving(&["--cant-mm", "500"]);
    assert!(!ok && err.contains("--cant-mm"), "{err}");
}
