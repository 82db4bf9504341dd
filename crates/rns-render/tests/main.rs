//! rns-render's integration tests, in one binary so that it links once: the mesh visuals of the
//! real humanoids (Unitree G1, PAL Talos) against their goldens in `tests/golden/`, and what
//! happens to mesh visuals that cannot be drawn. Needs a wgpu adapter; without a GPU install
//! Mesa's llvmpipe: `apt-get install mesa-vulkan-drivers`.
//!
//! * **Regenerate the goldens**: `UPDATE_GOLDENS=1 cargo test -p rns-render --test integration
//!   robot_goldens` (then look at the PNGs before committing them).
//! * **On failure** `target/visual-failures/<name>_actual.png` and `<name>_diff.png` are
//!   written and their paths printed, as by the workspace's visual tests.

mod support;

mod mesh_visuals;
mod robot_goldens;
