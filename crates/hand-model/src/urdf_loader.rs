//! URDF → [`Hand`]: parsing (urdf-rs), validation and tree building.
//!
//! Validation happens here once, so every later query can assume a well-formed tree:
//! the XML's size and nesting depth ([`crate::MAX_URDF_BYTES`], [`crate::MAX_URDF_DEPTH`],
//! checked by a streaming pass before urdf-rs), unique names, known parent/child links, one
//! parent per link, exactly one root, no cycles, finite numbers, a `<limit>` on every
//! revolute and prismatic joint, `lower ≤ upper`, non-zero axes of movable joints, supported
//! joint types (a floating or planar joint only off the fingers' chains — the hand's
//! mounting, a camera branch —, taken as fixed with a warning), acyclic `<mimic>`
//! couplings to movable joints with coefficients within [`MAX_MIMIC_COEFFICIENT`], and
//! given fingertip links that are distinct and not on one another's chains.
//!
//! Quirks of real files are accepted: elements urdf-rs does not model (such as an `<origin>`
//! directly inside a `<link>`, seen in the Schunk SVH description) are ignored, visual
//! meshes are never opened, and missing collision meshes are warnings.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use grasp_core::{Unit, Vector3, pose_from_xyz_rpy};

use crate::collision_geometry::{LoadWarning, build_shape};
use crate::error::HandError;
use crate::finger::discover_fingers;
use crate::hand::Hand;
use crate::joint::{Joint, JointKind, JointLimits, Mimic};
use crate::link::Link;
use crate::mesh_resolver::MeshResolver;
use crate::urdf_structure::scan_urdf;

/// How to interpret a URDF as a hand.
#[derive(Debug, Clone, Default)]
pub struct HandOptions {
    /// The palm link (the `base` frame of every pose and Jacobian); default: the root link.
    pub palm_link: Option<String>,
    /// Fingertip links, one per finger, in the order the fingers should have; default:
    /// found automatically (see [`crate::finger`]).
    pub tip_links: Option<Vec<String>>,
    /// `package://NAME` → directory, tried before `ROS_PACKAGE_PATH` and
    /// `AMENT_PREFIX_PATH`.
    pub packages: HashMap<String, PathBuf>,
    /// Directory that relative mesh paths are taken from; default: the URDF file's
    /// directory (none for a URDF given as a string).
    pub base_dir: Option<PathBuf>,
}

impl Hand {
    /// Loads a hand from a URDF file; relative mesh paths are taken from its directory.
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        options: &HandOptions,
    ) -> Result<Hand, HandError> {
        let path = path.as_ref();
        let io = |source| HandError::Io {
            path: path.to_path_buf(),
            source,
        };
        if path.is_dir() {
            return Err(io(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "is a directory, not a URDF file",
            )));
        }
        let bytes = std::fs::metadata(path).map_err(io)?.len();
        if bytes > crate::MAX_URDF_BYTES as u64 {
            return Err(HandError::UrdfTooLarge {
                bytes: bytes as usize,
                limit: crate::MAX_URDF_BYTES,
            });
        }
        let text = std::fs::read_to_string(path).map_err(io)?;
        let mut options = options.clone();
        if options.base_dir.is_none() {
            options.base_dir = path.parent().map(Path::to_path_buf);
        }
        Hand::from_urdf_str(&text, &options)
    }

    /// Loads a hand from URDF text.
    ///
    /// ```
    /// use hand_model::{Hand, HandOptions};
    /// let urdf = r#"<robot name="one_finger">
    ///   <link name="palm"/> <link name="l1"/> <link name="finger_tip"/>
    ///   <joint name="j1" type="revolute"><parent link="palm"/><child link="l1"/>
    ///     <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    ///   <joint name="tip" type="fixed"><parent link="l1"/><child link="finger_tip"/>
    ///     <origin xyz="0.1 0 0"/></joint>
    /// </robot>"#;
    /// let hand = Hand::from_urdf_str(urdf, &HandOptions::default()).unwrap();
    /// assert_eq!(hand.fingers()[0].name, "finger");
    /// assert_eq!(hand.dof(), 1);
    /// ```
    pub fn from_urdf_str(urdf: &str, options: &HandOptions) -> Result<Hand, HandError> {
        let urdf = urdf.strip_prefix('\u{feff}').unwrap_or(urdf);
        // Size, depth and `<limit>` presence first: urdf-rs recurses per level and fills a
        // missing `<limit>` with zeros.
        let elements = scan_urdf(urdf)?;
        let robot = urdf_rs::read_from_string(urdf).map_err(|e| HandError::MalformedUrdf {
            message: e.to_string(),
        })?;
        for e in &elements {
            if matches!(e.kind.as_str(), "revolute" | "prismatic") && !e.has_limit {
                return Err(HandError::MissingLimit {
                    joint: e.name.clone(),
                    kind: e.kind.clone(),
                });
            }
        }
        build(robot, options)
    }
}

/// Largest `|multiplier|` and `|offset|` of a `<mimic>` (1e3: a real coupling is about 1, a
/// value near `f64::MAX` would make the mimic joint's value overflow).
pub const MAX_MIMIC_COEFFICIENT: f64 = 1e3;

fn check_finite(element: &str, field: &'static str, values: &[f64]) -> Result<(), HandError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(HandError::NonFinite {
            element: element.to_string(),
            field,
            value,
        }),
        None => Ok(()),
    }
}

/// The URDF joints as [`Joint`]s (kinds, limits, axes pre-rotated, degree-of-freedom
/// numbers), each linked to its parent and child in `links`; with the floating and planar
/// joints (taken as fixed, checked against the fingers later).
fn convert_joints(
    robot: &urdf_rs::Robot,
    link_index: &HashMap<String, usize>,
    links: &mut [Link],
) -> Result<(Vec<Joint>, Vec<usize>), HandError> {
    let mut joints = Vec::with_capacity(robot.joints.len());
    let mut dof_count = 0;
    let mut floating = Vec::new();
    for (ji, j) in robot.joints.iter().enumerate() {
        let element = format!("joint `{}`", j.name);
        let lookup = |name: &str, role| {
            link_index
                .get(name)
                .copied()
                .ok_or_else(|| HandError::UnknownLink {
                    joint: j.name.clone(),
                    link: name.to_string(),
                    role,
                })
        };
        let parent = lookup(&j.parent.link, "parent")?;
        let child = lookup(&j.child.link, "child")?;
        if let Some(first) = links[child].parent_joint {
            return Err(HandError::LinkWithTwoParents {
                link: links[child].name.clone(),
                first: robot.joints[first].name.clone(),
                second: j.name.clone(),
            });
        }
        if parent == child {
            return Err(HandError::Cycle {
                link: links[child].name.clone(),
            });
        }
        links[child].parent_joint = Some(ji);
        links[parent].child_joints.push(ji);

        check_finite(&element, "origin xyz", &j.origin.xyz.0)?;
        check_finite(&element, "origin rpy", &j.origin.rpy.0)?;
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            // Only as the hand's mounting: checked below, once the tree is known.
            urdf_rs::JointType::Floating | urdf_rs::JointType::Planar => {
                floating.push(ji);
                JointKind::Fixed
            }
            ref other => {
                return Err(HandError::UnsupportedJoint {
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        };
        let axis = if kind.is_movable() {
            check_finite(&element, "axis", &j.axis.xyz.0)?;
            let a = Vector3::from(j.axis.xyz.0);
            Unit::try_new(a, 1e-12).ok_or_else(|| HandError::ZeroAxis {
                joint: j.name.clone(),
            })?
        } else {
            Vector3::x_axis()
        };
        let limits = match kind {
            JointKind::Revolute | JointKind::Prismatic => {
                let (lower, upper) = (j.limit.lower, j.limit.upper);
                if lower.is_nan() || upper.is_nan() {
                    return Err(HandError::NonFinite {
                        element,
                        field: "limit",
                        value: f64::NAN,
                    });
                }
                if lower > upper {
                    return Err(HandError::InvertedLimits {
                        joint: j.name.clone(),
                        lower,
                        upper,
                    });
                }
                JointLimits { lower, upper }
            }
            JointKind::Continuous => JointLimits {
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
            },
            JointKind::Fixed => JointLimits {
                lower: 0.0,
                upper: 0.0,
            },
        };
        let dof = kind.is_movable().then(|| {
            dof_count += 1;
            dof_count - 1
        });
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            parent,
            child,
            origin: pose_from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0),
            axis,
            limits,
            mimic: None,
            dof,
        });
    }
    Ok((joints, floating))
}

/// The one root link and the joints in depth-first order from it; errors on several roots,
/// a cycle or a link the root does not reach.
fn root_and_order(links: &[Link], joints: &[Joint]) -> Result<(usize, Vec<usize>), HandError> {
    let roots: Vec<usize> = (0..links.len())
        .filter(|&i| links[i].parent_joint.is_none())
        .collect();
    let root = match roots.as_slice() {
        [] => {
            return Err(HandError::Cycle {
                link: links[0].name.clone(),
            });
        }
        [r] => *r,
        many => {
            return Err(HandError::MultipleRoots {
                roots: many.iter().map(|&i| links[i].name.clone()).collect(),
            });
        }
    };
    let mut order = Vec::with_capacity(joints.len());
    let mut stack = vec![root];
    let mut seen = vec![false; links.len()];
    seen[root] = true;
    while let Some(l) = stack.pop() {
        for &j in links[l].child_joints.iter().rev() {
            let c = joints[j].child;
            if !seen[c] {
                seen[c] = true;
                order.push(j);
                stack.push(c);
            }
        }
    }
    if let Some(unreached) = seen.iter().position(|s| !s) {
        return Err(HandError::Cycle {
            link: links[unreached].name.clone(),
        });
    }
    Ok((root, order))
}

/// The `<mimic>` couplings: each on a movable joint with a movable master, no chain of
/// couplings closing a loop; a coupling that maps its master's range more than 1 % outside
/// its own limits is a warning.
fn couple_mimics(
    robot: &urdf_rs::Robot,
    joint_index: &HashMap<String, usize>,
    joints: &mut [Joint],
    warnings: &mut Vec<LoadWarning>,
) -> Result<(), HandError> {
    for (ji, j) in robot.joints.iter().enumerate() {
        let Some(m) = &j.mimic else { continue };
        if !joints[ji].kind.is_movable() {
            continue; // a mimic on a fixed joint has no effect
        }
        let master = joint_index
            .get(&m.joint)
            .copied()
            .filter(|&k| joints[k].kind.is_movable() && k != ji)
            .ok_or_else(|| HandError::MimicUnknownJoint {
                joint: j.name.clone(),
                master: m.joint.clone(),
            })?;
        let multiplier = m.multiplier.unwrap_or(1.0);
        let offset = m.offset.unwrap_or(0.0);
        check_finite(
            &format!("joint `{}` mimic", j.name),
            "multiplier/offset",
            &[multiplier, offset],
        )?;
        if multiplier.abs() > MAX_MIMIC_COEFFICIENT || offset.abs() > MAX_MIMIC_COEFFICIENT {
            return Err(HandError::MimicOutOfRange {
                joint: j.name.clone(),
                multiplier,
                offset,
                limit: MAX_MIMIC_COEFFICIENT,
            });
        }
        joints[ji].mimic = Some(Mimic {
            master,
            multiplier,
            offset,
        });
    }
    for start in 0..joints.len() {
        let mut cur = start;
        let mut steps = 0;
        while let Some(m) = joints[cur].mimic {
            cur = m.master;
            steps += 1;
            if steps > joints.len() {
                return Err(HandError::MimicCycle {
                    joint: joints[start].name.clone(),
                });
            }
        }
    }

    // A mimic that maps its master's range outside its own limits (by more than 1 % of its
    // range): a warning (the values are clamped nowhere; `Hand::check_limits` reports them).
    for ji in 0..joints.len() {
        let Some(m) = joints[ji].mimic else { continue };
        let (ml, own) = (joints[m.master].limits, joints[ji].limits);
        if ml.is_bounded() && own.is_bounded() {
            let (a, b) = (
                m.multiplier * ml.lower + m.offset,
                m.multiplier * ml.upper + m.offset,
            );
            let mapped = (a.min(b), a.max(b));
            // 1 % of the range: real files round their limits (the Schunk SVH's mimics
            // overshoot by 1e-5 rad on several joints, by 0.06 rad on one).
            let slack = 0.01 * (own.upper - own.lower) + 1e-9;
            if mapped.0 < own.lower - slack || mapped.1 > own.upper + slack {
                let w = LoadWarning::MimicBeyondLimits {
                    joint: joints[ji].name.clone(),
                    mapped,
                    limits: (own.lower, own.upper),
                };
                tracing::warn!("{w}");
                warnings.push(w);
            }
        }
    }
    Ok(())
}

fn build(robot: urdf_rs::Robot, options: &HandOptions) -> Result<Hand, HandError> {
    if robot.links.is_empty() {
        return Err(HandError::NoLinks);
    }
    let mut link_index = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.clone(), i).is_some() {
            return Err(HandError::DuplicateLink {
                link: l.name.clone(),
            });
        }
    }
    let mut joint_index = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        if joint_index.insert(j.name.clone(), i).is_some() {
            return Err(HandError::DuplicateJoint {
                joint: j.name.clone(),
            });
        }
    }

    let mut links: Vec<Link> = robot
        .links
        .iter()
        .map(|l| Link {
            name: l.name.clone(),
            parent_joint: None,
            child_joints: Vec::new(),
            collision: Vec::new(),
        })
        .collect();

    // Joints: topology, numbers, types.
    let (mut joints, floating) = convert_joints(&robot, &link_index, &mut links)?;

    // Exactly one root, everything reachable from it (no cycles).
    let (root, order) = root_and_order(&links, &joints)?;

    // Floating and planar joints: off the fingers' chains (the hand's mounting, a camera or
    // other side branch) they are taken as fixed at their origin, with a warning; on a
    // finger's chain they are refused — checked once the fingers are known, below.
    let mut warnings = Vec::new();
    // Mimic couplings.
    couple_mimics(&robot, &joint_index, &mut joints, &mut warnings)?;

    // Collision shapes.
    let resolver = MeshResolver::new(options.packages.clone(), options.base_dir.clone());
    for (li, l) in robot.links.iter().enumerate() {
        for c in &l.collision {
            let element = format!("link `{}` collision", l.name);
            check_finite(&element, "origin xyz", &c.origin.xyz.0)?;
            check_finite(&element, "origin rpy", &c.origin.rpy.0)?;
            let origin = pose_from_xyz_rpy(c.origin.xyz.0, c.origin.rpy.0);
            match build_shape(li, &l.name, origin, &c.geometry, &resolver) {
                Ok(shape) => links[li].collision.push(shape),
                Err(w) => {
                    tracing::warn!("{w}");
                    warnings.push(w);
                }
            }
        }
    }

    let palm = match &options.palm_link {
        Some(name) => *link_index
            .get(name)
            .ok_or_else(|| HandError::PalmLinkMissing { link: name.clone() })?,
        None => root,
    };
    let tips = match &options.tip_links {
        Some(names) => names
            .iter()
            .map(|n| {
                link_index
                    .get(n)
                    .copied()
                    .ok_or_else(|| HandError::TipLinkMissing { link: n.clone() })
            })
            .collect::<Result<Vec<_>, _>>()?,
        None => Vec::new(),
    };
    // Each tip its own finger: no tip twice, none above another.
    for (a, &ta) in tips.iter().enumerate() {
        for &tb in &tips[a + 1..] {
            if ta == tb {
                return Err(HandError::TipLinksOverlap {
                    first: links[ta].name.clone(),
                    second: links[tb].name.clone(),
                    reason: "the same link is given twice".into(),
                });
            }
        }
        let mut l = ta;
        while let Some(j) = links[l].parent_joint {
            l = joints[j].parent;
            if let Some(&tb) = tips.iter().find(|&&t| t == l) {
                return Err(HandError::TipLinksOverlap {
                    first: links[tb].name.clone(),
                    second: links[ta].name.clone(),
                    reason: format!(
                        "`{}` lies on the chain of `{}`: a fingertip is the end of its own chain",
                        links[tb].name, links[ta].name
                    ),
                });
            }
        }
    }
    let fingers = discover_fingers(&links, &joints, palm, &tips, options.tip_links.is_some())?;
    for &ji in &floating {
        let kind = format!("{:?}", robot.joints[ji].joint_type).to_lowercase();
        if fingers.iter().any(|f| f.links.contains(&joints[ji].child)) {
            return Err(HandError::FloatingJointInsideHand {
                joint: robot.joints[ji].name.clone(),
                kind,
            });
        }
        let w = LoadWarning::FloatingMount {
            joint: robot.joints[ji].name.clone(),
            kind,
        };
        tracing::warn!("{w}");
        warnings.push(w);
    }
    Hand::assemble(
        robot.name, links, joints, order, root, palm, fingers, warnings,
    )
}
