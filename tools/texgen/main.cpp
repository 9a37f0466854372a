// texgen: builds texture assets (mip chains, rip-maps, SATs, normal maps, AO, noise,
// batches). Each subcommand lives in its own cmd_*.cpp and registers itself.
#include "common/subcommand.h"

int main(int argc, char** argv) {
    return texkit_cli::run_subcommand_tool(
        "texgen", "texgen: build texture assets (mipmaps and more) with texkit", argc, argv,
        {"texgen mipmap albedo.png -o albedo.tx.exr", "texgen batch textures.json --jobs 4",
         "texgen SUBCOMMAND --help"});
}
