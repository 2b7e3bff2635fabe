// SPDX-License-Identifier: LGPL-2.1-or-later
/*
 * store-check FILE [SCALE]: loads a calibration file with the daemon's own
 * store parser and validator (the code accelcald runs at start), and prints
 * what it holds as one JSON line, or the reason it is refused on stderr with
 * exit status 1 (2: bad usage).  The reliability tests judge the store with
 * it after every SIGKILL: "complete and valid" means exactly what accelcald
 * would accept, not what a test's own reader happens to parse.
 */
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "base/number_format.h"
#include "store/calibration_store.h"

int main(int argc, char** argv) {
    if (argc < 2 || argc > 3) {
        std::fprintf(stderr, "usage: store-check FILE [SCALE]\n");
        return 2;
    }
    std::optional<double> scale;
    if (argc == 3) {
        auto parsed = accel::parseDouble(argv[2]);
        if (!parsed) {
            std::fprintf(stderr, "store-check: bad scale '%s'\n", argv[2]);
            return 2;
        }
        scale = *parsed;
    }
    accel::Result<accel::CalibrationRecord> record = accel::loadCalibration(argv[1]);
    if (!record) {
        std::fprintf(stderr, "%s\n", record.error().message.c_str());
        return 1;
    }
    if (accel::Result<void> valid = accel::validateCalibration(*record, scale); !valid) {
        std::fprintf(stderr, "%s\n", valid.error().message.c_str());
        return 1;
    }
    nlohmann::json out;
    out["id"] = record->id;
    out["device"] = record->device;
    out["method"] = record->method;
    out["scale"] = record->scale;
    out["gravity"] = record->gravity;
    out["created_us"] = record->createdAtUs;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j)
            out["S"].push_back(record->model.S(i, j));
        out["O"].push_back(record->model.O(i));
    }
    out["metrics"] = record->metrics;
    std::printf("%s\n", out.dump().c_str());
    return 0;
}
