//! Skinned glTF 2.0 hands: import (.glb or .gltf with embedded/data-URI/relative buffers)
//! and export of our own hands as .glb.
//!
//! Import needs POSITION, NORMAL, TEXCOORD_0 (in [0,1]), JOINTS_0, WEIGHTS_0 on triangle
//! primitives of a skinned mesh node, and a skin whose joints name the hand joints in OpenXR
//! (`XR_HAND_JOINT_INDEX_PROXIMAL_EXT`), WebXR (`index-finger-phalanx-proximal`) or snake
//! case (`index_proximal`) form. WebXR has no palm joint: it is placed at the middle of the
//! middle metacarpal. Vertices bound to extra bones (a forearm, say) move to the nearest
//! hand-joint ancestor. The hand is moved into subject space (wrist at the origin, fingers
//! −Z, back of the hand +Y). The fine mesh is the imported mesh itself; the material is the
//! uniform skin (textures are not read).

use super::material::Material;
use super::mesh::Mesh;
use super::skeleton::{joint_by_name, rest_frames, Skeleton, FINGERS, JOINT_COUNT, JOINT_NAMES, PALM, PARENTS, WRIST};
use super::{HandModel, Subject};
use crate::math::Side;
use glam::{Mat3, Mat4, Quat, Vec2, Vec3};
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    #[error("cannot read {path}: {msg}")]
    Io { path: String, msg: String },
    #[error("not a valid glTF 2.0 file: {0}")]
    Parse(String),
    #[error("glTF: {0}")]
    Invalid(String),
    #[error("glTF: mesh primitive {primitive} has no {attribute} attribute")]
    MissingAttribute { primitive: usize, attribute: &'static str },
    #[error("glTF: skin is missing hand joints {0:?}")]
    MissingJoints(Vec<&'static str>),
}

impl GltfError {
    /// Stable snake_case kind of the error (the metric label).
    pub fn kind(&self) -> &'static str {
        match self {
            GltfError::Io { .. } => "io",
            GltfError::Parse { .. } => "parse",
            GltfError::Invalid { .. } => "invalid",
            GltfError::MissingAttribute { .. } => "missing_attribute",
            GltfError::MissingJoints { .. } => "missing_joints",
        }
    }
}

fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let val = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        } as u32)
    };
    let bytes: Vec<u8> = s.bytes().filter(|c| !c.is_ascii_whitespace() && *c != b'=').collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let mut acc = 0u32;
        for (i, &c) in chunk.iter().enumerate() {
            acc |= val(c)? << (18 - 6 * i);
        }
        let n = chunk.len();
        if n < 2 {
            return None;
        }
        out.push((acc >> 16) as u8);
        if n > 2 {
            out.push((acc >> 8) as u8);
        }
        if n > 3 {
            out.push(acc as u8);
        }
    }
    Some(out)
}

/// Import a skinned hand from a .glb / .gltf file.
pub fn import(path: &Path, side: Option<Side>) -> Result<Subject, GltfError> {
    let bytes =
        std::fs::read(path).map_err(|e| GltfError::Io { path: path.display().to_string(), msg: e.to_string() })?;
    import_bytes(&bytes, path.parent(), side)
}

pub fn import_bytes(bytes: &[u8], base: Option<&Path>, side: Option<Side>) -> Result<Subject, GltfError> {
    // gltf-json 1.4's validation indexes a primitive's POSITION accessor without checking
    // it exists, and panics on such a file (found by `fuzz/`, the gltf target; the input is
    // in its corpus): the primitives' accessor indices are checked first, and a panic left in
    // the parser is still a malformed file, not a crash of the importer.
    let unchecked = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| GltfError::Parse(e.to_string()))?;
    let json = unchecked.document.as_json();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let refs = prim.attributes.values().chain(prim.indices.as_ref());
            if let Some(a) = refs.map(|a| a.value()).find(|&a| a >= json.accessors.len()) {
                return Err(GltfError::Invalid(format!(
                    "meshes[{m}].primitives[{p}] refers to accessor {a}, the file has {}",
                    json.accessors.len()
                )));
            }
        }
    }
    let parsed = std::panic::catch_unwind(|| gltf::Gltf::from_slice(bytes))
        .map_err(|_| GltfError::Parse("malformed glTF: the parser gave up on it".into()))?;
    let g = parsed.map_err(|e| GltfError::Parse(e.to_string()))?;
    let doc = &g.document;
    let mut buffers = Vec::new();
    for b in doc.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => g
                .blob
                .clone()
                .ok_or_else(|| GltfError::Invalid("buffer refers to a missing GLB binary chunk".into()))?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (_, b64) = rest.split_once(";base64,").ok_or_else(|| {
                        GltfError::Invalid(format!("buffer {}: only base64 data URIs are supported", b.index()))
                    })?;
                    base64_decode(b64).ok_or_else(|| GltfError::Invalid(format!("buffer {}: bad base64", b.index())))?
                } else {
                    if uri.contains("..") || uri.starts_with('/') || uri.contains("://") {
                        return Err(GltfError::Invalid(format!(
                            "buffer {}: uri {uri:?} must be a relative file beside the .gltf",
                            b.index()
                        )));
                    }
                    let p = base.unwrap_or(Path::new(".")).join(uri);
                    std::fs::read(&p)
                        .map_err(|e| GltfError::Io { path: p.display().to_string(), msg: e.to_string() })?
                }
            }
        };
        if data.len() < b.length() {
            return Err(GltfError::Invalid(format!(
                "buffer {} holds {} bytes, declares {}",
                b.index(),
                data.len(),
                b.length()
            )));
        }
        buffers.push(data);
    }
    let node = doc
        .nodes()
        .find(|n| n.mesh().is_some() && n.skin().is_some())
        .ok_or_else(|| GltfError::Invalid("no node with both a mesh and a skin".into()))?;
    let skin = node.skin().unwrap();
    let mesh = node.mesh().unwrap();
    // Skin joints → hand joints.
    let joint_nodes: Vec<gltf::Node> = skin.joints().collect();
    let mut parent_of = vec![None; doc.nodes().len()];
    for n in doc.nodes() {
        for c in n.children() {
            parent_of[c.index()] = Some(n.index());
        }
    }
    let mapped: Vec<Option<usize>> = joint_nodes.iter().map(|n| n.name().and_then(joint_by_name)).collect();
    let side = side.unwrap_or_else(|| {
        let names: String =
            joint_nodes.iter().filter_map(|n| n.name()).collect::<Vec<_>>().join(" ").to_ascii_lowercase();
        if names.contains("left") || names.contains("_l ") || names.starts_with("l_") {
            Side::Left
        } else {
            Side::Right
        }
    });
    if let Some(a) = skin.inverse_bind_matrices() {
        use gltf::accessor::{DataType as D, Dimensions as N};
        check_accessor(&a, "skin inverseBindMatrices", &[D::F32], N::Mat4)?;
    }
    let reader = skin.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
    let ibms: Vec<Mat4> = match reader.read_inverse_bind_matrices() {
        Some(it) => it.map(|m| Mat4::from_cols_array_2d(&m)).collect(),
        None => vec![Mat4::IDENTITY; joint_nodes.len()],
    };
    if ibms.len() != joint_nodes.len() {
        return Err(GltfError::Invalid(format!(
            "skin has {} joints but {} inverse bind matrices",
            joint_nodes.len(),
            ibms.len()
        )));
    }
    let mut pos = [None::<Vec3>; JOINT_COUNT];
    for (k, m) in mapped.iter().enumerate() {
        if let Some(j) = m {
            let bind = ibms[k].inverse();
            if !bind.is_finite() {
                return Err(GltfError::Invalid(format!(
                    "joint {:?}: inverse bind matrix is singular",
                    joint_nodes[k].name()
                )));
            }
            pos[*j] = Some(bind.w_axis.truncate());
        }
    }
    if pos[PALM].is_none() {
        if let (Some(a), Some(b)) = (pos[FINGERS[1]], pos[FINGERS[1] + 1]) {
            pos[PALM] = Some((a + b) * 0.5);
        }
    }
    let missing: Vec<&str> = (0..JOINT_COUNT).filter(|&j| pos[j].is_none()).map(|j| JOINT_NAMES[j]).collect();
    if !missing.is_empty() {
        return Err(GltfError::MissingJoints(missing));
    }
    let pos: [Vec3; JOINT_COUNT] = std::array::from_fn(|j| pos[j].unwrap());
    // Skin joint k → hand joint, through ancestors for unmapped bones.
    let mut remap = vec![0u16; joint_nodes.len()];
    for (k, n) in joint_nodes.iter().enumerate() {
        let mut cur = Some(n.index());
        let mut found = None;
        while let Some(c) = cur {
            if let Some(kk) = joint_nodes.iter().position(|jn| jn.index() == c) {
                if let Some(j) = mapped[kk] {
                    found = Some(j);
                    break;
                }
            }
            cur = parent_of[c];
        }
        remap[k] = match found {
            Some(j) => j as u16,
            None => WRIST as u16, // bones above the wrist (forearm) follow the wrist
        };
    }
    // Subject-space frame from the skeleton.
    let w = pos[WRIST];
    let f = (pos[FINGERS[1] + 1] - w).normalize();
    let across = match side {
        Side::Right => pos[FINGERS[3] + 1] - pos[FINGERS[0] + 1],
        Side::Left => pos[FINGERS[0] + 1] - pos[FINGERS[3] + 1],
    };
    let z = -f;
    let x = (across - z * z.dot(across)).normalize();
    if !x.is_finite() || !z.is_finite() {
        return Err(GltfError::Invalid("hand joints are degenerate (coincident knuckles or wrist)".into()));
    }
    let r = Mat3::from_cols(x, z.cross(x), z);
    let to_subject = |p: Vec3| r.transpose() * (p - w);
    let mut m = Mesh::default();
    let mut seen: Vec<(Vec<Option<usize>>, u32)> = Vec::new();
    for (pi, prim) in mesh.primitives().enumerate() {
        if prim.mode() != gltf::mesh::Mode::Triangles {
            return Err(GltfError::Invalid(format!(
                "mesh primitive {pi}: mode {:?}, only triangles are supported",
                prim.mode()
            )));
        }
        // The gltf crate's readers hit `unreachable!` on a component type the spec does not
        // allow for an attribute (found by the gltf fuzz target): check each one first.
        {
            use gltf::accessor::{DataType as D, Dimensions as N};
            use gltf::mesh::Semantic as S;
            let allowed: [(S, &str, &[D], N); 5] = [
                (S::Positions, "POSITION", &[D::F32], N::Vec3),
                (S::Normals, "NORMAL", &[D::F32], N::Vec3),
                (S::TexCoords(0), "TEXCOORD_0", &[D::U8, D::U16, D::F32], N::Vec2),
                (S::Joints(0), "JOINTS_0", &[D::U8, D::U16], N::Vec4),
                (S::Weights(0), "WEIGHTS_0", &[D::U8, D::U16, D::F32], N::Vec4),
            ];
            for (sem, name, types, dims) in allowed {
                if let Some(a) = prim.get(&sem) {
                    check_accessor(&a, &format!("mesh primitive {pi}: {name}"), types, dims)?;
                }
            }
            if let Some(a) = prim.indices() {
                check_accessor(&a, &format!("mesh primitive {pi}: indices"), &[D::U8, D::U16, D::U32], N::Scalar)?;
            }
        }
        let rd = prim.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
        let miss = |attribute| GltfError::MissingAttribute { primitive: pi, attribute };
        let p: Vec<Vec3> = rd.read_positions().ok_or(miss("POSITION"))?.map(Vec3::from_array).collect();
        let n: Vec<Vec3> = rd.read_normals().ok_or(miss("NORMAL"))?.map(Vec3::from_array).collect();
        let uv: Vec<Vec2> = rd.read_tex_coords(0).ok_or(miss("TEXCOORD_0"))?.into_f32().map(Vec2::from_array).collect();
        let jn: Vec<[u16; 4]> = rd.read_joints(0).ok_or(miss("JOINTS_0"))?.into_u16().collect();
        let wt: Vec<[f32; 4]> = rd.read_weights(0).ok_or(miss("WEIGHTS_0"))?.into_f32().collect();
        let nv = p.len();
        for (name, len) in
            [("NORMAL", n.len()), ("TEXCOORD_0", uv.len()), ("JOINTS_0", jn.len()), ("WEIGHTS_0", wt.len())]
        {
            if len != nv {
                return Err(GltfError::Invalid(format!(
                    "mesh primitive {pi}: {name} has {len} entries, POSITION {nv}"
                )));
            }
        }
        // Primitives that share their vertex accessors (one per part, say) share vertices.
        let acc_key: Vec<Option<usize>> = ["POSITION", "NORMAL", "TEXCOORD_0", "JOINTS_0", "WEIGHTS_0"]
            .iter()
            .map(|a| prim.attributes().find(|(s, _)| s.to_string() == *a).map(|(_, acc)| acc.index()))
            .collect();
        let shared = seen.iter().find(|(k, _)| *k == acc_key).map(|(_, b)| *b);
        let base = shared.unwrap_or(m.positions.len() as u32);
        if shared.is_none() {
            seen.push((acc_key, base));
        }
        for i in (0..nv).filter(|_| shared.is_none()) {
            if !p[i].is_finite() || !n[i].is_finite() {
                return Err(GltfError::Invalid(format!("mesh primitive {pi}: vertex {i} is not finite")));
            }
            if !uv[i].is_finite() || uv[i].min_element() < 0.0 || uv[i].max_element() > 1.0 {
                return Err(GltfError::Invalid(format!(
                    "mesh primitive {pi}: TEXCOORD_0 of vertex {i} is {:?}, must lie in [0,1]",
                    uv[i]
                )));
            }
            m.positions.push(to_subject(p[i]));
            m.normals.push((r.transpose() * n[i]).normalize_or(Vec3::Y));
            m.uvs.push(uv[i]);
            let mut jj = [0u16; 4];
            let mut ww = wt[i];
            for k in 0..4 {
                let sj = jn[i][k] as usize;
                if sj >= remap.len() {
                    if ww[k] > 0.0 {
                        return Err(GltfError::Invalid(format!(
                            "mesh primitive {pi}: vertex {i} uses joint {sj}, the skin has {}",
                            remap.len()
                        )));
                    }
                    ww[k] = 0.0;
                } else {
                    jj[k] = remap[sj];
                }
            }
            let s: f32 = ww.iter().sum();
            if s.is_nan() || s <= 1e-6 || ww.iter().any(|x| *x < 0.0 || !x.is_finite()) {
                return Err(GltfError::Invalid(format!("mesh primitive {pi}: vertex {i} has weights {:?}", wt[i])));
            }
            m.joints.push(jj);
            m.weights.push(ww.map(|x| x / s));
        }
        let idx: Vec<u32> = match rd.read_indices() {
            Some(it) => it.into_u32().collect(),
            None => (0..nv as u32).collect(),
        };
        if !idx.len().is_multiple_of(3) {
            return Err(GltfError::Invalid(format!("mesh primitive {pi}: {} indices, not a multiple of 3", idx.len())));
        }
        for t in idx.chunks(3) {
            if t.iter().any(|&k| k as usize >= nv) {
                return Err(GltfError::Invalid(format!("mesh primitive {pi}: index {t:?} beyond {nv} vertices")));
            }
            m.triangles.push([base + t[0], base + t[1], base + t[2]]);
            m.tri_part.push(pi.min(255) as u8);
        }
    }
    m.check().map_err(|e| GltfError::Invalid(e.0))?;
    let spos: [Vec3; JOINT_COUNT] = std::array::from_fn(|j| to_subject(pos[j]));
    let default = Skeleton::default_hand(side);
    let scale = spos[WRIST].distance(spos[FINGERS[1] + 4]) / default.length();
    let skeleton = Skeleton {
        side,
        rest_position: spos.to_vec(),
        rest_rotation: rest_frames(&spos, side).to_vec(),
        radius: default.radius.iter().map(|r| r * scale).collect(),
        limits: default.limits.clone(),
    };
    Ok(Subject {
        name: "imported".into(),
        hands: vec![HandModel { skeleton, fine: m.clone(), coarse: m, material: Material::uniform() }],
    })
}

/// Each vertex's UV chart as (u min, v min, u max, v max): the bounds of the connected piece
/// of the UV layout (triangles sharing vertices) it belongs to. Exported as the custom
/// attribute `_CHART`, so that a client sampling a texture of this layout can clamp its
/// lookups inside the chart: charts abut in the atlas, and bilinear filtering at a chart's
/// edge would otherwise blend in its neighbour's texels (seams along the fingers).
pub fn chart_rects(m: &Mesh) -> Vec<[f32; 4]> {
    let n = m.positions.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for t in &m.triangles {
        for k in 1..3 {
            let (a, b) = (root(&mut parent, t[0] as usize), root(&mut parent, t[k] as usize));
            parent[a] = b;
        }
    }
    let mut rect = vec![[f32::MAX, f32::MAX, f32::MIN, f32::MIN]; n];
    for i in 0..n {
        let r = root(&mut parent, i);
        let uv = m.uvs[i];
        let e = &mut rect[r];
        *e = [e[0].min(uv.x), e[1].min(uv.y), e[2].max(uv.x), e[3].max(uv.y)];
    }
    (0..n).map(|i| rect[root(&mut parent, i)]).collect()
}

/// Export a hand as a skinned binary glTF with OpenXR joint names.
pub fn export_glb(hand: &HandModel) -> Vec<u8> {
    let m = &hand.coarse;
    let sk = &hand.skeleton;
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut push = |bytes: &[u8], target: Option<u32>| {
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let off = bin.len();
        bin.extend_from_slice(bytes);
        let mut v = serde_json::json!({"buffer": 0, "byteOffset": off, "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = t.into();
        }
        views.push(v);
        views.len() - 1
    };
    let v_pos = push(bytemuck::cast_slice(&m.positions), Some(34962));
    let v_nrm = push(bytemuck::cast_slice(&m.normals), Some(34962));
    let v_uv = push(bytemuck::cast_slice(&m.uvs), Some(34962));
    let v_j = push(bytemuck::cast_slice(&m.joints), Some(34962));
    let v_w = push(bytemuck::cast_slice(&m.weights), Some(34962));
    let v_chart = push(bytemuck::cast_slice(&chart_rects(m)), Some(34962));
    // One primitive per part, so that an import keeps the parts apart (their solids overlap).
    let mut parts: Vec<u8> = m.tri_part.clone();
    parts.sort_unstable();
    parts.dedup();
    let part_views: Vec<(usize, usize)> = parts
        .iter()
        .map(|&p| {
            let tris: Vec<[u32; 3]> =
                m.triangles.iter().zip(&m.tri_part).filter(|(_, q)| **q == p).map(|(t, _)| *t).collect();
            (push(bytemuck::cast_slice(&tris), Some(34963)), tris.len() * 3)
        })
        .collect();
    let ibm: Vec<[f32; 16]> = (0..JOINT_COUNT)
        .map(|j| Mat4::from_rotation_translation(sk.rest_rotation[j], sk.rest_position[j]).inverse().to_cols_array())
        .collect();
    let v_ibm = push(bytemuck::cast_slice(&ibm), None);
    let (lo, hi) =
        m.positions.iter().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(a, b), p| (a.min(*p), b.max(*p)));
    let nv = m.positions.len();
    let mut accessors = serde_json::json!([
        {"bufferView": v_pos, "componentType": 5126, "count": nv, "type": "VEC3", "min": lo.to_array(), "max": hi.to_array()},
        {"bufferView": v_nrm, "componentType": 5126, "count": nv, "type": "VEC3"},
        {"bufferView": v_uv, "componentType": 5126, "count": nv, "type": "VEC2"},
        {"bufferView": v_j, "componentType": 5123, "count": nv, "type": "VEC4"},
        {"bufferView": v_w, "componentType": 5126, "count": nv, "type": "VEC4"},
        {"bufferView": v_ibm, "componentType": 5126, "count": JOINT_COUNT, "type": "MAT4"},
        {"bufferView": v_chart, "componentType": 5126, "count": nv, "type": "VEC4"},
    ]);
    let mut primitives = Vec::new();
    for (view, count) in part_views {
        let acc = accessors.as_array().map(|a| a.len()).unwrap_or(0);
        accessors
            .as_array_mut()
            .expect("array")
            .push(serde_json::json!({"bufferView": view, "componentType": 5125, "count": count, "type": "SCALAR"}));
        primitives.push(serde_json::json!({"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "JOINTS_0": 3, "WEIGHTS_0": 4, "_CHART": 6}, "indices": acc}));
    }
    let mut nodes = vec![serde_json::json!({"name": format!("{}_hand", sk.side.name()), "mesh": 0, "skin": 0})];
    for j in 0..JOINT_COUNT {
        let (q, t): (Quat, Vec3) = sk.rest_local(j);
        let children: Vec<usize> = (0..JOINT_COUNT).filter(|&c| PARENTS[c] == Some(j)).map(|c| c + 1).collect();
        let mut n = serde_json::json!({
            "name": format!("XR_HAND_JOINT_{}_EXT", JOINT_NAMES[j].to_ascii_uppercase()),
            "translation": t.to_array(),
            "rotation": q.to_array(),
        });
        if !children.is_empty() {
            n["children"] = children.into();
        }
        nodes.push(n);
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": "relit"},
        "scene": 0,
        "scenes": [{"nodes": [0, WRIST + 1]}],
        "nodes": nodes,
        "meshes": [{"primitives": primitives}],
        "skins": [{"joints": (1..=JOINT_COUNT).collect::<Vec<_>>(), "inverseBindMatrices": 5, "skeleton": WRIST + 1}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}],
    });
    let mut js = serde_json::to_vec(&json).expect("json");
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// Check an accessor before any of the gltf crate's readers iterates it (they assume, with
/// debug assertions only, what a hostile file need not hold): its component type and
/// dimensions are among those `what` allows, it is dense (no sparse storage), it has at least
/// one element and a buffer view, the view's stride holds an element, and every element it
/// reads lies inside the view.
fn check_accessor(
    a: &gltf::Accessor,
    what: &str,
    types: &[gltf::accessor::DataType],
    dims: gltf::accessor::Dimensions,
) -> Result<(), GltfError> {
    let bad = |msg: String| Err(GltfError::Invalid(format!("{what}: {msg}")));
    if !types.contains(&a.data_type()) || a.dimensions() != dims {
        return bad(format!("must be {dims:?} of {types:?}, got {:?} of {:?}", a.dimensions(), a.data_type()));
    }
    if a.sparse().is_some() {
        return bad("sparse accessors are not supported".into());
    }
    let (count, size) = (a.count(), a.size());
    if count == 0 {
        return bad("count must be at least 1, got 0".into());
    }
    let Some(view) = a.view() else { return bad("has no buffer view".into()) };
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return bad(format!("byteStride must be at least its element size {size}, got {stride}"));
    }
    let end = stride.checked_mul(count - 1).and_then(|x| x.checked_add(size)).and_then(|x| x.checked_add(a.offset()));
    match end {
        Some(end) if end <= view.length() => Ok(()),
        _ => bad(format!(
            "{count} elements of {size} bytes every {stride} from byte {} do not fit its {}-byte buffer view",
            a.offset(),
            view.length()
        )),
    }
}
