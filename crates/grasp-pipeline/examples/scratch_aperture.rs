use hand_model::*;
use rand::{Rng, SeedableRng};
fn main() {
    let hand = Hand::from_urdf_str(DEXMART_LIKE_URDF, &Default::default()).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let thumb = hand.finger_index("thumb").unwrap();
    let mut best = vec![0.0f64; hand.fingers().len()];
    for _ in 0..200000 {
        let mut q: Vec<f64> = (0..hand.dof())
            .map(|d| {
                let l = hand.dof_joint(d).limits;
                rng.random_range(l.lower..=l.upper)
            })
            .collect();
        hand.apply_mimic(&mut q);
        let t = hand.fingertip_pose(thumb, &q).unwrap().translation.vector;
        for f in 0..hand.fingers().len() {
            let p = hand.fingertip_pose(f, &q).unwrap().translation.vector;
            best[f] = best[f].max((p - t).norm());
        }
    }
    for (f, b) in best.iter().enumerate() {
        println!("{} {:.3}", hand.fingers()[f].name, b);
    }
}
