//! The workspace-level tests: the whole chain from the config to the outputs (the paper's
//! outcome, the contact QP's, divergence handling, the two plants against each other, visual
//! regression against `tests/golden/`) and the documentation (every number it quotes from a run,
//! every link), in one binary so that it links once.

mod docs_pages;

mod config_reference;
mod crate_layers;
mod cross_plant;
mod divergence;
mod docs_links;
mod docs_numbers;
mod friction;
mod paper_outcome;
mod qp_outcome;
mod robots;
mod visual;
