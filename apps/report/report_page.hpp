#pragma once
// The self-contained HTML report: the page template (report/ in the source tree, built into the program), the
// JavaScript libraries (three.js with its OrbitControls, uPlot; installed by scripts/setup.sh into .deps/js) and the
// runs' data, all inlined, so that the file opens offline in any browser.
#include <filesystem>
#include <vector>

#include "report/report_data.hpp"

namespace ilslam::cli {

// Where the JavaScript libraries are: $ILSLAM_JS_DIR, else the source tree's .deps/js/node_modules.
std::filesystem::path javascriptLibraryDir();

// One page for one run, or a comparison of several on one page. Throws InputError naming the missing library
// file (and how to install it) or the run folder's bad file. Returns the size of the page in bytes.
std::size_t writeReport(const std::vector<std::filesystem::path>& run_dirs, const std::filesystem::path& out,
                        const ReportDataOptions& options = {});

}  // namespace ilslam::cli
