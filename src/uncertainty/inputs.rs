//! From the unit cube to physical inputs: the inverse distribution function of each
//! [`Distribution`] of a preset's range table, and a member's scenario overrides.

use serde_json::{Map, Value};

use crate::engine::presets::{Distribution, UncertainInput};
use crate::engine::scenario::merge_patch;

/// Standard normal distribution function Φ(x), from the complementary error function
/// (Numerical Recipes' Chebyshev fit `erfcc`, fractional error below 1.2e-7).
pub fn normal_cdf(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let erfc = t * poly.exp();
    if x >= 0.0 {
        1.0 - 0.5 * erfc
    } else {
        0.5 * erfc
    }
}

/// Standard normal quantile Φ⁻¹(p) for p in (0, 1): Acklam's rational approximation
/// (relative error below 1.2e-9).
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    const P_LOW: f64 = 0.02425;
    if p < P_LOW {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - P_LOW {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The value of `d` at probability `u` in (0, 1) (inverse distribution function), inside the
/// distribution's bounds.
pub fn from_unit(d: &Distribution, u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    let x = match *d {
        Distribution::Uniform { low, high } => low + (high - low) * u,
        Distribution::LogUniform { low, high } => (low.ln() + (high.ln() - low.ln()) * u).exp(),
        Distribution::TruncatedNormal {
            mean,
            sd,
            low,
            high,
        } => {
            let (pa, pb) = (
                normal_cdf((low - mean) / sd),
                normal_cdf((high - mean) / sd),
            );
            mean + sd * normal_quantile(pa + (pb - pa) * u)
        }
    };
    let (low, high) = d.bounds();
    x.clamp(low, high)
}

/// Why a range table cannot be sampled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    #[error("input `{name}`: {what}")]
    Invalid { name: String, what: String },
}

/// Check that every distribution is proper (finite, low < high, positive bounds for a
/// log-uniform, sd > 0) and the nominal value lies in the support.
pub fn check_table(inputs: &[UncertainInput]) -> Result<(), InputError> {
    for u in inputs {
        let bad = |what: String| {
            Err(InputError::Invalid {
                name: u.name.into(),
                what,
            })
        };
        let (low, high) = u.distribution.bounds();
        if !(low.is_finite() && high.is_finite() && low < high) {
            return bad(format!(
                "bounds {low}..{high} must be finite with low < high"
            ));
        }
        if let Distribution::LogUniform { .. } = u.distribution
            && low <= 0.0
        {
            return bad(format!("log-uniform needs low > 0, got {low}"));
        }
        if let Distribution::TruncatedNormal { sd, .. } = u.distribution
            && !(sd.is_finite() && sd > 0.0)
        {
            return bad(format!("truncated normal needs sd > 0, got {sd}"));
        }
        if !(low..=high).contains(&u.nominal) {
            return bad(format!("nominal {} outside {low}..={high}", u.nominal));
        }
    }
    Ok(())
}

/// The physical values of a unit-cube point, one per input.
pub fn values(inputs: &[UncertainInput], unit: &[f64]) -> Vec<f64> {
    inputs
        .iter()
        .zip(unit)
        .map(|(i, &u)| from_unit(&i.distribution, u))
        .collect()
}

/// The JSON merge patch that sets each scenario input to its value (inputs without a
/// scenario path are skipped).
pub fn overrides(inputs: &[UncertainInput], values: &[f64]) -> Value {
    let mut root = Value::Object(Map::new());
    for (input, &v) in inputs.iter().zip(values) {
        let Some(path) = input.scenario_path() else {
            continue;
        };
        let patch = path.rsplit('.').fold(Value::from(v), |inner, key| {
            let mut m = Map::new();
            m.insert(key.into(), inner);
            Value::Object(m)
        });
        merge_patch(&mut root, &patch);
    }
    root
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Φ⁻¹(0.975) = 1.959964 (tables); Φ(Φ⁻¹(p)) = p to the accuracy of the erfc fit.
    #[test]
    fn normal_functions_invert_each_other() {
        assert!((normal_quantile(0.975) - 1.959_964).abs() < 1e-6);
        assert!((normal_cdf(1.0) - 0.841_344_746).abs() < 2e-7);
        for p in [1e-6, 0.01, 0.1, 0.3, 0.5, 0.8, 0.99, 1.0 - 1e-6] {
            let back = normal_cdf(normal_quantile(p));
            assert!((back - p).abs() < 2e-7 * p.max(1e-3), "p {p}: {back}");
        }
    }

    /// The mean of a truncated normal N(0.6, 0.075) on [0.45, 0.75] by the midpoint rule in
    /// u equals the closed form μ + σ(φ(α) − φ(β))/(Φ(β) − Φ(α)) = 0.6 (symmetric), and a
    /// skewed one [0.5, 0.75] gives 0.6 + 0.075 (φ(−4/3) − φ(2))/(Φ(2) − Φ(−4/3)).
    #[test]
    fn truncated_normal_has_its_closed_form_mean() {
        let phi = |x: f64| (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
        for (low, high) in [(0.45, 0.75), (0.5, 0.75)] {
            let d = Distribution::TruncatedNormal {
                mean: 0.6,
                sd: 0.075,
                low,
                high,
            };
            let n = 20_000;
            let mean: f64 = (0..n)
                .map(|i| from_unit(&d, (i as f64 + 0.5) / n as f64))
                .sum::<f64>()
                / n as f64;
            let (a, b) = ((low - 0.6) / 0.075, (high - 0.6) / 0.075);
            let exact = 0.6 + 0.075 * (phi(a) - phi(b)) / (normal_cdf(b) - normal_cdf(a));
            assert!((mean - exact).abs() < 1e-5, "{mean} vs {exact}");
        }
    }

    #[test]
    fn log_uniform_median_is_the_geometric_mean() {
        let d = Distribution::LogUniform {
            low: 1e-5,
            high: 1e-3,
        };
        assert!((from_unit(&d, 0.5) / 1e-4 - 1.0).abs() < 1e-12);
        assert_eq!(from_unit(&d, 0.0), 1e-5);
        assert!((from_unit(&d, 1.0) - 1e-3).abs() < 1e-15);
    }
}
