// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <string>

#include "views/report_model.h"

namespace accel::cli {

// The whole picture: a standalone SVG document, or an HTML page with the
// same SVG inline.  No script, no external reference of any kind.
std::string reportSvg(const ReportData& data);
std::string reportHtml(const ReportData& data);

} // namespace accel::cli
