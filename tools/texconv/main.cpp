// texconv, the program: texconv_app.cpp holds the command line and the work.
#include "common/cli.h"
#include "common/scripting.h"
#include "texconv_app.h"

int main(int argc, char** argv) {
    const char* const prog = "texconv";
    CLI::App app{texconv::kDescription};
    auto run = texconv::setup_app(app);
    if (texkit_cli::maybe_print_help_markdown(app, prog, argc, argv)) return 0;
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return texkit_cli::handle_parse_error(app, e, prog);
    }
    texkit_cli::silence_library_stderr();
    texkit_cli::log_options(prog, app);
    return texkit_cli::run_guarded(prog, run);
}
