//! Contact margins of the two foot-wrench distributions on the exact model (no physics engine):
//! the paper's scenario and a harder variant (40 mm CoM shift, 6 N push), each with
//! `distribution = "pseudo-inverse"` and `"qp"`. The soles are held by ideal constraints (a KKT
//! solve each step, as in `tests/closed_loop_exact.rs`), the wall is the 1000 N/m spring.
//!
//! For the controller's reference foot wrenches (what it asks the floor for) and for the
//! constraint wrenches of the welded soles (what the welds give), over the whole run: the
//! smallest CoP distance inside the sole polygon, the largest friction use ‖f_t‖/f_n, the
//! smallest normal force, the largest torsion ratio |n_z|/f_n; then the peak task errors and the
//! QP's solved and relaxed steps.
//!
//! `cargo run --release -p rns-control --example distribution_margins`

mod support;

use rns_control::controller::Distribution;
use rns_control::task::TaskSpec;
use rns_control::Model;
use support::margins::{harder_task, run};

fn main() {
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap();
    let shipped = TaskSpec::default();
    let hard = harder_task();
    println!(
        "| scenario | distribution | wrenches | min CoP margin [mm] | max friction use | min f_z [N] | max |n_z|/f_z [mm] |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut tails = Vec::new();
    for (name, task) in [("shipped", &shipped), ("CoM 40 mm, push 6 N", &hard)] {
        for d in [Distribution::PseudoInverse, Distribution::Qp] {
            let o = run(&model, task, d);
            for (kind, m) in [("reference", o.reference), ("welded", o.welded)] {
                println!(
                    "| {name} | {} | {kind} | {:.2} | {:.3} | {:.2} | {:.2} |",
                    d.as_str(),
                    m.min_cop_mm,
                    m.max_friction,
                    m.min_fz,
                    1e3 * m.max_torsion_m
                );
            }
            tails.push(format!(
                "| {name} | {} | {:.3} | {:.4} | {:.3} | {:.2e} | {:.2e} | {} | {} / {} / {} |",
                d.as_str(),
                o.peak_hand_mm,
                o.peak_force_n,
                o.peak_com_mm,
                o.final_hand_mm,
                o.final_com_mm,
                o.solved,
                o.relaxed[1],
                o.relaxed[2],
                o.relaxed[3]
            ));
        }
    }
    println!();
    println!("| scenario | distribution | peak hand err [mm] | peak force err [N] | peak CoM err [mm] | final hand err [mm] | final CoM err [mm] | QP solved steps | relaxed: margin / momentum / failed |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for t in tails {
        println!("{t}");
    }
}
