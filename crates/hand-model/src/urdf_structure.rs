//! The checks of a URDF's XML made before urdf-rs reads it: its size
//! ([`MAX_URDF_BYTES`]), its nesting depth ([`MAX_URDF_DEPTH`]; urdf-rs' reader recurses
//! once per level, so a file of 100 000 nested elements would overflow the stack), and which
//! joints carry a `<limit>` element (urdf-rs fills a missing one with zeros, which would
//! silently lock a revolute or prismatic joint at 0; urdfdom rejects such a file, and so
//! does the loader).
//!
//! One streaming pass of quick-xml, which keeps no recursion and no tree.

use quick_xml::events::{BytesStart, Event};

use crate::error::HandError;

/// Largest URDF read (bytes): 64 MiB (a hand's URDF is a few hundred kB even with its
/// xacro expanded).
pub const MAX_URDF_BYTES: usize = 64 << 20;

/// Deepest element nesting accepted: 64 (URDF nests 4–6 levels: robot, link, collision,
/// geometry, mesh).
pub const MAX_URDF_DEPTH: usize = 64;

/// A `<joint>` element with a `type` attribute (a kinematic joint; a transmission's
/// `<joint>` has none), as written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct JointElement {
    /// The `name` attribute.
    pub name: String,
    /// The `type` attribute.
    pub kind: String,
    /// Whether a `<limit>` child is present.
    pub has_limit: bool,
}

/// Checks the size and depth of `urdf` and lists its kinematic joints.
pub(crate) fn scan_urdf(urdf: &str) -> Result<Vec<JointElement>, HandError> {
    if urdf.len() > MAX_URDF_BYTES {
        return Err(HandError::UrdfTooLarge {
            bytes: urdf.len(),
            limit: MAX_URDF_BYTES,
        });
    }
    let mut reader = quick_xml::Reader::from_str(urdf);
    let mut depth = 0usize;
    let mut joints = Vec::new();
    // The joint being read, and the depth of its element.
    let mut open: Option<(JointElement, usize)> = None;
    let malformed = |e: quick_xml::Error, pos: u64| HandError::MalformedUrdf {
        message: format!("XML error at byte {pos}: {e}"),
    };
    loop {
        let event = reader
            .read_event()
            .map_err(|e| malformed(e, reader.error_position()))?;
        match event {
            Event::Start(e) => {
                depth += 1;
                if depth > MAX_URDF_DEPTH {
                    return Err(HandError::UrdfTooDeep {
                        depth,
                        limit: MAX_URDF_DEPTH,
                    });
                }
                element(&e, depth, false, &mut open, &mut joints);
            }
            Event::Empty(e) => element(&e, depth + 1, true, &mut open, &mut joints),
            Event::End(_) => {
                if let Some((_, d)) = &open
                    && *d == depth
                    && let Some((joint, _)) = open.take()
                {
                    joints.push(joint);
                }
                depth = depth.saturating_sub(1);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(joints)
}

/// Notes a start (or empty) element at `depth`.
fn element(
    e: &BytesStart<'_>,
    depth: usize,
    empty: bool,
    open: &mut Option<(JointElement, usize)>,
    joints: &mut Vec<JointElement>,
) {
    let attr = |name: &[u8]| {
        e.try_get_attribute(name)
            .ok()
            .flatten()
            .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
    };
    match e.name().as_ref() {
        b"joint" if open.is_none() => {
            if let Some(kind) = attr(b"type") {
                let joint = JointElement {
                    name: attr(b"name").unwrap_or_default(),
                    kind,
                    has_limit: false,
                };
                if empty {
                    joints.push(joint);
                } else {
                    *open = Some((joint, depth));
                }
            }
        }
        b"limit" => {
            if let Some((joint, d)) = open
                && depth == *d + 1
            {
                joint.has_limit = true;
            }
        }
        _ => {}
    }
}
