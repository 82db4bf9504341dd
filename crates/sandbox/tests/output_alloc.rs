//! `Recorder::push` allocates nothing per step (CSV on, statistics, plot series reserved).

mod output_common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use output_common::{realistic, Frame};
use sandbox::output::{Channels, Recorder};

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    // Const-initialised Cell: reading it never allocates, so it is safe inside the allocator.
    static ARMED: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ARMED.with(|a| a.get()) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ARMED.with(|a| a.get()) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn push_does_not_allocate() {
    let path = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("output_alloc.csv");
    let mut rec = Recorder::new(Channels::hoap2(), Some(&path), 1).unwrap();
    rec.reserve_duration(3.0);
    let mut f = Frame::new(20);
    let steps = 3001;
    // Counted: everything after construction, including the CSV buffer's writes to disk and
    // 1 s of last-second window churn.
    for k in 0..steps {
        realistic(&mut f, k, 1e-3);
        let s = f.sample();
        ARMED.with(|a| a.set(true));
        rec.push(&s).unwrap();
        ARMED.with(|a| a.set(false));
    }
    assert_eq!(ALLOCS.load(Ordering::Relaxed), 0, "allocations in {steps} pushes");
    assert_eq!(rec.csv_rows(), steps as u64);
    let record = rec.finish(1.0).unwrap();
    assert_eq!(record.series.len(), 301);
}
