//! Archard wear per element and the frictional power density (DESIGN.md §3.3).
//!
//! Owns: `Δz = k·p·|ṡ|·Δt/H` element by element (Archard 1953, *J. Appl. Phys.* 24, 981;
//! in the form used for rail wear by Jendel 2002, *Wear* 253, 89–99, eq. 1), with k constant
//! or from a wear map in contact pressure and sliding velocity, and the frictional power
//! density `|p_t · ṡ|` as an alternative wear index. Must not: accumulate along the rail
//! (the growth loop owns positions), do IO, or panic.

use super::{ContactError, check_range};

/// A wear map in sliding velocity and contact pressure, after Jendel 2002 (Fig. 3): four
/// regions — seizure above `seizure_pressure_ratio·H`, otherwise mild below `v_low_m_s`,
/// severe between `v_low_m_s` and `v_high_m_s`, mild above.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WearMap {
    /// Pressure ratio p/H above which wear is seizure-like, (0, 10].
    pub seizure_pressure_ratio: f64,
    /// Sliding velocity bounding the low mild region [m/s], (0, 100).
    pub v_low_m_s: f64,
    /// Sliding velocity bounding the severe region [m/s], > v_low.
    pub v_high_m_s: f64,
    /// k in the seizure region [-].
    pub k_seizure: f64,
    /// k for v < v_low [-].
    pub k_mild_low: f64,
    /// k for v_low ≤ v < v_high [-].
    pub k_severe: f64,
    /// k for v ≥ v_high [-].
    pub k_mild_high: f64,
}

impl WearMap {
    /// Jendel 2002's map for rail steel (Fig. 3, from Olofsson & Telliskivi's pin-on-disc data):
    /// thresholds 0.8H, 0.2 m/s, 0.7 m/s; k in the quoted ranges k1 = 300–400e-4 (seizure),
    /// k2 = 1–10e-4, k3 = 30–40e-4, k4 = 1–10e-4 — here the midpoints of those ranges
    /// ([U]: ranges as usually reproduced from Jendel; not checked against the paper here).
    pub fn jendel_2002() -> WearMap {
        WearMap {
            seizure_pressure_ratio: 0.8,
            v_low_m_s: 0.2,
            v_high_m_s: 0.7,
            k_seizure: 350e-4,
            k_mild_low: 5.5e-4,
            k_severe: 35e-4,
            k_mild_high: 5.5e-4,
        }
    }

    fn validate(&self) -> Result<(), ContactError> {
        check_range(
            "wear_map.seizure_pressure_ratio",
            self.seizure_pressure_ratio,
            1e-6,
            10.0,
        )?;
        check_range("wear_map.v_low_m_s", self.v_low_m_s, 1e-9, 100.0)?;
        check_range(
            "wear_map.v_high_m_s",
            self.v_high_m_s,
            self.v_low_m_s,
            100.0,
        )?;
        for (f, v) in [
            ("wear_map.k_seizure", self.k_seizure),
            ("wear_map.k_mild_low", self.k_mild_low),
            ("wear_map.k_severe", self.k_severe),
            ("wear_map.k_mild_high", self.k_mild_high),
        ] {
            check_range(f, v, 0.0, 1.0)?;
        }
        Ok(())
    }

    /// k at pressure p [Pa], sliding speed v [m/s] and hardness H [Pa].
    pub fn k(&self, p_pa: f64, v_m_s: f64, hardness_pa: f64) -> f64 {
        if p_pa > self.seizure_pressure_ratio * hardness_pa {
            self.k_seizure
        } else if v_m_s < self.v_low_m_s {
            self.k_mild_low
        } else if v_m_s < self.v_high_m_s {
            self.k_severe
        } else {
            self.k_mild_high
        }
    }
}

/// Archard wear coefficient: constant or from a map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WearCoefficient {
    /// Dimensionless k in [0, 1].
    Constant(f64),
    /// From a wear map.
    Map(WearMap),
}

/// Archard's law with a hardness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WearLaw {
    pub coefficient: WearCoefficient,
    /// Hardness H [Pa], [1e8, 1e11]. Rail steel R260: about 260 HB ≈ 2.55 GPa (EN 13674-1
    /// hardness range 260–300 HB; 1 HB ≈ 9.81 MPa).
    pub hardness_pa: f64,
}

impl WearLaw {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), ContactError> {
        check_range("wear.hardness_pa", self.hardness_pa, 1e8, 1e11)?;
        match &self.coefficient {
            WearCoefficient::Constant(k) => check_range("wear.k", *k, 0.0, 1.0),
            WearCoefficient::Map(m) => m.validate(),
        }
    }
}

/// Archard wear depth per element over `duration_s` [m]:
/// `Δz_i = k(p_i, |ṡ_i|)·p_i·|ṡ_i|·Δt/H`; zero where there is no slip. Writes `depth_m`.
pub fn archard_depth(
    pressure_pa: &[f64],
    slip_velocity_m_s: &[[f64; 2]],
    duration_s: f64,
    law: &WearLaw,
    depth_m: &mut [f64],
) -> Result<(), ContactError> {
    law.validate()?;
    check_range("duration_s", duration_s, 0.0, 1e6)?;
    let n = pressure_pa.len();
    for (field, len) in [
        ("slip_velocity_m_s", slip_velocity_m_s.len()),
        ("depth_m", depth_m.len()),
    ] {
        if len != n {
            return Err(ContactError::LengthMismatch {
                field,
                len,
                expected: n,
            });
        }
    }
    for k in 0..n {
        let p = pressure_pa[k];
        let v = slip_velocity_m_s[k][0].hypot(slip_velocity_m_s[k][1]);
        if !p.is_finite() || !v.is_finite() {
            return Err(ContactError::NotFinite {
                field: "pressure_pa / slip_velocity_m_s",
                value: if p.is_finite() { v } else { p },
            });
        }
        let kw = match &law.coefficient {
            WearCoefficient::Constant(k) => *k,
            WearCoefficient::Map(m) => m.k(p, v, law.hardness_pa),
        };
        depth_m[k] = kw * p.max(0.0) * v * duration_s / law.hardness_pa;
    }
    Ok(())
}

/// Frictional power density `|p_t · ṡ|` per element [W/m²], the alternative wear index.
pub fn frictional_power_density(
    traction_pa: &[[f64; 2]],
    slip_velocity_m_s: &[[f64; 2]],
    out_w_per_m2: &mut [f64],
) -> Result<(), ContactError> {
    let n = traction_pa.len();
    for (field, len) in [
        ("slip_velocity_m_s", slip_velocity_m_s.len()),
        ("out_w_per_m2", out_w_per_m2.len()),
    ] {
        if len != n {
            return Err(ContactError::LengthMismatch {
                field,
                len,
                expected: n,
            });
        }
    }
    for k in 0..n {
        let (p, v) = (traction_pa[k], slip_velocity_m_s[k]);
        out_w_per_m2[k] = (p[0] * v[0] + p[1] * v[1]).abs();
    }
    Ok(())
}

/// Worn volume Σ Δz ΔA [m³].
pub fn worn_volume_m3(depth_m: &[f64], element_area_m2: f64) -> f64 {
    depth_m.iter().sum::<f64>() * element_area_m2
}
