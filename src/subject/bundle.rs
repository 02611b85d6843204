//! Subject bundles on disk: `subject.json` (manifest: format, version, hands with skeletons
//! and material parameters, SHA-256 of every data file) plus safetensors files holding the
//! mesh and material arrays. Loading checks every hash, dtype, shape and index and refuses
//! the whole bundle on the first problem; it never returns half a subject. Writing goes to
//! a temporary directory renamed into place.

use super::material::Material;
use super::mesh::Mesh;
use super::skeleton::{JointLimits, Skeleton, JOINT_COUNT};
use super::{HandModel, Subject};
use crate::math::Side;
use glam::{Quat, Vec2, Vec3};
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub const FORMAT: &str = "relit-subject";
pub const VERSION: u32 = 1;

#[derive(Debug, thiserror::Error)]
pub enum BundleError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: manifest is not valid: {msg}")]
    Manifest { path: PathBuf, msg: String },
    #[error("{file}: sha256 is {got}, the manifest says {want}")]
    Hash { file: String, got: String, want: String },
    #[error("{file}: tensor `{tensor}`: {msg}")]
    Tensor { file: String, tensor: String, msg: String },
    #[error("{file}: {msg}")]
    Invalid { file: String, msg: String },
    #[error("{path} already exists; choose a new directory")]
    Exists { path: PathBuf },
}

impl BundleError {
    /// Stable snake_case kind of the error (the metric label).
    pub fn kind(&self) -> &'static str {
        match self {
            BundleError::Io { .. } => "io",
            BundleError::Manifest { .. } => "manifest",
            BundleError::Hash { .. } => "hash",
            BundleError::Tensor { .. } => "tensor",
            BundleError::Invalid { .. } => "invalid",
            BundleError::Exists { .. } => "exists",
        }
    }
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    format: String,
    version: u32,
    name: String,
    hands: Vec<HandEntry>,
    sha256: BTreeMap<String, String>,
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct HandEntry {
    side: Side,
    skeleton: SkeletonJson,
    coarse: String,
    fine: String,
    material: String,
    subsurface_color: [f32; 3],
    mean_free_path: f32,
    f0: f32,
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SkeletonJson {
    rest_position: Vec<[f32; 3]>,
    rest_rotation: Vec<[f32; 4]>,
    radius: Vec<f32>,
    limits: Vec<JointLimits>,
}

fn hex(d: &[u8]) -> String {
    d.iter().map(|b| format!("{b:02x}")).collect()
}

fn mesh_tensors(m: &Mesh) -> Result<Vec<u8>, safetensors::SafeTensorError> {
    let v = m.positions.len();
    let t = m.triangles.len();
    let views = vec![
        ("positions", Dtype::F32, vec![v, 3], bytemuck::cast_slice::<Vec3, u8>(&m.positions).to_vec()),
        ("normals", Dtype::F32, vec![v, 3], bytemuck::cast_slice::<Vec3, u8>(&m.normals).to_vec()),
        ("uvs", Dtype::F32, vec![v, 2], bytemuck::cast_slice::<Vec2, u8>(&m.uvs).to_vec()),
        ("joints", Dtype::U16, vec![v, 4], bytemuck::cast_slice::<[u16; 4], u8>(&m.joints).to_vec()),
        ("weights", Dtype::F32, vec![v, 4], bytemuck::cast_slice::<[f32; 4], u8>(&m.weights).to_vec()),
        ("triangles", Dtype::U32, vec![t, 3], bytemuck::cast_slice::<[u32; 3], u8>(&m.triangles).to_vec()),
        ("tri_part", Dtype::U8, vec![t], m.tri_part.clone()),
    ];
    serialize(views)
}

fn serialize(views: Vec<(&str, Dtype, Vec<usize>, Vec<u8>)>) -> Result<Vec<u8>, safetensors::SafeTensorError> {
    let tv: Vec<(String, TensorView)> = views
        .iter()
        .map(|(n, d, s, b)| TensorView::new(*d, s.clone(), b).map(|t| (n.to_string(), t)))
        .collect::<Result<_, _>>()?;
    safetensors::serialize(tv, None)
}

fn material_tensors(m: &Material) -> Result<Vec<u8>, safetensors::SafeTensorError> {
    serialize(vec![
        ("albedo", Dtype::F32, vec![m.res, m.res, 3], bytemuck::cast_slice::<[f32; 3], u8>(&m.albedo).to_vec()),
        ("roughness", Dtype::F32, vec![m.res, m.res], bytemuck::cast_slice::<f32, u8>(&m.roughness).to_vec()),
    ])
}

/// Write a subject bundle into `dir` (which must not exist yet).
pub fn write(subject: &Subject, dir: &Path) -> Result<(), BundleError> {
    if dir.exists() {
        return Err(BundleError::Exists { path: dir.into() });
    }
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| BundleError::Io { path, source }
    };
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(io(&tmp))?;
    let mut sha = BTreeMap::new();
    let mut hands = Vec::new();
    let enc = |file: &str| {
        let file = file.to_string();
        move |msg| BundleError::Invalid { file, msg }
    };
    for h in &subject.hands {
        let side = h.side().name();
        let files = [
            (format!("{side}.coarse.safetensors"), mesh_tensors(&h.coarse)),
            (format!("{side}.fine.safetensors"), mesh_tensors(&h.fine)),
            (format!("{side}.material.safetensors"), material_tensors(&h.material)),
        ];
        for (f, bytes) in &files {
            let bytes = bytes.as_ref().map_err(|e| enc(f)(e.to_string()))?;
            std::fs::write(tmp.join(f), bytes).map_err(io(&tmp.join(f)))?;
            sha.insert(f.clone(), hex(&Sha256::digest(bytes)));
        }
        let sk = &h.skeleton;
        hands.push(HandEntry {
            side: h.side(),
            skeleton: SkeletonJson {
                rest_position: sk.rest_position.iter().map(|p| p.to_array()).collect(),
                rest_rotation: sk.rest_rotation.iter().map(|q| q.to_array()).collect(),
                radius: sk.radius.clone(),
                limits: sk.limits.clone(),
            },
            coarse: files[0].0.clone(),
            fine: files[1].0.clone(),
            material: files[2].0.clone(),
            subsurface_color: h.material.subsurface_color,
            mean_free_path: h.material.mean_free_path,
            f0: h.material.f0,
        });
    }
    let m = Manifest { format: FORMAT.into(), version: VERSION, name: subject.name.clone(), hands, sha256: sha };
    let json = serde_json::to_vec_pretty(&m).expect("manifest serialises");
    std::fs::write(tmp.join("subject.json"), json).map_err(io(&tmp.join("subject.json")))?;
    std::fs::rename(&tmp, dir).map_err(io(dir))?;
    Ok(())
}

fn tensor<T: bytemuck::Pod>(
    st: &SafeTensors,
    file: &str,
    name: &str,
    dtype: Dtype,
    shape: &[Option<usize>],
) -> Result<(Vec<T>, Vec<usize>), BundleError> {
    let err = |msg: String| BundleError::Tensor { file: file.into(), tensor: name.into(), msg };
    let t = st.tensor(name).map_err(|e| err(e.to_string()))?;
    if t.dtype() != dtype {
        return Err(err(format!("dtype must be {dtype:?}, got {:?}", t.dtype())));
    }
    let s = t.shape().to_vec();
    if s.len() != shape.len() || s.iter().zip(shape).any(|(a, b)| b.is_some_and(|b| b != *a)) {
        return Err(err(format!("shape must be {shape:?} (None = any), got {s:?}")));
    }
    let data: Vec<T> = bytemuck::pod_collect_to_vec(t.data());
    Ok((data, s))
}

fn read_mesh(bytes: &[u8], file: &str) -> Result<Mesh, BundleError> {
    let st =
        SafeTensors::deserialize(bytes).map_err(|e| BundleError::Invalid { file: file.into(), msg: e.to_string() })?;
    let (positions, s) = tensor::<Vec3>(&st, file, "positions", Dtype::F32, &[None, Some(3)])?;
    let v = Some(s[0]);
    let (normals, _) = tensor::<Vec3>(&st, file, "normals", Dtype::F32, &[v, Some(3)])?;
    let (uvs, _) = tensor::<Vec2>(&st, file, "uvs", Dtype::F32, &[v, Some(2)])?;
    let (joints, _) = tensor::<[u16; 4]>(&st, file, "joints", Dtype::U16, &[v, Some(4)])?;
    let (weights, _) = tensor::<[f32; 4]>(&st, file, "weights", Dtype::F32, &[v, Some(4)])?;
    let (triangles, ts) = tensor::<[u32; 3]>(&st, file, "triangles", Dtype::U32, &[None, Some(3)])?;
    let (tri_part, _) = tensor::<u8>(&st, file, "tri_part", Dtype::U8, &[Some(ts[0])])?;
    let m = Mesh { positions, normals, uvs, joints, weights, triangles, tri_part };
    m.check().map_err(|e| BundleError::Invalid { file: file.into(), msg: e.0 })?;
    Ok(m)
}

/// Load and validate a bundle.
pub fn load(dir: &Path) -> Result<Subject, BundleError> {
    let mpath = dir.join("subject.json");
    let text = std::fs::read(&mpath).map_err(|source| BundleError::Io { path: mpath.clone(), source })?;
    let bad = |msg: String| BundleError::Manifest { path: mpath.clone(), msg };
    let m: Manifest = serde_json::from_slice(&text).map_err(|e| bad(e.to_string()))?;
    if m.format != FORMAT {
        return Err(bad(format!("`format` must be {FORMAT:?}, got {:?}", m.format)));
    }
    if m.version != VERSION {
        return Err(bad(format!("`version` must be {VERSION}, got {}", m.version)));
    }
    if m.hands.is_empty() || m.hands.len() > 2 {
        return Err(bad(format!("`hands` must hold 1 or 2 hands, got {}", m.hands.len())));
    }
    let read = |file: &str| -> Result<Vec<u8>, BundleError> {
        if file.contains('/') || file.contains('\\') || file.starts_with('.') {
            return Err(BundleError::Manifest {
                path: mpath.clone(),
                msg: format!("file name {file:?} must be a plain name inside the bundle"),
            });
        }
        let p = dir.join(file);
        let bytes = std::fs::read(&p).map_err(|source| BundleError::Io { path: p, source })?;
        let want = m.sha256.get(file).ok_or_else(|| BundleError::Manifest {
            path: mpath.clone(),
            msg: format!("`sha256` has no entry for {file}"),
        })?;
        let got = hex(&Sha256::digest(&bytes));
        if &got != want {
            return Err(BundleError::Hash { file: file.into(), got, want: want.clone() });
        }
        Ok(bytes)
    };
    let mut hands = Vec::new();
    for (i, h) in m.hands.iter().enumerate() {
        if m.hands[..i].iter().any(|o| o.side == h.side) {
            return Err(bad(format!("`hands[{i}].side` {:?} appears twice", h.side)));
        }
        let sk = &h.skeleton;
        for (field, len) in [
            ("rest_position", sk.rest_position.len()),
            ("rest_rotation", sk.rest_rotation.len()),
            ("radius", sk.radius.len()),
            ("limits", sk.limits.len()),
        ] {
            if len != JOINT_COUNT {
                return Err(bad(format!("`hands[{i}].skeleton.{field}` must hold {JOINT_COUNT} joints, got {len}")));
            }
        }
        if sk.rest_position.iter().flatten().chain(sk.rest_rotation.iter().flatten()).any(|x| !x.is_finite()) {
            return Err(bad(format!("`hands[{i}].skeleton` has non-finite values")));
        }
        let coarse = read_mesh(&read(&h.coarse)?, &h.coarse)?;
        let fine = read_mesh(&read(&h.fine)?, &h.fine)?;
        let mbytes = read(&h.material)?;
        let st = SafeTensors::deserialize(&mbytes)
            .map_err(|e| BundleError::Invalid { file: h.material.clone(), msg: e.to_string() })?;
        let (albedo, s) = tensor::<[f32; 3]>(&st, &h.material, "albedo", Dtype::F32, &[None, None, Some(3)])?;
        if s[0] != s[1] || s[0] == 0 {
            return Err(BundleError::Tensor {
                file: h.material.clone(),
                tensor: "albedo".into(),
                msg: format!("must be square and non-empty, got {s:?}"),
            });
        }
        let (roughness, _) = tensor::<f32>(&st, &h.material, "roughness", Dtype::F32, &[Some(s[0]), Some(s[0])])?;
        hands.push(HandModel {
            skeleton: Skeleton {
                side: h.side,
                rest_position: sk.rest_position.iter().map(|p| Vec3::from_array(*p)).collect(),
                rest_rotation: sk.rest_rotation.iter().map(|q| Quat::from_array(*q).normalize()).collect(),
                radius: sk.radius.clone(),
                limits: sk.limits.clone(),
            },
            coarse,
            fine,
            material: Material {
                res: s[0],
                albedo,
                roughness,
                subsurface_color: h.subsurface_color,
                mean_free_path: h.mean_free_path,
                f0: h.f0,
            },
        });
    }
    Ok(Subject { name: m.name, hands })
}
