// Case files (hmpc tune --cases): paths resolve against the file's folder,
// every refusal names the file, the field and the line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "hmpc/common.hpp"
#include "hmpc/io/case_file.hpp"

using hmpc::CaseList;
using hmpc::InputError;
using hmpc::parse_case_list;

namespace {
/// The refusal of `text` (read as /cases/c.yaml), or a failure when it is accepted.
InputError refusal(const std::string& text) {
  try {
    (void)parse_case_list(text, "/cases/c.yaml");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return InputError("", "", "");
}
}  // namespace

TEST(CaseFile, RelativePathsResolveAgainstTheFilesFolderAndSpeedDefaultsToOne) {
  const CaseList l = parse_case_list(
      "training:\n"
      "  - {robot: ../robots/D.yaml, task: /abs/spiral.yaml, speed: 2.5}\n"
      "heldout:\n"
      "  - {robot: r.yaml, task: t.yaml}\n",
      "/cases/c.yaml");
  ASSERT_EQ(l.training.size(), 1u);
  ASSERT_EQ(l.heldout.size(), 1u);
  EXPECT_EQ(l.training[0].robot, std::filesystem::path("/cases/../robots/D.yaml"));
  EXPECT_EQ(l.training[0].task, std::filesystem::path("/abs/spiral.yaml"));
  EXPECT_EQ(l.training[0].speed, 2.5);
  EXPECT_EQ(l.heldout[0].robot, std::filesystem::path("/cases/r.yaml"));
  EXPECT_EQ(l.heldout[0].speed, 1.0);
  EXPECT_EQ(l.training[0].field, "training[0]");
  EXPECT_EQ(l.training[0].line, 2);
  EXPECT_EQ(l.heldout[0].field, "heldout[0]");
  // heldout may be left out, or empty.
  EXPECT_TRUE(parse_case_list("training: [{robot: a, task: b}]\n", "/c.yaml").heldout.empty());
  EXPECT_TRUE(
      parse_case_list("training: [{robot: a, task: b}]\nheldout:\n", "/c.yaml").heldout.empty());
  EXPECT_TRUE(
      parse_case_list("training: [{robot: a, task: b}]\nheldout: []\n", "/c.yaml").heldout.empty());
}

TEST(CaseFile, RefusalsNameTheFieldAndTheLine) {
  InputError e = refusal("training:\n  - {robot: a.yaml, task: b.yaml, speed: 0}\n");
  EXPECT_EQ(e.file(), "/cases/c.yaml");
  EXPECT_EQ(e.field(), "training[0].speed");
  EXPECT_EQ(e.line(), 2);
  e = refusal("training:\n  - {robot: a.yaml, task: b.yaml}\n  - {robot: a.yaml, speed: 2}\n");
  EXPECT_EQ(e.field(), "training[1]");
  EXPECT_NE(e.message().find("'task'"), std::string::npos) << e.what();
  e = refusal("training:\n  - {robot: a.yaml, task: b.yaml, sped: 2}\n");
  EXPECT_EQ(e.field(), "training[0].sped");
  EXPECT_NE(e.message().find("did you mean 'speed'"), std::string::npos) << e.what();
  EXPECT_EQ(refusal("heldout: []\n").field(), "training");
  EXPECT_EQ(refusal("training: []\n").field(), "training");
  EXPECT_EQ(refusal("training: {robot: a}\n").field(), "training");
  EXPECT_EQ(refusal("training: [{robot: '', task: b}]\n").field(), "training[0].robot");
  EXPECT_EQ(refusal("training: [{robot: a, task: b, speed: .nan}]\n").field(), "training[0].speed");
  EXPECT_EQ(refusal("").field(), "yaml");
  EXPECT_EQ(refusal("training: [a\n").field(), "yaml");
  EXPECT_EQ(refusal("training: [{robot: a, task: b}]\n---\ntraining: []\n").field(), "yaml");
  EXPECT_EQ(refusal("tasks: []\n").field(), "tasks");
  // A speed the task layer would refuse (kMaxTaskSpeed) is refused here, with its line.
  e = refusal("training:\n  - {robot: a, task: b, speed: 500}\n");
  EXPECT_EQ(e.field(), "training[0].speed");
  EXPECT_NE(e.message().find("(0, 100]"), std::string::npos) << e.what();
  // The same case twice (also across the lists, and spelled through ./) counts once only.
  e = refusal(
      "training:\n  - {robot: a, task: b, speed: 2}\nheldout:\n  - {robot: ./a, task: b, speed: "
      "2}\n");
  EXPECT_EQ(e.field(), "heldout[0]");
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(e.message().find("the same case as training[0]"), std::string::npos) << e.what();
  EXPECT_NO_THROW(parse_case_list(
      "training:\n  - {robot: a, task: b, speed: 2}\n  - {robot: a, task: b}\n", "/c.yaml"));
}

TEST(CaseFile, AFileThatIsNotARegularFileIsRefusedBeforeItIsRead) {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("hmpc_case_file_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  try {
    (void)hmpc::load_case_list(dir);
    ADD_FAILURE() << "a directory was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "file");
    EXPECT_NE(e.message().find("directory"), std::string::npos) << e.what();
  }
  try {
    (void)hmpc::load_case_list(dir / "missing.yaml");
    ADD_FAILURE() << "a missing file was read";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("does not exist"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}
