// SPDX-License-Identifier: LGPL-2.1-or-later
#include <cstdio>
#include <exception>
#include <iostream>

#include "commands/commands.h"
#include "commands/options.h"
#include "views/output.h"

/*
 * calib-wizard: the command-line client of accelcald.  Exit codes are
 * documented in calib-wizard(1) and exit_code.h.
 */
int main(int argc, char** argv) {
    using namespace accel::cli;
    auto options = parseOptions(argc, argv, std::cout, std::cerr);
    if (!options)
        return options.error();

    setJsonShort(options->jsonFormat == "short");
    Outcome<void> outcome;
    // Library code below reports errors as values; this catch only keeps a
    // bug (or bad_alloc) from ending in std::terminate without a word.
    try {
        switch (options->command) {
        case Command::Run:
            outcome = runCommand(*options);
            break;
        case Command::Status:
            outcome = statusCommand(*options);
            break;
        case Command::Show:
            outcome = showCommand(*options);
            break;
        case Command::Reset:
            outcome = resetCommand(*options);
            break;
        case Command::History:
            outcome = historyCommand(*options);
            break;
        case Command::Restore:
            outcome = restoreCommand(*options);
            break;
        case Command::Watch:
            outcome = watchCommand(*options);
            break;
        case Command::Fit:
            outcome = fitCommand(*options);
            break;
        case Command::Check:
            outcome = checkCommand(*options);
            break;
        case Command::Export:
            outcome = exportCommand(*options);
            break;
        case Command::Thermal:
            outcome = thermalCommand(*options);
            break;
        case Command::Report:
            outcome = reportCommand(*options);
            break;
        case Command::Noise:
            outcome = noiseCommand(*options);
            break;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "calib-wizard: internal error: %s\n", e.what());
        return toInt(ExitCode::Failed);
    }
    if (!outcome) {
        if (!outcome.error().message.empty())
            std::fprintf(stderr, "calib-wizard: %s\n", outcome.error().message.c_str());
        return toInt(outcome.error().code);
    }
    return toInt(ExitCode::Ok);
}
