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
            if is_test_module(&f) {
                continue;
            }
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

/// Where the lines of a text begin, to turn a character index into a line number.
struct Lines(Vec<usize>);

impl Lines {
    fn of(chars: &[char]) -> Lines {
        Lines((0..chars.len()).filter(|&k| chars[k] == '\n').collect())
    }

    /// The 1-based line of character `k`.
    fn line_of(&self, k: usize) -> usize {
        self.0.partition_point(|&newline| newline < k) + 1
    }
}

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
    let lines = Lines::of(&chars);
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
            let line = lines.line_of(start);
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

/// `text` with every comment and every string or character literal blanked out (newlines
/// kept, so line numbers stay), for checks that read code only.
fn code_only(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |out: &mut String, ch: char| out.push(if ch == '\n' { '\n' } else { ' ' });
    let mut i = 0;
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                blank(&mut out, c[i]);
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            let mut depth = 0;
            loop {
                if i + 1 < c.len() && c[i] == '/' && c[i + 1] == '*' {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if i + 1 < c.len() && c[i] == '*' && c[i + 1] == '/' {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else if i < c.len() {
                    blank(&mut out, c[i]);
                    i += 1;
                } else {
                    break;
                }
            }
        } else if let Some(len) = raw_string_len(&c, i) {
            c[i..i + len].iter().for_each(|ch| blank(&mut out, *ch));
            i += len;
        } else if c[i] == '"' {
            blank(&mut out, c[i]);
            i += 1;
            while i < c.len() && c[i] != '"' {
                let step = if c[i] == '\\' { 2 } else { 1 };
                c[i..(i + step).min(c.len())]
                    .iter()
                    .for_each(|ch| blank(&mut out, *ch));
                i += step;
            }
            if i < c.len() {
                blank(&mut out, c[i]);
                i += 1;
            }
        } else if c[i] == '\'' && is_char_literal(&c, i) {
            let mut j = i + 1;
            if c[j] == '\\' {
                j += 2;
            }
            while j < c.len() && c[j] != '\'' {
                j += 1;
            }
            c[i..=j.min(c.len() - 1)]
                .iter()
                .for_each(|ch| blank(&mut out, *ch));
            i = j + 1;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// Length of a raw string literal (`r"…"`, `r#"…"#`, `br"…"`) starting at `i`, if one does.
fn raw_string_len(c: &[char], i: usize) -> Option<usize> {
    let prev_is_ident = i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_');
    let mut j = i;
    if c.get(j) == Some(&'b') {
        j += 1;
    }
    if prev_is_ident || c.get(j) != Some(&'r') {
        return None;
    }
    j += 1;
    let hashes = c[j..].iter().take_while(|ch| **ch == '#').count();
    j += hashes;
    if c.get(j) != Some(&'"') {
        return None;
    }
    j += 1;
    while j < c.len() {
        if c[j] == '"'
            && c[j + 1..]
                .iter()
                .take(hashes)
                .filter(|ch| **ch == '#')
                .count()
                == hashes
        {
            return Some(j + 1 + hashes - i);
        }
        j += 1;
    }
    Some(c.len() - i)
}

/// A `'` that opens a character literal (`'a'`, `'\n'`, `'{'`), not a lifetime (`'a`).
fn is_char_literal(c: &[char], i: usize) -> bool {
    match c.get(i + 1) {
        Some('\\') => true,
        Some(_) => c.get(i + 2) == Some(&'\''),
        None => false,
    }
}

/// The production part of a source file's code: everything before its `#[cfg(test)]`.
fn production_code(path: &Path) -> String {
    if is_test_module(path) {
        return String::new();
    }
    let code = code_only(&std::fs::read_to_string(path).expect("read"));
    match code.find("#[cfg(test)]") {
        Some(at) => code[..at].to_string(),
        None => code,
    }
}

/// The module path of a source file: `src/engine/fem/system.rs` is `engine::fem::system`,
/// `src/engine/fem/mod.rs` is `engine::fem`, `src/lib.rs` the crate root.
fn module_path(file: &Path) -> Vec<String> {
    let rel = file
        .strip_prefix(repo_root().join("src"))
        .expect("under src");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().expect("file name");
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") {
        parts.push(stem.to_string());
    }
    parts
}

fn is_ident_char(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

/// Parses a use-tree or path after `prefix::` at `k` into every path it names
/// (`{a, b::{c, D}}` gives `a`, `b::c`, `b::D`).
fn path_tree(c: &[char], mut k: usize, prefix: &[String], out: &mut Vec<Vec<String>>) -> usize {
    while k < c.len() && c[k].is_whitespace() {
        k += 1;
    }
    if c.get(k) == Some(&'{') {
        k += 1;
        loop {
            while k < c.len() && (c[k].is_whitespace() || c[k] == ',') {
                k += 1;
            }
            if k >= c.len() || c[k] == '}' {
                return k + 1;
            }
            let before = k;
            k = path_tree(c, k, prefix, out);
            if k == before {
                k += 1;
            }
        }
    }
    let start = k;
    while k < c.len() && is_ident_char(c[k]) {
        k += 1;
    }
    if k == start {
        return k;
    }
    let mut path = prefix.to_vec();
    path.push(c[start..k].iter().collect());
    if c.get(k) == Some(&':') && c.get(k + 1) == Some(&':') {
        return path_tree(c, k + 2, &path, out);
    }
    out.push(path);
    k
}

/// Every module path a file's production code names through `crate::`, `corrugation::`,
/// `super::` or `self::`, made absolute, with the line it stands on.
fn referenced_paths(file: &Path) -> Vec<(usize, Vec<String>)> {
    let code: Vec<char> = production_code(file).chars().collect();
    let lines = Lines::of(&code);
    let own = module_path(file);
    let mut out = Vec::new();
    let mut i = 0;
    while i < code.len() {
        if i > 0 && (is_ident_char(code[i - 1]) || code[i - 1] == ':' || code[i - 1] == '$') {
            i += 1;
            continue;
        }
        let starts = |k: usize, word: &str| {
            word.chars()
                .enumerate()
                .all(|(n, w)| code.get(k + n) == Some(&w))
        };
        let (base, len) = if starts(i, "crate::") {
            (Vec::new(), 7)
        } else if starts(i, "corrugation::") {
            (Vec::new(), 13)
        } else if starts(i, "self::") {
            (own.clone(), 6)
        } else if starts(i, "super::") {
            // `super` is the parent module, for a `mod.rs` as for any other file.
            let mut k = i;
            while starts(k, "super::") {
                k += 7;
            }
            let ups = (k - i) / 7;
            (own[..own.len().saturating_sub(ups)].to_vec(), k - i)
        } else {
            i += 1;
            continue;
        };
        let line = lines.line_of(i);
        let mut paths = Vec::new();
        let end = path_tree(&code, i + len, &base, &mut paths);
        out.extend(paths.into_iter().map(|p| (line, p)));
        i = end.max(i + len);
    }
    out
}

/// One import between two modules of a folder: the importing file, its line and the path.
struct Import {
    from: String,
    to: String,
    at: String,
}

/// The imports among the child modules of every folder of `src/` (a child is a `.rs` file
/// or a sub-folder; a sub-folder's files count as that child), keyed by folder.
fn folder_imports() -> std::collections::BTreeMap<Vec<String>, Vec<Import>> {
    let mut files = Vec::new();
    rust_files(&repo_root().join("src"), &mut files);
    let modules: std::collections::BTreeSet<Vec<String>> =
        files.iter().map(|f| module_path(f)).collect();
    let mut by_folder: std::collections::BTreeMap<Vec<String>, Vec<Import>> = Default::default();
    for file in &files {
        let own = module_path(file);
        for (line, path) in referenced_paths(file) {
            for depth in 0..own.len() {
                let folder = &own[..depth];
                let (from, to) = (&own[depth], path.get(depth));
                let Some(to) = to else { continue };
                let mut child = folder.to_vec();
                child.push(to.clone());
                if path[..depth] != *folder || to == from || !modules.contains(&child) {
                    continue;
                }
                by_folder.entry(folder.to_vec()).or_default().push(Import {
                    from: from.clone(),
                    to: to.clone(),
                    at: format!("{}:{line} `{}`", relative(file), path.join("::")),
                });
            }
        }
    }
    by_folder
}

/// The import circles of one folder: each set of children that reach one another, with the
/// imports inside it.
fn circles(imports: &[Import]) -> Vec<(Vec<String>, Vec<&Import>)> {
    let nodes: Vec<&String> = imports
        .iter()
        .flat_map(|i| [&i.from, &i.to])
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    let n = nodes.len();
    let index = |name: &String| nodes.iter().position(|x| *x == name).expect("node");
    let mut reach = vec![vec![false; n]; n];
    for i in imports {
        reach[index(&i.from)][index(&i.to)] = true;
    }
    // Transitive closure (Warshall): a row that reaches k reaches all that k reaches.
    for k in 0..n {
        let via = reach[k].clone();
        for row in reach.iter_mut().filter(|row| row[k]) {
            row.iter_mut().zip(&via).for_each(|(cell, v)| *cell |= *v);
        }
    }
    let mut seen = vec![false; n];
    let mut out = Vec::new();
    for (a, row) in reach.iter().enumerate() {
        if seen[a] || !row[a] {
            continue;
        }
        let members: Vec<usize> = (0..n).filter(|&b| row[b] && reach[b][a]).collect();
        members.iter().for_each(|&m| seen[m] = true);
        let names: Vec<String> = members.iter().map(|&m| nodes[m].clone()).collect();
        let inside: Vec<&Import> = imports
            .iter()
            .filter(|i| names.contains(&i.from) && names.contains(&i.to))
            .collect();
        out.push((names, inside));
    }
    out
}

/// No import circle among the files of a folder: when `a.rs` uses something of `b.rs`, `b.rs`
/// uses nothing of `a.rs`, directly or through other files of the folder (production code,
/// before `#[cfg(test)]`). Shared types go to a file both can take them from.
#[test]
fn no_import_circles_within_a_folder() {
    let mut report = Vec::new();
    for (folder, imports) in folder_imports() {
        for (names, inside) in circles(&imports) {
            let folder = if folder.is_empty() {
                "src".into()
            } else {
                format!("src/{}", folder.join("/"))
            };
            report.push(format!("{folder}/{{{}}}:", names.join(", ")));
            // One line per importing pair: its first import and how many more there are.
            let mut pairs: std::collections::BTreeMap<(&str, &str), Vec<&str>> = Default::default();
            for i in inside {
                pairs.entry((&i.from, &i.to)).or_default().push(&i.at);
            }
            for ((from, to), at) in pairs {
                let more = match at.len() {
                    1 => String::new(),
                    n => format!(" (+{} more)", n - 1),
                };
                report.push(format!("    {from} -> {to}: {}{more}", at[0]));
            }
        }
    }
    assert!(report.is_empty(), "import circles:\n{}", report.join("\n"));
}

/// Every `fn` of a production source file with its name, first line and length in lines.
fn function_lengths(file: &Path) -> Vec<(String, usize, usize)> {
    let code: Vec<char> = production_code(file).chars().collect();
    let lines = Lines::of(&code);
    let line_of = |k: usize| lines.line_of(k);
    let mut out = Vec::new();
    let mut i = 0;
    while i + 3 < code.len() {
        let is_fn = code[i..i + 3] == ['f', 'n', ' '] && (i == 0 || !is_ident_char(code[i - 1]));
        if !is_fn {
            i += 1;
            continue;
        }
        let name_start = i + 3;
        let mut k = name_start;
        while k < code.len() && is_ident_char(code[k]) {
            k += 1;
        }
        let name: String = code[name_start..k].iter().collect();
        // The body opens at the first `{` outside the signature's brackets; a `;` there
        // means a declaration without a body.
        let mut nesting = 0i32;
        while k < code.len() {
            match code[k] {
                '(' | '[' => nesting += 1,
                ')' | ']' => nesting -= 1,
                '{' | ';' if nesting == 0 => break,
                _ => {}
            }
            k += 1;
        }
        if name.is_empty() || k >= code.len() || code[k] == ';' {
            i = k.max(i + 3);
            continue;
        }
        let open = k;
        let mut depth = 0;
        while k < code.len() {
            match code[k] {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            k += 1;
        }
        out.push((
            name,
            line_of(i),
            line_of(k.min(code.len() - 1)) - line_of(i) + 1,
        ));
        i = open + 1;
    }
    out
}

/// No function outside the tests is longer than 150 lines (signature to closing brace):
/// a long algorithm reads as one function per stage.
#[test]
#[ignore = "13 functions are still over 150 lines (scenario validate 519, effects registry 316, ...)"]
fn no_function_over_150_lines() {
    const MAX_LINES: usize = 150;
    let mut files = Vec::new();
    rust_files(&repo_root().join("src"), &mut files);
    let mut long: Vec<(usize, String)> = files
        .iter()
        .flat_map(|f| {
            function_lengths(f)
                .into_iter()
                .filter(|(_, _, lines)| *lines > MAX_LINES)
                .map(|(name, line, lines)| (lines, format!("{}:{line} `{name}`", relative(f))))
        })
        .collect();
    long.sort_by_key(|(lines, _)| std::cmp::Reverse(*lines));
    let report: Vec<String> = long
        .iter()
        .map(|(n, at)| format!("{n:>5} lines  {at}"))
        .collect();
    assert!(
        report.is_empty(),
        "{} functions over {MAX_LINES} lines:\n{}",
        report.len(),
        report.join("\n")
    );
}

/// A file that its parent declares as `#[cfg(test)] mod NAME;` is test code as a whole.
fn is_test_module(file: &Path) -> bool {
    let (Some(dir), Some(stem)) = (file.parent(), file.file_stem().and_then(|s| s.to_str())) else {
        return false;
    };
    let parent = if stem == "mod" {
        return false;
    } else if dir.join("mod.rs").exists() {
        dir.join("mod.rs")
    } else {
        dir.with_extension("rs")
    };
    let Ok(text) = std::fs::read_to_string(parent) else {
        return false;
    };
    let decl = format!("mod {stem};");
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    lines
        .windows(2)
        .any(|w| w[0] == "#[cfg(test)]" && w[1] == decl)
}
