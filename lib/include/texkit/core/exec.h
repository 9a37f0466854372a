// texkit/core/exec.h: the one way texkit runs work in parallel.
//
// An Executor is passed explicitly to every operation that can use threads (no hidden
// global pool). parallel_for splits [begin, end) into fixed chunks of `grain` items:
// chunk k is [begin + k*grain, min(end, begin + (k+1)*grain)). The boundaries depend on
// the grain only, never on the thread count, so a kernel that writes per item, or that
// reduces per chunk and combines chunks in index order (parallel_reduce), gives
// bit-identical results for any number of threads. Kernels stay single-threaded inside.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include "texkit/core/export.h"

TEXKIT_PUBLIC_BEGIN
namespace texkit {

class Executor {
public:
    // threads <= 0: one thread per hardware core. threads == 1 runs inline.
    explicit Executor(int threads = 0);
    ~Executor();
    Executor(const Executor&) = delete;
    Executor& operator=(const Executor&) = delete;

    int threads() const { return m_threads; }

    // Calls fn(chunk_begin, chunk_end) for every chunk; returns when all are done.
    // fn must be safe to call concurrently on disjoint chunks. Exceptions thrown by fn
    // propagate to the caller.
    void parallel_for(size_t begin, size_t end, size_t grain,
                      const std::function<void(size_t, size_t)>& fn) const;

    // Deterministic reduction: map(chunk_begin, chunk_end) per fixed chunk, then the
    // results are combined left to right in chunk order with combine(acc, next).
    template <class T, class Map, class Combine>
    T parallel_reduce(size_t begin, size_t end, size_t grain, T init, Map map,
                      Combine combine) const {
        if (end <= begin) return init;
        if (grain == 0) grain = 1;
        const size_t chunks = (end - begin + grain - 1) / grain;
        std::vector<T> partial(chunks, init);
        parallel_for(0, chunks, 1, [&](size_t c0, size_t c1) {
            for (size_t c = c0; c < c1; ++c) {
                const size_t b = begin + c * grain;
                const size_t e = b + grain < end ? b + grain : end;
                partial[c] = map(b, e);
            }
        });
        T acc = init;
        for (auto& p : partial) acc = combine(acc, p);
        return acc;
    }

    // Rows per chunk so that each task gets about `texels_per_task` texels of work
    // (OIIO's parallel_image uses ~16k texels as the minimum).
    static size_t row_grain(size_t row_length, size_t texels_per_task = 16384);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    int m_threads = 1;
};

}  // namespace texkit
TEXKIT_PUBLIC_END
