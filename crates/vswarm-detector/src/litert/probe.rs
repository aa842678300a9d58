//! LiteRT's model reading tried in a child process before the twin's own: LiteRT 2.1.4 reads some
//! damaged models that TensorFlow Lite accepts out of bounds and dies of SIGSEGV (the model fuzz
//! target's eighth find, rebuilt in `tests/real_model.rs`), which would end the twin with them. A
//! forked child reads the model and exits; if it dies of a signal, the model is refused.

use std::ffi::{CStr, c_char, c_int, c_ulong};
use std::time::{Duration, Instant};

use litert_sys as sys;

/// How long the child may take to read a model before it is given up on (and the model read in
/// the process as before).
const PATIENCE: Duration = Duration::from_secs(60);

type Create = unsafe extern "C" fn(*const c_char, *mut sys::LiteRtModel) -> sys::LiteRtStatus;
type Barrier = unsafe extern "C" fn(
    Create,
    *const c_char,
    *mut sys::LiteRtModel,
    *mut sys::LiteRtStatus,
    *mut c_char,
    c_ulong,
) -> c_int;

/// Reads the model at `path` with `create` (through `barrier`) in a child process. An error
/// naming the signal if the child died of one, or the status if it left otherwise than after
/// LiteRT returned; otherwise `Ok`, also when no child could be made or it did not finish in
/// time (then nothing is known and the caller reads the model itself).
pub(crate) fn reading_survives(
    barrier: Barrier,
    create: Create,
    path: &CStr,
) -> Result<(), String> {
    // SAFETY: fork, then in the child only async-signal-safe calls besides LiteRT's reading of
    // the file (glibc's fork leaves malloc usable in the child); the child never returns.
    let pid = unsafe { libc::fork() };
    if pid < 0 {
        return Ok(());
    }
    if pid == 0 {
        // SAFETY: the child: stderr to /dev/null, read the model, leave without running any of
        // the parent's exit handlers.
        unsafe {
            let null = libc::open(c"/dev/null".as_ptr(), libc::O_WRONLY);
            if null >= 0 {
                libc::dup2(null, 2);
            }
            let mut model: sys::LiteRtModel = std::ptr::null_mut();
            let mut status: sys::LiteRtStatus = 0;
            let mut what = [0 as c_char; 64];
            barrier(
                create,
                path.as_ptr(),
                &mut model,
                &mut status,
                what.as_mut_ptr(),
                64,
            );
            libc::_exit(0);
        }
    }
    let start = Instant::now();
    loop {
        let mut status: c_int = 0;
        // SAFETY: waiting for our own child, without blocking.
        let done = unsafe { libc::waitpid(pid, &mut status, libc::WNOHANG) };
        if done == pid {
            if libc::WIFSIGNALED(status) {
                return Err(format!(
                    "LiteRT crashed reading it (signal {}, in a probe process): the file is \
                     damaged in a way TensorFlow Lite does not check",
                    libc::WTERMSIG(status)
                ));
            }
            // The child leaves with 0 once LiteRT returns; anything else ended it inside LiteRT
            // (under a fuzzer, its allocation limit).
            let code = libc::WEXITSTATUS(status);
            if code != 0 {
                return Err(format!(
                    "LiteRT failed reading it (exit status {code}, in a probe process): the \
                     file is damaged in a way TensorFlow Lite does not check"
                ));
            }
            return Ok(());
        }
        if done < 0 {
            return Ok(());
        }
        if start.elapsed() > PATIENCE {
            // SAFETY: our own child, killed and reaped.
            unsafe {
                libc::kill(pid, libc::SIGKILL);
                libc::waitpid(pid, &mut status, 0);
            }
            return Ok(());
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}
