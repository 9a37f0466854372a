// Fuzzes batch-manifest parsing (texkit::parse_manifest, docs/pipeline.md): the first
// byte picks JSON (even, e.g. '0') or TOML (odd, e.g. '1'), the rest is the manifest
// text (the seeds in tests/corpus/manifest/ start with '0' or '1'). A manifest that
// parses is planned as the runner would: shards and stamp paths, under rules like
// texgen's (a reserved key, neutral keys). Nothing is run and no input file is read
// (job_hash would read files; it is not called).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "texkit/jobs/batch.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    const auto format =
        data[0] & 1 ? texkit::ManifestFormat::Toml : texkit::ManifestFormat::Json;
    const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
    texkit::ManifestRules rules;
    rules.reserved_options = {"o", "output"};
    rules.output_neutral_options = {"threads", "q"};
    auto m = texkit::parse_manifest(text, format, "/nonexistent-fuzz-base", "fuzz", rules);
    if (!m) return 0;
    for (const auto& job : m->jobs) {
        for (const auto& o : job.options)
            if (o.bare_key() == "o")
                __builtin_trap();  // a reserved key must have been refused
        (void)texkit::stamp_path(job);
    }
    for (int n : {1, 3, 7})
        for (auto mode : {texkit::ShardMode::Hash, texkit::ShardMode::Index}) {
            size_t total = 0;
            for (int i = 0; i < n; ++i)
                total += texkit::jobs_in_shard(m.value(), {i, n}, mode).size();
            if (total != m->jobs.size())
                __builtin_trap();  // shards must cover every job once
        }
    (void)texkit::parse_shard(text.substr(0, 16));
    return 0;
}
