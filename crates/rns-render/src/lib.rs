//! Headless (offscreen) wgpu renderer: no window, no surface, pixels come back as an
//! [`image::RgbaImage`].
//!
//! The renderer draws a [`Scene`], a plain description that knows nothing about the physics:
//! solid [`Instance`]s (boxes, cylinders, spheres and the robot's meshes, with a world pose and a
//! colour), a floor plane, force [`Arrow`]s, [`Polyline`] tubes (the wiped stripe) and
//! [`FloorMarker`] discs (the CoM projection). Frames follow `docs/conventions.md`: world z up, +x
//! forward, metres. [`robot_instances`] turns a model's visuals and body poses into instances; its
//! `<mesh>` visuals (STL files, binary or ASCII) are drawn by a renderer that read them once
//! ([`Renderer::with_robot`], [`RobotMeshes`]; the files are found by [`resolve_mesh_uri`]), and
//! what cannot be drawn is listed in [`Renderer::warnings`].
//!
//! Look: one directional light (Lambert + hemisphere ambient + a little Blinn-Phong specular),
//! shadow mapping from the light (4-tap bilinear PCF), a sky gradient, and a floor with a
//! subtle, filtered 10 cm checker that fades into the horizon. Antialiasing: the MSAA sample
//! count asked for (1 or 4, never the adapter's maximum) and/or FXAA on the CPU over the frame
//! read back ([`Fxaa`]; the shipped default is 1 sample + FXAA, see docs/rendering.md).
//! Annotations (arrows, tubes, floor markers) are not shadowed and show through the solids that
//! hide them, at [`scene::ANNOTATION_XRAY_OPACITY`].
//!
//! GPU: any wgpu backend (Vulkan, GL, Metal, DX12). Without a GPU, Mesa's software Vulkan
//! driver (llvmpipe) works: `apt-get install mesa-vulkan-drivers`. The same inputs on the same
//! machine give bit-identical images.
//!
//! [`contact_sheet`] tiles keyframes with their time printed on each tile (embedded bitmap
//! font, no system font), [`compare`] holds the tolerant image metric of the visual tests.

pub mod compare;
mod dirty;
mod fxaa;
pub use fxaa::Fxaa;
mod gpu;
mod meshes;
mod robot;
mod robot_meshes;
pub mod scene;
mod stl;
mod text;

pub use gpu::Renderer;
pub use robot::robot_instances;
pub use robot_meshes::{resolve_mesh_uri, RobotMeshes};
pub use scene::{Arrow, Camera, FloorMarker, Instance, Polyline, RenderSettings, Scene, Shape};
pub use text::{contact_sheet, draw_text, text_width};

/// What drew the frames, for `summary.json`: the adapter (on a machine without a GPU,
/// `llvmpipe`), its backend and the settings that set the look and the cost.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RenderInfo {
    /// Adapter name, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub adapter: String,
    /// wgpu backend: "Vulkan", "Gl", "Metal", "Dx12".
    pub backend: String,
    /// "Cpu" (software rasteriser), "DiscreteGpu", "IntegratedGpu", ...
    pub device_type: String,
    /// Driver and its version.
    pub driver: String,
    /// MSAA samples per pixel, as asked for (never raised to the adapter's maximum).
    pub msaa_samples: u32,
    /// FXAA post-process on the frames.
    pub fxaa: bool,
    /// Shadow mapping, and the side of the shadow map (px).
    pub shadows: bool,
    pub shadow_map_size: u32,
    /// Frame size (px).
    pub width: u32,
    pub height: u32,
}

/// Everything that can go wrong when making or using a [`Renderer`].
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No wgpu adapter on any backend, not even a software one.
    #[error(
        "no GPU adapter found (tried backends: {tried}; first with force_fallback_adapter = false, \
         then = true). For headless rendering without a GPU, install Mesa's software Vulkan \
         driver: apt-get install mesa-vulkan-drivers (Debian/Ubuntu). Details: {details}"
    )]
    NoAdapter {
        /// The backends that were asked for.
        tried: String,
        /// wgpu's own explanation of the last failed request.
        details: String,
    },
    /// The adapter refused to give a device.
    #[error("the GPU adapter '{adapter}' refused to create a device: {reason}")]
    RequestDevice {
        /// The adapter's name and backend.
        adapter: String,
        /// wgpu's reason.
        reason: String,
    },
    /// A [`RenderSettings`] field is out of range for this adapter.
    #[error("invalid render setting `{field}`: {reason}")]
    InvalidSettings {
        /// The offending field of [`RenderSettings`].
        field: &'static str,
        /// What is allowed.
        reason: String,
    },
    /// A [`Scene`] or [`Camera`] value that cannot be drawn (NaN, negative size, ...).
    #[error("invalid scene: {0}")]
    InvalidScene(String),
    /// The GPU reported an error while drawing or reading back.
    #[error("GPU error: {0}")]
    Gpu(String),
}
