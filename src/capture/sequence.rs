//! Pose sequences for the light stage: segments that move smoothly between key poses
//! (presets and seeded samples, all within limits), with the wrist drifting and turning so
//! that every camera sees many sides. Whole segments are held out for testing (every fifth),
//! so test poses are never seen in training.

use crate::frame::SceneHand;
use crate::math::{Rng, Side};
use crate::subject::pose::{upright_palm_forward, Pose, Root, PRESETS};
use crate::subject::Subject;
use glam::{Quat, Vec3};

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    Train,
    Test,
}

/// One frame's hands plus where it sits in the sequence.
#[derive(Clone, Debug)]
pub struct SeqFrame {
    pub segment: usize,
    pub split: Split,
    pub hands: Vec<SceneHand>,
}

/// Every `TEST_EVERY`-th segment (counting from 0, the 4th, 9th, …) is a test segment.
pub const TEST_EVERY: usize = 5;

fn key_pose(rng: &mut Rng, subject: &Subject, side: Side, k: usize) -> Pose {
    let sk = &subject.hand(side).expect("hand").skeleton;
    let mut p = if k.is_multiple_of(2) {
        Pose::preset(PRESETS[(rng.next_u64() % PRESETS.len() as u64) as usize], side).expect("preset")
    } else {
        Pose::sample(rng, sk)
    };
    p.clamp_to_limits(sk);
    p
}

fn key_root(rng: &mut Rng) -> Root {
    let base = upright_palm_forward();
    let turn = Quat::from_euler(glam::EulerRot::YXZ, rng.range(-2.6, 2.6), rng.range(-0.6, 0.6), rng.range(-0.4, 0.4));
    Root {
        rotation: turn * base,
        translation: Vec3::new(rng.range(-0.02, 0.02), rng.range(-0.02, 0.02), rng.range(-0.02, 0.02)),
    }
}

/// `segments` segments of `frames_per_segment` frames for the given hands. Each hand's
/// root is offset so that the hand's centre sits near the rig centre (two hands side by side).
pub fn generate(
    subject: &Subject,
    sides: &[Side],
    segments: usize,
    frames_per_segment: usize,
    seed: u64,
) -> Vec<SeqFrame> {
    let mut rng = Rng::new(seed ^ 0x5E9);
    let mut out = Vec::new();
    // Key poses and roots at segment boundaries.
    let keys: Vec<Vec<(Pose, Root)>> = (0..=segments)
        .map(|k| sides.iter().map(|&s| (key_pose(&mut rng, subject, s, k), key_root(&mut rng))).collect())
        .collect();
    for seg in 0..segments {
        let split = if seg % TEST_EVERY == TEST_EVERY - 1 { Split::Test } else { Split::Train };
        for f in 0..frames_per_segment {
            let t = f as f32 / frames_per_segment as f32;
            let t = t * t * (3.0 - 2.0 * t);
            let hands = sides
                .iter()
                .enumerate()
                .map(|(i, &side)| {
                    let (a, ra) = &keys[seg][i];
                    let (b, rb) = &keys[seg + 1][i];
                    let mut pose = a.lerp(b, t);
                    pose.root = Root {
                        rotation: ra.rotation.slerp(rb.rotation, t),
                        translation: ra.translation.lerp(rb.translation, t),
                    };
                    // Centre the (rest) hand on the rig: the palm joint goes near the origin.
                    let sk = &subject.hand(side).expect("hand").skeleton;
                    // Slerp between two poses within limits can step just outside them.
                    pose.clamp_to_limits(sk);
                    let palm = pose.root.rotation * sk.rest_position[0];
                    let spread = if sides.len() == 2 {
                        if side == Side::Right {
                            -0.06
                        } else {
                            0.06
                        }
                    } else {
                        0.0
                    };
                    pose.root.translation += Vec3::new(spread, 0.0, 0.0) - palm;
                    SceneHand { side, pose }
                })
                .collect();
            out.push(SeqFrame { segment: seg, split, hands });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequences_are_seeded_within_limits_and_split_by_segment() {
        let s = Subject::default_subject();
        let a = generate(&s, &[Side::Right], 10, 4, 3);
        let b = generate(&s, &[Side::Right], 10, 4, 3);
        assert_eq!(a.len(), 40);
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.hands, y.hands);
        }
        let sk = &s.hands[0].skeleton;
        for f in &a {
            let mut p = f.hands[0].pose.clone();
            assert!(
                p.clamp_to_limits(sk).iter().all(|c| (c.value - c.bound).abs() < 0.5),
                "{:?}",
                p.clamp_to_limits(sk)
            );
            assert_eq!(f.split, if f.segment % 5 == 4 { Split::Test } else { Split::Train });
        }
        let test = a.iter().filter(|f| f.split == Split::Test).count();
        assert_eq!(test, 8);
        let two = generate(&s, &[Side::Right, Side::Left], 2, 3, 1);
        assert!(two.iter().all(|f| f.hands.len() == 2));
    }
}
