// SPDX-License-Identifier: MIT
// Status / Result behaviour.
#include "cuboid/status.h"

#include <gtest/gtest.h>

#include <string>

namespace cuboid {
namespace {

Status failsWithTry() {
  CUBOID_TRY(Status::error(Errc::Truncated, "inner"));
  return Status::ok();
}

TEST(Status, DefaultIsOk) {
  Status s;
  EXPECT_TRUE(s.isOk());
  EXPECT_EQ(s.code(), Errc::Ok);
  EXPECT_STREQ(s.message(), "");
}

TEST(Status, ErrorCarriesFormattedMessage) {
  Status s = Status::error(Errc::NotFound, "camera.json: missing key \"%s\"", "depth.fx");
  EXPECT_FALSE(s.isOk());
  EXPECT_EQ(s.code(), Errc::NotFound);
  EXPECT_STREQ(s.message(), "camera.json: missing key \"depth.fx\"");
}

TEST(Status, ErrorWithOkCodeIsStillAnError) {
  Status s = Status::error(Errc::Ok, "x");
  EXPECT_FALSE(s.isOk());
}

TEST(Status, ContextIsPrepended) {
  Status s = Status::error(Errc::InvalidArgument, "line 3: bad");
  s.withContext("%s", "truth.jsonl");
  EXPECT_STREQ(s.message(), "truth.jsonl: line 3: bad");
  Status ok;
  ok.withContext("ignored");
  EXPECT_STREQ(ok.message(), "");
}

TEST(Status, LongMessagesAreCutNotOverrun) {
  const std::string longText(1000, 'x');
  Status s = Status::error(Errc::Io, "%s", longText.c_str());
  EXPECT_EQ(std::string(s.message()).size(), Status::kMaxMessage - 1);
  s.withContext("%s", longText.c_str());
  EXPECT_EQ(std::string(s.message()).size(), Status::kMaxMessage - 1);
}

TEST(Status, TryReturnsTheError) {
  Status s = failsWithTry();
  EXPECT_EQ(s.code(), Errc::Truncated);
  EXPECT_STREQ(s.message(), "inner");
}

TEST(Result, HoldsValueOrStatus) {
  Result<int> good = 5;
  ASSERT_TRUE(good.isOk());
  EXPECT_EQ(good.value(), 5);
  Result<int> bad = Status::error(Errc::OutOfRange, "too big");
  EXPECT_FALSE(bad.isOk());
  EXPECT_EQ(bad.status().code(), Errc::OutOfRange);
}

TEST(Status, EveryCodeHasAName) {
  for (int c = 0; c <= static_cast<int>(Errc::Busy); ++c)
    EXPECT_STRNE(errcName(static_cast<Errc>(c)), "unknown");
}

}  // namespace
}  // namespace cuboid
