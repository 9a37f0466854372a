#include "common/limits.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdint>
#include <string>

namespace texkit_cli {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// The --max-memory of the parsed (sub)command: only its option callbacks run. 0 =
// unlimited, UINT64_MAX = not given (use the default).
uint64_t g_budget = UINT64_MAX;

// Fixed libraries, thread stacks and allocator slack on top of the pixel budget.
constexpr uint64_t kCapHeadroom = uint64_t(512) << 20;

}  // namespace

uint64_t default_max_memory() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    if (pages <= 0 || page <= 0) return uint64_t(8) << 30;
    return uint64_t(pages) * uint64_t(page) / 4 * 3;
}

texkit::ReadLimits default_read_limits() {
    texkit::ReadLimits l;
    l.max_bytes = default_max_memory() / 2;
    return l;
}

void add_limit_options(CLI::App& app, texkit::ReadLimits* limits) {
    *limits = default_read_limits();
    app.add_option("--max-pixels", limits->max_pixels,
                   "Refuse images with more pixels (checked from the header, before "
                   "allocating)")
        ->check(CLI::Range(uint64_t(1), uint64_t(1) << 40));
    app.add_option_function<uint64_t>(
           "--max-memory",
           [limits](uint64_t bytes) {
               g_budget = bytes;
               limits->max_bytes = bytes / 2;
           },
           "Memory budget (e.g. 4GiB, 512MB; 0 = unlimited; default 3/4 of RAM): inputs "
           "needing over half of it as float are refused, allocations beyond it fail "
           "with exit 6")
        ->transform(CLI::AsSizeValue(false))
        ->default_str(std::to_string(default_max_memory() >> 20) + "MiB");
}

void apply_memory_cap() {
    if (kSanitized) return;
    const uint64_t budget = g_budget == UINT64_MAX ? default_max_memory() : g_budget;
    if (budget == 0) return;
    struct rlimit rl {};
    if (::getrlimit(RLIMIT_DATA, &rl) != 0) return;
    const uint64_t cap = budget + kCapHeadroom;
    // Only ever lower the limit (a caller's smaller ulimit -d wins).
    if (rl.rlim_cur != RLIM_INFINITY && uint64_t(rl.rlim_cur) <= cap) return;
    rl.rlim_cur = rlim_t(cap);
    if (rl.rlim_max != RLIM_INFINITY && rl.rlim_cur > rl.rlim_max)
        rl.rlim_cur = rl.rlim_max;
    ::setrlimit(RLIMIT_DATA, &rl);
}

}  // namespace texkit_cli
