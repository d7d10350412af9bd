#pragma once
// One report of a small model (data/models/cat.off, r = 1, the default bound), made once per
// test process and written into a temporary folder.
#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "pipeline/report/report.h"
#include "support/data.h"
#include "support/temp_dir.h"
#include "texture/io/load_model.h"

namespace test_support {

class ReportFixture : public ::testing::Test {
 protected:
  struct Made {
    TempDir dir{"texflat_report_"};
    report::Report report;
  };

  static Made& made() {
    static const std::unique_ptr<Made> m = [] {
      auto m = std::make_unique<Made>();
      const io::Model model = io::load_model(model_file("cat.off"));
      report::ReportOptions options;
      m->report = report::make_report(model, options);
      report::write_report(model, options, m->report, m->dir.path());
      return m;
    }();
    return *m;
  }
  static const report::Report& report() { return made().report; }
  static std::filesystem::path folder() { return made().dir.path(); }
  static std::string read(const std::string& name) {
    std::ifstream in(folder() / name, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

}  // namespace test_support
