#pragma once
// The Khronos glTF-Validator (tests/validator, node) on written files, for tests.
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace test_support {

struct ValidatorIssues {
  int errors = 0;
  int warnings = 0;
  std::string messages;  // "CODE pointer message" per error or warning, one a line
};

// The validator's counts for `file`, or nullopt when node or tests/validator/node_modules is
// absent (the caller then skips the check).
inline std::optional<ValidatorIssues> validate_gltf(const std::filesystem::path& file) {
  namespace fs = std::filesystem;
  const fs::path tool = fs::path(TEXFLAT_SOURCE_DIR) / "tests/validator";
  if (!fs::exists(tool / "node_modules/gltf-validator") || std::system("node --version > /dev/null 2>&1") != 0)
    return std::nullopt;
  const fs::path out = file.string() + ".validator.json";
  const std::string cmd = "node '" + (tool / "validate.mjs").string() + "' '" + file.string() + "' > '" + out.string() + "'";
  ValidatorIssues issues;
  if (std::system(cmd.c_str()) != 0) {
    issues.errors = 1;
    issues.messages = "validator failed to run";
    return issues;
  }
  std::ifstream in(out);
  const nlohmann::json report = nlohmann::json::parse(in);
  in.close();
  fs::remove(out);
  issues.errors = report["issues"]["numErrors"].get<int>();
  issues.warnings = report["issues"]["numWarnings"].get<int>();
  for (const nlohmann::json& m : report["issues"]["messages"])
    if (m["severity"].get<int>() <= 1)
      issues.messages += m["code"].get<std::string>() + " " + m.value("pointer", std::string()) + " " +
                         m["message"].get<std::string>() + "\n";
  return issues;
}

}  // namespace test_support
