//! Panics of the geometry libraries, caught and turned into errors without
//! a word on stderr: the default panic hook prints `thread 'main' panicked
//! at …` before the unwind reaches the `catch_unwind`, which told users of
//! a crash that did not happen (issue 14).

use std::cell::Cell;
use std::panic::{self, AssertUnwindSafe};
use std::sync::Once;

thread_local! {
    /// Whether this thread is inside [`catch`]: its panics are expected.
    static CATCHING: Cell<bool> = const { Cell::new(false) };
}

static HOOK: Once = Once::new();

/// Runs `f`; a panic inside it is the error, as the panic's message, and
/// prints nothing. Panics elsewhere, and on other threads, are reported by
/// the hook that was installed before.
pub(crate) fn catch<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if !CATCHING.with(Cell::get) {
                previous(info);
            }
        }));
    });
    let outer = CATCHING.with(|c| c.replace(true));
    let result = panic::catch_unwind(AssertUnwindSafe(f));
    CATCHING.with(|c| c.set(outer));
    result.map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".into())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_caught_panic_is_an_error() {
        let r: Result<(), String> = catch(|| panic!("the library's assertion"));
        assert_eq!(r, Err("the library's assertion".into()));
        assert_eq!(catch(|| 7), Ok(7));
        assert!(!CATCHING.with(Cell::get));
    }
}
