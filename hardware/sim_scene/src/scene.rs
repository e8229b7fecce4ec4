//! Who holds the cloth, and where its particles are.

use nalgebra::Point3;
use seeded_rng::SplitMix64;

use crate::drape::hang;
use crate::error::SceneError;
use crate::grid::RestGrid;
use crate::pile::{lay_pile, pile_seed, THICKNESS_M};
use crate::settings::SceneSettings;

/// One gripper as the scene sees it: its TCP (the point between the fingertips) in
/// the world, and whether it is closed on something (the arm state's
/// `gripper_grasped` flag).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gripper {
    pub tcp_world: Point3<f64>,
    pub closed: bool,
}

/// Who holds the cloth. Arrays in this crate are indexed [left, right]: 0 = left,
/// 1 = right.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClothHold {
    OnTable,
    Left,
    Right,
    Both,
}

/// Fabric colours a cloth is drawn in, picked by the scene seed: distinct from the
/// table's light tone, as the competition's towels are.
const FABRIC: [[u8; 3]; 6] = [[40, 90, 170], [175, 45, 50], [55, 140, 80], [205, 150, 35], [115, 65, 150], [30, 130, 140]];

/// The simulated cell's cloth; see the crate documentation for the models.
#[derive(Clone, Debug)]
pub struct ClothScene {
    settings: SceneSettings,
    seed: u64,
    pub(crate) grid: RestGrid,
    pub(crate) points: Vec<Point3<f64>>,
    /// Particle each gripper holds, [left, right].
    held: [Option<usize>; 2],
    /// The gripper the cloth hangs from: the one that took hold first.
    hanger: Option<usize>,
    was_closed: [bool; 2],
    pile: u64,
    drops: u64,
    pub(crate) fabric: [u8; 3],
}

impl ClothScene {
    /// The cloth lies on the table as pile 0 of `seed`.
    pub fn new(settings: SceneSettings, seed: u64) -> Result<ClothScene, SceneError> {
        settings.validate()?;
        let grid = RestGrid::new(settings.cloth_size_m, settings.particles);
        let fabric = FABRIC[(SplitMix64::new(seed).next_u64() % FABRIC.len() as u64) as usize];
        let points = vec![Point3::origin(); grid.len()];
        let mut scene = ClothScene {
            settings,
            seed,
            grid,
            points,
            held: [None; 2],
            hanger: None,
            was_closed: [false; 2],
            pile: 0,
            drops: 0,
            fabric,
        };
        scene.reset(0);
        Ok(scene)
    }

    /// Both grippers, [left, right], once per frame. A gripper that turns closed
    /// (open at the previous update, or this is the first) within `grasp_radius_m`
    /// of a particle takes hold of the nearest one; a gripper that opens lets go.
    /// The cloth hangs from the gripper that took hold first, and from the other
    /// one once the first lets go. When no gripper holds it any more it falls back
    /// onto the table as a new pile.
    pub fn update(&mut self, grippers: [Gripper; 2]) {
        let was_held = self.hanger.is_some();
        // Follow the holder first: a gripper closing this frame closes on the cloth
        // as it is now, not as it was a frame ago.
        self.drape(&grippers);
        for (side, g) in grippers.iter().enumerate() {
            if g.closed && !self.was_closed[side] && self.held[side].is_none() {
                self.held[side] = self.nearest_within(g.tcp_world, self.settings.grasp_radius_m);
                if self.held[side].is_some() && self.hanger.is_none() {
                    self.hanger = Some(side);
                }
            }
            if !g.closed {
                self.held[side] = None;
            }
            self.was_closed[side] = g.closed;
        }
        if let Some(h) = self.hanger {
            if self.held[h].is_none() {
                self.hanger = self.held[1 - h].map(|_| 1 - h);
            }
        }
        if was_held && self.hanger.is_none() {
            self.drops += 1;
            lay_pile(&self.grid, &self.settings, pile_seed(self.seed, self.pile, self.drops), &mut self.points);
        } else {
            self.drape(&grippers);
        }
    }

    pub fn hold(&self) -> ClothHold {
        match self.held {
            [None, None] => ClothHold::OnTable,
            [Some(_), None] => ClothHold::Left,
            [None, Some(_)] => ClothHold::Right,
            [Some(_), Some(_)] => ClothHold::Both,
        }
    }

    /// The particle each gripper holds, [left, right].
    pub fn held_particles(&self) -> [Option<usize>; 2] {
        self.held
    }

    /// World positions of all particles (index: see [`ClothScene::rest_uv`]).
    pub fn points(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// Rest coordinates of particle `i` on the flat cloth, metres from its corner
    /// along `cloth_size_m[0]` and `[1]`; the rest-grid (geodesic) distance of two
    /// particles is the distance of their rest coordinates.
    pub fn rest_uv(&self, i: usize) -> [f64; 2] {
        self.grid.uv(i)
    }

    /// Particles along `cloth_size_m[0]` and `[1]`; particle `i` is column
    /// `i % cols`, row `i / cols`.
    pub fn grid_shape(&self) -> [usize; 2] {
        [self.grid.cols, self.grid.rows]
    }

    /// Rest distance between neighbouring particles (the larger of the two axes), metres.
    pub fn particle_spacing_m(&self) -> f64 {
        self.grid.spacing()
    }

    pub fn settings(&self) -> &SceneSettings {
        &self.settings
    }

    /// The particle with the largest z (ground truth for step i).
    pub fn highest_point(&self) -> Point3<f64> {
        self.points[self.extreme(|a, b| a > b)]
    }

    /// The particle with the smallest z (ground truth for step ii).
    pub fn lowest_point(&self) -> Point3<f64> {
        self.points[self.extreme(|a, b| a < b)]
    }

    /// Puts the cloth back on the table as pile number `k` (between trials). Grippers
    /// still closed take nothing until they open and close again.
    pub fn reset(&mut self, k: u64) {
        self.pile = k;
        self.drops = 0;
        self.held = [None; 2];
        self.hanger = None;
        lay_pile(&self.grid, &self.settings, pile_seed(self.seed, k, 0), &mut self.points);
    }

    fn drape(&mut self, grippers: &[Gripper; 2]) {
        let Some(h) = self.hanger else { return };
        let (Some(particle), tcp) = (self.held[h], grippers[h].tcp_world) else {
            return;
        };
        // A broken pose must not turn the cloth into NaNs for every later frame.
        if tcp.iter().all(|c| c.is_finite()) {
            hang(&self.grid, particle, tcp, self.settings.table_top_z_m + THICKNESS_M, &mut self.points);
        }
    }

    fn nearest_within(&self, p: Point3<f64>, radius: f64) -> Option<usize> {
        let (i, d2) = self
            .points
            .iter()
            .map(|q| (q - p).norm_squared())
            .enumerate()
            .fold((0, f64::INFINITY), |best, (i, d2)| if d2 < best.1 { (i, d2) } else { best });
        (d2 <= radius * radius).then_some(i)
    }

    fn extreme(&self, better: impl Fn(f64, f64) -> bool) -> usize {
        (1..self.points.len()).fold(0, |best, i| if better(self.points[i].z, self.points[best].z) { i } else { best })
    }
}
