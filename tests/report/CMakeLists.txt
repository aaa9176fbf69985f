# The HTML builder (escaping, tables, charts, the pages from parts) and the report of a tiny run
# opened in headless Chromium (skipped with a message when chromium is not on PATH).
skytrack_add_test(test_report SOURCES html_test.cc report_test.cc browser_test.cc
  LIBS skytrack_report skytrack_core skytrack_opencv nlohmann_json::nlohmann_json)
add_dependencies(test_report skytrack)
