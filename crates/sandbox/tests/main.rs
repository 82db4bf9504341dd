//! The sandbox's integration tests, in one binary so that they link once (the Rerun recording
//! test, which needs the `rerun` feature and its own build, is `rerun_recording.rs`). Each module
//! is one topic; many run the real `sandbox` binary.

// Allocations are counted per thread, so the allocation tests run beside the others.
#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

#[path = "../../rns-control/tests/counting_alloc/mod.rs"]
mod counting_alloc;
mod output_common;
#[path = "../../rns-plant/tests/plant_common.rs"]
mod plant_common;
#[path = "../../rns-control/examples/support/posture.rs"]
mod posture;

mod breaking_points;
mod cli_errors;
mod config_fuzz;
mod exact_alloc;
mod exact_plant;
mod feasibility_config;
mod feasibility_runs;
mod feasibility_standing;
mod module_layers;
mod output_alloc;
mod output_csv;
mod output_fig2;
mod output_integrity;
mod output_summary;
mod output_times;
mod perturbation;
mod plot_cli;
mod rerun_off;
mod sweep_faults;
mod sweep_shards;
mod video_pipeline;
