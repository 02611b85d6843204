//! GPU visibility (`visibility.wgsl`), the twin of [`crate::features::visibility`]: the
//! scene's posed triangles go up once per traced frame ([`SceneBins::set`]); one workgroup
//! per direction bins them (`bin`), shared by every hand; then each hand's [`VisPass`] tests
//! its vertices' rays against the bins (`main`).

use super::{groups, Gpu, GpuError, Kernel};
use crate::features::visibility::{Facing, VisDirections};
use crate::subject::mesh::{Mesh, Posed};

/// Keep in sync with `Params` in visibility.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct VisParams {
    pub centre: [f32; 3],
    pub radius: f32,
    pub cell: f32,
    pub tris: u32,
    pub dirs: u32,
    pub cap: u32,
    pub vertices: u32,
    pub stride: u32,
    pub eps: f32,
    pub pad: u32,
}
const _: () = assert!(std::mem::size_of::<VisParams>() == 48);

/// Width of a triangle-binning cell in mean triangle edges (the shader bins triangles, and
/// a ray tests the triangles of its cell).
pub const CELL_EDGES: f32 = 1.5;

/// Cells per direction in the shader's grid (`CELLS` in visibility.wgsl), plus the total.
const CELLS: usize = 1024;

/// Most bytes of binned triangle indices (all directions together).
const MAX_ENTRY_BYTES: usize = 64 << 20;

/// The scene's occluders for one traced frame, as the device takes them.
#[derive(Default)]
pub struct Occluders {
    /// Three corners (xyz) per triangle; the first corner's w is its hand's facing (1
    /// outward, -1 inward, 0 open).
    pub corners: Vec<[f32; 4]>,
    pub centre: [f32; 3],
    pub radius: f32,
    /// Binning cell width ([`CELL_EDGES`] mean edges).
    pub cell: f32,
}

impl Occluders {
    /// The posed coarse meshes of every hand in the scene, with each hand's facing.
    pub fn build(hands: &[(&Mesh, &Posed, Facing)]) -> Occluders {
        let mut o = Occluders::default();
        let (mut lo, mut hi) = (glam::Vec3A::splat(f32::MAX), glam::Vec3A::splat(f32::MIN));
        let (mut edge_sum, mut edges) = (0.0f64, 0usize);
        for (mesh, posed, facing) in hands {
            let w = match facing {
                Facing::Outward => 1.0,
                Facing::Inward => -1.0,
                Facing::Open => 0.0,
            };
            for p in &posed.positions {
                lo = lo.min(*p);
                hi = hi.max(*p);
            }
            for t in &mesh.triangles {
                let [a, b, c] = t.map(|v| posed.positions[v as usize]);
                o.corners.extend([[a.x, a.y, a.z, w], [b.x, b.y, b.z, 0.0], [c.x, c.y, c.z, 0.0]]);
                edge_sum += (a.distance(b) + b.distance(c) + c.distance(a)) as f64;
                edges += 3;
            }
        }
        let centre = (lo + hi) * 0.5;
        o.centre = centre.to_array();
        o.radius = hands
            .iter()
            .flat_map(|(_, p, _)| p.positions.iter())
            .fold(0.0f32, |r, p| r.max(p.distance(centre)))
            // Rounding of the projected centre must not put a vertex outside the grid.
            * 1.001
            + 1e-6;
        o.cell = CELL_EDGES * (edge_sum / edges.max(1) as f64) as f32;
        o
    }
    pub fn tris(&self) -> usize {
        self.corners.len() / 3
    }
}

/// The bins of one frame's scene, shared by every hand's [`VisPass`].
pub struct SceneBins {
    pub params: wgpu::Buffer,
    pub dirs: wgpu::Buffer,
    pub corners: wgpu::Buffer,
    pub start: wgpu::Buffer,
    pub entries: wgpu::Buffer,
    bind: wgpu::BindGroup,
    /// This frame's parameters (each hand's pass adds its own vertex fields).
    pub scene: VisParams,
    max_tris: usize,
    max_dirs: usize,
    entry_words: usize,
}

impl SceneBins {
    /// Room for `max_tris` scene triangles (all hands) and up to `max_dirs` directions,
    /// entries sized for `usual_dirs` (the tier's light grid).
    pub fn new(gpu: &Gpu, bin: &Kernel, max_tris: usize, max_dirs: usize, usual_dirs: usize) -> SceneBins {
        let params = gpu.storage_uniform("vis scene params", std::mem::size_of::<VisParams>() as u64);
        let dirs = gpu.storage("vis directions", (max_dirs * 48) as u64);
        let corners = gpu.storage("vis triangles", (max_tris * 48) as u64);
        let start = gpu.storage("vis cell starts", (max_dirs * (CELLS + 1) * 4) as u64);
        // Two cells per scene triangle (four per light-facing one) is plenty for the usual
        // grid; a direction that needs more is tested against every triangle.
        let entry_words = (usual_dirs.clamp(1, max_dirs) * max_tris * 2).clamp(1, MAX_ENTRY_BYTES / 4);
        let entries = gpu.storage("vis cell entries", (entry_words * 4) as u64);
        let bind = bin.bind(gpu, &[&params, &dirs, &corners, &start, &entries]);
        SceneBins {
            params,
            dirs,
            corners,
            start,
            entries,
            bind,
            scene: VisParams::default(),
            max_tris,
            max_dirs,
            entry_words,
        }
    }

    /// Queue this frame's occluders and directions.
    pub fn set(&mut self, gpu: &Gpu, occ: &Occluders, dirs: &VisDirections) -> Result<(), GpuError> {
        let (t, d) = (occ.tris(), dirs.dirs.len());
        if t > self.max_tris {
            return Err(GpuError::Capacity {
                pass: "visibility",
                what: "scene triangles",
                most: self.max_tris,
                got: t,
            });
        }
        if d > self.max_dirs {
            return Err(GpuError::Capacity { pass: "visibility", what: "directions", most: self.max_dirs, got: d });
        }
        if d == 0 {
            return Err(crate::error::InvalidValue::new("visibility directions", "at least 1", d).into());
        }
        self.scene = VisParams {
            centre: occ.centre,
            radius: occ.radius,
            cell: occ.cell,
            tris: t as u32,
            dirs: d as u32,
            cap: (self.entry_words / d) as u32,
            ..VisParams::default()
        };
        gpu.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&self.scene));
        let frames: Vec<[f32; 4]> = dirs
            .dirs
            .iter()
            .zip(&dirs.frames)
            .flat_map(|(d, [a, b])| [[a.x, a.y, a.z, 0.0], [b.x, b.y, b.z, 0.0], [d.x, d.y, d.z, 0.0]])
            .collect();
        gpu.queue.write_buffer(&self.dirs, 0, bytemuck::cast_slice(&frames));
        if !occ.corners.is_empty() {
            gpu.queue.write_buffer(&self.corners, 0, bytemuck::cast_slice(&occ.corners));
        }
        Ok(())
    }

    /// Record the binning: one workgroup per direction.
    pub fn record(&self, bin: &Kernel, pass: &mut wgpu::ComputePass<'_>) {
        bin.dispatch(pass, &self.bind, groups(self.scene.dirs as usize, 1));
    }
}

/// The visibility pass of one hand: writes `stride` u32 words per vertex into the shading
/// pass's visibility buffer, from the scene's bins.
pub struct VisPass {
    pub vertices: usize,
    pub params: wgpu::Buffer,
    pub stride: usize,
    bind: wgpu::BindGroup,
}

impl VisPass {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        gpu: &Gpu,
        kernel: &Kernel,
        bins: &SceneBins,
        positions: &wgpu::Buffer,
        normals: &wgpu::Buffer,
        dup_of: &[u32],
        vis: &wgpu::Buffer,
    ) -> VisPass {
        let vertices = dup_of.len();
        let params = gpu.storage_uniform("vis params", std::mem::size_of::<VisParams>() as u64);
        let dup = gpu.upload("dup_of", dup_of);
        let bind = kernel.bind(
            gpu,
            &[&params, &bins.dirs, &bins.corners, &bins.start, &bins.entries, positions, normals, &dup, vis],
        );
        VisPass { vertices, params, stride: 0, bind }
    }

    /// Queue this hand's part of a traced frame (after [`SceneBins::set`]).
    pub fn set(&mut self, gpu: &Gpu, bins: &SceneBins, eps: f32) {
        self.stride = (bins.scene.dirs as usize).div_ceil(64) * 2;
        let p = VisParams { vertices: self.vertices as u32, stride: self.stride as u32, eps, ..bins.scene };
        gpu.queue.write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
    }

    pub fn record(&self, kernel: &Kernel, pass: &mut wgpu::ComputePass<'_>) {
        kernel.dispatch(pass, &self.bind, groups(self.vertices * self.stride, 64));
    }
}

pub const SOURCE: &str = include_str!("visibility.wgsl");
