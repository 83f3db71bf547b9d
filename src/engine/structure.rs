//! The combined structure stepped in time: the reduced two-rail track (vertical and lateral
//! planes) and any number of flexible wheelsets, all advanced together with one fixed step
//! by exact complex-modal propagation (see [`super::fem::modal`]).
//!
//! Use (growth loop / passage): build [`StructureSystem::new`] once per passage; each time
//! step, compute contact forces from the current motions, call [`StructureSystem::step`]
//! with the forces on the rails (at their moving positions) and on the wheels (forces held
//! constant over the step), then read [`StructureSystem::rail_motion`] and
//! [`StructureSystem::wheel_motion`] for the next contact evaluation. For an implicit
//! contact update, [`StructureSystem::rail_step_flexibility`] and
//! [`StructureSystem::wheel_step_flexibility`] give the displacement at the end of a step
//! per unit force held over it. Axes: x along the track, y lateral, z DOWN; forces act on
//! the body named (a wheel–rail contact force F on the wheel is −F on the rail).
//!
//! Loads and motions are increments about the static equilibrium: the models are linear, so
//! a rail may be given the total wheel load, but a wheelset hangs on a primary suspension
//! whose static preload is not modelled — give it only the dynamic part of its contact
//! forces (total minus static wheel load), or it will sink under the static load.
//! Displacements include the static residual of the truncated track modes (responding to
//! the force held over the last step); velocities are the modal part only.
//! Every call is allocation-free (cost: `corrugation bench structures`).
//!
//! Owns: the stepping of the assembled structure. Must not: compute contact forces.

use std::sync::Arc;

use super::fem::FemError;
use super::fem::modal::{ModalStepper, PointMap};
use crate::engine::track::{
    RailPhase, RailPoint, TrackDirection, TrackError, TrackModel, dir_index, phase_index,
};
use crate::engine::wheelset::{WheelDirection, WheelsetError, WheelsetModel};

/// A force on a rail at position `x_m` (acting on the rail), N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailLoad {
    pub rail: usize,
    pub x_m: f64,
    /// Along +z (down).
    pub vertical_n: f64,
    /// Along +y.
    pub lateral_n: f64,
}

/// A force on a wheel at its contact point (acting on the wheel), N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelLoad {
    pub wheelset: usize,
    pub wheel: usize,
    pub longitudinal_n: f64,
    pub lateral_n: f64,
    pub vertical_n: f64,
}

/// Motion of a rail point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RailMotion {
    pub vertical_m: f64,
    pub lateral_m: f64,
    pub vertical_m_s: f64,
    pub lateral_m_s: f64,
}

/// Motion of a wheel contact point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelMotion {
    pub longitudinal_m: f64,
    pub lateral_m: f64,
    pub vertical_m: f64,
    pub longitudinal_m_s: f64,
    pub lateral_m_s: f64,
    pub vertical_m_s: f64,
}

/// Errors of the combined system.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SystemError {
    #[error("load {field} = {value} is not finite")]
    NonFiniteLoad { field: &'static str, value: f64 },
    #[error("wheelset index {index} out of range (have {n})")]
    WheelsetIndex { index: usize, n: usize },
    #[error(transparent)]
    Track(#[from] TrackError),
    #[error(transparent)]
    Wheelset(#[from] WheelsetError),
    #[error(transparent)]
    Fem(#[from] FemError),
}

struct WheelsetState {
    model: Arc<WheelsetModel>,
    stepper: ModalStepper,
    /// [wheel][direction: long, lat, vert]
    points: [[PointMap; 3]; 2],
}

/// Track plus wheelsets, stepped together. Built once; `step` does not allocate.
pub struct StructureSystem {
    track: Arc<TrackModel>,
    /// Track half models [direction][phase] (see [`crate::engine::track::RailPhase`]).
    rails: [[ModalStepper; 2]; 2],
    wheelsets: Vec<WheelsetState>,
    scratch: [[Vec<(PointMap, f64)>; 2]; 2],
    scratch_w: Vec<(PointMap, f64)>,
}

const DIRS: [TrackDirection; 2] = [TrackDirection::Vertical, TrackDirection::Lateral];
const PHASES: [RailPhase; 2] = [RailPhase::InPhase, RailPhase::AntiPhase];

const WDIRS: [WheelDirection; 3] = [
    WheelDirection::Longitudinal,
    WheelDirection::Lateral,
    WheelDirection::Vertical,
];

impl StructureSystem {
    /// A system at rest with time step `dt_s` (1e-7 to 1e-2 s).
    pub fn new(
        track: Arc<TrackModel>,
        wheelsets: &[Arc<WheelsetModel>],
        dt_s: f64,
    ) -> Result<StructureSystem, SystemError> {
        track.params().time_stepping_check()?;
        let mk = |d, p| ModalStepper::new(track.half(d, p).modal.clone(), dt_s);
        let rails = [
            [
                mk(TrackDirection::Vertical, RailPhase::InPhase)?,
                mk(TrackDirection::Vertical, RailPhase::AntiPhase)?,
            ],
            [
                mk(TrackDirection::Lateral, RailPhase::InPhase)?,
                mk(TrackDirection::Lateral, RailPhase::AntiPhase)?,
            ],
        ];
        let mut ws = Vec::with_capacity(wheelsets.len());
        for w in wheelsets {
            let mut points = [[PointMap::empty(); 3]; 2];
            for (wheel, row) in points.iter_mut().enumerate() {
                for (k, d) in WDIRS.iter().enumerate() {
                    row[k] = w.contact_point(wheel, *d)?;
                }
            }
            ws.push(WheelsetState {
                model: w.clone(),
                stepper: ModalStepper::new(w.modal().clone(), dt_s)?,
                points,
            });
        }
        let sc = || Vec::with_capacity(16);
        Ok(StructureSystem {
            track,
            rails,
            wheelsets: ws,
            scratch: [[sc(), sc()], [sc(), sc()]],
            scratch_w: sc(),
        })
    }

    /// The track model.
    pub fn track(&self) -> &Arc<TrackModel> {
        &self.track
    }

    /// Time step, s.
    pub fn dt_s(&self) -> f64 {
        self.rails[0][0].dt_s()
    }

    /// Time since start, s.
    pub fn time_s(&self) -> f64 {
        self.rails[0][0].time_s()
    }

    /// Number of complex modes stepped in total (a cost measure).
    pub fn n_complex_modes(&self) -> usize {
        self.rails
            .iter()
            .flatten()
            .map(|s| s.model().n_complex_modes())
            .sum::<usize>()
            + self
                .wheelsets
                .iter()
                .map(|w| w.stepper.model().n_complex_modes())
                .sum::<usize>()
    }

    /// Back to rest at t = 0.
    pub fn reset(&mut self) {
        self.rails.iter_mut().flatten().for_each(|s| s.reset());
        for w in &mut self.wheelsets {
            w.stepper.reset();
        }
    }

    /// Advances one step with the loads held constant over it.
    pub fn step(&mut self, rail: &[RailLoad], wheel: &[WheelLoad]) -> Result<(), SystemError> {
        let finite = |field: &'static str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(SystemError::NonFiniteLoad { field, value })
            }
        };
        for l in rail {
            finite("rail.vertical_n", l.vertical_n)?;
            finite("rail.lateral_n", l.lateral_n)?;
        }
        for l in wheel {
            finite("wheel.longitudinal_n", l.longitudinal_n)?;
            finite("wheel.lateral_n", l.lateral_n)?;
            finite("wheel.vertical_n", l.vertical_n)?;
        }
        self.scratch.iter_mut().flatten().for_each(|v| v.clear());
        for l in rail {
            let p = self.track.rail_point(l.rail, l.x_m)?;
            for d in DIRS {
                let f = match d {
                    TrackDirection::Vertical => l.vertical_n,
                    TrackDirection::Lateral => l.lateral_n,
                };
                for ph in PHASES {
                    // the half model of `ph` is driven by (f₀ ± f₁)/2
                    self.scratch[dir_index(d)][phase_index(ph)]
                        .push((*p.map(d, ph), 0.5 * f * p.phase_sign(ph)));
                }
            }
        }
        for l in wheel {
            if l.wheelset >= self.wheelsets.len() {
                return Err(SystemError::WheelsetIndex {
                    index: l.wheelset,
                    n: self.wheelsets.len(),
                });
            }
            if l.wheel > 1 {
                return Err(WheelsetError::WheelIndex { wheel: l.wheel }.into());
            }
        }
        for (steppers, loads) in self.rails.iter_mut().zip(&self.scratch) {
            for (st, l) in steppers.iter_mut().zip(loads) {
                st.step(l);
            }
        }
        for (i, ws) in self.wheelsets.iter_mut().enumerate() {
            self.scratch_w.clear();
            for l in wheel.iter().filter(|l| l.wheelset == i) {
                let f = [l.longitudinal_n, l.lateral_n, l.vertical_n];
                for (k, fk) in f.into_iter().enumerate() {
                    if fk != 0.0 {
                        self.scratch_w.push((ws.points[l.wheel][k], fk));
                    }
                }
            }
            ws.stepper.step(&self.scratch_w);
        }
        Ok(())
    }

    /// Motion of `rail` at `x_m`.
    pub fn rail_motion(&self, rail: usize, x_m: f64) -> Result<RailMotion, SystemError> {
        let p = self.track.rail_point(rail, x_m)?;
        Ok(self.rail_motion_at(&p))
    }

    /// Motion at a prepared rail point.
    pub fn rail_motion_at(&self, p: &RailPoint) -> RailMotion {
        let mut out = [[0.0; 2]; 2]; // [dir][disp, vel]
        for d in DIRS {
            for ph in PHASES {
                let st = &self.rails[dir_index(d)][phase_index(ph)];
                let m = p.map(d, ph);
                let s = p.phase_sign(ph);
                let (u, v) = st.motion(m);
                out[dir_index(d)][0] += s * u;
                out[dir_index(d)][1] += s * v;
            }
        }
        RailMotion {
            vertical_m: out[0][0],
            lateral_m: out[1][0],
            vertical_m_s: out[0][1],
            lateral_m_s: out[1][1],
        }
    }

    /// [`Self::rail_motion_at`] at two points (the two wheels of a wheelset), sharing the
    /// pass over the modal vectors where both lie on one element; bit-identical to two calls.
    pub fn rail_motion_pair_at(&self, p1: &RailPoint, p2: &RailPoint) -> [RailMotion; 2] {
        let mut out = [[[0.0; 2]; 2]; 2]; // [point][dir][disp, vel]
        for d in DIRS {
            for ph in PHASES {
                let st = &self.rails[dir_index(d)][phase_index(ph)];
                let uv = st.motion_pair(p1.map(d, ph), p2.map(d, ph));
                for (q, p) in [p1, p2].into_iter().enumerate() {
                    let s = p.phase_sign(ph);
                    out[q][dir_index(d)][0] += s * uv[q].0;
                    out[q][dir_index(d)][1] += s * uv[q].1;
                }
            }
        }
        out.map(|o| RailMotion {
            vertical_m: o[0][0],
            lateral_m: o[1][0],
            vertical_m_s: o[0][1],
            lateral_m_s: o[1][1],
        })
    }

    /// Moves the contact point of `wheel` on wheelset `ws` to lateral offset `offset_m`
    /// from the wheel centre plane and rolling radius `radius_m` (geometric contact-point
    /// shift); used by later `step` loads and `wheel_motion` reads of that wheel.
    pub fn set_contact_geometry(
        &mut self,
        ws: usize,
        wheel: usize,
        offset_m: f64,
        radius_m: f64,
    ) -> Result<(), SystemError> {
        let n = self.wheelsets.len();
        let w = self
            .wheelsets
            .get_mut(ws)
            .ok_or(SystemError::WheelsetIndex { index: ws, n })?;
        let mut pts = [PointMap::empty(); 3];
        for (k, d) in WDIRS.iter().enumerate() {
            pts[k] = w.model.contact_point_at(wheel, *d, offset_m, radius_m)?;
        }
        w.points[wheel] = pts;
        Ok(())
    }

    /// Motion of the contact point of `wheel` on wheelset `ws`.
    pub fn wheel_motion(&self, ws: usize, wheel: usize) -> Result<WheelMotion, SystemError> {
        let w = self.wheelsets.get(ws).ok_or(SystemError::WheelsetIndex {
            index: ws,
            n: self.wheelsets.len(),
        })?;
        if wheel > 1 {
            return Err(WheelsetError::WheelIndex { wheel }.into());
        }
        let p = &w.points[wheel];
        let s = &w.stepper;
        let (ux, vx) = s.motion(&p[0]);
        let (uy, vy) = s.motion(&p[1]);
        let (uz, vz) = s.motion(&p[2]);
        Ok(WheelMotion {
            longitudinal_m: ux,
            lateral_m: uy,
            vertical_m: uz,
            longitudinal_m_s: vx,
            lateral_m_s: vy,
            vertical_m_s: vz,
        })
    }

    /// Displacement at `resp` after one step from rest under a unit force at `exc` (same
    /// direction), m/N.
    pub fn rail_step_flexibility(
        &self,
        dir: TrackDirection,
        resp: &RailPoint,
        exc: &RailPoint,
    ) -> f64 {
        PHASES
            .iter()
            .map(|&ph| {
                let st = &self.rails[dir_index(dir)][phase_index(ph)];
                0.5 * resp.phase_sign(ph)
                    * exc.phase_sign(ph)
                    * st.step_flexibility(resp.map(dir, ph), exc.map(dir, ph))
            })
            .sum()
    }

    /// Same for wheel contact points of one wheelset, m/N.
    pub fn wheel_step_flexibility(
        &self,
        ws: usize,
        resp: (usize, WheelDirection),
        exc: (usize, WheelDirection),
    ) -> Result<f64, SystemError> {
        let w = self.wheelsets.get(ws).ok_or(SystemError::WheelsetIndex {
            index: ws,
            n: self.wheelsets.len(),
        })?;
        if resp.0 > 1 || exc.0 > 1 {
            return Err(WheelsetError::WheelIndex {
                wheel: resp.0.max(exc.0),
            }
            .into());
        }
        let di = |d: WheelDirection| WDIRS.iter().position(|x| *x == d).unwrap_or(0);
        Ok(w.stepper
            .step_flexibility(&w.points[resp.0][di(resp.1)], &w.points[exc.0][di(exc.1)]))
    }
}
