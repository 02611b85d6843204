//! Network weights as safetensors: tensor names mirror the module tree (`unet.enc.0.a.weight`),
//! the [`NetSpec`] rides in the metadata, and loading checks every name and shape against the
//! architecture the spec builds, refusing a file with a missing, extra or misshapen tensor.

use super::net::{Net, NetSpec};
use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::tensor::{Device, Tensor, TensorData};
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum WeightsError {
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("{path}: not a safetensors file: {msg}")]
    Format { path: String, msg: String },
    #[error("{path}: metadata field `spec`: {msg}")]
    Spec { path: String, msg: String },
    #[error("{path}: tensor `{name}` is missing (the architecture needs shape {shape:?})")]
    Missing { path: String, name: String, shape: Vec<usize> },
    #[error("{path}: tensor `{name}` has shape {got:?}, the architecture needs {want:?}")]
    Shape { path: String, name: String, got: Vec<usize>, want: Vec<usize> },
    #[error("{path}: tensor `{name}` is not part of the architecture")]
    Extra { path: String, name: String },
    #[error("{path}: tensor `{name}` holds a non-finite value")]
    NonFinite { path: String, name: String },
}

impl WeightsError {
    /// Stable snake_case kind of the error (the metric label).
    pub fn kind(&self) -> &'static str {
        match self {
            WeightsError::Io { .. } => "io",
            WeightsError::Format { .. } => "format",
            WeightsError::Spec { .. } => "spec",
            WeightsError::Missing { .. } => "missing",
            WeightsError::Shape { .. } => "shape",
            WeightsError::Extra { .. } => "extra",
            WeightsError::NonFinite { .. } => "non_finite",
        }
    }
}

struct Collect {
    path: Vec<String>,
    out: Vec<(String, Vec<usize>, Vec<f32>)>,
}

impl ModuleVisitor for Collect {
    fn enter_module(&mut self, name: &str, _: &str) {
        self.path.push(name.to_string());
    }
    fn exit_module(&mut self, _: &str, _: &str) {
        self.path.pop();
    }
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let t = param.val();
        let shape = t.dims().to_vec();
        let data = t.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32 data");
        self.out.push((self.path.join("."), shape, data));
    }
}

/// Every parameter of `net` as (name, shape, values), in module order.
pub fn named_params(net: &Net) -> Vec<(String, Vec<usize>, Vec<f32>)> {
    let mut c = Collect { path: Vec::new(), out: Vec::new() };
    net.visit(&mut c);
    c.out
}

/// Every parameter's id (what optimiser state is keyed by), by name.
pub fn param_ids(net: &Net) -> BTreeMap<String, u64> {
    struct Ids {
        path: Vec<String>,
        out: BTreeMap<String, u64>,
    }
    impl ModuleVisitor for Ids {
        fn enter_module(&mut self, name: &str, _: &str) {
            self.path.push(name.to_string());
        }
        fn exit_module(&mut self, _: &str, _: &str) {
            self.path.pop();
        }
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.out.insert(self.path.join("."), param.id.val());
        }
    }
    let mut v = Ids { path: Vec::new(), out: BTreeMap::new() };
    net.visit(&mut v);
    v.out
}

/// Serialize `net` (with its spec in the metadata) to safetensors bytes.
pub fn to_bytes(spec: &NetSpec, net: &Net) -> Vec<u8> {
    to_bytes_with(spec, net, &[])
}

/// [`to_bytes`] with extra metadata fields (checkpoints: the step and the parameter ids).
pub fn to_bytes_with(spec: &NetSpec, net: &Net, extra: &[(&str, String)]) -> Vec<u8> {
    let params = named_params(net);
    let bytes: Vec<(String, Vec<usize>, Vec<u8>)> =
        params.into_iter().map(|(n, s, d)| (n, s, bytemuck::cast_slice(&d).to_vec())).collect();
    let views: Vec<(String, TensorView)> = bytes
        .iter()
        .map(|(n, s, b)| (n.clone(), TensorView::new(Dtype::F32, s.clone(), b).expect("consistent view")))
        .collect();
    let mut meta = HashMap::new();
    meta.insert("spec".to_string(), serde_json::to_string(spec).expect("spec serializes"));
    meta.insert("format".to_string(), "relit-net-1".to_string());
    for (k, v) in extra {
        meta.insert(k.to_string(), v.clone());
    }
    safetensors::serialize(views, Some(meta)).expect("serialize weights")
}

/// Write atomically (temp file + rename).
pub fn save(path: &Path, spec: &NetSpec, net: &Net) -> std::io::Result<()> {
    crate::encode::write_atomic(path, &to_bytes(spec, net))
}

struct Load<'a> {
    path: Vec<String>,
    tensors: &'a BTreeMap<String, (Vec<usize>, Vec<f32>)>,
    /// Parameter ids to restore (checkpoints), so saved optimiser state finds its parameters.
    ids: BTreeMap<String, u64>,
    used: usize,
    err: Option<WeightsError>,
    file: String,
}

impl ModuleMapper for Load<'_> {
    fn enter_module(&mut self, name: &str, _: &str) {
        self.path.push(name.to_string());
    }
    fn exit_module(&mut self, _: &str, _: &str) {
        self.path.pop();
    }
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let name = self.path.join(".");
        let want = param.lazy_shape().to_vec();
        let Some((shape, data)) = self.tensors.get(&name) else {
            self.err.get_or_insert(WeightsError::Missing { path: self.file.clone(), name, shape: want });
            return param;
        };
        if *shape != want {
            self.err.get_or_insert(WeightsError::Shape { path: self.file.clone(), name, got: shape.clone(), want });
            return param;
        }
        self.used += 1;
        let data = TensorData::new(data.clone(), shape.clone());
        let mut p = param.map(|t| {
            let grad = t.is_require_grad();
            let n = Tensor::<D>::from_data(data, &t.device());
            if grad {
                n.require_grad()
            } else {
                n
            }
        });
        if let Some(&id) = self.ids.get(&name) {
            p.id = burn::module::ParamId::from(id);
        }
        p
    }
}

/// Read the spec from a safetensors file's metadata, then build the net on `dev` and fill it,
/// checking names, shapes and values.
pub fn load(path: &Path, dev: &Device) -> Result<(NetSpec, Net), WeightsError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| WeightsError::Io { path: file.clone(), source })?;
    from_bytes(&bytes, &file, dev)
}

pub fn from_bytes(bytes: &[u8], file: &str, dev: &Device) -> Result<(NetSpec, Net), WeightsError> {
    let file = file.to_string();
    let (_, meta) = SafeTensors::read_metadata(bytes)
        .map_err(|e| WeightsError::Format { path: file.clone(), msg: e.to_string() })?;
    let spec_json = meta
        .metadata()
        .as_ref()
        .and_then(|m| m.get("spec").cloned())
        .ok_or_else(|| WeightsError::Spec { path: file.clone(), msg: "absent".into() })?;
    let spec: NetSpec =
        serde_json::from_str(&spec_json).map_err(|e| WeightsError::Spec { path: file.clone(), msg: e.to_string() })?;
    spec.validate().map_err(|e| WeightsError::Spec { path: file.clone(), msg: e.to_string() })?;
    let st =
        SafeTensors::deserialize(bytes).map_err(|e| WeightsError::Format { path: file.clone(), msg: e.to_string() })?;
    let mut tensors = BTreeMap::new();
    for (name, view) in st.tensors() {
        if view.dtype() != Dtype::F32 {
            return Err(WeightsError::Format {
                path: file.clone(),
                msg: format!("tensor `{name}` is {:?}, expected F32", view.dtype()),
            });
        }
        let data: Vec<f32> =
            view.data().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
        if data.iter().any(|v| !v.is_finite()) {
            return Err(WeightsError::NonFinite { path: file.clone(), name });
        }
        tensors.insert(name, (view.shape().to_vec(), data));
    }
    let net = Net::new(&spec, dev);
    let ids: BTreeMap<String, u64> =
        meta_field(bytes, "param_ids").and_then(|j| serde_json::from_str(&j).ok()).unwrap_or_default();
    let mut l = Load { path: Vec::new(), tensors: &tensors, ids, used: 0, err: None, file: file.clone() };
    let net = net.map(&mut l);
    if let Some(e) = l.err {
        return Err(e);
    }
    if l.used != tensors.len() {
        let known: Vec<String> = named_params(&net).into_iter().map(|(n, _, _)| n).collect();
        let extra = tensors.keys().find(|k| !known.contains(k)).cloned().unwrap_or_default();
        return Err(WeightsError::Extra { path: file, name: extra });
    }
    Ok((spec, net))
}

/// A metadata field of safetensors bytes, if present.
pub fn meta_field(bytes: &[u8], key: &str) -> Option<String> {
    let (_, meta) = SafeTensors::read_metadata(bytes).ok()?;
    meta.metadata().as_ref().and_then(|m| m.get(key).cloned())
}
