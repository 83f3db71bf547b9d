//! Tidy checks that keep the architecture's invariants true (STYLE.md habit 1).
//! The pure modules (engine, guidance, calibration, uncertainty) never touch IO, async, SQL, clocks,
//! environment or a global RNG.

use std::path::Path;

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read dir") {
        let p = entry.expect("entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn pure_modules_do_no_io() {
    let forbidden = [
        "std::fs",
        "std::net",
        "std::io::stdin",
        "std::env",
        "std::time::SystemTime",
        "std::time::Instant",
        "tokio",
        "sqlx",
        "axum",
        "thread_rng",
        "rand::rng()",
        "println!",
        "eprintln!",
        "std::process",
    ];
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut violations = Vec::new();
    for module in ["engine", "guidance", "calibration", "uncertainty"] {
        let mut files = Vec::new();
        rust_files(&root.join(module), &mut files);
        for f in files {
            let text = std::fs::read_to_string(&f).expect("read");
            // Unit tests at the end of a file (after `#[cfg(test)]`) may print what they measure.
            let body = text.split("#[cfg(test)]").next().unwrap_or("");
            for (n, line) in body.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for word in forbidden {
                    if code.contains(word) {
                        violations.push(format!("{}:{}: `{word}`", f.display(), n + 1));
                    }
                }
            }
        }
    }
    assert!(
        violations.is_empty(),
        "pure modules must not do IO:\n{}",
        violations.join("\n")
    );
}
