// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * Stand-in for libFuzzer's driver in ordinary builds: feeds every file of the
 * corpus directories given on the command line to the fuzz target once.  A
 * crash, a sanitizer report or an uncaught exception fails the test.
 */
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
    namespace fs = std::filesystem;
    size_t inputs = 0;
    for (int i = 1; i < argc; ++i) {
        std::error_code ec;
        for (const auto& entry : fs::recursive_directory_iterator(argv[i], ec)) {
            if (!entry.is_regular_file())
                continue;
            std::ifstream in(entry.path(), std::ios::binary);
            const std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
            LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
            ++inputs;
        }
        if (ec) {
            std::fprintf(stderr, "Failed to read corpus %s: %s\n", argv[i], ec.message().c_str());
            return 1;
        }
    }
    std::printf("%zu inputs replayed\n", inputs);
    // An empty corpus means the test exercised nothing.
    return inputs > 0 ? 0 : 1;
}
