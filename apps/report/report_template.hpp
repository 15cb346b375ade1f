#pragma once
// The report page's own files (report/report.{html,css,js} in the source tree), built into the program by CMake
// (apps/report/embed_template.cmake) so that the program needs no source tree to write a report.
#include <string>

namespace ilslam::cli {

std::string reportTemplateHtml();
std::string reportTemplateCss();
std::string reportTemplateJs();

}  // namespace ilslam::cli
