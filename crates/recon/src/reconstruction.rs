//! The reconstruction run (thesis Sec. 3.3): the reticulum shrinking from the preshaped
//! ellipsoid onto the visual hull until equilibrium, with its info and report structs.

use std::sync::Arc;
use std::time::{Duration, Instant};

use grasp_core::{Ellipsoid, Point3, SurfaceGrid, Unit, Vector3, VisualHull};

use crate::alpha_sequence::AlphaSequence;
use crate::error::ReconError;
use crate::implicit_springs::{ImplicitSprings, SpringIntegration};
use crate::integrator::{Integrator, force_limited_time_step, spring_stable_time_step};
use crate::params::ReconParams;
use crate::reticulum::Reticulum;
use crate::snapshot::Observers;
use crate::surface_quantities::{compute_normals, volume_and_centroid};

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Every `|α| ≤ alpha_tol` and every speed `≤ speed_tol_fraction · v_max`.
    Equilibrium,
    /// [`ReconParams::max_iterations`] steps were taken.
    IterationCap,
    /// [`ReconParams::max_time`] elapsed.
    TimeCap,
}

/// What a run did (results carry an info struct, docs/conventions.md, Conventions).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ReconInfo {
    /// The `n_s` asked for.
    pub requested_points: usize,
    /// The real number of points `n² + 2`.
    pub points: usize,
    /// Integration steps taken (cumulative over runs).
    pub iterations: usize,
    /// Whether the run ended at equilibrium.
    pub converged: bool,
    /// Why it stopped.
    pub reason: StopReason,
    /// Largest point speed at the end (m/s).
    pub residual_speed: f64,
    /// Largest `|α|` at the end.
    pub residual_alpha: f64,
    /// Total boundary crossings (all points, all steps).
    pub crossings: usize,
    /// Points that started inside the hull (only non-zero without
    /// [`ReconParams::reject_initially_inside`]).
    pub initially_inside: usize,
    /// Time step used (s).
    pub dt: f64,
    /// Speed cap `v_max` (m/s).
    pub max_speed: f64,
    /// Wall time of the run (s).
    pub elapsed_s: f64,
    /// Of which inside the hull oracle's `contains_batch` (s).
    pub oracle_s: f64,
    /// Snapshots published.
    pub snapshots: usize,
}

/// The serialisable summary for `report.json` (docs/conventions.md, File contracts).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ReconReport {
    /// Real number of points.
    pub points: usize,
    /// Integration steps.
    pub iterations: usize,
    /// Whether equilibrium was reached.
    pub converged: bool,
    /// Why the run stopped.
    pub reason: StopReason,
    /// Wall time (ms).
    pub time_ms: f64,
}

impl From<&ReconInfo> for ReconReport {
    fn from(i: &ReconInfo) -> Self {
        Self {
            points: i.points,
            iterations: i.iterations,
            converged: i.converged,
            reason: i.reason,
            time_ms: i.elapsed_s * 1e3,
        }
    }
}

/// The elastic reticulum and its state: positions, velocities, α, the inside flags and
/// the step workspace (all owned, allocated once in [`new`](Self::new); steps allocate
/// nothing, but for the scratch of faer's solve under [`SpringIntegration::Implicit`]). Everything is in the frame of the ellipsoid and the hull oracle (normally
/// world), metres.
#[derive(Debug, Clone)]
pub struct Reconstruction {
    params: ReconParams,
    reticulum: Reticulum,
    centroid: Point3,
    integrator: Integrator,
    /// The factored implicit step, under [`SpringIntegration::Implicit`].
    implicit: Option<ImplicitSprings>,
    alpha_law: AlphaSequence,
    positions: Vec<Point3>,
    velocities: Vec<Vector3>,
    alpha: Vec<f64>,
    inside: Vec<bool>,
    inside_now: Vec<bool>,
    normals: Vec<Unit<Vector3>>,
    neighbour_lists: Option<Arc<Vec<Vec<usize>>>>,
    iterations: usize,
    crossings: usize,
    initially_inside: usize,
}

impl Reconstruction {
    /// Builds the reticulum on `ellipsoid` and checks the input against `hull`:
    /// the parameters ([`ReconParams::validate`], the time-step bound), that `centroid` is
    /// finite and inside the hull ([`ReconError::CentroidOutsideHull`], or
    /// [`ReconError::EmptyHull`] if no probe inside the ellipsoid is inside the hull either),
    /// and that the initial points are outside it ([`ReconError::EllipsoidNotWrapping`],
    /// unless [`ReconParams::reject_initially_inside`] is `false`).
    pub fn new<H: VisualHull + ?Sized>(
        ellipsoid: &Ellipsoid,
        centroid: Point3,
        hull: &H,
        params: ReconParams,
    ) -> Result<Self, ReconError> {
        params.validate()?;
        for (name, v) in [
            ("centroid.x", centroid.x),
            ("centroid.y", centroid.y),
            ("centroid.z", centroid.z),
        ] {
            if !v.is_finite() {
                return Err(ReconError::InvalidParameter {
                    name,
                    value: v,
                    expected: "finite",
                });
            }
        }
        let reticulum = Reticulum::new(params.n_points)?;
        let positions = reticulum.initial_positions(ellipsoid);
        let n = positions.len();
        if !hull.contains(&centroid) {
            return Err(empty_or_outside(&positions, ellipsoid, &centroid, hull));
        }
        let mut inside = vec![false; n];
        hull.contains_batch(&positions, &mut inside);
        let initially_inside = inside.iter().filter(|&&b| b).count();
        if initially_inside > 0 {
            if params.reject_initially_inside {
                return Err(ReconError::EllipsoidNotWrapping {
                    inside: initially_inside,
                    total: n,
                });
            }
            tracing::warn!(
                initially_inside,
                total = n,
                "initial ellipsoid does not wrap the object; those points are pushed outward"
            );
        }
        let bound =
            spring_stable_time_step(params.mass, params.stiffness, reticulum.laplacian_bound());
        let max_step = params.max_step_fraction * reticulum.mean_spring_length(&positions);
        let dt = match params.dt {
            Some(dt) if dt > bound => return Err(ReconError::UnstableTimeStep { dt, bound }),
            Some(dt) => dt,
            None => bound.min(force_limited_time_step(
                params.mass,
                params.attraction,
                max_step,
            )),
        };
        let integrator = Integrator {
            dt,
            mass: params.mass,
            stiffness: params.stiffness,
            damping: params.damping,
            attraction: params.attraction,
            max_speed: max_step / dt,
        };
        let implicit = match params.spring_integration {
            SpringIntegration::Implicit => Some(ImplicitSprings::new(&reticulum, &integrator)?),
            _ => None,
        };
        let alpha_law = AlphaSequence {
            epsilon: params.epsilon,
            restitution: params.crossing_restitution,
            floor: params.alpha_tol,
        };
        let alpha = inside.iter().map(|&b| AlphaSequence::initial(b)).collect();
        Ok(Self {
            params,
            centroid,
            integrator,
            implicit,
            alpha_law,
            velocities: vec![Vector3::zeros(); n],
            alpha,
            inside_now: inside.clone(),
            inside,
            normals: vec![Vector3::x_axis(); n],
            neighbour_lists: None,
            positions,
            reticulum,
            iterations: 0,
            crossings: 0,
            initially_inside,
        })
    }

    /// One integration step (Sec. 3.3 dynamics, see [`Integrator`]) followed by one batched
    /// hull test of all points and the α update at every crossing ([`AlphaSequence`]).
    /// Returns the number of crossings in this step.
    pub fn step<H: VisualHull + ?Sized>(&mut self, hull: &H) -> usize {
        let mut oracle = Duration::ZERO;
        self.advance(hull, &mut oracle)
    }

    fn advance<H: VisualHull + ?Sized>(&mut self, hull: &H, oracle: &mut Duration) -> usize {
        match &mut self.implicit {
            Some(implicit) => implicit.step(
                &self.integrator,
                &self.reticulum,
                &self.centroid,
                &self.alpha,
                &mut self.positions,
                &mut self.velocities,
            ),
            None => self.integrator.step(
                &self.reticulum,
                &self.centroid,
                &self.alpha,
                &mut self.positions,
                &mut self.velocities,
            ),
        }
        let t0 = Instant::now();
        hull.contains_batch(&self.positions, &mut self.inside_now);
        *oracle += t0.elapsed();
        let c = self.alpha_law.apply_crossings(
            &mut self.inside,
            &self.inside_now,
            &mut self.alpha,
            &mut self.velocities,
        );
        self.iterations += 1;
        self.crossings += c;
        c
    }

    /// Runs until equilibrium, the iteration cap or the time cap (never hangs), publishing
    /// a snapshot to `observers` every [`ReconParams::snapshot_every`] steps and at the end.
    /// `hull` must be the oracle given to [`new`](Self::new). Non-convergence is reported in
    /// the returned info, not as an error.
    pub fn run<H: VisualHull + ?Sized>(
        &mut self,
        hull: &H,
        mut observers: Observers<'_>,
    ) -> ReconInfo {
        let start = Instant::now();
        let mut oracle = Duration::ZERO;
        let mut snapshots = 0;
        let speed_tol = self.params.speed_tol_fraction * self.integrator.max_speed;
        let first = self.iterations;
        let reason = loop {
            if self.is_at_equilibrium(speed_tol) {
                break StopReason::Equilibrium;
            }
            if self.iterations - first >= self.params.max_iterations {
                break StopReason::IterationCap;
            }
            if self.params.max_time.is_some_and(|t| start.elapsed() >= t) {
                break StopReason::TimeCap;
            }
            self.advance(hull, &mut oracle);
            let k = self.params.snapshot_every;
            if k > 0 && self.iterations % k == 0 && observers.is_active() {
                self.publish(&mut observers);
                snapshots += 1;
            }
        };
        if observers.is_active() {
            self.publish(&mut observers);
            snapshots += 1;
        }
        ReconInfo {
            requested_points: self.reticulum.requested_points(),
            points: self.positions.len(),
            iterations: self.iterations,
            converged: reason == StopReason::Equilibrium,
            reason,
            residual_speed: self.max_speed(),
            residual_alpha: self.max_alpha(),
            crossings: self.crossings,
            initially_inside: self.initially_inside,
            dt: self.integrator.dt,
            max_speed: self.integrator.max_speed,
            elapsed_s: start.elapsed().as_secs_f64(),
            oracle_s: oracle.as_secs_f64(),
            snapshots,
        }
    }

    fn is_at_equilibrium(&self, speed_tol: f64) -> bool {
        let s2 = speed_tol * speed_tol;
        self.alpha.iter().all(|a| a.abs() <= self.params.alpha_tol)
            && self.velocities.iter().all(|v| v.norm_squared() <= s2)
    }

    fn publish(&mut self, observers: &mut Observers<'_>) {
        let grid = Arc::new(self.surface_grid());
        if let Some(cb) = observers.callback.as_mut() {
            cb(&grid, self.iterations);
        }
        if let Some(slot) = observers.slot {
            slot.publish(grid, self.iterations);
        }
    }

    /// Largest point speed (m/s).
    pub fn max_speed(&self) -> f64 {
        self.velocities.iter().map(|v| v.norm()).fold(0.0, f64::max)
    }

    /// Largest `|α|`.
    pub fn max_alpha(&self) -> f64 {
        self.alpha.iter().map(|a| a.abs()).fold(0.0, f64::max)
    }

    /// The topology.
    pub fn reticulum(&self) -> &Reticulum {
        &self.reticulum
    }

    /// The parameters.
    pub fn params(&self) -> &ReconParams {
        &self.params
    }

    /// The integrator (time step, speed cap).
    pub fn integrator(&self) -> &Integrator {
        &self.integrator
    }

    /// Current positions (world, m), indexed as in [`Reticulum`].
    pub fn positions(&self) -> &[Point3] {
        &self.positions
    }

    /// Current velocities (m/s).
    pub fn velocities(&self) -> &[Vector3] {
        &self.velocities
    }

    /// Current α per point.
    pub fn alpha(&self) -> &[f64] {
        &self.alpha
    }

    /// The estimated centroid the force points to (world, m).
    pub fn centroid(&self) -> &Point3 {
        &self.centroid
    }

    /// Steps taken so far.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Current outward unit normals ([`compute_normals`]); recomputed into the owned buffer.
    pub fn normals(&mut self) -> &[Unit<Vector3>] {
        compute_normals(&self.reticulum, &self.positions, &mut self.normals);
        &self.normals
    }

    /// Signed enclosed volume (m³) and volume centroid of the current surface.
    pub fn volume_and_centroid(&self) -> (f64, Option<Point3>) {
        volume_and_centroid(&self.reticulum, &self.positions)
    }

    /// The current surface as a [`SurfaceGrid`] (points, outward normals, spring
    /// neighbours) — what is published as a snapshot.
    pub fn surface_grid(&mut self) -> SurfaceGrid {
        compute_normals(&self.reticulum, &self.positions, &mut self.normals);
        SurfaceGrid {
            points: self.positions.clone(),
            normals: self.normals.clone(),
            neighbours: Arc::clone(
                self.neighbour_lists
                    .get_or_insert_with(|| Arc::new(self.reticulum.neighbour_lists())),
            ),
        }
    }
}

/// Distinguishes an empty hull from a centroid outside a non-empty hull by probing points
/// inside the ellipsoid: its centre and each initial point's segment toward the centroid
/// and toward the centre at 1/4, 1/2 and 3/4 (error path only, allocates).
fn empty_or_outside<H: VisualHull + ?Sized>(
    positions: &[Point3],
    ellipsoid: &Ellipsoid,
    centroid: &Point3,
    hull: &H,
) -> ReconError {
    let mut probes = vec![ellipsoid.center];
    for p in positions {
        for target in [centroid, &ellipsoid.center] {
            for t in [0.25, 0.5, 0.75] {
                probes.push(p + (target - p) * t);
            }
        }
    }
    probes.extend_from_slice(positions);
    let mut inside = vec![false; probes.len()];
    hull.contains_batch(&probes, &mut inside);
    if inside.iter().any(|&b| b) {
        ReconError::CentroidOutsideHull {
            x: centroid.x,
            y: centroid.y,
            z: centroid.z,
        }
    } else {
        ReconError::EmptyHull {
            probes: probes.len() + 1,
        }
    }
}
