// The temporary-file registry and the signal-time cleanup of texkit/io/interrupt.h.
//
// Slot states: 0 free, 1 being filled or emptied (owned by one thread), 2 published.
// A thread claims a free slot with a compare-exchange 0 -> 1, copies the path, and
// publishes it with a release store of 2; the signal handler only reads slots in state
// 2 (acquire), so it never sees a half-copied path. Unregistering is the reverse
// (2 -> 1 -> 0). Once a signal has arrived no new slot is published, so the handler's
// sweep cannot miss a file created while it runs.
#include "texkit/io/interrupt.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>

namespace texkit {
namespace {

struct Slot {
    std::atomic<int> state{0};
    char path[kMaxTempPathLength]{};
};

// Constant-initialised (zero, in .bss): no static initialiser touching its 17 pages at
// every process start.
constinit Slot g_slots[kMaxPendingTempFiles];
std::atomic<int> g_signal{0};
std::atomic<bool> g_installed{false};
char g_note[kMaxInterruptNoteLength];
std::atomic<size_t> g_note_length{0};
int g_note_fd = -1;

static_assert(std::atomic<int>::is_always_lock_free, "the handler needs lock-free atomics");

void on_interrupt(int sig) {
    g_signal.store(sig);
    remove_pending_temp_files();
    if (const size_t n = g_note_length.load(); n > 0) {
        const ssize_t ignored = ::write(g_note_fd, g_note, n);
        (void)ignored;  // nothing to do about a failed write here
    }
    // Default action, then re-raise: the exit status says "killed by SIG".
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    sigaction(sig, &dfl, nullptr);
    raise(sig);
}

}  // namespace

int register_temp_file(const char* path) noexcept {
    const size_t n = std::strlen(path);
    if (n >= kMaxTempPathLength || g_signal.load() != 0) return -1;
    for (size_t i = 0; i < kMaxPendingTempFiles; ++i) {
        int expected = 0;
        if (!g_slots[i].state.compare_exchange_strong(expected, 1)) continue;
        std::memcpy(g_slots[i].path, path, n + 1);
        g_slots[i].state.store(2, std::memory_order_release);
        return int(i);
    }
    return -1;
}

void unregister_temp_file(int slot) noexcept {
    if (slot < 0 || size_t(slot) >= kMaxPendingTempFiles) return;
    int expected = 2;
    if (g_slots[slot].state.compare_exchange_strong(expected, 1))
        g_slots[slot].state.store(0, std::memory_order_release);
}

int remove_pending_temp_files() noexcept {
    int removed = 0;
    for (auto& s : g_slots)
        if (s.state.load(std::memory_order_acquire) == 2 && ::unlink(s.path) == 0)
            ++removed;
    return removed;
}

size_t pending_temp_files() noexcept {
    size_t n = 0;
    for (auto& s : g_slots) n += s.state.load(std::memory_order_acquire) == 2;
    return n;
}

void set_interrupt_note(int fd, const char* text) noexcept {
    g_note_length.store(0);
    if (!text) return;
    const size_t n = std::min(std::strlen(text), kMaxInterruptNoteLength);
    std::memcpy(g_note, text, n);
    g_note_fd = fd;
    g_note_length.store(n);
}

int interrupt_signal() noexcept {
    return g_signal.load();
}

bool install_interrupt_cleanup() noexcept {
    if (g_installed.exchange(true)) return true;
    bool ok = true;
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        struct sigaction old {};
        if (sigaction(sig, nullptr, &old) != 0) {
            ok = false;
            continue;
        }
        if (old.sa_handler == SIG_IGN) continue;  // nohup, `trap '' INT`: keep ignoring
        struct sigaction sa {};
        sa.sa_handler = on_interrupt;
        sigfillset(&sa.sa_mask);  // no other handler interleaves with the sweep
        sa.sa_flags = 0;
        if (sigaction(sig, &sa, nullptr) != 0) ok = false;
    }
    return ok;
}

}  // namespace texkit
