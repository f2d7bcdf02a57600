// docs/CONFIG.md is generated from the schemas: the committed file must be exactly what they give,
// so the reference never drifts from the code. A build without the DDS adapter (the sanitizer job)
// lacks the QoS and transport kinds and compares every other section.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "config_kinds.hpp"

namespace {

const char* kFix = "docs/CONFIG.md differs from the schemas: regenerate it with "
                   "`cmake --build build --target config-docs` (dcalnet check --write-reference docs/CONFIG.md)";

/// The preamble ("") and each "<!-- kind: NAME -->" section of a reference, by name.
std::map<std::string, std::string> sections(const std::string& doc) {
  std::map<std::string, std::string> out;
  const std::string mark = "\n<!-- kind: ";
  std::size_t pos = doc.find(mark);
  out[""] = doc.substr(0, pos);
  while (pos != std::string::npos) {
    const std::size_t name_end = doc.find(" -->", pos);
    const std::string name = doc.substr(pos + mark.size(), name_end - pos - mark.size());
    const std::size_t next = doc.find(mark, name_end);
    out[name] = doc.substr(pos, next == std::string::npos ? std::string::npos : next - pos);
    pos = next;
  }
  return out;
}

TEST(ConfigDocs, CommittedReferenceIsWhatTheSchemasGenerate) {
  std::ifstream in(std::filesystem::path(DCALNET_SOURCE_DIR) / "docs/CONFIG.md", std::ios::binary);
  ASSERT_TRUE(in) << "docs/CONFIG.md is missing. " << kFix;
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string committed = ss.str();
  const std::string generated = dcalnet::cli::config_reference();
  const auto want = sections(generated), have = sections(committed);
  for (const auto& [name, text] : want) {
    ASSERT_TRUE(have.count(name)) << "section '" << name << "' missing. " << kFix;
    EXPECT_TRUE(have.at(name) == text) << "section '" << (name.empty() ? "preamble" : name) << "'. " << kFix;
  }
#if DCALNET_HAVE_DDS_KINDS
  EXPECT_TRUE(committed == generated) << kFix;  // every kind is in this build: all of it, byte for byte
#else
  const std::set<std::string> dds_only{"qos", "transport"};
  for (const auto& [name, text] : have)
    EXPECT_TRUE(want.count(name) || dds_only.count(name)) << "section '" << name << "' has no schema. " << kFix;
#endif
}

TEST(ConfigDocs, ReferenceNamesNoPathOfThisMachine) {
  const std::string ref = dcalnet::cli::config_reference();
  EXPECT_EQ(ref.find(DCALNET_SOURCE_DIR), std::string::npos) << "the reference must not depend on the checkout";
  EXPECT_EQ(ref.find("/home/"), std::string::npos);
}

TEST(ConfigDocs, EveryKindIsDocumentedAndEveryShippedFileIsRecognised) {
  // Each file under deploy/ that is a configuration is recognised as its kind and valid.
  const std::filesystem::path deploy = std::filesystem::path(DCALNET_SOURCE_DIR) / "deploy";
  const std::map<std::string, std::string> folder_kind{
      {"scenarios", "scenario"}, {"experiments", "experiment"}, {"links", "links"}, {"qos", "qos"}, {"dds", "transport"},
      {"studies", "sweep"}, {"hosts", "hosts"}};
  std::set<std::string> kinds;
  for (const auto& k : dcalnet::cli::config_kinds()) kinds.insert(k.name);
  int checked = 0;
  for (const auto& [folder, kind] : folder_kind) {
    if (!kinds.count(kind)) continue;  // not in this build
    for (const auto& f : std::filesystem::directory_iterator(deploy / folder)) {
      if (f.path().extension() != ".yaml") continue;
      SCOPED_TRACE(f.path().string());
      const auto doc = dcalnet::config::Document::load(f.path());
      const auto& k = dcalnet::config::pick_kind(dcalnet::cli::config_kinds(), doc);
      EXPECT_EQ(k.name, kind);
      EXPECT_NO_THROW(k.check(f.path()));
      ++checked;
    }
  }
  EXPECT_GE(checked, 4 + 10 + 5);  // scenarios, experiments, links at least
}

}  // namespace
