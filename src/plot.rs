//! Hand-written SVG line charts (pure: builds a string, writes nothing).
//!
//! One chart type serves the project's plots: several named series of (x, y) points on linear
//! or logarithmic axes, with gridlines, tick labels, a legend and optional shaded bands.
//! A series may carry its own colour (e.g. from [`ramp_colour`] for a history running from
//! early to late); series with an empty name get no legend entry. [`stack_vertical`] puts
//! several charts in one SVG document (e.g. |H| above arg H).

/// Axis scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    Linear,
    Log10,
}

/// One line of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Dashed line (e.g. a reference curve).
    pub dashed: bool,
    /// Stroke colour (CSS colour); None takes the next palette colour.
    pub colour: Option<String>,
}

impl Series {
    /// A solid line in the next palette colour.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            name: name.into(),
            points,
            dashed: false,
            colour: None,
        }
    }
}

/// Anchors of the colour ramp: viridis at t = 0, 0.25, 0.5, 0.75, 1 (matplotlib's
/// perceptually uniform, colour-blind-safe map; van der Walt & Smith 2015).
const RAMP: [(f64, f64, f64); 5] = [
    (68.0, 1.0, 84.0),
    (59.0, 82.0, 139.0),
    (33.0, 145.0, 140.0),
    (94.0, 201.0, 98.0),
    (253.0, 231.0, 37.0),
];

/// Colour at `t` in [0, 1] of a ramp from early (dark violet) to late (yellow); `t` outside
/// [0, 1] or NaN is clamped (NaN -> 0).
pub fn ramp_colour(t: f64) -> String {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (RAMP.len() - 1) as f64;
    let i = (x.floor() as usize).min(RAMP.len() - 2);
    let f = x - i as f64;
    let (a, b) = (RAMP[i], RAMP[i + 1]);
    let mix = |p: f64, q: f64| (p + f * (q - p)).round() as u8;
    format!(
        "#{:02x}{:02x}{:02x}",
        mix(a.0, b.0),
        mix(a.1, b.1),
        mix(a.2, b.2)
    )
}

/// Several charts stacked top to bottom in one SVG document.
pub fn stack_vertical(charts: &[Chart]) -> String {
    let w = charts.iter().map(|c| c.width).fold(0.0, f64::max);
    let h: f64 = charts.iter().map(|c| c.height).sum();
    let mut s = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">
"#
    );
    let mut y = 0.0;
    for c in charts {
        s.push_str(
            &c.to_svg()
                .replacen("<svg ", &format!(r#"<svg y="{y}" "#), 1),
        );
        y += c.height;
    }
    s.push_str("</svg>\n");
    s
}

/// A shaded horizontal band (e.g. a risk zone) between two y values.
#[derive(Debug, Clone)]
pub struct Band {
    pub y_from: f64,
    pub y_to: f64,
    pub label: String,
    pub colour: &'static str,
}

/// A chart definition.
#[derive(Debug, Clone)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub series: Vec<Series>,
    pub bands: Vec<Band>,
    pub width: f64,
    pub height: f64,
}

/// Colour-blind-safe palette (Okabe–Ito).
const PALETTE: [&str; 8] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000",
];

/// Text sizes in SVG px: every label is at least FONT, so a chart drawn at 3/4 of its width
/// (two side by side on a 1280 px page) still shows 10 px text.
const FONT: f64 = 14.0;
const TITLE_FONT: f64 = 16.0;
const TITLE_LINE: f64 = 21.0;
const TITLE_X: f64 = 16.0;
/// Generous advance of one Helvetica (Arial, Liberation Sans) character: 0.6 em at FONT,
/// 0.65 em bold at TITLE_FONT.
const CHAR_W: f64 = 0.6 * FONT;
const TITLE_CHAR_W: f64 = 0.65 * TITLE_FONT;

/// The title broken at spaces into lines that fit `width_px` (a word longer than a line
/// stays whole).
fn wrap_title(title: &str, width_px: f64) -> Vec<String> {
    let per_line = ((width_px / TITLE_CHAR_W).floor() as usize).max(10);
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in title.split(' ') {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > per_line {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    lines.push(line);
    lines
}

/// Escape text for SVG/XML character data and attribute values (`&`, `<`, `>`).
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn nice_step(range: f64) -> f64 {
    let raw = range / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let r = raw / mag;
    let m = if r < 1.5 {
        1.0
    } else if r < 3.5 {
        2.0
    } else if r < 7.5 {
        5.0
    } else {
        10.0
    };
    m * mag
}

fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e4 || v.abs() < 1e-3 {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}

impl Chart {
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            series: Vec::new(),
            bands: Vec::new(),
            width: 760.0,
            height: 440.0,
        }
    }

    fn tf(scale: Scale, v: f64) -> f64 {
        match scale {
            Scale::Linear => v,
            Scale::Log10 => v.max(1e-300).log10(),
        }
    }

    fn ticks(scale: Scale, lo: f64, hi: f64) -> Vec<f64> {
        match scale {
            Scale::Linear => {
                let step = nice_step(hi - lo);
                let mut t = (lo / step).ceil() * step;
                let mut out = Vec::new();
                while t <= hi + step * 1e-9 && out.len() < 50 {
                    out.push(if t.abs() < step * 1e-9 { 0.0 } else { t });
                    t += step;
                }
                out
            }
            Scale::Log10 => {
                let mut out = Vec::new();
                let (a, b) = (lo.floor() as i32, hi.ceil() as i32);
                for e in a..=b {
                    for m in [1.0, 2.0, 5.0] {
                        let v = m * 10f64.powi(e);
                        let l = v.log10();
                        if l >= lo - 1e-9 && l <= hi + 1e-9 {
                            out.push(v);
                        }
                    }
                }
                out
            }
        }
    }

    /// Render the chart as a standalone SVG document.
    pub fn to_svg(&self) -> String {
        let (w, h) = (self.width, self.height);
        // Right margin fits the longest legend entry.
        let longest = self
            .series
            .iter()
            .map(|s| s.name.chars().count())
            .max()
            .unwrap_or(0);
        let mr = (50.0 + CHAR_W * longest as f64).clamp(170.0, 0.45 * w);
        let title = wrap_title(&self.title, w - 2.0 * TITLE_X);
        let mt = 22.0 + TITLE_LINE * title.len() as f64;
        let (ml, mb) = (78.0, 60.0);
        let pw = w - ml - mr;
        let ph = h - mt - mb;
        let pts: Vec<(f64, f64)> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .filter(|(x, y)| {
                (self.x_scale == Scale::Linear || *x > 0.0)
                    && (self.y_scale == Scale::Linear || *y > 0.0)
            })
            .map(|(x, y)| (Self::tf(self.x_scale, x), Self::tf(self.y_scale, y)))
            .collect();
        let (mut x0, mut x1, mut y0, mut y1) = pts.iter().fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
        );
        for b in &self.bands {
            for y in [b.y_from, b.y_to] {
                if y.is_finite() {
                    let t = Self::tf(self.y_scale, y);
                    y0 = y0.min(t);
                    y1 = y1.max(t);
                }
            }
        }
        if !x0.is_finite() {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        if x1 - x0 < 1e-12 {
            x0 -= 0.5;
            x1 += 0.5;
        }
        if y1 - y0 < 1e-12 {
            y0 -= 0.5;
            y1 += 0.5;
        }
        let pad = 0.05 * (y1 - y0);
        y0 -= pad;
        y1 += pad;
        let sx = |x: f64| ml + (x - x0) / (x1 - x0) * pw;
        let sy = |y: f64| mt + ph - (y - y0) / (y1 - y0) * ph;
        let mut s = format!(
            r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif" font-size="{FONT}">
<rect width="100%" height="100%" fill="white"/>
"##
        );
        for (k, line) in title.iter().enumerate() {
            s.push_str(&format!(
                r##"<text x="{TITLE_X}" y="{:.1}" font-size="{TITLE_FONT}" font-weight="bold" fill="#222">{}</text>
"##,
                22.0 + TITLE_LINE * k as f64,
                esc(line)
            ));
        }
        for b in &self.bands {
            let (ya, yb) = (
                sy(Self::tf(self.y_scale, b.y_from).clamp(y0, y1)),
                sy(Self::tf(self.y_scale, b.y_to).clamp(y0, y1)),
            );
            s.push_str(&format!(
                r#"<rect x="{ml:.1}" y="{:.1}" width="{pw:.1}" height="{:.1}" fill="{}" fill-opacity="0.12"/><text x="{:.1}" y="{:.1}" fill="{}" text-anchor="end">{}</text>
"#,
                ya.min(yb),
                (ya - yb).abs(),
                b.colour,
                ml + pw - 4.0,
                ya.min(yb) + FONT + 2.0,
                b.colour,
                esc(&b.label)
            ));
        }
        for t in Self::ticks(self.x_scale, x0, x1) {
            let x = sx(Self::tf(self.x_scale, t));
            s.push_str(&format!(
                r##"<line x1="{x:.1}" y1="{mt}" x2="{x:.1}" y2="{:.1}" stroke="#e4e4e4"/><text x="{x:.1}" y="{:.1}" text-anchor="middle" fill="#444">{}</text>
"##,
                mt + ph,
                mt + ph + FONT + 4.0,
                fmt_tick(t)
            ));
        }
        for t in Self::ticks(self.y_scale, y0, y1) {
            let y = sy(Self::tf(self.y_scale, t));
            s.push_str(&format!(
                r##"<line x1="{ml}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#e4e4e4"/><text x="{:.1}" y="{:.1}" text-anchor="end" fill="#444">{}</text>
"##,
                ml + pw,
                ml - 6.0,
                y + 4.0,
                fmt_tick(t)
            ));
        }
        s.push_str(&format!(
            r##"<rect x="{ml}" y="{mt}" width="{pw:.1}" height="{ph:.1}" fill="none" stroke="#888"/>
<text x="{:.1}" y="{:.1}" text-anchor="middle" fill="#222">{}</text>
<text transform="translate(18,{:.1}) rotate(-90)" text-anchor="middle" fill="#222">{}</text>
"##,
            ml + pw / 2.0,
            h - 12.0,
            esc(&self.x_label),
            mt + ph / 2.0,
            esc(&self.y_label)
        ));
        let mut legend_row = 0usize;
        for (i, se) in self.series.iter().enumerate() {
            let c: &str = se.colour.as_deref().unwrap_or(PALETTE[i % PALETTE.len()]);
            let mut d = String::new();
            let mut pen_up = true;
            for &(x, y) in &se.points {
                let ok = x.is_finite()
                    && y.is_finite()
                    && (self.x_scale == Scale::Linear || x > 0.0)
                    && (self.y_scale == Scale::Linear || y > 0.0);
                if !ok {
                    pen_up = true;
                    continue;
                }
                let (px, py) = (sx(Self::tf(self.x_scale, x)), sy(Self::tf(self.y_scale, y)));
                d.push_str(&format!(
                    "{}{px:.1},{py:.1} ",
                    if pen_up { "M" } else { "L" }
                ));
                pen_up = false;
            }
            let dash = if se.dashed {
                r#" stroke-dasharray="6,4""#
            } else {
                ""
            };
            s.push_str(&format!(
                r#"<path d="{d}" fill="none" stroke="{c}" stroke-width="2"{dash}/>
"#
            ));
            if se.points.len() <= 40 {
                for &(x, y) in &se.points {
                    if x.is_finite()
                        && y.is_finite()
                        && (self.x_scale == Scale::Linear || x > 0.0)
                        && (self.y_scale == Scale::Linear || y > 0.0)
                    {
                        s.push_str(&format!(
                            r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{c}"/>"#,
                            sx(Self::tf(self.x_scale, x)),
                            sy(Self::tf(self.y_scale, y))
                        ));
                    }
                }
                s.push('\n');
            }
            if se.name.is_empty() {
                continue;
            }
            let ly = mt + 10.0 + (FONT + 6.0) * legend_row as f64;
            legend_row += 1;
            let lx = ml + pw + 14.0;
            s.push_str(&format!(
                r##"<line x1="{lx:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{c}" stroke-width="2"{dash}/><text x="{:.1}" y="{:.1}" fill="#222">{}</text>
"##,
                lx + 22.0,
                lx + 28.0,
                ly + 5.0,
                esc(&se.name)
            ));
        }
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_series_and_escapes_text() {
        let mut c = Chart::new("a < b", "x", "y");
        c.series.push(Series::new(
            "s&1",
            vec![(1.0, 2.0), (2.0, 3.0), (3.0, f64::NAN), (4.0, 1.0)],
        ));
        let svg = c.to_svg();
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("a &lt; b") && svg.contains("s&amp;1"));
        // NaN breaks the line: two move-to commands.
        assert_eq!(svg.matches('M').count() - svg.matches("M ").count(), 2);
    }

    #[test]
    fn long_titles_wrap_inside_the_chart() {
        // A title of 150 characters on a 760 px chart: every line fits the width at the
        // bold advance (0.65 em), and the plot area moves down by one line per extra line.
        let long = "Corrugation growth rate vs curve radius (wear coefficient k = 1.23e-9 \
                    calibrated by calibration 0123abcd on campaign Stockholm 2024, 95 % interval)";
        let lines = wrap_title(long, 760.0 - 2.0 * TITLE_X);
        assert!(lines.len() >= 2, "{lines:?}");
        for l in &lines {
            assert!(
                l.chars().count() as f64 * TITLE_CHAR_W <= 760.0 - 2.0 * TITLE_X,
                "line too long: {l}"
            );
        }
        assert_eq!(lines.join(" "), long, "no word lost");
        let svg = Chart::new(long, "x", "y").to_svg();
        assert_eq!(svg.matches("font-weight=\"bold\"").count(), lines.len());
    }

    #[test]
    fn ramp_runs_from_early_to_late_and_clamps() {
        // Reference: the viridis anchors in RAMP (exact at t = 0, 0.5, 1); clamping outside.
        assert_eq!(ramp_colour(0.0), "#440154", "t = 0 is the first anchor");
        assert_eq!(ramp_colour(0.5), "#21918c", "t = 0.5 is the middle anchor");
        assert_eq!(ramp_colour(1.0), "#fde725", "t = 1 is the last anchor");
        assert_eq!(ramp_colour(-3.0), ramp_colour(0.0), "below 0 clamps");
        assert_eq!(ramp_colour(7.0), ramp_colour(1.0), "above 1 clamps");
        assert_eq!(ramp_colour(f64::NAN), ramp_colour(0.0), "NaN maps to 0");
        // Between anchors the red channel moves monotonically (68 -> 59 -> 33 -> 94 -> 253).
        let red = |t: f64| u8::from_str_radix(&ramp_colour(t)[1..3], 16).unwrap();
        assert!(
            red(0.8) < red(0.9) && red(0.9) < red(1.0),
            "late end brightens"
        );
    }

    #[test]
    fn own_colours_unnamed_series_and_stacking() {
        let mut c = Chart::new("t", "x", "y");
        let mut a = Series::new("", vec![(1.0, 1.0), (2.0, 2.0)]);
        a.colour = Some("#123456".into());
        c.series.push(a);
        c.series
            .push(Series::new("named", vec![(1.0, 2.0), (2.0, 1.0)]));
        let svg = c.to_svg();
        assert!(svg.contains(r##"stroke="#123456""##), "own colour used");
        // One legend line only (the named series): legend lines have x2 = lx + 22.
        assert_eq!(svg.matches(">named</text>").count(), 1);
        let legend_lines = svg.matches(r#"stroke-width="2"/><text"#).count();
        assert_eq!(legend_lines, 1, "unnamed series has no legend entry: {svg}");
        let both = stack_vertical(&[c.clone(), c]);
        assert_eq!(both.matches("<svg").count(), 3, "outer + two charts");
        assert!(
            both.contains(r#"<svg y="440" "#),
            "second chart placed below the first"
        );
    }
}
