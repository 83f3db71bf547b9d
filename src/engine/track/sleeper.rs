//! Flexible sleeper (DESIGN.md §3.4 "sleepers (rigid masses or beams coupling the two rails)";
//! issue 5): a concrete monoblock sleeper as a Rayleigh–Timoshenko (or Euler–Bernoulli) beam
//! of length L with free ends on a Winkler ballast bed, loaded by the two rail pads at the rail
//! seats y = ±l_s, and its dynamic stiffness at the seats for symmetric (both seats pushed
//! alike: heave and the symmetric bending modes) and antisymmetric (opposite: rocking and the
//! antisymmetric modes) loading, Z_s(ω) and Z_a(ω) per rail seat. The 2×2 seat dynamic
//! stiffness is then K = [[Z_s + Z_a, Z_s − Z_a], [Z_s − Z_a, Z_s + Z_a]] / 2 (direct and
//! cross), reciprocal by construction.
//!
//! Model. Beam: EI w'''' (Timoshenko: with shear κGA and rotary inertia ρI) + ρA ẅ +
//! k_f w = load, ends free; EI carries a hysteretic loss factor η (EI(1 + iη)). Ballast: the
//! per-rail-seat dynamic stiffness under the sleeper `below` (ballast spring–damper, or the
//! ballast mass layer of `passage::track_setup::below_sleeper`) spread uniformly over the sleeper length,
//! k_f = 2·below/L per metre (the rigid sleeper then has the per-seat heave stiffness
//! `below`, as the two-layer model; rolland's rotational ballast stiffness L²/12·k,
//! `alex-nehls/rolland` `components.py` `calc_rotational_stiffn` [V], is the same uniform-bed
//! assumption). Finite elements: the interdependent-interpolation Timoshenko element
//! (`fem::beam`, Friedman & Kosmatka 1993) with nodes at both seats and the centre; the
//! ballast enters through the element's consistent translational matrix ∫NᵀN k_f dx.
//!
//! Conditioning of the rigid limit. The displacement is written as u = a·1 + b·(y, θ = 1) +
//! N u_f: the two rigid-body modes of the free beam plus a flexible part with the end
//! displacements removed. The bending stiffness annihilates the rigid modes exactly
//! (Rᵀ K = 0 is used analytically, never formed in floating point), so the flexible part
//! carries every EI term and vanishes as EI → ∞ without cancellation: the rigid limit is
//! Z_s = below − (m/2)ω², Z_a = (L²/(12 l_s²))(below − (m/2)ω²) − ρI L ω²/(2 l_s²)
//! (moment balance of the rocking sleeper, J = mL²/12 + ρI L). Z_a = Z_s — today's two
//! independent half sleepers (`roll::smeared_support`) — holds when L² = 12 l_s² and the
//! section has no rotary inertia (Euler–Bernoulli, `section_depth_m` = 0); for the B70-like
//! sleeper (L = 2.6 m, l_s = 0.7525 m) L²/(12 l_s²) = 0.995.
//!
//! Lateral: a sleeper is a deep beam in its own plane (width ≈ 0.25 m, 1st in-plane bending
//! far above 1 kHz) and stiff axially (EA/l_s ≈ 2.0e9 N/m for the preset, against a 6e7 N/m
//! lateral pad), so laterally it is rigid: symmetric lateral loading slides it on the
//! lateral ballast (the two-layer lateral support of the passage), antisymmetric loading
//! (gauge spreading) meets the axial stiffness EA/l_s
//! [`SleeperModel::axial_seat_stiffness_n_m`].
//!
//! The rail roll of `roll` puts a moment on the seat about the track axis, which is the
//! sleeper's bending slope there; that coupling is neglected (the pad's rotational stiffness
//! k_pad b²/12 ≈ 1.8e5 N·m/rad is small against the sleeper's seat rotation stiffness).
//!
//! Owns: sleeper parameters with their sources, the sleeper FE beam, its seat impedances
//! and free-free / in-situ modes. Must not: know about wheels or the passage, do IO.

use faer::Mat;
use rustfft::num_complex::Complex64;

use crate::engine::fem::beam::{self, BeamSection};
use crate::engine::fem::eigen::generalized_modes;
use crate::engine::fem::{FemError, check_range};

/// Density of prestressed concrete [kg/m³]: 2400–2600 (EN 1991-1-1 Table A.1: reinforced
/// and prestressed concrete 25 kN/m³) [V]. Only the Timoshenko section uses it (area, hence
/// shear area and radius of gyration, from the mass).
const CONCRETE_DENSITY_KG_M3: f64 = 2500.0;
/// Poisson's ratio of uncracked concrete (EN 1992-1-1 §3.1.3: ν = 0.2) [V]; G = E/(2(1+ν)).
const CONCRETE_POISSON: f64 = 0.2;
/// Shear coefficient of a rectangular section, κ = 5/6 (Timoshenko) [V, textbook].
const RECT_SHEAR_COEFFICIENT: f64 = 5.0 / 6.0;
/// Largest element count (the per-frequency solve is banded, O(n)).
const MAX_ELEMENTS: usize = 200;

/// The sleeper beam. Ranges are checked by [`SleeperBeam::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SleeperBeam {
    /// Length L [m]; range 1.5–3.0.
    pub length_m: f64,
    /// Mass of the whole sleeper [kg]; range 40–800 (uniform along the length).
    pub mass_kg: f64,
    /// Bending stiffness EI of the equivalent uniform section [N·m²]; range 1e5–1e20 (large
    /// values approach the rigid sleeper).
    pub bending_stiffness_n_m2: f64,
    /// Depth h of the equivalent rectangular section [m] for the Timoshenko terms (shear
    /// κGA, rotary inertia ρA h²/12); 0 = Euler–Bernoulli. Range 0 or 0.05–0.4.
    pub section_depth_m: f64,
    /// Hysteretic loss factor η of the sleeper's bending stiffness; range 0–0.3.
    pub loss_factor: f64,
    /// Distance l_s from the sleeper centre to each rail seat [m]; range 0.3–1.2, and the seat
    /// must lie inside the sleeper (l_s < L/2).
    pub rail_seat_half_distance_m: f64,
    /// Number of beam elements over the length; range 4–200.
    pub elements: usize,
}

impl SleeperBeam {
    /// A B70-like concrete monoblock sleeper (the common German/European type; the Stockholm
    /// sleeper is not documented, presets.md §4 [U]) with the given total mass (the
    /// scenario's 2 × half-sleeper mass, so the rigid limit is today's track):
    /// - L = 2.60 m: B70 length (RailOne B70, cited by `CyprienHoelzl/railFE`
    ///   `TrackModelAssembly.py`, published-tables.md §2.7) [U: the length is not in the
    ///   cited file; 2.6 m is the B70 catalogue value as recalled].
    /// - EI = 5.0 MN·m² [C]: an equivalent uniform section between the rail-seat section
    ///   (depth ≈ 0.21 m, mean width ≈ 0.24 m: I ≈ 1.9e-4 m⁴) and the thinner centre (depth
    ///   ≈ 0.175 m: I ≈ 1.0e-4 m⁴) [U dimensions], at E = 38 GPa (EN 1992-1-1 Table 3.1:
    ///   E_cm = 37 GPa for C50/60, 39 GPa for C60/75) [V]. With the 260 kg of the preset this
    ///   gives a free-free first bending mode of 115 Hz (Timoshenko; 2nd 307 Hz) — free-free tests of
    ///   prestressed monoblock sleepers put it at ≈ 100–200 Hz (Remennikov & Kaewunruen,
    ///   ASEC 2005, ro.uow.edu.au/engpapers/284; Kaewunruen & Remennikov, Exp. Mech. 2006)
    ///   [U: range as recalled, the papers' tables were not available here].
    /// - h = 0.20 m equivalent depth [U] (Timoshenko shear and rotary inertia).
    /// - η = 0.02 [U]: modal damping of concrete sleepers of ≈ 1 % (ζ = η/2).
    /// - l_s = 0.7525 m [C]: half of the standard gauge 1435 mm plus one BV50 head width
    ///   (≈ 70 mm, presets.md §3 [U]); the FE track uses 0.75 m.
    /// - 24 elements: the first free-free mode within 0.01 % and the third (576 Hz) within
    ///   0.12 % of the 96-element values.
    pub fn b70_like(mass_kg: f64) -> SleeperBeam {
        SleeperBeam {
            length_m: 2.6,
            mass_kg,
            bending_stiffness_n_m2: 5.0e6,
            section_depth_m: 0.20,
            loss_factor: 0.02,
            rail_seat_half_distance_m: 0.7525,
            elements: 24,
        }
    }

    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<(), FemError> {
        check_range("sleeper_length_m", self.length_m, 1.5, 3.0)?;
        check_range("sleeper_mass_kg", self.mass_kg, 40.0, 800.0)?;
        check_range(
            "sleeper_bending_stiffness_n_m2",
            self.bending_stiffness_n_m2,
            1e5,
            1e20,
        )?;
        if self.section_depth_m != 0.0 {
            check_range("sleeper_section_depth_m", self.section_depth_m, 0.05, 0.4)?;
        }
        check_range("sleeper_loss_factor", self.loss_factor, 0.0, 0.3)?;
        check_range(
            "rail_seat_half_distance_m",
            self.rail_seat_half_distance_m,
            0.3,
            (0.5 * self.length_m - 0.05).min(1.2),
        )?;
        check_range(
            "sleeper_elements",
            self.elements as f64,
            4.0,
            MAX_ELEMENTS as f64,
        )?;
        Ok(())
    }

    /// Mass per length ρA [kg/m].
    pub fn mass_per_m(&self) -> f64 {
        self.mass_kg / self.length_m
    }

    /// Rotary inertia per length ρI [kg·m] (0 for Euler–Bernoulli).
    pub fn rotary_inertia_kg_m(&self) -> f64 {
        self.mass_per_m() * self.section_depth_m * self.section_depth_m / 12.0
    }

    /// The beam section the element matrices use. Euler–Bernoulli: a nominal unit second
    /// moment carrying E = EI (only their product and ρA enter). Timoshenko: the rectangle
    /// of depth h and area A = m/(ρ_c L), E = EI/I, G = E/(2(1 + ν)), κ = 5/6.
    fn section(&self) -> BeamSection {
        let area = self.mass_kg / (CONCRETE_DENSITY_KG_M3 * self.length_m);
        if self.section_depth_m == 0.0 {
            BeamSection {
                youngs_pa: self.bending_stiffness_n_m2,
                shear_pa: 1.0,
                density_kg_m3: self.mass_per_m(),
                area_m2: 1.0,
                inertia_m4: 1.0,
                shear_coefficient: f64::INFINITY,
                rotary_inertia: false,
            }
        } else {
            let inertia = area * self.section_depth_m * self.section_depth_m / 12.0;
            let youngs = self.bending_stiffness_n_m2 / inertia;
            BeamSection {
                youngs_pa: youngs,
                shear_pa: youngs / (2.0 * (1.0 + CONCRETE_POISSON)),
                density_kg_m3: CONCRETE_DENSITY_KG_M3,
                area_m2: area,
                inertia_m4: inertia,
                shear_coefficient: RECT_SHEAR_COEFFICIENT,
                rotary_inertia: true,
            }
        }
    }
}

/// Seat dynamic stiffnesses of the sleeper on its ballast, per rail seat [N/m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeatImpedance {
    /// Both seats loaded alike: force per seat / seat displacement.
    pub symmetric: Complex64,
    /// Seats loaded in opposition.
    pub antisymmetric: Complex64,
}

impl SeatImpedance {
    /// The 2×2 seat dynamic stiffness [[direct, cross], [cross, direct]].
    pub fn matrix(&self) -> [[Complex64; 2]; 2] {
        let d = 0.5 * (self.symmetric + self.antisymmetric);
        let c = 0.5 * (self.symmetric - self.antisymmetric);
        [[d, c], [c, d]]
    }
}

/// The sleeper FE model, built once (plan once, solve many): element matrices and the mesh.
#[derive(Debug, Clone)]
pub struct SleeperModel {
    beam: SleeperBeam,
    /// Node positions y from the sleeper centre [m].
    y_m: Vec<f64>,
    /// Node of the seat at +l_s and at −l_s.
    seat_plus: usize,
    seat_minus: usize,
    /// Per element: stiffness, unit-foundation matrix ∫NᵀN dx, mass.
    elements: Vec<ElementMatrices>,
}

/// One element's stiffness, unit-foundation matrix and mass.
type ElementMatrices = ([[f64; 4]; 4], [[f64; 4]; 4], [[f64; 4]; 4]);

/// Half bandwidth of the assembled beam matrices (two nodes × two DOFs per element).
const BAND: usize = 3;

impl SleeperModel {
    /// Validates the beam and builds the mesh: nodes at both ends, both seats and the centre,
    /// the elements spread over the four segments in proportion to their lengths.
    pub fn new(beam: &SleeperBeam) -> Result<SleeperModel, FemError> {
        beam.validate()?;
        let half = 0.5 * beam.length_m;
        let ls = beam.rail_seat_half_distance_m;
        let n_total = beam.elements as f64;
        let n_end = ((n_total * (half - ls) / beam.length_m).round() as usize).max(1);
        let n_in = ((n_total * ls / beam.length_m).round() as usize).max(1);
        let mut y_m = Vec::new();
        let segments = [
            (-half, -ls, n_end),
            (-ls, 0.0, n_in),
            (0.0, ls, n_in),
            (ls, half, n_end),
        ];
        y_m.push(-half);
        for (a, b, n) in segments {
            for i in 1..=n {
                y_m.push(a + (b - a) * i as f64 / n as f64);
            }
        }
        let seat_minus = n_end;
        let seat_plus = n_end + 2 * n_in;
        let s = beam.section();
        let rho_i = beam.rotary_inertia_kg_m();
        let elements = y_m
            .windows(2)
            .map(|w| {
                let l = w[1] - w[0];
                let phi = s.phi(l);
                let k = beam::timoshenko_stiffness(&s, l);
                let kf = beam::timoshenko_translational(phi, l, 1.0);
                let mut m = beam::timoshenko_translational(phi, l, beam.mass_per_m());
                if rho_i > 0.0 {
                    let r = beam::timoshenko_rotary(phi, l, rho_i);
                    for (mi, ri) in m.iter_mut().zip(r.iter()) {
                        for (a, b) in mi.iter_mut().zip(ri.iter()) {
                            *a += b;
                        }
                    }
                }
                (k, kf, m)
            })
            .collect();
        Ok(SleeperModel {
            beam: *beam,
            y_m,
            seat_plus,
            seat_minus,
            elements,
        })
    }

    /// The beam the model was built from.
    pub fn beam(&self) -> &SleeperBeam {
        &self.beam
    }

    /// Axial stiffness between a rail seat and the sleeper centre, EA/l_s [N/m] (the lateral
    /// antisymmetric seat stiffness of the in-plane rigid sleeper), at E = EI/I of the
    /// Timoshenko section, or E = 38 GPa with A = m/(ρ_c L) for Euler–Bernoulli input.
    pub fn axial_seat_stiffness_n_m(&self) -> f64 {
        let b = &self.beam;
        let area = b.mass_kg / (CONCRETE_DENSITY_KG_M3 * b.length_m);
        let youngs = if b.section_depth_m > 0.0 {
            b.bending_stiffness_n_m2 / (area * b.section_depth_m * b.section_depth_m / 12.0)
        } else {
            38e9
        };
        youngs * area / b.rail_seat_half_distance_m
    }

    fn n_dof(&self) -> usize {
        2 * self.y_m.len()
    }

    /// Dense real matrices (stiffness, unit foundation, mass) of the free beam, for the modes.
    fn dense(&self) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let n = self.n_dof();
        let mut k = Mat::<f64>::zeros(n, n);
        let mut kf = Mat::<f64>::zeros(n, n);
        let mut m = Mat::<f64>::zeros(n, n);
        for (e, (ke, kfe, me)) in self.elements.iter().enumerate() {
            for i in 0..4 {
                for j in 0..4 {
                    let (r, c) = (2 * e + i, 2 * e + j);
                    k[(r, c)] += ke[i][j];
                    kf[(r, c)] += kfe[i][j];
                    m[(r, c)] += me[i][j];
                }
            }
        }
        (k, kf, m)
    }

    /// Free-free bending frequencies [Hz], ascending, the two rigid-body modes (0 Hz)
    /// excluded.
    pub fn free_free_modes_hz(&self) -> Result<Vec<f64>, FemError> {
        let (k, _, m) = self.dense();
        let modes = generalized_modes(&k, &m)?;
        Ok(modes
            .omega_rad_s
            .iter()
            .skip(2)
            .map(|w| w / std::f64::consts::TAU)
            .collect())
    }

    /// Undamped modes of the sleeper on a ballast bed of stiffness `ballast_n_m` per rail
    /// seat (no rails) [Hz], ascending: heave, rocking, then the bending modes.
    pub fn in_situ_modes_hz(&self, ballast_n_m: f64) -> Result<Vec<f64>, FemError> {
        let (k, kf, m) = self.dense();
        let kf_per_m = 2.0 * ballast_n_m / self.beam.length_m;
        let n = self.n_dof();
        let kt = Mat::<f64>::from_fn(n, n, |i, j| k[(i, j)] + kf_per_m * kf[(i, j)]);
        let modes = generalized_modes(&kt, &m)?;
        Ok(modes
            .omega_rad_s
            .iter()
            .map(|w| w / std::f64::consts::TAU)
            .collect())
    }

    /// Seat dynamic stiffnesses at ω [rad/s] on the ballast `below` [N/m per rail seat,
    /// complex] (module doc): unit forces at both seats, alike and opposed. A singular system
    /// (exactly at an undamped resonance) is an error naming the frequency.
    pub fn seat_impedances(&self, omega: f64, below: Complex64) -> Result<SeatImpedance, FemError> {
        let w = self.seat_displacements(omega, below, &[(1.0, 1.0), (1.0, -1.0)])?;
        Ok(SeatImpedance {
            symmetric: 1.0 / w[0].0,
            antisymmetric: 1.0 / w[1].0,
        })
    }

    /// The 2×2 seat receptance [m/N] at ω: entry (i, j) is the displacement of seat i under a
    /// unit force on seat j alone (seat 0 at +l_s, seat 1 at −l_s). Reciprocity makes it
    /// symmetric; it is the inverse of [`SeatImpedance::matrix`].
    pub fn seat_receptance_matrix(
        &self,
        omega: f64,
        below: Complex64,
    ) -> Result<[[Complex64; 2]; 2], FemError> {
        let w = self.seat_displacements(omega, below, &[(1.0, 0.0), (0.0, 1.0)])?;
        Ok([[w[0].0, w[1].0], [w[0].1, w[1].1]])
    }

    /// Seat displacements (at +l_s, at −l_s) for each load case (force at +l_s, at −l_s).
    fn seat_displacements(
        &self,
        omega: f64,
        below: Complex64,
        loads: &[(f64, f64)],
    ) -> Result<Vec<(Complex64, Complex64)>, FemError> {
        let n = self.n_dof();
        let nn = self.y_m.len();
        // Flexible DOFs: all but the end displacements (full DOFs 0 and 2(nn − 1)).
        let last_w = 2 * (nn - 1);
        let fidx = |j: usize| -> Option<usize> {
            if j == 0 || j == last_w {
                None
            } else if j < last_w {
                Some(j - 1)
            } else {
                Some(j - 2)
            }
        };
        let nf = n - 2;
        let kf_per_m = 2.0 * below / self.beam.length_m;
        let w2 = omega * omega;
        let bend = Complex64::new(1.0, self.beam.loss_factor);
        // Rigid modes at the full DOFs: r1 = (w 1, θ 0), r2 = (w y, θ 1).
        let r = |mode: usize, j: usize| -> f64 {
            let node = j / 2;
            match (mode, j % 2) {
                (0, 0) => 1.0,
                (0, _) => 0.0,
                (_, 0) => self.y_m[node],
                _ => 1.0,
            }
        };
        let mut b = vec![Complex64::new(0.0, 0.0); nf * nf];
        let mut a_rf = [
            vec![Complex64::new(0.0, 0.0); nf],
            vec![Complex64::new(0.0, 0.0); nf],
        ];
        let mut a_rr = [[Complex64::new(0.0, 0.0); 2]; 2];
        for (e, (ke, kfe, me)) in self.elements.iter().enumerate() {
            for i in 0..4 {
                let gi = 2 * e + i;
                for j in 0..4 {
                    let gj = 2 * e + j;
                    // The foundation and inertia part (the bending part annihilates the
                    // rigid modes; it enters only the flexible block).
                    let soft = kf_per_m * kfe[i][j] - w2 * me[i][j];
                    for mode in 0..2 {
                        let ri = r(mode, gi);
                        if ri != 0.0 {
                            if let Some(fj) = fidx(gj) {
                                a_rf[mode][fj] += soft * ri;
                            }
                            for (mode_j, a) in a_rr[mode].iter_mut().enumerate() {
                                *a += soft * ri * r(mode_j, gj);
                            }
                        }
                    }
                    if let (Some(fi), Some(fj)) = (fidx(gi), fidx(gj)) {
                        b[fi * nf + fj] += bend * ke[i][j] + soft;
                    }
                }
            }
        }
        // Loads at the seats; right-hand sides: the two columns A_fr, then the load cases.
        let sp = 2 * self.seat_plus;
        let sm = 2 * self.seat_minus;
        let (Some(fp), Some(fm)) = (fidx(sp), fidx(sm)) else {
            return Err(FemError::DofOutOfRange { index: sp, n });
        };
        let mut rhs = vec![a_rf[0].clone(), a_rf[1].clone()];
        for &(f_plus, f_minus) in loads {
            let mut v = vec![Complex64::new(0.0, 0.0); nf];
            v[fp] += f_plus;
            v[fm] += f_minus;
            rhs.push(v);
        }
        solve_banded(&mut b, nf, BAND, &mut rhs, omega)?;
        let ys = self.y_m[self.seat_plus];
        let ym = self.y_m[self.seat_minus];
        // Schur complement on the rigid coordinates: S = A_rr − A_rf B⁻¹ A_fr.
        let mut s = a_rr;
        for (p, row) in s.iter_mut().enumerate() {
            for (q, v) in row.iter_mut().enumerate() {
                let dot: Complex64 = (0..nf).map(|k| a_rf[p][k] * rhs[q][k]).sum();
                *v -= dot;
            }
        }
        let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
        if !det.is_finite() || det.norm() == 0.0 {
            return Err(FemError::SingularDynamicStiffness {
                freq_hz: omega / std::f64::consts::TAU,
                row: 0,
                pivot: det.norm(),
            });
        }
        let mut out = Vec::with_capacity(loads.len());
        for (case, &(f_plus, f_minus)) in loads.iter().enumerate() {
            let x_load = &rhs[2 + case];
            // Generalised rigid loads Rᵀ f, less the flexible part's reaction.
            let mut rr = [
                Complex64::new(f_plus + f_minus, 0.0),
                Complex64::new(f_plus * ys + f_minus * ym, 0.0),
            ];
            for (p, v) in rr.iter_mut().enumerate() {
                let dot: Complex64 = (0..nf).map(|k| a_rf[p][k] * x_load[k]).sum();
                *v -= dot;
            }
            let qa = (rr[0] * s[1][1] - s[0][1] * rr[1]) / det;
            let qb = (s[0][0] * rr[1] - s[1][0] * rr[0]) / det;
            let at = |f: usize, y: f64| qa + qb * y + x_load[f] - rhs[0][f] * qa - rhs[1][f] * qb;
            out.push((at(fp, ys), at(fm, ym)));
        }
        Ok(out)
    }
}

/// The rigid-sleeper seat impedances (module doc): Z_s = below − (m/2)ω²,
/// Z_a = (L²/(12 l_s²))(below − (m/2)ω²) − ρI L ω²/(2 l_s²).
pub fn rigid_seat_impedances(beam: &SleeperBeam, omega: f64, below: Complex64) -> SeatImpedance {
    let w2 = omega * omega;
    let heave = below - 0.5 * beam.mass_kg * w2;
    let ls2 = beam.rail_seat_half_distance_m * beam.rail_seat_half_distance_m;
    let l2 = beam.length_m * beam.length_m;
    SeatImpedance {
        symmetric: heave,
        antisymmetric: heave * (l2 / (12.0 * ls2))
            - beam.rotary_inertia_kg_m() * beam.length_m * w2 / (2.0 * ls2),
    }
}

/// The smeared support per length [N/m per m] of a rail on pads `pad` [N/m] resting on a
/// seat of dynamic stiffness `seat` [N/m] (pad and seat in series), sleepers every
/// `spacing_m`. With `seat` = below − m_half ω² this is `roll::smeared_support`.
pub fn smeared_support_on_seat(pad: Complex64, seat: Complex64, spacing_m: f64) -> Complex64 {
    pad * seat / ((pad + seat) * spacing_m)
}

/// Solves the complex banded system a x = rhs_k for every right-hand side in place, a
/// stored dense row-major (n × n) with nonzeros within `p` of the diagonal: Gaussian
/// elimination with partial pivoting among the `p` rows below (the upper band grows to 2p).
fn solve_banded(
    a: &mut [Complex64],
    n: usize,
    p: usize,
    rhs: &mut [Vec<Complex64>],
    omega: f64,
) -> Result<(), FemError> {
    let scale = a.iter().map(|v| v.norm()).fold(0.0_f64, f64::max);
    for c in 0..n {
        let last_row = (c + p).min(n - 1);
        let last_col = (c + 2 * p).min(n - 1);
        let mut piv = c;
        for r in c + 1..=last_row {
            if a[r * n + c].norm() > a[piv * n + c].norm() {
                piv = r;
            }
        }
        let pv = a[piv * n + c].norm();
        if pv.is_nan() || pv <= 1e-14 * scale || !pv.is_finite() {
            return Err(FemError::SingularDynamicStiffness {
                freq_hz: omega / std::f64::consts::TAU,
                row: c,
                pivot: pv,
            });
        }
        if piv != c {
            for j in c..=last_col {
                a.swap(piv * n + j, c * n + j);
            }
            for x in rhs.iter_mut() {
                x.swap(piv, c);
            }
        }
        let d = a[c * n + c];
        for r in c + 1..=last_row {
            let f = a[r * n + c] / d;
            if f == Complex64::new(0.0, 0.0) {
                continue;
            }
            for j in c..=last_col {
                let v = a[c * n + j];
                a[r * n + j] -= f * v;
            }
            for x in rhs.iter_mut() {
                let v = x[c];
                x[r] -= f * v;
            }
        }
    }
    for x in rhs.iter_mut() {
        for i in (0..n).rev() {
            let last_col = (i + 2 * p).min(n - 1);
            let mut s = x[i];
            for j in i + 1..=last_col {
                s -= a[i * n + j] * x[j];
            }
            x[i] = s / a[i * n + i];
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eb(ei: f64) -> SleeperBeam {
        SleeperBeam {
            section_depth_m: 0.0,
            bending_stiffness_n_m2: ei,
            ..SleeperBeam::b70_like(260.0)
        }
    }

    /// Banded solver against a direct check of the residual (random-ish complex band).
    #[test]
    fn banded_solver_residual() {
        let n = 12;
        let mut a = vec![Complex64::new(0.0, 0.0); n * n];
        for i in 0..n {
            for j in i.saturating_sub(BAND)..(i + BAND + 1).min(n) {
                let v = ((i * 7 + j * 3) % 11) as f64 - 5.0;
                a[i * n + j] = Complex64::new(v, 0.1 * (i as f64 - j as f64));
            }
        }
        let a0 = a.clone();
        let b: Vec<Complex64> = (0..n).map(|i| Complex64::new(i as f64, 1.0)).collect();
        let mut rhs = vec![b.clone()];
        solve_banded(&mut a, n, BAND, &mut rhs, 1.0).unwrap();
        for i in 0..n {
            let r: Complex64 = (0..n).map(|j| a0[i * n + j] * rhs[0][j]).sum();
            assert!(
                (r - b[i]).norm() < 1e-10,
                "row {i}: residual {}",
                (r - b[i]).norm()
            );
        }
    }

    /// Static limit, Euler–Bernoulli beam: the symmetric seat stiffness at ω → 0 is below the
    /// rigid heave value (the beam bends) and tends to it as EI grows (reference: the rigid
    /// formula, module doc; tolerance 1e-9 relative at EI = 1e16).
    #[test]
    fn static_symmetric_stiffness_tends_to_rigid() {
        let below = Complex64::new(5e7, 0.0);
        let soft = SleeperModel::new(&eb(5e6))
            .unwrap()
            .seat_impedances(1e-3, below)
            .unwrap();
        let stiff = SleeperModel::new(&eb(1e16))
            .unwrap()
            .seat_impedances(1e-3, below)
            .unwrap();
        let rigid = rigid_seat_impedances(&eb(1e16), 1e-3, below);
        assert!(soft.symmetric.re < rigid.symmetric.re);
        let rel = (stiff.symmetric - rigid.symmetric).norm() / rigid.symmetric.norm();
        assert!(
            rel < 1e-9,
            "rigid limit of Z_s: relative difference {rel:e} (tol 1e-9)"
        );
    }
}
