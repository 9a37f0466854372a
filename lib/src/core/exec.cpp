// Executor over oneTBB: a task_arena with the requested concurrency; chunks are fixed
// by the grain (simple_partitioner never splits a chunk further), so per-chunk work is
// the same whatever the thread count.
#include "texkit/core/exec.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <thread>

namespace texkit {

struct Executor::Impl {
    tbb::task_arena arena;
    explicit Impl(int n) : arena(n) {}
};

Executor::Executor(int threads) {
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    // TBB refuses (with a warning) arenas wider than the machine; more threads than
    // cores would not run concurrently anyway. Chunking never depends on this number.
    threads = std::min(threads, int(std::max(1u, std::thread::hardware_concurrency())));
    m_threads = threads;
    if (threads > 1) m_impl = std::make_unique<Impl>(threads);
}

Executor::~Executor() = default;

void Executor::parallel_for(size_t begin, size_t end, size_t grain,
                            const std::function<void(size_t, size_t)>& fn) const {
    if (end <= begin) return;
    if (grain == 0) grain = 1;
    const size_t chunks = (end - begin + grain - 1) / grain;
    auto run_chunk = [&](size_t c) {
        const size_t b = begin + c * grain;
        fn(b, std::min(end, b + grain));
    };
    if (!m_impl || chunks == 1) {
        for (size_t c = 0; c < chunks; ++c) run_chunk(c);
        return;
    }
    m_impl->arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, chunks, 1),
            [&](const tbb::blocked_range<size_t>& r) {
                for (size_t c = r.begin(); c < r.end(); ++c) run_chunk(c);
            },
            tbb::simple_partitioner());
    });
}

size_t Executor::row_grain(size_t row_length, size_t texels_per_task) {
    if (row_length == 0) return 1;
    return std::max<size_t>(1, texels_per_task / row_length);
}

}  // namespace texkit
