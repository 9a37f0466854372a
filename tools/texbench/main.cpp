// texbench: measures texkit's sampling methods against each other (speed against
// accuracy), sweeps them into the regimes where they fail, and plans the least texture
// a scene needs. Each subcommand lives in its own cmd_*.cpp and registers itself.
#include "common/subcommand.h"

int main(int argc, char** argv) {
    return texkit_cli::run_subcommand_tool(
        "texbench", "texbench: speed against accuracy for texkit's sampling methods", argc,
        argv,
        {"texbench chart samples/scenes/plane.json -o out/chart",
         "texbench stability --quick -o out/stability", "texbench SUBCOMMAND --help"});
}
