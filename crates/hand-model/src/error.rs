//! The crate's error type.

use std::path::PathBuf;

/// Errors of `hand-model`: loading a URDF, building fingers, and kinematic queries.
///
/// Every variant names the URDF element at fault so a user can find it in the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HandError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// The XML is malformed or is not a URDF `<robot>` (message from urdf-rs).
    #[error("malformed URDF: {message}")]
    MalformedUrdf {
        /// What the parser said.
        message: String,
    },
    /// Two links share a name.
    #[error("duplicate link name `{link}`")]
    DuplicateLink {
        /// The name.
        link: String,
    },
    /// Two joints share a name.
    #[error("duplicate joint name `{joint}`")]
    DuplicateJoint {
        /// The name.
        joint: String,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("joint `{joint}` names unknown {role} link `{link}`")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
    },
    /// A link is the child of two joints.
    #[error("link `{link}` is the child of two joints, `{first}` and `{second}`")]
    LinkWithTwoParents {
        /// The link.
        link: String,
        /// First joint.
        first: String,
        /// Second joint.
        second: String,
    },
    /// The link graph has more than one root (links that are no joint's child).
    #[error("the URDF has {} root links ({}); a hand needs exactly one", roots.len(), roots.join(", "))]
    MultipleRoots {
        /// The roots.
        roots: Vec<String>,
    },
    /// The joints form a cycle (every link has a parent, or some links cannot be reached
    /// from the root).
    #[error("the joints form a cycle through link `{link}`")]
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// The URDF has no links at all.
    #[error("the URDF has no links")]
    NoLinks,
    /// A number in the file is NaN or infinite where a finite value is required.
    #[error("{element}: {field} is not finite ({value})")]
    NonFinite {
        /// The element (`joint \`name\``, `link \`name\``).
        element: String,
        /// The attribute.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// A revolute or prismatic joint has `lower > upper`.
    #[error("joint `{joint}` has inverted limits: lower {lower} > upper {upper}")]
    InvertedLimits {
        /// The joint.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A movable joint's axis has zero length.
    #[error("joint `{joint}` has a zero axis")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// The URDF text is larger than [`crate::MAX_URDF_BYTES`].
    #[error("the URDF is {bytes} bytes, over the {limit}-byte limit (MAX_URDF_BYTES)")]
    UrdfTooLarge {
        /// Its size.
        bytes: usize,
        /// The limit.
        limit: usize,
    },
    /// The URDF's elements nest deeper than [`crate::MAX_URDF_DEPTH`].
    #[error(
        "the URDF's XML nests {depth} or more elements deep, over the limit of {limit} \
         (MAX_URDF_DEPTH; a URDF nests about 5)"
    )]
    UrdfTooDeep {
        /// The depth reached.
        depth: usize,
        /// The limit.
        limit: usize,
    },
    /// A revolute or prismatic joint without a `<limit>` element (urdfdom rejects it too).
    #[error(
        "joint `{joint}` is {kind} but has no <limit lower=… upper=… effort=… velocity=…/>: \
         give its range, or make it `continuous` (revolute without limits)"
    )]
    MissingLimit {
        /// The joint.
        joint: String,
        /// `revolute` or `prismatic`.
        kind: String,
    },
    /// A floating or planar joint on a finger's chain (between the palm and a fingertip):
    /// such joints are read only off the fingers (the hand's mounting, a camera branch).
    #[error(
        "joint `{joint}` is {kind} on a finger's chain: a {kind} joint is read only off the \
         fingers (the hand's mounting, a sensor branch), where it is taken as fixed; split it \
         into revolute/prismatic joints"
    )]
    FloatingJointInsideHand {
        /// The joint.
        joint: String,
        /// `floating` or `planar`.
        kind: String,
    },
    /// A `<mimic>` whose multiplier or offset is beyond [`crate::MAX_MIMIC_COEFFICIENT`].
    #[error(
        "joint `{joint}` mimic: multiplier {multiplier} and offset {offset} must be within \
         ±{limit} (MAX_MIMIC_COEFFICIENT)"
    )]
    MimicOutOfRange {
        /// The joint.
        joint: String,
        /// The multiplier.
        multiplier: f64,
        /// The offset.
        offset: f64,
        /// The limit.
        limit: f64,
    },
    /// Two of the given fingertip links are the same link, or one lies on the other's chain.
    #[error("fingertip links `{first}` and `{second}`: {reason}")]
    TipLinksOverlap {
        /// One tip link.
        first: String,
        /// The other.
        second: String,
        /// Why they cannot both be tips.
        reason: String,
    },
    /// A joint type this library does not model.
    #[error(
        "joint `{joint}` has unsupported type `{kind}` (floating, planar and spherical joints are not modelled; split them into revolute/prismatic joints)"
    )]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// The URDF type.
        kind: String,
    },
    /// A `<mimic>` names a joint that does not exist or is fixed.
    #[error("joint `{joint}` mimics `{master}`, which is not a movable joint")]
    MimicUnknownJoint {
        /// The mimicking joint.
        joint: String,
        /// The named master.
        master: String,
    },
    /// `<mimic>` couplings form a cycle.
    #[error("mimic couplings form a cycle through joint `{joint}`")]
    MimicCycle {
        /// A joint on the cycle.
        joint: String,
    },
    /// The requested palm link does not exist.
    #[error("palm link `{link}` does not exist")]
    PalmLinkMissing {
        /// The name.
        link: String,
    },
    /// A requested fingertip link does not exist.
    #[error("fingertip link `{link}` does not exist")]
    TipLinkMissing {
        /// The name.
        link: String,
    },
    /// A fingertip link is not a descendant of the palm.
    #[error("fingertip link `{tip}` is not below the palm link `{palm}`")]
    TipNotBelowPalm {
        /// The tip.
        tip: String,
        /// The palm.
        palm: String,
    },
    /// A finger chain has no movable joint.
    #[error("finger `{finger}` has no movable joint between the palm and its tip")]
    FingerWithoutJoints {
        /// The finger.
        finger: String,
    },
    /// No fingers were given and none could be found.
    #[error(
        "no fingertip links found below `{palm}` (no `*tip*` links, no leaf links with movable joints)"
    )]
    NoFingers {
        /// The palm link.
        palm: String,
    },
    /// A configuration vector has the wrong length.
    #[error("{what}: expected {expected} values, found {found}")]
    DimensionMismatch {
        /// What was passed.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// A joint-value map names a joint the hand does not have.
    #[error("unknown joint `{joint}`")]
    UnknownJoint {
        /// The name.
        joint: String,
    },
    /// A finger index is out of range.
    #[error("finger index {index} is out of range (the hand has {count} fingers)")]
    FingerIndex {
        /// The index.
        index: usize,
        /// Number of fingers.
        count: usize,
    },
    /// A joint value is outside its limits.
    #[error("joint `{joint}` = {value} is outside its limits [{lower}, {upper}]")]
    JointLimit {
        /// The joint.
        joint: String,
        /// The value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// An input value (configuration, target, parameter) is NaN or infinite.
    #[error("{what} is not finite")]
    NonFiniteInput {
        /// What was passed.
        what: &'static str,
    },
    /// A parameter is out of its admissible range.
    #[error("invalid parameter {name} = {value}: {expected}")]
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
        /// The value.
        value: f64,
        /// The admissible range, in words.
        expected: &'static str,
    },
    /// A mesh file exists but cannot be read or parsed.
    #[error("cannot load mesh {path}: {source}")]
    MeshLoad {
        /// The resolved path.
        path: PathBuf,
        /// What went wrong.
        #[source]
        source: triangle_mesh::MeshError,
    },
}
