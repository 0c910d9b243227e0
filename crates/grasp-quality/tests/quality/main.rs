//! Integration tests of grasp-quality: closed forms, invariance, force closure vs Q3, Q3 vs
//! an independent LP, grasp-force optimisation, the JSON contract and the batch evaluator; the force field of eq. (3.2) and the
//! discretised Mirtich–Canny index.

mod closed_forms;
mod closure;
mod force_field;
mod full_report;
mod grasp_force;
mod hull_check;
mod invariance;
mod json;
mod measures;
mod mirtich_canny;
mod user_index;

use grasp_core::{Contact, ContactModel, Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A contact (panics on bad input: tests only build valid contacts).
pub fn contact(p: [f64; 3], n: [f64; 3], model: ContactModel) -> Contact {
    Contact::new(Point3::from(p), Vector3::from(n), model).unwrap()
}

/// Three contacts 120° apart on the unit circle in the xy plane, normals rotated by `tilt`
/// (rad) about +z from the outward radial direction.
pub fn disk_grasp(tilt: f64, model: ContactModel) -> Vec<Contact> {
    (0..3)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / 3.0;
            let (s, c) = a.sin_cos();
            let b = a + tilt;
            contact([c, s, 0.0], [b.cos(), b.sin(), 0.0], model)
        })
        .collect()
}

/// `n` random contacts on the unit sphere with outward normals perturbed by up to
/// `normal_noise` (so some grasps are not force closure), deterministic in `seed`.
pub fn random_sphere_grasp(rng: &mut ChaCha8Rng, n: usize, model: ContactModel) -> Vec<Contact> {
    (0..n)
        .map(|_| {
            let p = random_unit(rng);
            let noise = random_unit(rng) * 0.3;
            let nn = p + noise;
            contact([p.x, p.y, p.z], [nn.x, nn.y, nn.z], model)
        })
        .collect()
}

/// A uniformly random unit vector.
pub fn random_unit(rng: &mut ChaCha8Rng) -> Vector3 {
    loop {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

/// A seeded RNG.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}
