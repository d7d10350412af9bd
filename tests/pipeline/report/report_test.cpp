// The report's documents: per-chart rows and histograms add up to their run, captions and
// the seam pictures use the table's numbers, report.md stays narrow.
#include "pipeline/report/report.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "pipeline/report/pictures.h"
#include "pipeline/report/report_fixture.h"
#include "texture/io/load_model.h"

namespace {

using test_support::ReportFixture;

TEST_F(ReportFixture, RunsAreTheTopologyTheTreeAndTheBoundEachWithAndWithoutRefinement) {
  const report::Report& rep = report();
  ASSERT_EQ(rep.runs.size(), 6u);
  EXPECT_EQ(rep.runs[0].tag, "topology_unrefined");
  EXPECT_EQ(rep.runs[1].tag, "topology");
  EXPECT_EQ(rep.runs[3].tag, "r1");
  EXPECT_EQ(rep.runs[5].tag, "bounded");
  EXPECT_TRUE(rep.runs[5].bounded);
  for (const report::ReportRun& run : rep.runs) EXPECT_EQ(run.faces, rep.faces) << run.name;
  // The run to the bound meets it; the paper's seams cut the refined angle error of the
  // topology-only cut (18.3° on the cat) to a fraction (3.0°): what the comparison shows.
  EXPECT_LE(4 * rep.runs[5].metrics.symmetric_dirichlet_mean, 4.1 + 1e-9);
  EXPECT_LT(rep.runs[3].metrics.angle_distortion_mean, 0.25 * rep.runs[1].metrics.angle_distortion_mean);
}

TEST_F(ReportFixture, ChartRowsAddUpToTheirRun) {
  for (const report::ReportRun& run : report().runs) {
    ASSERT_EQ(static_cast<int>(run.chart_rows.size()), run.charts) << run.name;
    ASSERT_EQ(run.unevaluated_faces, 0) << run.name;
    int faces = 0;
    double share = 0, seam = 0, energy = 0;
    for (const report::ChartRow& c : run.chart_rows) {
      faces += c.faces;
      share += c.area_share;
      seam += c.seam_length;
      energy += c.area_share * c.distortion;  // no degenerate face: area shares weight E_d
      EXPECT_GE(c.distortion, 4.0 - 1e-9);
      EXPECT_GE(c.angle_error, 0.0);
    }
    EXPECT_EQ(faces, run.faces) << run.name;
    EXPECT_NEAR(share, 1.0, 1e-9) << run.name;
    EXPECT_NEAR(seam, 2 * run.seam_length, 1e-9 * std::max(1.0, run.seam_length)) << run.name;
    EXPECT_NEAR(energy, 4 * run.metrics.symmetric_dirichlet_mean, 1e-9) << run.name;
  }
}

TEST_F(ReportFixture, HistogramCountsEveryFaceOnce) {
  for (const report::ReportRun& run : report().runs) {
    int faces = run.unevaluated_faces;
    for (const report::HistogramBin& b : run.area_histogram) faces += b.faces;
    EXPECT_EQ(faces, run.faces) << run.name;
    EXPECT_EQ(run.area_histogram.front().lower, 1.0);
    EXPECT_TRUE(std::isinf(run.area_histogram.back().upper));
  }
}

TEST_F(ReportFixture, PicturesShowTheSeamsOfTheResult) {
  int sections = 0;
  for (const report::ReportRun& run : report().runs) {
    if (!(run.spanning_tree && run.refined)) {
      EXPECT_TRUE(run.pictures.empty()) << run.name;
      continue;
    }
    ++sections;
    ASSERT_EQ(run.pictures.size(), 7u) << run.name;  // 4 views, layout, textured, heat map
    EXPECT_EQ(run.drawn_seam_edges, run.seam_edges) << run.name;
    EXPECT_EQ(run.pictures[0].file, run.tag + "_front.png");
    EXPECT_EQ(run.pictures[3].file, run.tag + "_right.png");
  }
  EXPECT_EQ(sections, 2);
  EXPECT_EQ(report().comparison.size(), 4u);
}

double caption_number(const std::string& caption, const std::string& pattern) {
  std::smatch m;
  EXPECT_TRUE(std::regex_search(caption, m, std::regex(pattern))) << caption << " ~ " << pattern;
  return m.size() > 1 ? std::stod(m[1]) : -1;
}

TEST_F(ReportFixture, CaptionsGiveTheNumbersOfReportJson) {
  const nlohmann::json j = nlohmann::json::parse(read("report.json"));
  int checked = 0;
  for (const nlohmann::json& run : j["runs"]) {
    if (run["captions"].empty()) continue;
    const std::string tag = run["name"].get<std::string>().find("E_d") != std::string::npos ? "bounded" : "r1";
    const std::string front = run["captions"][tag + "_front.png"];
    EXPECT_EQ(caption_number(front, R"(^front: (\d+) seam edges)"), run["seam_edges"].get<int>());
    EXPECT_NEAR(caption_number(front, R"(length ([0-9.e+-]+) )"), run["seam_length"].get<double>(),
                5e-4 * run["seam_length"].get<double>());
    EXPECT_EQ(caption_number(run["captions"][tag + "_layout.png"], R"((\d+) charts)"), run["charts"].get<int>());
    EXPECT_NEAR(caption_number(run["captions"][tag + "_energy.png"], R"(mean ([0-9.e+-]+))"), run["E_d"].get<double>(),
                5e-4 * run["E_d"].get<double>());
    ++checked;
  }
  EXPECT_EQ(checked, 2);
  const double angle = j["runs"][1]["metrics"]["angleDistortionMean"];  // refined topology only
  EXPECT_NEAR(caption_number(j["comparison_captions"]["compare_angle_topology.png"], R"(: ([0-9.e+-]+)°)"), angle,
              5e-4 * angle);
}

TEST_F(ReportFixture, HtmlHasASectionPerRunAndNoForeignPaths) {
  const std::string html = read("report.html");
  for (const char* id : {"r1", "bounded"}) EXPECT_NE(html.find(std::string("<section id=\"") + id + "\">"), std::string::npos);
  EXPECT_NE(html.find("Before and after cutting"), std::string::npos);
  EXPECT_NE(html.find("<dt>E_d</dt>"), std::string::npos);  // the metrics are defined in the report
  for (const char* file : {"report.html", "report.md", "report.json"})
    EXPECT_EQ(read(file).find("shared/"), std::string::npos) << file;
  // Compact: the pictures of a 2-section report stay below 2 MB in all.
  EXPECT_LT(html.size(), 2u << 20);
}

// With --hide-seams the run to the bound is shown beside the same run with plain lengths
// (before and after hiding), each with its seams from four sides coloured by visibility and
// its visible seam length in the captions; hiding lowers that length.
TEST(HiddenSeamsReport, PlainAndHiddenRunsToTheBoundSideBySide) {
  const io::Model model = io::load_model(test_support::model_file("cat.off"));
  report::ReportOptions options;
  options.run.hide.gamma = 2.0;
  options.run.hide.visibility.views = visibility::ViewSet::front;
  options.picture_size = 96;
  const report::Report rep = report::make_report(model, options);
  ASSERT_EQ(rep.runs.size(), 7u);
  const report::ReportRun& plain = rep.runs[4];  // refined only, before the hidden run's two
  const report::ReportRun& hidden = rep.runs[6];
  EXPECT_EQ(plain.tag, "bounded_plain");
  EXPECT_TRUE(plain.refined);
  EXPECT_EQ(hidden.tag, "bounded");
  EXPECT_NE(hidden.name.find("hidden"), std::string::npos);
  EXPECT_LT(hidden.visible_seam_length, plain.visible_seam_length);
  for (const report::ReportRun* run : {&plain, &hidden}) {
    ASSERT_EQ(run->pictures.size(), 7u) << run->name;
    EXPECT_NE(run->pictures[0].caption.find("visible " + report::format_number(run->visible_seam_length)),
              std::string::npos)
        << run->pictures[0].caption;
  }
  RecordProperty("plain_visible_seam", std::to_string(plain.visible_seam_length));
  RecordProperty("hidden_visible_seam", std::to_string(hidden.visible_seam_length));
}

TEST_F(ReportFixture, MarkdownIsOneNarrowTable) {
  std::istringstream md(read("report.md"));
  std::string line;
  int rows = 0;
  while (std::getline(md, line)) {
    if (line.empty() || line[0] != '|') continue;
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), '|'), 8) << line;  // 7 columns
    EXPECT_LE(line.size(), 100u) << line;
  }
  EXPECT_EQ(rows, 2 + 6);
}

}  // namespace
