// Helpers shared by the fuzz targets: a private scratch directory on a RAM-backed file
// system where possible, and writing the fuzzer's bytes to a file there (our readers
// take paths; one write per input costs a few microseconds on tmpfs).
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace texkit_fuzz {

// A directory unique to this process, created on first use and never removed (libFuzzer
// ends the process with _exit; the files are overwritten on every input).
inline const std::string& scratch_dir() {
    static const std::string dir = [] {
        const char* base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        std::string tmpl = std::string(base) + "/texkit-fuzz-XXXXXX";
        if (!mkdtemp(tmpl.data())) std::abort();
        return tmpl;
    }();
    return dir;
}

// Writes data to scratch_dir()/name (truncating) and returns the path.
inline std::string write_scratch(const std::string& name, const uint8_t* data,
                                 size_t size) {
    const std::string path = scratch_dir() + "/" + name;
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd < 0) std::abort();
    size_t done = 0;
    while (done < size) {
        const ssize_t n = ::write(fd, data + done, size - done);
        if (n <= 0) std::abort();
        done += size_t(n);
    }
    ::close(fd);
    return path;
}

}  // namespace texkit_fuzz
