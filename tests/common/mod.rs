#![allow(dead_code)]
use glam::{Quat, Vec3, Vec3A};
use relit::envmap::{Envmap, LightGrid};
use relit::features::shading::ShadingGrid;
use relit::frame::{Knobs, Prepared, Renderer, SceneHand, Timings};
use relit::math::Side;
use relit::subject::pose::{Pose, Root};
use relit::subject::{Subject, Tier};
use std::sync::{Arc, OnceLock};

pub fn subject() -> Arc<Subject> {
    static S: OnceLock<Arc<Subject>> = OnceLock::new();
    S.get_or_init(|| Arc::new(Subject::default_subject())).clone()
}

pub fn prepared(tier: Tier) -> Arc<Prepared> {
    static L: OnceLock<Arc<Prepared>> = OnceLock::new();
    static T: OnceLock<Arc<Prepared>> = OnceLock::new();
    let cell = match tier {
        Tier::Lite => &L,
        Tier::Tiny => &T,
        Tier::Paper => panic!("paper tier is too slow for tests"),
    };
    cell.get_or_init(|| Arc::new(Prepared::new(subject(), tier))).clone()
}

pub fn hand(side: Side, preset: &str, rotation: Quat, translation: Vec3) -> SceneHand {
    let mut pose = Pose::preset(preset, side).unwrap();
    pose.root = Root { rotation, translation };
    SceneHand { side, pose }
}

pub fn grid(env: &Envmap, yaw: f32, ns: usize) -> (LightGrid, ShadingGrid) {
    let g = LightGrid::from_envmap(env, 16, 32, yaw, ns);
    let s = ShadingGrid::new(&g);
    (g, s)
}

/// Per-vertex features for a scene; returns one Vec per scene hand.
pub fn features(
    scene: &[SceneHand],
    env: &Envmap,
    yaw: f32,
    eye: Vec3A,
    knobs: Knobs,
) -> Vec<Vec<[f32; relit::features::PLANES]>> {
    let (g, s) = grid(env, yaw, knobs.spec_sub);
    let mut r = Renderer::new(prepared(Tier::Lite), knobs);
    let mut t = Timings::default();
    let idx = r.features(scene, &g, &s, eye, &mut t).unwrap().idx;
    idx.iter().map(|&i| r.vertex_features(i).to_vec()).collect()
}
