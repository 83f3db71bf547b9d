//! Parsers for profile text: SIMPACK/Manchester-benchmark `.prw`/`.prr` and two-column CSV.
//!
//! Owns turning text into raw (lateral, vertical) points in metres; must not read files (the
//! engine is pure: the CLI or a test reads the file and passes its text here).

use super::ProfileError;

/// Points of a profile file, in metres, in file order, with the header flags that matter.
#[derive(Debug, Clone, PartialEq)]
pub struct RawProfile {
    /// (y, z) in metres as written in the file (after the unit factor).
    pub points_m: Vec<(f64, f64)>,
    /// `type`: 0 rail, 1 wheel (SIMPACK header); None for CSV.
    pub kind: Option<u8>,
    /// `mirror.y = 1`: the lateral coordinate is to be negated.
    pub mirror_y: bool,
}

/// Parse a SIMPACK rail-wheel profile (`.prw` wheel or `.prr` rail), as in
/// reference/contact-bank/MBench_*_v3.pr?: `key = value ! comment` header lines,
/// then `point.begin` … `point.end` with "y z [weight]" rows; lines starting with `!` are
/// comments (the S1002 file comments out its first point). `units.len.f` is the number of file
/// length units per metre (1000 for mm).
pub fn parse_simpack(text: &str) -> Result<RawProfile, ProfileError> {
    let mut units_per_m = 1000.0;
    let mut kind = None;
    let mut mirror_y = false;
    let mut in_points = false;
    let mut points = Vec::new();
    for (n, raw_line) in text.lines().enumerate() {
        let line = raw_line.trim();
        if line.is_empty() || line.starts_with('!') {
            continue;
        }
        let body = line.split('!').next().unwrap_or("").trim();
        if body == "point.begin" {
            in_points = true;
            continue;
        }
        if body == "point.end" {
            in_points = false;
            continue;
        }
        if in_points {
            let mut it = body.split_whitespace();
            let (Some(a), Some(b)) = (it.next(), it.next()) else {
                return Err(ProfileError::Parse {
                    line: n + 1,
                    message: "expected `y z` in the point block".into(),
                });
            };
            let y: f64 = parse_num(a, n)?;
            let z: f64 = parse_num(b, n)?;
            points.push((y, z));
            continue;
        }
        if let Some((key, value)) = body.split_once('=') {
            let key = key.trim();
            let value = value.trim().trim_matches('\'');
            match key {
                "units.len.f" => units_per_m = parse_num(value, n)?,
                "type" if kind.is_none() => kind = Some(parse_num(value, n)? as u8),
                "mirror.y" => mirror_y = parse_num(value, n)? != 0.0,
                _ => {}
            }
        }
    }
    if !(units_per_m > 0.0 && units_per_m.is_finite()) {
        return Err(ProfileError::Parse {
            line: 0,
            message: format!("units.len.f = {units_per_m} must be > 0"),
        });
    }
    let points_m = points
        .into_iter()
        .map(|(y, z)| (y / units_per_m, z / units_per_m))
        .collect::<Vec<_>>();
    if points_m.len() < 4 {
        return Err(ProfileError::TooFewPoints {
            found: points_m.len(),
            needed: 4,
        });
    }
    Ok(RawProfile {
        points_m,
        kind,
        mirror_y,
    })
}

/// Parse a plain two-column CSV (comma, semicolon or whitespace separated) of lateral and
/// vertical coordinates in **millimetres**. Lines that do not start with a number (headers)
/// and lines starting with `#` are skipped.
pub fn parse_csv_mm(text: &str) -> Result<RawProfile, ProfileError> {
    let mut points = Vec::new();
    for (n, raw_line) in text.lines().enumerate() {
        let line = raw_line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut it = line
            .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
            .filter(|s| !s.is_empty());
        let (Some(a), Some(b)) = (it.next(), it.next()) else {
            return Err(ProfileError::Parse {
                line: n + 1,
                message: "expected two columns".into(),
            });
        };
        match (a.parse::<f64>(), b.parse::<f64>()) {
            (Ok(y), Ok(z)) => points.push((y * 1e-3, z * 1e-3)),
            _ if points.is_empty() => continue, // header line
            _ => {
                return Err(ProfileError::Parse {
                    line: n + 1,
                    message: format!("not numbers: `{a}`, `{b}`"),
                });
            }
        }
    }
    if points.len() < 4 {
        return Err(ProfileError::TooFewPoints {
            found: points.len(),
            needed: 4,
        });
    }
    Ok(RawProfile {
        points_m: points,
        kind: None,
        mirror_y: false,
    })
}

fn parse_num(s: &str, line: usize) -> Result<f64, ProfileError> {
    let v: f64 = s.trim().parse().map_err(|_| ProfileError::Parse {
        line: line + 1,
        message: format!("`{s}` is not a number"),
    })?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ProfileError::NotFinite)
    }
}
