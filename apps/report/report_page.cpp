#include "report/report_page.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "io/errors.hpp"
#include "report/report_template.hpp"

namespace ilslam::cli {
namespace fs = std::filesystem;

namespace {

// The versions scripts/setup.sh pins; the specifier rewriting in the page relies on their file layout.
constexpr const char* kThreeFiles[] = {"three/build/three.core.js", "three/build/three.module.js",
                                       "three/examples/jsm/controls/OrbitControls.js"};

std::string readLibrary(const fs::path& dir, const std::string& relative) {
  const fs::path p = dir / relative;
  std::ifstream in(p, std::ios::binary);
  if (!in)
    throw InputError(p, 0,
                     "missing: the report inlines three.js and uPlot from npm; run scripts/setup.sh (it installs them "
                     "into .deps/js) or point ILSLAM_JS_DIR at a node_modules folder that has three@0.187.0 and "
                     "uplot@1.6.32");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// JSON inside <script type="application/json">: '<' escaped, so no "</script>" in the data or libraries ends it.
std::string scriptSafeJson(const nlohmann::json& j) {
  const std::string s = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(s.size() + s.size() / 50);
  for (char c : s) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

void replaceOnce(std::string& text, const std::string& token, const std::string& value) {
  const std::size_t at = text.find(token);
  if (at == std::string::npos) throw std::logic_error("report template lacks " + token);
  text.replace(at, token.size(), value);
}

}  // namespace

fs::path javascriptLibraryDir() {
  if (const char* env = std::getenv("ILSLAM_JS_DIR"); env && *env) return env;
  return fs::path(ILSLAM_SOURCE_DIR) / ".deps" / "js" / "node_modules";
}

std::size_t writeReport(const std::vector<fs::path>& run_dirs, const fs::path& out, const ReportDataOptions& options) {
  if (run_dirs.empty()) throw std::invalid_argument("report: no run folder given");
  // Libraries first: a missing install is the likeliest error and the cheapest to find.
  const fs::path lib_dir = javascriptLibraryDir();
  nlohmann::json libs;
  libs["three_core"] = readLibrary(lib_dir, kThreeFiles[0]);
  libs["three_module"] = readLibrary(lib_dir, kThreeFiles[1]);
  libs["orbit_controls"] = readLibrary(lib_dir, kThreeFiles[2]);
  if (libs["three_module"].get<std::string>().find("from './three.core.js'") == std::string::npos ||
      libs["orbit_controls"].get<std::string>().find("from 'three'") == std::string::npos)
    throw InputError(lib_dir / kThreeFiles[1], 0,
                     "unexpected three.js layout (expected three@0.187.0's imports); run scripts/setup.sh");
  const std::string uplot_js = readLibrary(lib_dir, "uplot/dist/uPlot.iife.min.js");
  const std::string uplot_css = readLibrary(lib_dir, "uplot/dist/uPlot.min.css");
  if (uplot_js.find("</script") != std::string::npos)
    throw InputError(lib_dir / "uplot/dist/uPlot.iife.min.js", 0, "contains '</script' and cannot be inlined");

  // Each run's map gets an equal share of the point budget.
  ReportDataOptions per_run = options;
  per_run.max_points = std::max<std::size_t>(1000, options.max_points / run_dirs.size());
  nlohmann::json data;
  data["runs"] = nlohmann::json::array();
  for (const auto& d : run_dirs) data["runs"].push_back(loadRunForReport(d, per_run));

  std::string page = reportTemplateHtml();
  replaceOnce(page, "/*@@REPORT_CSS@@*/", reportTemplateCss());
  replaceOnce(page, "/*@@UPLOT_CSS@@*/", uplot_css);
  replaceOnce(page, "@@LIBS_JSON@@", scriptSafeJson(libs));
  replaceOnce(page, "@@DATA_JSON@@", scriptSafeJson(data));
  replaceOnce(page, "/*@@UPLOT_JS@@*/", uplot_js);
  replaceOnce(page, "/*@@REPORT_JS@@*/", reportTemplateJs());
  const fs::path tmp = fs::path(out.string() + ".tmp");
  {
    std::ofstream f(tmp, std::ios::binary);
    f << page;
    if (!f) throw std::runtime_error(out.string() + ": cannot write");
  }
  fs::rename(tmp, out);
  return page.size();
}

}  // namespace ilslam::cli
