# The HTML report and the run's extra outputs (frames.csv, PLY map and dense cloud), a library so that the tests
# can use its PLY reader. The page's own files under report/ are built in (embed_template.cmake); the JavaScript
# libraries are read at report time from .deps/js (scripts/setup.sh) or $ILSLAM_JS_DIR.
set(ILSLAM_REPORT_TEMPLATE_DIR ${CMAKE_SOURCE_DIR}/report)
set(ILSLAM_REPORT_TEMPLATE_CPP ${CMAKE_CURRENT_BINARY_DIR}/report_template.cpp)
add_custom_command(
  OUTPUT ${ILSLAM_REPORT_TEMPLATE_CPP}
  COMMAND ${CMAKE_COMMAND} -DIN_DIR=${ILSLAM_REPORT_TEMPLATE_DIR} -DOUT=${ILSLAM_REPORT_TEMPLATE_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_template.cmake
  DEPENDS ${ILSLAM_REPORT_TEMPLATE_DIR}/report.html ${ILSLAM_REPORT_TEMPLATE_DIR}/report.css
          ${ILSLAM_REPORT_TEMPLATE_DIR}/report.js ${CMAKE_CURRENT_SOURCE_DIR}/embed_template.cmake
  COMMENT "Embedding the report page template")

add_library(ilslam_report STATIC
  ply.cpp
  run_outputs.cpp
  report_data.cpp
  report_page.cpp
  ${ILSLAM_REPORT_TEMPLATE_CPP}
)
target_include_directories(ilslam_report PUBLIC ${CMAKE_SOURCE_DIR}/apps ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(ilslam_report PUBLIC ilslam)
target_compile_definitions(ilslam_report PRIVATE ILSLAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
