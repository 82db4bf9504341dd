//! The perturbation layer in the real closed loop (docs/perturbations.md): off is bit-identical,
//! on is deterministic per seed and changes only what it should, delays shift by exactly k
//! steps, the logs report the truth, and Rapier's joint friction follows the shared law.

use std::path::{Path, PathBuf};

use nalgebra::{DVector, Vector3};
use rns_control::{Configuration, Data, Model};
use rns_plant::{friction_torque, JointFriction, PlantSettings, RapierPlant};
use sandbox::config::{load_config, SandboxConfig};
use sandbox::scenario::{run, run_with_sinks, RunError, RunOptions, StepSink, StepView};

fn shipped_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml")
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn csv_of(config: &SandboxConfig, name: &str) -> Vec<u8> {
    let dir = out_dir(name);
    let opts =
        RunOptions { out_dir: dir.clone(), render_frames: false, progress: false, write_csv: true, write_plot: false };
    run(config, &opts, None).unwrap();
    std::fs::read(dir.join("timeseries.csv")).unwrap()
}

/// The shipped scenario with its `[perturbation]` section absent, and with it present, every value
/// written out at its "off" value and a seed: the same CSV, bit for bit (3 s: the wipe, the
/// force and the CoM motion are all under way, and the CSV logs every step).
#[test]
fn every_perturbation_off_is_bit_identical_to_no_section() {
    let text = std::fs::read_to_string(shipped_path()).unwrap();
    let cut = text.find("[perturbation]").expect("the shipped file has the section");
    assert!(text[cut..].contains("[perturbation.friction]"));
    let dir = out_dir("perturbation_absent_cfg");
    std::fs::create_dir_all(&dir).unwrap();
    let absent = dir.join("absent.toml");
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/hoap2.urdf");
    let without = text[..cut].replace("urdf = \"hoap2.urdf\"", &format!("urdf = {:?}", urdf.display().to_string()));
    std::fs::write(&absent, without).unwrap();
    let sets = ["simulation.duration=3", "output.log_every=1", "output.frames=false"]
        .map(|s| sandbox::config::parse_set_arg(s).unwrap());
    let a = load_config(&absent, &sets).unwrap();
    let mut sets_b = sets.to_vec();
    sets_b.push(sandbox::config::parse_set_arg("perturbation.seed=987654321").unwrap());
    let b = load_config(&shipped_path(), &sets_b).unwrap();
    assert!(b.perturbation.is_off() && b.perturbation.seed == 987654321);
    let (ca, cb) = (csv_of(&a, "perturbation_absent"), csv_of(&b, "perturbation_zero"));
    assert!(ca.len() > 3000 * 100, "one row per step");
    assert!(ca == cb, "perturbation off must not change a single bit of the CSV");
}

/// Everything a sink sees at one step, owned.
#[derive(Clone, Debug, PartialEq)]
struct Seen {
    q: Configuration,
    v: DVector<f64>,
    push: Vector3<f64>,
    mq: Configuration,
    mv: DVector<f64>,
    mpush: Vector3<f64>,
    tau_ref: DVector<f64>,
    applied: DVector<f64>,
    belief_com: Vector3<f64>,
    true_com: Vector3<f64>,
    true_com_des: Vector3<f64>,
}

#[derive(Default)]
struct Recorder(Vec<Seen>);

impl StepSink for Recorder {
    fn record(&mut self, s: &StepView) -> Result<(), RunError> {
        self.0.push(Seen {
            q: s.q.clone(),
            v: s.v.clone(),
            push: s.hand_push_force,
            mq: s.measured_q.clone(),
            mv: s.measured_v.clone(),
            mpush: s.measured_push_force,
            tau_ref: s.report.tau_ref.clone(),
            applied: s.applied_torque.clone(),
            belief_com: s.report.com,
            true_com: s.truth.com,
            true_com_des: s.truth.com_desired,
        });
        Ok(())
    }
}

fn watch(sets: &[&str]) -> Vec<Seen> {
    let mut all = vec!["simulation.duration=0.3", "output.frames=false"];
    all.extend_from_slice(sets);
    let sets: Vec<_> = all.iter().map(|s| sandbox::config::parse_set_arg(s).unwrap()).collect();
    let config = load_config(&shipped_path(), &sets).unwrap();
    let mut rec = Recorder::default();
    run_with_sinks(&config, &mut [&mut rec]).unwrap();
    assert_eq!(rec.0.len(), 301);
    rec.0
}

#[test]
fn noise_is_deterministic_per_seed_and_touches_only_its_channel() {
    let angle = watch(&["perturbation.sensing.joint_angle_noise=1e-3", "perturbation.seed=1"]);
    assert_eq!(angle, watch(&["perturbation.sensing.joint_angle_noise=1e-3", "perturbation.seed=1"]), "same seed");
    let other = watch(&["perturbation.sensing.joint_angle_noise=1e-3", "perturbation.seed=2"]);
    assert_ne!(angle[5].mq.joints, other[5].mq.joints, "another seed, other noise");
    for s in &angle {
        assert_eq!((s.mq.base, &s.mv, s.mpush), (s.q.base, &s.v, s.push), "only θ is noisy");
        assert_ne!(s.mq.joints, s.q.joints);
        let worst = (&s.mq.joints - &s.q.joints).amax();
        assert!(worst < 6e-3, "6σ: {worst}");
        assert_eq!(s.applied, s.tau_ref, "no actuator delay");
    }
    let force = watch(&["perturbation.sensing.force_noise=0.1", "perturbation.seed=1"]);
    for s in &force {
        assert_eq!((&s.mq, &s.mv), (&s.q, &s.v), "only the force is noisy");
        assert_ne!(s.mpush, s.push);
    }
    // Adding force noise leaves the angle noise of the same seed as it was (independent streams):
    // the first step's measurement is the same state plus the same draw.
    let both = watch(&[
        "perturbation.sensing.joint_angle_noise=1e-3",
        "perturbation.sensing.force_noise=0.1",
        "perturbation.seed=1",
    ]);
    assert_eq!(both[0].mq, angle[0].mq);
    assert_eq!(both[0].mpush, force[0].mpush);
}

#[test]
fn sensor_and_actuator_delays_shift_by_exactly_k_steps() {
    let (k, k2) = (3usize, 2usize);
    let seen = watch(&[
        &format!("perturbation.latency.sensor_steps={k}"),
        &format!("perturbation.latency.actuator_steps={k2}"),
    ]);
    for (n, s) in seen.iter().enumerate() {
        let past = &seen[n.saturating_sub(k)];
        assert_eq!((&s.mq, &s.mv, s.mpush), (&past.q, &past.v, past.push), "step {n}: the state of step n − {k}");
        assert_eq!(s.applied, seen[n.saturating_sub(k2)].tau_ref, "step {n}: the torques of step n − {k2}");
    }
    // The delay matters: the torques differ from the undelayed run's once the state moves.
    let plain = watch(&[]);
    assert_ne!(seen[200].applied, plain[200].applied);
}

#[test]
fn model_error_logs_the_truth_not_the_belief() {
    let seen = watch(&[
        "perturbation.model.com_offset=0.005",
        "perturbation.model.mass_spread_percent=20",
        "perturbation.seed=4",
    ]);
    let model = Model::from_urdf_file(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/hoap2.urdf")).unwrap();
    let mut data = Data::new(&model);
    for s in [&seen[0], &seen[150], &seen[300]] {
        assert_eq!((&s.mq, &s.mv), (&s.q, &s.v), "model error alone: exact sensing");
        rns_control::forward_kinematics(&model, &mut data, &s.q, &s.v);
        rns_control::center_of_mass(&model, &mut data);
        assert_eq!(s.true_com, data.com, "the logged CoM is the plant's on the true model");
        assert!((s.belief_com - s.true_com).norm() > 1e-4, "the controller believes otherwise");
    }
    // The task is an offset from the true start: no true CoM error at t = 0.
    assert_eq!(seen[0].true_com_des, seen[0].true_com);
}

/// One joint (RARM4) driven from rest, the robot free-floating without gravity: Rapier's own joint
/// friction gives the velocity the shared law (plant/friction.rs) predicts from the frictionless
/// velocity and the joint's effective inverse inertia, for sticking, sliding and viscous friction.
#[test]
fn rapier_joint_friction_follows_the_shared_law() {
    let model = crate::plant_common::model();
    let q0 = crate::plant_common::q_init(&model);
    let n = model.n_joints();
    let j = model.joint_index("RARM4").unwrap().index();
    let dt = 1e-3;
    let step = |friction: Vec<JointFriction>, tau_j: f64| {
        let settings = PlantSettings { joint_friction: friction, ..crate::plant_common::free_settings() };
        let mut plant = RapierPlant::new(&model, &q0, &settings).unwrap();
        let mut tau = DVector::zeros(n);
        tau[j] = tau_j;
        plant.step(&tau).unwrap();
        let mut q = q0.clone();
        let mut v = DVector::zeros(model.nv());
        plant.state(&mut q, &mut v);
        v
    };
    let only = |f: JointFriction| {
        let mut all = vec![JointFriction::NONE; n];
        all[j] = f;
        all
    };
    let tau = 0.05;
    let free = step(Vec::new(), tau);
    let w = free[6 + j] / (dt * tau);
    assert!(w > 0.0);
    for (f, tau_j) in [
        (JointFriction { coulomb: 2.0 * tau, viscous: 0.0 }, tau),
        (JointFriction { coulomb: 0.5 * tau, viscous: 0.0 }, tau),
        (JointFriction { coulomb: 0.0, viscous: 0.02 }, tau),
        (JointFriction { coulomb: 0.3 * tau, viscous: 0.02 }, tau),
    ] {
        let v = step(only(f), tau_j);
        let v_free = free[6 + j];
        let want = v_free + dt * w * friction_torque(&f, v_free, w, dt);
        let got = v[6 + j];
        assert!((got - want).abs() < 1e-6 * v_free.abs() + 1e-12, "{f:?}: Rapier {got}, law {want} (free {v_free})");
    }
    // Friction on every joint, none loaded: nothing moves, nothing chatters.
    let still = step(vec![JointFriction { coulomb: 0.1, viscous: 0.01 }; n], 0.0);
    assert!(still.amax() < 1e-12, "{}", still.amax());
}

/// Every knob on at once: `config_used.toml` records the seed and every value, and running it
/// again gives the same CSV bit for bit.
#[test]
fn config_used_reproduces_a_perturbed_run_bit_for_bit() {
    let sets = [
        "simulation.duration=1",
        "output.log_every=1",
        "output.frames=false",
        "perturbation.seed=31",
        "perturbation.model.mass_spread_percent=2",
        "perturbation.model.com_offset=0.001",
        "perturbation.model.armature_scale=0.8",
        "perturbation.sensing.joint_angle_noise=2e-4",
        "perturbation.sensing.joint_velocity_noise=1e-3",
        "perturbation.sensing.base_orientation_noise=1e-4",
        "perturbation.sensing.force_noise=0.02",
        "perturbation.sensing.force_cutoff_hz=100",
        "perturbation.sensing.encoder_counts=100000",
        "perturbation.latency.sensor_steps=2",
        "perturbation.latency.actuator_steps=1",
        "perturbation.friction.coulomb=0.002",
        "perturbation.friction.viscous=0.001",
    ]
    .map(|s| sandbox::config::parse_set_arg(s).unwrap());
    let first = load_config(&shipped_path(), &sets).unwrap();
    let a = csv_of(&first, "perturbed_a");
    let used = Path::new(env!("CARGO_TARGET_TMPDIR")).join("perturbed_a/config_used.toml");
    let text = std::fs::read_to_string(&used).unwrap();
    assert!(text.contains("seed = 31") && text.contains("encoder_counts = 100000"), "{text}");
    let again = load_config(&used, &[]).unwrap();
    assert_eq!(again, first);
    let b = csv_of(&again, "perturbed_b");
    assert!(a == b, "config_used.toml must reproduce the perturbed run");
    let plain = csv_of(&load_config(&shipped_path(), &sets[..3]).unwrap(), "perturbed_plain");
    assert!(a != plain, "the perturbations change the run");
}
