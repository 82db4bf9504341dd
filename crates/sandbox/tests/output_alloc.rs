//! `Recorder::push` allocates nothing per step (CSV on, statistics, plot series reserved).

use crate::output_common::{realistic, Frame};
use sandbox::output::{Channels, Recorder};

#[test]
fn push_does_not_allocate() {
    let path = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("output_alloc.csv");
    let mut rec = Recorder::new(Channels::shipped(), Some(&path), 1).unwrap();
    rec.reserve_duration(3.0);
    let mut f = Frame::new(20);
    let steps = 3001;
    let mut allocations = 0;
    // Counted: everything after construction, including the CSV buffer's writes to disk and
    // 1 s of last-second window churn.
    for k in 0..steps {
        realistic(&mut f, k, 1e-3);
        let s = f.sample();
        allocations += crate::counting_alloc::count(|| rec.push(&s).unwrap()).1;
    }
    assert_eq!(allocations, 0, "allocations in {steps} pushes");
    assert_eq!(rec.csv_rows(), steps as u64);
    let record = rec.finish(1.0).unwrap();
    assert_eq!(record.series.len(), 301);
}
