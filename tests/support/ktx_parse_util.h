// ktx-parse (npm, by the glTF-Transform author), the independent KTX2 reader of the
// block-format CLI tests (test_cli_compress, test_cli_astc): a node script that prints
// a KTX2 file's vkFormat, DFD colour model, transfer, levels, faces, supercompression
// scheme and texel block dimensions as JSON.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "support/test_util.h"

namespace texkit_test {

// ktx-parse (npm) in the build tree: installs it once; empty when that is impossible.
inline std::string ktx_parse_script(const std::string& npm_dir) {
    if (!texkit_test::have_program("node")) return "";
    const std::string module = npm_dir + "/node_modules/ktx-parse";
    if (!std::filesystem::exists(module)) {
        if (!texkit_test::have_program("npm")) return "";
        const auto r = texkit_test::run("npm install --prefix " +
                                        texkit_test::quote(npm_dir) + " ktx-parse");
        if (r.exit_code != 0 || !std::filesystem::exists(module)) return "";
    }
    const std::string script = npm_dir + "/ktx_summary.mjs";
    std::ofstream(script) << R"(import { read } from 'ktx-parse';
import { readFileSync } from 'fs';
const c = read(new Uint8Array(readFileSync(process.argv[2])));
const d = c.dataFormatDescriptor[0];
console.log(JSON.stringify({vkFormat: c.vkFormat, colorModel: d.colorModel,
  transfer: d.transferFunction, levels: c.levels.length, faces: c.faceCount,
  scheme: c.supercompressionScheme, block: d.texelBlockDimension}));
)";
    return script;
}

}  // namespace texkit_test
