#include <gtest/gtest.h>

#include "common/run_cli.hpp"

using footfall::test::countLines;
using footfall::test::runCli;

TEST(Cli, HelpListsCommandsAndExitsZero) {
  const auto r = runCli("--help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("config"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--verbose"), std::string::npos);
}

TEST(Cli, VersionPrintsProjectVersion) {
  const auto r = runCli("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("footfall 0."), std::string::npos) << r.out;
}

TEST(Cli, BadFlagExitsTwoWithOneLine) {
  const auto r = runCli("--bogus-flag");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(countLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--bogus-flag"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  const auto none = runCli("");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_EQ(countLines(none.err), 1) << none.err;
  const auto unknown = runCli("teleport");
  EXPECT_EQ(unknown.exit_code, 2);
}

TEST(Cli, ConfigPrintEmitsLoadableYamlWithOverrides) {
  const auto r = runCli("config print --set fusion.voxel_size_m=0.02");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("voxel_size_m: 0.02"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("robot:"), std::string::npos);
  // Feeding the printed config back reproduces it exactly.
  const auto dir = footfall::test::tempDir("cli-config");
  std::ofstream(dir / "printed.yaml") << r.out;
  const auto again = runCli("config print --config " + (dir / "printed.yaml").string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.out, r.out);
}

TEST(Cli, ConfigErrorsExitTwoAndNameTheProblem) {
  const auto typo = runCli("config print --set fusion.voxl=1");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_EQ(countLines(typo.err), 1) << typo.err;
  EXPECT_NE(typo.err.find("fusion.voxl"), std::string::npos);
  const auto missing = runCli("config print --config /nonexistent.yaml");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent.yaml"), std::string::npos);
  const auto robot = runCli("config print --robot nosuchbot");
  EXPECT_EQ(robot.exit_code, 2);
  EXPECT_NE(robot.err.find("nosuchbot"), std::string::npos);
}

TEST(Cli, WalkRefusesAMapsFolderInsideTheRunFolderAndWithBatch) {
  const auto dir = footfall::test::tempDir("cli-save-maps");
  const std::string out = (dir / "run").string();
  const auto inside = runCli("walk --out \"" + out + "\" --save-maps \"" + out + "/maps\"");
  EXPECT_EQ(inside.exit_code, 2);
  EXPECT_EQ(countLines(inside.err), 1) << inside.err;
  EXPECT_NE(inside.err.find("--save-maps"), std::string::npos) << inside.err;
  const auto batch = runCli("walk --batch --out \"" + out + "\" --save-maps \"" + (dir / "maps").string() + "\"");
  EXPECT_EQ(batch.exit_code, 2);
  EXPECT_NE(batch.err.find("--batch"), std::string::npos) << batch.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "run"));
  EXPECT_FALSE(std::filesystem::exists(dir / "maps"));
}
