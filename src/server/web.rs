//! The browser viewer (`relit serve --web-listen`): a page and its script, built into the
//! binary, beside the same gRPC services over gRPC-Web on one HTTP/1.1 port.
//!
//! - `GET /`: the page (`web/index.html`); `GET /viewer.js`: its script (`web/viewer.js`, an
//!   ES module on three.js, protobuf-es and Connect's gRPC-Web transport).
//! - `GET /gen/…` and `GET /vendor/…` ([`MODULES`]): the modules it imports, built into the
//!   binary as checked in: the protobuf-es code generated from `proto/`
//!   (`web/gen/relit/v1/relit_pb.js`) and the vendored libraries (`web/vendor/`: three.js
//!   with GLTFLoader, protobuf-es with Connect's gRPC-Web transport, and IWER, the WebXR
//!   emulation runtime behind `?xr=emulate`). `npm run generate` in `src/server/web` writes
//!   both from `package.json`'s pinned versions; nothing is fetched at run time.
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
//! (`authorization: Bearer`); the page asks for it once and keeps it in the tab's
//! sessionStorage (never in the URL). `POST /envmap/*` also needs the header
//! `x-relit-upload` (no cross-site form can send it), and every route checks the `Host`
//! header against the names the listener answers to (DNS rebinding).

use super::refusal::Refusal;
use super::State;
use crate::frame::scene::{arrange, camera_preset};
use crate::math::Side;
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

/// The modules the page imports, by path: generated code and vendored libraries, as
/// checked in under `src/server/web/` (a test fails when a file there is missing here).
pub const MODULES: &[(&str, &str)] = &[
    ("/gen/relit/v1/relit_pb.js", include_str!("web/gen/relit/v1/relit_pb.js")),
    ("/vendor/three/three.core.js", include_str!("web/vendor/three/three.core.js")),
    ("/vendor/three/three.module.js", include_str!("web/vendor/three/three.module.js")),
    ("/vendor/three/addons/loaders/GLTFLoader.js", include_str!("web/vendor/three/addons/loaders/GLTFLoader.js")),
    (
        "/vendor/three/addons/utils/BufferGeometryUtils.js",
        include_str!("web/vendor/three/addons/utils/BufferGeometryUtils.js"),
    ),
    ("/vendor/three/addons/utils/SkeletonUtils.js", include_str!("web/vendor/three/addons/utils/SkeletonUtils.js")),
    ("/vendor/protobuf-es.js", include_str!("web/vendor/protobuf-es.js")),
    ("/vendor/iwer.js", include_str!("web/vendor/iwer.js")),
];

/// Largest upload, as `UploadEnvmap`'s.
const MAX_UPLOAD: usize = 64 << 20;

/// Pixels per side of the views `/scene.json` describes.
const VIEW_SIZE: u32 = 256;

/// The `Host` values a web listener on `addr` answers to: on a loopback address its own
/// `ip:port`, `localhost:port`, `127.0.0.1:port` and `[::1]:port`, plus `extra` (host or
/// host:port, `--web-allowed-host`); on any other address only `extra` and `addr` itself,
/// and nothing is checked when that leaves only an unspecified address (0.0.0.0: a token is
/// required there instead).
pub fn allowed_hosts(addr: std::net::SocketAddr, extra: &[String]) -> Vec<String> {
    let port = addr.port();
    let mut v: Vec<String> = extra.iter().map(|h| h.to_ascii_lowercase()).collect();
    if addr.ip().is_loopback() {
        v.extend([addr.to_string(), format!("localhost:{port}"), format!("127.0.0.1:{port}"), format!("[::1]:{port}")]);
    } else if !addr.ip().is_unspecified() {
        v.push(addr.to_string());
    } else if v.is_empty() {
        return Vec::new();
    }
    v
}

/// Refuse a request whose `Host` (or HTTP/2 `:authority`) is not one the listener answers to
/// (421), where there is a list to check against.
async fn check_host(
    axum::extract::State(allowed): axum::extract::State<Arc<Vec<String>>>,
    req: axum::extract::Request,
    next: axum::middleware::Next,
) -> axum::response::Response {
    use axum::response::IntoResponse;
    if !allowed.is_empty() {
        // HTTP/1.1 names the host in `Host`; HTTP/2 (a browser over TLS) in `:authority`,
        // which arrives as the URI's authority.
        let host = req
            .headers()
            .get(header::HOST)
            .and_then(|h| h.to_str().ok())
            .or_else(|| req.uri().authority().map(|a| a.as_str()))
            .unwrap_or("")
            .to_ascii_lowercase();
        let bare = host.rsplit_once(':').map_or(host.as_str(), |(h, _)| h);
        if !allowed.iter().any(|a| *a == host || *a == bare) {
            let msg = format!(
                "`Host` {host:?} is not a name this server answers to (`relit serve --web-allowed-host` adds one)"
            );
            return (StatusCode::MISDIRECTED_REQUEST, [(header::CONTENT_TYPE, "text/plain")], msg).into_response();
        }
    }
    next.run(req).await
}

/// `routes` (the gRPC services) with the page's own routes added, behind the `Host` check.
pub fn routes(
    routes: tonic::service::Routes,
    state: Arc<State>,
    token: Option<String>,
    hosts: Vec<String>,
) -> tonic::service::Routes {
    let scene = scene_json(&state);
    let (t1, t2) = (token.clone(), token);
    let mut router = routes.into_axum_router();
    for &(path, body) in MODULES {
        // The files change only with the binary: a day's caching, revalidated by a reload.
        router = router.route(
            path,
            get(move || async move {
                (
                    [
                        (header::CONTENT_TYPE, "text/javascript; charset=utf-8"),
                        (header::CACHE_CONTROL, "max-age=86400"),
                    ],
                    body,
                )
            }),
        );
    }
    let router = router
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
            post(move |Path(format): Path<String>, h: HeaderMap, ext: axum::http::Extensions, body: Bytes| {
                let (state, ok) = (state.clone(), authorised(&h, &t2));
                let peer = peer_ip(&ext);
                let marked = h.contains_key("x-relit-upload");
                async move {
                    let json = [(header::CONTENT_TYPE, "application/json")];
                    if !ok {
                        let e = serde_json::json!({"error": "missing or wrong `authorization: Bearer` token"});
                        return (StatusCode::UNAUTHORIZED, json, e.to_string());
                    }
                    if !marked {
                        let e = serde_json::json!({"error": "POST /envmap needs the header `x-relit-upload: 1` (no cross-site form can send it)"});
                        return (StatusCode::FORBIDDEN, json, e.to_string());
                    }
                    match state.upload(format.to_ascii_lowercase(), body.to_vec(), peer).await {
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
        // An unknown path: UNIMPLEMENTED for a gRPC(-Web) call, as tonic answers it, and a plain
        // 404 for anything else (tonic's own fallback answers every request as gRPC, so a
        // browser asking for a missing page got 200 with an empty body).
        .fallback(|h: HeaderMap| async move {
            let grpc = h
                .get(header::CONTENT_TYPE)
                .and_then(|v| v.to_str().ok())
                .is_some_and(|c| c.starts_with("application/grpc"));
            use axum::response::IntoResponse;
            if grpc {
                Refusal::Unimplemented.status("no such method").into_http::<axum::body::Body>()
            } else {
                (StatusCode::NOT_FOUND, [(header::CONTENT_TYPE, "text/plain")], "not found").into_response()
            }
        })
        .layer(DefaultBodyLimit::max(MAX_UPLOAD))
        .layer(axum::middleware::from_fn_with_state(Arc::new(hosts), check_host));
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

/// The client's address as the transport recorded it (plain or TLS), for the per-client
/// limits the gRPC routes apply by `remote_addr`.
fn peer_ip(ext: &axum::http::Extensions) -> Option<std::net::IpAddr> {
    use tonic::transport::server::{TcpConnectInfo, TlsConnectInfo};
    ext.get::<TcpConnectInfo>()
        .and_then(|i| i.remote_addr())
        .or_else(|| ext.get::<TlsConnectInfo<TcpConnectInfo>>().and_then(|i| i.get_ref().remote_addr()))
        .map(|a| a.ip())
}

#[cfg(test)]
mod tests {
    use super::allowed_hosts;

    /// Every module under `web/gen` and `web/vendor` is served, and nothing served is missing.
    #[test]
    fn every_generated_and_vendored_module_is_served() {
        fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
            for e in std::fs::read_dir(dir).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    walk(&p, out);
                } else if p.extension().is_some_and(|x| x == "js") {
                    out.push(p);
                }
            }
        }
        let web = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/server/web");
        let mut files = Vec::new();
        for d in ["gen", "vendor"] {
            walk(&web.join(d), &mut files);
        }
        let mut on_disk: Vec<String> =
            files.iter().map(|p| format!("/{}", p.strip_prefix(&web).unwrap().to_string_lossy())).collect();
        on_disk.sort();
        let mut served: Vec<String> = super::MODULES.iter().map(|(p, _)| p.to_string()).collect();
        served.sort();
        assert_eq!(on_disk, served, "src/server/web's modules against web::MODULES");
        for (p, body) in super::MODULES {
            assert_eq!(*body, std::fs::read_to_string(web.join(&p[1..])).unwrap(), "{p}");
        }
        // vendor/ was written from the versions package.json pins (vendor.mjs records them).
        let pkg: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(web.join("package.json")).unwrap()).unwrap();
        let record = std::fs::read_to_string(web.join("vendor/README.md")).unwrap();
        for (lib, row) in [
            ("three", "| three/ |"),
            ("@bufbuild/protobuf", "| protobuf-es.js |"),
            ("@connectrpc/connect", "| protobuf-es.js |"),
            ("@connectrpc/connect-web", "| protobuf-es.js |"),
            ("iwer", "| iwer.js |"),
        ] {
            let pinned = pkg["devDependencies"][lib].as_str().unwrap_or_else(|| panic!("{lib} pinned in package.json"));
            let line =
                record.lines().find(|l| l.starts_with(row)).unwrap_or_else(|| panic!("{row} in vendor/README.md"));
            assert!(
                line.contains(pinned),
                "vendor/ holds {line:?}, package.json pins {lib} {pinned}: npm run generate"
            );
        }
    }

    #[test]
    fn a_loopback_listener_answers_to_its_local_names_only() {
        let a: std::net::SocketAddr = "127.0.0.1:8080".parse().unwrap();
        let h = allowed_hosts(a, &[]);
        for ok in ["127.0.0.1:8080", "localhost:8080", "[::1]:8080"] {
            assert!(h.iter().any(|x| x == ok), "{ok} in {h:?}");
        }
        assert!(!h.iter().any(|x| x.contains("evil")));
        let h = allowed_hosts(a, &["Viewer.Example".into()]);
        assert!(h.iter().any(|x| x == "viewer.example"), "{h:?}");
        // 0.0.0.0 without names: no list (a token is required there).
        assert!(allowed_hosts("0.0.0.0:8080".parse().unwrap(), &[]).is_empty());
        assert_eq!(allowed_hosts("0.0.0.0:8080".parse().unwrap(), &["relit.example".into()]), vec!["relit.example"]);
    }
}
