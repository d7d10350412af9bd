// report.html in headless Chromium (Debian's `chromium`, installed by scripts/setup): it loads
// without a console message or error, every image decodes, and its screenshot is not blank.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "pipeline/report/report_fixture.h"
#include "texture/io/image_io.h"

namespace {

namespace fs = std::filesystem;
using test_support::ReportFixture;

std::string chromium() {
  for (const char* name : {"chromium", "chromium-browser"})
    if (std::system((std::string("command -v ") + name + " > /dev/null 2>&1").c_str()) == 0) return name;
  return "";
}

// Runs chromium headless on `page` with extra flags; its stdout and log go to files of `dir`.
int run_chromium(const fs::path& dir, const fs::path& page, const std::string& flags) {
  const std::string cmd = "timeout 60 " + chromium() + " --headless --no-sandbox --disable-gpu --hide-scrollbars " +
                          "--user-data-dir='" + (dir / "profile").string() + "' --enable-logging=stderr --v=0 " + flags +
                          " 'file://" + page.string() + "' > '" + (dir / "stdout.txt").string() + "' 2> '" +
                          (dir / "log.txt").string() + "'";
  return std::system(cmd.c_str());
}

std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Chromium logs every console message (and uncaught error) of the page as "...:CONSOLE...".
std::string console_lines(const std::string& log) {
  std::istringstream in(log);
  std::string line, found;
  while (std::getline(in, line))
    if (line.find(":CONSOLE") != std::string::npos) found += line + "\n";
  return found;
}

// After load, records the images and every error event (script or resource) in an attribute.
constexpr const char* kProbe =
    "<script>window.__errors=[];window.addEventListener('error',e=>window.__errors.push(String(e.message||"
    "(e.target&&e.target.src||'').slice(0,60))),true);window.addEventListener('load',()=>{const i=[...document.images];"
    "document.documentElement.setAttribute('data-probe',JSON.stringify({images:i.length,decoded:i.filter(x=>x.complete"
    "&&x.naturalWidth>0).length,errors:window.__errors}))});</script>";

nlohmann::json probe_result(const std::string& dom) {
  const std::string key = "data-probe=\"";
  const size_t start = dom.find(key);
  if (start == std::string::npos) return nullptr;
  const std::string value = dom.substr(start + key.size(), dom.find('"', start + key.size()) - start - key.size());
  std::string json;  // the attribute's &quot; back to quotes (the probe writes no other entity)
  for (size_t i = 0; i < value.size(); ++i) {
    const bool quote = value.compare(i, 6, "&quot;") == 0;
    json += quote ? '"' : value[i];
    if (quote) i += 5;
  }
  return nlohmann::json::parse(json);
}

TEST_F(ReportFixture, ChromiumLoadsTheHtmlAndDecodesEveryImage) {
  ASSERT_FALSE(chromium().empty()) << "chromium is not installed (scripts/setup installs Debian's `chromium`)";
  std::string html = read("report.html");
  html.insert(html.find("<head>") + 6, kProbe);
  const fs::path page = folder() / "probe.html";
  std::ofstream(page, std::ios::binary) << html;
  ASSERT_EQ(run_chromium(folder(), page, "--dump-dom"), 0) << read_file(folder() / "log.txt");
  const nlohmann::json probe = probe_result(read_file(folder() / "stdout.txt"));
  ASSERT_TRUE(probe.is_object()) << read_file(folder() / "stdout.txt").substr(0, 300);
  EXPECT_EQ(probe["images"].get<int>(), static_cast<int>(report().pictures.size()));
  EXPECT_EQ(probe["images"].get<int>(), 4 + 2 * 7);
  EXPECT_EQ(probe["decoded"], probe["images"]);
  EXPECT_TRUE(probe["errors"].empty()) << probe["errors"].dump();
  EXPECT_EQ(console_lines(read_file(folder() / "log.txt")), "");
}

TEST_F(ReportFixture, ChromiumScreenshotIsNotBlank) {
  ASSERT_FALSE(chromium().empty()) << "chromium is not installed (scripts/setup installs Debian's `chromium`)";
  const fs::path shot = folder() / "screenshot.png";
  ASSERT_EQ(run_chromium(folder(), folder() / "report.html", "--window-size=1000,1600 --screenshot='" + shot.string() + "'"),
            0)
      << read_file(folder() / "log.txt");
  EXPECT_EQ(console_lines(read_file(folder() / "log.txt")), "");
  const io::Image image = io::read_image(shot.string());
  ASSERT_EQ(image.width, 1000);
  ASSERT_EQ(image.height, 1600);
  std::set<int> colors;
  long long white = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      int key = 0;
      bool is_white = true;
      for (int c = 0; c < 3; ++c) {
        const int v = static_cast<int>(image.at(x, y, c) * 255 + 0.5f);
        key = key * 256 + v;
        is_white = is_white && v >= 250;
      }
      colors.insert(key);
      white += is_white;
    }
  // Text, tables and the first pictures: many colours, and a good part of the page not white.
  EXPECT_GT(colors.size(), 500u);
  EXPECT_LT(static_cast<double>(white) / (image.width * image.height), 0.95);
}

}  // namespace
