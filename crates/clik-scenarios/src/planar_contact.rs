//! Planar contact kinematics for a straight bar (the planar specialisation of eqs.
//! (4.2)–(4.9), written locally for the case study).
//!
//! Object frame: origin at the bar's centre, `x` along the bar; the bar's sides are the
//! lines `y = ±h`. Chart of a side: `c^o(ξ) = (ξ, ±h)` (m), `∂c/∂ξ = (1, 0)`, curvature 0
//! (so `C(ξ) = 0`, eq. (4.4)). The contact frame's `y` axis is the outward normal: its angle
//! in the object frame is `φ_c = 0` on the top side and `π` on the bottom side.
//!
//! Planar twists are `(ẋ, ẏ, φ̇)`. With `R = R(φ_o)` and `r = R c^o(ξ)` (the contact point
//! relative to the object origin, `base` axes):
//! * `Gᵀ = [[1, 0, −r_y], [0, 1, r_x], [0, 0, 1]]` (eq. (4.5), always invertible);
//! * `J_ξ = [R ∂c/∂ξ; 0]` (3 × 1), `J_θ = [0; 0; 1]` (eq. (4.8), planar `T(θ) = 1`);
//! * `J_η = [−J_ξ  J_θ]` for a frictionless point contact (`ξ, θ` vary) and `J_η = J_θ` for a
//!   hard finger (`θ` varies), eq. (4.9).
//!
//! The object pose seen through finger `i` (its "extended finger" forward kinematics):
//! `φ_o = φ_f + θ − φ_c`, `o = p_f − R(φ_o) c^o(ξ)`; its velocity is `G^{−T} J̃ [q̇; η̇]`.
//! Closure (the contact variables from the object pose and the finger): `θ = φ_o + φ_c − φ_f`,
//! `ξ = (R(φ_o)ᵀ (p_f − o))_x`.

/// Which side of the bar a contact is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum BarSide {
    /// `y = +h`, outward normal `+y` (the smooth top side).
    Top,
    /// `y = −h`, outward normal `−y` (the rough bottom side).
    Bottom,
}

impl BarSide {
    /// The contact frame angle `φ_c` in the object frame (rad).
    pub fn frame_angle(self) -> f64 {
        match self {
            BarSide::Top => 0.0,
            BarSide::Bottom => std::f64::consts::PI,
        }
    }

    /// `c^o(ξ)` for half-thickness `h` (m).
    pub fn chart(self, xi: f64, h: f64) -> [f64; 2] {
        match self {
            BarSide::Top => [xi, h],
            BarSide::Bottom => [xi, -h],
        }
    }
}

/// `R(φ) v`.
pub fn rotate(phi: f64, v: [f64; 2]) -> [f64; 2] {
    let (s, c) = phi.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// The object pose `(x, y, φ)` seen through a finger with tip pose `(tip, tip_angle)` and
/// contact variables `(ξ, θ)` on `side` of a bar of half-thickness `h`.
pub fn object_pose_from_finger(
    tip: [f64; 2],
    tip_angle: f64,
    xi: f64,
    theta: f64,
    side: BarSide,
    h: f64,
) -> [f64; 3] {
    let phi = tip_angle + theta - side.frame_angle();
    let r = rotate(phi, side.chart(xi, h));
    [tip[0] - r[0], tip[1] - r[1], phi]
}

/// Closure: the contact variables `(ξ, θ)` for object pose `pose` and a finger tip pose, and
/// the normal-direction residual (m; 0 when the tip lies on the side).
pub fn closure(
    pose: &[f64; 3],
    tip: [f64; 2],
    tip_angle: f64,
    side: BarSide,
    h: f64,
) -> (f64, f64, f64) {
    let local = rotate(-pose[2], [tip[0] - pose[0], tip[1] - pose[1]]);
    let y = match side {
        BarSide::Top => h,
        BarSide::Bottom => -h,
    };
    let theta = clik::wrap_angle(pose[2] + side.frame_angle() - tip_angle);
    (local[0], theta, local[1] - y)
}

/// `Gᵀ` (3 × 3, row-major) for the contact point offset `r = R c^o` (m, `base` axes).
pub fn grasp_transpose(r: [f64; 2]) -> [[f64; 3]; 3] {
    [[1.0, 0.0, -r[1]], [0.0, 1.0, r[0]], [0.0, 0.0, 1.0]]
}

/// `J_ξ = [R ∂c/∂ξ; C]` for a straight side: `[cos φ_o, sin φ_o, 0]`.
pub fn j_xi(phi_o: f64) -> [f64; 3] {
    [phi_o.cos(), phi_o.sin(), 0.0]
}
