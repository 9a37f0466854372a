// Prints the texkit version and the hash texgen mipmap records for one texture: a
// consumer of the installed library, built next to its texture steps.
#include <texkit/texkit.h>

#include <cstdio>

int main(int argc, char** argv) {
    std::printf("texkit %s\n", texkit::version());
    if (argc < 3) return 0;
    texkit::MakeTextureOptions opt;
    auto h = texkit::texture_hash(argv[1], argv[2], opt);
    if (!h) {
        std::fprintf(stderr, "texkit_info: error: %s\n", h.error().message.c_str());
        return 3;
    }
    std::printf("%s\n", h.value().c_str());
    return 0;
}
