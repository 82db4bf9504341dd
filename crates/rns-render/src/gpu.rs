//! The wgpu side: device, pipelines, reusable buffers, the frame and the readback.

use std::path::Path;
use std::sync::mpsc;

use nalgebra::{Matrix4, Point3, Vector3};
use wgpu::util::DeviceExt;

use super::dirty::{box_corners, mark_box_and_shadow, screen_box, Aabb, Shadowing, TileMask};
use super::fxaa::Fxaa;
use super::meshes::{self, Mesh, Vertex};
use super::robot_meshes::{self, RobotMeshes};
use super::scene::{InstanceLists, InstanceRaw, Lod, N_KINDS};
use super::{Camera, RenderError, RenderSettings, Scene};

const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Checker tile of the floor (m): a few tiles under the robot make sideways motion readable.
const CHECKER_TILE: f32 = 0.1;
/// Unit vector towards the light (before normalisation): high, from the camera's side
/// (front-right of the robot) so the lit faces are the visible ones and the shadow falls on
/// the floor behind-left, where it is seen past the robot.
const LIGHT_TOWARDS: [f32; 3] = [-0.45, -0.5, 1.0];
/// Smallest instance-buffer capacity (instances): one robot with arrows and a stripe fits.
const MIN_INSTANCE_CAPACITY: usize = 256;
/// How far a shadow lookup reaches from a receiver, in shadow-map texels: normal offset
/// (≤ 3.5 texels), four taps at ±0.75 texel, bilinear comparison (±1), a caster's rasterised
/// footprint (≤ 1), with the offset counted twice (receiver and sample); see `scene.wgsl`.
const SHADOW_REACH_TEXELS: f32 = 12.0;

/// Uniforms shared by every pass: the layout of `Globals` in `common.wgsl` (checked by a test).
#[repr(C)]
#[derive(Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct Globals {
    view_proj: [[f32; 4]; 4],
    inv_view_proj: [[f32; 4]; 4],
    light_view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light_dir: [f32; 4],
    floor: [f32; 4],
}

fn cols(m: &Matrix4<f32>) -> [[f32; 4]; 4] {
    let mut out = [[0.0; 4]; 4];
    for (c, col) in out.iter_mut().enumerate() {
        for (r, v) in col.iter_mut().enumerate() {
            *v = m[(r, c)];
        }
    }
    out
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

impl GpuMesh {
    fn new(device: &wgpu::Device, mesh: &Mesh, label: &str) -> Self {
        GpuMesh {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&mesh.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: mesh.indices.len() as u32,
        }
    }
}

/// Offscreen renderer. Create once, render many frames: GPU buffers, targets and the two
/// readback buffers are reused, the instance buffer grows only when a frame needs more. For
/// video, [`Renderer::render_pipelined`] overlaps the readback of one frame with the rendering
/// of the next.
pub struct Renderer {
    settings: RenderSettings,
    adapter_info: wgpu::AdapterInfo,
    device: wgpu::Device,
    queue: wgpu::Queue,
    globals: wgpu::Buffer,
    main_bind_group: wgpu::BindGroup,
    shadow_bind_group: wgpu::BindGroup,
    sky_pipeline: wgpu::RenderPipeline,
    floor_pipeline: wgpu::RenderPipeline,
    mesh_pipeline: wgpu::RenderPipeline,
    depth_open_pipeline: wgpu::RenderPipeline,
    /// Hidden parts of annotations, blended over what hides them.
    xray_pipeline: wgpu::RenderPipeline,
    shadow_pipeline: wgpu::RenderPipeline,
    shadow_clear_pipeline: wgpu::RenderPipeline,
    /// FXAA over the frame read back (when `settings.fxaa`), with its reusable buffers.
    fxaa: Option<Fxaa>,
    /// The unit meshes of the [`super::scene::MeshKind`]s, then the robot's meshes.
    meshes: Vec<GpuMesh>,
    /// What could not be drawn ([`Renderer::warnings`]), and whether a scene's mesh instance
    /// that this renderer has no mesh for was reported already.
    warnings: Vec<String>,
    warned_unknown_meshes: bool,
    /// This frame's instance ranges (reused).
    ranges: Ranges,
    instance_buffer: wgpu::Buffer,
    instance_capacity: usize,
    /// CPU copy of the instance buffer, concatenated per mesh kind (reused).
    staging: Vec<InstanceRaw>,
    lists: InstanceLists,
    msaa_view: Option<wgpu::TextureView>,
    color_texture: wgpu::Texture,
    color_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    shadow_view: wgpu::TextureView,
    shadow_map_size: u32,
    /// Two readback buffers: while one frame is copied out and encoded, the next renders
    /// into the other ([`Renderer::render_pipelined`]).
    readback: [wgpu::Buffer; 2],
    /// The frame rendered by [`Renderer::render_pipelined`] and not yet read back: its
    /// readback slot and submission.
    pending: Option<(usize, wgpu::SubmissionIndex)>,
    padded_row_bytes: u32,
    /// Incremental frames (`dirty.rs`): redraw only what changed since the frame before.
    incremental: bool,
    /// What the colour target holds (kept while `incremental`).
    drawn: Option<Drawn>,
    /// Number of the next frame submitted.
    next_frame: u64,
    /// The frame in each readback slot: its number and, when drawn incrementally, its changed
    /// tiles and the frame they are relative to (for FXAA).
    slots: [SlotFrame; 2],
    /// This frame's changed tiles, scissor rectangles and the screen box of every instance (in
    /// instance-buffer order), reused.
    dirty: TileMask,
    rects: Vec<[u32; 4]>,
    screen_boxes: Vec<[f32; 4]>,
    /// The same in the shadow map: changed texel tiles, the rectangle around them, every
    /// instance's box in shadow-map texels.
    shadow_dirty: TileMask,
    shadow_rects: Vec<[u32; 4]>,
    light_boxes: Vec<[f32; 4]>,
    /// Instances that changed since the frame before: (index in the instance buffer now,
    /// index in the frame before's), `None` where one of the two frames lacks it; and boxes
    /// around the shadowed instances that did not change.
    changed: Vec<(Option<u32>, Option<u32>)>,
    still_receivers: Vec<Aabb>,
    /// Fraction of the image the last frame redrew (1 when drawn whole).
    last_redrawn: f32,
}

/// The frame in the colour target: its number, uniforms and instances.
struct Drawn {
    frame: u64,
    globals: Globals,
    staging: Vec<InstanceRaw>,
    ranges: Ranges,
}

#[derive(Default)]
struct SlotFrame {
    frame: u64,
    /// `Some(base)`: only the tiles of `changed` differ from frame `base`.
    base: Option<u64>,
    changed: TileMask,
}

/// Instance ranges in the instance buffer: the solid objects of each mesh kind and robot mesh
/// (the lists of `InstanceLists::lists`), then the annotations of each mesh kind.
#[derive(Default, PartialEq, Eq)]
struct Ranges {
    solids: Vec<std::ops::Range<u32>>,
    annotations: [std::ops::Range<u32>; N_KINDS],
}

impl Clone for Ranges {
    fn clone(&self) -> Self {
        Ranges { solids: self.solids.clone(), annotations: self.annotations.clone() }
    }

    /// Reuses `solids` (no allocation per frame).
    fn clone_from(&mut self, source: &Self) {
        self.solids.clone_from(&source.solids);
        self.annotations.clone_from(&source.annotations);
    }
}

fn new_instance_buffer(device: &wgpu::Device, capacity: usize) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("instances"),
        size: (capacity * std::mem::size_of::<InstanceRaw>()) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

fn request_adapter(backends: wgpu::Backends) -> Result<(wgpu::Instance, wgpu::Adapter), RenderError> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends,
        ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
    });
    let mut details = String::new();
    // A real GPU first; then explicitly a fallback (software) adapter such as llvmpipe.
    for force_fallback_adapter in [false, true] {
        let options = wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter,
            compatible_surface: None,
            apply_limit_buckets: false,
        };
        match pollster::block_on(instance.request_adapter(&options)) {
            Ok(adapter) => return Ok((instance, adapter)),
            Err(e) => details = format!("force_fallback_adapter = {force_fallback_adapter}: {e}"),
        }
    }
    Err(RenderError::NoAdapter { tried: format!("{backends:?}"), details })
}

fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {:?}, driver {} {})", info.name, info.backend, info.device_type, info.driver, info.driver_info)
}

fn validate_settings(s: &RenderSettings, adapter: &wgpu::Adapter, limits: &wgpu::Limits) -> Result<(), RenderError> {
    let max = limits.max_texture_dimension_2d;
    for (field, v) in [("width", s.width), ("height", s.height)] {
        if v == 0 || v > max {
            return Err(RenderError::InvalidSettings {
                field,
                reason: format!("{v} must be in 1..={max} on this adapter"),
            });
        }
    }
    if s.shadows && (s.shadow_map_size < 16 || s.shadow_map_size > max) {
        return Err(RenderError::InvalidSettings {
            field: "shadow_map_size",
            reason: format!("{} must be in 16..={max}", s.shadow_map_size),
        });
    }
    let color_ok = adapter.get_texture_format_features(COLOR_FORMAT).flags.sample_count_supported(s.msaa);
    let depth_ok = adapter.get_texture_format_features(DEPTH_FORMAT).flags.sample_count_supported(s.msaa);
    if !(s.msaa == 1 || s.msaa == 4 || (color_ok && depth_ok)) {
        return Err(RenderError::InvalidSettings {
            field: "msaa",
            reason: format!("{} samples are not supported by this adapter; 1 and 4 always are", s.msaa),
        });
    }
    Ok(())
}

fn mesh_vertex_layouts() -> [Option<wgpu::VertexBufferLayout<'static>>; 2] {
    const VERTEX_ATTRS: [wgpu::VertexAttribute; 2] = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
    const INSTANCE_ATTRS: [wgpu::VertexAttribute; 5] = wgpu::vertex_attr_array![
        2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4
    ];
    [
        Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &VERTEX_ATTRS,
        }),
        Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<InstanceRaw>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &INSTANCE_ATTRS,
        }),
    ]
}

impl Renderer {
    /// Opens a headless adapter on any backend (software ones allowed; `WGPU_BACKEND` narrows
    /// the choice, e.g. `WGPU_BACKEND=gl`) and builds pipelines and targets for `settings`.
    ///
    /// # Errors
    /// [`RenderError::NoAdapter`] when no adapter exists (the message says how to install
    /// Mesa's llvmpipe), [`RenderError::InvalidSettings`] for sizes or MSAA counts the adapter
    /// cannot do, [`RenderError::RequestDevice`] when the device is refused.
    pub fn new(settings: &RenderSettings) -> Result<Renderer, RenderError> {
        Self::with_backends(settings, wgpu::Backends::all().with_env())
    }

    /// [`Renderer::new`] restricted to `backends` (e.g. `wgpu::Backends::GL`).
    ///
    /// # Errors
    /// As [`Renderer::new`].
    pub fn with_backends(settings: &RenderSettings, backends: wgpu::Backends) -> Result<Renderer, RenderError> {
        let (_instance, adapter) = request_adapter(backends)?;
        let adapter_info = adapter.get_info();
        let adapter_limits = adapter.limits();
        // The weakest profile (WebGL2-level) is enough; only texture size is raised to what the
        // adapter has, so big frames work where the hardware allows.
        let required_limits = wgpu::Limits::downlevel_webgl2_defaults()
            .using_resolution(adapter_limits.clone())
            .using_alignment(adapter_limits.clone());
        validate_settings(settings, &adapter, &required_limits)?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("sandbox renderer"),
            required_features: wgpu::Features::empty(),
            required_limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| RenderError::RequestDevice { adapter: describe(&adapter_info), reason: e.to_string() })?;

        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let renderer = Self::build(settings, adapter_info, device, queue);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(format!("creating the renderer: {e}")));
        }
        Ok(renderer)
    }

    fn build(
        settings: &RenderSettings,
        adapter_info: wgpu::AdapterInfo,
        device: wgpu::Device,
        queue: wgpu::Queue,
    ) -> Renderer {
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let uniform_entry = wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let main_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("main"),
            entries: &[
                uniform_entry,
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
            ],
        });
        let shadow_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow"),
            entries: &[uniform_entry],
        });

        let shadow_map_size = if settings.shadows { settings.shadow_map_size } else { 1 };
        let shadow_texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow map"),
            size: wgpu::Extent3d { width: shadow_map_size, height: shadow_map_size, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let shadow_view = shadow_texture.create_view(&wgpu::TextureViewDescriptor::default());
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let main_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("main"),
            layout: &main_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&shadow_view) },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&shadow_sampler) },
            ],
        });
        let shadow_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow"),
            layout: &shadow_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() }],
        });

        let scene_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(concat!(include_str!("common.wgsl"), include_str!("scene.wgsl")).into()),
        });
        let shadow_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shadow.wgsl"),
            source: wgpu::ShaderSource::Wgsl(concat!(include_str!("common.wgsl"), include_str!("shadow.wgsl")).into()),
        });
        let main_pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("main"),
            bind_group_layouts: &[Some(&main_layout)],
            immediate_size: 0,
        });
        let shadow_pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow"),
            bind_group_layouts: &[Some(&shadow_layout)],
            immediate_size: 0,
        });

        let msaa = wgpu::MultisampleState { count: settings.msaa, mask: !0, alpha_to_coverage_enabled: false };
        let depth = |write: bool, compare: wgpu::CompareFunction| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(write),
            depth_compare: Some(compare),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        };
        let color_targets =
            [Some(wgpu::ColorTargetState { format: COLOR_FORMAT, blend: None, write_mask: wgpu::ColorWrites::ALL })];
        let pipeline = |label: &str,
                        vs: &str,
                        fs: &str,
                        buffers: &[Option<wgpu::VertexBufferLayout<'_>>],
                        cull: Option<wgpu::Face>,
                        depth_state: wgpu::DepthStencilState,
                        targets: &[Option<wgpu::ColorTargetState>]| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&main_pl),
                vertex: wgpu::VertexState {
                    module: &scene_shader,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers,
                },
                primitive: wgpu::PrimitiveState { cull_mode: cull, ..Default::default() },
                depth_stencil: Some(depth_state),
                multisample: msaa,
                fragment: Some(wgpu::FragmentState {
                    module: &scene_shader,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let layouts = mesh_vertex_layouts();
        let sky_pipeline = pipeline(
            "sky",
            "vs_sky",
            "fs_sky",
            &[],
            None,
            depth(false, wgpu::CompareFunction::LessEqual),
            &color_targets,
        );
        let floor_pipeline = pipeline(
            "floor",
            "vs_floor",
            "fs_floor",
            &[],
            None,
            depth(true, wgpu::CompareFunction::Less),
            &color_targets,
        );
        let mesh_pipeline = pipeline(
            "meshes",
            "vs_mesh",
            "fs_mesh",
            &layouts,
            Some(wgpu::Face::Back),
            depth(true, wgpu::CompareFunction::Less),
            &color_targets,
        );
        // Writes the clear depth (1) and leaves the colour alone: an incremental frame clears
        // its depth buffer to 0, which no fragment passes, and opens it again in its changed
        // tiles only (see `encode`).
        let keep_color = [Some(wgpu::ColorTargetState {
            format: COLOR_FORMAT,
            blend: None,
            write_mask: wgpu::ColorWrites::empty(),
        })];
        let depth_open_pipeline = pipeline(
            "depth open",
            "vs_depth_open",
            "fs_depth_open",
            &[],
            None,
            depth(true, wgpu::CompareFunction::Always),
            &keep_color,
        );
        let shadow_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow"),
            layout: Some(&shadow_pl),
            vertex: wgpu::VertexState {
                module: &shadow_shader,
                entry_point: Some("vs_shadow"),
                compilation_options: Default::default(),
                buffers: &layouts,
            },
            // Every mesh is closed (the main pass culls back faces too), so the faces turned
            // away from the light never hold the nearest depth: culling them halves the
            // rasterised texels and leaves the map unchanged.
            primitive: wgpu::PrimitiveState { cull_mode: Some(wgpu::Face::Back), ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                // Slope-scaled bias against acne; the normal offset in the shader does the rest.
                bias: wgpu::DepthBiasState { constant: 2, slope_scale: 2.0, clamp: 0.0 },
                ..depth(true, wgpu::CompareFunction::LessEqual)
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        // Resets the scissor rectangle of the shadow map to the clear value (depth 1) before an
        // incremental frame redraws the casters there.
        let shadow_clear_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow clear"),
            layout: Some(&shadow_pl),
            vertex: wgpu::VertexState {
                module: &shadow_shader,
                entry_point: Some("vs_clear"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(depth(true, wgpu::CompareFunction::Always)),
            multisample: wgpu::MultisampleState::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });

        let xray_targets = [Some(wgpu::ColorTargetState {
            format: COLOR_FORMAT,
            blend: Some(wgpu::BlendState {
                color: wgpu::BlendComponent {
                    src_factor: wgpu::BlendFactor::SrcAlpha,
                    dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                    operation: wgpu::BlendOperation::Add,
                },
                // The frame stays opaque.
                alpha: wgpu::BlendComponent {
                    src_factor: wgpu::BlendFactor::Zero,
                    dst_factor: wgpu::BlendFactor::One,
                    operation: wgpu::BlendOperation::Add,
                },
            }),
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let xray_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("annotations x-ray"),
            layout: Some(&main_pl),
            vertex: wgpu::VertexState {
                module: &scene_shader,
                entry_point: Some("vs_mesh"),
                compilation_options: Default::default(),
                buffers: &layouts,
            },
            primitive: wgpu::PrimitiveState { cull_mode: Some(wgpu::Face::Back), ..Default::default() },
            // Only where something nearer was drawn; the depth buffer keeps the occluder.
            depth_stencil: Some(depth(false, wgpu::CompareFunction::Greater)),
            multisample: msaa,
            fragment: Some(wgpu::FragmentState {
                module: &scene_shader,
                entry_point: Some("fs_xray"),
                compilation_options: Default::default(),
                targets: &xray_targets,
            }),
            multiview_mask: None,
            cache: None,
        });

        let fxaa = settings.fxaa.then(Fxaa::default);

        let meshes = vec![
            GpuMesh::new(&device, &meshes::unit_box(), "box"),
            GpuMesh::new(&device, &meshes::unit_cylinder(meshes::SEGMENTS), "cylinder"),
            GpuMesh::new(&device, &meshes::unit_cone(), "cone"),
            GpuMesh::new(&device, &meshes::unit_sphere(meshes::SEGMENTS), "sphere"),
            GpuMesh::new(&device, &meshes::unit_cylinder(meshes::SEGMENTS_LOW), "cylinder low"),
            GpuMesh::new(&device, &meshes::unit_sphere(meshes::SEGMENTS_LOW), "sphere low"),
        ];
        let instance_buffer = new_instance_buffer(&device, MIN_INSTANCE_CAPACITY);

        let extent = wgpu::Extent3d { width: settings.width, height: settings.height, depth_or_array_layers: 1 };
        let target = |label: &str, samples: u32, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let color_texture =
            target("color", 1, COLOR_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC);
        let color_view = color_texture.create_view(&wgpu::TextureViewDescriptor::default());
        let msaa_view = (settings.msaa > 1).then(|| {
            target("color msaa", settings.msaa, COLOR_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT)
                .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let depth_view = target("depth", settings.msaa, DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT)
            .create_view(&wgpu::TextureViewDescriptor::default());

        let padded_row_bytes =
            (settings.width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = [0, 1].map(|_| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: u64::from(padded_row_bytes) * u64::from(settings.height),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });

        Renderer {
            settings: *settings,
            adapter_info,
            device,
            queue,
            globals,
            main_bind_group,
            shadow_bind_group,
            sky_pipeline,
            floor_pipeline,
            mesh_pipeline,
            depth_open_pipeline,
            xray_pipeline,
            shadow_pipeline,
            shadow_clear_pipeline,
            fxaa,
            meshes,
            warnings: Vec::new(),
            warned_unknown_meshes: false,
            ranges: Ranges::default(),
            instance_buffer,
            instance_capacity: MIN_INSTANCE_CAPACITY,
            staging: Vec::with_capacity(MIN_INSTANCE_CAPACITY),
            lists: InstanceLists::default(),
            msaa_view,
            color_texture,
            color_view,
            depth_view,
            shadow_view,
            shadow_map_size,
            readback,
            pending: None,
            padded_row_bytes,
            incremental: false,
            drawn: None,
            next_frame: 0,
            slots: Default::default(),
            dirty: TileMask::default(),
            rects: Vec::new(),
            screen_boxes: Vec::new(),
            shadow_dirty: TileMask::default(),
            shadow_rects: Vec::new(),
            light_boxes: Vec::new(),
            changed: Vec::new(),
            still_receivers: Vec::new(),
            last_redrawn: 1.0,
        }
    }

    /// [`Renderer::new`] that also draws `model`'s mesh visuals ([`super::Shape::Mesh`], from
    /// [`super::robot_instances`]): their files are read once, here ([`RobotMeshes::load`]:
    /// `package://` URIs are resolved under `mesh_root`, by default the URDF file's folder). What
    /// cannot be loaded is not drawn and is reported in [`Renderer::warnings`].
    ///
    /// # Errors
    /// As [`Renderer::new`]; a mesh that cannot be loaded is a warning, not an error.
    pub fn with_robot(
        settings: &RenderSettings,
        model: &rns_control::Model,
        mesh_root: Option<&Path>,
    ) -> Result<Renderer, RenderError> {
        let meshes = RobotMeshes::load(model, mesh_root);
        let mut r = Self::new(settings)?;
        r.set_robot_meshes(&meshes)?;
        Ok(r)
    }

    /// Uploads `meshes` (replacing the robot meshes this renderer had): from now on the
    /// [`super::Shape::Mesh`] instances of their model are drawn. Their warnings become this
    /// renderer's [`Renderer::warnings`].
    ///
    /// # Errors
    /// [`RenderError::Gpu`] when the device refuses the buffers.
    pub fn set_robot_meshes(&mut self, meshes: &RobotMeshes) -> Result<(), RenderError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        self.meshes.truncate(N_KINDS);
        for (k, (mesh, mirrored)) in meshes.variants().enumerate() {
            let label = format!("robot mesh {k}{}", if mirrored { " (mirrored)" } else { "" });
            let gpu = if mirrored {
                GpuMesh::new(&self.device, &robot_meshes::mirrored(mesh), &label)
            } else {
                GpuMesh::new(&self.device, mesh, &label)
            };
            self.meshes.push(gpu);
        }
        self.lists.set_meshes(meshes.table().clone(), self.meshes.len() - N_KINDS);
        self.warnings.clear();
        self.warnings.extend_from_slice(meshes.warnings());
        self.warned_unknown_meshes = false;
        self.drawn = None;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(format!("uploading the robot meshes: {e}")));
        }
        Ok(())
    }

    /// What this renderer cannot draw, one line each: the mesh files that could not be loaded
    /// (one line per file, from [`RobotMeshes::warnings`]), and, once, mesh instances of a scene
    /// that it has no mesh for. For the application to print; empty when everything is drawn.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Whether spheres that lie wholly inside another solid of the scene are drawn: off by
    /// default, since they change no pixel (see `sphere_is_inside` in `scene.rs`; the robot's
    /// joint and bracket spheres inside its joint housings are a third of its spheres). On is
    /// for checking that claim.
    pub fn set_enclosed_spheres_drawn(&mut self, on: bool) {
        self.lists.keep_enclosed = on;
        self.drawn = None;
    }

    /// Incremental frames for sequences (off by default): each frame read back redraws, and
    /// antialiases, only the tiles of the image where something changed since the frame
    /// drawn before — where a changed instance is drawn now or was drawn then, or casts or
    /// cast a shadow — and keeps the rest of the previous frame. The frames are bit for bit
    /// those of full redraws; it saves most of the work when a small part of a still scene
    /// moves (the robot in front of the floor, the wall and the sky). A frame whose camera,
    /// light frustum or floor differ from the previous frame's is drawn whole, and so is every
    /// frame with MSAA.
    pub fn set_incremental(&mut self, on: bool) {
        self.last_redrawn = 1.0;
        self.incremental = on;
        if !on {
            self.drawn = None;
        }
    }

    /// The fraction of the image the last frame submitted redrew: 1 for a frame drawn whole,
    /// less for an incremental one ([`Renderer::set_incremental`]).
    pub fn last_frame_redrawn(&self) -> f32 {
        self.last_redrawn
    }

    /// The adapter in use: name, backend, device type and driver.
    pub fn adapter_info(&self) -> String {
        describe(&self.adapter_info)
    }

    /// The adapter, backend and settings (for `summary.json`).
    pub fn info(&self) -> super::RenderInfo {
        let i = &self.adapter_info;
        let s = &self.settings;
        super::RenderInfo {
            adapter: i.name.clone(),
            backend: format!("{:?}", i.backend),
            device_type: format!("{:?}", i.device_type),
            driver: format!("{} {}", i.driver, i.driver_info).trim().to_string(),
            msaa_samples: s.msaa,
            fxaa: s.fxaa,
            shadows: s.shadows,
            shadow_map_size: s.shadow_map_size,
            width: s.width,
            height: s.height,
        }
    }

    /// The settings this renderer was made for.
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// Capacity of the GPU instance buffer (instances). Grows only when a frame needs more.
    pub fn instance_capacity(&self) -> usize {
        self.instance_capacity
    }

    /// Renders one frame and reads it back.
    ///
    /// # Errors
    /// [`RenderError::InvalidScene`] for non-finite or negative values (named), or
    /// [`RenderError::Gpu`] when the device fails.
    pub fn render(&mut self, scene: &Scene, camera: &Camera) -> Result<image::RgbaImage, RenderError> {
        let mut img = image::RgbaImage::new(self.settings.width, self.settings.height);
        self.render_into(scene, camera, &mut img)?;
        Ok(img)
    }

    /// Like [`Renderer::render`] but writes into `out` (resized if needed), so a video loop
    /// reuses one image.
    ///
    /// # Errors
    /// As [`Renderer::render`].
    pub fn render_into(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        out: &mut image::RgbaImage,
    ) -> Result<(), RenderError> {
        // The slot a pipelined frame in flight does not use, so that frame stays readable.
        let slot = self.pending.as_ref().map_or(0, |(s, _)| 1 - s);
        let index = self.submit(scene, camera, Some(slot))?;
        self.read_back(slot, index, out)
    }

    /// Pipelined rendering for video: submits this frame, then reads back the frame of the
    /// previous call into `out` while this one renders (on a software rasteriser the CPU that
    /// would wait does the copy and the caller's PNG encoding meanwhile). Returns `true` when
    /// `out` holds the previous frame, `false` on the first call (nothing pending yet). Call
    /// [`Renderer::finish_pipelined`] after the last frame to get it.
    ///
    /// # Errors
    /// As [`Renderer::render`]; a scene error leaves the pending frame pending.
    pub fn render_pipelined(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        out: &mut image::RgbaImage,
    ) -> Result<bool, RenderError> {
        let slot = self.pending.as_ref().map_or(0, |(s, _)| 1 - s);
        let index = self.submit(scene, camera, Some(slot))?;
        let previous = self.pending.replace((slot, index));
        match previous {
            Some((prev_slot, prev_index)) => {
                self.read_back(prev_slot, prev_index, out)?;
                Ok(true)
            }
            None => Ok(false),
        }
    }

    /// Reads back the last frame of [`Renderer::render_pipelined`] into `out`; `false` when no
    /// frame is pending.
    ///
    /// # Errors
    /// [`RenderError::Gpu`] when the device fails.
    pub fn finish_pipelined(&mut self, out: &mut image::RgbaImage) -> Result<bool, RenderError> {
        match self.pending.take() {
            Some((slot, index)) => {
                self.read_back(slot, index, out)?;
                Ok(true)
            }
            None => Ok(false),
        }
    }

    /// Renders and resolves one frame and waits for the GPU, without reading it back
    /// (benchmarks; warming up).
    ///
    /// # Errors
    /// As [`Renderer::render`].
    pub fn draw(&mut self, scene: &Scene, camera: &Camera) -> Result<(), RenderError> {
        let index = self.submit(scene, camera, None)?;
        self.device
            .poll(wgpu::PollType::Wait { submission_index: Some(index), timeout: None })
            .map_err(|e| RenderError::Gpu(format!("waiting for the frame: {e}")))?;
        Ok(())
    }

    fn globals_for(&self, camera: &Camera) -> Globals {
        let aspect = self.settings.width as f32 / self.settings.height as f32;
        let view_proj = camera.view_proj(aspect);
        let inv_view_proj = view_proj.try_inverse().unwrap_or_else(Matrix4::identity);
        let l = Vector3::from(LIGHT_TOWARDS).normalize();

        // Orthographic light frustum fitted to what casts shadows: the light-space box around
        // the corners of the casters' bounds, so no texel is spent beyond them in either
        // direction. Half sizes are rounded up to 5 cm and the centre snapped to shadow texels
        // so the map does not shimmer when the robot moves a little.
        let (lo, hi) = if self.lists.any {
            (self.lists.bounds_min, self.lists.bounds_max)
        } else {
            (Vector3::repeat(-1.0), Vector3::repeat(1.0))
        };
        let light_view = Matrix4::look_at_rh(
            &Point3::from(l),
            &Point3::origin(),
            &if l.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() },
        );
        let mut ls_min = Vector3::repeat(f32::MAX);
        let mut ls_max = Vector3::repeat(f32::MIN);
        for corner in 0..8 {
            let pick = |bit: usize, a: f32, b: f32| if corner & bit == 0 { a } else { b };
            let p = Point3::new(pick(1, lo.x, hi.x), pick(2, lo.y, hi.y), pick(4, lo.z, hi.z));
            let q = light_view.transform_point(&p).coords;
            ls_min = ls_min.inf(&q);
            ls_max = ls_max.sup(&q);
        }
        const MARGIN: f32 = 0.02;
        let half = |a: f32, b: f32| ((0.5 * (b - a) + MARGIN) / 0.05).ceil() * 0.05;
        let (hx, hy) = (half(ls_min.x, ls_max.x), half(ls_min.y, ls_max.y));
        let n = self.shadow_map_size as f32;
        let (texel_x, texel_y) = (2.0 * hx / n, 2.0 * hy / n);
        let cx = (0.5 * (ls_min.x + ls_max.x) / texel_x).round() * texel_x;
        let cy = (0.5 * (ls_min.y + ls_max.y) / texel_y).round() * texel_y;
        let texel = texel_x.max(texel_y);
        // wgpu ortho: x, y to [-1, 1], view z in [max + margin, min - margin] (looking down -z)
        // to [0, 1].
        // Near and far on a 5 cm grid too: a frustum that stays the same from frame to frame
        // lets incremental frames keep the unchanged part of the image (`dirty.rs`).
        let (near, far) = ((-(ls_max.z + MARGIN) / 0.05).floor() * 0.05, (-(ls_min.z - MARGIN) / 0.05).ceil() * 0.05);
        #[rustfmt::skip]
        let ortho = Matrix4::new(
            1.0 / hx, 0.0, 0.0, -cx / hx,
            0.0, 1.0 / hy, 0.0, -cy / hy,
            0.0, 0.0, -1.0 / (far - near), -near / (far - near),
            0.0, 0.0, 0.0, 1.0,
        );
        let light_view_proj = ortho * light_view;

        Globals {
            view_proj: cols(&view_proj),
            inv_view_proj: cols(&inv_view_proj),
            light_view_proj: cols(&light_view_proj),
            eye: [camera.eye.x, camera.eye.y, camera.eye.z, 1.0],
            light_dir: [l.x, l.y, l.z, if self.settings.shadows { 1.0 } else { 0.0 }],
            floor: [0.0, CHECKER_TILE, 1.0 / self.shadow_map_size as f32, texel],
        }
    }

    fn upload_instances(&mut self, ranges: &mut Ranges) {
        self.staging.clear();
        ranges.solids.clear();
        for list in &self.lists.lists {
            let start = self.staging.len() as u32;
            self.staging.extend_from_slice(list);
            ranges.solids.push(start..self.staging.len() as u32);
        }
        for (list, out) in self.lists.annotations.iter().zip(&mut ranges.annotations) {
            let start = self.staging.len() as u32;
            self.staging.extend_from_slice(list);
            *out = start..self.staging.len() as u32;
        }
        if self.staging.len() > self.instance_capacity {
            self.instance_capacity = self.staging.len().next_power_of_two();
            self.instance_buffer = new_instance_buffer(&self.device, self.instance_capacity);
        }
        if !self.staging.is_empty() {
            self.queue.write_buffer(&self.instance_buffer, 0, bytemuck::cast_slice(&self.staging));
        }
    }

    /// Records and submits one frame; with `copy_out = Some(slot)` the resolved image is copied
    /// into readback buffer `slot`.
    fn submit(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        copy_out: Option<usize>,
    ) -> Result<wgpu::SubmissionIndex, RenderError> {
        // The ranges live in `self` between frames so that their list is reused.
        let mut ranges = std::mem::take(&mut self.ranges);
        let submitted = self.submit_with(scene, camera, copy_out, &mut ranges);
        self.ranges = ranges;
        submitted
    }

    fn submit_with(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        copy_out: Option<usize>,
        ranges: &mut Ranges,
    ) -> Result<wgpu::SubmissionIndex, RenderError> {
        camera.validate()?;
        self.lists.lod = Some(Lod {
            eye: camera.eye.coords,
            px_per_rad: 0.5 * self.settings.height as f32 / (0.5 * camera.fov_y_deg.to_radians()).tan(),
        });
        self.lists.build(scene)?;
        if self.lists.unknown_meshes > 0 && !self.warned_unknown_meshes {
            self.warned_unknown_meshes = true;
            let first = self.lists.first_unknown_mesh;
            let shape = scene.instances[first].shape;
            self.warnings.push(format!(
                "{} mesh instance{} of the scene (the first: instances[{first}], {shape:?}) {} not drawn: this \
                 renderer has no mesh for {}; make it with Renderer::with_robot for the model",
                self.lists.unknown_meshes,
                if self.lists.unknown_meshes == 1 { "" } else { "s" },
                if self.lists.unknown_meshes == 1 { "is" } else { "are" },
                if self.lists.unknown_meshes == 1 { "it" } else { "them" },
            ));
        }
        let mut globals = self.globals_for(camera);
        globals.floor[0] = scene.floor_height;
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        self.queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        self.upload_instances(ranges);
        let ranges = &*ranges;
        let frame = self.next_frame;
        self.next_frame += 1;
        // Some(frame before): only `self.dirty` is redrawn, the rest is kept.
        let base = if copy_out.is_some() { self.changed_tiles(&globals, ranges) } else { None };
        self.last_redrawn = 1.0;
        if base.is_some() {
            self.dirty.scissor_rects(&mut self.rects);
            // One rectangle around all changed shadow-map tiles: depth-only texels are cheap,
            // and every rectangle costs another pass over the casters' vertices (measured: 4 %
            // of a run's CPU time less than one rectangle per tile run).
            self.shadow_rects.clear();
            self.shadow_rects.extend(self.shadow_dirty.bounding_rect());
            let area: u32 = self.rects.iter().map(|r| r[2] * r[3]).sum();
            self.last_redrawn = area as f32 / (self.settings.width * self.settings.height) as f32;
        }
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });

        if self.settings.shadows {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.shadow_view,
                    depth_ops: Some(wgpu::Operations {
                        load: if base.is_some() { wgpu::LoadOp::Load } else { wgpu::LoadOp::Clear(1.0) },
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.shadow_bind_group, &[]);
            if base.is_some() {
                // Depth is a minimum over the casters, whatever their order: redrawing every
                // caster that meets a cleared rectangle restores exactly the full map there.
                for rect in &self.shadow_rects {
                    pass.set_scissor_rect(rect[0], rect[1], rect[2], rect[3]);
                    pass.set_pipeline(&self.shadow_clear_pipeline);
                    pass.draw(0..3, 0..1);
                    pass.set_pipeline(&self.shadow_pipeline);
                    self.draw_meshes_in(&mut pass, &ranges.solids, Some(rect), &self.light_boxes);
                    self.draw_meshes_in(&mut pass, &ranges.annotations, Some(rect), &self.light_boxes);
                }
            } else {
                pass.set_pipeline(&self.shadow_pipeline);
                self.draw_meshes(&mut pass, &ranges.solids);
                self.draw_meshes(&mut pass, &ranges.annotations);
            }
        }
        {
            let (view, resolve_target) = match &self.msaa_view {
                Some(msaa) => (msaa, Some(&self.color_view)),
                None => (&self.color_view, None),
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("main"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target,
                    ops: wgpu::Operations {
                        load: if base.is_some() { wgpu::LoadOp::Load } else { wgpu::LoadOp::Clear(wgpu::Color::BLACK) },
                        // The multisampled image is only needed until it is resolved.
                        store: if resolve_target.is_some() { wgpu::StoreOp::Discard } else { wgpu::StoreOp::Store },
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        // An incremental frame starts with a depth no fragment passes (see below).
                        load: wgpu::LoadOp::Clear(if base.is_some() { 0.0 } else { 1.0 }),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.main_bind_group, &[]);
            if let Some(bounds) = self.dirty.bounding_rect().filter(|_| base.is_some()) {
                // The changed tiles get the clear depth back; elsewhere every fragment fails
                // the depth test ("less", and "less or equal" for the sky at the far plane),
                // so the colour is kept. That way the opaque scene is drawn once, inside the
                // rectangle around those tiles, instead of once per rectangle: a frame's
                // vertices are processed as often as in a full redraw, not several times.
                pass.set_pipeline(&self.depth_open_pipeline);
                for rect in &self.rects {
                    pass.set_scissor_rect(rect[0], rect[1], rect[2], rect[3]);
                    pass.draw(0..3, 0..1);
                }
                pass.set_scissor_rect(bounds[0], bounds[1], bounds[2], bounds[3]);
                self.draw_opaque(&mut pass, ranges, Some(&bounds));
                // The x-ray test ("greater") would pass outside the changed tiles: per
                // rectangle, which are disjoint so the blend touches a pixel once.
                for rect in &self.rects {
                    pass.set_scissor_rect(rect[0], rect[1], rect[2], rect[3]);
                    self.draw_xray(&mut pass, ranges, Some(rect));
                }
            } else if base.is_none() {
                self.draw_opaque(&mut pass, ranges, None);
                self.draw_xray(&mut pass, ranges, None);
            }
        }
        if self.incremental {
            let mut drawn = self.drawn.take().unwrap_or_else(|| Drawn {
                frame,
                globals,
                staging: Vec::new(),
                ranges: ranges.clone(),
            });
            drawn.frame = frame;
            drawn.globals = globals;
            drawn.staging.clone_from(&self.staging);
            drawn.ranges.clone_from(ranges);
            self.drawn = Some(drawn);
        }
        if let Some(slot) = copy_out {
            let s = &mut self.slots[slot];
            s.frame = frame;
            s.base = base;
            if base.is_some() {
                s.changed.clone_from(&self.dirty);
            }
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.color_texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &self.readback[slot],
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(self.padded_row_bytes),
                        rows_per_image: Some(self.settings.height),
                    },
                },
                wgpu::Extent3d { width: self.settings.width, height: self.settings.height, depth_or_array_layers: 1 },
            );
        }
        let index = self.queue.submit(Some(encoder.finish()));
        match pollster::block_on(scope.pop()) {
            Some(e) => Err(RenderError::Gpu(format!("rendering the frame: {e}"))),
            None => Ok(index),
        }
    }

    /// The main pass's opaque draws; with `rect`, only the instances whose screen box meets it.
    fn draw_opaque(&self, pass: &mut wgpu::RenderPass<'_>, ranges: &Ranges, rect: Option<&[u32; 4]>) {
        // Front to back so early depth testing skips hidden fragments: meshes, then the
        // floor behind them, then the sky only where nothing was drawn.
        pass.set_pipeline(&self.mesh_pipeline);
        self.draw_meshes_in(pass, &ranges.solids, rect, &self.screen_boxes);
        self.draw_meshes_in(pass, &ranges.annotations, rect, &self.screen_boxes);
        pass.set_pipeline(&self.floor_pipeline);
        pass.draw(0..6, 0..1);
        pass.set_pipeline(&self.sky_pipeline);
        pass.draw(0..3, 0..1);
    }

    /// Last, with the whole depth buffer: the annotations' hidden parts.
    fn draw_xray(&self, pass: &mut wgpu::RenderPass<'_>, ranges: &Ranges, rect: Option<&[u32; 4]>) {
        pass.set_pipeline(&self.xray_pipeline);
        self.draw_meshes_in(pass, &ranges.annotations, rect, &self.screen_boxes);
    }

    fn draw_meshes(&self, pass: &mut wgpu::RenderPass<'_>, ranges: &[std::ops::Range<u32>]) {
        self.draw_meshes_in(pass, ranges, None, &[]);
    }

    /// Instanced draws of `ranges`; with `rect`, only the runs of instances whose box in the
    /// target (`boxes`, by instance) meets `rect` (the others cannot put a fragment in it),
    /// in buffer order.
    fn draw_meshes_in(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        ranges: &[std::ops::Range<u32>],
        rect: Option<&[u32; 4]>,
        boxes: &[[f32; 4]],
    ) {
        let meets = |i: u32| match rect {
            None => true,
            Some(r) => {
                let b = &boxes[i as usize];
                b[2] >= r[0] as f32
                    && b[0] <= (r[0] + r[2]) as f32
                    && b[3] >= r[1] as f32
                    && b[1] <= (r[1] + r[3]) as f32
            }
        };
        // One list per mesh, in the order of `self.meshes`.
        for (range, mesh) in ranges.iter().zip(&self.meshes) {
            let range = range.clone();
            if range.is_empty() {
                continue;
            }
            let mut bound = false;
            let mut i = range.start;
            while i < range.end {
                if !meets(i) {
                    i += 1;
                    continue;
                }
                let start = i;
                while i < range.end && meets(i) {
                    i += 1;
                }
                if !bound {
                    pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                    pass.set_vertex_buffer(1, self.instance_buffer.slice(..));
                    pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
                    bound = true;
                }
                pass.draw_indexed(0..mesh.index_count, 0, start..i);
            }
        }
    }

    /// For an incremental frame: marks in `self.dirty` the tiles that can differ from the
    /// frame in the colour target and fills `screen_boxes`; returns that frame's number, or
    /// `None` when this frame must be drawn whole (see [`Renderer::set_incremental`]).
    fn changed_tiles(&mut self, g: &Globals, ranges: &Ranges) -> Option<u64> {
        if !self.incremental || self.settings.msaa != 1 {
            return None;
        }
        let drawn = self.drawn.as_ref()?;
        let light = Vector3::new(g.light_dir[0], g.light_dir[1], g.light_dir[2]);
        // The shadow argument (`mark_box_and_shadow`) needs the eye above the floor and the
        // light above the horizon.
        if drawn.globals != *g || g.eye[2] <= g.floor[0] || light.z < 0.05 {
            return None;
        }
        let (w, h) = (self.settings.width, self.settings.height);
        let vp = Matrix4::from_fn(|r, c| g.view_proj[c][r]);
        let margin = if self.settings.shadows { SHADOW_REACH_TEXELS * g.floor[3] } else { 0.0 };
        let lvp = Matrix4::from_fn(|r, c| g.light_view_proj[c][r]);
        let n = self.shadow_map_size;
        self.screen_boxes.clear();
        self.light_boxes.clear();
        for inst in &self.staging {
            // Each instance's own boxes on screen and in the shadow map, for culling the draws
            // per rectangle. Every unit mesh lies in [-1, 1]³ (meshes.rs, tested): the model
            // matrix's image of that cube bounds an instance.
            let corners = box_corners(&inst.model, 0.0);
            self.screen_boxes.push(screen_box(&vp, w, h, &corners)?);
            self.light_boxes.push(screen_box(&lvp, n, n, &corners)?);
        }
        self.dirty.reset(w, h);
        self.shadow_dirty.reset(n, n);
        // List by list (mesh kind, solid or annotation): an instance that differs, or that
        // only one of the two frames has (a longer stripe, a part that changed its level of
        // detail), changes the image around its old and its new pose. The shadowed instances
        // that did not change receive the shadows of those that did.
        self.changed.clear();
        self.still_receivers.clear();
        let lists = ranges
            .solids
            .iter()
            .zip(&drawn.ranges.solids)
            .map(|lists| (lists, true))
            .chain(ranges.annotations.iter().zip(&drawn.ranges.annotations).map(|lists| (lists, false)));
        for ((new, old), shadowed) in lists {
            for k in 0..new.len().max(old.len()) as u32 {
                let (a, b) =
                    ((k < new.len() as u32).then_some(new.start + k), (k < old.len() as u32).then_some(old.start + k));
                if let (Some(a), Some(b)) = (a, b) {
                    let (now, then) = (&self.staging[a as usize], &drawn.staging[b as usize]);
                    if bytemuck::bytes_of(now) == bytemuck::bytes_of(then) {
                        if shadowed {
                            self.still_receivers.push(Aabb::around(&box_corners(&now.model, 0.0)));
                        }
                        continue;
                    }
                }
                self.changed.push((a, b));
            }
        }
        let shadowing = Shadowing { light, floor_z: g.floor[0], still_receivers: &self.still_receivers };
        let shadowing = self.settings.shadows.then_some(&shadowing);
        for &(a, b) in &self.changed {
            let poses = [a.map(|i| (&self.staging[i as usize], true)), b.map(|i| (&drawn.staging[i as usize], false))];
            for (inst, is_new) in poses.into_iter().flatten() {
                let grown = box_corners(&inst.model, margin);
                if !mark_box_and_shadow(&mut self.dirty, &vp, w, h, &grown, shadowing) {
                    return None;
                }
                // Its footprint in the shadow map (orthographic: w = 1); the new pose's box is
                // in `light_boxes` already.
                let t = match a.filter(|_| is_new) {
                    Some(i) => self.light_boxes[i as usize],
                    None => screen_box(&lvp, n, n, &box_corners(&inst.model, 0.0))?,
                };
                self.shadow_dirty.mark(t[0], t[1], t[2], t[3]);
            }
        }
        Some(drawn.frame)
    }

    /// Waits for submission `index` only (a later frame may still be rendering) and copies
    /// readback buffer `slot` into `out`.
    fn read_back(
        &mut self,
        slot: usize,
        index: wgpu::SubmissionIndex,
        out: &mut image::RgbaImage,
    ) -> Result<(), RenderError> {
        let (w, h) = (self.settings.width, self.settings.height);
        let (tx, rx) = mpsc::channel();
        let readback = &self.readback[slot];
        readback.map_async(wgpu::MapMode::Read, .., move |r| {
            // The receiver lives until after the poll below; a send error cannot happen.
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::Wait { submission_index: Some(index), timeout: None })
            .map_err(|e| RenderError::Gpu(format!("waiting for the readback: {e}")))?;
        rx.recv()
            .map_err(|_| RenderError::Gpu("readback callback never ran".to_string()))?
            .map_err(|e| RenderError::Gpu(format!("mapping the readback buffer: {e}")))?;
        if out.width() != w || out.height() != h {
            *out = image::RgbaImage::new(w, h);
        }
        {
            let data = readback
                .get_mapped_range(..)
                .map_err(|e| RenderError::Gpu(format!("reading the readback buffer: {e}")))?;
            let row = (w * 4) as usize;
            let dst: &mut [u8] = out;
            for (y, chunk) in dst.chunks_exact_mut(row).enumerate() {
                let start = y * self.padded_row_bytes as usize;
                chunk.copy_from_slice(&data[start..start + row]);
            }
        }
        readback.unmap();
        if let Some(fxaa) = &mut self.fxaa {
            let s = &self.slots[slot];
            fxaa.apply_frame(out, w as usize, h as usize, s.frame, s.base.map(|b| (&s.changed, b)));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Arrow, FloorMarker, Instance, Polyline, Shape};
    use nalgebra::Isometry3;

    /// `Globals` here and in `common.wgsl` have the same members at the same offsets, and the
    /// same size: the uniform buffer is this struct's bytes, read by the shaders as that one.
    #[test]
    fn globals_match_the_wgsl_struct() {
        let module = naga::front::wgsl::parse_str(include_str!("common.wgsl")).expect("common.wgsl parses");
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        let (handle, ty) =
            module.types.iter().find(|(_, t)| t.name.as_deref() == Some("Globals")).expect("struct Globals");
        let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("Globals is a struct") };
        let wgsl: Vec<(&str, u32)> = members.iter().map(|m| (m.name.as_deref().unwrap_or(""), m.offset)).collect();
        let rust = [
            ("view_proj", std::mem::offset_of!(Globals, view_proj)),
            ("inv_view_proj", std::mem::offset_of!(Globals, inv_view_proj)),
            ("light_view_proj", std::mem::offset_of!(Globals, light_view_proj)),
            ("eye", std::mem::offset_of!(Globals, eye)),
            ("light_dir", std::mem::offset_of!(Globals, light_dir)),
            ("floor", std::mem::offset_of!(Globals, floor)),
        ];
        let rust: Vec<(&str, u32)> = rust.iter().map(|&(n, o)| (n, o as u32)).collect();
        assert_eq!(wgsl, rust, "members and offsets");
        assert_eq!(*span as usize, std::mem::size_of::<Globals>(), "size");
        assert_eq!(layouter[handle].size, *span);
    }

    /// Three different frames: a box moving along y over a marker.
    fn scenes() -> Vec<Scene> {
        (0..3)
            .map(|k| {
                let y = 0.05 * k as f32;
                let mut s = Scene::default();
                s.instances.push(Instance {
                    shape: Shape::Box { half_extents: Vector3::new(0.05, 0.05, 0.1) },
                    pose: Isometry3::translation(0.0, y, -0.1),
                    color: [0.2, 0.3, 0.8, 1.0],
                });
                s.floor_markers.push(FloorMarker { xy: [0.1, -y], radius: 0.02, color: [0.9, 0.7, 0.1, 1.0] });
                s
            })
            .collect()
    }

    /// A small still scene (a wall-like slab, a floor marker) with a swinging "arm" above the
    /// floor, a growing tube and an arrow that appears: what a run's frames do.
    fn moving_scene(k: usize) -> Scene {
        let a = 0.15 * k as f32;
        let mut s = Scene { floor_height: -0.21, ..Scene::default() };
        s.instances.push(Instance {
            shape: Shape::Box { half_extents: Vector3::new(0.01, 0.2, 0.2) },
            pose: Isometry3::translation(0.2, 0.0, 0.0),
            color: [0.6, 0.6, 0.7, 1.0],
        });
        s.instances.push(Instance {
            shape: Shape::Cylinder { radius: 0.015, half_length: 0.08 },
            pose: Isometry3::new(Vector3::new(0.05, -0.05 + 0.02 * a.sin(), 0.0), Vector3::new(a, 0.3, 0.0)),
            color: [0.8, 0.3, 0.2, 1.0],
        });
        s.floor_markers.push(FloorMarker { xy: [0.0, 0.0], radius: 0.015, color: [0.9, 0.7, 0.1, 1.0] });
        if k >= 2 {
            s.arrows.push(Arrow {
                origin: nalgebra::Point3::new(0.18, 0.0, 0.05),
                vector: Vector3::new(-0.05 - 0.01 * k as f32, 0.0, 0.0),
                radius: 0.003,
                color: [0.9, 0.1, 0.1, 1.0],
            });
        }
        s.polylines.push(Polyline {
            points: (0..k).map(|i| nalgebra::Point3::new(0.19, -0.05 + 0.01 * i as f32, 0.02)).collect(),
            radius: 0.003,
            color: [0.2, 0.4, 0.9, 1.0],
        });
        s
    }

    /// Incremental frames are bit for bit full redraws: a moving part, its shadow, instances
    /// that appear, a camera that moves for one frame, a one-shot frame in between.
    #[test]
    fn incremental_frames_equal_full_redraws() {
        let settings =
            RenderSettings { width: 160, height: 120, msaa: 1, fxaa: true, shadows: true, shadow_map_size: 512 };
        let mut full = Renderer::new(&settings).unwrap_or_else(|e| panic!("{e}"));
        let mut inc = Renderer::new(&settings).unwrap_or_else(|e| panic!("{e}"));
        inc.set_incremental(true);
        let camera = |k: usize| {
            let mut c = Camera::default();
            if k == 6 {
                c.eye.x += 0.01;
            }
            c
        };
        let n = 10;
        let expected: Vec<image::RgbaImage> =
            (0..n).map(|k| full.render(&moving_scene(k), &camera(k)).expect("render")).collect();
        let mut got = Vec::new();
        let mut redrawn = Vec::new();
        let mut img = image::RgbaImage::new(1, 1);
        for k in 0..n {
            if inc.render_pipelined(&moving_scene(k), &camera(k), &mut img).expect("render_pipelined") {
                got.push(img.clone());
            }
            redrawn.push(inc.last_frame_redrawn());
            if k == 4 {
                // Draws into the same targets: the next frame must not keep its pixels.
                let other = inc.render(&moving_scene(0), &camera(0)).expect("render");
                assert!(other == expected[0], "one-shot frame in between");
            }
        }
        assert!(inc.finish_pipelined(&mut img).expect("finish"));
        got.push(img);
        for (k, (g, e)) in got.iter().zip(&expected).enumerate() {
            let differing = g.pixels().zip(e.pixels()).filter(|(a, b)| a != b).count();
            assert_eq!(differing, 0, "incremental frame {k}: {differing} pixels differ from a full redraw");
        }
        // Frame 0 and the moved camera (6, and 7 after it) are whole; the others redraw a part.
        eprintln!("redrawn fractions: {redrawn:?}");
        for (k, f) in redrawn.iter().enumerate() {
            if [0, 6, 7].contains(&k) {
                assert_eq!(*f, 1.0, "frame {k}");
            } else {
                assert!(*f < 0.8, "frame {k} redrew {f} of the image");
            }
        }
    }

    /// The instance ranges of a frame (one per mesh list, robot meshes included) are kept in
    /// the renderer and reused, for the frame drawn and for the incremental frames' copy of it.
    #[test]
    fn frames_reuse_their_instance_ranges() {
        let settings =
            RenderSettings { width: 64, height: 48, msaa: 1, fxaa: false, shadows: true, shadow_map_size: 256 };
        let mut r = Renderer::new(&settings).unwrap_or_else(|e| panic!("{e}"));
        r.set_incremental(true);
        let buffers = |r: &Renderer| {
            let drawn = &r.drawn.as_ref().expect("a frame drawn").ranges.solids;
            (r.ranges.solids.as_ptr(), r.ranges.solids.capacity(), drawn.as_ptr(), drawn.capacity())
        };
        r.draw(&moving_scene(1), &Camera::default()).expect("draw");
        let first = buffers(&r);
        assert_eq!(r.ranges.solids.len(), N_KINDS);
        for k in 2..5 {
            r.draw(&moving_scene(k), &Camera::default()).expect("draw");
            assert_eq!(buffers(&r), first, "frame {k}");
        }
    }

    #[test]
    fn pipelined_frames_equal_one_shot_frames_in_order() {
        let settings =
            RenderSettings { width: 96, height: 72, msaa: 4, fxaa: true, shadows: true, shadow_map_size: 256 };
        let mut r = Renderer::new(&settings).unwrap_or_else(|e| panic!("{e}"));
        let camera = Camera::default();
        let scenes = scenes();
        let expected: Vec<image::RgbaImage> = scenes.iter().map(|s| r.render(s, &camera).expect("render")).collect();
        // The frames differ, so an off-by-one in the pipelining cannot pass.
        assert_ne!(expected[0], expected[1]);
        let mut got = Vec::new();
        let mut img = image::RgbaImage::new(1, 1);
        for (k, s) in scenes.iter().enumerate() {
            let previous = r.render_pipelined(s, &camera, &mut img).expect("render_pipelined");
            assert_eq!(previous, k > 0, "frame {k}");
            if previous {
                got.push(img.clone());
            }
            // A one-shot frame in between must not disturb the pending one.
            if k == 1 {
                assert_eq!(r.render(&scenes[0], &camera).expect("render"), expected[0]);
            }
        }
        assert!(r.finish_pipelined(&mut img).expect("finish"));
        got.push(img.clone());
        assert!(!r.finish_pipelined(&mut img).expect("finish twice"), "nothing is pending any more");
        assert_eq!(got.len(), expected.len());
        for (k, (g, e)) in got.iter().zip(&expected).enumerate() {
            assert!(g == e, "pipelined frame {k} differs from the one-shot frame");
        }
    }
}
