//! The browser viewer (`relit serve --web-listen`): a page and its script, built into the
//! binary, beside the same gRPC services over gRPC-Web on one HTTP/1.1 port.
//!
//! - `GET /`: the page (`web/index.html`); `GET /viewer.js`: its script (`web/viewer.js`,
//!   this project's own code: a protobuf codec for the messages it uses, gRPC-Web framing,
//!   a glTF reader and a WebGL2 skinned draw).
//! - `GET /scene.json`: what the page starts from: for one and for two hands, each hand's
//!   root and the front camera as an OpenXR view, and every pose preset's 26 local rotations
//!   per side (the server's own `Pose::preset`, so page and server agree on the motion).
//! - `POST /envmap/{format}`: an HDR upload for browsers (gRPC-Web has no client streaming,
//!   so `UploadEnvmap` is out of their reach): the body is the file, the reply
//!   `{"sha256", "width", "height"}` as `UploadEnvmap` gives it; the same checks and limit.
//! - `/relit.v1.Relit/*`, `/relit.v1.Jobs/*`, `/grpc.health.v1.Health/*`: gRPC-Web. The page
//!   streams with `Subscribe` and sends poses with `Push`.
//!
//! Where the server has a token, every route but the page and its script needs it
//! (`authorization: Bearer`); the page reads it from its URL (`/?token=…`).

use super::State;
use crate::math::Side;
use crate::scene::{arrange, camera_preset};
use crate::subject::pose::{Pose, PRESETS};
use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Path};
use axum::http::{header, HeaderMap, StatusCode};
use axum::routing::{get, post};
use std::sync::Arc;

/// The page.
pub const INDEX_HTML: &str = include_str!("web/index.html");
/// Its script.
pub const VIEWER_JS: &str = include_str!("web/viewer.js");

/// Largest upload, as `UploadEnvmap`'s.
const MAX_UPLOAD: usize = 64 << 20;

/// Pixels per side of the views `/scene.json` describes.
const VIEW_SIZE: u32 = 256;

/// `routes` (the gRPC services) with the page's own routes added.
pub fn routes(routes: tonic::service::Routes, state: Arc<State>, token: Option<String>) -> tonic::service::Routes {
    let scene = scene_json(&state);
    let (t1, t2) = (token.clone(), token);
    let router = routes
        .into_axum_router()
        .route("/", get(|| async { ([(header::CONTENT_TYPE, "text/html; charset=utf-8")], INDEX_HTML) }))
        .route("/viewer.js", get(|| async { ([(header::CONTENT_TYPE, "text/javascript; charset=utf-8")], VIEWER_JS) }))
        .route(
            "/scene.json",
            get(move |h: HeaderMap| {
                let (scene, ok) = (scene.clone(), authorised(&h, &t1));
                async move {
                    if !ok {
                        return (StatusCode::UNAUTHORIZED, [(header::CONTENT_TYPE, "text/plain")], "token".to_string());
                    }
                    (StatusCode::OK, [(header::CONTENT_TYPE, "application/json")], scene)
                }
            }),
        )
        .route(
            "/envmap/{format}",
            post(move |Path(format): Path<String>, h: HeaderMap, body: Bytes| {
                let (state, ok) = (state.clone(), authorised(&h, &t2));
                async move {
                    let json = [(header::CONTENT_TYPE, "application/json")];
                    if !ok {
                        let e = serde_json::json!({"error": "missing or wrong `authorization: Bearer` token"});
                        return (StatusCode::UNAUTHORIZED, json, e.to_string());
                    }
                    match state.upload(format.to_ascii_lowercase(), body.to_vec()).await {
                        Ok(r) => (
                            StatusCode::OK,
                            json,
                            serde_json::json!({"sha256": r.sha256, "width": r.width, "height": r.height}).to_string(),
                        ),
                        Err(s) => {
                            let code = match s.code() {
                                tonic::Code::ResourceExhausted => StatusCode::TOO_MANY_REQUESTS,
                                tonic::Code::Internal => StatusCode::INTERNAL_SERVER_ERROR,
                                _ => StatusCode::BAD_REQUEST,
                            };
                            (code, json, serde_json::json!({"error": s.message()}).to_string())
                        }
                    }
                }
            }),
        )
        .layer(DefaultBodyLimit::max(MAX_UPLOAD));
    tonic::service::Routes::from(router)
}

fn authorised(h: &HeaderMap, token: &Option<String>) -> bool {
    match token {
        None => true,
        Some(t) => h.get(header::AUTHORIZATION).is_some_and(|v| super::bearer_matches(v.as_bytes(), t)),
    }
}

/// `/scene.json` for the default subject (or the first loaded one).
fn scene_json(state: &State) -> String {
    let Some(subject) = state.subjects.iter().find(|s| s.name == "default").or(state.subjects.first()) else {
        return "{}".into();
    };
    let quat = |q: glam::Quat| [q.x, q.y, q.z, q.w];
    let mut layouts = serde_json::Map::new();
    for (name, sides) in [("right", vec![Side::Right]), ("both", vec![Side::Right, Side::Left])] {
        let sides: Vec<Side> = sides.into_iter().filter(|s| subject.hand(*s).is_some()).collect();
        if sides.is_empty() {
            continue;
        }
        let hands: Vec<(Side, Pose)> =
            sides.iter().map(|&s| (s, Pose::preset("relaxed", s).expect("a preset"))).collect();
        let scene = arrange(subject, &hands, 0.0);
        let Ok(cam) = camera_preset("front", subject, &scene, VIEW_SIZE, VIEW_SIZE) else { continue };
        let (_, rot, pos) = cam.world_from_cam.to_scale_rotation_translation();
        let tx = (VIEW_SIZE as f32 * 0.5) / cam.fx;
        let ty = (VIEW_SIZE as f32 * 0.5) / cam.fy;
        layouts.insert(
            name.into(),
            serde_json::json!({
                "hands": scene.iter().map(|h| serde_json::json!({
                    "side": h.side.name(),
                    "position": h.pose.root.translation.to_array(),
                    "orientation": quat(h.pose.root.rotation),
                })).collect::<Vec<_>>(),
                "view": {
                    "position": pos.to_array(),
                    "orientation": quat(rot),
                    "fov": {"left": -tx.atan(), "right": tx.atan(), "up": ty.atan(), "down": -ty.atan()},
                    "width": VIEW_SIZE,
                    "height": VIEW_SIZE,
                },
            }),
        );
    }
    let mut presets = serde_json::Map::new();
    for side in [Side::Right, Side::Left] {
        let mut m = serde_json::Map::new();
        for p in PRESETS {
            let pose = Pose::preset(p, side).expect("a preset");
            m.insert(p.into(), serde_json::json!(pose.local.iter().map(|q| quat(*q)).collect::<Vec<_>>()));
        }
        presets.insert(side.name().into(), m.into());
    }
    serde_json::json!({
        "subject": subject.name,
        "layouts": layouts,
        "presets": presets,
        "envmaps": ["sky", "sky:elev=10,azim=60", "studio", "random:seed=3", "uniform:1"],
        "knob_presets": ["fast", "balanced", "quality"],
    })
    .to_string()
}
