// texkit/io/interrupt.h: cleaning up after an interrupted run (SIGINT, SIGTERM, SIGHUP).
//
// Every texkit writer goes through AtomicFile (io.h): it writes a temporary file beside
// the destination and renames it into place on success. While a temporary exists its
// path is held in a fixed, process-wide registry; remove_pending_temp_files() unlinks
// every registered path and is async-signal-safe (no allocation, no locks: only atomics
// and unlink(2)), so a signal handler can call it. An interrupted run therefore leaves
// the previous output untouched (rename(2) is atomic: readers see either the old or the
// new file, never a mix) and no temporary behind.
//
// The registry holds kMaxPendingTempFiles paths of up to kMaxTempPathLength bytes;
// a temporary that does not fit (more in flight at once, or a longer path) is still
// removed by AtomicFile's destructor on every normal or error path, but not by the
// signal-time cleanup. Registration is thread-safe and lock-free.
//
// The library installs no signal handler itself (that is the program's business): the
// texkit tools do it through install_interrupt_cleanup(), which a library user may call
// too. A handler only cleans up and re-raises the signal with its default action, so the
// parent sees the usual "killed by signal" status (a shell's 128 + signal number).
#pragma once

#include <cstddef>

#include "texkit/core/export.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

inline constexpr size_t kMaxPendingTempFiles = 64;
inline constexpr size_t kMaxTempPathLength = 1024;

// Adds `path` to the registry; returns the slot (>= 0) for unregister_temp_file, or -1
// when the registry is full or the path too long (see above). Thread-safe.
int register_temp_file(const char* path) noexcept;
// Removes the slot from the registry (the file itself is not touched). -1 is ignored.
void unregister_temp_file(int slot) noexcept;
// Unlinks every registered temporary; returns how many unlink calls succeeded.
// Async-signal-safe.
int remove_pending_temp_files() noexcept;
// Number of registered temporaries (tests, diagnostics).
size_t pending_temp_files() noexcept;

// The signal that interrupted the process (0 while none has arrived). A handler
// installed by install_interrupt_cleanup sets it before cleaning up; AtomicFile::commit
// refuses to rename once it is set (ErrorCode::Cancelled), so a thread racing with the
// handler cannot publish a file after cleanup has begun.
int interrupt_signal() noexcept;

// Bytes the handler writes to file descriptor `fd` (write(2)) after the cleanup and
// before re-raising: how a program that promised one JSON object on stdout (--json)
// still prints one when interrupted. The library never composes them: the program
// passes its own text (at most kMaxInterruptNoteLength bytes; longer is cut). nullptr
// clears it. Not thread-safe against a concurrent call (set it once, early).
inline constexpr size_t kMaxInterruptNoteLength = 512;
void set_interrupt_note(int fd, const char* text) noexcept;

// Installs handlers for SIGINT, SIGTERM and SIGHUP that record the signal, call
// remove_pending_temp_files() and re-raise the signal with its default action (the
// process ends as if the handler were not there). Signals the process ignores (a
// `nohup` run) stay ignored. Call once, early, from the main thread; later calls do
// nothing. Returns false if sigaction failed.
bool install_interrupt_cleanup() noexcept;

}  // namespace texkit
TEXKIT_PUBLIC_END
