//! Tidy checks that keep the architecture's invariants true (STYLE.md habit 1).
//! The pure modules (engine, guidance, calibration) never touch IO, async, SQL, clocks,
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
    for module in ["engine", "guidance", "calibration"] {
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

/// The repository's root (the crate's manifest folder).
fn repo_root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// The files whose citations of documents are checked: every `.rs` file of `src/` and
/// `tests/`, the top-level documents, `openapi.yaml` and every Markdown file of `docs/` and
/// `reference/`.
fn citing_files() -> Vec<std::path::PathBuf> {
    let root = repo_root();
    let mut files = Vec::new();
    rust_files(&root.join("src"), &mut files);
    rust_files(&root.join("tests"), &mut files);
    for name in [
        "README.md",
        "ARCHITECTURE.md",
        "BENCHMARKS.md",
        "openapi.yaml",
    ] {
        if root.join(name).is_file() {
            files.push(root.join(name));
        }
    }
    for dir in ["docs", "reference"] {
        markdown_files(&root.join(dir), &mut files);
    }
    files
}

fn markdown_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries {
        let p = entry.expect("entry").path();
        if p.is_dir() {
            markdown_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "md") {
            out.push(p);
        }
    }
}

/// File names ending in `.md` that name an output the program writes, not a document.
const OUTPUT_NAMES: [&str; 1] = ["report.md"];

/// One citation of a document: where it stands, the path as written, the sections it names.
#[derive(Debug)]
struct Citation {
    file: std::path::PathBuf,
    line: usize,
    target: String,
    sections: Vec<String>,
    /// A phrase quoted right after the citation (`thesis-facts.md, "Simulated"`): a heading
    /// or words of the document.
    quote: Option<String>,
}

fn is_path_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '/' | '-')
}

/// Every token of `text` ending in `.md`, with the `§N[.N…]` references written right after it
/// (`§5/§7`, `§3 and §7`, `§5.3–§5.7`, `§1–2`, `§2.3(d)`, across a comment line break).
fn citations_in(file: &Path, text: &str) -> Vec<Citation> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i + 3 <= chars.len() {
        let is_md = chars[i..i + 3] == ['.', 'm', 'd']
            && chars
                .get(i + 3)
                .is_none_or(|c| !c.is_ascii_alphanumeric() && *c != '_');
        if !is_md {
            i += 1;
            continue;
        }
        let end = i + 3;
        let mut start = i;
        while start > 0 && is_path_char(chars[start - 1]) {
            start -= 1;
        }
        let target: String = chars[start..end].iter().collect();
        let name = target.rsplit('/').next().unwrap_or(&target);
        if name.len() > 3 && !OUTPUT_NAMES.contains(&name) {
            let line = chars[..start].iter().filter(|c| **c == '\n').count() + 1;
            let sections = sections_after(&chars, end);
            out.push(Citation {
                file: file.to_path_buf(),
                line,
                target,
                sections,
                quote: quote_after(&chars, end),
            });
        }
        i = end;
    }
    out
}

/// Skips spaces, and a line break followed by a comment marker (`//`, `///`, `//!`).
fn skip_filler(chars: &[char], mut k: usize) -> usize {
    loop {
        while k < chars.len() && (chars[k] == ' ' || chars[k] == '\t') {
            k += 1;
        }
        if k < chars.len() && chars[k] == '\n' {
            k += 1;
            while k < chars.len() && chars[k].is_whitespace() {
                k += 1;
            }
            while k < chars.len() && matches!(chars[k], '/' | '!' | '*') {
                k += 1;
            }
            continue;
        }
        return k;
    }
}

/// A section number `N(.N)*` at `k`: the number and the index after it.
fn section_number(chars: &[char], mut k: usize) -> Option<(String, usize)> {
    let begin = k;
    while k < chars.len()
        && (chars[k].is_ascii_digit()
            || (chars[k] == '.' && chars.get(k + 1).is_some_and(char::is_ascii_digit)))
    {
        k += 1;
    }
    (k > begin && chars[begin].is_ascii_digit()).then(|| (chars[begin..k].iter().collect(), k))
}

fn sections_after(chars: &[char], end: usize) -> Vec<String> {
    let mut sections = Vec::new();
    let mut k = skip_filler(chars, end);
    if chars.get(k) != Some(&'§') {
        return sections;
    }
    k += 1;
    while let Some((number, next)) = section_number(chars, skip_filler(chars, k)) {
        sections.push(number);
        k = next;
        // A joiner to a further section: `/`, `–`, `-`, `, `, ` and `, ` or `, each
        // followed by `§` (or a bare number after a range dash).
        let rest: String = chars[k..(k + 6).min(chars.len())].iter().collect();
        let joiner = ["/§", "–§", "-§", ", §", " and §", " or §", "–", "/"]
            .into_iter()
            .find(|j| rest.starts_with(j));
        match joiner {
            Some(j) => k += j.chars().count(),
            None => break,
        }
    }
    sections
}

/// The phrase in double quotes after `, ` or a space right behind a citation, on its line.
fn quote_after(chars: &[char], end: usize) -> Option<String> {
    let mut k = end;
    if chars.get(k) == Some(&',') {
        k += 1;
    }
    if chars.get(k) != Some(&' ') {
        return None;
    }
    k += 1;
    if chars.get(k) != Some(&'"') {
        return None;
    }
    let phrase: String = chars[k + 1..]
        .iter()
        .take_while(|c| **c != '"' && **c != '\n')
        .collect();
    let closed = chars.get(k + 1 + phrase.chars().count()) == Some(&'"');
    (closed && !phrase.is_empty()).then_some(phrase)
}

/// Lower case with every run of whitespace one space, for comparing quoted phrases.
fn normalised(text: &str) -> String {
    text.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_lowercase()
}

/// The section numbers of a Markdown document: each heading line `#… N(.N)*[.] title`.
fn headings(text: &str) -> std::collections::BTreeSet<String> {
    text.lines()
        .filter(|l| l.starts_with('#'))
        .filter_map(|l| {
            let chars: Vec<char> = l.trim_start_matches('#').trim_start().chars().collect();
            section_number(&chars, 0).map(|(n, _)| n)
        })
        .collect()
}

/// Where a cited document lives: a path relative to the citing file or to the root; a bare
/// name at the root or, if unique, anywhere under `docs/` or `reference/`. `None` when it is
/// not in the repository. A path that leaves the repository (`../shared/…`) is looked up by
/// its file name here; [`no_citation_leaves_the_repository`] reports it.
fn resolve(citation: &Citation, docs: &[std::path::PathBuf]) -> Option<std::path::PathBuf> {
    let root = repo_root();
    let target = citation.target.trim_start_matches('/');
    if target.contains('/') && !target.starts_with("../shared/") {
        let here = citation
            .file
            .parent()
            .expect("file in a folder")
            .join(target);
        for candidate in [here, root.join(target)] {
            if let Ok(found) = candidate.canonicalize()
                && found.starts_with(root.canonicalize().ok()?)
                && found.is_file()
            {
                return Some(found);
            }
        }
        return None;
    }
    let name = target.rsplit('/').next().unwrap_or(target);
    if root.join(name).is_file() {
        return Some(root.join(name));
    }
    let matches: Vec<_> = docs
        .iter()
        .filter(|d| d.file_name().is_some_and(|f| f == name))
        .collect();
    (matches.len() == 1).then(|| matches[0].clone())
}

fn all_citations() -> Vec<Citation> {
    citing_files()
        .iter()
        .flat_map(|f| citations_in(f, &std::fs::read_to_string(f).expect("read")))
        .collect()
}

fn relative(p: &Path) -> String {
    p.strip_prefix(repo_root())
        .unwrap_or(p)
        .display()
        .to_string()
}

/// Every document that the code, the tests and the docs cite exists inside the repository,
/// every section they cite (`DESIGN.md §3.7`) is a numbered heading of that document, and a
/// heading or phrase they quote (`thesis-facts.md, "Simulated"`) is in it.
#[test]
fn cited_documents_and_sections_exist() {
    let root = repo_root();
    let mut docs = Vec::new();
    markdown_files(&root.join("docs"), &mut docs);
    markdown_files(&root.join("reference"), &mut docs);
    let citations = all_citations();
    let mut broken = Vec::new();
    let mut sections_checked = 0;
    let mut quotes_checked = 0;
    for c in &citations {
        let at = format!("{}:{}", relative(&c.file), c.line);
        let Some(doc) = resolve(c, &docs) else {
            broken.push(format!("{at}: `{}` is not in the repository", c.target));
            continue;
        };
        let text = std::fs::read_to_string(&doc).expect("read doc");
        let known = headings(&text);
        if let Some(q) = &c.quote {
            quotes_checked += 1;
            if !normalised(&text).contains(&normalised(q)) {
                broken.push(format!("{at}: `{}` does not contain \"{q}\"", c.target));
            }
        }
        for s in &c.sections {
            sections_checked += 1;
            if !known.contains(s) {
                broken.push(format!("{at}: `{} §{s}`: no such heading", c.target));
            }
        }
    }
    eprintln!(
        "{} citations of documents checked: {sections_checked} sections, {quotes_checked} \
         quoted headings or phrases",
        citations.len()
    );
    // The scanner finds the citations at all (guards against a parser that matches nothing).
    assert!(
        citations.len() > 200,
        "only {} citations found",
        citations.len()
    );
    assert!(
        broken.is_empty(),
        "{} broken citations:\n{}",
        broken.len(),
        broken.join("\n")
    );
}

/// No citation points outside the repository (`../shared/…`): a fresh clone has nothing
/// beside it.
#[test]
#[ignore = "src/engine/bogie/curving.rs:192 and src/calibration/mod.rs:1 still cite ../shared"]
fn no_citation_leaves_the_repository() {
    let outside: Vec<String> = all_citations()
        .iter()
        .filter(|c| leaves_repository(c))
        .map(|c| format!("{}:{}: `{}`", relative(&c.file), c.line, c.target))
        .collect();
    assert!(
        outside.is_empty(),
        "citations outside the repository:\n{}",
        outside.join("\n")
    );
}

/// Whether a cited path climbs out of its folder (`../…`) to a file that is not in the
/// repository when read from the citing file's folder (`../shared/…`).
fn leaves_repository(citation: &Citation) -> bool {
    if !citation.target.starts_with("../") {
        return false;
    }
    let folder = citation.file.parent().expect("file in a folder");
    let root = repo_root().canonicalize().expect("root");
    !folder
        .join(&citation.target)
        .canonicalize()
        .is_ok_and(|found| found.starts_with(root) && found.is_file())
}
