//! Distance queries between fingers, the palm and external shapes.
//!
//! The *palm* is every link that belongs to no finger chain. Adjacent links (parent and
//! child across one joint) are never tested against each other: they touch by
//! construction, as in an SRDF's disabled adjacent pairs. Nor are the pairs that touch at
//! the mid-range configuration ([`Hand::rest_contact_pairs`], an SRDF's disabled
//! "default" pairs). Links shared by two fingers (a
//! common knuckle) count for neither in a finger–finger query. Distances are in metres and
//! 0 for touching or interpenetrating shapes; `None` means one side has no collision shape.

use crate::parry_bridge::{parry, to_parry_pose};
use grasp_core::{Pose, Vector3};
use parry::shape::Shape;

use crate::error::HandError;
use crate::hand::Hand;
use crate::swept_sphere_bound::SweptSphereBound;

/// A hand's link poses and collision-shape bounds placed at one configuration
/// ([`Hand::placed_shapes`]), for many distance queries there (palm frame, m).
#[derive(Debug, Clone)]
pub struct PlacedShapes {
    /// Every link's pose.
    pub poses: Vec<Pose>,
    /// Per link, its shapes' swept-sphere bounds placed at `poses`.
    bounds: Vec<Vec<SweptSphereBound>>,
}

impl Hand {
    fn adjacent(&self, a: usize, b: usize) -> bool {
        let links = self.links();
        let parent_of = |l: usize| links[l].parent_joint.map(|j| self.joints()[j].parent);
        parent_of(a) == Some(b) || parent_of(b) == Some(a)
    }

    /// Whether the distance queries skip link pair `(a, b)` (link indices): adjacent links,
    /// and the pairs touching at rest ([`Hand::rest_contact_pairs`]).
    pub fn skipped_pair(&self, a: usize, b: usize) -> bool {
        self.adjacent(a, b)
            || self
                .rest_contact_pairs()
                .binary_search(&(a.min(b), a.max(b)))
                .is_ok()
    }

    /// The non-adjacent link pairs touching at configuration `q` (`a < b`, sorted).
    pub(crate) fn touching_pairs(&self, q: &[f64]) -> Result<Vec<(usize, usize)>, HandError> {
        let poses = self.link_poses(q)?;
        let mut pairs = Vec::new();
        for a in 0..self.links().len() {
            for b in a + 1..self.links().len() {
                if self.adjacent(a, b) {
                    continue;
                }
                if self
                    .min_distance(&poses, None, &[a], &[b], f64::INFINITY, |_, _| true)
                    .is_some_and(|d| d <= Self::REST_CONTACT_TOLERANCE)
                {
                    pairs.push((a, b));
                }
            }
        }
        Ok(pairs)
    }

    fn is_palm_link(&self, l: usize) -> bool {
        !self.fingers().iter().any(|f| f.links.contains(&l))
    }

    fn check_poses(&self, poses: &[Pose]) -> Result<(), HandError> {
        if poses.len() != self.links().len() {
            return Err(HandError::DimensionMismatch {
                what: "link poses",
                expected: self.links().len(),
                found: poses.len(),
            });
        }
        Ok(())
    }

    /// Smallest distance over link pairs `(a, b)` accepted by `pair_ok`. A shape pair whose
    /// swept-sphere bounds ([`SweptSphereBound`](crate::SweptSphereBound)) are already
    /// farther apart than the best distance so far is skipped (its distance cannot be
    /// smaller), so far pairs cost no parry query; the result is the same.
    ///
    /// Pairs whose bound exceeds `limit` are not queried either: a result above `limit` may
    /// be reported as `None` (`limit = ∞` gives the plain minimum).
    ///
    /// `placed`: the bounds already placed at `poses`, per link ([`PlacedShapes`]); `None`
    /// places those of `left` and `right` here.
    fn min_distance(
        &self,
        poses: &[Pose],
        placed_bounds: Option<&[Vec<SweptSphereBound>]>,
        left: &[usize],
        right: &[usize],
        limit: f64,
        pair_ok: impl Fn(usize, usize) -> bool,
    ) -> Option<f64> {
        // Each side's bounds placed once; every shape pair's lower bound; nothing within
        // `limit` means no parry query at all. Otherwise the pairs nearest first: the first
        // queries set a small best distance that the bounds of the rest then beat.
        // Given `placed`, the bounds are read in place (a bound is ~150 bytes: copying them
        // per query took a seventh of a trajectory's collision check); otherwise only the
        // two sides' bounds are placed here.
        let mut pairs = match placed_bounds {
            Some(p) => {
                let side = |links: &[usize]| -> Vec<(usize, usize, &SweptSphereBound)> {
                    links
                        .iter()
                        .flat_map(|&l| p[l].iter().enumerate().map(move |(i, b)| (l, i, b)))
                        .collect()
                };
                screened_pairs(&side(left), &side(right), limit, &pair_ok)
            }
            None => {
                let side = |links: &[usize]| -> Vec<(usize, usize, SweptSphereBound)> {
                    links
                        .iter()
                        .flat_map(|&l| {
                            self.shape_bounds(l)
                                .iter()
                                .enumerate()
                                .map(move |(i, b)| (l, i, b.placed(&poses[l])))
                        })
                        .collect()
                };
                screened_pairs(&side(left), &side(right), limit, &pair_ok)
            }
        };
        pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut best: Option<f64> = None;
        for (lower, a, ia, b, ib) in pairs {
            let slack = SweptSphereBound::SLACK;
            if lower > limit + slack || best.is_some_and(|x| lower > x + slack) {
                break;
            }
            let (sa, sb) = (
                &self.links()[a].collision[ia],
                &self.links()[b].collision[ib],
            );
            if let Ok(d) = parry::query::distance(
                &to_parry_pose(&(poses[a] * sa.origin)),
                sa.shape.as_ref(),
                &to_parry_pose(&(poses[b] * sb.origin)),
                sb.shape.as_ref(),
            ) {
                best = Some(best.map_or(d.distance, |x: f64| x.min(d.distance)));
            }
        }
        best
    }

    /// Distance between fingers `a` and `b`, given the link poses of
    /// [`Hand::link_poses`].
    pub fn finger_finger_distance(
        &self,
        poses: &[Pose],
        a: usize,
        b: usize,
    ) -> Result<Option<f64>, HandError> {
        self.finger_finger_distance_below(poses, a, b, f64::INFINITY)
    }

    /// [`finger_finger_distance`](Self::finger_finger_distance) when it is at most `limit`
    /// (m); `None` when it is larger (or a side has no shape). Cheaper: shape pairs whose
    /// swept-sphere bounds are farther apart than `limit` are never queried. For a
    /// collision check with a running minimum, pass the larger of the two.
    pub fn finger_finger_distance_below(
        &self,
        poses: &[Pose],
        a: usize,
        b: usize,
        limit: f64,
    ) -> Result<Option<f64>, HandError> {
        self.finger_finger_below(poses, None, a, b, limit)
    }

    /// [`finger_finger_distance_below`](Self::finger_finger_distance_below) at a
    /// configuration placed once for many queries ([`Hand::placed_shapes`]).
    pub fn placed_finger_finger_distance_below(
        &self,
        placed: &PlacedShapes,
        a: usize,
        b: usize,
        limit: f64,
    ) -> Result<Option<f64>, HandError> {
        self.finger_finger_below(&placed.poses, Some(&placed.bounds), a, b, limit)
    }

    /// [`finger_palm_distance_below`](Self::finger_palm_distance_below) at a configuration
    /// placed once for many queries ([`Hand::placed_shapes`]).
    pub fn placed_finger_palm_distance_below(
        &self,
        placed: &PlacedShapes,
        f: usize,
        limit: f64,
    ) -> Result<Option<f64>, HandError> {
        self.finger_palm_below(&placed.poses, Some(&placed.bounds), f, limit)
    }

    /// The link poses and placed shape bounds at configuration `q`, for many distance
    /// queries there.
    pub fn placed_shapes(&self, q: &[f64]) -> Result<PlacedShapes, HandError> {
        let poses = self.link_poses(q)?;
        let bounds = self.placed_bounds(&poses);
        Ok(PlacedShapes { poses, bounds })
    }

    /// Every link's shape bounds ([`Hand::shape_bounds`]) placed at the link poses `poses`
    /// (one per link, as from [`Hand::link_poses`]).
    pub fn placed_bounds(&self, poses: &[Pose]) -> Vec<Vec<SweptSphereBound>> {
        poses
            .iter()
            .enumerate()
            .map(|(l, pose)| {
                self.shape_bounds(l)
                    .iter()
                    .map(|b| b.placed(pose))
                    .collect()
            })
            .collect()
    }

    fn finger_finger_below(
        &self,
        poses: &[Pose],
        placed: Option<&[Vec<SweptSphereBound>]>,
        a: usize,
        b: usize,
        limit: f64,
    ) -> Result<Option<f64>, HandError> {
        self.check_poses(poses)?;
        let (fa, fb) = (self.finger(a)?, self.finger(b)?);
        let only_a: Vec<usize> = fa
            .links
            .iter()
            .copied()
            .filter(|l| !fb.links.contains(l))
            .collect();
        let only_b: Vec<usize> = fb
            .links
            .iter()
            .copied()
            .filter(|l| !fa.links.contains(l))
            .collect();
        Ok(self
            .min_distance(poses, placed, &only_a, &only_b, limit, |x, y| {
                !self.skipped_pair(x, y)
            })
            .filter(|d| *d <= limit))
    }

    /// Distance between finger `f` and the palm links.
    pub fn finger_palm_distance(&self, poses: &[Pose], f: usize) -> Result<Option<f64>, HandError> {
        self.finger_palm_distance_below(poses, f, f64::INFINITY)
    }

    /// [`finger_palm_distance`](Self::finger_palm_distance) when it is at most `limit` (m);
    /// `None` when it is larger (or a side has no shape), as
    /// [`finger_finger_distance_below`](Self::finger_finger_distance_below).
    pub fn finger_palm_distance_below(
        &self,
        poses: &[Pose],
        f: usize,
        limit: f64,
    ) -> Result<Option<f64>, HandError> {
        self.finger_palm_below(poses, None, f, limit)
    }

    fn finger_palm_below(
        &self,
        poses: &[Pose],
        placed: Option<&[Vec<SweptSphereBound>]>,
        f: usize,
        limit: f64,
    ) -> Result<Option<f64>, HandError> {
        self.check_poses(poses)?;
        let finger = self.finger(f)?;
        let palm: Vec<usize> = (0..self.links().len())
            .filter(|&l| self.is_palm_link(l))
            .collect();
        Ok(self
            .min_distance(poses, placed, &finger.links, &palm, limit, |x, y| {
                !self.skipped_pair(x, y)
            })
            .filter(|d| *d <= limit))
    }

    /// The lowest height along the unit direction `up` of finger `f`'s link bounds
    /// ([`SweptSphereBound::lowest_along`]) at the link poses `poses` (m, in the poses'
    /// frame; infinite for a finger without shapes). With `up` the world's z axis seen from
    /// the palm frame, `R_palmᵀ e_z`, the finger's lowest world z is this plus the palm's z.
    pub fn finger_lowest_height(
        &self,
        poses: &[Pose],
        f: usize,
        up: &Vector3,
    ) -> Result<f64, HandError> {
        self.check_poses(poses)?;
        let mut lowest = f64::INFINITY;
        for &l in &self.finger(f)?.links {
            for b in self.shape_bounds(l) {
                let (p, r) = b.placed(&poses[l]).lowest_along(up);
                lowest = lowest.min(p.coords.dot(up) - r);
            }
        }
        Ok(lowest)
    }

    /// Distance between finger `f` and an external parry `shape` whose frame is at
    /// `shape_pose` in `base` (an object, the table, an obstacle).
    pub fn finger_shape_distance(
        &self,
        poses: &[Pose],
        f: usize,
        shape: &dyn Shape,
        shape_pose: &Pose,
    ) -> Result<Option<f64>, HandError> {
        self.check_poses(poses)?;
        let finger = self.finger(f)?;
        let ps = to_parry_pose(shape_pose);
        let mut best: Option<f64> = None;
        for &l in &finger.links {
            for s in &self.links()[l].collision {
                let pl = to_parry_pose(&(poses[l] * s.origin));
                if let Ok(d) = parry::query::distance(&pl, s.shape.as_ref(), &ps, shape) {
                    best = Some(best.map_or(d.distance, |x: f64| x.min(d.distance)));
                }
            }
        }
        Ok(best)
    }
}

/// The shape pairs (left link, shape, right link, shape) whose placed swept-sphere bounds
/// are within `limit` (plus [`SweptSphereBound::SLACK`]) and that `pair_ok` admits, each
/// with its lower bound, in the order of `lefts` × `rights`.
fn screened_pairs<B: std::borrow::Borrow<SweptSphereBound>>(
    lefts: &[(usize, usize, B)],
    rights: &[(usize, usize, B)],
    limit: f64,
    pair_ok: &impl Fn(usize, usize) -> bool,
) -> Vec<(f64, usize, usize, usize, usize)> {
    let mut pairs = Vec::new();
    for (a, ia, ba) in lefts {
        for (b, ib, bb) in rights {
            if pair_ok(*a, *b) {
                let lower = ba.borrow().lower_bound_to(bb.borrow());
                if lower <= limit + SweptSphereBound::SLACK {
                    pairs.push((lower, *a, *ia, *b, *ib));
                }
            }
        }
    }
    pairs
}
