//! The `sandbox` binary: see `sandbox --help` and [`sandbox::cli`].

fn main() -> std::process::ExitCode {
    quiet_mesa_runtime_dir();
    keep_freed_memory();
    sandbox::cli::main()
}

/// Mesa's software Vulkan driver allocates and frees several megabytes per frame (command
/// storage, bins). glibc's defaults give such memory back to the kernel at every free (heap
/// trimming, or a fresh `mmap` per block) and page-fault it back in on the next frame: measured
/// 7 % of the CPU time of a rendering run, all of it in the kernel. Keeping up to 128 MiB of
/// freed memory in the process removes that. glibc only; elsewhere the allocator's defaults
/// stay.
fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only sets allocator parameters; called before any other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 128 << 20);
    }
}

/// Mesa's software Vulkan driver prints "error: XDG_RUNTIME_DIR is invalid or not set" on
/// headless machines (containers, CI, ssh without a login session), which reads like a failure
/// of the run. Give it a private runtime folder when the session has none. Done first thing,
/// while the process is still single-threaded.
fn quiet_mesa_runtime_dir() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_dir()) {
        return;
    }
    let dir = std::env::temp_dir().join("sandbox-xdg-runtime");
    if std::fs::create_dir_all(&dir).is_ok() {
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
        }
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}
